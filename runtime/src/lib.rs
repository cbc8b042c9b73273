//! wbc runtime: executes a compiled program every control tick, allocation-free.
//!
//! See [`model`] for the `q`/`v` conventions and the joint order.

pub mod model;
pub mod spatial;
