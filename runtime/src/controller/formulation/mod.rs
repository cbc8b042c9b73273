//! How a tick's rows become accelerations and forces: one [`Formulation`] per program setting.
//!
//! | file           | formulation                                                            |
//! |----------------|------------------------------------------------------------------------|
//! | `condensed.rs` | dense backend: hard equalities eliminated, one QP over `z` per level   |
//! | `elimination.rs` | the structured elimination's pivot columns and small LU (condensed)  |
//! | `cones.rs`     | the dense backend's exact cones: cuts and curvature, round by round    |
//! | `full.rs`      | conic backend (clarabel): the full QP with its second-order cones      |
//! | `nullspace.rs` | `formulation = "nullspace"`: pseudoinverse and null-space projection   |
//! | `position/`    | `formulation = "position"`: the increment QP of docs/method.md §6.8    |
//! | `levels.rs`    | what the QP formulations share: a level's QP, backend and solution     |
//!
//! Before a formulation runs, the controller has updated the dynamics and assembled the
//! [`Workspace`] (hard rows over the full `x`, every task's rows, the load weights).

pub(crate) mod condensed;
pub(crate) mod cones;
pub(crate) mod elimination;
pub(crate) mod full;
pub(crate) mod levels;
pub(crate) mod nullspace;
pub(crate) mod position;

use super::state::State;
use super::workspace::Workspace;
use super::{Command, Plan, StepError, TickInfo};
use crate::program::{Backend, Formulation as Kind, Program};
use crate::qp::QpProblem;
pub use nullspace::NullspaceReport;
pub use position::PositionReport;

/// What a formulation reads in a tick: the constant program and its layout, the settable state,
/// and the workspace assembled for this tick (which it may use as scratch).
pub(crate) struct Tick<'a> {
    /// The program.
    pub program: &'a Program,
    /// Its layout.
    pub plan: &'a Plan,
    /// The settable state.
    pub state: &'a State,
    /// The assembled workspace.
    pub ws: &'a mut Workspace,
    /// Configuration.
    pub q: &'a [f64],
    /// Velocity.
    pub v: &'a [f64],
}

/// A way of solving one tick.
pub(crate) trait Formulation: Send {
    /// Computes `x = [v̇ ; w (; t)]` from the assembled tick and writes the command, or fails
    /// (the controller then writes the safe command). `TickInfo::solve_time` is the time spent
    /// in solvers; the controller fills the other times.
    fn step(&mut self, tick: Tick<'_>, cmd: &mut Command) -> Result<TickInfo, StepError>;

    /// The state the tick is assembled at, given the measured `(q, v)`: `false` for the
    /// measured state itself; `true` after writing another into `q_out`, `v_out` (the position
    /// formulation's commanded configuration, docs/method.md §6.8).
    fn assembly_state(
        &mut self,
        _q: &[f64],
        _v: &[f64],
        _q_out: &mut [f64],
        _v_out: &mut [f64],
    ) -> bool {
        false
    }

    /// Whether the tick reads the hard inequality rows over the full `x` in the workspace
    /// (`Workspace::hard`): the condensed formulation writes its own over `z` and checks the
    /// result block by block ([`Workspace::accept`]), so they are filled only on demand.
    fn reads_full_inequalities(&self) -> bool {
        true
    }

    /// The QP of level `k` as last assembled (QP formulations; test hook).
    #[cfg_attr(not(feature = "diagnostics"), allow(dead_code))]
    fn level_problem(&self, _k: usize) -> Option<&QpProblem> {
        None
    }

    /// The solution of level `k`'s QP as last solved, in that QP's variables (`z` when
    /// condensed, `x` otherwise; QP formulations; test and export hook).
    #[cfg_attr(not(feature = "diagnostics"), allow(dead_code))]
    fn level_solution(&self, _k: usize) -> Option<&[f64]> {
        None
    }

    /// Level `k`'s full QP over `x` rebuilt from the last tick (QP formulations; allocates;
    /// test hook).
    #[cfg_attr(not(feature = "diagnostics"), allow(dead_code))]
    fn full_problem(&self, _parts: full::Parts<'_>, _k: usize) -> Option<QpProblem> {
        None
    }

    /// Test hook: with `on`, the dense formulation eliminates the hard equalities with the
    /// orthonormal QR basis in every tick instead of the structured one (docs/method.md §5).
    #[cfg_attr(not(feature = "diagnostics"), allow(dead_code))]
    fn force_qr_basis(&mut self, _on: bool) {}

    /// Whether the last tick's hard equalities were eliminated with the structured basis (dense
    /// formulation; test hook).
    #[cfg_attr(not(feature = "diagnostics"), allow(dead_code))]
    fn structured_basis(&self) -> Option<bool> {
        None
    }

    /// Constraint violations of the last tick (nullspace formulation).
    fn nullspace_report(&self) -> Option<&NullspaceReport> {
        None
    }

    /// The damping offsets, line and approach states (position formulation).
    fn position(&self) -> Option<PositionReport<'_>> {
        None
    }
}

/// The formulation `program` asks for.
pub(crate) fn select(program: &Program, plan: &Plan, ws: &Workspace) -> Box<dyn Formulation> {
    if program.formulation == Kind::Nullspace {
        return Box::new(nullspace::Nullspace::new(program, &plan.contacts, plan.n));
    }
    if program.formulation == Kind::Position {
        return Box::new(position::PositionQp::new(program, plan, ws));
    }
    // The dense backend solves every level in the null space of the hard equalities (exact
    // cones by sequential linearisation); the conic backend gets the full QP.
    if program.solver.backend == Backend::Dense {
        Box::new(condensed::CondensedQp::new(program, plan, &ws.loads))
    } else {
        Box::new(full::FullQp::new(program, plan, &ws.loads))
    }
}
