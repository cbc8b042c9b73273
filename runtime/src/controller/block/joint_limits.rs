//! Joint position and velocity limits as bounds on `v̇`, docs/method.md §5 eq. (5.1): one row per
//! joint, touching its own `v̇` column only, `a_j ∈ [lo_j, hi_j]` from the look-ahead `h`.

use super::{Basis, IneqRows, Param};
use crate::model::Model;
use crate::program::LimitsProgram;
use crate::qp::col_slice_mut;
use crate::qp::kernels::{copy, transpose};
use crate::qp::problem::Worst;

/// Every joint's row bounds at the state `(q, v)` into `out` ([`bounds`]), once per tick for
/// both the rows ([`fill`]) and the final check ([`violation`]); with `increment = Some(dt)`
/// (position formulation) `q` is the last command `q^c_prev` and the rows bound `Δq^c` by
/// eqs. 7–8 ([`increment_bounds`]).
pub(crate) fn all_bounds(
    model: &Model,
    lim: &LimitsProgram,
    q: &[f64],
    v: &[f64],
    increment: Option<f64>,
    out: &mut [(f64, f64)],
) {
    for (j, b) in out.iter_mut().enumerate() {
        *b = bounds(model, lim, q, v, increment, j);
    }
}

/// Writes the joint-limit rows `r0..r0 + nj` with the bounds of [`all_bounds`].
pub(crate) fn fill(
    r0: usize,
    model: &Model,
    bounds: &[(f64, f64)],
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
        Basis::Null(ns) if ns.structured() => {
            // Rows of the structured Z, column by column of `z`: a unit row for a free joint,
            // a row of Z_S for a pivot.
            let zs = ns.zs();
            let (free, pivots) = (ns.free_cols(), ns.pivots());
            for (k, &c) in free.iter().enumerate() {
                let dst = &mut col_slice_mut(out.c.as_mut(), k)[r0..r0 + nj];
                dst.fill(0.0);
                if (bnv..bnv + nj).contains(&c) {
                    dst[c - bnv] = 1.0;
                }
            }
            // Runs of pivots on consecutive joints (a leg's) as one transposed block.
            let joint = |c: usize| (bnv..bnv + nj).contains(&c);
            let mut r = 0;
            while r < pivots.len() {
                let mut len = 1;
                while r + len < pivots.len() && pivots[r + len] == pivots[r] + len {
                    len += 1;
                }
                if (pivots[r]..pivots[r] + len).all(joint) {
                    let dst = out.c.as_mut().subrows_mut(r0 + pivots[r] - bnv, len);
                    transpose(zs.subcols(r, len), dst);
                } else {
                    for (k, &c) in pivots[r..r + len].iter().enumerate() {
                        if joint(c) {
                            out.c
                                .as_mut()
                                .row_mut(r0 + c - bnv)
                                .copy_from(zs.col(r + k).transpose());
                        }
                    }
                }
                r += len;
            }
        }
        Basis::Null(ns) => copy(ns.z().subrows(bnv, nj), out.c.as_mut().subrows_mut(r0, nj)),
    }
    for (j, &(lo, hi)) in bounds.iter().enumerate() {
        let cx = p.x0(bnv + j);
        out.l[r0 + j] = lo - cx;
        out.u[r0 + j] = hi - cx;
    }
}

/// The rows' violation by `x` (its `v̇` columns) against the bounds of [`all_bounds`], into
/// `worst`.
pub(crate) fn violation(
    r0: usize,
    model: &Model,
    bounds: &[(f64, f64)],
    x: &[f64],
    worst: &mut Worst,
) {
    let bnv = model.base_nv();
    for (j, &(lo, hi)) in bounds.iter().enumerate() {
        worst.bounds(lo, x[bnv + j], hi, r0 + j);
    }
}

/// Joint `j`'s row bounds: [`increment_bounds`] with `increment`, else [`acceleration_bounds`].
#[inline]
fn bounds(
    model: &Model,
    lim: &LimitsProgram,
    q: &[f64],
    v: &[f64],
    increment: Option<f64>,
    j: usize,
) -> (f64, f64) {
    let qj = q[model.joint_q_index(j)];
    match increment {
        Some(dt) => increment_bounds(lim, j, qj, dt),
        None => acceleration_bounds(lim, j, qj, v[model.base_nv() + j]),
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

/// Bounds of the increment rate `q̇_j = Δq_j/dt` of the position formulation (docs/method.md
/// §6.1): `q̇min ≤ Δq_j/dt ≤ q̇max` (eq. 7) and `q_min ≤ q^c_prev + Δq_j ≤ q_max` (eq. 8). A
/// command already outside its limits is moved back as fast as the velocity limit allows.
pub(crate) fn increment_bounds(lim: &LimitsProgram, j: usize, qc: f64, dt: f64) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
    let vstep = if lim.velocity && lim.v_max[j].is_finite() {
        lim.v_max[j]
    } else {
        f64::INFINITY
    };
    lo = lo.max(-vstep);
    hi = hi.min(vstep);
    if lim.position {
        lo = lo.max((lim.q_lower[j] - qc) / dt);
        hi = hi.min((lim.q_upper[j] - qc) / dt);
    }
    if lo > hi {
        let back = if qc > lim.q_upper[j] {
            ((lim.q_upper[j] - qc) / dt).max(-vstep)
        } else {
            ((lim.q_lower[j] - qc) / dt).min(vstep)
        };
        (back, back)
    } else {
        (lo, hi)
    }
}
