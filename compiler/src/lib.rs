//! wbc compiler: reads a URDF and a task spec and emits a runtime program.

pub mod robots;
pub mod urdf;
