//! wbc-sim: closed-loop validation of wbc controllers in MuJoCo.
//!
//! * [`load`]: a URDF → MuJoCo model (MuJoCo's URDF parser, MjSpec edits: free joint, floor,
//!   motors, fixed links kept as bodies).
//! * [`convention`]: our `(q, v)` ↔ MuJoCo's `(qpos, qvel)`, generalized forces, Jacobians and
//!   mass matrices, joints matched by name.
//! * [`probe`]: MuJoCo's dynamics quantities at a state (mass matrix, bias, gravity, CoM,
//!   body placements, Jacobians and their time derivatives).
//!
//! The robot files come from [`wbc_compiler::robots`] (provisioned by `scripts/setup.sh`).

#![warn(missing_docs)]

pub mod convention;
pub mod load;
pub mod probe;

pub use mujoco_rs;
