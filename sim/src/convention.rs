//! Our `(q, v)` ↔ MuJoCo's `(qpos, qvel)`, and the matching maps of forces, Jacobians and mass
//! matrices.
//!
//! | | ours ([`wbc_runtime::model`]) | MuJoCo |
//! |---|---|---|
//! | base position | `q[0..3]`, world | `qpos[0..3]`, world |
//! | base orientation | `q[3..7] = (x y z w)` | `qpos[3..7] = (w x y z)` |
//! | base linear velocity | `v[0..3] = Rᵀ ṗ` (base frame) | `qvel[0..3] = ṗ` (world) |
//! | base angular velocity | `v[3..6] = ω` (base frame) | `qvel[3..6] = ω` (base frame) |
//! | joints | our order | MuJoCo's order, matched **by name** |
//!
//! With `T = diag(R, I₃, P)` (`R` the base rotation, `P` the joint permutation), velocities map as
//! `qvel = T v`, so by power invariance generalized forces map as `f_mj = T⁻ᵀ f` (MuJoCo's base
//! force is in world axes, its torque in the base frame), Jacobians as `J_mj = J T⁻¹` and mass
//! matrices as `M_mj = T⁻ᵀ M T⁻¹`. `T` depends on `q`, so accelerations pick up `Ṫ v =
//! (R (ω × v_lin), 0, 0)`: `qacc = T v̇ + Ṫ v`, which also enters the bias and drift maps.
//! With a fixed root, `T = P`.

use mujoco_rs::prelude::*;
use nalgebra::{DMatrix, DVector, Matrix3, Quaternion, UnitQuaternion, Vector3};
use wbc_runtime::model::{JointKind, Model, Root};

/// Why our model and a MuJoCo model cannot be matched.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MatchError {
    /// One of our joints has no MuJoCo joint of that name.
    #[error("joint `{0}` has no MuJoCo joint of that name")]
    MissingJoint(String),
    /// Same name, different kind.
    #[error("joint `{joint}` is {ours:?} here but {theirs:?} in MuJoCo")]
    KindMismatch {
        /// Joint name.
        joint: String,
        /// Our kind.
        ours: JointKind,
        /// MuJoCo's joint type.
        theirs: MjtJoint,
    },
    /// MuJoCo has a one-DoF joint that our model lacks.
    #[error("MuJoCo joint `{0}` has no counterpart in our model")]
    ExtraJoint(String),
    /// The root attachment differs (free joint count or placement).
    #[error("root mismatch: {0}")]
    Root(String),
}

/// Index maps between one of our models and a MuJoCo model of the same robot.
#[derive(Clone, Debug)]
pub struct Convention {
    root: Root,
    nq: usize,
    nv: usize,
    nq_mj: usize,
    nv_mj: usize,
    /// MuJoCo qpos / qvel address of the free joint.
    base_qpos: usize,
    base_dof: usize,
    /// Per our joint `k`: MuJoCo joint id, qpos address and dof address.
    joint_id: Vec<usize>,
    joint_qpos: Vec<usize>,
    joint_dof: Vec<usize>,
    /// Per MuJoCo actuator: our joint index when it is a joint transmission.
    actuator_joint: Vec<Option<usize>>,
}

impl Convention {
    /// Matches our joints to MuJoCo's by name; every one-DoF joint must match exactly once.
    pub fn new(ours: &Model, mj: &MjModel) -> Result<Self, MatchError> {
        Self::build(ours, mj, false)
    }

    /// Like [`Convention::new`] for a plant that is not our model (a user's MJCF): MuJoCo joints
    /// we do not know (hinge, slide, ball) are passive, left out of the maps (their `qpos` keeps
    /// its value, their velocity and force entries are zero), and the free joint may sit on a
    /// body of any name.
    pub fn with_passive_joints(ours: &Model, mj: &MjModel) -> Result<Self, MatchError> {
        Self::build(ours, mj, true)
    }

    /// MuJoCo qpos address of the free joint (0 with a fixed root).
    pub fn base_qpos(&self) -> usize {
        self.base_qpos
    }

    fn build(ours: &Model, mj: &MjModel, passive: bool) -> Result<Self, MatchError> {
        let f = mj.ffi();
        let (njnt, nq_mj, nv_mj) = (f.njnt as usize, f.nq as usize, f.nv as usize);
        let types = mj.jnt_type();
        let qposadr = mj.jnt_qposadr();
        let dofadr = mj.jnt_dofadr();

        let free: Vec<usize> = (0..njnt)
            .filter(|&j| types[j] == MjtJoint::mjJNT_FREE)
            .collect();
        let (base_qpos, base_dof) = match (ours.root, free.as_slice()) {
            (Root::FreeFlyer, [j]) => {
                let body = mj.jnt_bodyid()[*j];
                if mj.body_parentid()[body as usize] != 0 {
                    return Err(MatchError::Root(
                        "the free joint is not on a child of the world".into(),
                    ));
                }
                let name = mj
                    .id_to_name(MjtObjBase::mjOBJ_BODY, body as usize)
                    .unwrap_or("");
                if !passive && name != ours.bodies[0].name {
                    return Err(MatchError::Root(format!(
                        "free joint on body `{name}`, our root is `{}`",
                        ours.bodies[0].name
                    )));
                }
                (qposadr[*j] as usize, dofadr[*j] as usize)
            }
            (Root::Fixed, []) => (0, 0),
            (root, js) => {
                return Err(MatchError::Root(format!(
                    "our root is {root:?}, MuJoCo has {} free joints",
                    js.len()
                )))
            }
        };

        let mut joint_id = Vec::with_capacity(ours.nj());
        for k in 0..ours.nj() {
            let joint = ours.joint(k);
            let id = mj
                .name_to_id(MjtObjBase::mjOBJ_JOINT, &joint.name)
                .ok_or_else(|| MatchError::MissingJoint(joint.name.clone()))?;
            let expected = match joint.kind {
                JointKind::Revolute => MjtJoint::mjJNT_HINGE,
                JointKind::Prismatic => MjtJoint::mjJNT_SLIDE,
            };
            if types[id] != expected {
                return Err(MatchError::KindMismatch {
                    joint: joint.name.clone(),
                    ours: joint.kind,
                    theirs: types[id],
                });
            }
            joint_id.push(id);
        }
        // Names are unique on both sides, so the ids are distinct; now check nothing is left over
        // (the free joint is checked above; a ball joint has no counterpart either).
        for (j, ty) in types.iter().enumerate() {
            let leftover = match ty {
                MjtJoint::mjJNT_HINGE | MjtJoint::mjJNT_SLIDE => !joint_id.contains(&j),
                MjtJoint::mjJNT_BALL => true,
                _ => false,
            };
            if leftover && !passive {
                let name = mj
                    .id_to_name(MjtObjBase::mjOBJ_JOINT, j)
                    .unwrap_or("<unnamed>");
                return Err(MatchError::ExtraJoint(name.to_string()));
            }
        }
        if !passive && (nv_mj != ours.nv() || nq_mj != ours.nq()) {
            return Err(MatchError::Root(format!(
                "sizes differ: ours nq {} nv {}, MuJoCo nq {nq_mj} nv {nv_mj}",
                ours.nq(),
                ours.nv()
            )));
        }

        let actuator_joint = (0..f.nu as usize)
            .map(|a| {
                if mj.actuator_trntype()[a] != MjtTrn::mjTRN_JOINT {
                    return None;
                }
                let j = mj.actuator_trnid()[a][0] as usize;
                joint_id.iter().position(|&id| id == j)
            })
            .collect();

        Ok(Self {
            root: ours.root,
            nq: ours.nq(),
            nv: ours.nv(),
            nq_mj,
            nv_mj,
            base_qpos,
            base_dof,
            joint_qpos: joint_id.iter().map(|&j| qposadr[j] as usize).collect(),
            joint_dof: joint_id.iter().map(|&j| dofadr[j] as usize).collect(),
            joint_id,
            actuator_joint,
        })
    }

    /// Number of our one-DoF joints.
    pub fn nj(&self) -> usize {
        self.joint_id.len()
    }

    /// MuJoCo joint id of our joint `k`.
    pub fn mj_joint(&self, k: usize) -> usize {
        self.joint_id[k]
    }

    /// MuJoCo dof (qvel) index of our joint `k`.
    pub fn mj_dof(&self, k: usize) -> usize {
        self.joint_dof[k]
    }

    /// MuJoCo qpos index of our joint `k`.
    pub fn mj_qpos(&self, k: usize) -> usize {
        self.joint_qpos[k]
    }

    /// Our joint driven by MuJoCo actuator `a` (joint transmissions only).
    pub fn actuator_joint(&self, a: usize) -> Option<usize> {
        self.actuator_joint[a]
    }

    fn base_nv(&self) -> usize {
        match self.root {
            Root::FreeFlyer => 6,
            Root::Fixed => 0,
        }
    }

    /// Base rotation (body → world) of our configuration `q` (identity with a fixed root).
    pub fn base_rotation(&self, q: &[f64]) -> Matrix3<f64> {
        match self.root {
            Root::FreeFlyer => quat_xyzw_rotation(&q[3..7]),
            Root::Fixed => Matrix3::identity(),
        }
    }

    /// Our `q` → MuJoCo's `qpos` (exact: a permutation and a quaternion reorder).
    pub fn qpos_from_q(&self, q: &[f64], qpos: &mut [f64]) {
        assert_eq!((q.len(), qpos.len()), (self.nq, self.nq_mj));
        if self.root == Root::FreeFlyer {
            let b = self.base_qpos;
            qpos[b..b + 3].copy_from_slice(&q[0..3]);
            qpos[b + 3] = q[6];
            qpos[b + 4..b + 7].copy_from_slice(&q[3..6]);
        }
        let off = self.nq - self.nj();
        for (k, &a) in self.joint_qpos.iter().enumerate() {
            qpos[a] = q[off + k];
        }
    }

    /// MuJoCo's `qpos` → our `q` (exact).
    pub fn q_from_qpos(&self, qpos: &[f64], q: &mut [f64]) {
        assert_eq!((q.len(), qpos.len()), (self.nq, self.nq_mj));
        if self.root == Root::FreeFlyer {
            let b = self.base_qpos;
            q[0..3].copy_from_slice(&qpos[b..b + 3]);
            q[3..6].copy_from_slice(&qpos[b + 4..b + 7]);
            q[6] = qpos[b + 3];
        }
        let off = self.nq - self.nj();
        for (k, &a) in self.joint_qpos.iter().enumerate() {
            q[off + k] = qpos[a];
        }
    }

    /// Our `v` at `q` → MuJoCo's `qvel = T v`.
    pub fn qvel_from_v(&self, q: &[f64], v: &[f64], qvel: &mut [f64]) {
        self.map_motion(q, v, qvel);
    }

    /// MuJoCo's `qvel` → our `v = T⁻¹ qvel` at `q` (ours).
    pub fn v_from_qvel(&self, q: &[f64], qvel: &[f64], v: &mut [f64]) {
        self.unmap_motion(q, qvel, v);
    }

    /// Our generalized force at `q` → MuJoCo's `T⁻ᵀ f` (base force in world axes).
    pub fn force_mj_from_ours(&self, q: &[f64], f: &[f64], f_mj: &mut [f64]) {
        // T⁻ᵀ = diag(R, I, P): the same as T.
        self.map_motion(q, f, f_mj);
    }

    /// MuJoCo's generalized force → ours, `Tᵀ f_mj` at `q` (ours).
    pub fn force_ours_from_mj(&self, q: &[f64], f_mj: &[f64], f: &mut [f64]) {
        self.unmap_motion(q, f_mj, f);
    }

    /// `Ṫ v` in MuJoCo coordinates: `(R (ω × v_lin), 0, …)`; zero with a fixed root.
    pub fn tdot_v(&self, q: &[f64], v: &[f64]) -> DVector<f64> {
        let mut out = DVector::zeros(self.nv_mj);
        if self.root == Root::FreeFlyer {
            let r = self.base_rotation(q);
            let lin = Vector3::new(v[0], v[1], v[2]);
            let ang = Vector3::new(v[3], v[4], v[5]);
            let a = r * ang.cross(&lin);
            out.rows_mut(self.base_dof, 3).copy_from(&a);
        }
        out
    }

    /// Our `v̇` at `(q, v)` → MuJoCo's `qacc = T v̇ + Ṫ v`.
    pub fn qacc_from_vdot(&self, q: &[f64], v: &[f64], vdot: &[f64], qacc: &mut [f64]) {
        self.qvel_from_v(q, vdot, qacc);
        for (o, d) in qacc.iter_mut().zip(self.tdot_v(q, v).iter()) {
            *o += d;
        }
    }

    /// MuJoCo's `qacc` → our `v̇ = T⁻¹ (qacc − Ṫ v)` at `(q, v)` (ours).
    pub fn vdot_from_qacc(&self, q: &[f64], v: &[f64], qacc: &[f64], vdot: &mut [f64]) {
        let shifted: Vec<f64> = qacc
            .iter()
            .zip(self.tdot_v(q, v).iter())
            .map(|(a, d)| a - d)
            .collect();
        self.v_from_qvel(q, &shifted, vdot);
    }

    /// The velocity map `T` (`qvel = T v`), nv × nv.
    pub fn velocity_map(&self, q: &[f64]) -> DMatrix<f64> {
        let mut t = DMatrix::zeros(self.nv_mj, self.nv);
        let mut e = vec![0.0; self.nv];
        let mut col = vec![0.0; self.nv_mj];
        for j in 0..self.nv {
            e.iter_mut().for_each(|x| *x = 0.0);
            e[j] = 1.0;
            self.qvel_from_v(q, &e, &mut col);
            t.column_mut(j).copy_from_slice(&col);
        }
        t
    }

    /// `T⁻¹` (`v = T⁻¹ qvel`), built from `Rᵀ` and `Pᵀ` (no numeric inversion).
    pub fn velocity_map_inverse(&self, q: &[f64]) -> DMatrix<f64> {
        let mut t = DMatrix::zeros(self.nv, self.nv_mj);
        let mut e = vec![0.0; self.nv_mj];
        let mut col = vec![0.0; self.nv];
        for j in 0..self.nv_mj {
            e.iter_mut().for_each(|x| *x = 0.0);
            e[j] = 1.0;
            self.v_from_qvel(q, &e, &mut col);
            t.column_mut(j).copy_from_slice(&col);
        }
        t
    }

    /// A Jacobian in our velocity coordinates → MuJoCo's, `J T⁻¹` (rows unchanged).
    pub fn jacobian_mj_from_ours(&self, q: &[f64], j: &DMatrix<f64>) -> DMatrix<f64> {
        j * self.velocity_map_inverse(q)
    }

    /// A MuJoCo Jacobian → our velocity coordinates, `J_mj T`.
    pub fn jacobian_ours_from_mj(&self, q: &[f64], j_mj: &DMatrix<f64>) -> DMatrix<f64> {
        j_mj * self.velocity_map(q)
    }

    /// Our mass matrix → MuJoCo's, `T⁻ᵀ M T⁻¹`.
    pub fn mass_mj_from_ours(&self, q: &[f64], m: &DMatrix<f64>) -> DMatrix<f64> {
        let ti = self.velocity_map_inverse(q);
        ti.transpose() * m * ti
    }

    /// MuJoCo's mass matrix → ours, `Tᵀ M_mj T`.
    pub fn mass_ours_from_mj(&self, q: &[f64], m_mj: &DMatrix<f64>) -> DMatrix<f64> {
        let t = self.velocity_map(q);
        t.transpose() * m_mj * t
    }

    /// MuJoCo's bias `qfrc_bias` at `(q, v)` → our nonlinear effects `Tᵀ (b_mj + M_mj Ṫ v)`.
    ///
    /// `M_mj v̇_mj + b_mj = τ_mj` with `v̇_mj = T v̇ + Ṫ v` gives `M v̇ + b = τ` in our coordinates.
    pub fn bias_ours_from_mj(
        &self,
        q: &[f64],
        v: &[f64],
        m_mj: &DMatrix<f64>,
        b_mj: &[f64],
    ) -> DVector<f64> {
        let shifted = DVector::from_column_slice(b_mj) + m_mj * self.tdot_v(q, v);
        let mut out = vec![0.0; self.nv];
        self.force_ours_from_mj(q, shifted.as_slice(), &mut out);
        DVector::from_vec(out)
    }

    /// A point's (or body's) classical-acceleration drift from MuJoCo, `J̇_mj qvel`, → the drift
    /// in our coordinates, `J̇_mj qvel + J_mj Ṫ v` (so that `a = J_ours v̇ + drift`).
    pub fn drift_ours_from_mj(
        &self,
        q: &[f64],
        v: &[f64],
        j_mj: &DMatrix<f64>,
        jdot_qvel_mj: &DVector<f64>,
    ) -> DVector<f64> {
        jdot_qvel_mj + j_mj * self.tdot_v(q, v)
    }

    /// Our joint torques (`nj`, our order) → MuJoCo `ctrl` for joint-transmission actuators
    /// (unit gear assumed, as [`crate::load`] builds them); other actuators get 0.
    pub fn ctrl_from_joint_torques(&self, tau: &[f64], ctrl: &mut [f64]) {
        assert_eq!(tau.len(), self.nj());
        assert_eq!(ctrl.len(), self.actuator_joint.len());
        for (c, j) in ctrl.iter_mut().zip(&self.actuator_joint) {
            *c = j.map_or(0.0, |k| tau[k]);
        }
    }

    /// `out = T x` (ours → MuJoCo); `T` is orthogonal (`T⁻ᵀ = T`), so this also maps forces.
    fn map_motion(&self, q: &[f64], x: &[f64], out: &mut [f64]) {
        assert_eq!((x.len(), out.len()), (self.nv, self.nv_mj));
        // Passive MuJoCo dofs have no counterpart: zero.
        if self.nv_mj > self.nv {
            out.fill(0.0);
        }
        let bn = self.base_nv();
        if self.root == Root::FreeFlyer {
            let r = self.base_rotation(q);
            let lin = r * Vector3::new(x[0], x[1], x[2]);
            let b = self.base_dof;
            out[b..b + 3].copy_from_slice(lin.as_slice());
            out[b + 3..b + 6].copy_from_slice(&x[3..6]);
        }
        for (k, &d) in self.joint_dof.iter().enumerate() {
            out[d] = x[bn + k];
        }
    }

    /// `out = T⁻¹ x` (MuJoCo → ours); `Tᵀ = T⁻¹`, so this also maps forces.
    fn unmap_motion(&self, q: &[f64], x: &[f64], out: &mut [f64]) {
        assert_eq!((x.len(), out.len()), (self.nv_mj, self.nv));
        let bn = self.base_nv();
        if self.root == Root::FreeFlyer {
            let r = self.base_rotation(q);
            let b = self.base_dof;
            let lin = r.transpose() * Vector3::new(x[b], x[b + 1], x[b + 2]);
            out[0..3].copy_from_slice(lin.as_slice());
            out[3..6].copy_from_slice(&x[b + 3..b + 6]);
        }
        for (k, &d) in self.joint_dof.iter().enumerate() {
            out[bn + k] = x[d];
        }
    }
}

/// Rotation matrix of a quaternion stored `(x y z w)` (normalized first).
pub fn quat_xyzw_rotation(xyzw: &[f64]) -> Matrix3<f64> {
    let q = Quaternion::new(xyzw[3], xyzw[0], xyzw[1], xyzw[2]);
    *UnitQuaternion::from_quaternion(q)
        .to_rotation_matrix()
        .matrix()
}

/// Rotation matrix of a quaternion stored `(w x y z)` as MuJoCo does (normalized first).
pub fn quat_wxyz_rotation(wxyz: &[f64]) -> Matrix3<f64> {
    quat_xyzw_rotation(&[wxyz[1], wxyz[2], wxyz[3], wxyz[0]])
}
