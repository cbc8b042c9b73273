//! Exact friction cones on the dense backend: sequential linearisation of the second-order cones
//! inside the condensed formulation (docs/method.md §5.1).
//!
//! Each exact cone `s = K x + d = (t, u) ∈ SOC`, `‖u‖ ≤ t` (`t = μ f_z`, `u = (f_x, f_y)`), is
//! the constraint `φ(s) = ‖u‖ − t ≤ 0`. Around a point `s̄` with direction `û = ū/‖ū‖` the
//! active-set QP gets
//!
//! * the **cut** `t − ûᵀu ≥ 0` (5.3): the linearisation of `φ` at `s̄` (`φ` is positively
//!   homogeneous, so the cut does not depend on `‖ū‖`), a supporting plane of the cone; with
//!   `t + ûᵀu ≥ 0` and `t ∓ e⊥ᵀu ≥ 0` it forms the square around the cone, so every round's QP
//!   is a bounded relaxation of the conic one;
//! * the **curvature** `½ λ/‖ū‖ (e⊥ᵀu)²` (5.4), `e⊥ ⟂ û`: the cone's part of the Lagrangian's
//!   Hessian `λ ∇²φ(s̄) = λ/‖ū‖ (I − ûûᵀ)` (rank one for a 3-row cone), `λ ≥ 0` the cut's
//!   multiplier in the last QP.
//!
//! One QP solve per round is one Newton (SQP) step on the KKT conditions of the conic problem, so
//! the rounds converge quadratically; the previous tick's directions and weights start the next
//! tick, where one or two rounds usually suffice. A round is accepted as the solution when every
//! cone is feasible to [`TOL`] and, for every cone, either its force direction moved by at most
//! [`TOL`] between linearisation point and solution or the stationarity error the old direction
//! leaves, `λ ‖Δû‖`, is within [`DUAL_TOL`] (a cut with a vanishing multiplier barely acts, and
//! its direction is then only as sharp as the QP's flat directions allow): the KKT conditions of
//! the conic problem then hold to that accuracy. All storage is sized once; a round allocates
//! nothing.

use super::super::block::contact::eliminated;
use super::super::{Plan, StepError};
use super::condensed::{col, NullSpace};
use crate::qp::kernels::{axpy, dot};
use crate::qp::{col_slice_mut, ConstraintRef, QpError, QpProblem};
use faer::{Mat, MatRef};

/// A cone counts as met, and a linearisation as converged, within `TOL · (1 + t)` (newtons, `t`
/// the cone's radius `μ f_z`).
pub(crate) const TOL: f64 = 1e-9;

/// A linearisation is converged when the stationarity error it leaves, `λ ‖Δû‖`, is within
/// `DUAL_TOL · (1 + ‖g‖_∞)` of the level's linear term `g`.
pub(crate) const DUAL_TOL: f64 = 1e-12;

/// Rows per cone in a round's QP: the cut and the square around the cone.
pub(crate) const ROWS: usize = 4;

/// Rounds per level and tick before the tick fails (usually 1–3 are needed).
pub(crate) const MAX_ROUNDS: usize = 30;

/// The floor of `‖ū‖` in the curvature weight, relative to `1 + t`: at the apex `φ` has no
/// Hessian, and the weight stays finite.
const APEX: f64 = 1e-6;

/// A curvature weight is at most this times the largest diagonal entry of the level's Hessian:
/// near the apex `λ/‖ū‖` grows without bound, and a capped weight only slows the rounds down
/// there (the fixed point does not depend on it).
const W_CAP: f64 = 1e4;

/// The direction a cone is first linearised at.
const START: [f64; 2] = [1.0, 0.0];

/// The normals `±û, ±e⊥` of the four rows `t − pᵀu ≥ 0` of a cone linearised at `û`: the cut and
/// the square around the cone it belongs to (every row supports the cone, so the QP of a round
/// is a bounded relaxation of the conic one).
fn box_normals([u0, u1]: [f64; 2]) -> [[f64; 2]; 4] {
    [[u0, u1], [-u0, -u1], [-u1, u0], [u1, -u0]]
}

/// Per level, where each cone is linearised.
struct Linearisation {
    /// `û` of each cone ([`START`] before the first solve).
    dir: Vec<[f64; 2]>,
    /// `λ/‖ū‖` of each cone.
    weight: Vec<f64>,
}

/// The exact cones of a condensed program: their rows over `z` and one linearisation per level.
pub(crate) struct ConeCuts {
    /// Number of cones.
    nc: usize,
    /// `(K Z)ᵀ` (`nz × 3 nc`): column `3c + r` is row `r` of cone `c` over `z`.
    kzt: Mat<f64>,
    /// `K x_p + d`: the cone rows at `z = 0`.
    kd: Vec<f64>,
    /// The level's Hessian and linear term before the curvature terms.
    h0: Mat<f64>,
    g0: Vec<f64>,
    /// Per cone, whether the hard equalities fix its rows (its contact released).
    fixed: Vec<bool>,
    /// The largest diagonal entry of the base Hessian (caps the curvature weights).
    h_scale: f64,
    /// [`DUAL_TOL`] scaled by the base linear term.
    dual_tol: f64,
    /// Scratch row over `z`.
    row: Vec<f64>,
    levels: Vec<Linearisation>,
}

impl ConeCuts {
    /// Storage for `nc` cones over `nz` condensed variables and `levels` levels.
    pub fn new(nc: usize, nz: usize, levels: usize) -> ConeCuts {
        ConeCuts {
            nc,
            kzt: Mat::zeros(nz, 3 * nc),
            kd: vec![0.0; 3 * nc],
            h0: Mat::zeros(nz, nz),
            g0: vec![0.0; nz],
            fixed: vec![false; nc],
            h_scale: 0.0,
            dual_tol: DUAL_TOL,
            row: vec![0.0; nz],
            levels: (0..levels)
                .map(|_| Linearisation {
                    dir: vec![START; nc],
                    weight: vec![0.0; nc],
                })
                .collect(),
        }
    }

    /// Number of cones (four rows each after the linear inequality rows, [`ROWS`]).
    pub fn count(&self) -> usize {
        self.nc
    }

    /// The cone rows over `z`: `K Z` and `K x_p + d`, from the full rows `K x + d`. A cone whose
    /// rows the hard equalities fix (a released contact's forces, `w = 0`) keeps only rounding
    /// noise: it is marked fixed, and its rows in the rounds' QPs are void.
    pub fn condense(&mut self, ns: &NullSpace, k: MatRef<'_, f64>, d: &[f64]) {
        let xp = ns.xp();
        for c in 0..self.nc {
            let mut fixed = true;
            for r in 3 * c..3 * c + 3 {
                let out = col_slice_mut(self.kzt.as_mut(), r);
                out.fill(0.0);
                let (mut s, mut full2) = (d[r], 0.0);
                for j in 0..k.ncols() {
                    let a = k[(r, j)];
                    if a != 0.0 {
                        // A force column is free in the structured basis: one entry.
                        ns.add_z_row(j, a, out);
                        s += a * xp[j];
                        full2 += a * a;
                    }
                }
                fixed &= eliminated(out, full2);
                self.kd[r] = s;
            }
            self.fixed[c] = fixed;
        }
    }

    /// Keeps the level's assembled `H` and `g` as the base the curvature terms are added to.
    pub fn keep_base(&mut self, qp: &QpProblem) {
        self.h0.copy_from(qp.h());
        self.g0.copy_from_slice(qp.g());
        let h = qp.h();
        self.h_scale = (0..h.nrows()).map(|i| h[(i, i)]).fold(0.0, f64::max);
        self.dual_tol = DUAL_TOL * (1.0 + qp.g().iter().fold(0.0, |m: f64, x| m.max(x.abs())));
    }

    /// Writes level `k`'s cuts and squares (rows `first..first + 4 nc`) and curvature terms into
    /// `qp`.
    pub fn linearise(&mut self, k: usize, first: usize, qp: &mut QpProblem) {
        let nz = self.row.len();
        qp.h_mut().copy_from(&self.h0);
        qp.g_mut().copy_from_slice(&self.g0);
        let lin = &self.levels[k];
        for c in 0..self.nc {
            let [u0, u1] = lin.dir[c];
            let w = lin.weight[c];
            if w <= 0.0 || self.fixed[c] {
                continue;
            }
            // (5.4): ½ w (e⊥ᵀ u)², e⊥ = (−û₁, û₀), u = (K_u Z) z + d_u.
            let (a0, a1) = (col(&self.kzt, 3 * c + 1), col(&self.kzt, 3 * c + 2));
            for i in 0..nz {
                self.row[i] = -u1 * a0[i] + u0 * a1[i];
            }
            let b = -u1 * self.kd[3 * c + 1] + u0 * self.kd[3 * c + 2];
            axpy(w * b, &self.row, qp.g_mut());
            let mut h = qp.h_mut();
            for j in 0..nz {
                let wj = w * self.row[j];
                if wj != 0.0 {
                    for i in j..nz {
                        h[(i, j)] += wj * self.row[i];
                    }
                }
            }
        }
        // (5.3): t ∓ ûᵀu ≥ 0 and t ∓ e⊥ᵀu ≥ 0 over z, rows first + 4c + 0..4.
        let (mut cm, l, u) = qp.ineq_mut();
        for c in 0..self.nc {
            let kz = |r| col(&self.kzt, 3 * c + r);
            let (t, a0, a1) = (kz(0), kz(1), kz(2));
            let kd = &self.kd[3 * c..3 * c + 3];
            for (i, [p0, p1]) in box_normals(lin.dir[c]).into_iter().enumerate() {
                let r = first + 4 * c + i;
                for j in 0..nz {
                    cm[(r, j)] = t[j] - p0 * a0[j] - p1 * a1[j];
                }
                l[r] = if self.fixed[c] {
                    f64::NEG_INFINITY
                } else {
                    -(kd[0] - p0 * kd[1] - p1 * kd[2])
                };
                u[r] = f64::INFINITY;
            }
        }
    }

    /// After a round's solve `z` with inequality multipliers `y_in` (the cuts' at
    /// `first + 4c`): moves level `k`'s linearisation to `z` and tells whether `z` solves
    /// the conic problem (see the module docs): `None` if it does, else the cone farthest from
    /// convergence.
    pub fn advance(&mut self, k: usize, first: usize, z: &[f64], y_in: &[f64]) -> Option<usize> {
        let mut worst: Option<(usize, f64)> = None;
        for c in 0..self.nc {
            if self.fixed[c] {
                continue;
            }
            let s = |r: usize| dot(col(&self.kzt, 3 * c + r), z) + self.kd[3 * c + r];
            let (t, u) = (s(0), [s(1), s(2)]);
            let norm = u[0].hypot(u[1]);
            let tol = TOL * (1.0 + t.abs());
            // The dense backend's multiplier of an active lower side is ≤ 0.
            let lambda = (-y_in[first + 4 * c]).max(0.0);
            let lin = &mut self.levels[k];
            // At the apex any direction is one; keep the last.
            let dir = if norm > APEX * (1.0 + t.abs()) {
                [u[0] / norm, u[1] / norm]
            } else {
                lin.dir[c]
            };
            let turned = (dir[0] - lin.dir[c][0]).hypot(dir[1] - lin.dir[c][1]);
            // How far the round is from solving this cone, in units of the tolerances: its
            // violation, and the error `λ ‖Δû‖` the cut's old direction leaves in the conic
            // problem's stationarity (below the dual tolerance the direction is as good as any
            // the QP can resolve; above it, the force moved by `‖u‖ ‖Δû‖` must be within `tol`).
            let stationarity = lambda * turned / self.dual_tol;
            let moved = norm * turned / tol;
            let miss = ((norm - t) / tol).max(stationarity.min(moved));
            if miss > 1.0 && worst.is_none_or(|(_, m)| miss > m) {
                worst = Some((c, miss));
            }
            lin.dir[c] = dir;
            lin.weight[c] = (lambda / norm.max(APEX * (1.0 + t.abs()))).min(W_CAP * self.h_scale);
        }
        worst.map(|(c, _)| c)
    }

    /// Forgets every level's linearisation (after a failed tick, so that a bad point does not
    /// start the next one).
    pub fn reset(&mut self) {
        for lin in &mut self.levels {
            lin.dir.fill(START);
            lin.weight.fill(0.0);
        }
    }
}

/// The error of level `level` whose rounds did not converge, naming cone `cone` (the farthest
/// from convergence in the last round).
pub(crate) fn not_converged(level: usize, cone: usize, plan: &Plan) -> StepError {
    StepError::Solver {
        level,
        error: QpError::IterationLimit {
            iterations: MAX_ROUNDS,
        },
        culprit: Some(plan.rows.locate(ConstraintRef::Cone(cone), &[])),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::qp::{DenseBackend, DenseOptions, QpBackend};

    /// The projection of `f0` onto the cone `‖(f_x, f_y)‖ ≤ f_z` (μ = 1), in closed form.
    fn projection(f0: [f64; 3]) -> [f64; 3] {
        let (r, t) = (f0[0].hypot(f0[1]), f0[2]);
        if r <= t {
            f0
        } else if r <= -t {
            [0.0; 3]
        } else {
            let a = 0.5 * (1.0 + t / r);
            [a * f0[0], a * f0[1], 0.5 * (r + t)]
        }
    }

    /// `min ½‖f − f0‖²` over one exact cone in rounds (the loop of the condensed formulation):
    /// the closed-form projection to 1e-9, in few rounds from a cold start, and one round once
    /// started at the solution.
    #[test]
    fn rounds_find_the_projection_onto_the_cone() {
        let mut ns = NullSpace::new(3, 0);
        ns.factor(Mat::<f64>::zeros(0, 3).as_ref(), &[]).unwrap();
        // s = K f: (t, u) = (f_z, f_x, f_y).
        let k = Mat::from_fn(3, 3, |r, c| {
            [[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]][r][c]
        });
        for f0 in [
            [3.0, 4.0, 1.0],
            [-2.0, 0.5, 0.3],
            [0.1, -0.2, 5.0],
            [1.0, 1.0, -3.0],
            [40.0, -30.0, 20.0],
        ] {
            let mut cuts = ConeCuts::new(1, 3, 1);
            cuts.condense(&ns, k.as_ref(), &[0.0; 3]);
            let mut qp = QpProblem::new(3, 0, ROWS);
            for i in 0..3 {
                qp.h_mut()[(i, i)] = 1.0;
                qp.g_mut()[i] = -f0[i];
            }
            let mut backend = DenseBackend::for_problem(&qp, DenseOptions::default());
            let mut z = [0.0; 3];
            let mut solve = |cuts: &mut ConeCuts, qp: &mut QpProblem, z: &mut [f64; 3]| {
                for round in 1..=MAX_ROUNDS {
                    cuts.linearise(0, 0, qp);
                    backend.solve(qp, z).unwrap();
                    if cuts.advance(0, 0, z, &backend.duals().y_in).is_none() {
                        return round;
                    }
                }
                panic!("{f0:?}: no convergence");
            };
            cuts.keep_base(&qp);
            let rounds = solve(&mut cuts, &mut qp, &mut z);
            let want = projection(f0);
            let err = (0..3).map(|i| (z[i] - want[i]).abs()).fold(0.0, f64::max);
            println!("{f0:?}: {rounds} rounds, error {err:.1e}");
            assert!(err <= 1e-9, "{f0:?}: {z:?} against {want:?}");
            assert!(rounds <= 8, "{f0:?}: {rounds} rounds");
            // Started at its own solution, the next solve takes one round.
            assert_eq!(solve(&mut cuts, &mut qp, &mut z), 1, "{f0:?}");
        }
    }
}
