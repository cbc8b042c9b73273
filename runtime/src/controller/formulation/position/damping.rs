//! Damping control of a contacting end-effector, docs/method.md §6.2 (eqs. 3, 10–13).
//!
//! Each end-effector in contact keeps an offset `e` of its commanded pose from its reference,
//! driven by the measured minus the commanded wrench and pulled back with time constant `T`:
//!
//! ```text
//! d/dt e = D⁻¹ (w^a − w^c) − e / T                       (10), (12) per row
//! ```
//!
//! Read backwards, a commanded end-effector motion `J Δq^c` during one tick is a commanded
//! wrench change (eq. 3, with `w` the wrench *on* the robot, so that pressing into the surface
//! raises it):
//!
//! ```text
//! w^c − w^a = −D (J Δq^c / dt + e / T)   ⇔   J Δq^c + (dt/D) G w^c = dt (w^a/D − e/T)
//! ```
//!
//! the second form, divided by `dt`, being the hard equality row this file writes over the
//! position formulation's variables `x = [q̇^c ; w^c (; t)]`, `q̇^c = Δq^c/dt`:
//! `J q̇^c + D⁻¹ G w^c = D⁻¹ w^a − e/T`. Its `q̇^c` coefficients are the contact Jacobian rows
//! the inverse-dynamics assembly holds already.

use crate::controller::block::contact::ContactRows;
use crate::program::PositionContact;
use crate::qp::{col_slice_mut, QpProblem};

/// The per-row damping `D_r` of a contact (force rows `D_P`, moment rows `D_R`).
#[inline]
pub(crate) fn gain(p: &PositionContact, r: usize) -> f64 {
    if r < 3 {
        p.damping_force
    } else {
        p.damping_moment
    }
}

/// One explicit-Euler step of eqs. 10/12 for the 6 rows of an offset: `e ← e + dt (D⁻¹ (w^a −
/// w^c) − e/T)`. Rows with `keep[r] = false` (a moment a line contact drops) are zeroed.
pub(crate) fn step(
    p: &PositionContact,
    e: &mut [f64; 6],
    wa: &[f64; 6],
    wc: &[f64; 6],
    keep: [bool; 6],
    dt: f64,
) {
    for r in 0..6 {
        e[r] = if keep[r] {
            e[r] + dt * ((wa[r] - wc[r]) / gain(p, r) - e[r] / p.time_constant)
        } else {
            0.0
        };
    }
}

/// Writes eq. 3 into contact `c`'s kinematic rows `r0..r0 + motion_rows` of the hard equalities
/// (already holding `J_c` over the `Δq` columns, from the inverse-dynamics assembly): the
/// force columns `G_r / D_r` and the right-hand side `w^a_r/D_r − e_r/T`. A reduced
/// self-contact (rows `J_pathᵀ (…)`) gets the same combination of rows. Rows in `line` (a moment
/// a line contact drops) are left to [`super::line`].
#[allow(clippy::too_many_arguments)]
pub(crate) fn fill(
    c: &ContactRows,
    p: &PositionContact,
    jac: &[f64],
    wa: &[f64; 6],
    e: &[f64; 6],
    keep: [bool; 6],
    r0: usize,
    qp: &mut QpProblem,
) {
    let jr = c.jac_rows;
    if c.path.is_empty() {
        // Row i is the contact's own wrench row i.
        {
            let mut a = qp.a_mut();
            for f in 0..c.d {
                let g = c.g_col(f);
                let col = col_slice_mut(a.as_mut(), c.offset + f);
                for i in (0..c.motion_rows).filter(|&i| keep[i]) {
                    col[r0 + i] = if i < jr { g[i] / gain(p, i) } else { 0.0 };
                }
            }
        }
        let b = qp.b_mut();
        for i in (0..c.motion_rows).filter(|&i| keep[i]) {
            b[r0 + i] = if i < jr {
                wa[i] / gain(p, i) - e[i] / p.time_constant
            } else {
                0.0
            };
        }
        return;
    }
    // A reduced self-contact: row `i` of the block is the combination `J_pathᵀ` of the rows.
    let comb = |i: usize, r: usize| jac[6 * c.path[i] + r];
    {
        let mut a = qp.a_mut();
        for f in 0..c.d {
            let g = c.g_col(f);
            let col = col_slice_mut(a.as_mut(), c.offset + f);
            for i in 0..c.motion_rows {
                col[r0 + i] = (0..jr)
                    .filter(|&r| keep[r])
                    .map(|r| comb(i, r) / gain(p, r) * g[r])
                    .sum();
            }
        }
    }
    let b = qp.b_mut();
    for i in 0..c.motion_rows {
        b[r0 + i] = (0..jr)
            .filter(|&r| keep[r])
            .map(|r| comb(i, r) * (wa[r] / gain(p, r) - e[r] / p.time_constant))
            .sum();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A constant wrench error `Δw = w^a − w^c` drives the offset to `T Δw / D` with time
    /// constant `T`: `e(t) = T Δw/D (1 − exp(−t/T))` (eq. 10 integrated in closed form).
    #[test]
    fn step_response_matches_the_closed_form() {
        let p = PositionContact {
            damping_force: 2.0e4,
            damping_moment: 50.0,
            time_constant: 0.4,
            ..PositionContact::default()
        };
        let dt = 1e-4;
        let wa = [10.0, -20.0, 300.0, 2.0, -1.5, 0.5];
        let wc = [0.0; 6];
        let mut e = [0.0; 6];
        let mut worst: f64 = 0.0;
        for k in 1..=20_000 {
            step(&p, &mut e, &wa, &wc, [true; 6], dt);
            let t = k as f64 * dt;
            for r in 0..6 {
                let ss = p.time_constant * (wa[r] - wc[r]) / gain(&p, r);
                let want = ss * (1.0 - (-t / p.time_constant).exp());
                worst = worst.max((e[r] - want).abs() / ss.abs());
            }
        }
        // Explicit Euler at dt = T/4000: its error relative to the steady state is below
        // dt/(2T) e^{-1} ≈ 5e-5.
        assert!(worst < 1e-4, "relative error {worst}");
        // Dropped rows stay zero.
        let mut keep = [true; 6];
        keep[4] = false;
        step(&p, &mut e, &wa, &wc, keep, dt);
        assert_eq!(e[4], 0.0);
    }
}
