//! Watching a closed-loop run as it goes: the hook through which `--video` ([`crate::video`]) and
//! `--viewer` (`crate::viewer`, feature `viewer`) see the MuJoCo state.
//!
//! [`crate::run::run_observed`] calls an [`Observer`] once before the first tick and then after
//! every tick that ends a frame period, outside the timed controller step, so the controller's
//! timing never includes rendering; [`Observer::tick`] (by default a no-op) sees the controller
//! after every tick. A run without an observer pays one `Option` test per tick.

use wbc_gait::footsteps::Pose2;
use wbc_gait::walker::WalkTick;

use wbc_runtime::controller::Controller;

use crate::plant::Plant;

/// What an observer sees of the tick that just ran (the plant is at its end).
pub struct FrameInfo<'a> {
    /// Simulated time at the end of the tick (s).
    pub t: f64,
    /// CoM at the tick's state (m).
    pub com: [f64; 3],
    /// CoM reference of the tick (m).
    pub com_ref: [f64; 3],
    /// Per contact (program order): active in the controller.
    pub active: &'a [bool],
    /// Contact names (program order).
    pub names: &'a [String],
    /// The walker's references (walks only).
    pub walk: Option<&'a WalkTick>,
    /// The tick failed (the safe command was applied).
    pub failed: bool,
}

/// A planned footstep as drawn: its contact (program order) and sole placement on the floor.
#[derive(Clone, Copy, Debug)]
pub struct Footprint {
    /// The contact that lands there.
    pub contact: usize,
    /// Sole placement (world x, y, yaw).
    pub pose: Pose2,
    /// Scenario time of the touch-down (s).
    pub t: f64,
}

/// Whether the run goes on after a frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Flow {
    /// Next tick.
    Continue,
    /// Stop the run here (the viewer's window was closed); the recording ends at this tick.
    Stop,
}

/// Something that watches a run frame by frame.
pub trait Observer {
    /// Simulated time between two frames (s).
    fn period(&self) -> f64;
    /// Called once before the first tick, the plant at rest; `footprints` are the walk's planned
    /// footsteps (empty without a walk).
    fn start(&mut self, plant: &mut Plant, footprints: &[Footprint]) -> Result<(), String>;
    /// Called after each tick that ends a frame period.
    fn frame(&mut self, info: &FrameInfo, plant: &mut Plant) -> Result<Flow, String>;
    /// Called once after the last tick.
    fn finish(&mut self) -> Result<(), String>;
    /// Called after every tick (tick `index`, outside the timed step) with the controller as
    /// that tick left it, e.g. to read its QPs ([`crate::qp_export`]); [`Flow::Stop`] ends the
    /// run after this tick. The default does nothing.
    fn tick(&mut self, _index: usize, _controller: &Controller) -> Result<Flow, String> {
        Ok(Flow::Continue)
    }
}
