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
//! | live retuning           | `retune.rs`: weights, gains, friction, limits, program swap  |
//!
//! # Condensing (dense backend)
//!
//! The hard equalities (floating-base rows and contact rows) are the same in every level, so with
//! the dense backend they are eliminated once per tick: `x = x_p + Z z` with `Z` an orthonormal
//! basis of their null space (Householder QR of `Eᵀ`), and every level solves a QP over `z`
//! (`n − 18` variables on two 6D feet) with no hard equality, its inequality rows `C Z` and its
//! Hessian `Zᵀ H Z` built from the weighted task rows times `Z`. The active-set solver then spends
//! its iterations on inequalities only (see `formulation/condensed.rs`). Exact friction cones are
//! solved there too, in rounds of one QP each that linearise every cone and add its curvature
//! (`formulation/cones.rs`, docs/method.md §5.1). The conic backend solves the full QP with its
//! second-order cones (`formulation/full.rs`); `Controller::full_problem` (feature `diagnostics`)
//! rebuilds it for any backend, for tests and `wbc::check`.
//!
//! # Failure and the safe command
//!
//! On any error `step` still writes a defined **safe command** into the output: gravity
//! compensation with joint damping, `τ = g_a(q) − d · q̇_a` clamped to the torque limits
//! (`d` = [`SAFE_DAMPING`]); when the state itself is not finite, `τ = 0`. The returned
//! [`StepError`] names the level and the constraint block involved. A solution that violates a
//! hard constraint by more than [`HARD_TOLERANCE`] is never returned as a success.

mod block;
mod compensation;
mod contact_cost;
mod error;
mod flat;
mod formulation;
mod load;
mod reference;
mod retune;
mod servo;
mod state;
mod task;
mod workspace;

pub use error::{Block, RowRef, StateField, StepError};
pub use formulation::{NullspaceReport, PositionReport};
pub use reference::{Orientation, Pose, Position, SetError, Target};
pub use retune::SwapError;

use crate::dynamics;
use crate::program::{Program, PROGRAM_VERSION};
use crate::thermal::ThermalModel;
use block::contact::ContactRows;
use block::RowMap;
use formulation::{Formulation, Tick};
use load::Loads;
use reference::TargetKind;
use state::State;
use std::sync::atomic::{AtomicU64, Ordering};
use workspace::Workspace;

/// Joint damping of the safe command (N m s/rad).
pub const SAFE_DAMPING: f64 = 1.0;
/// Largest accepted violation of a hard constraint by a returned solution.
pub const HARD_TOLERANCE: f64 = 1e-6;
/// Minimal diagonal added to every level's Hessian so each QP is strictly convex.
const MIN_REGULARIZATION: f64 = 1e-9;

/// Identity of a controller: handles and commands carry their controller's.
static NEXT_ID: AtomicU64 = AtomicU64::new(1);

/// Handle to a task, resolved once by name ([`Controller::task`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TaskHandle {
    index: usize,
    owner: u64,
}

/// Handle to a contact, resolved once by name ([`Controller::contact`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ContactHandle {
    index: usize,
    owner: u64,
}

/// Handle to a controlled joint, resolved once by name ([`Controller::joint`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct JointHandle {
    index: usize,
    owner: u64,
}

impl JointHandle {
    /// The joint's index in the `q`/`v` joint order (and in [`Command::tau`]).
    pub fn index(&self) -> usize {
        self.index
    }
}

/// What one tick produced, sized for one controller ([`Controller::command`]). The outputs are
/// readable, not resizable; [`Controller::step`] refuses a command of another controller.
#[derive(Clone, Debug)]
pub struct Command {
    tau: Vec<f64>,
    vdot: Vec<f64>,
    forces: Vec<f64>,
    load_ratio: Option<f64>,
    safe: bool,
    q: Vec<f64>,
    gains: Vec<f64>,
    servo_offset: Vec<f64>,
    servo_velocity: Vec<f64>,
    owner: u64,
}

impl Command {
    /// Joint torques (nj, the `q`/`v` joint order): the command to send.
    pub fn tau(&self) -> &[f64] {
        &self.tau
    }

    /// Accelerations `v̇` of the solution (nv).
    pub fn vdot(&self) -> &[f64] {
        &self.vdot
    }

    /// Contact force variables of the solution, contact after contact (normal frames).
    pub fn forces(&self) -> &[f64] {
        &self.forces
    }

    /// The epigraph variable `t` of the minimax load term (`max_j |τ_j|/τmct,j` at the
    /// optimum), when the program has one and the tick succeeded.
    pub fn load_ratio(&self) -> Option<f64> {
        self.load_ratio
    }

    /// Whether [`Command::tau`] is the safe command (the tick failed).
    pub fn is_safe(&self) -> bool {
        self.safe
    }

    /// Position formulation: the commanded joint angles `q^c` (nj, eq. 9) to send to position
    /// servos. After a failed tick they are the last commanded angles (the safe command holds
    /// them); before the first tick, zeros. Zeros under the other formulations.
    pub fn q(&self) -> &[f64] {
        &self.q
    }

    /// Position formulation: per joint, the scale of the servo gains (1, or the `gain` of a
    /// `[contact.relieve]` while its self-contact carries load). Ones otherwise.
    pub fn gains(&self) -> &[f64] {
        &self.gains
    }

    /// Per joint, the servo target offset of the tasks with servo feedback (`[task.servo]`,
    /// docs/method.md eq. (7.5)), which [`Controller::servo_targets`] adds. Zeros without such
    /// a task, on the joints of a task whose frame a contact holds, and after a failed tick.
    pub fn servo_offset(&self) -> &[f64] {
        &self.servo_offset
    }

    /// Per joint, the servo velocity target offset of the same tasks: eq. (7.5) on the task's
    /// velocity error `v_ref − J v`, unclamped, which [`Controller::servo_targets`] adds to `q̇_d`
    /// (the servo's damping then acts on the task's velocity error). Zeros where
    /// [`Command::servo_offset`] is.
    pub fn servo_velocity(&self) -> &[f64] {
        &self.servo_velocity
    }
}

/// Statistics of a successful tick.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TickInfo {
    /// QP iterations summed over levels.
    pub iterations: usize,
    /// QP solves of the exact cones' rounds, summed over levels (dense backend with
    /// `cone = "exact"`; 0 otherwise): how many linearisations a tick needed.
    pub cone_rounds: usize,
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
    id: u64,
    program: Program,
    plan: Plan,
    state: State,
    ws: Workspace,
    formulation: Box<dyn Formulation>,
    initialized: bool,
    /// The state the tick is assembled at when the formulation asks for one other than the
    /// measured (`nq`, `nv`).
    q_asm: Vec<f64>,
    v_asm: Vec<f64>,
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
    /// The program's variable layout is not the one the runtime executes for its contacts and
    /// load terms (a hand-edited or foreign `program.json`): which block, and what was expected.
    Layout(String),
}

impl std::fmt::Display for ProgramError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ProgramError::Version { found } => write!(
                f,
                "program format version {found}, this runtime reads {PROGRAM_VERSION}"
            ),
            ProgramError::Unsupported(s) => write!(f, "unsupported program feature: {s}"),
            ProgramError::Layout(s) => write!(
                f,
                "the program's layout does not match its contacts: {s}; recompile the task file"
            ),
        }
    }
}

impl std::error::Error for ProgramError {}

/// Why [`Controller::from_file`] failed.
#[derive(Debug)]
pub enum LoadError {
    /// The file could not be read or is not a program of this format version.
    Read(wbc_program::json::ReadError),
    /// The program cannot be instantiated.
    Program(ProgramError),
}

impl std::fmt::Display for LoadError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            LoadError::Read(e) => write!(f, "{e}"),
            LoadError::Program(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for LoadError {}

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
        if program.levels.is_empty() {
            // The compiler refuses it (E114); a hand-edited program.json must not reach `step`.
            return Err(ProgramError::Unsupported(
                "a program without any priority level (no task and no load term)",
            ));
        }
        let model = &program.model;
        let nv = model.nv();
        let nj = model.nj();
        if let Some(c) = &program.compensation {
            compensation::validate(c, nj).map_err(ProgramError::Unsupported)?;
        }
        if program.formulation == crate::program::Formulation::Nullspace
            && program.contacts.iter().any(|c| c.regularization.is_some())
        {
            return Err(ProgramError::Unsupported(
                "a contact wrench regularisation with formulation = \"nullspace\"",
            ));
        }
        if program.formulation == crate::program::Formulation::Position {
            position_contract(program)?;
        }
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
        check_variables(program, &contacts, n)?;
        let loads = Loads::new(program, n);
        let joint_limits = program.limits.position || program.limits.velocity;
        let plan = Plan {
            rows: RowMap::new(model, &contacts, joint_limits, &loads),
            contacts,
            n,
            nw_end,
        };
        let _ = nj;
        let mut ws = Workspace::new(program, &plan, loads);
        let formulation = formulation::select(program, &plan, &ws);
        ws.full_inequalities = formulation.reads_full_inequalities();
        Ok(Controller {
            id: NEXT_ID.fetch_add(1, Ordering::Relaxed),
            formulation,
            state: State::new(program),
            ws,
            plan,
            program: program.clone(),
            initialized: false,
            q_asm: vec![0.0; model.nq()],
            v_asm: vec![0.0; model.nv()],
        })
    }

    /// The program this controller executes.
    pub fn program(&self) -> &Program {
        &self.program
    }

    /// Dynamics data of the last tick, at the state it was assembled at: the measured one, or
    /// under `formulation = "position"` the commanded configuration (docs/method.md §6.8).
    /// Filled by [`dynamics::compute_tick`]: the frames' placements are not stored (use
    /// [`dynamics::frame_placement`]).
    pub fn data(&self) -> &dynamics::Data {
        &self.ws.data
    }

    /// Loads a compiled `program.json` (written by `wbc-compile -o`) and instantiates it.
    pub fn from_file(path: impl AsRef<std::path::Path>) -> Result<Controller, LoadError> {
        let program = wbc_program::json::read(path.as_ref()).map_err(LoadError::Read)?;
        Controller::new(&program).map_err(LoadError::Program)
    }

    /// The QP of priority level `k` as assembled in the last tick (QP introspection for tests
    /// and `wbc::check`, feature `diagnostics`).
    #[cfg(feature = "diagnostics")]
    pub fn level_problem(&self, k: usize) -> &crate::qp::QpProblem {
        self.formulation
            .level_problem(k)
            .expect("a QP formulation and an existing level")
    }

    /// The minimiser of level `k`'s QP ([`level_problem`](Self::level_problem)) from the last
    /// tick, in that QP's variables: the condensed `z` on the dense backend, `x` otherwise
    /// (feature `diagnostics`; e.g. for exporting the QPs with their solutions).
    #[cfg(feature = "diagnostics")]
    pub fn level_solution(&self, k: usize) -> &[f64] {
        self.formulation
            .level_solution(k)
            .expect("a QP formulation and an existing level")
    }

    /// Level `k`'s full QP as assembled from the last tick's data, whatever the backend (QP
    /// introspection for tests and `wbc::check`, feature `diagnostics`; allocates).
    #[cfg(feature = "diagnostics")]
    pub fn full_problem(&self, k: usize) -> crate::qp::QpProblem {
        let parts = formulation::full::Parts {
            program: &self.program,
            plan: &self.plan,
            ws: &self.ws,
            state: &self.state,
        };
        self.formulation
            .full_problem(parts, k)
            .expect("a QP formulation")
    }

    /// Test hook (feature `diagnostics`): with `on`, the dense backend eliminates the hard
    /// equalities with the orthonormal QR basis in every tick instead of the structured one
    /// (docs/method.md §5); the same optimum either way, up to rounding.
    #[cfg(feature = "diagnostics")]
    pub fn force_qr_elimination(&mut self, on: bool) {
        self.formulation.force_qr_basis(on);
    }

    /// Whether the last tick eliminated the hard equalities with the structured basis (`None`
    /// off the condensed dense path; feature `diagnostics`).
    #[cfg(feature = "diagnostics")]
    pub fn structured_elimination(&self) -> Option<bool> {
        self.formulation.structured_basis()
    }

    /// Number of QP variables.
    pub fn n(&self) -> usize {
        self.plan.n
    }

    /// `(full n, solved n)`: the variables of `x = [v̇; w(; t)]`, and those of the QP each
    /// level's backend solves — `n` minus the hard equality rows when the dense backend
    /// condenses them (see the module docs), `n` otherwise. What `wbc-compile --explain` prints.
    pub fn qp_size(&self) -> (usize, usize) {
        let n = self.plan.n;
        (n, self.formulation.level_problem(0).map_or(n, |qp| qp.n()))
    }

    /// A command buffer sized for this controller (the safe zero command until a tick).
    pub fn command(&self) -> Command {
        let nv = self.program.model.nv();
        Command {
            tau: vec![0.0; self.program.model.nj()],
            vdot: vec![0.0; nv],
            forces: vec![0.0; self.plan.nw_end - nv],
            load_ratio: None,
            safe: true,
            q: vec![0.0; self.program.model.nj()],
            gains: vec![1.0; self.program.model.nj()],
            servo_offset: vec![0.0; self.program.model.nj()],
            servo_velocity: vec![0.0; self.program.model.nj()],
            owner: self.id,
        }
    }

    /// The task named `name`.
    pub fn task(&self, name: &str) -> Option<TaskHandle> {
        self.program
            .tasks
            .iter()
            .position(|t| t.name == name)
            .map(|index| TaskHandle {
                index,
                owner: self.id,
            })
    }

    /// The contact named `name`.
    pub fn contact(&self, name: &str) -> Option<ContactHandle> {
        self.program
            .contacts
            .iter()
            .position(|c| c.name == name)
            .map(|index| ContactHandle {
                index,
                owner: self.id,
            })
    }

    /// The controlled joint named `name` (a URDF joint name).
    pub fn joint(&self, name: &str) -> Option<JointHandle> {
        let model = &self.program.model;
        (0..model.nj())
            .find(|&k| model.joint(k).name == name)
            .map(|index| JointHandle {
                index,
                owner: self.id,
            })
    }

    fn own(&self, owner: u64) -> Result<(), SetError> {
        if owner == self.id {
            Ok(())
        } else {
            Err(SetError::ForeignHandle)
        }
    }

    /// The index of an own task handle; panics on a handle of another controller (getters).
    fn task_index(&self, h: TaskHandle) -> usize {
        assert!(h.owner == self.id, "task handle of another controller");
        h.index
    }

    /// The index of an own contact handle; panics on a handle of another controller (getters).
    fn contact_index(&self, h: ContactHandle) -> usize {
        assert!(h.owner == self.id, "contact handle of another controller");
        h.index
    }

    /// Sets a task's reference from the next tick on: its target in the type of its kind
    /// ([`Target::Position`] for com, position and angular momentum tasks, [`Target::Orientation`]
    /// for orientation tasks, [`Target::Pose`] for frame and relative pose tasks,
    /// [`Target::Joints`] for posture tasks), its velocity and its feedforward acceleration (task
    /// dimension each: 3, 6 for poses, one per joint). Changes nothing on an error.
    #[must_use = "a rejected reference leaves the previous one"]
    pub fn set_reference(
        &mut self,
        h: TaskHandle,
        target: Target<'_>,
        vel: &[f64],
        acc: &[f64],
    ) -> Result<(), SetError> {
        self.own(h.owner)?;
        let kind = TargetKind::of(&self.program.tasks[h.index].kind);
        if target.kind() != kind {
            return Err(SetError::WrongKind);
        }
        let t = &mut self.state.tasks[h.index];
        SetError::check_finite(t.vel.len(), &[vel, acc])?;
        if !target.finite() {
            return Err(SetError::NonFinite);
        }
        let len = t.pos.len();
        if !target.write(&mut t.pos) {
            return Err(SetError::Length {
                expected: len,
                got: target.joints().map_or(0, <[f64]>::len),
            });
        }
        t.vel.copy_from_slice(vel);
        t.acc.copy_from_slice(acc);
        t.has_pos = true;
        Ok(())
    }

    /// Zeroes the integral action and the disturbance estimate of every task that has one
    /// (`[task.integral]`, `[task.disturbance]`, docs/method.md eqs. (7.1), (7.4)), e.g. after
    /// the robot was put down or its payload changed. Setting a reference does not reset them:
    /// the load they hold does not change with the reference.
    pub fn reset_integrals(&mut self) {
        for t in &mut self.ws.tasks {
            t.reset_integral();
        }
    }

    /// Current position reference of a task (captured at the first tick unless given).
    ///
    /// # Panics
    /// On a handle of another controller.
    pub fn reference(&self, h: TaskHandle) -> Target<'_> {
        let i = self.task_index(h);
        Target::read(
            TargetKind::of(&self.program.tasks[i].kind),
            &self.state.tasks[i].pos,
        )
    }

    /// Current error of a task (full dimension), as of the last tick: `p_ref − p`, or the
    /// orientation error `log(R_ref Rᵀ)` on orientation rows.
    ///
    /// # Panics
    /// On a handle of another controller.
    pub fn task_error(&self, h: TaskHandle) -> &[f64] {
        self.ws.tasks[self.task_index(h)].error()
    }

    /// Activates or releases a contact from the next tick on (no allocation).
    #[must_use = "a foreign handle changes nothing"]
    pub fn set_contact_active(&mut self, h: ContactHandle, active: bool) -> Result<(), SetError> {
        self.own(h.owner)?;
        self.state.contacts[h.index].active = active;
        Ok(())
    }

    /// Changes a contact's normal-force bounds while active (N), e.g. to ramp its load before a
    /// release or after a touch-down. Requires `0 ≤ fmin ≤ fmax` (`fmax` may be infinite);
    /// changes nothing on an error.
    #[must_use = "rejected bounds leave the previous ones"]
    pub fn set_contact_force_bounds(
        &mut self,
        h: ContactHandle,
        fmin: f64,
        fmax: f64,
    ) -> Result<(), SetError> {
        self.own(h.owner)?;
        if !(fmin.is_finite() && fmin >= 0.0 && fmax >= fmin) {
            return Err(SetError::Bounds);
        }
        let c = &mut self.state.contacts[h.index];
        c.fmin = fmin;
        c.fmax = fmax;
        Ok(())
    }

    /// Changes the torque bounds of a joint (N m) from the next tick on. Requires
    /// `lower ≤ upper` (no NaN); changes nothing on an error.
    #[must_use = "rejected limits leave the previous ones"]
    pub fn set_torque_limits(
        &mut self,
        joint: JointHandle,
        lower: f64,
        upper: f64,
    ) -> Result<(), SetError> {
        self.own(joint.owner)?;
        if lower.is_nan() || upper.is_nan() || lower > upper {
            return Err(SetError::Bounds);
        }
        self.state.torque_lower[joint.index] = lower;
        self.state.torque_upper[joint.index] = upper;
        Ok(())
    }

    /// Whether a contact is active.
    ///
    /// # Panics
    /// On a handle of another controller.
    pub fn contact_active(&self, h: ContactHandle) -> bool {
        self.state.contacts[self.contact_index(h)].active
    }

    /// Force variables of a contact in `cmd` (normal frame).
    ///
    /// # Panics
    /// On a handle or command of another controller.
    pub fn contact_forces<'c>(&self, h: ContactHandle, cmd: &'c Command) -> &'c [f64] {
        assert!(cmd.owner == self.id, "command of another controller");
        let c = &self.plan.contacts[self.contact_index(h)];
        let nv = self.program.model.nv();
        &cmd.forces[c.offset - nv..c.offset - nv + c.d]
    }

    /// Net wrench `(f, n)` of a contact in its contact frame from `cmd`.
    ///
    /// # Panics
    /// On a handle or command of another controller.
    pub fn contact_wrench(&self, h: ContactHandle, cmd: &Command) -> [f64; 6] {
        let c = &self.plan.contacts[self.contact_index(h)];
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

    /// The position formulation's damping offsets, line and approach states as of the last
    /// tick (`None` for the other formulations).
    pub fn position_report(&self) -> Option<PositionReport<'_>> {
        self.formulation.position()
    }

    /// Position formulation: the wrench `(f, n)` measured on a contact (force/torque sensor),
    /// on the robot, in the contact frame at its origin (6 values; a point contact takes 3, the
    /// force). Held until set again. A contact never measured uses its last commanded wrench
    /// (open loop, docs/method.md §6.8). Changes nothing on an error.
    #[must_use = "a rejected wrench leaves the previous one"]
    pub fn set_measured_wrench(&mut self, h: ContactHandle, w: &[f64]) -> Result<(), SetError> {
        self.own(h.owner)?;
        SetError::check_finite(self.program.contacts[h.index].motion_dim(), &[w])?;
        let m = &mut self.state.measured;
        m.wrench[h.index] = [0.0; 6];
        m.wrench[h.index][..w.len()].copy_from_slice(w);
        m.wrench_set[h.index] = true;
        Ok(())
    }

    /// Position formulation: the measured joint torques `τ^a` (nj, N m; e.g. from the servo
    /// model or current sensing), held until set again. Without them `τ^a` is the quasi-static
    /// `g_a − Σ J_aᵀ w^a`. Changes nothing on an error.
    #[must_use = "rejected torques leave the previous ones"]
    pub fn set_measured_torques(&mut self, tau: &[f64]) -> Result<(), SetError> {
        SetError::check_finite(self.program.model.nj(), &[tau])?;
        self.state.measured.torque.copy_from_slice(tau);
        self.state.measured.torque_set = true;
        Ok(())
    }

    /// Describes an error with block and task names (allocates: for logs).
    pub fn describe(&self, e: &StepError) -> String {
        e.describe(&self.program)
    }

    /// Runs one control tick at state `(q, v)` and writes the torques into `cmd`. Never panics:
    /// a wrong-length state, a non-finite value or a command of another controller is an error
    /// (with the zero torque written where the buffers allow), and so is any failure of the
    /// tick (with the safe command written).
    #[must_use = "on an error the command holds the safe command"]
    pub fn step(&mut self, q: &[f64], v: &[f64], cmd: &mut Command) -> Result<TickInfo, StepError> {
        if cmd.owner != self.id {
            // Buffers sized for another program: zero what is there, leave the sizes.
            self.zero_command(cmd);
            return Err(StepError::ForeignCommand);
        }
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
        if q.len() != nq || v.len() != nv {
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
        let (qa, va) = if self
            .formulation
            .assembly_state(q, v, &mut self.q_asm, &mut self.v_asm)
        {
            (&self.q_asm[..], &self.v_asm[..])
        } else {
            (q, v)
        };
        dynamics::compute_tick(model, &mut self.ws.data, qa, va);
        let dynamics_time = t0.elapsed().as_secs_f64();
        if !self.initialized {
            for (t, r) in self.ws.tasks.iter().zip(&mut self.state.tasks) {
                if !r.has_pos {
                    t.capture(model, &self.ws.data, qa, r);
                }
            }
            self.initialized = true;
        }
        let t1 = std::time::Instant::now();
        self.ws
            .assemble(&self.program, &self.plan, &self.state, qa, va);
        let tick = Tick {
            program: &self.program,
            plan: &self.plan,
            state: &self.state,
            ws: &mut self.ws,
            q: qa,
            v: va,
        };
        match self.formulation.step(tick, cmd) {
            Ok(mut info) => {
                for t in &mut self.ws.tasks {
                    t.record_plan(&cmd.vdot);
                }
                // Eq. (7.5): the errors of tasks with servo feedback, for the servo targets.
                cmd.servo_offset.fill(0.0);
                cmd.servo_velocity.fill(0.0);
                let s = &self.state;
                for ((t, p), r) in self.ws.tasks.iter().zip(&self.program.tasks).zip(&s.tasks) {
                    let out = (&mut cmd.servo_offset[..], &mut cmd.servo_velocity[..]);
                    t.add_servo_offset(p, r, |c| s.contacts[c].active, out);
                }
                if let Some(c) = &self.program.compensation {
                    let s = &self.state;
                    compensation::apply(
                        c,
                        model,
                        v,
                        &s.torque_lower,
                        &s.torque_upper,
                        &mut cmd.tau,
                    );
                }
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
        cmd.servo_offset.fill(0.0);
        cmd.servo_velocity.fill(0.0);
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
        cmd.servo_offset.fill(0.0);
        cmd.servo_velocity.fill(0.0);
        cmd.load_ratio = None;
        cmd.safe = true;
    }
}

/// What the position formulation cannot execute (the compiler refuses it first, `E116`–`E119`).
fn position_contract(program: &Program) -> Result<(), ProgramError> {
    use crate::program::{Backend, Cone, TaskKind};
    if program.solver.backend != Backend::Dense
        || program.contacts.iter().any(|c| c.cone == Cone::Exact)
    {
        return Err(ProgramError::Unsupported(
            "formulation = \"position\" with clarabel or an exact cone (it solves on the dense backend)",
        ));
    }
    if program.compensation.is_some() {
        return Err(ProgramError::Unsupported(
            "[compensation] with formulation = \"position\"",
        ));
    }
    if program.tasks.iter().any(|t| {
        t.kind == TaskKind::AngularMomentum
            || t.integral.is_some()
            || t.disturbance.is_some()
            || t.servo.is_some()
    }) {
        return Err(ProgramError::Unsupported(
            "angular momentum tasks, integral action, disturbance estimates or servo feedback with formulation = \"position\"",
        ));
    }
    Ok(())
}

/// The compiler's variable layout is the one this controller executes: `v̇`, then each
/// contact's force block in program order at the columns the compiler gave it, then the
/// epigraph variable of the minimax term. A program whose layout says otherwise is refused
/// rather than silently re-laid out.
fn check_variables(
    program: &Program,
    contacts: &[ContactRows],
    n: usize,
) -> Result<(), ProgramError> {
    let layout = &program.layout;
    let nv = program.model.nv();
    let mut expected: Vec<(String, std::ops::Range<usize>)> = vec![("v̇".into(), 0..nv)];
    let mut offset = nv;
    for (c, r) in program.contacts.iter().zip(contacts) {
        expected.push((format!("w:{}", c.name), offset..offset + r.d));
        offset += r.d;
    }
    if n > offset {
        expected.push(("t:thermal.minimax".into(), offset..n));
    }
    if layout.n != n || layout.variables.len() != expected.len() {
        return Err(ProgramError::Layout(format!(
            "{} variables in {} blocks, the runtime lays out {n} in {}",
            layout.n,
            layout.variables.len(),
            expected.len()
        )));
    }
    for (b, (name, cols)) in layout.variables.iter().zip(&expected) {
        if &b.name != name || &b.cols != cols {
            return Err(ProgramError::Layout(format!(
                "block `{}` at columns {:?}, expected `{name}` at {cols:?}",
                b.name, b.cols
            )));
        }
    }
    Ok(())
}
