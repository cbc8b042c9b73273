//! wbc-sim: closed-loop validation of wbc controllers in MuJoCo.
//!
//! * [`load`]: a URDF → MuJoCo model (MuJoCo's URDF parser, MjSpec edits: free joint, floor,
//!   motors, fixed links kept as bodies).
//! * [`convention`]: our `(q, v)` ↔ MuJoCo's `(qpos, qvel)`, generalized forces, Jacobians and
//!   mass matrices, joints matched by name.
//! * [`probe`]: MuJoCo's dynamics quantities at a state (mass matrix, bias, gravity, CoM,
//!   body placements, Jacobians and their time derivatives).
//! * [`scene`]: the MuJoCo model of a closed-loop run (sole geometry, friction, time step), or
//!   [`mjcf`]: a user's MJCF file as the plant, matched to the program by name; [`actuator`]:
//!   the plant's actuator model (ideal torque, lag, PD servo); [`model_error`]: deliberate
//!   mass, CoM, payload and joint-friction errors on either; [`nontwin`]: the non-twin MJCF
//!   plants of `examples/plants/`;
//!   [`pads`]: the self-collision pads of `between` contacts and their contact pairs;
//!   [`sensors`]: `[sensors]`, encoders, IMU and foot forces from the true state, and the
//!   sensor-to-actuation delay.
//! * [`scenario`]: scenario files (TOML): the task file they compile, references, pushes,
//!   contact schedule, walk, handover, criteria.
//! * [`run`]: the closed loop, which sequences [`plant`] (the MuJoCo model and data: state,
//!   torques, pushes, substeps, sensors), [`schedule`] (contact events and force ramps,
//!   reference plans, the walker, the handover) and [`recorder`] (samples, failures, falls, the
//!   recording); [`metrics`]: metrics and pass criteria; [`outcome`]: a run's metrics,
//!   criteria and files as values (a scenario file run in one call); [`report`]: CSV and SVG plots;
//!   [`push`]: push-recovery search; [`robustness`]: bisection of each factor alone and
//!   Monte-Carlo batches over randomised plants.
//! * [`observe`]: the hook that watches a run frame by frame; [`video`]: `--video`, the run
//!   rendered offscreen by MuJoCo's renderer with overlays, encoded by ffmpeg; [`page`]: the
//!   self-contained `report.html` of a run, and several runs side by side; `viewer` (feature
//!   `viewer`): `--viewer`, MuJoCo's interactive viewer on the running loop.
//! * [`qp_export`]: `wbc-sim export-qp`, the level QPs of a window of a closed-loop run with the
//!   controller's solutions, as JSON (for `bench/solvers/`).
//! * [`joint_load`]: applied torques, load ratios `|τ|/τmct` and pad forces of a hold.
//! * walking: the `[walk]` section is a [`wbc_gait::walker::WalkSpec`], driven by
//!   [`wbc_gait::walker::Walker`].
//! * [`table`]: the `[table]` section (a table top, hand pads) and its contact metrics;
//!   [`terrain`]: `[sim.terrain]`, ground blocks (a ledge, a beam) below a lowered floor;
//!   [`endurance`]: time until a motor reaches `t_max` (simulated, else predicted).
//!
//! The robot files come from [`wbc_compiler::robots`] (provisioned by `scripts/setup.sh`).

#![warn(missing_docs)]

pub mod actuator;
pub mod convention;
pub mod endurance;
pub mod joint_load;
pub mod load;
pub mod metrics;
pub mod mjcf;
pub mod model_error;
pub mod nontwin;
pub mod observe;
pub mod outcome;
pub mod pads;
pub mod page;
pub mod plant;
pub mod probe;
pub mod push;
pub mod qp_export;
pub mod recorder;
pub mod report;
pub mod robustness;
pub mod run;
pub mod scenario;
pub mod scene;
pub mod schedule;
pub mod sensors;
pub mod table;
pub mod terrain;
pub mod video;
#[cfg(feature = "viewer")]
pub mod viewer;

pub use mujoco_rs;
