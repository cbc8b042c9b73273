//! The preallocated per-tick workspace: dynamics data, contact Jacobians, the torque map, the
//! hard rows over the full variables, the task rows and the load weights. Sized once in
//! [`Workspace::new`]; [`Workspace::assemble`] fills it each tick without allocating.

use super::block::{self, dynamics as dyn_rows, joint_limits, Basis, IneqRows, Param};
use super::load::Loads;
use super::state::State;
use super::task::{TaskInput, TaskRows};
use super::{Command, Plan, StepError, HARD_TOLERANCE};
use crate::dynamics::Data;

/// Standard gravity (m/s²), for the robot's weight.
const GRAVITY: f64 = 9.81;
/// Largest scale of a contact's wrench regularisation (docs/method.md eq. (5.2)): a contact
/// below `m g / MAX_COST_SCALE` is weighed as if it carried that much.
const MAX_COST_SCALE: f64 = 10.0;
use crate::program::Program;
use crate::qp::problem::Worst;
use crate::qp::QpProblem;
use faer::{Mat, MatRef};

/// Everything a tick computes before a formulation takes over.
pub(crate) struct Workspace {
    /// Dynamics data of the tick.
    pub data: Data,
    /// Per task, program order.
    pub tasks: Vec<TaskRows>,
    /// Joint-load terms and this tick's weights.
    pub loads: Loads,
    /// Local frame Jacobian of each contact (6 × nv).
    pub cjac: Vec<Vec<f64>>,
    /// `K = Gᵀ J_c` per contact (d × nv, column-major): generalized force map of its forces.
    pub kmat: Vec<Vec<f64>>,
    /// `T = [M_a, −K_aᵀ]` (nj × n, column-major): torques as a function of `x`.
    pub tmat: Vec<f64>,
    /// The hard rows (dynamics, contacts, cones, limits) over the full `x`; `H`, `g` unused, the
    /// inequality rows only when [`Self::full_inequalities`].
    pub hard: QpProblem,
    /// Per contact, the scale `m g / max(f̂_n, m g / 100)` of its wrench regularisation this
    /// tick, `f̂_n` its normal force in the last accepted solution (docs/method.md eq. (5.2)).
    pub cost_scale: Vec<f64>,
    /// The torques at `x = 0` of the torque map (`τ = T x + τ₀`): the actuated nonlinear terms
    /// `n_a` (inverse dynamics), `τ^a + J_aᵀ w^a` (position formulation, docs/method.md §6.8).
    pub tau0: Vec<f64>,
    /// Per contact, the normal force `f̂_n` of the last accepted solution (N).
    normal: Vec<f64>,
    /// The robot's weight `m g` (N).
    weight: f64,
    /// Unused scratch of the identity fill.
    none: Mat<f64>,
    /// Scratch of the hard-constraint check: `A x`, `C x`, `K x + d`.
    check: (Vec<f64>, Vec<f64>, Vec<f64>),
    /// The torques `T x + τ₀` of the solution being checked.
    tau_x: Vec<f64>,
    /// Whether [`Self::assemble`] writes the hard inequality rows over the full `x` into
    /// [`Self::hard`] (the formulation reads them, `Formulation::reads_full_inequalities`); else
    /// [`Self::accept`] checks the blocks from their definitions and
    /// [`Self::fill_full_inequalities`] writes the rows on demand.
    pub full_inequalities: bool,
    /// Each joint's limit-row bounds at the state the last tick was assembled at (when the
    /// program has joint limits), for the rows and the final check.
    pub joint_bounds: Vec<(f64, f64)>,
}

impl Workspace {
    /// Sizes everything for `program` laid out by `plan`.
    pub fn new(program: &Program, plan: &Plan, loads: Loads) -> Workspace {
        let model = &program.model;
        let (nv, nj, n) = (model.nv(), model.nj(), plan.n);
        let rows = &plan.rows;
        let weight = model.mass() * GRAVITY;
        Workspace {
            data: Data::new(model),
            tasks: program
                .tasks
                .iter()
                .map(|t| TaskRows::new(program, t))
                .collect(),
            loads,
            cjac: vec![vec![0.0; 6 * nv]; plan.contacts.len()],
            kmat: plan.contacts.iter().map(|c| vec![0.0; c.d * nv]).collect(),
            tmat: vec![0.0; nj * n],
            hard: QpProblem::with_cones(n, rows.eq, rows.ineq, &rows.cone_dims),
            cost_scale: vec![1.0; plan.contacts.len()],
            tau0: vec![0.0; nj],
            // Before any solution: the weight shared by the contacts active at start.
            normal: {
                let active = program.contacts.iter().filter(|c| c.active).count();
                vec![weight / active.max(1) as f64; plan.contacts.len()]
            },
            weight,
            none: Mat::zeros(0, 0),
            check: (
                vec![0.0; rows.eq],
                vec![0.0; rows.ineq],
                vec![0.0; 3 * rows.cone_dims.len()],
            ),
            tau_x: vec![0.0; nj],
            full_inequalities: true,
            joint_bounds: vec![(0.0, 0.0); nj],
        }
    }

    /// The torques at `x = 0`, `τ₀` ([`Self::tau0`]): `n_a` after [`Self::assemble`].
    pub fn na(&self, _program: &Program) -> &[f64] {
        &self.tau0
    }

    /// The tick's shared assembly after the dynamics update: load weights, contact Jacobians,
    /// the torque map, every hard row over the full `x` and every task's rows.
    pub fn assemble(
        &mut self,
        program: &Program,
        plan: &Plan,
        state: &State,
        q: &[f64],
        v: &[f64],
    ) {
        let model = &program.model;
        let (nv, nj, bnv) = (model.nv(), model.nj(), model.base_nv());
        self.loads.update_weights(program, state.thermal.as_ref());
        // Eq. (5.2): the wrench costs relative to each contact's load, linearised at the last
        // solution's normal forces.
        let floor = self.weight / MAX_COST_SCALE;
        for (s, &f) in self.cost_scale.iter_mut().zip(&self.normal) {
            *s = self.weight / f.max(floor);
        }
        for (ci, c) in plan.contacts.iter().enumerate() {
            c.jacobians(model, &self.data, &mut self.cjac[ci], &mut self.kmat[ci]);
        }
        // T = [M_a, −K_aᵀ] (torques as a function of x, docs/method.md §1 eq. (1.4)); the
        // position formulation's T = [0, −K_aᵀ] (eq. (6.8.2)) keeps the zero `v̇` columns it was
        // built with.
        let position = program.formulation == crate::program::Formulation::Position;
        let data = &self.data;
        self.tau0.copy_from_slice(&data.nonlinear[bnv..bnv + nj]);
        if !position {
            for col in 0..nv {
                self.tmat[col * nj..(col + 1) * nj]
                    .copy_from_slice(&data.mass_matrix[col * nv + bnv..col * nv + bnv + nj]);
            }
        }
        for (ci, c) in plan.contacts.iter().enumerate() {
            // Only where K may be non-zero: the other entries of these columns of T keep the
            // zeros they were built with (K is zero there in every tick).
            let (k, tmat) = (&self.kmat[ci], &mut self.tmat);
            c.k_support(model, data, |col| {
                if col >= bnv {
                    let j = col - bnv;
                    for f in 0..c.d {
                        tmat[(c.offset + f) * nj + j] = -k[col * c.d + f];
                    }
                }
            });
        }
        // Equalities (full x only): floating-base rows, contact kinematics.
        let rows = &plan.rows;
        dyn_rows::fill(rows.fb, data, &plan.contacts, &self.kmat, &mut self.hard);
        for (ci, c) in plan.contacts.iter().enumerate() {
            c.fill_kinematics(
                model,
                data,
                &state.contacts[ci],
                &self.cjac[ci],
                rows.contact_eq[ci],
                &mut self.hard,
            );
        }
        // Inequalities over x itself, if the formulation reads them (neither the condensed nor
        // the position formulation does: on demand, `fill_full_inequalities`).
        if rows.joint_limits.is_some() {
            let increment = position.then_some(program.dt);
            let (lim, out) = (&program.limits, &mut self.joint_bounds);
            joint_limits::all_bounds(model, lim, q, v, increment, out);
        }
        if self.full_inequalities {
            let at = (
                &self.loads,
                &self.tmat[..],
                &self.tau0[..],
                &self.joint_bounds[..],
            );
            full_inequalities(program, plan, state, at, &mut self.hard, &mut self.none);
        }
        if !self.hard.cone_dims().is_empty() {
            let mut k = self.hard.cone_k_mut();
            for (ci, c) in plan.contacts.iter().enumerate() {
                c.fill_soc(rows, ci, &mut k);
            }
        }
        for (ti, t) in self.tasks.iter_mut().enumerate() {
            t.update(&TaskInput {
                model,
                data,
                task: &program.tasks[ti],
                reference: &state.tasks[ti],
                q,
                v,
                dt: program.dt,
            });
        }
    }

    /// The hard inequality rows over the full `x` of the last assembled tick into `qp` (on
    /// demand when [`Self::full_inequalities`] is off; allocates a little scratch).
    pub fn fill_full_inequalities(
        &self,
        program: &Program,
        plan: &Plan,
        state: &State,
        qp: &mut QpProblem,
    ) {
        let at = (
            &self.loads,
            &self.tmat[..],
            &self.tau0[..],
            &self.joint_bounds[..],
        );
        full_inequalities(program, plan, state, at, qp, &mut Mat::zeros(0, 0));
    }

    /// The largest violation of a hard row by `x` and where it is (independent of any solver).
    pub fn violation(&mut self, x: &[f64]) -> (f64, Option<crate::qp::ConstraintRef>) {
        let (ax, cx, kx) = &mut self.check;
        self.hard.worst_violation_with(x, ax, cx, kx)
    }

    /// `C x` of the last [`Self::violation`] call, and the cone residuals `K x + d`.
    pub fn checked(&self) -> (&[f64], &[f64]) {
        (&self.check.1, &self.check.2)
    }

    /// Rejects `x` if it breaks a hard row beyond [`HARD_TOLERANCE`] (NaN counts), else writes it
    /// into `cmd`; returns the worst violation. `state`, `q` and `v` are the tick's.
    ///
    /// The rows checked are those of [`Self::hard`] over the full `x`: the equalities and
    /// second-order cones through their matrices; the inequalities through `C` when
    /// [`Self::full_inequalities`], else block by block
    /// from their definitions (the torques `T x + n_a` against their limits, the cone rows on
    /// each contact's forces, the joint-limit bounds on `v̇`): the same rows without the dense
    /// `C`, and as independent of the solver and of the condensation. The state is the one of
    /// the last [`Self::assemble`].
    pub fn accept(
        &mut self,
        program: &Program,
        plan: &Plan,
        state: &State,
        x: &[f64],
        cmd: &mut Command,
    ) -> Result<f64, StepError> {
        self.torques(program, plan, x);
        let (worst, at) = if self.full_inequalities {
            self.violation(x)
        } else {
            let mut worst = Worst::default();
            let (ax, _, kx) = &mut self.check;
            self.hard.equality_violation_with(x, ax, &mut worst);
            block::inequality_violation(
                program,
                plan,
                state,
                &self.loads,
                &self.joint_bounds,
                x,
                (
                    MatRef::from_column_major_slice(&self.tmat, program.model.nj(), plan.n),
                    &self.tau_x,
                ),
                &mut worst,
            );
            self.hard.cone_violation_with(x, kx, &mut worst);
            (worst.value, worst.at)
        };
        if worst.is_nan() || worst > HARD_TOLERANCE {
            return Err(StepError::ConstraintViolated {
                at: at.map(|c| plan.rows.locate(c, &[])),
                violation: worst,
            });
        }
        self.write_checked(program, plan, x, cmd)?;
        for (f, c) in self.normal.iter_mut().zip(&plan.contacts) {
            *f = c.normal_force(&x[c.offset..c.offset + c.d]);
        }
        Ok(worst)
    }

    /// `τ = T x + τ₀` into the check's scratch.
    fn torques(&mut self, program: &Program, plan: &Plan, x: &[f64]) {
        let nj = program.model.nj();
        self.tau_x.copy_from_slice(&self.tau0);
        let t = MatRef::from_column_major_slice(&self.tmat, nj, plan.n);
        crate::qp::kernels::gemv_n(&mut self.tau_x, t, x, 1.0);
    }

    /// `τ = T x + n_a` and the solution `x` into `cmd`; a non-finite torque is an error.
    pub fn write_command(
        &mut self,
        program: &Program,
        plan: &Plan,
        x: &[f64],
        cmd: &mut Command,
    ) -> Result<(), StepError> {
        self.torques(program, plan, x);
        self.write_checked(program, plan, x, cmd)
    }

    /// [`Self::write_command`] with the torques of `x` already computed.
    fn write_checked(
        &self,
        program: &Program,
        plan: &Plan,
        x: &[f64],
        cmd: &mut Command,
    ) -> Result<(), StepError> {
        let nv = program.model.nv();
        cmd.tau.copy_from_slice(&self.tau_x);
        if let Some(j) = cmd.tau.iter().position(|t| !t.is_finite()) {
            return Err(StepError::NonFiniteOutput { joint: j });
        }
        cmd.vdot.copy_from_slice(&x[..nv]);
        cmd.forces.copy_from_slice(&x[nv..plan.nw_end]);
        cmd.load_ratio = self.loads.t_col.map(|c| x[c]);
        cmd.safe = false;
        Ok(())
    }
}

/// What the full inequality rows are written from: the loads, `T`, `τ₀` and the joint-limit
/// bounds.
type FullRowsAt<'a> = (&'a Loads, &'a [f64], &'a [f64], &'a [(f64, f64)]);

/// The hard inequality rows over the full `x` (the identity basis: only the blocks' entries are
/// written, the others stay as they are) into `qp`, from the loads, `T`, `τ₀` and the joint-limit
/// bounds of `at`.
fn full_inequalities(
    program: &Program,
    plan: &Plan,
    state: &State,
    at: FullRowsAt<'_>,
    qp: &mut QpProblem,
    none: &mut Mat<f64>,
) {
    let (loads, tmat, tau0, joint_bounds) = at;
    let (nj, n) = (program.model.nj(), qp.n());
    let p = Param {
        basis: Basis::Identity,
        tm: MatRef::from_column_major_slice(tmat, nj, n),
        tau0,
    };
    let (c, l, u) = qp.ineq_mut();
    let mut out = IneqRows { c, l, u };
    block::fill_inequalities(
        program,
        plan,
        state,
        loads,
        joint_bounds,
        &p,
        &mut out,
        none,
    );
}
