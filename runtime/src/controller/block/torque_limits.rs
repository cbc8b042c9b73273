//! Torque limits, docs/method.md §5 eq. (5) "τ_min ≤ τ ≤ τ_max" with `τ` substituted by (1.4):
//! `τ = T x + n_a`, `T = [M_a, −K_aᵀ]` (`nj` rows, one per joint; they touch the `v̇` columns of
//! the joint's subtree and ancestors and the force columns of the contacts below or above it).
//! Over `x = x₀ + M y`: `(T M) y ∈ [τmin − τ₀, τmax − τ₀]`, `τ₀ = T x₀ + n_a`.

use super::{IneqRows, Param};
use crate::qp::kernels::copy;
use crate::qp::problem::Worst;

/// Writes the torque-limit rows `r0..r0 + nj` with the bounds `lower`, `upper` (one per joint).
pub(crate) fn fill(r0: usize, lower: &[f64], upper: &[f64], p: &Param<'_>, out: &mut IneqRows<'_>) {
    let nj = lower.len();
    copy(p.tm, out.c.as_mut().subrows_mut(r0, nj));
    for j in 0..nj {
        out.l[r0 + j] = lower[j] - p.tau0[j];
        out.u[r0 + j] = upper[j] - p.tau0[j];
    }
}

/// The rows' violation by the torques `tau = T x + n_a` themselves, into `worst`.
pub(crate) fn violation(r0: usize, lower: &[f64], upper: &[f64], tau: &[f64], worst: &mut Worst) {
    for (j, ((&lo, &hi), &t)) in lower.iter().zip(upper).zip(tau).enumerate() {
        worst.bounds(lo, t, hi, r0 + j);
    }
}
