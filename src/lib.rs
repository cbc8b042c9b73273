//! wbc: a declarative whole-body controller for humanoid robots.
//!
//! This root crate re-exports the workspace crates: [`spec`] (the task-spec language),
//! [`compiler`] (URDF + spec → program), [`program`] (the compiled program contract and its
//! `program.json`), [`runtime`] (executes a program every tick), [`gait`]
//! (walking pattern generator: footsteps, ZMP preview control, swing trajectories), and
//! [`check`]: the full check of a spec that `wbc-compile` runs (compile, then a dry first tick
//! of the real controller at the initial posture).

#![warn(missing_docs)]

pub mod check;

pub use wbc_compiler as compiler;
pub use wbc_gait as gait;
pub use wbc_program as program;
pub use wbc_runtime as runtime;
pub use wbc_spec as spec;
