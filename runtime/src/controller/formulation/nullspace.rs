//! The `nullspace` formulation (docs/method.md §3): pseudoinverse + recursive null-space projection,
//! the lecture's baseline beside the QP.
//!
//! Per tick, with `q̈ = v̇` and the task rows of [`TaskRows`] (`J q̈ = rhs`, `rhs = a* + PD − J̇ q̇`):
//!
//! ```text
//! level c (contacts):  J_c = the active contacts' motion rows, stacked;  e_c = −J̇_c q̇
//!                      q̈_c = J_c^† e_c,            N_c = I − J_c^† J_c
//! level k (program):   A_k = J_k N_{k−1}           (the level's tasks' rows, stacked)
//!                      q̈_k = q̈_{k−1} + A_k^† (rhs_k − J_k q̈_{k−1}),   N_k = N_{k−1} − A_k^† A_k
//! wrench:              J_fbᵀ w = M_fb q̈ + n_fb     (minimum-norm least squares over the force
//!                                                  variables of the active contacts)
//! torques:             τ = M_act q̈ + n_act − J_actᵀ w
//! ```
//!
//! With one 6D contact `J_fb` is square and invertible, so `w = J_fb^{−T}(M_fb q̈ + n_fb)` and `τ`
//! is exactly the lecture's formula. With several contacts (both feet) the 6 floating-base rows
//! do not determine the `6 k` wrench components: the minimum-norm solution is taken (any other
//! choice is a contact-force distribution, which is what the QP optimises subject to the cones).
//!
//! Each level works in an orthonormal basis `Z` of the null space left by the levels above
//! (`N = Z Zᵀ`, exact to rounding): `A = J Z = U Σ Vᵀ` (SVD), the update is
//! `q̈ += Z V Σ^† Uᵀ (rhs − J q̈)` and the new basis is `Z V_0`, the right singular vectors whose
//! singular values are below `RANK_TOLERANCE · max(1, σ_max)`. The pseudoinverse is damped on the
//! directions it keeps, `σ^† = σ / (σ² + λ²)` with `λ = DAMPING · max(1, σ_max)` (1e-6): a
//! well-conditioned task is met up to a relative `λ²/σ² ≈ 1e-12`, and the gain along a
//! near-singular direction is bounded by `1/(2λ)` instead of growing without limit. Rank-deficient
//! levels are the rule here (the posture level has more rows than free directions left, a foot
//! pose task repeats an active contact), which is why the null space is carried as an exact basis
//! rather than as a damped projector `I − A^† A`: a damped projector leaves components of order
//! `λ²/σ²` along the higher tasks' rows, and a lower level's pseudoinverse amplifies them back
//! into the higher tasks. Within a level the rows are scaled by `√(multiplier · weight)` (the
//! weighted least-squares meaning of a level; weights matter only when its tasks conflict).
//!
//! Nothing here enforces an inequality: no wrench cone, unilaterality, torque or joint limit. The
//! solution is checked against the same hard rows as the QP's and the violations are reported
//! ([`NullspaceReport`], [`TickInfo::worst_violation`]) instead of failing the tick. The only
//! failure after the state checks is a non-finite torque.
//!
//! Everything is sized in [`Nullspace::new`]; a tick allocates nothing.

use super::super::block::contact::ContactRows;
use super::super::task::TaskRows;
use super::super::{Command, RowRef, StepError, TickInfo};
use super::{Formulation, Tick};
use crate::program::Program;
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::matmul::matmul;
use faer::linalg::svd::{svd, svd_scratch, ComputeSvdVectors};
use faer::{Accum, MatMut, MatRef, Par};

/// Damping `λ / max(1, σ_max)` of every pseudoinverse.
pub const DAMPING: f64 = 1e-6;
/// Singular values below `RANK_TOLERANCE · max(1, σ_max)` count as zero: their directions stay
/// in the null space and get no update.
pub const RANK_TOLERANCE: f64 = 1e-12;

/// How far the last nullspace tick's solution is from the QP's hard constraints (0 = satisfied).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct NullspaceReport {
    /// Largest violation of any hard row (the quantity the QP path rejects above
    /// [`crate::controller::HARD_TOLERANCE`]).
    pub worst: f64,
    /// Where it is.
    pub at: Option<RowRef>,
    /// Largest violation of a linear contact row: unilaterality and normal-force bounds (N),
    /// friction pyramid (N), centre of pressure and yaw torque (N m).
    pub cone: f64,
    /// Largest violation of an exact friction cone `‖f_t‖ ≤ μ f_n` (N).
    pub friction_cone: f64,
    /// Largest excess over a torque limit (N m).
    pub torque: f64,
    /// Largest excess over a joint acceleration bound from the position/velocity limits (rad/s²).
    pub joint_limits: f64,
    /// Residual `‖J_fbᵀ w − (M_fb q̈ + n_fb)‖∞` of the floating-base rows (N, N m): 0 up to
    /// rounding with a 6D contact, the least-squares residual with point contacts only.
    pub floating_base: f64,
    /// Dimension of the null space the lowest level acts in (what the levels above left free).
    pub free: usize,
    /// Levels (contacts included) skipped because their SVD did not converge.
    pub skipped: usize,
}

/// Damped, rank-truncated least squares through a preallocated SVD.
struct Svd {
    /// `U` (`m × min(m, r)`).
    u: Vec<f64>,
    /// `V` (`r × r`).
    v: Vec<f64>,
    /// Singular values.
    s: Vec<f64>,
    /// `Σ^† Uᵀ e`.
    t: Vec<f64>,
    /// Whether column `i` of `V` was kept (not in the null space).
    kept: Vec<bool>,
    mem: MemBuffer,
}

impl Svd {
    /// Buffers for every `m × r` with `m ≤ m_max`, `r ≤ r_max`.
    fn new(m_max: usize, r_max: usize) -> Svd {
        let k = m_max.min(r_max);
        let mut reqs = Vec::with_capacity(m_max * r_max);
        for m in 1..=m_max {
            for r in 1..=r_max {
                reqs.push(svd_scratch::<f64>(
                    m,
                    r,
                    ComputeSvdVectors::Thin,
                    ComputeSvdVectors::Full,
                    Par::Seq,
                    Default::default(),
                ));
            }
        }
        Svd {
            u: vec![0.0; m_max * k],
            v: vec![0.0; r_max * r_max],
            s: vec![0.0; k],
            t: vec![0.0; k],
            kept: vec![false; r_max],
            mem: MemBuffer::new(StackReq::any_of(&reqs)),
        }
    }

    /// `out = V Σ^† Uᵀ e` for `A` (`m × r`, column-major, packed); afterwards `kept[..r]` marks
    /// the columns of `V` outside the null space. `Err` if the SVD does not converge.
    fn solve(
        &mut self,
        a: &[f64],
        m: usize,
        r: usize,
        e: &[f64],
        out: &mut [f64],
    ) -> Result<(), ()> {
        let k = m.min(r);
        out[..r].fill(0.0);
        self.kept[..r].fill(false);
        if k == 0 {
            return Ok(());
        }
        // faer's SVD does not overwrite every entry of the full `V` of a wide matrix: start clean.
        self.u[..m * k].fill(0.0);
        self.v[..r * r].fill(0.0);
        let am = MatRef::from_column_major_slice(&a[..m * r], m, r);
        let u = MatMut::from_column_major_slice_mut(&mut self.u[..m * k], m, k);
        let v = MatMut::from_column_major_slice_mut(&mut self.v[..r * r], r, r);
        let s = faer::diag::DiagMut::from_slice_mut(&mut self.s[..k]);
        svd(
            am,
            s,
            Some(u),
            Some(v),
            Par::Seq,
            MemStack::new(&mut self.mem),
            Default::default(),
        )
        .map_err(|_| ())?;
        let smax = self.s[..k].iter().fold(0.0, |x: f64, y| x.max(*y));
        let scale = smax.max(1.0);
        let (tol, lambda) = (RANK_TOLERANCE * scale, DAMPING * scale);
        for i in 0..k {
            let si = self.s[i];
            self.t[i] = if si > tol {
                self.kept[i] = true;
                let ue: f64 = (0..m).map(|row| self.u[i * m + row] * e[row]).sum();
                ue * si / (si * si + lambda * lambda)
            } else {
                0.0
            };
        }
        for i in 0..k {
            if self.kept[i] {
                let vi = &self.v[i * r..(i + 1) * r];
                for (o, vv) in out[..r].iter_mut().zip(vi) {
                    *o += vv * self.t[i];
                }
            }
        }
        Ok(())
    }
}

/// Preallocated state of the nullspace formulation.
pub(crate) struct Nullspace {
    nv: usize,
    /// Floating-base rows (6, or 0 for a fixed base).
    fb: usize,
    /// Stacked rows of the current level (`m × nv`, column-major, packed).
    jac: Vec<f64>,
    /// Their right-hand side, then the residual `rhs − J q̈`.
    rhs: Vec<f64>,
    /// Orthonormal basis `Z` of the remaining null space (`nv × free`, packed).
    z: Vec<f64>,
    /// The next basis.
    z_next: Vec<f64>,
    /// Columns of `Z`.
    free: usize,
    /// `A = J Z` (`m × free`).
    a: Vec<f64>,
    /// `V Σ^† Uᵀ e` (`free`, or the force variables).
    w: Vec<f64>,
    svd: Svd,
    /// The solution `[q̈ ; w]` in the QP's variable layout.
    x: Vec<f64>,
    /// `B = J_fbᵀ G` over the active contacts' force variables (`fb × d`).
    b: Vec<f64>,
    /// `x` index of each column of `B`.
    bcol: Vec<usize>,
    /// `M_fb q̈ + n_fb`.
    r6: Vec<f64>,
    /// The last tick's report.
    report: NullspaceReport,
}

impl Nullspace {
    /// Sizes every buffer for `program`, whose contacts are `contacts` and whose QP variables
    /// number `n`.
    pub fn new(program: &Program, contacts: &[ContactRows], n: usize) -> Nullspace {
        let model = &program.model;
        let nv = model.nv();
        let fb = if model.root == crate::model::Root::FreeFlyer {
            6
        } else {
            0
        };
        let contact_rows: usize = contacts.iter().map(|c| c.motion_rows).sum();
        let level_rows = program
            .levels
            .iter()
            .map(|l| {
                l.tasks
                    .iter()
                    .map(|&(t, _)| program.tasks[t].rows())
                    .sum::<usize>()
            })
            .max()
            .unwrap_or(0);
        let m = contact_rows.max(level_rows).max(fb).max(1);
        let d: usize = contacts.iter().map(|c| c.d).sum();
        let r = nv.max(d);
        Nullspace {
            nv,
            fb,
            jac: vec![0.0; m * nv],
            rhs: vec![0.0; m],
            z: vec![0.0; nv * nv],
            z_next: vec![0.0; nv * nv],
            free: nv,
            a: vec![0.0; m * r],
            w: vec![0.0; r],
            svd: Svd::new(m, r),
            x: vec![0.0; n],
            b: vec![0.0; fb * d],
            bcol: Vec::with_capacity(d),
            r6: vec![0.0; fb],
            report: NullspaceReport::default(),
        }
    }

    /// Adds the `m` rows in `jac`/`rhs` as the next priority level: `q̈ += Z V Σ^† Uᵀ (rhs − J q̈)`
    /// and, unless `last`, `Z ← Z V_0`.
    fn level(&mut self, m: usize, last: bool) {
        let (nv, r) = (self.nv, self.free);
        if m == 0 || r == 0 {
            return;
        }
        for col in 0..nv {
            let xc = self.x[col];
            if xc != 0.0 {
                for row in 0..m {
                    self.rhs[row] -= self.jac[col * m + row] * xc;
                }
            }
        }
        let j = MatRef::from_column_major_slice(&self.jac[..m * nv], m, nv);
        let z = MatRef::from_column_major_slice(&self.z[..nv * r], nv, r);
        let a = MatMut::from_column_major_slice_mut(&mut self.a[..m * r], m, r);
        matmul(a, Accum::Replace, j, z, 1.0, Par::Seq);
        if self
            .svd
            .solve(&self.a, m, r, &self.rhs[..m], &mut self.w)
            .is_err()
        {
            self.report.skipped += 1;
            return;
        }
        // q̈ += Z w.
        for c in 0..r {
            let wc = self.w[c];
            if wc != 0.0 {
                for (x, zz) in self.x[..nv].iter_mut().zip(&self.z[c * nv..(c + 1) * nv]) {
                    *x += zz * wc;
                }
            }
        }
        if last {
            return;
        }
        // Z ← Z V_0 (the directions the level left free).
        let mut next = 0;
        for c in 0..r {
            if self.svd.kept[c] {
                continue;
            }
            let vc = &self.svd.v[c * r..(c + 1) * r];
            let out = &mut self.z_next[next * nv..(next + 1) * nv];
            out.fill(0.0);
            for (k, &vk) in vc.iter().enumerate() {
                if vk != 0.0 {
                    for (o, zz) in out.iter_mut().zip(&self.z[k * nv..(k + 1) * nv]) {
                        *o += zz * vk;
                    }
                }
            }
            next += 1;
        }
        std::mem::swap(&mut self.z, &mut self.z_next);
        self.free = next;
    }

    /// `q̈` through the contact level and every program level, into `x[..nv]`.
    fn accelerations(&mut self, c: &Tick<'_>) {
        let nv = self.nv;
        self.z.fill(0.0);
        for i in 0..nv {
            self.z[i * nv + i] = 1.0;
        }
        self.free = nv;
        self.x.fill(0.0);
        let levels = &c.program.levels;
        // Contacts: their motion rows, stacked.
        let active = |ci: usize| c.state.contacts[ci].active;
        let contacts = &c.plan.contacts;
        let mc: usize = (0..contacts.len())
            .filter(|&ci| active(ci))
            .map(|ci| contacts[ci].motion_rows)
            .sum();
        let mut m = 0;
        for (ci, k) in contacts.iter().enumerate() {
            if !active(ci) {
                continue;
            }
            let r0 = c.plan.rows.contact_eq[ci];
            for r in 0..k.motion_rows {
                for col in 0..nv {
                    self.jac[col * mc + m] = c.ws.cjac[ci][6 * col + r];
                }
                self.rhs[m] = c.ws.hard.b()[r0 + r];
                m += 1;
            }
        }
        self.level(mc, levels.is_empty());
        for (k, level) in levels.iter().enumerate() {
            let rows: usize = level
                .tasks
                .iter()
                .map(|&(t, _)| c.program.tasks[t].rows())
                .sum();
            let mut m = 0;
            for &(t, mult) in &level.tasks {
                let tp = &c.program.tasks[t];
                let task: &TaskRows = &c.ws.tasks[t];
                for r in 0..task.dim() {
                    if !tp.mask[r] {
                        continue;
                    }
                    let w = (mult * tp.weight[r]).max(0.0).sqrt();
                    for col in 0..nv {
                        self.jac[col * rows + m] = w * task.j(r, col);
                    }
                    self.rhs[m] = w * task.rhs(r);
                    m += 1;
                }
            }
            self.level(rows, k + 1 == levels.len());
        }
        self.report.free = self.free;
    }

    /// The minimum-norm force variables of the active contacts that satisfy the floating-base
    /// rows (least squares if they cannot), into `x[nv..]`; returns the residual of those rows.
    fn wrench(&mut self, c: &Tick<'_>) -> f64 {
        let nv = self.nv;
        let fb = self.fb;
        self.x[nv..].fill(0.0);
        if fb == 0 {
            return 0.0;
        }
        let data = &c.ws.data;
        for r in 0..fb {
            let mut s = data.nonlinear[r];
            for col in 0..nv {
                s += data.mass_matrix[col * nv + r] * self.x[col];
            }
            self.r6[r] = s;
        }
        self.bcol.clear();
        for (ci, k) in c.plan.contacts.iter().enumerate() {
            if !c.state.contacts[ci].active {
                continue;
            }
            for f in 0..k.d {
                let col = self.bcol.len();
                for r in 0..fb {
                    self.b[col * fb + r] = c.ws.kmat[ci][r * k.d + f];
                }
                self.bcol.push(k.offset + f);
            }
        }
        let d = self.bcol.len();
        if d > 0
            && self
                .svd
                .solve(&self.b, fb, d, &self.r6, &mut self.w)
                .is_err()
        {
            self.report.skipped += 1;
            self.w[..d].fill(0.0);
        }
        for (k, &xi) in self.bcol.iter().enumerate() {
            self.x[xi] = self.w[k];
        }
        let mut worst: f64 = 0.0;
        for r in 0..fb {
            let s: f64 = (0..d).map(|k| self.b[k * fb + r] * self.w[k]).sum();
            worst = worst.max((s - self.r6[r]).abs());
        }
        worst
    }
}

impl Formulation for Nullspace {
    fn step(&mut self, tick: Tick<'_>, cmd: &mut Command) -> Result<TickInfo, StepError> {
        self.report.skipped = 0;
        self.accelerations(&tick);
        let floating_base = self.wrench(&tick);
        // Checks x against the hard rows, fills the report and the command.
        let (program, plan, ws) = (tick.program, tick.plan, tick.ws);
        let (worst, at) = ws.violation(&self.x);
        let (cx, kx) = ws.checked();
        let rows = &plan.rows;
        let (l, u) = (ws.hard.l(), ws.hard.u());
        let excess = |i: usize| (l[i] - cx[i]).max(cx[i] - u[i]).max(0.0);
        let nj = program.model.nj();
        let mut report = NullspaceReport {
            worst,
            at: at.map(|c| rows.locate(c, &[])),
            floating_base,
            free: self.report.free,
            skipped: self.report.skipped,
            ..NullspaceReport::default()
        };
        for i in 0..rows.torque {
            report.cone = report.cone.max(excess(i));
        }
        for i in rows.torque..rows.torque + nj {
            report.torque = report.torque.max(excess(i));
        }
        if let Some(r0) = rows.joint_limits {
            for i in r0..r0 + nj {
                report.joint_limits = report.joint_limits.max(excess(i));
            }
        }
        for k in 0..rows.cone_dims.len() {
            let r = &kx[3 * k..3 * k + 3];
            let v = (r[1] * r[1] + r[2] * r[2]).sqrt() - r[0];
            report.friction_cone = report.friction_cone.max(v.max(0.0));
        }
        self.report = report;
        ws.write_command(program, plan, &self.x, cmd)?;
        Ok(TickInfo {
            levels: program.levels.len(),
            worst_violation: worst,
            ..TickInfo::default()
        })
    }

    fn nullspace_report(&self) -> Option<&NullspaceReport> {
        Some(&self.report)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A full-row-rank `A` (3 × 5): `A out = e` and `out` orthogonal to the null directions.
    #[test]
    fn svd_solve_is_the_minimum_norm_solution() {
        // One buffer reused across shapes, as in a tick.
        let mut svd = Svd::new(40, 40);
        for (m, r) in [(3, 5), (6, 38), (3, 32), (3, 29), (32, 26), (6, 12), (3, 5)] {
            check(&mut svd, m, r);
        }
    }

    fn check(svd: &mut Svd, m: usize, r: usize) {
        let a: Vec<f64> = (0..m * r)
            .map(|i| ((i * i) as f64 * 0.37 + 1.0).sin())
            .collect();
        let e: Vec<f64> = (0..m).map(|i| (i as f64 * 1.3).cos()).collect();
        let mut out = vec![0.0; r];
        svd.solve(&a, m, r, &e, &mut out).unwrap();
        for row in 0..m {
            let s: f64 = (0..r).map(|c| a[c * m + row] * out[c]).sum();
            assert!(
                m > r || (s - e[row]).abs() < 1e-10,
                "{m}×{r} row {row}: {s} vs {}",
                e[row]
            );
        }
        for c in 0..r {
            if !svd.kept[c] {
                let d: f64 = (0..r).map(|k| svd.v[c * r + k] * out[k]).sum();
                assert!(d.abs() < 1e-12, "component along null direction {c}: {d}");
            }
        }
        assert_eq!(svd.kept[..r].iter().filter(|k| **k).count(), m.min(r));
        // The other columns of V span the null space of A, orthonormally.
        for c in 0..r {
            for row in 0..m {
                let av: f64 = (0..r).map(|k| a[k * m + row] * svd.v[c * r + k]).sum();
                assert!(
                    svd.kept[c] || av.abs() < 1e-12,
                    "{m}×{r}: A v_{c} = {av} (row {row})"
                );
            }
            for c2 in 0..r {
                let d: f64 = (0..r).map(|k| svd.v[c * r + k] * svd.v[c2 * r + k]).sum();
                let want = if c == c2 { 1.0 } else { 0.0 };
                assert!((d - want).abs() < 1e-12, "{m}×{r}: v_{c} · v_{c2} = {d}");
            }
        }
    }
}
