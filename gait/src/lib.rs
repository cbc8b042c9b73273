//! wbc-gait: a walking pattern generator for the whole-body controller.
//!
//! A footstep plan ([`footsteps`]) and its timing become a zero-moment-point (ZMP) reference that
//! stays inside the support polygons ([`zmp`]); preview control on the cart-table (linear
//! inverted pendulum) model turns it into a CoM trajectory ([`preview`], Kajita et al. 2003);
//! the swing feet follow quintic trajectories with a clearance height and zero velocity and
//! acceleration at lift-off and touch-down ([`swing`]). [`pattern`] joins them into one
//! time-indexed walking pattern that a controller samples every tick. Plane geometry (convex
//! hulls, signed distances, sole rectangles) is in [`polygon`]. [`walker`] drives a
//! [`wbc_runtime::controller::Controller`] along a pattern through the roles its task file's
//! `[walking]` names: CoM, torso heading, swing feet, contact switches.
//!
//! No simulator: the walker takes the feet's measured state each tick, from a simulator or a
//! robot.

#![warn(missing_docs)]

pub mod footsteps;
pub mod pattern;
pub mod polygon;
pub mod preview;
pub mod swing;
pub mod walker;
pub mod zmp;

pub use footsteps::{Footstep, FootstepPlan, Pose2, Side, StepParams};
pub use pattern::{FootRef, Phase, PhaseKind, Timing, WalkPattern, WalkSample};
pub use preview::PreviewController;

/// Why a walking pattern cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GaitError {
    /// A parameter is out of range; names the parameter and says why.
    #[error("`{key}`: {why}")]
    Invalid {
        /// The parameter (scenario key).
        key: String,
        /// What is wrong with it.
        why: String,
    },
    /// The Riccati iteration of the preview controller did not converge.
    #[error("preview controller: the Riccati iteration did not converge ({0})")]
    Riccati(String),
    /// The program or controller cannot be walked (no `[walking]` roles, a missing task).
    #[error("{0}")]
    Program(String),
}

/// Shorthand for an [`GaitError::Invalid`].
pub(crate) fn invalid(key: &str, why: impl Into<String>) -> GaitError {
    GaitError::Invalid {
        key: key.into(),
        why: why.into(),
    }
}

/// Wraps an angle to (−π, π].
pub fn wrap_angle(a: f64) -> f64 {
    let two_pi = 2.0 * std::f64::consts::PI;
    let mut x = a % two_pi;
    if x > std::f64::consts::PI {
        x -= two_pi;
    } else if x <= -std::f64::consts::PI {
        x += two_pi;
    }
    x
}
