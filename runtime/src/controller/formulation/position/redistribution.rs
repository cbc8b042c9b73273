//! Only internal wrenches are redistributed, docs/method.md §6.3 (eq. 4).
//!
//! The variation of the dynamics at rest, `[0₆ ; Δτ^c] + Jᵀ Δw^c = 0` with `Δw^c = G w^c − w^a`:
//!
//! * its six base rows keep the net wrench on the floating base: `Σ_i J_fb,iᵀ G_i w^c_i =
//!   Σ_i J_fb,iᵀ w^a_i`, written over the inverse-dynamics floating-base rows
//!   `M_b v̇ − K_bᵀ w = −n_b` (whose force columns are `−K_bᵀ` already) with the `v̇` columns
//!   zeroed and `−n_b` replaced by `−Σ J_fbᵀ w^a`;
//! * its joint rows give the torque the command implies, `τ^c = τ^a + Δτ^c = τ₀ − K_aᵀ w^c` with
//!   `τ₀ = τ^a + Σ_i J_a,iᵀ w^a_i`: the torque map `T = [0, −K_aᵀ]` and `τ₀` that the torque
//!   limits (6), the load terms and the command read.
//!
//! Without a measured wrench on some active contact (open loop), its `w^a` is the last commanded
//! wrench and the base rows take the model's `−n_b` (the net wrench that holds the robot at this
//! state), so a first tick without sensors is the quasi-static distribution.

use crate::controller::block::contact::ContactRows;
use crate::controller::state::ContactState;
use crate::dynamics::Data;
use crate::qp::{col_slice_mut, QpProblem};

/// `out += J_cᵀ w` over the columns `cols` of the local contact Jacobian `jac` (`6 × nv`,
/// column-major), `out[k]` for column `cols.start + k`.
pub(crate) fn jt_w(jac: &[f64], w: &[f64; 6], cols: std::ops::Range<usize>, out: &mut [f64]) {
    for (o, col) in out.iter_mut().zip(cols) {
        *o += (0..6).map(|r| jac[6 * col + r] * w[r]).sum::<f64>();
    }
}

/// Rewrites the `fb` base rows of the hard equalities for eq. 4: `v̇` (here `q̇^c`) columns zero,
/// right-hand side `−Σ J_fbᵀ w^a` (or `−n_b` in open loop); `scratch` has `fb` entries.
#[allow(clippy::too_many_arguments)]
pub(crate) fn fill_base_rows(
    fb: usize,
    nv: usize,
    data: &Data,
    jacs: &[Vec<f64>],
    wa: &[[f64; 6]],
    open_loop: bool,
    scratch: &mut [f64],
    qp: &mut QpProblem,
) {
    if fb == 0 {
        return;
    }
    {
        let mut a = qp.a_mut();
        for col in 0..nv {
            col_slice_mut(a.as_mut(), col)[..fb].fill(0.0);
        }
    }
    if open_loop {
        quasi_static_rhs(fb, data, qp);
        return;
    }
    scratch.fill(0.0);
    for (jac, w) in jacs.iter().zip(wa) {
        jt_w(jac, w, 0..fb, scratch);
    }
    for r in 0..fb {
        qp.b_mut()[r] = -scratch[r];
    }
}

/// The base rows' right-hand side `−n_b` (the model's net wrench that holds the robot at this
/// state), in place of the measured net `−Σ J_fbᵀ w^a`.
pub(crate) fn quasi_static_rhs(fb: usize, data: &Data, qp: &mut QpProblem) {
    for r in 0..fb {
        qp.b_mut()[r] = -data.nonlinear[r];
    }
}

/// The wrench eq. 4 holds for a contact: the measured `w` when its force variables can carry it,
/// else the point where the segment from the pure normal force `x₀` (normal force `w`'s,
/// within `[fmin, fmax]`) to `w` leaves the cone rows. With every active contact's wrench
/// carried so, `w^c` equal to them satisfies eq. 4 and (5): the measured net wrench of a robot
/// rolling onto a sole's edge, or measured past the controller's smaller sole, no longer makes
/// the QP infeasible. Contacts whose variables are not the wrench itself (four corner forces,
/// self-contacts: [`is_wrench`] false) keep `w`.
pub(crate) fn carried(
    c: &ContactRows,
    is_wrench: bool,
    s: &ContactState,
    w: &[f64; 6],
) -> [f64; 6] {
    let d = c.d;
    if !is_wrench || !s.active {
        return *w;
    }
    let rows = c.cone_rows;
    let row = |r: usize, x: &[f64]| -> f64 { (0..d).map(|f| c.cone[r * d + f] * x[f]).sum() };
    let last = &c.cone[(rows - 1) * d..rows * d];
    let norm2: f64 = last.iter().map(|a| a * a).sum();
    let f0 = row(rows - 1, w).clamp(s.fmin, s.fmax);
    let mut x0 = [0.0; 6];
    for f in 0..d {
        x0[f] = f0 * last[f] / norm2;
    }
    // The largest α ∈ [0, 1] with every row of x₀ + α (w − x₀) within its bounds (rows linear,
    // x₀ inside: one ratio per row the step leaves through).
    let mut alpha: f64 = 1.0;
    for r in 0..rows {
        let (lo, hi) = c.cone_bounds(s, r);
        let (a0, a1) = (row(r, &x0), row(r, w));
        let step = a1 - a0;
        if a1 > hi && step > 0.0 {
            alpha = alpha.min((hi - a0) / step);
        }
        if a1 < lo && step < 0.0 {
            alpha = alpha.min((lo - a0) / step);
        }
    }
    if alpha >= 1.0 {
        return *w;
    }
    let alpha = alpha.max(0.0) * (1.0 - 1e-9);
    let mut out = [0.0; 6];
    for f in 0..d {
        out[f] = x0[f] + alpha * (w[f] - x0[f]);
    }
    out
}

/// Whether contact `c`'s force variables are its wrench itself (a wrench cone, `G = I₆`) or
/// its force (a point, the first three rows of `I₆`), so that [`carried`] can test a measured
/// wrench against its cone rows directly.
pub(crate) fn is_wrench(c: &ContactRows) -> bool {
    (c.d == 6 || c.d == 3)
        && c.path.is_empty()
        && (0..c.d).all(|f| (0..6).all(|r| c.g_col(f)[r] == f64::from(u8::from(r == f))))
}
