//! Task rows `J v̇ = a*`, `a* = a_ref + kp (p_ref − p) + kd (v_ref − v) − J̇ v`
//! (docs/method.md §2 eq. (2.1)), one file per task kind:
//!
//! | file                  | kinds                          | rows | support                         |
//! |-----------------------|--------------------------------|------|---------------------------------|
//! | `com.rs`              | `com`                          | 3    | all of `v̇`                      |
//! | `angular_momentum.rs` | `angular_momentum`             | 3    | all of `v̇`                      |
//! | `frame.rs`            | `frame`, `position`, `orientation` | 6/3/3 | the frame's ancestors     |
//! | `posture.rs`          | `posture`                      | 1/joint | one column per row           |
//! | `relative_pose.rs`    | `relative_pose`                | 6    | both frames' ancestors          |
//!
//! A kind states its support, how it captures its reference from the state and how it fills its
//! Jacobian rows and right-hand side ([`TaskKindRows`]); everything downstream (weights, masks,
//! strict levels, the condensation `J Z` of the dense formulation, the full QP, the nullspace
//! formulation) reads the rows through [`TaskRows::j`] and [`TaskRows::rhs`] and is the same
//! for every kind.

mod angular_momentum;
mod com;
mod disturbance;
mod frame;
mod integral;
mod posture;
pub(crate) mod relative_pose;
mod servo;

use super::state::TaskRef;
use crate::dynamics::Data;
use crate::model::Model;
use crate::program::{Program, TaskKind, TaskProgram};
use crate::spatial::{M3, V3};
use nalgebra::{Quaternion, UnitQuaternion};

/// What a task kind provides.
pub(crate) trait TaskKindRows: Send + Sync {
    /// The `v̇` columns the rows may touch (structural support), ascending.
    fn support(&self, model: &Model) -> Vec<usize>;
    /// Whether row `r` touches only column `support[r]` (posture).
    fn one_per_row(&self) -> bool {
        false
    }
    /// Writes the current value of the task into `pos` (after `compute_all`).
    fn capture(&self, model: &Model, data: &Data, q: &[f64], pos: &mut [f64]);
    /// Fills the Jacobian rows over the support and the right-hand side.
    fn update(&self, input: &TaskInput<'_>, rows: &mut Rows);
}

/// The kind's implementation.
fn kind_rows(kind: &TaskKind) -> Box<dyn TaskKindRows> {
    match kind {
        TaskKind::Com => Box::new(com::Com),
        TaskKind::AngularMomentum => Box::new(angular_momentum::AngularMomentum),
        TaskKind::Frame { frame } => Box::new(frame::FrameTask::pose(*frame)),
        TaskKind::Position { frame } => Box::new(frame::FrameTask::position(*frame)),
        TaskKind::Orientation { frame } => Box::new(frame::FrameTask::orientation(*frame)),
        TaskKind::Posture { joints } => Box::new(posture::Posture(joints.clone())),
        TaskKind::RelativePose { frame, relative_to } => {
            Box::new(relative_pose::RelativePose::new(*frame, *relative_to))
        }
    }
}

/// Length of the position reference of a task.
pub(crate) fn pos_len(t: &TaskProgram) -> usize {
    t.reference_len()
}

/// What a task's rows are computed from.
pub(crate) struct TaskInput<'a> {
    /// The model.
    pub model: &'a Model,
    /// Dynamics data of the tick.
    pub data: &'a Data,
    /// The task (gains).
    pub task: &'a TaskProgram,
    /// Its reference.
    pub reference: &'a TaskRef,
    /// The state.
    pub q: &'a [f64],
    /// The velocity.
    pub v: &'a [f64],
    /// The control period (s), for integral action.
    pub dt: f64,
}

/// A task's per-tick rows, preallocated.
pub(crate) struct Rows {
    /// Full task dimension.
    pub dim: usize,
    /// Jacobian rows, column-major `dim × nv` (only the support columns are ever non-zero).
    pub jac: Vec<f64>,
    /// Right-hand side `a*` − drift per row.
    pub rhs: Vec<f64>,
    /// Current error `p_ref − p` per row (for reporting).
    pub error: Vec<f64>,
    /// Current task velocity per row (written by [`Rows::pd`]).
    pub velocity: Vec<f64>,
    /// Current drift `J̇ v` per row (written by [`Rows::pd`]).
    pub drift: Vec<f64>,
    /// Columns of `v̇` the rows may touch.
    pub support: Vec<usize>,
    /// Scratch `6 × nv` (a frame Jacobian).
    pub scratch: Vec<f64>,
    /// Second scratch `6 × nv`.
    pub scratch2: Vec<f64>,
}

impl Rows {
    /// Copies rows `src_row..src_row+3` of the `6 × nv` scratch Jacobian into rows
    /// `dst_row..dst_row+3`, over the support columns.
    pub fn copy_rows(&mut self, src_row: usize, dst_row: usize) {
        let dim = self.dim;
        for &c in &self.support {
            for k in 0..3 {
                self.jac[c * dim + dst_row + k] = self.scratch[6 * c + src_row + k];
            }
        }
    }

    /// `rhs = a_ref + kp (p_ref − p) + kd (v_ref − v) − drift` on rows `r..r+3` (eq. (2.1)).
    pub fn pd(&mut self, input: &TaskInput<'_>, r: usize, err: V3, vel: V3, drift: V3) {
        let (t, re) = (input.task, input.reference);
        for k in 0..3 {
            let i = r + k;
            self.error[i] = err[k];
            self.velocity[i] = vel[k];
            self.drift[i] = drift[k];
            self.rhs[i] = re.acc[i] + t.kp[i] * err[k] + t.kd[i] * (re.vel[i] - vel[k]) - drift[k];
        }
    }
}

/// A task's kind and rows.
pub(crate) struct TaskRows {
    kind: Box<dyn TaskKindRows>,
    rows: Rows,
    one_per_row: bool,
    /// Integral action on the error (eq. (7.1)), if the task has it.
    integral: Option<integral::Integral>,
    /// Estimate of the unmodelled acceleration (eq. (7.4)), if the task has it.
    disturbance: Option<disturbance::Disturbance>,
    /// Servo feedback of the error (eq. (7.5)), if the task has it.
    servo: Option<servo::ServoFeedback>,
}

/// The `v̇` columns moving frame `frame`: its body's ancestor joints (and the base), ascending.
pub(crate) fn frame_support(model: &Model, frame: usize) -> Vec<usize> {
    let mut cols = Vec::new();
    let mut b = Some(model.frames[frame].body);
    while let Some(bi) = b {
        if bi == 0 {
            cols.extend(0..model.base_nv());
        } else {
            cols.push(model.joint_v_index(bi - 1));
        }
        b = model.bodies[bi].parent;
    }
    cols.sort_unstable();
    cols
}

/// The quaternion `[x y z w]` of a rotation matrix (the convention of `q`, of the program's
/// references and of [`super::Orientation`]).
pub(crate) fn quat_of(r: &M3) -> [f64; 4] {
    let q = UnitQuaternion::from_matrix(r);
    [q.i, q.j, q.k, q.w]
}

/// The rotation matrix of a reference quaternion `[x y z w]` (normalised first).
pub(crate) fn rot_of(q: &[f64]) -> M3 {
    let uq = UnitQuaternion::from_quaternion(Quaternion::new(q[3], q[0], q[1], q[2]));
    *uq.to_rotation_matrix().matrix()
}

impl TaskRows {
    /// Preallocates the rows of `t`, a task of `program`.
    pub fn new(program: &Program, t: &TaskProgram) -> TaskRows {
        let model = &program.model;
        let dim = t.dim();
        let nv = model.nv();
        let kind = kind_rows(&t.kind);
        let support = kind.support(model);
        let servo = match (&t.servo, &t.kind) {
            (
                Some(_),
                TaskKind::Frame { frame }
                | TaskKind::Position { frame }
                | TaskKind::Orientation { frame },
            ) => Some(servo::ServoFeedback::new(program, *frame, &support)),
            _ => None,
        };
        TaskRows {
            one_per_row: kind.one_per_row(),
            rows: Rows {
                dim,
                jac: vec![0.0; dim * nv],
                rhs: vec![0.0; dim],
                error: vec![0.0; dim],
                velocity: vec![0.0; dim],
                drift: vec![0.0; dim],
                support,
                scratch: vec![0.0; 6 * nv],
                scratch2: vec![0.0; 6 * nv],
            },
            kind,
            integral: t.integral.map(|_| integral::Integral::new(dim)),
            disturbance: t.disturbance.map(|_| disturbance::Disturbance::new(dim)),
            servo,
        }
    }

    /// Adds the servo target offset of eq. (7.5) to `offset` (per joint), from this tick's
    /// rows, unless a contact that holds the frame is `active`; nothing without servo feedback.
    pub fn add_servo_offset(
        &self,
        t: &TaskProgram,
        reference: &TaskRef,
        active: impl Fn(usize) -> bool,
        (offset, vel_offset): (&mut [f64], &mut [f64]),
    ) {
        if let (Some(s), Some(p)) = (&self.servo, &t.servo) {
            if !s.held(active) {
                s.add(p, &self.rows, &t.mask, &reference.vel, offset, vel_offset);
            }
        }
    }

    /// Zeroes the integral action and the disturbance estimate, if any.
    pub fn reset_integral(&mut self) {
        if let Some(i) = &mut self.integral {
            i.reset();
        }
        if let Some(d) = &mut self.disturbance {
            d.reset();
        }
    }

    /// Sets the position reference to the current value of the task (after `compute_all`).
    pub fn capture(&self, model: &Model, data: &Data, q: &[f64], r: &mut TaskRef) {
        self.kind.capture(model, data, q, &mut r.pos);
        r.has_pos = true;
    }

    /// Fills the rows from the current dynamics data.
    pub fn update(&mut self, input: &TaskInput<'_>) {
        self.kind.update(input, &mut self.rows);
        if let (Some(i), Some(p)) = (&mut self.integral, &input.task.integral) {
            i.step(p, input.dt, &self.rows.error, &mut self.rows.rhs);
        }
        if let (Some(d), Some(p)) = (&mut self.disturbance, &input.task.disturbance) {
            let r = &mut self.rows;
            d.step(p, input.dt, &r.velocity, &mut r.rhs);
        }
    }

    /// After a successful solve: records the task acceleration `J v̇* + J̇ v` the solution
    /// plans, for the disturbance estimate (eq. (7.4)); nothing without one.
    pub fn record_plan(&mut self, vdot: &[f64]) {
        let Some(d) = &mut self.disturbance else {
            return;
        };
        let r = &self.rows;
        for i in 0..r.dim {
            let a: f64 = r
                .support
                .iter()
                .map(|&c| r.jac[c * r.dim + i] * vdot[c])
                .sum();
            d.record(i, a + r.drift[i]);
        }
    }

    /// Full task dimension.
    #[inline]
    pub fn dim(&self) -> usize {
        self.rows.dim
    }

    /// The columns row `r` may touch: the support, or its one column for a posture row.
    #[inline]
    pub fn row_support(&self, r: usize) -> &[usize] {
        if self.one_per_row {
            std::slice::from_ref(&self.rows.support[r])
        } else {
            &self.rows.support
        }
    }

    /// Entry `(row, col)` of the Jacobian.
    #[inline]
    pub fn j(&self, row: usize, col: usize) -> f64 {
        self.rows.jac[col * self.rows.dim + row]
    }

    /// Right-hand side of row `row`.
    #[inline]
    pub fn rhs(&self, row: usize) -> f64 {
        self.rows.rhs[row]
    }

    /// Current error per row.
    pub fn error(&self) -> &[f64] {
        &self.rows.error
    }

    /// The right-hand sides, for a formulation that states its own (the position formulation's
    /// increment targets, docs/method.md eq. 21).
    pub fn rhs_mut(&mut self) -> &mut [f64] {
        &mut self.rows.rhs
    }
}
