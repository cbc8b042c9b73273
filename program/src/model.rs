//! The kinematic tree the runtime executes: bodies, joints, frames, limits.
//!
//! # Conventions
//!
//! * **Bodies** are numbered in depth-first order from the root (body 0), children in the order
//!   they appear in the URDF, so a parent always precedes its children. Fixed URDF joints are
//!   merged into their parent body; their links stay addressable as [`Frame`]s.
//! * **Body frames** are joint frames rotated so that the joint axis is the body's local `+z`
//!   (revolute: rotation about `z`, prismatic: translation along `z`). Use frames (every URDF link
//!   has one, with its URDF orientation) for anything user-facing.
//! * **Joint order**: joint `k` (0-based, `k < nj`) moves body `k + 1`. With a free-flyer root,
//!   `q = [x y z, qx qy qz qw, q_0 … q_{nj-1}]` (base position in world, unit quaternion
//!   body→world, Pinocchio's layout) and `v = [v_lin, ω, q̇_0 …]` where **both** base velocities
//!   are expressed in the **base body frame** (the root link's URDF frame). With a fixed root,
//!   `q` and `v` hold the joints only.
//! * `nq = 7 + nj`, `nv = 6 + nj` (free flyer) or `nq = nv = nj` (fixed). Continuous joints are
//!   revolute joints without position limits (one coordinate, the angle).

use crate::spatial::{BodyInertia, Se3, M3, V3};
use nalgebra::{Quaternion, UnitQuaternion};
use serde::{Deserialize, Serialize};

/// How the root body is attached to the world.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Root {
    /// Six-DoF free flyer (floating base).
    FreeFlyer,
    /// Welded to the world at [`Model::root_placement`].
    Fixed,
}

/// One-DoF joint type; the axis is the child body's local `z`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum JointKind {
    /// Rotation about local `z` (URDF revolute or continuous).
    Revolute,
    /// Translation along local `z`.
    Prismatic,
}

/// Position, velocity and effort limits of a joint (SI units; infinite when absent).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct JointLimits {
    /// Lower position bound (rad or m).
    #[serde(with = "crate::bound")]
    pub lower: f64,
    /// Upper position bound (rad or m).
    #[serde(with = "crate::bound")]
    pub upper: f64,
    /// Velocity bound (rad/s or m/s).
    #[serde(with = "crate::bound")]
    pub velocity: f64,
    /// Effort bound (N m or N); `None` when the URDF gives none.
    pub effort: Option<f64>,
}

impl Default for JointLimits {
    fn default() -> Self {
        Self {
            lower: f64::NEG_INFINITY,
            upper: f64::INFINITY,
            velocity: f64::INFINITY,
            effort: None,
        }
    }
}

/// A one-DoF joint connecting a body to its parent.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Joint {
    /// URDF joint name.
    pub name: String,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Limits from the URDF.
    pub limits: JointLimits,
}

/// A rigid body of the tree (one moving URDF link plus the links fixed to it).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Body {
    /// Name of the URDF link that starts this body.
    pub name: String,
    /// Parent body index; `None` for the root.
    pub parent: Option<usize>,
    /// Joint to the parent (`None` for the root).
    pub joint: Option<Joint>,
    /// Placement of this body frame in the parent body frame at zero joint position.
    pub tree: Se3,
    /// Inertia in this body frame (merged fixed links included).
    pub inertia: BodyInertia,
}

/// A named frame rigidly attached to a body (every URDF link has one).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Frame {
    /// Frame name (the URDF link name).
    pub name: String,
    /// Body the frame is attached to.
    pub body: usize,
    /// Placement of the frame in the body frame.
    pub placement: Se3,
}

/// A floating- or fixed-base kinematic tree with its inertias and limits.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Model {
    /// Root attachment.
    pub root: Root,
    /// Placement of the root body in the world when the root is fixed.
    pub root_placement: Se3,
    /// Bodies in depth-first order; body 0 is the root.
    pub bodies: Vec<Body>,
    /// Named frames.
    pub frames: Vec<Frame>,
    /// Gravity acceleration in world coordinates (m/s²).
    pub gravity: V3,
}

impl Model {
    /// Number of one-DoF joints.
    pub fn nj(&self) -> usize {
        self.bodies.len() - 1
    }

    /// Dimension of the configuration vector `q`.
    pub fn nq(&self) -> usize {
        self.base_nq() + self.nj()
    }

    /// Dimension of the velocity vector `v`.
    pub fn nv(&self) -> usize {
        self.base_nv() + self.nj()
    }

    /// Configuration coordinates of the base (7 or 0).
    pub fn base_nq(&self) -> usize {
        match self.root {
            Root::FreeFlyer => 7,
            Root::Fixed => 0,
        }
    }

    /// Velocity coordinates of the base (6 or 0).
    pub fn base_nv(&self) -> usize {
        match self.root {
            Root::FreeFlyer => 6,
            Root::Fixed => 0,
        }
    }

    /// Index in `v` of joint `k`'s velocity.
    pub fn joint_v_index(&self, k: usize) -> usize {
        self.base_nv() + k
    }

    /// Index in `q` of joint `k`'s position.
    pub fn joint_q_index(&self, k: usize) -> usize {
        self.base_nq() + k
    }

    /// The joint moving body `k + 1`.
    pub fn joint(&self, k: usize) -> &Joint {
        self.bodies[k + 1]
            .joint
            .as_ref()
            .expect("every non-root body has a joint")
    }

    /// Joint names in `q`/`v` order.
    pub fn joint_names(&self) -> impl Iterator<Item = &str> {
        self.bodies[1..]
            .iter()
            .map(|b| b.joint.as_ref().map(|j| j.name.as_str()).unwrap_or(""))
    }

    /// Index of the joint named `name`.
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joint_names().position(|n| n == name)
    }

    /// Index of the frame named `name`.
    pub fn frame_index(&self, name: &str) -> Option<usize> {
        self.frames.iter().position(|f| f.name == name)
    }

    /// Total mass (kg).
    pub fn mass(&self) -> f64 {
        self.bodies.iter().map(|b| b.inertia.mass).sum()
    }

    /// Neutral configuration: base at the origin with identity orientation, joints at zero
    /// (clamped into their limits).
    pub fn neutral(&self) -> Vec<f64> {
        let mut q = vec![0.0; self.nq()];
        if self.root == Root::FreeFlyer {
            q[6] = 1.0;
        }
        for k in 0..self.nj() {
            let l = self.joint(k).limits;
            q[self.joint_q_index(k)] = 0.0_f64.clamp(l.lower, l.upper);
        }
        q
    }
    /// World placements of every body at configuration `q` (length [`Self::nq`]): a plain
    /// forward pass for offline use (compiler, set-up, tests). It allocates its result; the
    /// control loop uses the runtime's workspace-based kinematics instead.
    pub fn body_placements(&self, q: &[f64]) -> Vec<Se3> {
        let root = match self.root {
            Root::FreeFlyer => {
                let quat = Quaternion::new(q[6], q[3], q[4], q[5]);
                let rot = *UnitQuaternion::from_quaternion(quat)
                    .to_rotation_matrix()
                    .matrix();
                Se3::new(rot, V3::new(q[0], q[1], q[2]))
            }
            Root::Fixed => self.root_placement,
        };
        let mut out = Vec::with_capacity(self.bodies.len());
        out.push(root);
        for (i, body) in self.bodies.iter().enumerate().skip(1) {
            let qk = q[self.joint_q_index(i - 1)];
            let motion = match self.joint(i - 1).kind {
                JointKind::Revolute => Se3::new(
                    *nalgebra::Rotation3::from_axis_angle(&V3::z_axis(), qk).matrix(),
                    V3::zeros(),
                ),
                JointKind::Prismatic => Se3::new(M3::identity(), V3::new(0.0, 0.0, qk)),
            };
            let parent = out[body.parent.unwrap_or(0)];
            out.push(parent.compose(&body.tree).compose(&motion));
        }
        out
    }

    /// World placement of frame `frame` at configuration `q` (see [`Self::body_placements`]).
    pub fn frame_placement_at(&self, q: &[f64], frame: usize) -> Se3 {
        let f = &self.frames[frame];
        self.body_placements(q)[f.body].compose(&f.placement)
    }
    /// Velocity columns of the joints that move exactly one of bodies `a` and `b`, ascending:
    /// the only columns a relative Jacobian `J_b − J_a` can have non-zero (joints shared by both
    /// chains cancel). Allocates: for set-up, not the control loop.
    pub fn relative_path_columns(&self, a: usize, b: usize) -> Vec<usize> {
        let chain = |mut i: usize| {
            let mut c = vec![i];
            while let Some(p) = self.bodies[i].parent {
                c.push(p);
                i = p;
            }
            c
        };
        let (ca, cb) = (chain(a), chain(b));
        let mut cols: Vec<usize> = ca
            .iter()
            .filter(|i| !cb.contains(i))
            .chain(cb.iter().filter(|i| !ca.contains(i)))
            .filter(|&&i| i > 0)
            .map(|&i| self.joint_v_index(i - 1))
            .collect();
        cols.sort_unstable();
        cols
    }
}
