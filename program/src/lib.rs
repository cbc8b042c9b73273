//! The compiled program contract of wbc: what `wbc-compile` writes and the runtime executes.
//!
//! * [`spatial`]: rigid transforms, motion/force vectors, inertias;
//! * [`model`]: the kinematic tree (bodies, joints, frames, limits) and its `q`/`v` conventions;
//! * [`motor`]: the two-resistor motor thermal model and its exact discretisation;
//! * [`program`]: the program itself (contacts, tasks, levels, limits, layout, thermal data);
//! * [`json`]: the versioned `program.json` file, infinite bounds included ([`bound`]).
//!
//! This crate has no solver and no parser: the compiler and any runtime depend on it alone.

// Index loops mirror the equations (rows, columns of the same matrices); iterators would hide them.
#![allow(clippy::needless_range_loop)]
#![warn(missing_docs)]

pub mod bound;
pub mod json;
pub mod model;
pub mod motor;
pub mod program;
pub mod spatial;

pub use program::{Program, PROGRAM_VERSION};
