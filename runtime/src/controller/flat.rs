//! References as flat slices, for bindings to other languages (C, Python) that hold no typed
//! [`Target`]: the target's layout follows the task's kind.

use super::{Controller, Orientation, Pose, Position, SetError, Target, TaskHandle};
use crate::program::TaskKind;

impl Controller {
    /// [`Controller::set_reference`] with the target as a flat slice laid out by the task's
    /// kind: `[x y z]` (com, position, angular momentum), a quaternion `[x y z w]`
    /// (orientation, normalised), `[x y z qx qy qz qw]` (frame, relative pose), one value per
    /// joint (posture). Allocates nothing; changes nothing on an error.
    #[must_use = "a rejected reference leaves the previous one"]
    pub fn set_reference_flat(
        &mut self,
        h: TaskHandle,
        target: &[f64],
        vel: &[f64],
        acc: &[f64],
    ) -> Result<(), SetError> {
        self.own(h.owner)?;
        SetError::check_finite(self.reference_len(h), &[target])?;
        let t = match &self.program.tasks[h.index].kind {
            TaskKind::Com | TaskKind::Position { .. } | TaskKind::AngularMomentum => {
                Position::from_slice(target).map(Target::Position)
            }
            TaskKind::Orientation { .. } => {
                Orientation::from_xyzw([target[0], target[1], target[2], target[3]])
                    .map(Target::Orientation)
            }
            TaskKind::Frame { .. } | TaskKind::RelativePose { .. } => {
                Pose::from_slice(target).map(Target::Pose)
            }
            TaskKind::Posture { .. } => Some(Target::Joints(target)),
        };
        // Only a zero quaternion gets here.
        let t = t.ok_or(SetError::Bounds)?;
        self.set_reference(h, t, vel, acc)
    }

    /// Length of a task's flat reference ([`Controller::set_reference_flat`]).
    ///
    /// # Panics
    /// On a handle of another controller.
    pub fn reference_len(&self, h: TaskHandle) -> usize {
        match &self.program.tasks[self.task_index(h)].kind {
            TaskKind::Com | TaskKind::Position { .. } | TaskKind::AngularMomentum => 3,
            TaskKind::Orientation { .. } => 4,
            TaskKind::Frame { .. } | TaskKind::RelativePose { .. } => 7,
            TaskKind::Posture { joints } => joints.len(),
        }
    }

    /// A task's dimension: the length of its velocity and acceleration references, weights and
    /// gains.
    ///
    /// # Panics
    /// On a handle of another controller.
    pub fn task_dim(&self, h: TaskHandle) -> usize {
        self.program.tasks[self.task_index(h)].dim()
    }
}
