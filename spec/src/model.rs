//! The typed data model of a task spec. Every value keeps the span it was read from.

use crate::glob::Glob;
use crate::span::{FileId, Span, Spanned};
use serde::Serialize;
use std::path::PathBuf;

/// A string-valued setting with a fixed set of spellings.
pub trait Keyword: Sized + Copy + 'static {
    /// Every spelling with its value, in documentation order.
    const VARIANTS: &'static [(&'static str, Self)];

    /// The spelling used in the spec.
    fn as_str(self) -> &'static str;

    /// The value spelled `s`, if any.
    fn from_keyword(s: &str) -> Option<Self> {
        Self::VARIANTS
            .iter()
            .find(|(k, _)| *k == s)
            .map(|(_, v)| *v)
    }
}

macro_rules! keyword_enum {
    ($(#[$meta:meta])* $name:ident { $($(#[$vmeta:meta])* $variant:ident = $text:literal,)+ }) => {
        $(#[$meta])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
        pub enum $name {
            $($(#[$vmeta])* #[serde(rename = $text)] $variant,)+
        }

        impl Keyword for $name {
            const VARIANTS: &'static [(&'static str, Self)] = &[$(($text, $name::$variant),)+];
            fn as_str(self) -> &'static str {
                match self {
                    $($name::$variant => $text,)+
                }
            }
        }

        impl std::fmt::Display for $name {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.as_str())
            }
        }
    };
}

keyword_enum! {
    /// How the controller turns tasks into joint commands (`controller.formulation`).
    Formulation {
        /// Whole-body inverse-dynamics QP (docs/method.md §5).
        InverseDynamics = "inverse_dynamics",
        /// Pseudoinverse with null-space projection (docs/method.md §3 baseline).
        Nullspace = "nullspace",
        /// Position-controlled QP over the joint-angle increment (docs/method.md §6.8).
        Position = "position",
    }
}

keyword_enum! {
    /// Which QP solver to use (`controller.solver.backend`).
    Backend {
        /// Let the runtime choose.
        Auto = "auto",
        /// The built-in dense active-set solver.
        Dense = "dense",
        /// The Clarabel interior-point solver (needed for exact friction cones).
        Clarabel = "clarabel",
    }
}

keyword_enum! {
    /// How a contact's wrench is parameterised (`contact.model`).
    ContactModel {
        /// One 6-D wrench with the contact wrench cone (docs/method.md §4).
        WrenchCone = "wrench_cone",
        /// One 3-D force per sole corner.
        FourForces = "four_forces",
        /// A single 3-D force at the frame origin.
        Point = "point",
    }
}

keyword_enum! {
    /// Friction cone shape (`contact.cone`).
    Cone {
        /// Linearised four-sided pyramid.
        Pyramid = "pyramid",
        /// The exact second-order cone.
        Exact = "exact",
    }
}

keyword_enum! {
    /// What a task controls (`task.kind`).
    TaskKind {
        /// Centre of mass position (3 axes).
        Com = "com",
        /// Full pose of a frame (6 axes: x y z, then roll pitch yaw).
        Frame = "frame",
        /// Position of a frame (3 axes).
        Position = "position",
        /// Orientation of a frame (3 axes).
        Orientation = "orientation",
        /// Joint angles.
        Posture = "posture",
        /// Centroidal angular momentum (3 axes).
        AngularMomentum = "angular_momentum",
        /// Pose of a frame in another frame (6 axes in `relative_to`'s axes: x y z, then roll
        /// pitch yaw).
        RelativePose = "relative_pose",
    }
}

impl TaskKind {
    /// Number of task axes, or `None` for posture (one per joint, known only with the URDF).
    pub fn dim(self) -> Option<usize> {
        match self {
            TaskKind::Frame | TaskKind::RelativePose => Some(6),
            TaskKind::Posture => None,
            _ => Some(3),
        }
    }

    /// True for kinds that need a `frame`.
    pub fn needs_frame(self) -> bool {
        matches!(
            self,
            TaskKind::Frame | TaskKind::Position | TaskKind::Orientation | TaskKind::RelativePose
        )
    }

    /// The axis letters a mask string may use, in canonical order.
    pub fn mask_letters(self) -> &'static str {
        match self {
            TaskKind::Frame | TaskKind::RelativePose => "xyzrpy",
            TaskKind::Orientation => "rpy",
            TaskKind::Posture => "",
            _ => "xyz",
        }
    }
}

keyword_enum! {
    /// A thermal load term that can be placed in a priority level.
    LoadTerm {
        /// Minimax load ratio `max_i |τ_i|/τmct,i` through an epigraph variable.
        Minimax = "thermal.minimax",
        /// Torque cost weighted by `1/τmct,i²`.
        Weighted = "thermal.weighted",
    }
}

/// A parsed, spec-level-valid task spec.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Spec {
    /// The spec file in the [`crate::SourceMap`] it was parsed into.
    #[serde(skip)]
    pub file: FileId,
    /// The path of the spec file as given to [`crate::load`] (or the name given to
    /// [`crate::parse_str`]).
    pub path: PathBuf,
    /// `[robot]`.
    pub robot: Robot,
    /// `[controller]`.
    pub controller: Controller,
    /// `[[contact]]`, in file order.
    pub contacts: Vec<Contact>,
    /// `[[task]]`, in file order.
    pub tasks: Vec<Task>,
    /// The `stack` expression, if given.
    pub stack: Option<Spanned<String>>,
    /// Strict priority levels, highest first, resolved from `stack` or from `priority`.
    pub levels: Vec<Level>,
    /// `[limits]`.
    pub limits: Limits,
    /// `[thermal]`, if given.
    pub thermal: Option<Thermal>,
    /// `[[frame]]`: frames the spec adds to the URDF's, in file order.
    pub frames: Vec<FrameDef>,
    /// `[walking]`, if given: which tasks and contacts a walking pattern generator drives.
    pub walking: Option<Walking>,
    /// `[compensation]`, if given.
    pub compensation: Option<Compensation>,
}

impl Spec {
    /// Index of the task named `name`.
    pub fn task_index(&self, name: &str) -> Option<usize> {
        self.tasks.iter().position(|t| t.name.value == name)
    }

    /// The task named `name`.
    pub fn task(&self, name: &str) -> Option<&Task> {
        self.tasks.iter().find(|t| t.name.value == name)
    }

    /// The contact named `name`.
    pub fn contact(&self, name: &str) -> Option<&Contact> {
        self.contacts.iter().find(|c| c.name.value == name)
    }
}

/// `[robot]`: which robot model and which of its joints are controlled.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Robot {
    /// `urdf` as written (relative to the spec file).
    pub urdf: Spanned<String>,
    /// `urdf` resolved against the spec file's directory.
    pub urdf_path: PathBuf,
    /// `floating_base`: true for a free-floating base (humanoids), false for a fixed base.
    pub floating_base: Spanned<bool>,
    /// `controlled_joints`: patterns of the joints the controller drives; `None` means all.
    pub controlled_joints: Option<Vec<Glob>>,
    /// The `[robot]` header.
    pub span: Span,
}

/// `[controller]`: formulation, control period and solver settings.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Controller {
    /// `formulation`.
    pub formulation: Spanned<Formulation>,
    /// `dt`: control period in seconds.
    pub dt: Spanned<f64>,
    /// `[controller.solver]`.
    pub solver: Solver,
}

/// `[controller.solver]`: QP solver settings.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Solver {
    /// `backend`.
    pub backend: Spanned<Backend>,
    /// `max_iterations` per QP solve.
    pub max_iterations: Spanned<u32>,
    /// `tolerance`: primal/dual residual tolerance.
    pub tolerance: Spanned<f64>,
}

/// Sole geometry of a surface contact.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum Sole {
    /// `half_size = [dx, dy]`: a rectangle centred on the frame origin in its x-y plane (m).
    HalfSize(Spanned<[f64; 2]>),
    /// `corners = [[x, y, z], ...]`: explicit corner points in the contact frame (m).
    Corners(Spanned<Vec<[f64; 3]>>),
}

impl Sole {
    /// The corner points in the contact frame; a rectangle gives
    /// `(+dx,+dy), (-dx,+dy), (-dx,-dy), (+dx,-dy)` at z = 0.
    pub fn corners(&self) -> Vec<[f64; 3]> {
        match self {
            Sole::HalfSize(h) => {
                let [dx, dy] = h.value;
                vec![
                    [dx, dy, 0.0],
                    [-dx, dy, 0.0],
                    [-dx, -dy, 0.0],
                    [dx, -dy, 0.0],
                ]
            }
            Sole::Corners(c) => c.value.clone(),
        }
    }

    /// Where the geometry is written.
    pub fn span(&self) -> Span {
        match self {
            Sole::HalfSize(h) => h.span,
            Sole::Corners(c) => c.span,
        }
    }
}

/// One `[[contact]]`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Contact {
    /// `name`: unique identifier.
    pub name: Spanned<String>,
    /// `frame`: the contact frame (the first link of `between` if omitted there).
    pub frame: Spanned<String>,
    /// `model`.
    pub model: Spanned<ContactModel>,
    /// `mu`: friction coefficient.
    pub mu: Spanned<f64>,
    /// `cone`.
    pub cone: Spanned<Cone>,
    /// `half_size` or `corners`; `None` for point contacts.
    pub sole: Option<Sole>,
    /// `fmin`: lower bound of the normal force (N).
    pub fmin: Spanned<f64>,
    /// `fmax`: upper bound of the normal force (N); `None` means unbounded.
    pub fmax: Option<Spanned<f64>>,
    /// `normal`: unit contact normal in the contact frame; `None` means the frame's +z.
    pub normal: Option<Spanned<[f64; 3]>>,
    /// `between = [a, b]`: the wrench acts on `a` and its opposite on `b` (self-contact).
    pub between: Option<[Spanned<String>; 2]>,
    /// `position`: the contact point in `frame` (m); the contact frame is `frame` translated
    /// there. `None` means the frame origin.
    pub position: Option<Spanned<[f64; 3]>>,
    /// `active`: whether the contact is active at start.
    pub active: Spanned<bool>,
    /// `[contact.regularization]`: weights on the contact's resultant wrench about its frame
    /// origin; `None` when absent.
    pub regularization: Option<ContactRegularization>,
    /// `[contact.damping]`: damping control of the position formulation (eqs. 10–13).
    pub damping: Option<ContactDamping>,
    /// `[contact.line]`: line-contact handling of the position formulation (eq. 18).
    pub line: Option<ContactLine>,
    /// `[contact.approach]`: the approach rule of the position formulation (eq. 23).
    pub approach: Option<ContactApproach>,
    /// `[contact.relieve]`: servo gains lowered while the contact carries load.
    pub relieve: Option<ContactRelieve>,
    /// The table header.
    pub span: Span,
}

/// `[contact.damping]`: the damping controller of a contacting end-effector (eqs. 10–13).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ContactDamping {
    /// `force`: `D_P` (N s/m).
    pub force: Spanned<f64>,
    /// `moment`: `D_R` (N m s/rad).
    pub moment: Spanned<f64>,
    /// `time_constant`: `T_P = T_R` (s).
    pub time_constant: Spanned<f64>,
    /// The table.
    pub span: Span,
}

/// `[contact.line]`: line-contact detection and recovery (eq. 18).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ContactLine {
    /// `threshold`: CoP fraction of the half-size entering a line contact.
    pub threshold: Spanned<f64>,
    /// `release`: CoP fraction below which the contact is flat again.
    pub release: Spanned<f64>,
    /// `rate`: recovery angular velocity (rad/s).
    pub rate: Spanned<f64>,
    /// `weight`: weight of the recovery rows.
    pub weight: Spanned<f64>,
    /// `min_force`: smallest normal force at which the CoP is read (N).
    pub min_force: Spanned<f64>,
    /// The table.
    pub span: Span,
}

/// `[contact.approach]`: the approach rule (eq. 23).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ContactApproach {
    /// `threshold`: measured normal force below which the end-effector approaches (N).
    pub threshold: Spanned<f64>,
    /// `speed`: approach speed along the frame's `−z` (m/s).
    pub speed: Spanned<f64>,
    /// `weight`: weight of the approach rows.
    pub weight: Spanned<f64>,
    /// The table.
    pub span: Span,
}

/// `[contact.relieve]`: gain switching of the joints a self-contact relieves.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ContactRelieve {
    /// `joints`: joint patterns.
    pub joints: Option<Vec<Glob>>,
    /// `gain`: servo-gain scale while relieved (0..=1).
    pub gain: Spanned<f64>,
    /// `force`: commanded normal force above which the joints are relieved (N).
    pub force: Spanned<f64>,
    /// The table.
    pub span: Span,
}

/// `[contact.regularization]`: weights of `‖W^½ w_o‖²`, `w_o = (f, n)` the contact's resultant
/// wrench at the contact frame origin in the contact's normal frame (docs/method.md eq. (5.2)).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ContactRegularization {
    /// `tangential`: weight on `f_x² + f_y²` (1/N²).
    pub tangential: Spanned<f64>,
    /// `moment`: weight on `n_x² + n_y²`, the centre-of-pressure offset times `f_z` (1/(N m)²).
    pub moment: Spanned<f64>,
    /// `yaw`: weight on `n_z²` (1/(N m)²).
    pub yaw: Spanned<f64>,
    /// The table.
    pub span: Span,
}

/// A value given once for all axes or once per axis.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum AxisValues {
    /// The same value on every axis.
    Uniform(f64),
    /// One value per task axis.
    PerAxis(Vec<f64>),
}

impl AxisValues {
    /// The value on axis `i`.
    pub fn get(&self, i: usize) -> f64 {
        match self {
            AxisValues::Uniform(v) => *v,
            AxisValues::PerAxis(v) => v.get(i).copied().unwrap_or(0.0),
        }
    }

    /// The values of `n` axes.
    pub fn expand(&self, n: usize) -> Vec<f64> {
        (0..n).map(|i| self.get(i)).collect()
    }

    /// Every value given.
    pub fn values(&self) -> &[f64] {
        match self {
            AxisValues::Uniform(v) => std::slice::from_ref(v),
            AxisValues::PerAxis(v) => v,
        }
    }
}

/// A target orientation.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum Orientation {
    /// `rpy = [roll, pitch, yaw]` (rad), `R = Rz(yaw) Ry(pitch) Rx(roll)`.
    Rpy([f64; 3]),
    /// `quaternion_wxyz = [w, x, y, z]`, normalised.
    Quaternion([f64; 4]),
}

impl Orientation {
    /// The orientation as a unit quaternion `[w, x, y, z]`.
    pub fn to_quaternion_wxyz(&self) -> [f64; 4] {
        match *self {
            Orientation::Quaternion(q) => q,
            Orientation::Rpy([r, p, y]) => {
                let (sr, cr) = (r / 2.0).sin_cos();
                let (sp, cp) = (p / 2.0).sin_cos();
                let (sy, cy) = (y / 2.0).sin_cos();
                [
                    cr * cp * cy + sr * sp * sy,
                    sr * cp * cy - cr * sp * sy,
                    cr * sp * cy + sr * cp * sy,
                    cr * cp * sy - sr * sp * cy,
                ]
            }
        }
    }
}

/// A posture reference.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum Posture {
    /// `"neutral"`: every joint at 0 rad.
    Neutral,
    /// `"initial"`: the configuration at controller start.
    Initial,
    /// A map from joint pattern to angle (rad); joints matched by no pattern stay at 0 rad.
    /// When several patterns match a joint, the last one written wins.
    Joints(Vec<(Glob, Spanned<f64>)>),
}

impl Posture {
    /// The string spellings of `reference.posture` (the other form is a table of angles).
    pub const KEYWORDS: [&'static str; 2] = ["neutral", "initial"];
}

/// `[task.reference]`: the default reference of a task (absent parts hold the initial value).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Reference {
    /// `position` (m, world frame): com, frame and position tasks.
    pub position: Option<Spanned<[f64; 3]>>,
    /// `rpy` or `quaternion_wxyz` (world frame): frame and orientation tasks.
    pub orientation: Option<Spanned<Orientation>>,
    /// `posture`: posture tasks.
    pub posture: Option<Spanned<Posture>>,
    /// `angular_momentum` (N m s): angular-momentum tasks; `None` means zero.
    pub angular_momentum: Option<Spanned<[f64; 3]>>,
}

/// One `[[task]]`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Task {
    /// `name`: unique identifier, used by `stack`.
    pub name: Spanned<String>,
    /// `kind`.
    pub kind: Spanned<TaskKind>,
    /// `weight` (scalar or per axis) inside its priority level.
    pub weight: Spanned<AxisValues>,
    /// `kp`: proportional gain (1/s²; 1/s for angular momentum).
    pub kp: Spanned<AxisValues>,
    /// `kd`: derivative gain (1/s), `2√kp` per axis when omitted.
    pub kd: Spanned<AxisValues>,
    /// `frame`: the controlled frame of frame, position, orientation and relative pose tasks.
    pub frame: Option<Spanned<String>>,
    /// `relative_to`: the reference frame of a relative pose task (the pose of `frame` is
    /// controlled in it).
    pub relative_to: Option<Spanned<String>>,
    /// `joints`: patterns of the joints of a posture task; `None` means all controlled joints.
    pub joints: Option<Vec<Glob>>,
    /// `mask`: which axes are controlled (one flag per axis); `None` means all.
    pub mask: Option<Spanned<Vec<bool>>>,
    /// `[task.reference]`.
    pub reference: Reference,
    /// `priority`: level number (0 is the highest), if the priority form is used.
    pub priority: Option<Spanned<u32>>,
    /// `[task.integral]` (com tasks): integral action on the tracking error.
    pub integral: Option<Integral>,
    /// `[task.disturbance]` (com tasks): an estimate of the unmodelled acceleration, cancelled.
    pub disturbance: Option<Disturbance>,
    /// `[task.servo]` (frame, position, orientation tasks): the task's error also fed to the
    /// joint servos' targets.
    pub servo: Option<ServoFeedback>,
    /// The table header.
    pub span: Span,
}

/// `[task.integral]`: `a* += clamp(k_i ∫ (c_ref − c) dt, ±limit)` (docs/method.md eq. (7.1)).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Integral {
    /// `gain` `k_i` (1/s³).
    pub gain: Spanned<f64>,
    /// `limit`: the largest acceleration the integral may add, per axis (m/s²); anti-windup.
    pub limit: Spanned<f64>,
    /// The table.
    pub span: Span,
}

/// One strict priority level: tasks and load terms summed with weight multipliers.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Level {
    /// `(index into Spec::tasks, weight multiplier)`.
    pub tasks: Vec<(usize, f64)>,
    /// Thermal load terms placed in this level, with weight multipliers.
    pub loads: Vec<(LoadTerm, f64)>,
    /// The level's text in `stack`, or the first `priority` of the level.
    pub span: Span,
}

/// One joint torque limit override of `[limits.torque]`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TorqueLimit {
    /// The joint pattern (the key).
    pub joints: Glob,
    /// Lower torque bound (N m).
    pub lower: f64,
    /// Upper torque bound (N m).
    pub upper: f64,
    /// The value's span.
    pub span: Span,
}

/// `[limits.regularization]`: weights of the regularisation costs.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Regularization {
    /// `acceleration`: weight of `‖q̈‖²`.
    pub acceleration: Spanned<f64>,
    /// `torque`: weight of `‖τ‖²`.
    pub torque: Spanned<f64>,
    /// `wrench`: weight of `‖w‖²` over all contact wrenches or corner forces.
    pub wrench: Spanned<f64>,
}

/// `[task.disturbance]`: `a* −= b̂`, `b̂` the low-passed difference between the measured and the
/// commanded task acceleration (docs/method.md eq. (7.4)).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Disturbance {
    /// `time_constant` `T` of the estimate's low-pass filter (s).
    pub time_constant: Spanned<f64>,
    /// `limit`: the largest acceleration the estimate may cancel, per axis (m/s²).
    pub limit: Spanned<f64>,
    /// The table.
    pub span: Span,
}

/// `[task.servo]`: the servo targets of the joints that move the task's frame offset by
/// `clamp(gain · J_jᵀ (J_j J_jᵀ + λ² I)⁻¹ e, ±limit)` (and their velocity targets by the same map
/// of the velocity error) while no contact holds the frame (docs/method.md eq. (7.5)).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ServoFeedback {
    /// `gain`: the fraction of the first-order joint correction added (1 removes the error
    /// through the servos' stiffness).
    pub gain: Spanned<f64>,
    /// `limit`: the largest offset per joint (rad, or m for a prismatic joint).
    pub limit: Spanned<f64>,
    /// The table.
    pub span: Span,
}

/// `[compensation.damping]`: joint damping the controller injects, `τ −= d q̇` (docs/method.md
/// eq. (7.2)).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Damping {
    /// `gain` `d` (N m s/rad).
    pub gain: Spanned<f64>,
    /// `joints`: patterns of the damped joints; `None` means every joint.
    pub joints: Option<Vec<Glob>>,
    /// The table.
    pub span: Span,
}

/// One `[[compensation.friction]]`: known joint friction added to the command,
/// `τ += f_c tanh(q̇/ε) + f_v q̇` (docs/method.md eq. (7.3)).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Friction {
    /// `joints`: patterns of the joints this entry describes (a later entry wins).
    pub joints: Vec<Glob>,
    /// `coulomb` `f_c` (N m).
    pub coulomb: Spanned<f64>,
    /// `viscous` `f_v` (N m s/rad).
    pub viscous: Spanned<f64>,
    /// `smoothing` `ε` (rad/s): the velocity over which the Coulomb term changes sign.
    pub smoothing: Spanned<f64>,
    /// The table.
    pub span: Span,
}

/// `[compensation]`: torques added after the QP for what the model does not hold.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Compensation {
    /// `[compensation.damping]`, if given.
    pub damping: Option<Damping>,
    /// `[[compensation.friction]]`, in file order.
    pub friction: Vec<Friction>,
    /// The `[compensation]` header.
    pub span: Span,
}

impl Compensation {
    /// The friction entry of joint `joint`: the last one with a matching pattern.
    pub fn friction_for(&self, joint: &str) -> Option<&Friction> {
        self.friction
            .iter()
            .rev()
            .find(|f| f.joints.iter().any(|g| g.matches(joint)))
    }
}

/// `[[frame]]`: a named frame rigidly attached to a URDF link (or to an earlier `[[frame]]`),
/// for contacts and tasks that act at a point the URDF has no link for (a sole centre, a tool
/// tip).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FrameDef {
    /// The new frame's name (must not be a URDF link name).
    pub name: Spanned<String>,
    /// The link or earlier `[[frame]]` it is attached to.
    pub parent: Spanned<String>,
    /// Origin in the parent frame (m).
    pub position: Spanned<[f64; 3]>,
    /// Orientation in the parent frame: roll, pitch, yaw (rad, fixed axes X then Y then Z).
    pub rpy: Spanned<[f64; 3]>,
    /// The whole table.
    pub span: Span,
}

/// One foot of `[walking]`: the contact the gait releases and re-activates and the frame task
/// that moves the foot while it swings (both on the same frame).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct WalkingFoot {
    /// Contact name.
    pub contact: Spanned<String>,
    /// Frame task name.
    pub task: Spanned<String>,
}

/// `[walking]`: the roles a walking pattern generator drives. The gait's timing and footsteps
/// are the schedule's business (a scenario's `[walk]`, or the robot's own planner); the task
/// file says which of its tasks and contacts take the gait's references.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Walking {
    /// The `com` task that follows the pattern's CoM.
    pub com: Spanned<String>,
    /// An `orientation` task turned with the feet's mean heading, if any.
    pub torso: Option<Spanned<String>>,
    /// The left foot.
    pub left: WalkingFoot,
    /// The right foot.
    pub right: WalkingFoot,
    /// The whole table.
    pub span: Span,
}

/// `[limits]`: torque, joint and regularisation settings.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Limits {
    /// `torque`: overrides of the URDF effort limits, in file order.
    pub torque: Vec<TorqueLimit>,
    /// `position`: enforce URDF joint position limits (as acceleration bounds).
    pub position: Spanned<bool>,
    /// `velocity`: enforce URDF joint velocity limits (as acceleration bounds).
    pub velocity: Spanned<bool>,
    /// `horizon`: look-ahead time for turning position/velocity limits into acceleration
    /// bounds (s).
    pub horizon: Spanned<f64>,
    /// `[limits.regularization]`.
    pub regularization: Regularization,
    /// The `[limits]` header (or the top of the file when absent).
    pub span: Span,
}

/// One `[[thermal.motor]]`: two-resistor thermal model of the motors of some joints.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Motor {
    /// `joints`: patterns of the joints driven by this motor type.
    pub joints: Vec<Glob>,
    /// `source`: the data sheet the numbers come from.
    pub source: Option<Spanned<String>>,
    /// `t_max`: maximum core temperature (°C).
    pub t_max: Spanned<f64>,
    /// `t_air`: ambient temperature (°C).
    pub t_air: Spanned<f64>,
    /// `c1`: core heat capacity (J/K).
    pub c1: Spanned<f64>,
    /// `c2`: housing heat capacity (J/K).
    pub c2: Spanned<f64>,
    /// `r1`: core-to-housing thermal resistance (K/W).
    pub r1: Spanned<f64>,
    /// `r2`: housing-to-air thermal resistance (K/W).
    pub r2: Spanned<f64>,
    /// `re`: winding electrical resistance (Ω).
    pub re: Spanned<f64>,
    /// `k`: joint-side torque constant (N m/A, motor constant times gear ratio).
    pub k: Spanned<f64>,
    /// The table header.
    pub span: Span,
}

impl Motor {
    /// Maximum continuous torque `τmct = K √((Tmax − Tair) / (Re (R1 + R2)))` (N m).
    pub fn tau_mct(&self) -> f64 {
        let heat = (self.t_max.value - self.t_air.value) / (self.r1.value + self.r2.value);
        self.k.value * (heat / self.re.value).max(0.0).sqrt()
    }
}

/// `[thermal.minimax]` or `[thermal.weighted]`: a load term of the cost.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LoadTermSpec {
    /// `weight` of the term inside its priority level.
    pub weight: Spanned<f64>,
    /// `priority`: level number, if the priority form is used.
    pub priority: Option<Spanned<u32>>,
    /// The table header.
    pub span: Span,
}

/// `[thermal.margin]`: load-term weights grow as the core temperature nears `t_max`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MarginWeight {
    /// `threshold`: margin `t_max − T_core` (K) below which the weights start to grow.
    pub threshold: Spanned<f64>,
    /// `max_scale`: weight multiplier reached at zero margin.
    pub max_scale: Spanned<f64>,
}

impl MarginWeight {
    /// Weight multiplier at temperature margin `margin` (K): 1 above `threshold`, rising
    /// linearly to `max_scale` at 0 and held there below.
    pub fn scale(&self, margin: f64) -> f64 {
        let t = ((self.threshold.value - margin) / self.threshold.value).clamp(0.0, 1.0);
        1.0 + (self.max_scale.value - 1.0) * t
    }
}

/// `[thermal]`: motor thermal data and joint-load terms (docs/method.md §6).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Thermal {
    /// `[[thermal.motor]]`, in file order.
    pub motors: Vec<Motor>,
    /// `[thermal.minimax]`, if enabled.
    pub minimax: Option<LoadTermSpec>,
    /// `[thermal.weighted]`, if enabled.
    pub weighted: Option<LoadTermSpec>,
    /// `[thermal.margin]`, if given.
    pub margin: Option<MarginWeight>,
    /// The `[thermal]` header.
    pub span: Span,
}

impl Thermal {
    /// The motor data of joint `joint`: the last motor entry with a matching pattern.
    pub fn motor_for(&self, joint: &str) -> Option<&Motor> {
        self.motors
            .iter()
            .rev()
            .find(|m| m.joints.iter().any(|g| g.matches(joint)))
    }

    /// The load term spec of `term`, if enabled.
    pub fn load_term(&self, term: LoadTerm) -> Option<&LoadTermSpec> {
        match term {
            LoadTerm::Minimax => self.minimax.as_ref(),
            LoadTerm::Weighted => self.weighted.as_ref(),
        }
    }
}
