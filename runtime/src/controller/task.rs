//! Task rows: `J v̇ = a_ref + kp (p_ref − p) + kd (v_ref − v) − J̇ v` (docs/method.md §2).

use crate::dynamics::{self, Data, Reference};
use crate::model::Model;
use crate::program::{TaskKind, TaskProgram};
use crate::spatial::{log3, M3, V3};
use nalgebra::{Quaternion, UnitQuaternion};

/// A task's reference and its per-tick rows, all preallocated.
#[derive(Clone, Debug)]
pub(crate) struct TaskRows {
    /// Full task dimension.
    pub dim: usize,
    /// Position reference (3, 4 = quaternion wxyz, 7 = position + quaternion, or one per joint).
    pub pos: Vec<f64>,
    /// Velocity reference (`dim`).
    pub vel: Vec<f64>,
    /// Acceleration (feedforward) reference (`dim`).
    pub acc: Vec<f64>,
    /// Whether `pos` holds a value (else it is taken from the state at start).
    pub has_pos: bool,
    /// Jacobian rows, column-major `dim × nv`.
    pub jac: Vec<f64>,
    /// Right-hand side `a*` − drift per row.
    pub rhs: Vec<f64>,
    /// Current error `p_ref − p` per row (for reporting).
    pub error: Vec<f64>,
    /// Columns of `v̇` the rows may touch (structural support).
    pub support: Vec<usize>,
    /// Row `r` touches only column `support[r]` (posture: one joint per row).
    one_per_row: bool,
    /// Scratch `6 × nv`.
    scratch: Vec<f64>,
}

/// Length of the position reference of a task.
pub(crate) fn pos_len(t: &TaskProgram) -> usize {
    match &t.kind {
        TaskKind::Orientation { .. } => 4,
        TaskKind::Frame { .. } => 7,
        _ => t.dim(),
    }
}

/// The `v̇` columns a task touches: ancestors of its frame, its joints, or everything.
fn support(model: &Model, t: &TaskProgram) -> Vec<usize> {
    let frame_cols = |frame: usize| {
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
    };
    match &t.kind {
        TaskKind::Frame { frame }
        | TaskKind::Position { frame }
        | TaskKind::Orientation { frame } => frame_cols(*frame),
        TaskKind::Posture { joints } => joints.iter().map(|&j| model.joint_v_index(j)).collect(),
        TaskKind::Com | TaskKind::AngularMomentum => (0..model.nv()).collect(),
    }
}

fn quat_wxyz(r: &M3) -> [f64; 4] {
    let q = UnitQuaternion::from_matrix(r);
    [q.w, q.i, q.j, q.k]
}

fn rot_from_wxyz(q: &[f64]) -> M3 {
    let uq = UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3]));
    *uq.to_rotation_matrix().matrix()
}

impl TaskRows {
    /// Preallocates the rows of `t`.
    pub fn new(model: &Model, t: &TaskProgram) -> TaskRows {
        let dim = t.dim();
        let nv = model.nv();
        let pl = pos_len(t);
        let has_pos = t.reference.len() == pl;
        TaskRows {
            dim,
            pos: if has_pos {
                t.reference.clone()
            } else {
                vec![0.0; pl]
            },
            vel: vec![0.0; dim],
            acc: vec![0.0; dim],
            has_pos,
            jac: vec![0.0; dim * nv],
            rhs: vec![0.0; dim],
            error: vec![0.0; dim],
            support: support(model, t),
            one_per_row: matches!(t.kind, TaskKind::Posture { .. }),
            scratch: vec![0.0; 6 * nv],
        }
    }

    /// Sets the position reference to the current value of the task (after `compute_all`).
    pub fn capture(&mut self, model: &Model, data: &Data, t: &TaskProgram, q: &[f64]) {
        match &t.kind {
            TaskKind::Com => self.pos.copy_from_slice(data.com.as_slice()),
            TaskKind::Position { frame } => {
                let x = dynamics::frame_placement(model, data, *frame);
                self.pos.copy_from_slice(x.trans.as_slice());
            }
            TaskKind::Orientation { frame } => {
                let x = dynamics::frame_placement(model, data, *frame);
                self.pos.copy_from_slice(&quat_wxyz(&x.rot));
            }
            TaskKind::Frame { frame } => {
                let x = dynamics::frame_placement(model, data, *frame);
                self.pos[..3].copy_from_slice(x.trans.as_slice());
                self.pos[3..].copy_from_slice(&quat_wxyz(&x.rot));
            }
            TaskKind::Posture { joints } => {
                for (p, &j) in self.pos.iter_mut().zip(joints) {
                    *p = q[model.joint_q_index(j)];
                }
            }
            TaskKind::AngularMomentum => self.pos.fill(0.0),
        }
        self.has_pos = true;
    }

    /// Copies rows `src_row..src_row+3` of the `6 × nv` scratch Jacobian into rows
    /// `dst_row..dst_row+3`, over the task's support columns.
    fn copy_rows(&mut self, src_row: usize, dst_row: usize) {
        let dim = self.dim;
        for &c in &self.support {
            for k in 0..3 {
                self.jac[c * dim + dst_row + k] = self.scratch[6 * c + src_row + k];
            }
        }
    }

    /// `rhs = a_ref + kp (p_ref − p) + kd (v_ref − v) − drift` on rows `r..r+3`.
    fn pd(&mut self, t: &TaskProgram, r: usize, err: V3, vel: V3, drift: V3) {
        for k in 0..3 {
            let i = r + k;
            self.error[i] = err[k];
            self.rhs[i] =
                self.acc[i] + t.kp[i] * err[k] + t.kd[i] * (self.vel[i] - vel[k]) - drift[k];
        }
    }

    /// Fills `jac` and `rhs` from the current dynamics data.
    pub fn update(&mut self, model: &Model, data: &Data, t: &TaskProgram, q: &[f64], v: &[f64]) {
        match &t.kind {
            TaskKind::Com => {
                let dim = self.dim;
                for &c in &self.support {
                    for k in 0..3 {
                        self.jac[c * dim + k] = data.com_jacobian[3 * c + k];
                    }
                }
                let p = V3::new(self.pos[0], self.pos[1], self.pos[2]);
                self.pd(t, 0, p - data.com, data.com_velocity, data.com_drift);
            }
            TaskKind::AngularMomentum => {
                let dim = self.dim;
                for &c in &self.support {
                    for k in 0..3 {
                        self.jac[c * dim + k] = data.centroidal_matrix[6 * c + 3 + k];
                    }
                }
                // Momentum tasks act on k itself: k̇* = k̇_ref + kp (k_ref − k).
                let k = data.centroidal_momentum.ang;
                for i in 0..3 {
                    self.error[i] = self.pos[i] - k[i];
                    self.rhs[i] =
                        self.acc[i] + t.kp[i] * self.error[i] - data.centroidal_drift.ang[i];
                }
            }
            TaskKind::Position { frame }
            | TaskKind::Orientation { frame }
            | TaskKind::Frame { frame } => {
                let f = *frame;
                dynamics::frame_jacobian(
                    model,
                    data,
                    f,
                    Reference::WorldAligned,
                    &mut self.scratch,
                );
                let x = dynamics::frame_placement(model, data, f);
                let vel = dynamics::frame_velocity(model, data, f, Reference::WorldAligned);
                let drift = dynamics::frame_drift(model, data, f, Reference::WorldAligned);
                let (lin_row, ang_row, quat_at) = match t.kind {
                    TaskKind::Position { .. } => (Some(0), None, 0),
                    TaskKind::Orientation { .. } => (None, Some(0), 0),
                    _ => (Some(0), Some(3), 3),
                };
                if let Some(r) = lin_row {
                    self.copy_rows(0, r);
                    let p = V3::new(self.pos[0], self.pos[1], self.pos[2]);
                    self.pd(t, r, p - x.trans, vel.lin, drift.lin);
                }
                if let Some(r) = ang_row {
                    self.copy_rows(3, r);
                    let rref = rot_from_wxyz(&self.pos[quat_at..quat_at + 4]);
                    // Orientation error in world axes: log(R_ref Rᵀ).
                    let e = log3(&(rref * x.rot.transpose()));
                    self.pd(t, r, e, vel.ang, drift.ang);
                }
            }
            TaskKind::Posture { joints } => {
                let dim = self.dim;
                for (i, &j) in joints.iter().enumerate() {
                    let c = model.joint_v_index(j);
                    self.jac[c * dim + i] = 1.0;
                    let e = self.pos[i] - q[model.joint_q_index(j)];
                    self.error[i] = e;
                    self.rhs[i] = self.acc[i] + t.kp[i] * e + t.kd[i] * (self.vel[i] - v[c]);
                }
            }
        }
    }

    /// The columns row `r` may touch: [`Self::support`], or its one column for a posture row.
    #[inline]
    pub fn row_support(&self, r: usize) -> &[usize] {
        if self.one_per_row {
            std::slice::from_ref(&self.support[r])
        } else {
            &self.support
        }
    }

    /// Entry `(row, col)` of the Jacobian.
    #[inline]
    pub fn j(&self, row: usize, col: usize) -> f64 {
        self.jac[col * self.dim + row]
    }
}
