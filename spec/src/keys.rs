//! The keys the data model knows, per table; the parser reports every other key.
//!
//! Table paths use dots; `""` is the top level. Arrays of tables (`[[contact]]`) use the array
//! name. Open maps whose keys are joint patterns (`limits.torque`, `task.reference.posture`) are
//! not listed: any key is allowed there.

/// Top-level keys.
pub const TOP: &[&str] = &[
    "stack",
    "robot",
    "controller",
    "contact",
    "task",
    "limits",
    "thermal",
    "frame",
    "walking",
    "compensation",
];
/// Keys of `[robot]`.
pub const ROBOT: &[&str] = &["urdf", "floating_base", "controlled_joints"];
/// Keys of `[controller]`.
pub const CONTROLLER: &[&str] = &["formulation", "dt", "solver"];
/// Keys of `[controller.solver]`.
pub const SOLVER: &[&str] = &["backend", "max_iterations", "tolerance"];
/// Keys of each `[[contact]]`.
pub const CONTACT: &[&str] = &[
    "name",
    "frame",
    "model",
    "mu",
    "cone",
    "half_size",
    "corners",
    "fmin",
    "fmax",
    "normal",
    "between",
    "position",
    "active",
    "regularization",
    "damping",
    "line",
    "approach",
    "relieve",
];
/// Keys of `[contact.damping]` (position formulation).
pub const CONTACT_DAMPING: &[&str] = &["force", "moment", "time_constant"];
/// Keys of `[contact.line]` (position formulation).
pub const CONTACT_LINE: &[&str] = &["threshold", "release", "rate", "weight", "min_force"];
/// Keys of `[contact.approach]` (position formulation).
pub const CONTACT_APPROACH: &[&str] = &["threshold", "speed", "weight"];
/// Keys of `[contact.relieve]` (position formulation).
pub const CONTACT_RELIEVE: &[&str] = &["joints", "gain", "force"];
/// Keys of `[contact.regularization]`.
pub const CONTACT_REGULARIZATION: &[&str] = &["tangential", "moment", "yaw"];
/// Keys of each `[[task]]`.
pub const TASK: &[&str] = &[
    "name",
    "kind",
    "weight",
    "kp",
    "kd",
    "frame",
    "relative_to",
    "joints",
    "mask",
    "reference",
    "priority",
    "integral",
    "disturbance",
    "servo",
];
/// Keys of `[task.integral]`.
pub const INTEGRAL: &[&str] = &["gain", "limit"];
/// Keys of `[task.servo]`.
pub const SERVO: &[&str] = &["gain", "limit"];
/// Keys of `[task.disturbance]`.
pub const DISTURBANCE: &[&str] = &["time_constant", "limit"];
/// Keys of `[task.reference]`.
pub const REFERENCE: &[&str] = &[
    "position",
    "rpy",
    "quaternion_wxyz",
    "posture",
    "angular_momentum",
];
/// Keys of `[limits]`.
pub const LIMITS: &[&str] = &[
    "torque",
    "position",
    "velocity",
    "horizon",
    "regularization",
];
/// Keys of `[limits.regularization]`.
pub const REGULARIZATION: &[&str] = &["acceleration", "torque", "wrench"];
/// Keys of `[thermal]`.
pub const THERMAL: &[&str] = &["t_air", "motor", "minimax", "weighted", "margin"];
/// Keys of each `[[thermal.motor]]`.
pub const MOTOR: &[&str] = &[
    "joints", "source", "t_max", "t_air", "c1", "c2", "r1", "r2", "re", "k",
];
/// Keys of `[thermal.minimax]` and `[thermal.weighted]`.
pub const LOAD_TERM: &[&str] = &["weight", "priority"];
/// Keys of `[thermal.margin]`.
pub const MARGIN: &[&str] = &["threshold", "max_scale"];

/// Keys of `[compensation]`.
pub const COMPENSATION: &[&str] = &["damping", "friction"];
/// Keys of `[compensation.damping]`.
pub const DAMPING: &[&str] = &["gain", "joints"];
/// Keys of each `[[compensation.friction]]`.
pub const FRICTION: &[&str] = &["joints", "coulomb", "viscous", "smoothing"];

/// Keys of each `[[frame]]`.
pub const FRAME: &[&str] = &["name", "parent", "position", "rpy"];
/// Keys of `[walking]`.
pub const WALKING: &[&str] = &["com", "torso", "left", "right"];
/// Keys of `[walking.left]` and `[walking.right]`.
pub const WALKING_FOOT: &[&str] = &["contact", "task"];

/// Every table of the data model with its keys.
pub const TABLES: &[(&str, &[&str])] = &[
    ("", TOP),
    ("robot", ROBOT),
    ("controller", CONTROLLER),
    ("controller.solver", SOLVER),
    ("contact", CONTACT),
    ("contact.regularization", CONTACT_REGULARIZATION),
    ("contact.damping", CONTACT_DAMPING),
    ("contact.line", CONTACT_LINE),
    ("contact.approach", CONTACT_APPROACH),
    ("contact.relieve", CONTACT_RELIEVE),
    ("task", TASK),
    ("task.reference", REFERENCE),
    ("task.integral", INTEGRAL),
    ("task.disturbance", DISTURBANCE),
    ("task.servo", SERVO),
    ("limits", LIMITS),
    ("limits.regularization", REGULARIZATION),
    ("thermal", THERMAL),
    ("thermal.motor", MOTOR),
    ("thermal.minimax", LOAD_TERM),
    ("thermal.weighted", LOAD_TERM),
    ("thermal.margin", MARGIN),
    ("frame", FRAME),
    ("walking", WALKING),
    ("walking.left", WALKING_FOOT),
    ("walking.right", WALKING_FOOT),
    ("compensation", COMPENSATION),
    ("compensation.damping", DAMPING),
    ("compensation.friction", FRICTION),
];

/// Every key of the data model as a dotted path (`"contact.mu"`, `"stack"`).
pub fn all_paths() -> Vec<String> {
    TABLES
        .iter()
        .flat_map(|(table, keys)| {
            keys.iter().map(move |k| {
                if table.is_empty() {
                    (*k).to_string()
                } else {
                    format!("{table}.{k}")
                }
            })
        })
        .collect()
}
