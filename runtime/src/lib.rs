//! wbc runtime: executes a compiled program every control tick, allocation-free.
//!
//! See [`model`] for the `q`/`v` conventions and the joint order, [`dynamics`] for the
//! rigid-body algorithms and [`configuration`] for integration on the configuration space.

// Index loops mirror the equations (rows, columns of the same matrices); iterators would hide them.
#![allow(clippy::needless_range_loop)]
#![warn(missing_docs)]

pub mod configuration;
pub mod controller;
pub mod dynamics;
pub mod qp;
pub mod thermal;

// The program contract, re-exported so that `wbc_runtime::{model, program, spatial}` name the
// same types as `wbc_program`.
pub use wbc_program::{json, model, program, spatial};
