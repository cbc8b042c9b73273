//! wbc: a declarative whole-body controller for humanoid robots.
//!
//! This root crate re-exports the workspace crates: [`spec`] (the task-spec language),
//! [`compiler`] (URDF + spec → program), [`runtime`] (executes a program every tick), [`gait`]
//! (walking pattern generator: footsteps, ZMP preview control, swing trajectories).

#![warn(missing_docs)]

pub use wbc_compiler as compiler;
pub use wbc_gait as gait;
pub use wbc_runtime as runtime;
pub use wbc_spec as spec;
