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
/// An exact (second-order) friction cone with the dense backend.
pub const EXACT_CONE_DENSE: &str = "E104";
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
/// A `[[frame]]` whose name the URDF already has.
pub const FRAME_EXISTS: &str = "E120";

/// A priority level asks more rows than it has DoF left.
pub const DOF_BUDGET: &str = "W101";
/// A posture joint pattern matching only locked (uncontrolled) joints.
pub const LOCKED_ONLY: &str = "W102";
/// A task or contact on a frame that no DoF moves (its Jacobian is zero).
pub const IMMOBILE_FRAME: &str = "W103";

/// Every compiler code, in order.
pub const ALL: &[&str] = &[
    URDF,
    UNKNOWN_FRAME,
    NO_JOINT,
    NO_TORQUE_LIMIT,
    EXACT_CONE_DENSE,
    NO_CONTROLLED_JOINT,
    BAD_SELF_CONTACT,
    PARTIAL_REFERENCE,
    SOLE_NOT_PLANAR,
    NO_THERMAL_JOINT,
    FRAME_EXISTS,
    DOF_BUDGET,
    LOCKED_ONLY,
    IMMOBILE_FRAME,
];
