//! The full QP of a level over `x = [v̇ ; w]`: what the conic backend solves (exact cones, test
//! oracle, fallback), and what [`Formulation::full_problem`] shows for diagnostics.

use super::super::block::epigraph;
use super::super::load::{level_rows, Loads, RowSrc, RowView};
use super::super::state::State;
use super::super::task::TaskRows;
use super::super::workspace::Workspace;
use super::super::{Command, Plan, StepError, TickInfo, MIN_REGULARIZATION};
use super::levels::{self, Level};
use super::{Formulation, Tick};
use crate::program::Program;
use crate::qp::QpProblem;

/// The full-QP formulation.
pub(crate) struct FullQp {
    levels: Vec<Level>,
    /// `Tᵀ T` (n × n, column-major), shared by the levels' torque regularisation.
    tt: Vec<f64>,
}

impl FullQp {
    /// Storage for `program` laid out by `plan`.
    pub fn new(program: &Program, plan: &Plan, loads: &Loads) -> FullQp {
        let (n, rows) = (plan.n, &plan.rows);
        FullQp {
            levels: levels::build(program, plan, loads, 0, |inherited| {
                QpProblem::with_cones(n, rows.eq + inherited, rows.ineq, &rows.cone_dims)
            }),
            tt: vec![0.0; n * n],
        }
    }
}

/// What a full QP is assembled from.
#[derive(Clone, Copy)]
pub(crate) struct Parts<'a> {
    /// The program.
    pub program: &'a Program,
    /// Its layout.
    pub plan: &'a Plan,
    /// The tick's workspace.
    pub ws: &'a Workspace,
    /// The settable state (for the hard inequality rows the workspace holds only on demand).
    pub state: &'a State,
}

/// `tt = Tᵀ T`.
fn t_transpose_t(tick: Parts<'_>, tt: &mut [f64]) {
    let (nj, n) = (tick.program.model.nj(), tick.plan.n);
    let t = faer::MatRef::from_column_major_slice(&tick.ws.tmat, nj, n);
    faer::linalg::matmul::matmul(
        faer::MatMut::from_column_major_slice_mut(tt, n, n),
        faer::Accum::Replace,
        t.transpose(),
        t,
        1.0,
        faer::Par::Seq,
    );
}

/// Level `k`'s full QP into `qp`: the hard rows, the rows inherited from higher levels (their
/// optimum `prev = x*_{k−1}`) and the level's objective.
fn assemble(
    tick: Parts<'_>,
    inherited: &[RowSrc],
    prev: Option<&[f64]>,
    k: usize,
    tt: &[f64],
    qp: &mut QpProblem,
) {
    let ws = tick.ws;
    let obj = Objective {
        plan: tick.plan,
        cost_scale: &ws.cost_scale,
        program: tick.program,
        tasks: &ws.tasks,
        loads: &ws.loads,
        tmat: &ws.tmat,
        nonlinear: &ws.data.nonlinear,
        n: tick.plan.n,
    };
    let eq = tick.plan.rows.eq;
    copy_hard_rows(&ws.hard, qp, eq);
    if !ws.full_inequalities {
        ws.fill_full_inequalities(tick.program, tick.plan, tick.state, qp);
    }
    {
        let (l, u) = qp.bounds_mut();
        epigraph::relax(&tick.plan.rows, &ws.loads, k, l, u);
    }
    if let Some(prev) = prev {
        obj.fill_inherited(eq, inherited, prev, qp);
    }
    obj.fill(k, tt, qp);
}

/// Level `k`'s full QP rebuilt from the last tick's data, whatever the formulation (for tests
/// and diagnostics; allocates).
#[cfg_attr(not(feature = "diagnostics"), allow(dead_code))]
pub(crate) fn rebuild(
    tick: Parts<'_>,
    inherited: &[RowSrc],
    prev: Option<&[f64]>,
    k: usize,
) -> QpProblem {
    let (n, rows) = (tick.plan.n, &tick.plan.rows);
    let mut qp = QpProblem::with_cones(n, rows.eq + inherited.len(), rows.ineq, &rows.cone_dims);
    let mut tt = vec![0.0; n * n];
    t_transpose_t(tick, &mut tt);
    assemble(tick, inherited, prev, k, &tt, &mut qp);
    qp
}

impl Formulation for FullQp {
    fn step(&mut self, tick: Tick<'_>, cmd: &mut Command) -> Result<TickInfo, StepError> {
        let parts = Parts {
            program: tick.program,
            plan: tick.plan,
            ws: tick.ws,
            state: tick.state,
        };
        if tick.program.limits.reg_torque > 0.0 {
            t_transpose_t(parts, &mut self.tt);
        }
        let mut info = TickInfo::default();
        for k in 0..self.levels.len() {
            let (before, rest) = self.levels.split_at_mut(k);
            let level = &mut rest[0];
            let prev = before.last().map(|l| &l.x[..]);
            assemble(parts, &level.inherited, prev, k, &self.tt, &mut level.qp);
            let ts = std::time::Instant::now();
            let result = level.solve(k, false, tick.plan);
            info.solve_time += ts.elapsed().as_secs_f64();
            let si = result?;
            info.iterations += si.iterations;
            info.levels += 1;
            info.active = si.active_set_size;
        }
        let x = &self.levels[self.levels.len() - 1].x;
        let (program, plan, state) = (tick.program, tick.plan, tick.state);
        info.worst_violation = tick.ws.accept(program, plan, state, x, cmd)?;
        Ok(info)
    }

    fn level_problem(&self, k: usize) -> Option<&QpProblem> {
        self.levels.get(k).map(|l| &l.qp)
    }

    fn level_solution(&self, k: usize) -> Option<&[f64]> {
        self.levels.get(k).map(|l| &l.x[..])
    }

    fn full_problem(&self, parts: Parts<'_>, k: usize) -> Option<QpProblem> {
        let prev = k.checked_sub(1).map(|j| &self.levels[j].x[..]);
        Some(rebuild(parts, &self.levels[k].inherited, prev, k))
    }
}

/// What a level's full objective reads.
struct Objective<'a> {
    plan: &'a Plan,
    cost_scale: &'a [f64],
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
            // The contacts' wrench regularisation, eq. (5.2), in the lowest level.
            if k + 1 == self.program.levels.len() {
                for (c, &s) in self.plan.contacts.iter().zip(self.cost_scale) {
                    c.cost.add_gram(&mut h, c.offset, s);
                }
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
