//! Frame tasks (docs/method.md §2, "In wbc"): `position` (3 rows), `orientation` (3 rows) and
//! `frame` (6 rows: position then orientation) of one frame, world-aligned axes at the frame
//! origin, over the columns of the frame's ancestors. Position error `p_ref − p`, orientation
//! error `log(R_ref Rᵀ)` in world axes; Jacobian and drift those of
//! [`dynamics::frame_jacobian`] and [`dynamics::frame_drift`] (world-aligned).

use super::{frame_support, quat_of, rot_of, Rows, TaskInput, TaskKindRows};
use crate::dynamics::{self, Data, Reference};
use crate::model::Model;
use crate::spatial::{log3, V3};

pub(super) struct FrameTask {
    frame: usize,
    /// Task row of the linear part, if any.
    lin_row: Option<usize>,
    /// Task row of the angular part, if any.
    ang_row: Option<usize>,
    /// Offset of the quaternion in the position reference.
    quat_at: usize,
}

impl FrameTask {
    pub fn pose(frame: usize) -> Self {
        FrameTask {
            frame,
            lin_row: Some(0),
            ang_row: Some(3),
            quat_at: 3,
        }
    }

    pub fn position(frame: usize) -> Self {
        FrameTask {
            frame,
            lin_row: Some(0),
            ang_row: None,
            quat_at: 0,
        }
    }

    pub fn orientation(frame: usize) -> Self {
        FrameTask {
            frame,
            lin_row: None,
            ang_row: Some(0),
            quat_at: 0,
        }
    }
}

impl TaskKindRows for FrameTask {
    fn support(&self, model: &Model) -> Vec<usize> {
        frame_support(model, self.frame)
    }

    fn capture(&self, model: &Model, data: &Data, _: &[f64], pos: &mut [f64]) {
        let x = dynamics::frame_placement(model, data, self.frame);
        if self.lin_row.is_some() {
            pos[..3].copy_from_slice(x.trans.as_slice());
        }
        if self.ang_row.is_some() {
            pos[self.quat_at..self.quat_at + 4].copy_from_slice(&quat_of(&x.rot));
        }
    }

    fn update(&self, input: &TaskInput<'_>, rows: &mut Rows) {
        let (model, data, f) = (input.model, input.data, self.frame);
        dynamics::frame_jacobian(model, data, f, Reference::WorldAligned, &mut rows.scratch);
        let x = dynamics::frame_placement(model, data, f);
        let vel = dynamics::frame_velocity(model, data, f, Reference::WorldAligned);
        let drift = dynamics::frame_drift(model, data, f, Reference::WorldAligned);
        let pos = &input.reference.pos;
        if let Some(r) = self.lin_row {
            rows.copy_rows(0, r);
            let p = V3::new(pos[0], pos[1], pos[2]);
            rows.pd(input, r, p - x.trans, vel.lin, drift.lin);
        }
        if let Some(r) = self.ang_row {
            rows.copy_rows(3, r);
            let rref = rot_of(&pos[self.quat_at..self.quat_at + 4]);
            // Orientation error in world axes: log(R_ref Rᵀ).
            let e = log3(&(rref * x.rot.transpose()));
            rows.pd(input, r, e, vel.ang, drift.ang);
        }
    }
}
