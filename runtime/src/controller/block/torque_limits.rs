//! Torque limits, docs/method.md §5 eq. (5) "τ_min ≤ τ ≤ τ_max" with `τ` substituted by (1.4):
//! `τ = T x + n_a`, `T = [M_a, −K_aᵀ]` (`nj` rows, one per joint; they touch the `v̇` columns of
//! the joint's subtree and ancestors and the force columns of the contacts below or above it).
//! Over `x = x₀ + M y`: `(T M) y ∈ [τmin − τ₀, τmax − τ₀]`, `τ₀ = T x₀ + n_a`.

use super::{IneqRows, Param};
use crate::qp::kernels::copy;
use crate::qp::problem::Worst;
use faer::MatRef;

/// Writes the torque-limit rows `r0..r0 + nj` with the bounds `lower`, `upper` (one per joint).
///
/// `free_constant`: a row of `T` that is zero (the joint's torque does not depend on the
/// variables) is left unbounded. The position formulation's `τ^c = τ₀ − K_aᵀ w^c` (§6.8) has
/// such rows for every joint no active contact's wrench reaches, where `τ^c = τ^a` is the
/// measured torque: past a limit (a saturated servo, an arm's transient), it would make the QP
/// infeasible while nothing in it can change that torque, and the command is angles, not that
/// torque. Torque-controlled formulations keep every row: their `τ` is the command.
pub(crate) fn fill(
    r0: usize,
    lower: &[f64],
    upper: &[f64],
    free_constant: bool,
    p: &Param<'_>,
    out: &mut IneqRows<'_>,
) {
    let nj = lower.len();
    copy(p.tm, out.c.as_mut().subrows_mut(r0, nj));
    for j in 0..nj {
        let (l, u) = (lower[j] - p.tau0[j], upper[j] - p.tau0[j]);
        // Only a violated row can matter (a zero row within its bounds holds at any x): the
        // scan of its coefficients is skipped for the others.
        let constant = free_constant && (l > 0.0 || u < 0.0) && zero_row(p.tm, j);
        (out.l[r0 + j], out.u[r0 + j]) = if constant {
            (f64::NEG_INFINITY, f64::INFINITY)
        } else {
            (l, u)
        };
    }
}

/// The rows' violation by the torques `tau = T x + n_a` themselves, into `worst`; with
/// `free_constant = Some(T)` a violated row whose `T` row is zero is no constraint, as in
/// [`fill`].
pub(crate) fn violation(
    r0: usize,
    lower: &[f64],
    upper: &[f64],
    tau: &[f64],
    free_constant: Option<MatRef<'_, f64>>,
    worst: &mut Worst,
) {
    for (j, ((&lo, &hi), &t)) in lower.iter().zip(upper).zip(tau).enumerate() {
        if (t < lo || t > hi) && free_constant.is_some_and(|tm| zero_row(tm, j)) {
            continue;
        }
        worst.bounds(lo, t, hi, r0 + j);
    }
}

/// Whether joint `j`'s torque does not depend on the variables (row `j` of `tm` is zero).
fn zero_row(tm: MatRef<'_, f64>, j: usize) -> bool {
    (0..tm.ncols()).all(|c| tm[(j, c)] == 0.0)
}
