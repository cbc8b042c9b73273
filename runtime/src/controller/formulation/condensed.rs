//! Null-space condensation of the hard equalities (docs/method.md §5, dynamics and contact rows).
//!
//! The floating-base rows of the dynamics and the contact rows `E x = e` hold in every level, so
//! they are eliminated once per tick instead of being handed to the solver: with the Householder
//! QR `Eᵀ = Q [R; 0]`, every solution is `x = x_p + Z z` where `x_p = Q [R⁻ᵀ e; 0]` and
//! `Z = Q [0; I]` (orthonormal, `E Z = 0`). A level's QP then has `n − m` variables, no hard
//! equality and the same inequality rows, `C Z z ∈ [l − C x_p, u − C x_p]`; its Hessian is
//! `Zᵀ H Z`, formed from the weighted task rows `(J Z)` rather than from `H` itself.
//!
//! The inequality rows over `z` are written by the same block code as the full ones
//! ([`crate::controller::block`], through [`Param`] with `M = Z`); a task row's condensed row is
//! its row times `Z`, whatever its kind. All storage is sized in [`NullSpace::new`] and
//! [`CondensedQp::new`]; a tick allocates nothing.

use super::super::block::contact::eliminated;
use super::super::block::{self, epigraph, Basis, IneqRows, Param};
use super::super::load::{level_row_count, level_rows, Loads, RowView};
use super::super::{Command, Plan, StepError, TickInfo, MIN_REGULARIZATION};
use super::cones::{self, ConeCuts};
use super::levels::{self, Level};
use super::{Formulation, Tick};
use crate::program::Program;
use crate::qp::kernels::{
    axpy, copy, dot, gemm_lower, gemm_over, gemv_n, householder_qr, sparse_rows_times, transpose,
    wy_triangle, SparseRows,
};
use crate::qp::{col_slice_mut, ConstraintRef, Numerical, QpError, QpProblem};
use faer::{Mat, MatRef};

/// The null-space basis of `m` hard equality rows over `n` variables, refreshed every tick.
///
/// The QR is our own unblocked Householder loop on the column-major dot and axpy kernels: at
/// these sizes (`n ≈ 50`, `m ≈ 18`) faer's blocked QR and Householder application spend several
/// times more in dispatch than in arithmetic. `Z` is formed in one product through the compact
/// WY form `Q = I − V T Vᵀ`: `Z = [0; I] − V (V₂ Tᵀ)ᵀ`, `V₂` the rows of `V` below `m` (the
/// gemm kernel takes its right operand with any strides, so no transposed copy is made).
pub(crate) struct NullSpace {
    n: usize,
    m: usize,
    /// `Eᵀ` (`n × m`), overwritten by `R` (upper triangle) and the Householder vectors below.
    qr: Mat<f64>,
    /// Householder scalars `τ_i` (`H_i = I − τ_i v_i v_iᵀ`).
    tau: Vec<f64>,
    /// The Householder vectors `V` (`n × m`, unit diagonal, zero above).
    v: Mat<f64>,
    /// The triangular factor `T` of `Q = H_0 ⋯ H_{m−1} = I − V T Vᵀ`.
    t: Mat<f64>,
    /// `V₂ Tᵀ` (`(n − m) × m`).
    tvt: Mat<f64>,
    /// `Z` (`n × (n − m)`), orthonormal, `E Z = 0`.
    z: Mat<f64>,
    /// `Zᵀ` (`(n − m) × n`): its columns are the rows of `Z`, contiguous for row combinations.
    zt: Mat<f64>,
    /// Particular solution `x_p` (minimum norm) of `E x = e`.
    xp: Vec<f64>,
    /// Scratch of length `m`.
    y: Vec<f64>,
    y2: Vec<f64>,
}

impl NullSpace {
    /// Storage for `m ≤ n` equality rows over `n` variables.
    pub fn new(n: usize, m: usize) -> NullSpace {
        let nz = n - m;
        NullSpace {
            n,
            m,
            qr: Mat::zeros(n, m),
            tau: vec![0.0; m],
            v: Mat::zeros(n, m),
            t: Mat::zeros(m, m),
            tvt: Mat::zeros(nz, m),
            z: Mat::zeros(n, nz),
            zt: Mat::zeros(nz, n),
            xp: vec![0.0; n],
            y: vec![0.0; m],
            y2: vec![0.0; m],
        }
    }

    /// Dimension `n − m` of the null space.
    pub fn nz(&self) -> usize {
        self.n - self.m
    }

    /// Factors `E` (`m × n`) and forms `x_p` and `Z` for `E x = e`. Fails with the first row of
    /// `E` that is (numerically) a combination of the rows before it.
    pub fn factor(&mut self, e_mat: MatRef<'_, f64>, e: &[f64]) -> Result<(), usize> {
        let (n, m) = (self.n, self.m);
        transpose(e_mat, self.qr.as_mut());
        let mut scale = 0.0_f64;
        for i in 0..m {
            scale = scale.max(dot(col(&self.qr, i), col(&self.qr, i)));
        }
        let tol = 1e-12 * scale.sqrt().max(1.0);
        householder_qr(self.qr.as_mut(), &mut self.tau, tol)?;
        // V explicit (unit diagonal, zeros above) and the WY triangle T.
        for i in 0..m {
            let src = col(&self.qr, i);
            let dst = col_slice_mut(self.v.as_mut(), i);
            dst[..i].fill(0.0);
            dst[i] = 1.0;
            dst[i + 1..].copy_from_slice(&src[i + 1..]);
        }
        wy_triangle(self.v.as_ref(), &self.tau, self.t.as_mut(), &mut self.y);
        // x_p = Q [y; 0] with Rᵀ y = e (forward substitution on the transposed triangle).
        for i in 0..m {
            let r = col(&self.qr, i);
            let s = e[i] - dot(&r[..i], &self.y[..i]);
            self.y[i] = s / r[i];
        }
        // Q [y; 0] = [y; 0] − V T (V₁ᵀ y), V₁ the top m × m block of V.
        for k in 0..m {
            self.y2[k] = dot(&col(&self.v, k)[k..m], &self.y[k..m]);
        }
        for r in 0..m {
            let mut s = 0.0;
            for k in r..m {
                s += self.t[(r, k)] * self.y2[k];
            }
            self.y2[r] = s;
        }
        self.xp[..m].copy_from_slice(&self.y);
        self.xp[m..].fill(0.0);
        for k in 0..m {
            axpy(-self.y2[k], col(&self.v, k), &mut self.xp);
        }
        // Z = [0; I] − V (V₂ Tᵀ)ᵀ.
        let v2 = self.v.as_ref().subrows(m, n - m);
        gemm_over(self.tvt.as_mut(), v2, self.t.as_ref().transpose(), 1.0);
        gemm_over(
            self.z.as_mut(),
            self.v.as_ref(),
            self.tvt.as_ref().transpose(),
            -1.0,
        );
        for j in 0..n - m {
            self.z[(m + j, j)] += 1.0;
        }
        transpose(self.z.as_ref(), self.zt.as_mut());
        Ok(())
    }

    /// The basis `Z` (`n × (n − m)`).
    pub fn z(&self) -> MatRef<'_, f64> {
        self.z.as_ref()
    }

    /// `Zᵀ` (`(n − m) × n`).
    pub fn zt(&self) -> MatRef<'_, f64> {
        self.zt.as_ref()
    }

    /// Row `i` of `Z` (contiguous).
    #[inline]
    pub fn z_row(&self, i: usize) -> &[f64] {
        col(&self.zt, i)
    }

    /// The particular solution `x_p`.
    pub fn xp(&self) -> &[f64] {
        &self.xp
    }

    /// `x = x_p + Z z`.
    pub fn expand(&self, z: &[f64], x: &mut [f64]) {
        x.copy_from_slice(&self.xp);
        for (j, &zj) in z.iter().enumerate() {
            axpy(zj, col(&self.z, j), x);
        }
    }
}

/// Column `j` of a column-major matrix.
#[inline(always)]
pub(crate) fn col(m: &Mat<f64>, j: usize) -> &[f64] {
    m.col(j)
        .try_as_col_major()
        .expect("column-major")
        .as_slice()
}

/// The dense formulation: per tick the hard equalities are eliminated once, then every level
/// solves a QP over `z` (sized once).
pub(crate) struct CondensedQp {
    /// `x = x_p + Z z`.
    ns: NullSpace,
    /// `T Z` (`nj × nz`) and its transpose: the torques' dependence on `z`.
    tz: Mat<f64>,
    tzt: Mat<f64>,
    /// `T x_p + n_a`: the torques at `z = 0`.
    txp: Vec<f64>,
    /// `Zᵀ D Z + ε_τ (T Z)ᵀ (T Z)`: the Hessian part common to all levels.
    h: Mat<f64>,
    /// `Zᵀ D x_p + ε_τ (T Z)ᵀ (T x_p + n_a)`: the common linear part.
    g: Vec<f64>,
    /// `C Z` (`m_in × nz`).
    cz: Mat<f64>,
    /// Scratch for blocks of `(C Z)ᵀ` (`nz × m_in`).
    czt: Mat<f64>,
    /// `l − C x_p` and `u − C x_p`.
    lz: Vec<f64>,
    uz: Vec<f64>,
    /// A level's weighted task rows times `Z`, transposed (`nz × rows`).
    yt: Mat<f64>,
    /// Their weighted residuals at `x_p`.
    yr: Vec<f64>,
    /// One row times `Z`.
    jz: Vec<f64>,
    /// The contacts' wrench-cost rows times `Z`, transposed (`nz × Σ rows`), eq. (5.2).
    ct: Mat<f64>,
    /// Their values at `x_p`.
    cr: Vec<f64>,
    /// Scratch: the row lists of the sparse `T`.
    sparse: SparseRows,
    /// The exact friction cones' rows over `z` and their linearisations (their cut rows follow
    /// the `m_in` linear rows in every level's QP).
    cones: ConeCuts,
    levels: Vec<Level>,
}

/// `out = s · a Z` for the objective row `a` (a torque row is a row of `T Z`, already formed),
/// and in the same pass over the row's support `(a · x, ‖a‖²)`.
fn row_times_z(
    ns: &NullSpace,
    tzt: &Mat<f64>,
    row: &RowView<'_>,
    s: f64,
    x: &[f64],
    out: &mut [f64],
) -> (f64, f64) {
    let (mut ax, mut a2) = (0.0, 0.0);
    let torque = row.torque_joint();
    match torque {
        Some(j) => {
            for (o, &v) in out.iter_mut().zip(col(tzt, j)) {
                *o = s * v;
            }
        }
        None => out.fill(0.0),
    }
    for &c in row.support {
        let a = row.a(c);
        if a != 0.0 {
            if torque.is_none() {
                axpy(s * a, ns.z_row(c), out);
            }
            ax += a * x[c];
            a2 += a * a;
        }
    }
    (ax, a2)
}

impl CondensedQp {
    /// Storage for `program` laid out by `plan`.
    pub fn new(program: &Program, plan: &Plan, loads: &Loads) -> CondensedQp {
        let (n, m, nj, m_in) = (plan.n, plan.rows.eq, program.model.nj(), plan.rows.ineq);
        let rows = (0..program.levels.len())
            .map(|k| level_row_count(program, k))
            .max()
            .unwrap_or(0);
        let nz = n - m;
        let cost_rows: usize = plan.contacts.iter().map(|c| c.cost.rows).sum();
        let nc = plan.rows.cone_dims.len();
        CondensedQp {
            ns: NullSpace::new(n, m),
            tz: Mat::zeros(nj, nz),
            tzt: Mat::zeros(nz, nj),
            txp: vec![0.0; nj],
            h: Mat::zeros(nz, nz),
            g: vec![0.0; nz],
            cz: Mat::zeros(m_in, nz),
            czt: Mat::zeros(nz, m_in),
            lz: vec![0.0; m_in],
            uz: vec![0.0; m_in],
            yt: Mat::zeros(nz, rows),
            yr: vec![0.0; rows],
            jz: vec![0.0; nz],
            ct: Mat::zeros(nz, cost_rows),
            cr: vec![0.0; cost_rows],
            sparse: SparseRows::new(nj, n),
            cones: ConeCuts::new(nc, nz, program.levels.len()),
            levels: levels::build(program, plan, loads, nz, |inherited| {
                QpProblem::new(nz, inherited, m_in + cones::ROWS * nc)
            }),
        }
    }

    /// Eliminates the hard equalities and condenses what every level shares: the torque map,
    /// the regularisation and the inequality rows. Fails with a dependent row.
    fn condense_hard(&mut self, tick: &Tick<'_>) -> Result<(), usize> {
        let (program, ws) = (tick.program, &*tick.ws);
        let hard = &ws.hard;
        self.ns.factor(hard.a(), hard.b())?;
        let model = &program.model;
        let lim = &program.limits;
        let (n, nj, nv) = (hard.n(), model.nj(), model.nv());
        let nw = n - nv;
        let ns = &self.ns;
        let (zt, xp) = (ns.zt(), ns.xp());
        // Torques τ = T x + n_a = (T Z) z + (T x_p + n_a). T is sparse (a foot's forces act on
        // its leg, the mass matrix follows the tree): (T Z)ᵀ is formed from its non-zeros.
        let tm = MatRef::from_column_major_slice(&ws.tmat, nj, n);
        sparse_rows_times(self.tzt.as_mut(), tm, zt, &mut self.sparse);
        transpose(self.tzt.as_ref(), self.tz.as_mut());
        self.txp.copy_from_slice(ws.na(program));
        gemv_n(&mut self.txp, tm, xp, 1.0);
        // Zᵀ D Z with D = diag(d_v on v̇, d_w on w) and Zᵀ Z = I: d_v I + (d_w − d_v) Z_wᵀ Z_w.
        let reg = |r: f64| r.max(MIN_REGULARIZATION);
        let (dv, dw) = (reg(lim.reg_acceleration), reg(lim.reg_wrench));
        self.h.fill(0.0);
        for i in 0..ns.nz() {
            self.h[(i, i)] = dv;
        }
        if nw > 0 && dw != dv {
            let zwt = zt.subcols(nv, nw);
            gemm_lower(self.h.as_mut(), zwt, zwt.transpose(), dw - dv);
        }
        let et = lim.reg_torque;
        if et > 0.0 {
            let tzt = self.tzt.as_ref();
            gemm_lower(self.h.as_mut(), tzt, tzt.transpose(), et);
        }
        // Zᵀ D x_p = (d_w − d_v) Z_wᵀ x_p,w: x_p, the minimum-norm solution, is orthogonal to
        // the null space (Zᵀ x_p = 0).
        self.g.fill(0.0);
        gemv_n(&mut self.g, zt.subcols(nv, nw), &xp[nv..], dw - dv);
        if et > 0.0 {
            gemv_n(&mut self.g, self.tzt.as_ref(), &self.txp, et);
        }
        // The contacts' wrench regularisation, eq. (5.2): rows S_i Z_i and their values S_i x_p,i
        // (added to the lowest level only, see `contact_cost`).
        let mut p = 0;
        for (c, &sc) in tick.plan.contacts.iter().zip(&ws.cost_scale) {
            for k in 0..c.cost.rows {
                let out = col_slice_mut(self.ct.as_mut(), p);
                out.fill(0.0);
                for (j, &s) in c.cost.row(k).iter().enumerate() {
                    if s != 0.0 {
                        axpy(sc * s, ns.z_row(c.offset + j), out);
                    }
                }
                self.cr[p] = sc * c.cost.apply(k, &xp[c.offset..c.offset + c.d]);
                p += 1;
            }
        }
        // The inequality blocks over z: C Z and the bounds shifted by C x_p.
        let p = Param {
            basis: Basis::Null(&self.ns),
            tm: self.tz.as_ref(),
            tau0: &self.txp,
        };
        let mut out = IneqRows {
            c: self.cz.as_mut(),
            l: &mut self.lz,
            u: &mut self.uz,
        };
        block::fill_inequalities(
            program,
            tick.plan,
            tick.state,
            &ws.loads,
            tick.q,
            tick.v,
            &p,
            &mut out,
            &mut self.czt,
        );
        if self.cones.count() > 0 {
            self.cones.condense(&self.ns, hard.cone_k(), hard.cone_d());
        }
        Ok(())
    }

    /// Level `k`'s condensed QP over `z`: its tasks `Σ w ‖J (x_p + Z z) − rhs‖²` on top of the
    /// shared part, the rows inherited from higher levels `J Z z = J (x*_{k−1} − x_p)`, and the
    /// condensed inequalities.
    fn assemble_level(&mut self, tick: &Tick<'_>, k: usize) {
        let (program, ws) = (tick.program, &*tick.ws);
        let lowest = k + 1 == self.levels.len();
        let (before, rest) = self.levels.split_at_mut(k);
        let level = &mut rest[0];
        let xp = self.ns.xp();
        let na = ws.na(program);
        let view = |src| RowView::new(src, &ws.tasks, &ws.loads, &ws.tmat, na);
        let mut p = 0;
        for (src, w) in level_rows(program, &ws.loads, k) {
            let row = view(src);
            let s = w.max(0.0).sqrt();
            let (ax, _) = row_times_z(
                &self.ns,
                &self.tzt,
                &row,
                s,
                xp,
                col_slice_mut(self.yt.as_mut(), p),
            );
            self.yr[p] = s * (ax - row.b());
            p += 1;
        }
        let qp = &mut level.qp;
        {
            // H = shared + Yᵀ Y (Y = the weighted task rows times Z).
            let yt = self.yt.as_ref().subcols(0, p);
            let mut h = qp.h_mut();
            copy(self.h.as_ref(), h.as_mut());
            gemm_lower(h.as_mut(), yt, yt.transpose(), 1.0);
            if lowest && !self.cr.is_empty() {
                let ct = self.ct.as_ref();
                gemm_lower(h, ct, ct.transpose(), 1.0);
            }
        }
        {
            let g = qp.g_mut();
            g.copy_from_slice(&self.g);
            gemv_n(g, self.yt.as_ref().subcols(0, p), &self.yr[..p], 1.0);
            if lowest && !self.cr.is_empty() {
                gemv_n(g, self.ct.as_ref(), &self.cr, 1.0);
            }
        }
        if k > 0 {
            let prev = &before[k - 1].x;
            for (i, &src) in level.inherited.iter().enumerate() {
                let row = view(src);
                let (axp, full) = row_times_z(&self.ns, &self.tzt, &row, 1.0, xp, &mut self.jz);
                // A row the hard equalities already fix (a pose task on a foot in contact)
                // leaves only rounding noise: keep it out of the active set.
                let fixed = eliminated(&mut self.jz, full);
                let mut a = qp.a_mut();
                for (j, &v) in self.jz.iter().enumerate() {
                    a[(i, j)] = v;
                }
                let b = row.dot(prev) - axp;
                qp.b_mut()[i] = if fixed { 0.0 } else { b };
            }
        }
        let m_in = self.lz.len();
        copy(self.cz.as_ref(), qp.c_mut().subrows_mut(0, m_in));
        let (l, u) = qp.bounds_mut();
        let (l, u) = (&mut l[..m_in], &mut u[..m_in]);
        l.copy_from_slice(&self.lz);
        u.copy_from_slice(&self.uz);
        epigraph::relax(&tick.plan.rows, &ws.loads, k, l, u);
    }

    /// Solves level `k`'s assembled QP into `z`; with exact cones, in rounds of cuts and
    /// curvature (see [`cones`]) until the conic problem is solved.
    fn solve_level(&mut self, k: usize, plan: &Plan, info: &mut TickInfo) -> Result<(), StepError> {
        let level = &mut self.levels[k];
        if self.cones.count() == 0 {
            return solve_once(level, k, plan, info);
        }
        let first = self.lz.len();
        self.cones.keep_base(&level.qp);
        let mut worst = 0;
        for _ in 0..cones::MAX_ROUNDS {
            self.cones.linearise(k, first, &mut level.qp);
            solve_once(level, k, plan, info)?;
            info.cone_rounds += 1;
            match self.cones.advance(k, first, &level.z, level.y_in()) {
                None => return Ok(()),
                Some(c) => worst = c,
            }
        }
        Err(cones::not_converged(k, worst, plan))
    }
}

/// One solve of `level`'s QP, counted into `info`.
fn solve_once(
    level: &mut Level,
    k: usize,
    plan: &Plan,
    info: &mut TickInfo,
) -> Result<(), StepError> {
    let ts = std::time::Instant::now();
    let result = level.solve(k, true, plan);
    info.solve_time += ts.elapsed().as_secs_f64();
    let si = result?;
    info.iterations += si.iterations;
    info.active = si.active_set_size;
    Ok(())
}

impl Formulation for CondensedQp {
    fn step(&mut self, tick: Tick<'_>, cmd: &mut Command) -> Result<TickInfo, StepError> {
        let plan = tick.plan;
        self.condense_hard(&tick).map_err(|row| StepError::Solver {
            level: 0,
            error: QpError::Numerical(Numerical::Solver(
                "the hard equality rows are linearly dependent",
            )),
            culprit: Some(plan.rows.locate(ConstraintRef::Eq(row), &[])),
        })?;
        let mut info = TickInfo::default();
        for k in 0..self.levels.len() {
            self.assemble_level(&tick, k);
            if let Err(e) = self.solve_level(k, plan, &mut info) {
                self.cones.reset();
                return Err(e);
            }
            info.levels += 1;
            let level = &mut self.levels[k];
            self.ns.expand(&level.z, &mut level.x);
        }
        let x = &self.levels[self.levels.len() - 1].x;
        info.worst_violation = tick.ws.accept(tick.program, plan, x, cmd)?;
        Ok(info)
    }

    fn level_problem(&self, k: usize) -> Option<&QpProblem> {
        self.levels.get(k).map(|l| &l.qp)
    }

    fn level_solution(&self, k: usize) -> Option<&[f64]> {
        self.levels.get(k).map(|l| &l.z[..])
    }

    fn full_problem(&self, parts: super::full::Parts<'_>, k: usize) -> Option<QpProblem> {
        let prev = k.checked_sub(1).map(|j| &self.levels[j].x[..]);
        Some(super::full::rebuild(
            parts,
            &self.levels[k].inherited,
            prev,
            k,
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn basis_spans_the_null_space_and_solves_the_rows() {
        let (n, m) = (9, 4);
        let e = Mat::from_fn(m, n, |i, j| {
            ((i * 7 + j * 3) % 5) as f64 - 1.5 + (i == j) as u8 as f64
        });
        let rhs = [1.0, -2.0, 0.5, 3.0];
        let mut ns = NullSpace::new(n, m);
        ns.factor(e.as_ref(), &rhs).unwrap();
        let z = ns.z();
        let ez = &e * z;
        assert!(ez.norm_max() < 1e-13);
        let ztz = z.transpose() * z;
        for i in 0..n - m {
            for j in 0..n - m {
                let want = if i == j { 1.0 } else { 0.0 };
                assert!((ztz[(i, j)] - want).abs() < 1e-13);
            }
        }
        let zv = [0.3, -0.7, 1.1, 0.2, -0.4];
        let mut x = vec![0.0; n];
        ns.expand(&zv, &mut x);
        for i in 0..m {
            let r: f64 = (0..n).map(|j| e[(i, j)] * x[j]).sum();
            assert!((r - rhs[i]).abs() < 1e-12);
        }
    }

    #[test]
    fn dependent_rows_are_reported() {
        let (n, m) = (6, 3);
        let mut e = Mat::from_fn(m, n, |i, j| (i + 2 * j) as f64 + (i * j) as f64 * 0.5);
        for j in 0..n {
            e[(2, j)] = e[(0, j)] - 2.0 * e[(1, j)];
        }
        let mut ns = NullSpace::new(n, m);
        assert_eq!(ns.factor(e.as_ref(), &[1.0, 2.0, 3.0]), Err(2));
    }
}
