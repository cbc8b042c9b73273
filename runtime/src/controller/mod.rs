//! The whole-body inverse-dynamics controller (docs/method.md §5) executing a [`Program`].
//!
//! [`Controller::new`] allocates everything once; [`Controller::step`] allocates nothing. Each
//! tick: the dynamics update, then one QP per strict priority level over
//! `x = [v̇ ; w]` (see [`crate::program`]):
//!
//! ```text
//! min  Σ_tasks w ‖J v̇ − (a* − J̇ v)‖² + ε_q ‖v̇‖² + ε_w ‖w‖² + ε_τ ‖τ‖²
//! s.t. M_b v̇ + n_b = Σ J_bᵀ G w            floating-base rows of the dynamics
//!      J_c v̇ = −J̇_c v                      active contacts do not move
//!      C_cone w ≤ 0, fmin ≤ f_n ≤ fmax       contact wrench cones (docs/method.md §4)
//!      τmin ≤ M_a v̇ + n_a − Σ J_aᵀ G w ≤ τmax
//!      joint position/velocity limits as bounds on v̇
//!      A_j v̇ = A_j v̇*_{k−1}                 every higher level j keeps its optimum
//! ```
//!
//! An inactive contact keeps its rows: its kinematic rows become `w = 0` and its normal-force
//! bound `[0, 0]`, so switching never reallocates or rebuilds solver structures.
//!
//! A self-contact (`between`, docs/method.md §6 "self-collision as support") uses the relative Jacobian
//! `J_c = J_a(p) − J_b(p)` of its two links at the contact point: its wrench acts on `a` and the
//! opposite on `b`, is internal (zero in the floating-base rows), and enters the torque map like
//! any contact. Between links joined by fewer joints than it has motion rows (thigh and calf) its
//! kinematic rows are reduced to one per joint (see `block/contact.rs`).
//!
//! # Parts
//!
//! | part                    | type / file                                                  |
//! |-------------------------|--------------------------------------------------------------|
//! | the constant program    | [`Program`] and its layout `Plan` (this file)                |
//! | the settable state      | `State` (`state.rs`): references, contact states, torque limits, temperatures |
//! | the per-tick workspace  | `Workspace` (`workspace.rs`): dynamics, Jacobians, hard rows, task rows |
//! | task kinds              | `task/`, one file per kind                                   |
//! | constraint blocks       | `block/`, one file per block                                 |
//! | the formulation         | `formulation/`: one `Formulation` trait, three implementations |
//!
//! # Condensing (dense backend)
//!
//! The hard equalities (floating-base rows and contact rows) are the same in every level, so with
//! the dense backend they are eliminated once per tick: `x = x_p + Z z` with `Z` an orthonormal
//! basis of their null space (Householder QR of `Eᵀ`), and every level solves a QP over `z`
//! (`n − 18` variables on two 6D feet) with no hard equality, its inequality rows `C Z` and its
//! Hessian `Zᵀ H Z` built from the weighted task rows times `Z`. The active-set solver then spends
//! its iterations on inequalities only (see `formulation/condensed.rs`). The conic backend solves
//! the full QP (`formulation/full.rs`); [`Controller::full_problem`] rebuilds it for any
//! backend, for tests.
//!
//! # Failure and the safe command
//!
//! On any error `step` still writes a defined **safe command** into the output: gravity
//! compensation with joint damping, `τ = g_a(q) − d · q̇_a` clamped to the torque limits
//! (`d` = [`SAFE_DAMPING`]); when the state itself is not finite, `τ = 0`. The returned
//! [`StepError`] names the level and the constraint block involved. A solution that violates a
//! hard constraint by more than [`HARD_TOLERANCE`] is never returned as a success.

mod block;
mod error;
mod formulation;
mod load;
mod state;
mod task;
mod workspace;

pub use error::{Block, RowRef, StateField, StepError};
pub use formulation::NullspaceReport;

use crate::dynamics;
use crate::program::{Program, PROGRAM_VERSION};
use crate::qp::QpProblem;
use crate::thermal::ThermalModel;
use block::contact::ContactRows;
use block::RowMap;
use formulation::{Formulation, Tick};
use load::Loads;
use state::State;
use workspace::Workspace;

/// Joint damping of the safe command (N m s/rad).
pub const SAFE_DAMPING: f64 = 1.0;
/// Largest accepted violation of a hard constraint by a returned solution.
pub const HARD_TOLERANCE: f64 = 1e-6;
/// Minimal diagonal added to every level's Hessian so each QP is strictly convex.
const MIN_REGULARIZATION: f64 = 1e-9;

/// Handle to a task, resolved once by name.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TaskHandle(usize);

/// Handle to a contact, resolved once by name.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ContactHandle(usize);

/// What one tick produced.
#[derive(Clone, Debug)]
pub struct Command {
    /// Joint torques (nj), the command to send.
    pub tau: Vec<f64>,
    /// Accelerations `v̇` of the solution (nv).
    pub vdot: Vec<f64>,
    /// Contact force variables of the solution, contact after contact.
    pub forces: Vec<f64>,
    /// The epigraph variable `t` of the minimax load term (`max_j |τ_j|/τmct,j` at the
    /// optimum), when the program has one and the tick succeeded.
    pub load_ratio: Option<f64>,
    /// Whether `tau` is the safe command (the tick failed).
    pub safe: bool,
}

/// Statistics of a successful tick.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TickInfo {
    /// QP iterations summed over levels.
    pub iterations: usize,
    /// Levels solved.
    pub levels: usize,
    /// Active inequality sides (or cones) at the last level's solution.
    pub active: usize,
    /// Largest violation of a hard constraint by the solution.
    pub worst_violation: f64,
    /// Time in the dynamics update (s).
    pub dynamics_time: f64,
    /// Time assembling the QPs (s).
    pub assembly_time: f64,
    /// Time inside the QP backends (s).
    pub solve_time: f64,
}

/// The constant layout of a program's QP variables and hard rows, derived once.
pub(crate) struct Plan {
    /// Per contact, its constant rows and force variables.
    pub contacts: Vec<ContactRows>,
    /// Where each hard block starts.
    pub rows: RowMap,
    /// Number of QP variables.
    pub n: usize,
    /// End of the contact forces in `x` (`t` of the minimax term follows).
    pub nw_end: usize,
}

/// A whole-body controller instantiated from a [`Program`]: the constant program and its layout,
/// the settable state, the per-tick workspace and the formulation that solves a tick.
pub struct Controller {
    program: Program,
    plan: Plan,
    state: State,
    ws: Workspace,
    formulation: Box<dyn Formulation>,
    initialized: bool,
}

/// Why a program cannot be instantiated.
#[derive(Debug, Clone, PartialEq)]
pub enum ProgramError {
    /// The program was written by another format version.
    Version {
        /// Version found.
        found: u32,
    },
    /// A feature the runtime does not execute yet.
    Unsupported(&'static str),
}

impl std::fmt::Display for ProgramError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ProgramError::Version { found } => write!(
                f,
                "program format version {found}, this runtime reads {PROGRAM_VERSION}"
            ),
            ProgramError::Unsupported(s) => write!(f, "unsupported program feature: {s}"),
        }
    }
}

impl std::error::Error for ProgramError {}

impl Controller {
    /// Instantiates `program`, allocating every buffer of every level.
    pub fn new(program: &Program) -> Result<Controller, ProgramError> {
        if program.version != PROGRAM_VERSION {
            return Err(ProgramError::Version {
                found: program.version,
            });
        }
        let has_loads = program
            .thermal
            .as_ref()
            .is_some_and(|t| t.minimax.is_some() || t.weighted.is_some());
        if has_loads && program.formulation == crate::program::Formulation::Nullspace {
            return Err(ProgramError::Unsupported(
                "thermal load terms with the nullspace formulation",
            ));
        }
        let selfcontact = program.contacts.iter().any(|c| c.other_frame.is_some());
        if selfcontact && program.formulation == crate::program::Formulation::Nullspace {
            return Err(ProgramError::Unsupported(
                "self-collision (`between`) contacts with formulation = \"nullspace\" (use \"inverse_dynamics\")",
            ));
        }
        let model = &program.model;
        let nv = model.nv();
        let nj = model.nj();
        if program.controlled.len() != nj {
            return Err(ProgramError::Unsupported(
                "locked (uncontrolled) joints: list every joint in robot.controlled_joints",
            ));
        }
        let mut offset = nv;
        let mut contacts: Vec<ContactRows> = Vec::with_capacity(program.contacts.len());
        for c in &program.contacts {
            let mut r = ContactRows::new(c, offset);
            if let Some(other) = c.other_frame {
                let bad = ProgramError::Unsupported(
                    "a `between` contact whose frames are on bodies with no joint between them",
                );
                let (a, b) = match (model.frames.get(c.frame), model.frames.get(other)) {
                    (Some(fa), Some(fb)) => (fa.body, fb.body),
                    _ => return Err(bad),
                };
                r = r.between(model, a, b).map_err(|()| bad)?;
            }
            offset += r.d;
            contacts.push(r);
        }
        let nw_end = offset;
        let minimax = program
            .thermal
            .as_ref()
            .is_some_and(|t| t.minimax.is_some());
        let n = offset + usize::from(minimax);
        let loads = Loads::new(program, n);
        let joint_limits = program.limits.position || program.limits.velocity;
        let plan = Plan {
            rows: RowMap::new(model, &contacts, joint_limits, &loads),
            contacts,
            n,
            nw_end,
        };
        let _ = nj;
        let ws = Workspace::new(program, &plan, loads);
        Ok(Controller {
            formulation: formulation::select(program, &plan, &ws),
            state: State::new(program),
            ws,
            plan,
            program: program.clone(),
            initialized: false,
        })
    }

    /// The program this controller executes.
    pub fn program(&self) -> &Program {
        &self.program
    }

    /// Dynamics data of the last tick.
    pub fn data(&self) -> &dynamics::Data {
        &self.ws.data
    }

    /// The QP of priority level `k` as assembled in the last tick (for tests and diagnostics).
    pub fn level_problem(&self, k: usize) -> &QpProblem {
        self.formulation
            .level_problem(k)
            .expect("a QP formulation and an existing level")
    }

    /// Level `k`'s full QP as assembled from the last tick's data, whatever the backend (for
    /// tests and diagnostics; allocates).
    pub fn full_problem(&self, k: usize) -> QpProblem {
        let parts = formulation::full::Parts {
            program: &self.program,
            plan: &self.plan,
            ws: &self.ws,
        };
        self.formulation
            .full_problem(parts, k)
            .expect("a QP formulation")
    }

    /// Number of QP variables.
    pub fn n(&self) -> usize {
        self.plan.n
    }

    /// A command buffer sized for this controller.
    pub fn command(&self) -> Command {
        let nv = self.program.model.nv();
        Command {
            tau: vec![0.0; self.program.model.nj()],
            vdot: vec![0.0; nv],
            forces: vec![0.0; self.plan.nw_end - nv],
            load_ratio: None,
            safe: true,
        }
    }

    /// The task named `name`.
    pub fn task(&self, name: &str) -> Option<TaskHandle> {
        self.program
            .tasks
            .iter()
            .position(|t| t.name == name)
            .map(TaskHandle)
    }

    /// The contact named `name`.
    pub fn contact(&self, name: &str) -> Option<ContactHandle> {
        self.program
            .contacts
            .iter()
            .position(|c| c.name == name)
            .map(ContactHandle)
    }

    /// Sets a task's reference: position (CoM/position 3, orientation quaternion `[w x y z]`,
    /// frame and relative pose 7, posture one angle per joint, angular momentum 3), velocity and
    /// feedforward acceleration (task dimension each). Returns `false` (and changes nothing) on
    /// a length mismatch or a non-finite value.
    pub fn set_reference(&mut self, h: TaskHandle, pos: &[f64], vel: &[f64], acc: &[f64]) -> bool {
        let t = &mut self.state.tasks[h.0];
        let ok = pos.len() == t.pos.len()
            && vel.len() == t.vel.len()
            && acc.len() == t.acc.len()
            && pos.iter().chain(vel).chain(acc).all(|x| x.is_finite());
        if ok {
            t.pos.copy_from_slice(pos);
            t.vel.copy_from_slice(vel);
            t.acc.copy_from_slice(acc);
            t.has_pos = true;
        }
        ok
    }

    /// Current position reference of a task.
    pub fn reference(&self, h: TaskHandle) -> &[f64] {
        &self.state.tasks[h.0].pos
    }

    /// Current error `p_ref − p` of a task (full dimension), as of the last tick.
    pub fn task_error(&self, h: TaskHandle) -> &[f64] {
        self.ws.tasks[h.0].error()
    }

    /// Activates or releases a contact from the next tick on (no allocation).
    pub fn set_contact_active(&mut self, h: ContactHandle, active: bool) {
        self.state.contacts[h.0].active = active;
    }

    /// Changes a contact's normal-force bounds while active (N), e.g. to ramp its load before a
    /// release or after a touch-down. Returns `false` (and changes nothing) unless
    /// `0 ≤ fmin ≤ fmax` (`fmax` may be infinite).
    pub fn set_contact_force_bounds(&mut self, h: ContactHandle, fmin: f64, fmax: f64) -> bool {
        let ok = fmin.is_finite() && fmin >= 0.0 && fmax >= fmin;
        if ok {
            let c = &mut self.state.contacts[h.0];
            c.fmin = fmin;
            c.fmax = fmax;
        }
        ok
    }

    /// Changes the torque bounds of joint `joint` (N m) from the next tick on. Returns `false`
    /// (and changes nothing) for an unknown joint or `lower > upper` or NaN.
    pub fn set_torque_limits(&mut self, joint: usize, lower: f64, upper: f64) -> bool {
        let s = &mut self.state;
        let ok = joint < s.torque_lower.len() && lower <= upper;
        if ok {
            s.torque_lower[joint] = lower;
            s.torque_upper[joint] = upper;
        }
        ok
    }

    /// Whether a contact is active.
    pub fn contact_active(&self, h: ContactHandle) -> bool {
        self.state.contacts[h.0].active
    }

    /// Force variables of a contact in `cmd` (normal frame).
    pub fn contact_forces<'c>(&self, h: ContactHandle, cmd: &'c Command) -> &'c [f64] {
        let c = &self.plan.contacts[h.0];
        let nv = self.program.model.nv();
        &cmd.forces[c.offset - nv..c.offset - nv + c.d]
    }

    /// Net wrench `(f, n)` of a contact in its contact frame from `cmd`.
    pub fn contact_wrench(&self, h: ContactHandle, cmd: &Command) -> [f64; 6] {
        let c = &self.plan.contacts[h.0];
        let w = self.contact_forces(h, cmd);
        let mut out = [0.0; 6];
        for (k, wk) in w.iter().enumerate() {
            for (r, o) in out.iter_mut().enumerate() {
                *o += c.g_col(k)[r] * wk;
            }
        }
        out
    }

    /// The controller's motor temperature estimate (programs with `[thermal]`): stepped with
    /// every command `step` writes, safe commands included.
    pub fn thermal(&self) -> Option<&ThermalModel> {
        self.state.thermal.as_ref()
    }

    /// The temperature estimate, to overwrite with measured temperatures.
    pub fn thermal_mut(&mut self) -> Option<&mut ThermalModel> {
        self.state.thermal.as_mut()
    }

    /// Constraint violations of the last nullspace tick's solution (`None` for the QP
    /// formulation).
    pub fn nullspace_report(&self) -> Option<&NullspaceReport> {
        self.formulation.nullspace_report()
    }

    /// Describes an error with block and task names (allocates: for logs).
    pub fn describe(&self, e: &StepError) -> String {
        e.describe(&self.program)
    }

    /// Runs one control tick at state `(q, v)` and writes the torques into `cmd`.
    pub fn step(&mut self, q: &[f64], v: &[f64], cmd: &mut Command) -> Result<TickInfo, StepError> {
        let result = self.tick(q, v, cmd);
        if let Some(m) = &mut self.state.thermal {
            // Lengths match by construction; a failure leaves the estimate unchanged.
            let _ = m.step(&cmd.tau);
        }
        result
    }

    fn tick(&mut self, q: &[f64], v: &[f64], cmd: &mut Command) -> Result<TickInfo, StepError> {
        let model = &self.program.model;
        let (nq, nv) = (model.nq(), model.nv());
        if q.len() != nq || v.len() != nv || cmd.tau.len() != model.nj() {
            self.zero_command(cmd);
            return Err(StepError::StateSize {
                expected_q: nq,
                expected_v: nv,
                got_q: q.len(),
                got_v: v.len(),
            });
        }
        if let Some(i) = q.iter().position(|x| !x.is_finite()) {
            self.zero_command(cmd);
            return Err(StepError::NonFiniteState {
                field: StateField::Q,
                index: i,
            });
        }
        if let Some(i) = v.iter().position(|x| !x.is_finite()) {
            self.zero_command(cmd);
            return Err(StepError::NonFiniteState {
                field: StateField::V,
                index: i,
            });
        }
        let t0 = std::time::Instant::now();
        dynamics::compute_all(model, &mut self.ws.data, q, v);
        let dynamics_time = t0.elapsed().as_secs_f64();
        if !self.initialized {
            for (t, r) in self.ws.tasks.iter().zip(&mut self.state.tasks) {
                if !r.has_pos {
                    t.capture(model, &self.ws.data, q, r);
                }
            }
            self.initialized = true;
        }
        let t1 = std::time::Instant::now();
        self.ws
            .assemble(&self.program, &self.plan, &self.state, q, v);
        let tick = Tick {
            program: &self.program,
            plan: &self.plan,
            state: &self.state,
            ws: &mut self.ws,
            q,
            v,
        };
        match self.formulation.step(tick, cmd) {
            Ok(mut info) => {
                info.dynamics_time = dynamics_time;
                info.assembly_time = t1.elapsed().as_secs_f64() - info.solve_time;
                Ok(info)
            }
            Err(e) => {
                self.safe_command(v, cmd);
                Err(e)
            }
        }
    }

    fn zero_command(&self, cmd: &mut Command) {
        cmd.tau.fill(0.0);
        cmd.vdot.fill(0.0);
        cmd.forces.fill(0.0);
        cmd.load_ratio = None;
        cmd.safe = true;
    }

    /// `τ = g_a(q) − d q̇_a`, clamped to the torque limits (the state is finite here).
    fn safe_command(&self, v: &[f64], cmd: &mut Command) {
        let model = &self.program.model;
        let s = &self.state;
        for k in 0..model.nj() {
            let i = model.joint_v_index(k);
            let t = self.ws.data.gravity[i] - SAFE_DAMPING * v[i];
            cmd.tau[k] = if t.is_finite() {
                t.clamp(s.torque_lower[k], s.torque_upper[k])
            } else {
                0.0
            };
        }
        cmd.vdot.fill(0.0);
        cmd.forces.fill(0.0);
        cmd.load_ratio = None;
        cmd.safe = true;
    }
}
