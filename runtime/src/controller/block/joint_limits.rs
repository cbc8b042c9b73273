//! Joint position and velocity limits as bounds on `v̇`, docs/method.md §5 eq. (5.1): one row per
//! joint, touching its own `v̇` column only, `a_j ∈ [lo_j, hi_j]` from the look-ahead `h`.

use super::{Basis, IneqRows, Param};
use crate::model::Model;
use crate::program::LimitsProgram;
use crate::qp::kernels::copy;

/// Writes the joint-limit rows `r0..r0 + nj` at the state `(q, v)`.
pub(crate) fn fill(
    r0: usize,
    model: &Model,
    lim: &LimitsProgram,
    q: &[f64],
    v: &[f64],
    p: &Param<'_>,
    out: &mut IneqRows<'_>,
) {
    let (nj, bnv) = (model.nj(), model.base_nv());
    match p.basis {
        Basis::Identity => {
            for j in 0..nj {
                out.c[(r0 + j, bnv + j)] = 1.0;
            }
        }
        Basis::Null(ns) => copy(ns.z().subrows(bnv, nj), out.c.as_mut().subrows_mut(r0, nj)),
    }
    for j in 0..nj {
        let (lo, hi) = acceleration_bounds(lim, j, q[model.joint_q_index(j)], v[bnv + j]);
        let cx = p.x0(bnv + j);
        out.l[r0 + j] = lo - cx;
        out.u[r0 + j] = hi - cx;
    }
}

/// Acceleration bounds of joint `j` from its position and velocity limits over the horizon:
/// `q + v h + ½ a h² ∈ [q_min, q_max]` and `v + a h ∈ [−v_max, v_max]`. When the state is already
/// outside (the interval is empty) the bound that pushes back wins.
pub(crate) fn acceleration_bounds(lim: &LimitsProgram, j: usize, q: f64, v: f64) -> (f64, f64) {
    let h = lim.horizon;
    let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
    if lim.position {
        if lim.q_lower[j].is_finite() {
            lo = lo.max(2.0 * (lim.q_lower[j] - q - v * h) / (h * h));
        }
        if lim.q_upper[j].is_finite() {
            hi = hi.min(2.0 * (lim.q_upper[j] - q - v * h) / (h * h));
        }
    }
    if lim.velocity && lim.v_max[j].is_finite() {
        lo = lo.max((-lim.v_max[j] - v) / h);
        hi = hi.min((lim.v_max[j] - v) / h);
    }
    if lo > hi {
        // Outside the limits: allow exactly the acceleration that moves back inside fastest.
        if q > lim.q_upper[j] || v > 0.0 {
            (hi, hi)
        } else {
            (lo, lo)
        }
    } else {
        (lo, hi)
    }
}
