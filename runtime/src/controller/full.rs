//! The full QP of a level over `x = [v̇ ; w]`: what the conic backend solves (exact cones, test
//! oracle, fallback), and what [`Controller::full_problem`] shows for diagnostics.

use super::condense::relax_epigraph;
use super::load::{level_rows, Loads, RowSrc, RowView};
use super::task::TaskRows;
use super::{Controller, MIN_REGULARIZATION};
use crate::program::Program;
use crate::qp::QpProblem;

impl Controller {
    /// Level `k`'s full QP: the hard rows, the rows inherited from higher levels (their optimum
    /// `x*_{k−1}`) and the level's objective.
    pub(super) fn assemble_full_level(&mut self, k: usize) {
        let (before, rest) = self.levels.split_at_mut(k);
        let level = &mut rest[0];
        let obj = Objective {
            program: &self.program,
            tasks: &self.tasks,
            loads: &self.loads,
            tmat: &self.tmat,
            nonlinear: &self.data.nonlinear,
            n: self.n,
        };
        copy_hard_rows(&self.hard, &mut level.qp, self.rows.eq);
        {
            let (l, u) = level.qp.bounds_mut();
            relax_epigraph(&self.rows, &self.loads, k, l, u);
        }
        if k > 0 {
            obj.fill_inherited(
                self.rows.eq,
                &level.inherited,
                &before[k - 1].x,
                &mut level.qp,
            );
        }
        obj.fill(k, &self.tt, &mut level.qp);
    }

    fn objective(&self) -> Objective<'_> {
        Objective {
            program: &self.program,
            tasks: &self.tasks,
            loads: &self.loads,
            tmat: &self.tmat,
            nonlinear: &self.data.nonlinear,
            n: self.n,
        }
    }

    /// Level `k`'s full QP as assembled from the last tick's data, whatever the backend (for
    /// tests and diagnostics; allocates).
    pub fn full_problem(&self, k: usize) -> QpProblem {
        let n = self.n;
        let nj = self.program.model.nj();
        let level = &self.levels[k];
        let mut qp = QpProblem::with_cones(
            n,
            self.rows.eq + level.inherited.len(),
            self.rows.ineq,
            self.hard.cone_dims(),
        );
        copy_hard_rows(&self.hard, &mut qp, self.rows.eq);
        {
            let (l, u) = qp.bounds_mut();
            relax_epigraph(&self.rows, &self.loads, k, l, u);
        }
        if k > 0 {
            self.objective().fill_inherited(
                self.rows.eq,
                &level.inherited,
                &self.levels[k - 1].x,
                &mut qp,
            );
        }
        let mut tt = vec![0.0; n * n];
        let t = faer::MatRef::from_column_major_slice(&self.tmat, nj, n);
        faer::linalg::matmul::matmul(
            faer::MatMut::from_column_major_slice_mut(&mut tt, n, n),
            faer::Accum::Replace,
            t.transpose(),
            t,
            1.0,
            faer::Par::Seq,
        );
        self.objective().fill(k, &tt, &mut qp);
        qp
    }
}

/// What a level's full objective reads.
struct Objective<'a> {
    program: &'a Program,
    tasks: &'a [TaskRows],
    loads: &'a Loads,
    tmat: &'a [f64],
    nonlinear: &'a [f64],
    n: usize,
}

impl Objective<'_> {
    /// The objective row of `src`.
    fn row(&self, src: RowSrc) -> RowView<'_> {
        let model = &self.program.model;
        let (nj, bnv) = (model.nj(), model.base_nv());
        RowView::new(
            src,
            self.tasks,
            self.loads,
            self.tmat,
            &self.nonlinear[bnv..bnv + nj],
        )
    }

    /// Inherited rows `a x = a x*_{k−1}` after the `eq` hard equalities.
    fn fill_inherited(&self, eq: usize, inherited: &[RowSrc], prev: &[f64], qp: &mut QpProblem) {
        let n = qp.n();
        for (i, &src) in inherited.iter().enumerate() {
            let row = self.row(src);
            let r = eq + i;
            let mut a = qp.a_mut();
            for col in 0..n {
                a[(r, col)] = 0.0;
            }
            for &col in row.support {
                a[(r, col)] = row.a(col);
            }
            qp.b_mut()[r] = row.dot(prev);
        }
    }

    /// `½ xᵀ H x + gᵀ x` of level `k`: its weighted tasks, `ε_τ ‖T x + n_a‖²` (with `tt = Tᵀ T`)
    /// and the diagonal regularisation.
    fn fill(&self, k: usize, tt: &[f64], qp: &mut QpProblem) {
        let n = self.n;
        let model = &self.program.model;
        let nv = model.nv();
        let lim = &self.program.limits;
        {
            let mut h = qp.h_mut();
            if lim.reg_torque > 0.0 {
                h.copy_from(faer::MatRef::from_column_major_slice(tt, n, n));
                h *= faer::Scale(lim.reg_torque);
            } else {
                h.fill(0.0);
            }
            for i in 0..n {
                let reg = if i < nv {
                    lim.reg_acceleration
                } else {
                    lim.reg_wrench
                };
                h[(i, i)] += reg.max(MIN_REGULARIZATION);
            }
            for (src, w) in level_rows(self.program, self.loads, k) {
                let row = self.row(src);
                for &ci in row.support {
                    let a = w * row.a(ci);
                    if a == 0.0 {
                        continue;
                    }
                    for &cj in row.support {
                        h[(ci, cj)] += a * row.a(cj);
                    }
                }
            }
        }
        let g = qp.g_mut();
        g.fill(0.0);
        if lim.reg_torque > 0.0 {
            // ε_τ ‖T x + n_a‖²: linear term ε_τ Tᵀ n_a.
            let nj = model.nj();
            let bnv = model.base_nv();
            for (col, gc) in g.iter_mut().enumerate() {
                let s: f64 = (0..nj)
                    .map(|r| self.tmat[col * nj + r] * self.nonlinear[bnv + r])
                    .sum();
                *gc += lim.reg_torque * s;
            }
        }
        for (src, w) in level_rows(self.program, self.loads, k) {
            let row = self.row(src);
            let b = row.b();
            for &c in row.support {
                g[c] -= w * row.a(c) * b;
            }
        }
    }
}

/// Copies the hard constraint rows (first `eq` equality rows, all inequality and cone rows).
fn copy_hard_rows(src: &QpProblem, dst: &mut QpProblem, eq: usize) {
    let n = src.n();
    {
        let a = src.a();
        let mut d = dst.a_mut();
        for col in 0..n {
            for r in 0..eq {
                d[(r, col)] = a[(r, col)];
            }
        }
    }
    dst.b_mut()[..eq].copy_from_slice(&src.b()[..eq]);
    {
        let c = src.c();
        let mut d = dst.c_mut();
        for col in 0..n {
            for r in 0..src.m_in() {
                d[(r, col)] = c[(r, col)];
            }
        }
    }
    {
        let (l, u) = dst.bounds_mut();
        l.copy_from_slice(src.l());
        u.copy_from_slice(src.u());
    }
    if src.m_cone() > 0 {
        let k = src.cone_k();
        let mut d = dst.cone_k_mut();
        for col in 0..n {
            for r in 0..src.m_cone() {
                d[(r, col)] = k[(r, col)];
            }
        }
        dst.cone_d_mut().copy_from_slice(src.cone_d());
    }
}
