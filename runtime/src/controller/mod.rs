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
//! kinematic rows are reduced to one per joint (see `contact.rs`).
//!
//! # Condensing (dense backend)
//!
//! The hard equalities (floating-base rows and contact rows) are the same in every level, so with
//! the dense backend they are eliminated once per tick: `x = x_p + Z z` with `Z` an orthonormal
//! basis of their null space (Householder QR of `Eᵀ`), and every level solves a QP over `z`
//! (`n − 18` variables on two 6D feet) with no hard equality, its inequality rows `C Z` and its
//! Hessian `Zᵀ H Z` built from the weighted task rows times `Z`. The active-set solver then spends
//! its iterations on inequalities only (see `condense.rs`). The conic backend solves the full QP
//! (`full.rs`); [`Controller::full_problem`] rebuilds it for any backend, for tests.
//!
//! # Failure and the safe command
//!
//! On any error `step` still writes a defined **safe command** into the output: gravity
//! compensation with joint damping, `τ = g_a(q) − d · q̇_a` clamped to the torque limits
//! (`d` = [`SAFE_DAMPING`]); when the state itself is not finite, `τ = 0`. The returned
//! [`StepError`] names the level and the constraint block involved. A solution that violates a
//! hard constraint by more than [`HARD_TOLERANCE`] is never returned as a success.

mod condense;
mod contact;
mod error;
mod full;
mod load;
mod nullspace;
mod task;

pub use error::{Block, RowRef, StateField, StepError};
pub use nullspace::NullspaceReport;

use crate::dynamics::{self, Data, Reference};
use crate::model::Root;
use crate::program::{Backend, Program, PROGRAM_VERSION};
use crate::qp::{
    ClarabelBackend, ClarabelOptions, ConstraintRef, DenseBackend, DenseOptions, QpBackend,
    QpProblem,
};
use crate::thermal::ThermalModel;
use condense::Condensed;
use contact::ContactRows;
use load::{level_row_count, level_rows, Loads, RowSrc};
use task::TaskRows;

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

/// Offsets of the hard constraint blocks in every level's QP.
#[derive(Clone, Debug, Default)]
struct RowMap {
    /// Floating-base dynamics equality rows (0 or 6).
    fb: usize,
    /// First equality row of each contact.
    contact_eq: Vec<usize>,
    /// Hard equality rows.
    eq: usize,
    /// First inequality row of each contact's cone.
    cone: Vec<usize>,
    /// First torque-limit row.
    torque: usize,
    /// First joint-limit row (rows follow the joints), if any.
    joint_limits: Option<usize>,
    /// First epigraph row of the minimax load term (two per load joint), if any.
    load: Option<usize>,
    /// Hard inequality rows.
    ineq: usize,
    /// First second-order cone of each contact.
    soc: Vec<usize>,
}

struct Level {
    /// The level's QP: over `x` (full), or over `z` with `x = x_p + Z z` (condensed).
    qp: QpProblem,
    backend: Box<dyn QpBackend + Send>,
    /// The level's solution `x*_k` (full variables).
    x: Vec<f64>,
    /// The condensed solution `z*_k` (empty on the full path).
    z: Vec<f64>,
    /// Equality rows inherited from higher levels.
    inherited: Vec<RowSrc>,
}

/// A whole-body controller instantiated from a [`Program`].
pub struct Controller {
    program: Program,
    data: Data,
    contacts: Vec<ContactRows>,
    tasks: Vec<TaskRows>,
    levels: Vec<Level>,
    rows: RowMap,
    n: usize,
    /// End of the contact forces in `x` (`t` of the minimax term follows).
    nw_end: usize,
    /// Joint-load terms and the temperature estimate.
    loads: Loads,
    /// The hard rows (dynamics, contacts, cones, limits) over the full `x`; `H`, `g` unused.
    hard: QpProblem,
    /// Null-space condensation of the hard equalities (dense backend, linear cones).
    condensed: Option<Condensed>,
    /// Local frame Jacobian of each contact (6 × nv).
    cjac: Vec<Vec<f64>>,
    /// `K = Gᵀ J_c` per contact (d × nv, column-major): generalized force map of its forces.
    kmat: Vec<Vec<f64>>,
    /// `T = [M_a, −K_aᵀ]` (nj × n, column-major): torques as a function of `x`.
    tmat: Vec<f64>,
    /// `Tᵀ T` (n × n, column-major), shared by the levels' torque regularisation.
    tt: Vec<f64>,
    /// Scratch of the hard-constraint check: `A x`, `C x`, `K x + d`.
    check: (Vec<f64>, Vec<f64>, Vec<f64>),
    initialized: bool,
    /// State of the `nullspace` formulation (docs/method.md §3); `None` runs the QP.
    nullspace: Option<nullspace::Nullspace>,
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
        let loads = Loads::new(program, n, program.dt);
        // Hard rows.
        let mut rows = RowMap {
            fb: if model.root == Root::FreeFlyer { 6 } else { 0 },
            ..RowMap::default()
        };
        let mut eq = rows.fb;
        for c in &contacts {
            rows.contact_eq.push(eq);
            eq += c.motion_rows;
        }
        rows.eq = eq;
        let mut ineq = 0;
        let mut soc = 0;
        let mut cone_dims = Vec::new();
        for c in &contacts {
            rows.cone.push(ineq);
            ineq += c.cone_rows;
            rows.soc.push(soc);
            soc += c.soc.len();
            cone_dims.extend(std::iter::repeat_n(3, c.soc.len()));
        }
        rows.torque = ineq;
        ineq += nj;
        if program.limits.position || program.limits.velocity {
            rows.joint_limits = Some(ineq);
            ineq += nj;
        }
        if loads.epigraph_rows() > 0 {
            rows.load = Some(ineq);
            ineq += loads.epigraph_rows();
        }
        rows.ineq = ineq;

        let tasks: Vec<TaskRows> = program
            .tasks
            .iter()
            .map(|t| TaskRows::new(model, t))
            .collect();
        // The dense backend solves every level in the null space of the hard equalities; the
        // conic backend (and the dense one facing cones, which it rejects) gets the full QP.
        let condense = program.solver.backend == Backend::Dense && cone_dims.is_empty();
        let nz = n - rows.eq;
        let task_rows_max = (0..program.levels.len())
            .map(|k| level_row_count(program, k))
            .max()
            .unwrap_or(0);
        let mut levels = Vec::new();
        let mut inherited: Vec<RowSrc> = Vec::new();
        for k in 0..program.levels.len() {
            let qp = if condense {
                QpProblem::new(nz, inherited.len(), rows.ineq)
            } else {
                QpProblem::with_cones(n, rows.eq + inherited.len(), rows.ineq, &cone_dims)
            };
            let backend: Box<dyn QpBackend + Send> = match program.solver.backend {
                Backend::Dense => Box::new(DenseBackend::for_problem(
                    &qp,
                    DenseOptions {
                        max_iter: program.solver.max_iterations as usize,
                        ..DenseOptions::default()
                    },
                )),
                Backend::Clarabel => Box::new(ClarabelBackend::new(
                    &qp,
                    ClarabelOptions {
                        max_iter: program.solver.max_iterations,
                        tol_gap_abs: program.solver.tolerance,
                        tol_gap_rel: program.solver.tolerance,
                        tol_feas: program.solver.tolerance,
                        ..ClarabelOptions::default()
                    },
                )),
            };
            levels.push(Level {
                qp,
                backend,
                x: vec![0.0; n],
                z: if condense { vec![0.0; nz] } else { vec![] },
                inherited: inherited.clone(),
            });
            inherited.extend(level_rows(program, &loads, k).map(|(src, _)| src));
        }
        Ok(Controller {
            data: Data::new(model),
            cjac: vec![vec![0.0; 6 * nv]; contacts.len()],
            kmat: contacts.iter().map(|c| vec![0.0; c.d * nv]).collect(),
            tmat: vec![0.0; nj * n],
            tt: vec![0.0; n * n],
            check: (
                vec![0.0; rows.eq],
                vec![0.0; rows.ineq],
                vec![0.0; 3 * cone_dims.len()],
            ),
            hard: QpProblem::with_cones(n, rows.eq, rows.ineq, &cone_dims),
            condensed: condense.then(|| Condensed::new(n, rows.eq, nj, rows.ineq, task_rows_max)),
            nullspace: (program.formulation == crate::program::Formulation::Nullspace)
                .then(|| nullspace::Nullspace::new(program, &contacts, n)),
            contacts,
            tasks,
            levels,
            rows,
            n,
            nw_end,
            loads,
            program: program.clone(),
            initialized: false,
        })
    }

    /// The program this controller executes.
    pub fn program(&self) -> &Program {
        &self.program
    }

    /// Dynamics data of the last tick.
    pub fn data(&self) -> &Data {
        &self.data
    }

    /// The QP of priority level `k` as assembled in the last tick (for tests and diagnostics).
    pub fn level_problem(&self, k: usize) -> &QpProblem {
        &self.levels[k].qp
    }

    /// Number of QP variables.
    pub fn n(&self) -> usize {
        self.n
    }

    /// `(full n, solved n)`: the variables of `x = [v̇; w(; t)]`, and those of the QP each
    /// level's backend solves — `n` minus the hard equality rows when the dense backend
    /// condenses them (see the module docs), `n` otherwise. What `wbc-compile --explain` prints.
    pub fn qp_size(&self) -> (usize, usize) {
        (self.n, self.levels.first().map_or(self.n, |l| l.qp.n()))
    }

    /// A command buffer sized for this controller.
    pub fn command(&self) -> Command {
        let nv = self.program.model.nv();
        Command {
            tau: vec![0.0; self.program.model.nj()],
            vdot: vec![0.0; nv],
            forces: vec![0.0; self.nw_end - nv],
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
    /// frame 7, posture one angle per joint, angular momentum 3), velocity and feedforward
    /// acceleration (task dimension each). Returns `false` (and changes nothing) on a length
    /// mismatch or a non-finite value.
    pub fn set_reference(&mut self, h: TaskHandle, pos: &[f64], vel: &[f64], acc: &[f64]) -> bool {
        let t = &mut self.tasks[h.0];
        let ok = pos.len() == t.pos.len()
            && vel.len() == t.dim
            && acc.len() == t.dim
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
        &self.tasks[h.0].pos
    }

    /// Current error `p_ref − p` of a task (full dimension), as of the last tick.
    pub fn task_error(&self, h: TaskHandle) -> &[f64] {
        &self.tasks[h.0].error
    }

    /// Activates or releases a contact from the next tick on (no allocation).
    pub fn set_contact_active(&mut self, h: ContactHandle, active: bool) {
        self.contacts[h.0].active = active;
    }

    /// Changes a contact's normal-force bounds while active (N), e.g. to ramp its load before a
    /// release or after a touch-down. Returns `false` (and changes nothing) unless
    /// `0 ≤ fmin ≤ fmax` (`fmax` may be infinite).
    pub fn set_contact_force_bounds(&mut self, h: ContactHandle, fmin: f64, fmax: f64) -> bool {
        let ok = fmin.is_finite() && fmin >= 0.0 && fmax >= fmin;
        if ok {
            let c = &mut self.contacts[h.0];
            c.fmin = fmin;
            c.fmax = fmax;
        }
        ok
    }

    /// Changes the torque bounds of joint `joint` (N m) from the next tick on. Returns `false`
    /// (and changes nothing) for an unknown joint or `lower > upper` or NaN.
    pub fn set_torque_limits(&mut self, joint: usize, lower: f64, upper: f64) -> bool {
        let lim = &mut self.program.limits;
        let ok = joint < lim.torque_lower.len() && lower <= upper;
        if ok {
            lim.torque_lower[joint] = lower;
            lim.torque_upper[joint] = upper;
        }
        ok
    }

    /// Whether a contact is active.
    pub fn contact_active(&self, h: ContactHandle) -> bool {
        self.contacts[h.0].active
    }

    /// Force variables of a contact in `cmd` (normal frame).
    pub fn contact_forces<'c>(&self, h: ContactHandle, cmd: &'c Command) -> &'c [f64] {
        let c = &self.contacts[h.0];
        let nv = self.program.model.nv();
        &cmd.forces[c.offset - nv..c.offset - nv + c.d]
    }

    /// Net wrench `(f, n)` of a contact in its contact frame from `cmd`.
    pub fn contact_wrench(&self, h: ContactHandle, cmd: &Command) -> [f64; 6] {
        let c = &self.contacts[h.0];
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
        self.loads.thermal.as_ref()
    }

    /// The temperature estimate, to overwrite with measured temperatures.
    pub fn thermal_mut(&mut self) -> Option<&mut ThermalModel> {
        self.loads.thermal.as_mut()
    }

    /// Runs one control tick at state `(q, v)` and writes the torques into `cmd`.
    pub fn step(&mut self, q: &[f64], v: &[f64], cmd: &mut Command) -> Result<TickInfo, StepError> {
        let result = self.tick(q, v, cmd);
        self.loads.heat(&cmd.tau);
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
        dynamics::compute_all(model, &mut self.data, q, v);
        let dynamics_time = t0.elapsed().as_secs_f64();
        if !self.initialized {
            for (t, tp) in self.tasks.iter_mut().zip(&self.program.tasks) {
                if !t.has_pos {
                    t.capture(model, &self.data, tp, q);
                }
            }
            self.initialized = true;
        }
        let result = if self.nullspace.is_some() {
            self.solve_nullspace(q, v, cmd)
        } else {
            self.solve(q, v, cmd)
        };
        match result {
            Ok(mut info) => {
                info.dynamics_time = dynamics_time;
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
        let lim = &self.program.limits;
        for k in 0..model.nj() {
            let i = model.joint_v_index(k);
            let t = self.data.gravity[i] - SAFE_DAMPING * v[i];
            cmd.tau[k] = if t.is_finite() {
                t.clamp(lim.torque_lower[k], lim.torque_upper[k])
            } else {
                0.0
            };
        }
        cmd.vdot.fill(0.0);
        cmd.forces.fill(0.0);
        cmd.load_ratio = None;
        cmd.safe = true;
    }

    /// Contact Jacobians, drifts and the hard rows into level 0's QP.
    fn assemble_hard(&mut self, q: &[f64], v: &[f64]) {
        let model = &self.program.model;
        let data = &self.data;
        let nv = model.nv();
        let nj = model.nj();
        let n = self.n;
        let bnv = model.base_nv();
        let rows = &self.rows;
        let qp = &mut self.hard;
        // Contact Jacobians and K = Gᵀ J.
        for (ci, c) in self.contacts.iter().enumerate() {
            let frame = self.program.contacts[ci].frame;
            let jac = &mut self.cjac[ci];
            match c.other {
                // Self-contact: J_rel = J_a(p) − J_b(p), so J_relᵀ G w is G w on a and its
                // opposite on b at the same point (docs/method.md §6, self-collision support).
                Some(b) => {
                    dynamics::relative_jacobian(model, data, frame, b, Reference::Local, jac)
                }
                None => dynamics::frame_jacobian(model, data, frame, Reference::Local, jac),
            }
            let k = &mut self.kmat[ci];
            for col in 0..nv {
                let jc = &jac[6 * col..6 * col + 6];
                for f in 0..c.d {
                    let gk = c.g_col(f);
                    k[col * c.d + f] = (0..6).map(|r| gk[r] * jc[r]).sum();
                }
            }
        }
        // T = [M_a, −K_aᵀ] (torques as a function of x).
        for col in 0..nv {
            self.tmat[col * nj..(col + 1) * nj]
                .copy_from_slice(&data.mass_matrix[col * nv + bnv..col * nv + bnv + nj]);
        }
        for (ci, c) in self.contacts.iter().enumerate() {
            let k = &self.kmat[ci];
            for f in 0..c.d {
                for j in 0..nj {
                    self.tmat[(c.offset + f) * nj + j] = -k[(bnv + j) * c.d + f];
                }
            }
        }
        {
            // Written column by column (contiguous in the column-major storage).
            let mut a = qp.a_mut();
            for col in 0..n {
                let ac = a
                    .as_mut()
                    .col_mut(col)
                    .try_as_col_major_mut()
                    .expect("column-major A")
                    .as_slice_mut();
                ac.fill(0.0);
                // Floating-base rows: M_b v̇ − K_bᵀ w = −n_b.
                if col < nv {
                    ac[..rows.fb].copy_from_slice(&data.mass_matrix[col * nv..col * nv + rows.fb]);
                }
                // Contact rows: J_c v̇ = −J̇_c v while active, w = 0 (or G w = 0) while released.
                for (ci, c) in self.contacts.iter().enumerate() {
                    let r0 = rows.contact_eq[ci];
                    let mr = c.motion_rows;
                    if col < nv {
                        if c.active && c.path.is_empty() {
                            ac[r0..r0 + mr].copy_from_slice(&self.cjac[ci][6 * col..6 * col + mr]);
                        } else if c.active {
                            // Reduced self-contact rows: J_pathᵀ J_rel.
                            let jc = &self.cjac[ci];
                            let jr = c.jac_rows;
                            for (i, &pc) in c.path.iter().enumerate() {
                                ac[r0 + i] =
                                    (0..jr).map(|r| jc[6 * pc + r] * jc[6 * col + r]).sum();
                            }
                        }
                    } else if (c.offset..c.offset + c.d).contains(&col) {
                        let f = col - c.offset;
                        for r in 0..rows.fb {
                            ac[r] = -self.kmat[ci][r * c.d + f];
                        }
                        if !c.active {
                            for r in 0..mr {
                                ac[r0 + r] = if c.d == mr {
                                    if f == r {
                                        1.0
                                    } else {
                                        0.0
                                    }
                                } else {
                                    c.g_col(f)[r]
                                };
                            }
                        }
                    }
                }
            }
        }
        {
            let b = qp.b_mut();
            for r in 0..rows.fb {
                b[r] = -data.nonlinear[r];
            }
            for (ci, c) in self.contacts.iter().enumerate() {
                let frame = self.program.contacts[ci].frame;
                let drift = match c.other {
                    Some(o) => dynamics::relative_drift(model, data, frame, o, Reference::Local),
                    None => dynamics::frame_drift(model, data, frame, Reference::Local),
                };
                let d6 = |r: usize| {
                    if r < 3 {
                        drift.lin[r]
                    } else {
                        drift.ang[r - 3]
                    }
                };
                let r0 = rows.contact_eq[ci];
                for r in 0..c.motion_rows {
                    b[r0 + r] = if !c.active {
                        0.0
                    } else if c.path.is_empty() {
                        -d6(r)
                    } else {
                        // Reduced self-contact rows: −J_pathᵀ (J̇_rel v).
                        let jc = &self.cjac[ci];
                        -(0..c.jac_rows)
                            .map(|k| jc[6 * c.path[r] + k] * d6(k))
                            .sum::<f64>()
                    };
                }
            }
        }
        {
            let mut cm = qp.c_mut();
            for (ci, c) in self.contacts.iter().enumerate() {
                let r0 = rows.cone[ci];
                for r in 0..c.cone_rows {
                    for f in 0..c.d {
                        cm[(r0 + r, c.offset + f)] = c.cone[r * c.d + f];
                    }
                }
            }
            for col in 0..n {
                cm.as_mut()
                    .col_mut(col)
                    .try_as_col_major_mut()
                    .expect("column-major C")
                    .as_slice_mut()[rows.torque..rows.torque + nj]
                    .copy_from_slice(&self.tmat[col * nj..(col + 1) * nj]);
            }
            if let Some(r0) = rows.joint_limits {
                for j in 0..nj {
                    cm[(r0 + j, bnv + j)] = 1.0;
                }
            }
            // Epigraph rows ±T_j x / τmct,j − t ≤ ∓n_a,j / τmct,j (eq. 2, first term).
            if let (Some(r0), Some(tc)) = (rows.load, self.loads.t_col) {
                for (i, j, inv) in self.loads.scaled() {
                    for col in 0..self.nw_end {
                        let a = inv * self.tmat[col * nj + j];
                        cm[(r0 + 2 * i, col)] = a;
                        cm[(r0 + 2 * i + 1, col)] = -a;
                    }
                    cm[(r0 + 2 * i, tc)] = -1.0;
                    cm[(r0 + 2 * i + 1, tc)] = -1.0;
                }
            }
        }
        {
            let lim = &self.program.limits;
            let (l, u) = qp.bounds_mut();
            for (ci, c) in self.contacts.iter().enumerate() {
                for r in 0..c.cone_rows {
                    let (lo, hi) = c.cone_bounds(r);
                    l[rows.cone[ci] + r] = lo;
                    u[rows.cone[ci] + r] = hi;
                }
            }
            for j in 0..nj {
                let na = data.nonlinear[bnv + j];
                l[rows.torque + j] = lim.torque_lower[j] - na;
                u[rows.torque + j] = lim.torque_upper[j] - na;
            }
            if let Some(r0) = rows.joint_limits {
                for j in 0..nj {
                    let (lo, hi) =
                        joint_acceleration_bounds(lim, j, q[model.joint_q_index(j)], v[bnv + j]);
                    l[r0 + j] = lo;
                    u[r0 + j] = hi;
                }
            }
            if let Some(r0) = rows.load {
                for (i, j, inv) in self.loads.scaled() {
                    let na = inv * data.nonlinear[bnv + j];
                    l[r0 + 2 * i] = f64::NEG_INFINITY;
                    u[r0 + 2 * i] = -na;
                    l[r0 + 2 * i + 1] = f64::NEG_INFINITY;
                    u[r0 + 2 * i + 1] = na;
                }
            }
        }
        // Exact friction cones: (μ f_z, f_x, f_y) in the second-order cone.
        if !qp.cone_dims().is_empty() {
            let mut k = qp.cone_k_mut();
            for (ci, c) in self.contacts.iter().enumerate() {
                for (s, &fx) in c.soc.iter().enumerate() {
                    let r0 = 3 * (rows.soc[ci] + s);
                    let col = c.offset + fx;
                    k[(r0, col + 2)] = c.mu;
                    k[(r0 + 1, col)] = 1.0;
                    k[(r0 + 2, col + 1)] = 1.0;
                }
            }
        }
        // Tᵀ T for the torque regularisation of the full QPs.
        if self.condensed.is_none() && self.program.limits.reg_torque > 0.0 {
            let t = faer::MatRef::from_column_major_slice(&self.tmat, nj, n);
            let tt = faer::MatMut::from_column_major_slice_mut(&mut self.tt, n, n);
            faer::linalg::matmul::matmul(
                tt,
                faer::Accum::Replace,
                t.transpose(),
                t,
                1.0,
                faer::Par::Seq,
            );
        }
    }

    fn solve(&mut self, q: &[f64], v: &[f64], cmd: &mut Command) -> Result<TickInfo, StepError> {
        let t0 = std::time::Instant::now();
        let mut solve_time = 0.0;
        self.loads.update_weights(&self.program);
        self.assemble_hard(q, v);
        for (t, tp) in self.tasks.iter_mut().zip(&self.program.tasks) {
            t.update(&self.program.model, &self.data, tp, q, v);
        }
        if let Some(c) = &mut self.condensed {
            c.condense_hard(
                condense::HardRows {
                    qp: &self.hard,
                    rows: &self.rows,
                    contacts: &self.contacts,
                    tmat: &self.tmat,
                },
                &self.data,
                &self.program,
                &self.loads,
            )
            .map_err(|row| StepError::Solver {
                level: 0,
                error: crate::qp::QpError::Numerical(crate::qp::Numerical::Solver(
                    "the hard equality rows are linearly dependent",
                )),
                culprit: Some(self.rows.locate(ConstraintRef::Eq(row), &[])),
            })?;
        }
        let mut info = TickInfo::default();
        for k in 0..self.levels.len() {
            if self.condensed.is_some() {
                self.assemble_condensed_level(k);
            } else {
                self.assemble_full_level(k);
            }
            let level = &mut self.levels[k];
            let ts = std::time::Instant::now();
            let result = match &self.condensed {
                Some(_) => level.backend.solve(&level.qp, &mut level.z),
                None => level.backend.solve(&level.qp, &mut level.x),
            };
            solve_time += ts.elapsed().as_secs_f64();
            match result {
                Ok(si) => {
                    info.iterations += si.iterations;
                    info.levels += 1;
                    info.active = si.active_set_size;
                    if let Some(c) = &self.condensed {
                        c.ns.expand(&level.z, &mut level.x);
                    }
                }
                Err(error) => {
                    let culprit = level.backend.conflicts().first().copied().or(match error {
                        crate::qp::QpError::Infeasible { constraint } => constraint,
                        crate::qp::QpError::Numerical(crate::qp::Numerical::ResidualTooLarge {
                            worst,
                            ..
                        }) => Some(worst),
                        _ => None,
                    });
                    // Condensed levels number only their inherited equalities.
                    let culprit = match (culprit, &self.condensed) {
                        (Some(ConstraintRef::Eq(i)), Some(_)) => {
                            Some(ConstraintRef::Eq(self.rows.eq + i))
                        }
                        (c, _) => c,
                    };
                    return Err(StepError::Solver {
                        level: k,
                        error,
                        culprit: culprit.map(|c| self.rows.locate(c, &level.inherited)),
                    });
                }
            }
        }
        let x = &self.levels[self.levels.len() - 1].x;
        // Hard constraints of the returned solution, checked independently of the solver.
        let (ax, cx, kx) = &mut self.check;
        let (worst, at) = self.hard.worst_violation_with(x, ax, cx, kx);
        info.worst_violation = worst;
        // NaN counts as a violation.
        if worst.is_nan() || worst > HARD_TOLERANCE {
            return Err(StepError::ConstraintViolated {
                at: at.map(|c| self.rows.locate(c, &[])),
                violation: worst,
            });
        }
        self.write_command(x, cmd)?;
        info.solve_time = solve_time;
        info.assembly_time = t0.elapsed().as_secs_f64() - solve_time;
        Ok(info)
    }

    /// `τ = T x + n_a` and the solution `x` into `cmd`; a non-finite torque is an error.
    fn write_command(&self, x: &[f64], cmd: &mut Command) -> Result<(), StepError> {
        let model = &self.program.model;
        let (nj, nv, bnv) = (model.nj(), model.nv(), model.base_nv());
        cmd.tau.copy_from_slice(&self.data.nonlinear[bnv..bnv + nj]);
        let t = faer::MatRef::from_column_major_slice(&self.tmat, nj, self.n);
        crate::qp::kernels::gemv_n(&mut cmd.tau, t, x, 1.0);
        if let Some(j) = cmd.tau.iter().position(|t| !t.is_finite()) {
            return Err(StepError::NonFiniteOutput { joint: j });
        }
        cmd.vdot.copy_from_slice(&x[..nv]);
        cmd.forces.copy_from_slice(&x[nv..self.nw_end]);
        cmd.load_ratio = self.loads.t_col.map(|c| x[c]);
        cmd.safe = false;
        Ok(())
    }

    /// Human-readable description of an error, with block and task names (allocates: for logs).
    pub fn describe(&self, e: &StepError) -> String {
        e.describe(&self.program)
    }
}

/// Acceleration bounds of joint `j` from its position and velocity limits over the horizon:
/// `q + v h + ½ a h² ∈ [q_min, q_max]` and `v + a h ∈ [−v_max, v_max]`. When the state is already
/// outside (the interval is empty) the bound that pushes back wins.
fn joint_acceleration_bounds(
    lim: &crate::program::LimitsProgram,
    j: usize,
    q: f64,
    v: f64,
) -> (f64, f64) {
    let h = lim.horizon;
    let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
    if lim.position {
        if lim.q_lower[j].is_finite() {
            lo = lo.max(2.0 * (lim.q_lower[j] - q - v * h) / (h * h));
        }
        if lim.q_upper[j].is_finite() {
            hi = hi.min(2.0 * (lim.q_upper[j] - q - v * h) / (h * h));
        }
    }
    if lim.velocity && lim.v_max[j].is_finite() {
        lo = lo.max((-lim.v_max[j] - v) / h);
        hi = hi.min((lim.v_max[j] - v) / h);
    }
    if lo > hi {
        // Outside the limits: allow exactly the acceleration that moves back inside fastest.
        if q > lim.q_upper[j] || v > 0.0 {
            (hi, hi)
        } else {
            (lo, lo)
        }
    } else {
        (lo, hi)
    }
}

impl RowMap {
    /// Maps a QP constraint of a level to the program block it belongs to.
    fn locate(&self, c: ConstraintRef, inherited: &[RowSrc]) -> RowRef {
        let find = |starts: &[usize], i: usize| {
            starts
                .iter()
                .rposition(|&s| s <= i)
                .map(|k| (k, i - starts[k]))
        };
        match c {
            ConstraintRef::Eq(i) if i < self.fb => RowRef {
                block: Block::Dynamics,
                row: i,
            },
            ConstraintRef::Eq(i) if i < self.eq => {
                let (k, r) = find(&self.contact_eq, i).unwrap_or((0, 0));
                RowRef {
                    block: Block::ContactKinematics(k),
                    row: r,
                }
            }
            ConstraintRef::Eq(i) => match inherited.get(i - self.eq) {
                Some(&RowSrc::Torque(j)) => RowRef {
                    block: Block::HigherLevelLoad,
                    row: j,
                },
                Some(RowSrc::Epigraph) => RowRef {
                    block: Block::HigherLevelLoad,
                    row: usize::MAX,
                },
                Some(&RowSrc::Task { task, row }) => RowRef {
                    block: Block::HigherLevelTask(task),
                    row,
                },
                None => RowRef {
                    block: Block::HigherLevelTask(0),
                    row: 0,
                },
            },
            ConstraintRef::Lower(i) | ConstraintRef::Upper(i) => {
                if i < self.torque {
                    let (k, r) = find(&self.cone, i).unwrap_or((0, 0));
                    RowRef {
                        block: Block::Cone(k),
                        row: r,
                    }
                } else if let Some(r0) = self.load.filter(|&r0| i >= r0) {
                    RowRef {
                        block: Block::LoadRatio,
                        row: (i - r0) / 2,
                    }
                } else if self.joint_limits.is_none_or(|j| i < j) {
                    RowRef {
                        block: Block::TorqueLimits,
                        row: i - self.torque,
                    }
                } else {
                    RowRef {
                        block: Block::JointLimits,
                        row: i - self.joint_limits.unwrap_or(0),
                    }
                }
            }
            ConstraintRef::Cone(k) => {
                let (ci, s) = find(&self.soc, k).unwrap_or((0, 0));
                RowRef {
                    block: Block::FrictionCone(ci),
                    row: s,
                }
            }
        }
    }
}
