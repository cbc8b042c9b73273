//! Stable diagnostic codes of the compiler's URDF-level checks (`E1xx` errors, `W1xx` warnings).
//!
//! The spec layer uses `E0xx`/`W0xx` ([`wbc_spec::codes`]); the two ranges never collide.

/// The URDF named by `robot.urdf` cannot be read or is not a supported model.
pub const URDF: &str = "E100";
/// A frame or link name that is not a link of the URDF.
pub const UNKNOWN_FRAME: &str = "E101";
/// A joint pattern that matches no joint of the URDF.
pub const NO_JOINT: &str = "E102";
/// A controlled joint without a torque limit in the URDF or in `[limits.torque]`.
pub const NO_TORQUE_LIMIT: &str = "E103";
/// A posture task none of whose joints is controlled.
pub const NO_CONTROLLED_JOINT: &str = "E105";
/// A self-contact between links of one rigid body, or whose frame is not on its first link.
pub const BAD_SELF_CONTACT: &str = "E106";
/// A frame-task reference giving only the position or only the orientation.
pub const PARTIAL_REFERENCE: &str = "E107";
/// Wrench-cone corners that do not lie in one plane parallel to the frame's x-y plane.
pub const SOLE_NOT_PLANAR: &str = "E108";
/// Thermal load terms, but no controlled joint has motor data.
pub const NO_THERMAL_JOINT: &str = "E109";
/// `robot.controlled_joints` leaves joints locked, which the runtime does not execute.
pub const LOCKED_JOINTS: &str = "E110";
/// A joint-load term (`thermal.minimax`, `thermal.weighted`) with `formulation = "nullspace"`.
pub const NULLSPACE_LOAD_TERM: &str = "E111";
/// A self-contact (`between`) with `formulation = "nullspace"`.
pub const NULLSPACE_SELF_CONTACT: &str = "E112";
/// No priority level (no task and no load term): the runtime's tick has nothing to solve.
pub const NO_LEVEL: &str = "E114";
/// A contact `regularization` with `formulation = "nullspace"`.
pub const NULLSPACE_CONTACT_REGULARIZATION: &str = "E115";
/// `formulation = "position"` with the clarabel backend or an exact friction cone (it solves with
/// the condensed dense backend).
pub const POSITION_BACKEND: &str = "E116";
/// A task the position formulation cannot command: angular momentum, integral action or a
/// disturbance estimate (acceleration-level terms).
pub const POSITION_TASK: &str = "E117";
/// `[compensation]` (torque additions) with `formulation = "position"`.
pub const POSITION_COMPENSATION: &str = "E118";
/// A position-formulation contact key on a contact that cannot have it: `[contact.line]` on a
/// point or self-contact, `[contact.relieve]` on a contact without `between`,
/// `[contact.approach]` on a self-contact.
pub const POSITION_CONTACT_KEY: &str = "E119";
/// The runtime's `Controller::new` refuses the compiled program (a gap in these checks).
pub const RUNTIME_REFUSES: &str = "E113";

/// At rest the active ground contacts carry exactly the weight: their `fmin` push more, or
/// their `fmax` allow less.
pub const FORCE_BOUNDS_VS_WEIGHT: &str = "E120";
/// A torque limit below the gravity torque the joint must supply at the initial posture.
pub const TORQUE_BELOW_GRAVITY: &str = "E121";
/// The initial posture (a posture reference) outside the enforced joint position limits.
pub const POSTURE_OUTSIDE_LIMITS: &str = "E122";
/// The dry first tick fails: a level's QP is infeasible (or its solution breaks a hard
/// constraint) at the initial state.
pub const DRY_TICK: &str = "E123";
/// A `[[frame]]` whose name the URDF already has.
pub const FRAME_EXISTS: &str = "E130";

/// A priority level asks more rows than it has DoF left.
pub const DOF_BUDGET: &str = "W101";
/// A posture joint pattern matching only locked (uncontrolled) joints.
pub const LOCKED_ONLY: &str = "W102";
/// A task or contact on a frame that no DoF moves (its Jacobian is zero).
pub const IMMOBILE_FRAME: &str = "W103";
/// A position-formulation key (`[contact.damping]`, `line`, `approach`, `relieve`) under another
/// formulation, which ignores it.
pub const POSITION_ONLY: &str = "W104";

/// Every compiler code, in order.
pub const ALL: &[&str] = &[
    URDF,
    UNKNOWN_FRAME,
    NO_JOINT,
    NO_TORQUE_LIMIT,
    NO_CONTROLLED_JOINT,
    BAD_SELF_CONTACT,
    PARTIAL_REFERENCE,
    SOLE_NOT_PLANAR,
    NO_THERMAL_JOINT,
    LOCKED_JOINTS,
    NULLSPACE_LOAD_TERM,
    NULLSPACE_SELF_CONTACT,
    NULLSPACE_CONTACT_REGULARIZATION,
    NO_LEVEL,
    POSITION_BACKEND,
    POSITION_TASK,
    POSITION_COMPENSATION,
    POSITION_CONTACT_KEY,
    RUNTIME_REFUSES,
    FORCE_BOUNDS_VS_WEIGHT,
    TORQUE_BELOW_GRAVITY,
    POSTURE_OUTSIDE_LIMITS,
    DRY_TICK,
    FRAME_EXISTS,
    DOF_BUDGET,
    LOCKED_ONLY,
    IMMOBILE_FRAME,
    POSITION_ONLY,
];
