//! The solver interface shared by the QP backends, their results and their errors.
//!
//! Dual sign convention (the same for every backend): at a solution,
//!
//! ```text
//! H x + g + Aᵀ y_eq + Cᵀ y_in − Kᵀ y_cone = 0
//! ```
//!
//! with `y_in[i] ≥ 0` when the upper bound `u[i]` is active, `y_in[i] ≤ 0` when the lower bound
//! `l[i]` is active and `y_in[i] = 0` for an inactive row; `y_cone` lies in the (self-dual)
//! second-order cones.

use super::problem::QpProblem;
use std::fmt;

/// One constraint of a [`QpProblem`], as named in errors and conflict sets.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ConstraintRef {
    /// Equality row `i` of `A x = b`.
    Eq(usize),
    /// Lower side `l[i] ≤ (C x)[i]` of inequality row `i`.
    Lower(usize),
    /// Upper side `(C x)[i] ≤ u[i]` of inequality row `i`.
    Upper(usize),
    /// Second-order cone `k`.
    Cone(usize),
}

impl fmt::Display for ConstraintRef {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Eq(i) => write!(f, "equality row {i}"),
            Self::Lower(i) => write!(f, "lower bound of inequality row {i}"),
            Self::Upper(i) => write!(f, "upper bound of inequality row {i}"),
            Self::Cone(k) => write!(f, "second-order cone {k}"),
        }
    }
}

/// Which part of the problem data holds a bad entry.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum QpField {
    /// Hessian `H`.
    H,
    /// Linear cost `g`.
    G,
    /// Equality matrix `A`.
    A,
    /// Equality right-hand side `b`.
    B,
    /// Inequality matrix `C`.
    C,
    /// Lower bounds `l`.
    L,
    /// Upper bounds `u`.
    U,
    /// Cone matrix `K`.
    ConeK,
    /// Cone offset `d`.
    ConeD,
}

/// Location of a non-finite (or out-of-range infinite) input entry.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct NonFinite {
    /// The offending array.
    pub field: QpField,
    /// Row (or vector index).
    pub row: usize,
    /// Column (0 for vectors).
    pub col: usize,
}

/// Kind of numerical trouble.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Numerical {
    /// The (regularised) Hessian is not positive definite: Cholesky failed at this pivot.
    NotPositiveDefinite {
        /// Pivot index where the factorization broke down.
        pivot: usize,
    },
    /// The result violates a constraint by more than the residual tolerance.
    ResidualTooLarge {
        /// Largest violation found.
        residual: f64,
        /// The constraint with the largest violation.
        worst: ConstraintRef,
    },
    /// A non-finite number appeared during the solve.
    NonFiniteIterate,
    /// The underlying solver reported trouble (its status, verbatim).
    Solver(&'static str),
}

/// Why a solve failed. Holds no heap data, so returning it never allocates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum QpError {
    /// The constraints admit no solution; `constraint` is the one that could not be satisfied
    /// when known (the full conflict set is in [`QpBackend::conflicts`]).
    Infeasible {
        /// The constraint that could not be added (`None` if the backend cannot tell).
        constraint: Option<ConstraintRef>,
    },
    /// The iteration cap was reached.
    IterationLimit {
        /// Iterations done.
        iterations: usize,
    },
    /// Numerical breakdown.
    Numerical(Numerical),
    /// The backend cannot handle this problem (e.g. cones in the dense backend).
    Unsupported(&'static str),
    /// A NaN or misplaced infinity in the input, found before any arithmetic.
    NonFinite(NonFinite),
    /// The problem or output sizes differ from those the backend was built for.
    DimensionMismatch {
        /// What mismatched.
        what: &'static str,
        /// Size the backend expects.
        expected: usize,
        /// Size it got.
        got: usize,
    },
}

impl fmt::Display for QpError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Infeasible {
                constraint: Some(c),
            } => write!(f, "infeasible QP: cannot satisfy {c}"),
            Self::Infeasible { constraint: None } => write!(f, "infeasible QP"),
            Self::IterationLimit { iterations } => {
                write!(
                    f,
                    "QP iteration limit reached after {iterations} iterations"
                )
            }
            Self::Numerical(Numerical::NotPositiveDefinite { pivot }) => {
                write!(f, "QP Hessian not positive definite (pivot {pivot})")
            }
            Self::Numerical(Numerical::ResidualTooLarge { residual, worst }) => {
                write!(f, "QP solution violates {worst} by {residual:e}")
            }
            Self::Numerical(Numerical::NonFiniteIterate) => {
                write!(f, "non-finite value during the QP solve")
            }
            Self::Numerical(Numerical::Solver(s)) => write!(f, "QP solver failure: {s}"),
            Self::Unsupported(s) => write!(f, "unsupported QP: {s}"),
            Self::NonFinite(nf) => write!(
                f,
                "non-finite QP input in {:?} at ({}, {})",
                nf.field, nf.row, nf.col
            ),
            Self::DimensionMismatch {
                what,
                expected,
                got,
            } => write!(
                f,
                "QP dimension mismatch: {what} is {got}, expected {expected}"
            ),
        }
    }
}

impl std::error::Error for QpError {}

/// Summary of a successful solve.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SolveInfo {
    /// Iterations: active-set changes (dense) or interior-point iterations (clarabel).
    pub iterations: usize,
    /// Number of active inequality sides at the solution (dense) or of rows with a non-zero
    /// multiplier (clarabel).
    pub active_set_size: usize,
    /// `½ xᵀ H x + gᵀ x` at the solution.
    pub objective: f64,
    /// Largest violation of the equality, inequality and cone constraints.
    pub primal_residual: f64,
    /// The solve started from the previous active set.
    pub warm_started: bool,
    /// The factorizations of the previous solve were reused (matrices unchanged).
    pub factorization_reused: bool,
    /// Equality rows found linearly dependent on others (and consistent), hence skipped.
    pub redundant_equalities: usize,
}

/// Dual multipliers of the last successful solve (sign convention in the module docs).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Duals {
    /// One per equality row.
    pub y_eq: Vec<f64>,
    /// One per inequality row.
    pub y_in: Vec<f64>,
    /// One per cone row.
    pub y_cone: Vec<f64>,
}

impl Duals {
    /// Zeroed multipliers for the given sizes.
    pub fn new(m_eq: usize, m_in: usize, m_cone: usize) -> Self {
        Self {
            y_eq: vec![0.0; m_eq],
            y_in: vec![0.0; m_in],
            y_cone: vec![0.0; m_cone],
        }
    }
}

/// A QP solver for problems of the size it was built for.
pub trait QpBackend {
    /// Solves `qp`, writing the minimiser into `x` (`x` is left untouched on error).
    fn solve(&mut self, qp: &QpProblem, x: &mut [f64]) -> Result<SolveInfo, QpError>;
    /// Multipliers of the last successful solve.
    fn duals(&self) -> &Duals;
    /// Constraints involved in the last infeasibility, when the backend knows them.
    fn conflicts(&self) -> &[ConstraintRef] {
        &[]
    }
    /// Forgets any warm-start information.
    fn reset(&mut self) {}
}

/// Checks that a backend built for `(n, m_eq, m_in, m_cone)` can take `qp` and `x`.
pub(crate) fn check_dims(
    qp: &QpProblem,
    x: &[f64],
    n: usize,
    m_eq: usize,
    m_in: usize,
) -> Result<(), QpError> {
    let checks = [
        ("n", n, qp.n()),
        ("m_eq", m_eq, qp.m_eq()),
        ("m_in", m_in, qp.m_in()),
        ("x.len()", n, x.len()),
    ];
    for (what, expected, got) in checks {
        if expected != got {
            return Err(QpError::DimensionMismatch {
                what,
                expected,
                got,
            });
        }
    }
    Ok(())
}
