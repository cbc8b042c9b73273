//! The settable state of a controller: what the caller changes between ticks (task references,
//! contact states and force bounds, torque limits, the motor temperature estimate). Everything
//! else is either the constant program or per-tick workspace.

use super::task::pos_len;
use crate::program::{ContactProgram, Program, TaskProgram};
use crate::thermal::ThermalModel;

/// A task's reference (all lengths fixed at construction).
#[derive(Clone, Debug)]
pub(crate) struct TaskRef {
    /// Position reference (3, 4 = quaternion `[x y z w]`, 7 = position + quaternion, or one per
    /// joint).
    pub pos: Vec<f64>,
    /// Velocity reference (task dimension).
    pub vel: Vec<f64>,
    /// Acceleration (feedforward) reference (task dimension).
    pub acc: Vec<f64>,
    /// Whether `pos` holds a value (else it is taken from the state at the first tick).
    pub has_pos: bool,
}

impl TaskRef {
    fn new(t: &TaskProgram) -> TaskRef {
        let (dim, pl) = (t.dim(), pos_len(t));
        let has_pos = t.reference.len() == pl;
        TaskRef {
            pos: if has_pos {
                t.reference.clone()
            } else {
                vec![0.0; pl]
            },
            vel: vec![0.0; dim],
            acc: vec![0.0; dim],
            has_pos,
        }
    }
}

/// A contact's switchable state.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ContactState {
    /// Whether the contact carries force.
    pub active: bool,
    /// Normal-force bounds while active (N).
    pub fmin: f64,
    /// Upper normal-force bound while active (N), may be infinite.
    pub fmax: f64,
}

impl ContactState {
    fn new(c: &ContactProgram) -> ContactState {
        ContactState {
            active: c.active,
            fmin: c.fmin,
            fmax: c.fmax,
        }
    }
}

/// Everything the caller may set.
pub(crate) struct State {
    /// Per task, program order.
    pub tasks: Vec<TaskRef>,
    /// Per contact, program order.
    pub contacts: Vec<ContactState>,
    /// Torque bounds per joint (N m).
    pub torque_lower: Vec<f64>,
    /// Upper torque bounds per joint (N m).
    pub torque_upper: Vec<f64>,
    /// The motor temperature estimate (programs with `[thermal]`), stepped with every command.
    pub thermal: Option<ThermalModel>,
    /// Measured contact wrenches and joint torques (position formulation, docs/method.md §6.8).
    pub measured: Measured,
}

/// What the position formulation reads from the robot's sensors: the superscript `a` of
/// docs/method.md §6 (held until set again).
#[derive(Clone, Debug)]
pub(crate) struct Measured {
    /// Per contact, the measured wrench `(f, n)` on the robot in the contact frame at its origin
    /// (a point contact: the force, moments zero).
    pub wrench: Vec<[f64; 6]>,
    /// Whether each contact's wrench was ever set.
    pub wrench_set: Vec<bool>,
    /// Measured joint torques (N m).
    pub torque: Vec<f64>,
    /// Whether the torques were ever set.
    pub torque_set: bool,
}

impl State {
    /// The initial state of `program`.
    pub fn new(program: &Program) -> State {
        State {
            tasks: program.tasks.iter().map(TaskRef::new).collect(),
            contacts: program.contacts.iter().map(ContactState::new).collect(),
            torque_lower: program.limits.torque_lower.clone(),
            torque_upper: program.limits.torque_upper.clone(),
            // The program was validated by the compiler; a bad motor just disables the estimate.
            thermal: program
                .thermal
                .as_ref()
                .and_then(|t| ThermalModel::new(t, program.dt).ok()),
            measured: Measured {
                wrench: vec![[0.0; 6]; program.contacts.len()],
                wrench_set: vec![false; program.contacts.len()],
                torque: vec![0.0; program.model.nj()],
                torque_set: false,
            },
        }
    }
}
