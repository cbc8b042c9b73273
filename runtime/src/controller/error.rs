//! Errors of a control tick. They hold indices only, so returning one never allocates; names
//! come from [`StepError::describe`] (for logs).

use crate::program::Program;
use crate::qp::QpError;

/// Which state vector held the bad value.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StateField {
    /// Configuration `q`.
    Q,
    /// Velocity `v`.
    V,
}

/// A block of hard constraint rows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Block {
    /// Floating-base rows of the dynamics.
    Dynamics,
    /// Kinematic rows of contact `i` (program order).
    ContactKinematics(usize),
    /// Linear wrench-cone rows of contact `i`.
    Cone(usize),
    /// Second-order friction cone of contact `i`.
    FrictionCone(usize),
    /// Torque-limit rows (row = joint).
    TorqueLimits,
    /// Joint position/velocity limit rows (row = joint).
    JointLimits,
    /// An equality inherited from a higher priority level: the rows of task `i`.
    HigherLevelTask(usize),
    /// Epigraph rows of the minimax load term (row = index into the load joints).
    LoadRatio,
    /// An equality inherited from a higher level's load term: the torque of joint `row`, or the
    /// minimax bound `t` (row `usize::MAX`).
    HigherLevelLoad,
    /// An equality inherited from level 0's contact objective rows of the position formulation
    /// (line-contact recovery, approach; row = index among them).
    HigherLevelContact,
}

/// One row of a block.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RowRef {
    /// The block.
    pub block: Block,
    /// Row inside the block.
    pub row: usize,
}

/// Why a tick failed; the command holds the safe output in every case.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StepError {
    /// `q` or `v` has the wrong length.
    StateSize {
        /// Expected `q` length.
        expected_q: usize,
        /// Expected `v` length.
        expected_v: usize,
        /// Given `q` length.
        got_q: usize,
        /// Given `v` length.
        got_v: usize,
    },
    /// A NaN or infinity in the state, found before any arithmetic.
    NonFiniteState {
        /// `q` or `v`.
        field: StateField,
        /// Index of the first bad entry.
        index: usize,
    },
    /// A level's QP failed (infeasible, iteration cap, numerical trouble).
    Solver {
        /// Priority level (0 = highest).
        level: usize,
        /// The solver's error.
        error: QpError,
        /// The constraint row involved, when known.
        culprit: Option<RowRef>,
    },
    /// The solution violates a hard constraint beyond tolerance.
    ConstraintViolated {
        /// Where the worst violation is.
        at: Option<RowRef>,
        /// Its size.
        violation: f64,
    },
    /// A computed torque is not finite.
    NonFiniteOutput {
        /// Joint index.
        joint: usize,
    },
    /// The command buffer was made by another controller ([`super::Controller::command`]).
    ForeignCommand,
}

impl RowRef {
    /// Block and row with names from the program.
    pub fn describe(&self, p: &Program) -> String {
        let joint = |j: usize| p.model.joint(j).name.clone();
        match self.block {
            Block::Dynamics => format!("floating-base dynamics row {}", self.row),
            Block::ContactKinematics(c) => {
                format!(
                    "contact `{}` kinematics row {}",
                    p.contacts[c].name, self.row
                )
            }
            Block::Cone(c) => format!("wrench cone of `{}` row {}", p.contacts[c].name, self.row),
            Block::FrictionCone(c) => format!("friction cone of `{}`", p.contacts[c].name),
            Block::TorqueLimits => format!("torque limit of joint `{}`", joint(self.row)),
            Block::JointLimits => format!("position/velocity limit of joint `{}`", joint(self.row)),
            Block::HigherLevelTask(t) => {
                format!("higher-level task `{}` row {}", p.tasks[t].name, self.row)
            }
            Block::LoadRatio => {
                let j = p
                    .thermal
                    .as_ref()
                    .and_then(|t| t.load_joints.get(self.row).copied());
                match j {
                    Some(j) => format!("load-ratio bound of joint `{}`", joint(j)),
                    None => format!("load-ratio bound row {}", self.row),
                }
            }
            Block::HigherLevelContact => {
                format!("higher-level line-contact or approach row {}", self.row)
            }
            Block::HigherLevelLoad if self.row == usize::MAX => {
                "higher-level minimax load ratio `t`".to_string()
            }
            Block::HigherLevelLoad => {
                format!(
                    "higher-level weighted torque of joint `{}`",
                    joint(self.row)
                )
            }
        }
    }
}

impl StepError {
    /// A sentence naming the level, block and row involved.
    pub fn describe(&self, p: &Program) -> String {
        match self {
            StepError::StateSize {
                expected_q,
                expected_v,
                got_q,
                got_v,
            } => format!(
                "state size: q has {got_q} entries, v {got_v}; expected {expected_q} and {expected_v}"
            ),
            StepError::NonFiniteState { field, index } => {
                format!("non-finite state: {field:?}[{index}]")
            }
            StepError::Solver {
                level,
                error,
                culprit,
            } => match culprit {
                Some(r) => format!("level {level}: {error} ({})", r.describe(p)),
                None => format!("level {level}: {error}"),
            },
            StepError::ConstraintViolated { at, violation } => match at {
                Some(r) => format!("solution violates {} by {violation:e}", r.describe(p)),
                None => format!("solution violates a hard constraint by {violation:e}"),
            },
            StepError::NonFiniteOutput { joint } => {
                format!("non-finite torque for joint `{}`", p.model.joint(*joint).name)
            }
            StepError::ForeignCommand => {
                "the command buffer belongs to another controller".to_string()
            }
        }
    }
}

impl std::fmt::Display for StepError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{self:?}")
    }
}

impl std::error::Error for StepError {}
