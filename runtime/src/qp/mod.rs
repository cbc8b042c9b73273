//! Quadratic-programming layer of the runtime: a dense problem description sized once
//! ([`QpProblem`]), the [`QpBackend`] trait, the fast allocation-free dense active-set backend
//! ([`DenseBackend`], linear constraints; the controller solves exact friction cones on it in
//! rounds of linearisations) and the conic backend on clarabel ([`ClarabelBackend`], exact
//! second-order cones, the test oracle).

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

/// Column `j` of a column-major matrix view as a slice (every matrix of this crate is
/// column-major; a strided view is a bug, hence the panic).
#[inline(always)]
pub(crate) fn col_slice_mut(m: faer::MatMut<'_, f64>, j: usize) -> &mut [f64] {
    m.col_mut(j)
        .try_as_col_major_mut()
        .expect("column-major matrix")
        .as_slice_mut()
}
