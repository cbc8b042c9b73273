//! MuJoCo's dynamics quantities at a given `(qpos, qvel)`, in MuJoCo's coordinates.
//!
//! [`Probe::set_state`] runs MuJoCo's position and velocity stages (`mj_fwdPosition`,
//! `mj_fwdVelocity`); everything else reads or derives from their results. Matrices are dense
//! nalgebra matrices; Jacobians are 3 × nv with world axes, columns in MuJoCo's `qvel` order (map
//! them with [`crate::convention::Convention`]).

use mujoco_rs::mujoco_c;
use mujoco_rs::prelude::*;
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

/// A MuJoCo data buffer on one model, for reading dynamics quantities.
pub struct Probe<'m> {
    model: &'m MjModel,
    data: MjData<&'m MjModel>,
}

impl<'m> Probe<'m> {
    /// A probe on `model`, at its default state (`qpos0`, zero velocity) until [`Self::set_state`].
    pub fn new(model: &'m MjModel) -> Self {
        let mut p = Self {
            model,
            data: MjData::new(model),
        };
        p.compute();
        p
    }

    /// The model.
    pub fn model(&self) -> &MjModel {
        self.model
    }

    /// The underlying MuJoCo data (after the position and velocity stages).
    pub fn data(&self) -> &MjData<&'m MjModel> {
        &self.data
    }

    /// Number of MuJoCo degrees of freedom.
    pub fn nv(&self) -> usize {
        self.model.ffi().nv as usize
    }

    /// Sets `qpos` and `qvel` and runs the position and velocity stages.
    pub fn set_state(&mut self, qpos: &[f64], qvel: &[f64]) {
        self.data.qpos_mut().copy_from_slice(qpos);
        self.data.qvel_mut().copy_from_slice(qvel);
        self.compute();
    }

    fn compute(&mut self) {
        self.data.fwd_position();
        self.data.fwd_velocity();
    }

    /// Dense joint-space mass matrix `M` (`mj_fullM`), nv × nv.
    pub fn mass_matrix(&self) -> DMatrix<f64> {
        let nv = self.nv();
        let mut buf = vec![0.0; nv * nv];
        self.data.full_m(&mut buf).expect("buffer is nv × nv");
        DMatrix::from_row_slice(nv, nv, &buf)
    }

    /// `qfrc_bias`: Coriolis, centrifugal and gravity forces at the current state.
    pub fn bias(&self) -> DVector<f64> {
        DVector::from_column_slice(self.data.qfrc_bias())
    }

    /// `qfrc_passive`: joint damping, springs and other passive forces (not in the bias).
    pub fn passive(&self) -> DVector<f64> {
        DVector::from_column_slice(self.data.qfrc_passive())
    }

    /// Generalized gravity: the bias at the current `qpos` with zero velocity (state restored).
    pub fn gravity(&mut self) -> DVector<f64> {
        let qvel = self.data.qvel().to_vec();
        self.data.qvel_mut().iter_mut().for_each(|x| *x = 0.0);
        self.data.fwd_velocity();
        let g = self.bias();
        self.data.qvel_mut().copy_from_slice(&qvel);
        self.data.fwd_velocity();
        g
    }

    /// The robot's root body: the first child of the world.
    pub fn root_body(&self) -> usize {
        (1..self.model.ffi().nbody as usize)
            .find(|&b| self.model.body_parentid()[b] == 0)
            .expect("the model has a body below the world")
    }

    /// Whole-body centre of mass in world coordinates (`subtree_com` of the root body).
    pub fn com(&self) -> Vector3<f64> {
        Vector3::from(self.data.subtree_com()[self.root_body()])
    }

    /// Jacobian of the whole-body centre of mass (`mj_jacSubtreeCom` of the root body), 3 × nv.
    pub fn com_jacobian(&mut self) -> DMatrix<f64> {
        let nv = self.nv();
        let mut buf = vec![0.0; 3 * nv];
        let root = self.root_body();
        self.data.jac_subtree_com_into(root, &mut buf);
        DMatrix::from_row_slice(3, nv, &buf)
    }

    /// Id of the body named `name`.
    pub fn body_id(&self, name: &str) -> Option<usize> {
        self.model.name_to_id(MjtObjBase::mjOBJ_BODY, name)
    }

    /// Placement of a body frame in the world: position (`xpos`) and rotation (`xmat`).
    pub fn body_placement(&self, body: usize) -> (Vector3<f64>, Matrix3<f64>) {
        let p = Vector3::from(self.data.xpos()[body]);
        let r = Matrix3::from_row_slice(&self.data.xmat()[body]);
        (p, r)
    }

    /// World point `point` moving with `body`: its translational and the body's rotational
    /// Jacobians (`mj_jac`), each 3 × nv, world axes.
    pub fn jacobian(&self, body: usize, point: &Vector3<f64>) -> (DMatrix<f64>, DMatrix<f64>) {
        let nv = self.nv();
        let (jp, jr) = self
            .data
            .jac(true, true, &[point.x, point.y, point.z], body);
        (
            DMatrix::from_row_slice(3, nv, &jp),
            DMatrix::from_row_slice(3, nv, &jr),
        )
    }

    /// Time derivatives of [`Self::jacobian`] at the current velocity (`mj_jacDot`).
    pub fn jacobian_dot(&self, body: usize, point: &Vector3<f64>) -> (DMatrix<f64>, DMatrix<f64>) {
        let nv = self.nv();
        assert!(
            body < self.model.ffi().nbody as usize,
            "body id out of range"
        );
        let mut jp = vec![0.0; 3 * nv];
        let mut jr = vec![0.0; 3 * nv];
        let pt = [point.x, point.y, point.z];
        // SAFETY: model and data belong together, the body id is in range and both buffers
        // hold 3 × nv numbers; mj_jacDot reads cdof_dot and the kinematics, which the velocity
        // stage computed.
        unsafe {
            mujoco_c::mj_jacDot(
                self.model.ffi(),
                self.data.ffi(),
                jp.as_mut_ptr(),
                jr.as_mut_ptr(),
                &pt,
                body as i32,
            );
        }
        (
            DMatrix::from_row_slice(3, nv, &jp),
            DMatrix::from_row_slice(3, nv, &jr),
        )
    }

    /// Classical acceleration drift `(J̇p qvel, J̇r qvel)` of a world point moving with `body`.
    pub fn drift(&self, body: usize, point: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
        let (jp, jr) = self.jacobian_dot(body, point);
        let qvel = DVector::from_column_slice(self.data.qvel());
        let a = jp * &qvel;
        let w = jr * &qvel;
        (
            Vector3::new(a[0], a[1], a[2]),
            Vector3::new(w[0], w[1], w[2]),
        )
    }
}
