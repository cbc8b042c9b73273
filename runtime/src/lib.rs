//! wbc runtime: executes a compiled program every control tick, allocation-free.
//!
//! See [`model`] for the `q`/`v` conventions and the joint order, [`dynamics`] for the
//! rigid-body algorithms and [`configuration`] for integration on the configuration space.
//!
//! # Linear-algebra kernels: `WBC_KERNELS`
//!
//! The dense kernels under the QP backend and the condensed levels (products, triangular
//! solves, Cholesky and Householder QR) have two implementations, chosen once per process on
//! the first kernel call: AVX2 + FMA when the x86-64 CPU has them, portable scalar code
//! otherwise (and on every other target, e.g. the ARM computers of many robots). Setting the
//! environment variable `WBC_KERNELS=portable` forces the portable code on any CPU, without a
//! rebuild (CI runs the controller tests once that way); any other value, like an unset
//! variable, keeps the default, and unknown values are ignored without a message. The two
//! agree up to rounding. [`kernel_path`] reports which one runs (`"avx2+fma"` or
//! `"portable"`).

// Index loops mirror the equations (rows, columns of the same matrices); iterators would hide them.
#![allow(clippy::needless_range_loop)]
#![warn(missing_docs)]

pub mod alloc_count;
pub mod configuration;
pub mod controller;
pub mod dynamics;
pub mod qp;
pub mod thermal;

// The program contract, re-exported so that `wbc_runtime::{model, program, spatial}` name the
// same types as `wbc_program`.
pub use wbc_program::{json, model, program, spatial};

pub use qp::kernels::kernel_path;
