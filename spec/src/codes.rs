//! Stable diagnostic codes of the spec layer.
//!
//! `E0xx` are errors and `W0xx` warnings found without the URDF. The compiler uses `E1xx` and
//! `W1xx` for URDF-dependent findings, so codes never collide.

/// The spec file cannot be read.
pub const IO: &str = "E000";
/// TOML syntax error.
pub const SYNTAX: &str = "E001";
/// A key that the data model does not know.
pub const UNKNOWN_KEY: &str = "E002";
/// A value of the wrong TOML type.
pub const WRONG_TYPE: &str = "E003";
/// A required key is missing.
pub const MISSING_KEY: &str = "E004";
/// A string that is not one of the allowed values.
pub const UNKNOWN_VALUE: &str = "E005";
/// A number that is NaN or infinite.
pub const NOT_FINITE: &str = "E006";
/// A number that must be non-negative is negative.
pub const NEGATIVE: &str = "E007";
/// A number that must be strictly positive is not.
pub const NOT_POSITIVE: &str = "E008";
/// A lower bound above its upper bound (e.g. `fmin > fmax`).
pub const BAD_BOUNDS: &str = "E009";
/// An array of the wrong length.
pub const BAD_LENGTH: &str = "E010";
/// An integer outside its allowed range.
pub const OUT_OF_RANGE: &str = "E011";
/// Two tasks with the same name.
pub const DUPLICATE_TASK: &str = "E012";
/// Two contacts with the same name.
pub const DUPLICATE_CONTACT: &str = "E013";
/// Two contacts on the same frame.
pub const DUPLICATE_CONTACT_FRAME: &str = "E014";
/// A task or contact name that is empty or not an identifier.
pub const BAD_NAME: &str = "E015";
/// An empty or malformed joint/frame name pattern, or an empty list of them.
pub const BAD_GLOB: &str = "E016";
/// A key that has no meaning for this task kind or contact model.
pub const NOT_APPLICABLE: &str = "E017";
/// Two keys that exclude each other (e.g. `half_size` and `corners`).
pub const CONFLICT: &str = "E018";
/// Degenerate geometry: collinear corners, zero normal or quaternion, a link in contact with
/// itself.
pub const DEGENERATE: &str = "E019";
/// A malformed axis mask.
pub const BAD_MASK: &str = "E020";
/// The `stack` expression does not parse.
pub const STACK_SYNTAX: &str = "E021";
/// The `stack` expression names something that is not a task or load term.
pub const STACK_UNKNOWN: &str = "E022";
/// Both `stack` and per-task `priority` are given.
pub const STACK_AND_PRIORITY: &str = "E023";
/// A task appears more than once in the `stack`.
pub const STACK_REPEAT: &str = "E024";
/// Some tasks have a `priority` and others do not.
pub const PRIORITY_MISSING: &str = "E025";
/// Thermal data with `t_max <= t_air`.
pub const THERMAL_TEMPERATURES: &str = "E026";
/// A thermal load term without any motor data.
pub const THERMAL_NO_MOTORS: &str = "E027";
/// The same joint pattern given twice.
pub const DUPLICATE_PATTERN: &str = "E028";
/// `[walking]` names a task or contact that does not exist or cannot play its role.
pub const BAD_WALKING: &str = "E029";
/// Two `[[frame]]` tables define the same frame name.
pub const DUPLICATE_FRAME: &str = "E030";

/// A task whose weight is zero has no effect.
pub const ZERO_WEIGHT: &str = "W001";
/// A task that the `stack` does not use is not controlled.
pub const UNUSED_TASK: &str = "W002";
/// Thermal data without a `source`.
pub const NO_SOURCE: &str = "W003";
/// A direction or quaternion that was not of unit length and has been normalised.
pub const NORMALISED: &str = "W004";
/// A limit horizon shorter than the control period.
pub const SHORT_HORIZON: &str = "W005";
/// No task defined.
pub const NO_TASK: &str = "W006";
/// A floating-base robot without any active contact.
pub const NO_CONTACT: &str = "W007";
/// A friction coefficient unusually high for a real surface.
pub const HIGH_FRICTION: &str = "W008";

/// Every code of the spec layer, in order.
pub const ALL: &[&str] = &[
    IO,
    SYNTAX,
    UNKNOWN_KEY,
    WRONG_TYPE,
    MISSING_KEY,
    UNKNOWN_VALUE,
    NOT_FINITE,
    NEGATIVE,
    NOT_POSITIVE,
    BAD_BOUNDS,
    BAD_LENGTH,
    OUT_OF_RANGE,
    DUPLICATE_TASK,
    DUPLICATE_CONTACT,
    DUPLICATE_CONTACT_FRAME,
    BAD_NAME,
    BAD_GLOB,
    NOT_APPLICABLE,
    CONFLICT,
    DEGENERATE,
    BAD_MASK,
    STACK_SYNTAX,
    STACK_UNKNOWN,
    STACK_AND_PRIORITY,
    STACK_REPEAT,
    PRIORITY_MISSING,
    THERMAL_TEMPERATURES,
    THERMAL_NO_MOTORS,
    DUPLICATE_PATTERN,
    BAD_WALKING,
    DUPLICATE_FRAME,
    ZERO_WEIGHT,
    UNUSED_TASK,
    NO_SOURCE,
    NORMALISED,
    SHORT_HORIZON,
    NO_TASK,
    NO_CONTACT,
    HIGH_FRICTION,
];
