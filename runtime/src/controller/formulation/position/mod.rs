//! `formulation = "position"`: the position-controlled multi-contact QP of Hiraoka et al.
//! (docs/method.md §6.8, eqs. 2–24), one QP per tick over the joint-angle increment.
//!
//! | file                 | what                                                              |
//! |----------------------|-------------------------------------------------------------------|
//! | `damping.rs`         | damping control, eqs. 3, 10–13: a contact's motion is a wrench change |
//! | `redistribution.rs`  | eq. 4: the net base wrench unchanged, `τ^c = τ₀ − K_aᵀ w^c`        |
//! | `line.rs`            | eq. 18: line contacts, their statics and recovery                  |
//! | `approach.rs`        | eq. 23: an end-effector that should touch moves along its `−z`     |
//! | `targets.rs`         | eq. 21: task rows ask for rates `v^r + k (p^r − p^a)`              |
//!
//! The variables have the layout of the inverse-dynamics formulation, `x = [q̇^c ; w^c (; t)]`,
//! with `q̇^c = Δq^c/dt` (base included) in place of `v̇` and the *commanded* contact force
//! variables `w^c = w^a + Δw^c` in place of `w`. The contact constraints (5) on `w^a + Δw^c` are
//! then the wrench-cone rows themselves, and every other block keeps its meaning through the
//! torque map `τ^c = τ₀ + T x`: torque limits (6), the minimax and weighted load terms (eq. 2,
//! first two terms, eq. 17), the wrench regularisation (third term) and the strict levels. This
//! file rewrites, after the shared assembly, the rows whose meaning changes (the base rows,
//! the contact rows, the task right-hand sides, the contact objective rows, the torque map
//! `T`, `τ₀`) and hands the tick to the condensed dense QP of `condensed.rs`, whose inequality
//! blocks read the position formulation's joint limits (7)–(8) from `q^c`. Then
//! `q^c ← q^c ⊕ dt q̇^c` (eq. 9, base included): every tick is assembled at the commanded
//! configuration ([`Formulation::assembly_state`]); the measured state enters through the
//! sensed wrenches and torques and eq. 21's measured CoM (docs/method.md §6.8).

pub(crate) mod approach;
pub(crate) mod damping;
pub(crate) mod line;
pub(crate) mod redistribution;
pub(crate) mod targets;

use super::condensed::CondensedQp;
use super::{Formulation, Tick};
use crate::controller::state::State;
use crate::controller::{Command, Plan, StepError, TickInfo};
use crate::program::{ContactModel, Program};
use crate::qp::QpProblem;
use line::LineState;

/// The position formulation's state across ticks, sized once.
pub(crate) struct PositionQp {
    inner: CondensedQp,
    /// The contact states the QP sees this tick (approaching contacts released).
    eff: State,
    /// The commanded configuration `q^c` (nq, base included): the state every tick is
    /// assembled at, integrated by eq. 9.
    qc: Vec<f64>,
    /// Its rate `q̇^c` of the last accepted tick (nv; 0 after a failed one).
    vc: Vec<f64>,
    /// Scratch for eq. 9 (nq).
    qnext: Vec<f64>,
    /// The measured configuration of this tick (nq): eq. 21's `c^a` is read from it.
    q_meas: Vec<f64>,
    /// Dynamics scratch for the measured CoM.
    meas: crate::dynamics::Data,
    /// Whether a CoM task reads the measured CoM.
    com_task: bool,
    init: bool,
    /// Per contact, the damping offsets `e` (eqs. 10, 12; local axes).
    e: Vec<[f64; 6]>,
    /// Per contact, whether it was a contact in the QP the tick before.
    was_active: Vec<bool>,
    /// Per contact, its line state (eq. 18).
    line: Vec<LineState>,
    /// Per contact, whether it approaches (eq. 23).
    approach: Vec<bool>,
    /// Per contact, `w^a` of this tick (contact frame).
    wa: Vec<[f64; 6]>,
    /// Per contact, the wrench eq. 4 holds: `w^a` moved into its cone
    /// ([`redistribution::carried`]).
    wt: Vec<[f64; 6]>,
    /// Per contact, whether its force variables are its wrench ([`redistribution::is_wrench`]).
    is_wrench: Vec<bool>,
    /// Per contact, `G w^c` of the last accepted tick.
    wc: Vec<[f64; 6]>,
    /// Per contact, the sole half-sizes (`[0, 0]` for a point).
    half: Vec<[f64; 2]>,
    /// Per contact, its unit normal in the contact frame.
    normal: Vec<[f64; 3]>,
    /// Ticks whose base rows fell back from the measured net wrench to `n_b` (eq. 4).
    net_fallbacks: u64,
    /// Scratch: 6 base entries.
    base: Vec<f64>,
}

impl PositionQp {
    /// Storage for `program` laid out by `plan`.
    pub fn new(
        program: &Program,
        plan: &Plan,
        ws: &crate::controller::workspace::Workspace,
    ) -> Self {
        let nc = program.contacts.len();
        let half = program
            .contacts
            .iter()
            .map(|c| match &c.model {
                ContactModel::WrenchCone { half_size } => *half_size,
                ContactModel::FourForces { corners } => {
                    corners.iter().fold([0.0_f64, 0.0_f64], |h, p| {
                        [h[0].max(p[0].abs()), h[1].max(p[1].abs())]
                    })
                }
                ContactModel::Point => [0.0, 0.0],
            })
            .collect();
        let normal = program
            .contacts
            .iter()
            .map(|c| c.normal.map_or([0.0, 0.0, 1.0], |n| [n[0], n[1], n[2]]))
            .collect();
        PositionQp {
            inner: CondensedQp::new(program, plan, &ws.loads),
            eff: State::new(program),
            qc: vec![0.0; program.model.nq()],
            vc: vec![0.0; program.model.nv()],
            qnext: vec![0.0; program.model.nq()],
            q_meas: vec![0.0; program.model.nq()],
            meas: crate::dynamics::Data::new(&program.model),
            com_task: program
                .tasks
                .iter()
                .any(|t| matches!(t.kind, crate::program::TaskKind::Com)),
            init: false,
            e: vec![[0.0; 6]; nc],
            was_active: vec![false; nc],
            line: vec![[0, 0]; nc],
            approach: vec![false; nc],
            wa: vec![[0.0; 6]; nc],
            wt: vec![[0.0; 6]; nc],
            is_wrench: plan
                .contacts
                .iter()
                .map(redistribution::is_wrench)
                .collect(),
            wc: vec![[0.0; 6]; nc],
            half,
            normal,
            net_fallbacks: 0,
            base: vec![0.0; 6],
        }
    }

    /// The measured wrenches (or, unmeasured, the last commanded ones), the approach and line
    /// states and the contacts the QP sees. Returns whether an active contact is unmeasured.
    fn contacts(&mut self, program: &Program, plan: &Plan, state: &State) -> bool {
        let m = &state.measured;
        let mut open_loop = false;
        self.eff.contacts.copy_from_slice(&state.contacts);
        self.eff.torque_lower.copy_from_slice(&state.torque_lower);
        self.eff.torque_upper.copy_from_slice(&state.torque_upper);
        for (ci, c) in program.contacts.iter().enumerate() {
            let measured = m.wrench_set[ci];
            self.wa[ci] = if measured { m.wrench[ci] } else { self.wc[ci] };
            let s = &mut self.eff.contacts[ci];
            if s.active && !measured {
                open_loop = true;
            }
            let n = self.normal[ci];
            let fn_ = (0..3).map(|k| n[k] * self.wa[ci][k]).sum::<f64>();
            self.approach[ci] = match &c.position.approach {
                Some(a) if measured && s.active => approach::approaching(a, self.approach[ci], fn_),
                _ => false,
            };
            if self.approach[ci] {
                s.active = false;
            }
            match &c.position.line {
                Some(l) if measured && s.active => {
                    line::update(&mut self.line[ci], l, self.half[ci], &self.wa[ci])
                }
                _ => self.line[ci] = [0, 0],
            }
            if s.active && !self.was_active[ci] {
                self.e[ci] = [0.0; 6];
            }
            // A contact the QP does not see (released, approaching) is left out of eq. 4: a
            // measured wrench on it (a hand touching before its contact is switched on) is a
            // disturbance the commanded contacts cannot change, not a wrench to redistribute.
            let rows = &plan.contacts[ci];
            self.wt[ci] = if s.active {
                redistribution::carried(rows, self.is_wrench[ci], s, &self.wa[ci])
            } else {
                [0.0; 6]
            };
        }
        open_loop
    }

    /// Rewrites the shared assembly for the position problem.
    fn rewrite(
        &mut self,
        program: &Program,
        plan: &Plan,
        state: &State,
        ws: &mut crate::controller::workspace::Workspace,
        open_loop: bool,
    ) {
        let model = &program.model;
        let (nv, nj, bnv) = (model.nv(), model.nj(), model.base_nv());
        // Eq. 4, joint rows: T = [0, −K_aᵀ] (the shared assembly leaves the zero `q̇^c` columns
        // alone for this formulation), τ₀ = τ^a + Σ J_aᵀ w^a with τ^a measured or, without
        // torque sensing, the quasi-static g_a − Σ J_aᵀ w^a.
        let m = &state.measured;
        if m.torque_set {
            ws.tau0.copy_from_slice(&m.torque);
            for ((jac, w), s) in ws.cjac.iter().zip(&self.wa).zip(&self.eff.contacts) {
                if s.active {
                    redistribution::jt_w(jac, w, bnv..bnv + nj, &mut ws.tau0);
                }
            }
        } else {
            ws.tau0.copy_from_slice(&ws.data.gravity[bnv..bnv + nj]);
        }
        // Eq. 4, base rows.
        redistribution::fill_base_rows(
            plan.rows.fb,
            nv,
            &ws.data,
            &ws.cjac,
            &self.wt,
            open_loop,
            &mut self.base[..plan.rows.fb],
            &mut ws.hard,
        );
        // Eq. 3 (and eq. 18's statics) on the contacts the QP sees; released rows `w = 0`.
        for (ci, c) in plan.contacts.iter().enumerate() {
            let r0 = plan.rows.contact_eq[ci];
            let s = &self.eff.contacts[ci];
            if s.active {
                let keep = line::keep(&self.line[ci]);
                let pc = &program.contacts[ci].position;
                damping::fill(
                    c,
                    pc,
                    &ws.cjac[ci],
                    &self.wa[ci],
                    &self.e[ci],
                    keep,
                    r0,
                    &mut ws.hard,
                );
                // The commanded CoP on the line at `threshold · d`, inside the sole: on its edge
                // the yaw rows of (5) leave `n_z` no room (infeasible ticks, measured).
                let h = self.half[ci];
                let edge = pc.line.as_ref().map_or(h, |l| h.map(|d| l.threshold * d));
                line::fill_statics(
                    &self.line[ci],
                    edge,
                    c.d,
                    c.offset,
                    |f| {
                        let g = c.g_col(f);
                        [g[0], g[1], g[2], g[3], g[4], g[5]]
                    },
                    r0,
                    &mut ws.hard,
                );
            } else if state.contacts[ci].active {
                c.fill_kinematics(model, &ws.data, s, &ws.cjac[ci], r0, &mut ws.hard);
            }
        }
        // Level 0's contact objective rows: line recovery (eq. 18), approach (eq. 23).
        for row in &mut ws.loads.contact_rows {
            let ci = row.contact;
            let pc = &program.contacts[ci].position;
            let target = if row.jac_row >= 3 {
                pc.line
                    .as_ref()
                    .and_then(|l| line::recovery(&self.line[ci], l, row.jac_row - 3))
            } else {
                pc.approach
                    .as_ref()
                    .filter(|_| self.approach[ci])
                    .map(|a| approach::target(a, row.jac_row))
            };
            let jac = &ws.cjac[ci];
            match target {
                Some(b) => {
                    for &col in &row.support {
                        row.coef[col] = jac[6 * col + row.jac_row];
                    }
                    row.b = b;
                }
                None => {
                    row.coef.fill(0.0);
                    row.b = 0.0;
                }
            }
        }
        // Task rates (eq. 21), the CoM's error from the measured CoM `c^a`.
        let com_offset = if self.com_task {
            ws.data.com - crate::dynamics::center_of_mass(model, &mut self.meas, &self.q_meas)
        } else {
            crate::spatial::V3::zeros()
        };
        targets::fill(program, state, com_offset, &mut ws.tasks);
        // The inequalities over x (cones on w^c (5), torque limits on τ^c (6), joint limits
        // (7)–(8) from q^c_prev, the epigraph rows on τ^c) are not written: the condensed QP
        // writes its own over z from T and τ₀, the final check reads the blocks from their
        // definitions, and `Workspace::fill_full_inequalities` gives the rows over x on demand.
    }
}

impl Formulation for PositionQp {
    fn assembly_state(
        &mut self,
        q: &[f64],
        _v: &[f64],
        q_out: &mut [f64],
        v_out: &mut [f64],
    ) -> bool {
        if !self.init {
            self.qc.copy_from_slice(q);
            self.vc.fill(0.0);
            self.init = true;
        }
        self.q_meas.copy_from_slice(q);
        q_out.copy_from_slice(&self.qc);
        v_out.copy_from_slice(&self.vc);
        true
    }

    fn step(&mut self, tick: Tick<'_>, cmd: &mut Command) -> Result<TickInfo, StepError> {
        let Tick {
            program,
            plan,
            state,
            ws,
            q,
            v,
        } = tick;
        let model = &program.model;
        let (nv, bq) = (model.nv(), model.base_nq());
        // Held on a failure: the safe command keeps the last commanded angles, at rest.
        cmd.q.copy_from_slice(&self.qc[bq..]);
        self.vc.fill(0.0);
        let open_loop = self.contacts(program, plan, state);
        self.rewrite(program, plan, state, ws, open_loop);
        let inner = Tick {
            program,
            plan,
            state: &self.eff,
            ws,
            q,
            v,
        };
        let info = match self.inner.step(inner, cmd) {
            // Eq. 4 holds the net wrench at the measured one, which during impacts, fast motion
            // or with sensor noise can lie outside what the cones can carry (the first
            // milliseconds of a stand: 0.38 μ measured). Solved once more with the net of the
            // model at rest, `n_b`, which the measured one equals when the robot is static.
            Err(_) if !open_loop => {
                redistribution::quasi_static_rhs(plan.rows.fb, &ws.data, &mut ws.hard);
                self.net_fallbacks += 1;
                let again = Tick {
                    program,
                    plan,
                    state: &self.eff,
                    ws,
                    q,
                    v,
                };
                self.inner.step(again, cmd)?
            }
            r => r?,
        };
        // Eq. 9, base included: q^c ← q^c ⊕ q̇^c dt; the commanded wrenches and the damping
        // offsets (eqs. 10, 12).
        let dt = program.dt;
        crate::configuration::integrate(model, &self.qc, &cmd.vdot[..nv], dt, &mut self.qnext);
        self.qc.copy_from_slice(&self.qnext);
        self.vc.copy_from_slice(&cmd.vdot[..nv]);
        cmd.q.copy_from_slice(&self.qc[bq..]);
        cmd.gains.fill(1.0);
        for (ci, c) in plan.contacts.iter().enumerate() {
            let w = &cmd.forces[c.offset - nv..c.offset - nv + c.d];
            let mut wc = [0.0; 6];
            for (f, wf) in w.iter().enumerate() {
                for (r, o) in wc.iter_mut().enumerate() {
                    *o += c.g_col(f)[r] * wf;
                }
            }
            self.wc[ci] = wc;
            let active = self.eff.contacts[ci].active;
            let pc = &program.contacts[ci].position;
            if active {
                let keep = line::keep(&self.line[ci]);
                damping::step(pc, &mut self.e[ci], &self.wa[ci], &wc, keep, dt);
            } else {
                self.e[ci] = [0.0; 6];
            }
            self.was_active[ci] = active;
            if let Some(r) = &pc.relieve {
                if active && c.normal_force(w) > r.force {
                    for &j in &r.joints {
                        cmd.gains[j] = cmd.gains[j].min(r.gain);
                    }
                }
            }
        }
        Ok(info)
    }

    fn reads_full_inequalities(&self) -> bool {
        false
    }

    fn level_problem(&self, k: usize) -> Option<&QpProblem> {
        self.inner.level_problem(k)
    }

    fn level_solution(&self, k: usize) -> Option<&[f64]> {
        self.inner.level_solution(k)
    }

    fn full_problem(&self, parts: super::full::Parts<'_>, k: usize) -> Option<QpProblem> {
        self.inner.full_problem(parts, k)
    }

    fn position(&self) -> Option<PositionReport<'_>> {
        Some(PositionReport {
            offsets: &self.e,
            line: &self.line,
            approaching: &self.approach,
            measured: &self.wa,
            net_fallbacks: self.net_fallbacks,
            configuration: &self.qc,
        })
    }
}

/// What the position formulation keeps across ticks, for inspection.
pub struct PositionReport<'a> {
    /// Per contact, the damping offsets `e` (eqs. 10, 12): position then roll-pitch-yaw, local
    /// axes.
    pub offsets: &'a [[f64; 6]],
    /// Per contact, the line state `[x, y]` of eq. 18: 0 flat, else the edge's side `±1` along
    /// that sole axis.
    pub line: &'a [[i8; 2]],
    /// Per contact, whether it approaches (eq. 23).
    pub approaching: &'a [bool],
    /// Per contact, the wrench `w^a` the last tick used (measured, or the last command).
    pub measured: &'a [[f64; 6]],
    /// Ticks so far whose eq. 4 was infeasible with the measured net wrench and were solved
    /// with the model's quasi-static net `n_b` instead.
    pub net_fallbacks: u64,
    /// The commanded configuration `q^c` (nq, base included, eq. 9): the state the next tick
    /// is assembled at (the measured one before the first tick).
    pub configuration: &'a [f64],
}
