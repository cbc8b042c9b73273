//! wbc compiler: reads a URDF and a task spec and emits a runtime program.

#![warn(missing_docs)]

pub mod codes;
pub mod compile;
pub mod explain;
pub mod layout;
pub mod resolve;
pub mod rest;
pub mod robots;
pub mod sole;
pub mod urdf;

pub use compile::{
    compile, compile_cached, compile_file, compile_source, CompileResult, UrdfCache,
};
