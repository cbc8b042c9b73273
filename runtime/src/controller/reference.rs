//! Typed task references and the errors of the controller's setters.
//!
//! **One quaternion convention everywhere: `[x y z w]`** (vector part first, scalar last), the
//! order of the base quaternion in `q` and Pinocchio's. [`Orientation`] holds it normalised;
//! the program's stored references use the same order.

use crate::spatial::M3;
use nalgebra::{Quaternion, Rotation3, UnitQuaternion};

/// A 3-vector reference: a position (m; CoM and position tasks, world axes) or a centroidal
/// angular momentum (N m s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Position(pub [f64; 3]);

impl Position {
    /// From the first three values of a slice; `None` if it is shorter.
    pub fn from_slice(s: &[f64]) -> Option<Position> {
        Some(Position([*s.first()?, *s.get(1)?, *s.get(2)?]))
    }
}

/// An orientation: a unit quaternion `[x y z w]`, normalised on construction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Orientation([f64; 4]);

impl Orientation {
    /// No rotation.
    pub const IDENTITY: Orientation = Orientation([0.0, 0.0, 0.0, 1.0]);

    /// From a quaternion `[x y z w]` (normalised); `None` if it is zero or not finite.
    pub fn from_xyzw(q: [f64; 4]) -> Option<Orientation> {
        let n = q.iter().map(|x| x * x).sum::<f64>().sqrt();
        (n > 1e-12 && n.is_finite()).then(|| Orientation(q.map(|x| x / n)))
    }

    /// `R = Rz(yaw) Ry(pitch) Rx(roll)` (the spec's `rpy`).
    pub fn from_rpy(roll: f64, pitch: f64, yaw: f64) -> Orientation {
        Orientation::from_unit(UnitQuaternion::from_euler_angles(roll, pitch, yaw))
    }

    /// From a rotation matrix.
    pub fn from_matrix(r: &M3) -> Orientation {
        Orientation::from_unit(UnitQuaternion::from_rotation_matrix(
            &Rotation3::from_matrix_unchecked(*r),
        ))
    }

    fn from_unit(q: UnitQuaternion<f64>) -> Orientation {
        Orientation([q.i, q.j, q.k, q.w])
    }

    /// The quaternion `[x y z w]`.
    pub fn xyzw(&self) -> [f64; 4] {
        self.0
    }

    /// The rotation matrix.
    pub fn matrix(&self) -> M3 {
        let [x, y, z, w] = self.0;
        *UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z))
            .to_rotation_matrix()
            .matrix()
    }
}

/// A pose: position (m) and orientation. For a frame task in world axes; for a relative pose
/// task, of `frame` in `relative_to`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// Position.
    pub position: Position,
    /// Orientation.
    pub orientation: Orientation,
}

impl Pose {
    /// From `[x y z, qx qy qz qw]` (the stored layout); `None` if shorter than 7 or the
    /// quaternion is zero or not finite.
    pub fn from_slice(s: &[f64]) -> Option<Pose> {
        let q = s.get(3..7)?;
        Some(Pose {
            position: Position::from_slice(s)?,
            orientation: Orientation::from_xyzw([q[0], q[1], q[2], q[3]])?,
        })
    }
}

/// A task's position reference, in the type its kind takes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Target<'a> {
    /// CoM and position tasks (m, world), angular momentum tasks (N m s).
    Position(Position),
    /// Orientation tasks.
    Orientation(Orientation),
    /// Frame and relative pose tasks.
    Pose(Pose),
    /// Posture tasks: one angle per task joint (rad), in the task's joint order.
    Joints(&'a [f64]),
}

impl<'a> Target<'a> {
    /// The position of a [`Target::Position`].
    pub fn position(&self) -> Option<[f64; 3]> {
        match self {
            Target::Position(p) => Some(p.0),
            _ => None,
        }
    }

    /// The orientation of a [`Target::Orientation`].
    pub fn orientation(&self) -> Option<Orientation> {
        match self {
            Target::Orientation(o) => Some(*o),
            _ => None,
        }
    }

    /// The pose of a [`Target::Pose`].
    pub fn pose(&self) -> Option<Pose> {
        match self {
            Target::Pose(p) => Some(*p),
            _ => None,
        }
    }

    /// The angles of a [`Target::Joints`].
    pub fn joints(&self) -> Option<&'a [f64]> {
        match self {
            Target::Joints(j) => Some(j),
            _ => None,
        }
    }

    /// Reads a stored reference of a task whose kind takes `like`'s variant.
    pub(crate) fn read(like: TargetKind, s: &'a [f64]) -> Target<'a> {
        match like {
            TargetKind::Position => Target::Position(Position([s[0], s[1], s[2]])),
            TargetKind::Orientation => Target::Orientation(Orientation([s[0], s[1], s[2], s[3]])),
            TargetKind::Pose => Target::Pose(Pose {
                position: Position([s[0], s[1], s[2]]),
                orientation: Orientation([s[3], s[4], s[5], s[6]]),
            }),
            TargetKind::Joints => Target::Joints(s),
        }
    }

    /// The variant.
    pub(crate) fn kind(&self) -> TargetKind {
        match self {
            Target::Position(_) => TargetKind::Position,
            Target::Orientation(_) => TargetKind::Orientation,
            Target::Pose(_) => TargetKind::Pose,
            Target::Joints(_) => TargetKind::Joints,
        }
    }

    /// The reference as stored: `[x y z]`, `[x y z w]`, `[x y z, x y z w]` or the joints.
    pub(crate) fn write(&self, out: &mut [f64]) -> bool {
        match self {
            Target::Position(p) if out.len() == 3 => out.copy_from_slice(&p.0),
            Target::Orientation(o) if out.len() == 4 => out.copy_from_slice(&o.0),
            Target::Pose(p) if out.len() == 7 => {
                out[..3].copy_from_slice(&p.position.0);
                out[3..].copy_from_slice(&p.orientation.0);
            }
            Target::Joints(j) if out.len() == j.len() => out.copy_from_slice(j),
            _ => return false,
        }
        true
    }

    pub(crate) fn finite(&self) -> bool {
        let f = |s: &[f64]| s.iter().all(|x| x.is_finite());
        match self {
            Target::Position(p) => f(&p.0),
            Target::Orientation(o) => f(&o.0),
            Target::Pose(p) => f(&p.position.0) && f(&p.orientation.0),
            Target::Joints(j) => f(j),
        }
    }
}

/// The variant of [`Target`] a task kind takes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum TargetKind {
    Position,
    Orientation,
    Pose,
    Joints,
}

impl TargetKind {
    /// The variant of task kind `k`.
    pub fn of(k: &crate::program::TaskKind) -> TargetKind {
        use crate::program::TaskKind as K;
        match k {
            K::Com | K::Position { .. } | K::AngularMomentum => TargetKind::Position,
            K::Orientation { .. } => TargetKind::Orientation,
            K::Frame { .. } | K::RelativePose { .. } => TargetKind::Pose,
            K::Posture { .. } => TargetKind::Joints,
        }
    }
}

/// Why a setter changed nothing.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SetError {
    /// The handle was resolved by another controller.
    ForeignHandle,
    /// The target's type is not the task kind's (e.g. a [`Pose`] for a CoM task).
    WrongKind,
    /// A slice has the wrong length.
    Length {
        /// Expected length.
        expected: usize,
        /// Given length.
        got: usize,
    },
    /// A NaN or infinite value.
    NonFinite,
    /// Bounds out of order or out of range (`lower > upper`, a negative force bound, NaN).
    Bounds,
    /// The program has no such term to retune (e.g. joint position limits switched off).
    NotInProgram(&'static str),
}

impl std::fmt::Display for SetError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SetError::ForeignHandle => write!(f, "the handle belongs to another controller"),
            SetError::WrongKind => write!(f, "the reference type does not match the task kind"),
            SetError::Length { expected, got } => {
                write!(f, "expected {expected} values, got {got}")
            }
            SetError::NonFinite => write!(f, "a value is NaN or infinite"),
            SetError::Bounds => write!(f, "bounds out of order or out of range"),
            SetError::NotInProgram(what) => write!(f, "the program has no {what}"),
        }
    }
}

impl std::error::Error for SetError {}

impl SetError {
    /// `Ok` when every slice has `expected` values, else the first wrong length.
    pub(crate) fn check_lengths(expected: usize, slices: &[&[f64]]) -> Result<(), SetError> {
        match slices.iter().find(|s| s.len() != expected) {
            Some(s) => Err(SetError::Length {
                expected,
                got: s.len(),
            }),
            None => Ok(()),
        }
    }

    /// As [`SetError::check_lengths`], then every value finite.
    pub(crate) fn check_finite(expected: usize, slices: &[&[f64]]) -> Result<(), SetError> {
        SetError::check_lengths(expected, slices)?;
        match slices.iter().all(|s| s.iter().all(|x| x.is_finite())) {
            true => Ok(()),
            false => Err(SetError::NonFinite),
        }
    }
}
