//! Relative pose task (docs/method.md §2.1): the pose of frame `b` (`frame`, e.g. the right
//! gripper) in frame `a` (`relative_to`, e.g. the left gripper), 6 rows in `a`'s axes, position
//! then orientation, masked like a frame task.
//!
//! * error: `p_ref − p` and `log(R_ref Rᵀ)` with `p = R_aᵀ (p_b − p_a)`, `R = R_aᵀ R_b`;
//! * Jacobian: [`dynamics::frame_relative_jacobian`] (eq. (2.2));
//! * drift: [`dynamics::frame_relative_drift`] (eq. (2.3));
//! * support: the joints on the tree path between the two frames' bodies (those moving one frame
//!   but not the other): on the shared chain (base, torso) a motion moves both frames rigidly and
//!   their relative pose not at all, so those columns of `J_rel` are zero.

use super::{quat_of, rot_of, Rows, TaskInput, TaskKindRows};
use crate::dynamics::{self, Data};
use crate::model::Model;
use crate::spatial::{log3, V3};

/// The pose of `frame` in `relative_to`.
pub(crate) struct RelativePose {
    frame: usize,
    relative_to: usize,
}

impl RelativePose {
    pub fn new(frame: usize, relative_to: usize) -> Self {
        RelativePose { frame, relative_to }
    }
}

impl TaskKindRows for RelativePose {
    fn support(&self, model: &Model) -> Vec<usize> {
        let body = |f: usize| model.frames[f].body;
        model.relative_path_columns(body(self.frame), body(self.relative_to))
    }

    fn capture(&self, model: &Model, data: &Data, _: &[f64], pos: &mut [f64]) {
        let x = dynamics::relative_placement(model, data, self.frame, self.relative_to);
        pos[..3].copy_from_slice(x.trans.as_slice());
        pos[3..].copy_from_slice(&quat_of(&x.rot));
    }

    fn update(&self, input: &TaskInput<'_>, rows: &mut Rows) {
        let (model, data) = (input.model, input.data);
        let (b, a) = (self.frame, self.relative_to);
        dynamics::frame_relative_jacobian(model, data, b, a, &mut rows.scratch2, &mut rows.scratch);
        rows.copy_rows(0, 0);
        rows.copy_rows(3, 3);
        let x = dynamics::relative_placement(model, data, b, a);
        let vel = dynamics::frame_relative_velocity(model, data, b, a);
        let drift = dynamics::frame_relative_drift(model, data, b, a);
        let pos = &input.reference.pos;
        let p = V3::new(pos[0], pos[1], pos[2]);
        rows.pd(input, 0, p - x.trans, vel.lin, drift.lin);
        let e = log3(&(rot_of(&pos[3..7]) * x.rot.transpose()));
        rows.pd(input, 3, e, vel.ang, drift.ang);
    }
}
