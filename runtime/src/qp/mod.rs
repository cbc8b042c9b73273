//! Quadratic-programming layer of the runtime: a dense problem description sized once
//! ([`QpProblem`]), the [`QpBackend`] trait, the fast allocation-free dense active-set backend
//! ([`DenseBackend`]) and the conic backend on clarabel ([`ClarabelBackend`], exact friction
//! cones, test oracle and fallback).

pub mod backend;
pub mod clarabel;
pub mod dense;
pub(crate) mod kernels;
pub mod problem;
pub mod synthetic;

pub use backend::{
    ConstraintRef, Duals, NonFinite, Numerical, QpBackend, QpError, QpField, SolveInfo,
};
pub use clarabel::{ClarabelBackend, ClarabelOptions};
pub use dense::{DenseBackend, DenseOptions};
pub use problem::QpProblem;
