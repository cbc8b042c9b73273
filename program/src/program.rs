//! The compiled program: everything the runtime needs, with every name already resolved to an
//! index. Written by `wbc-compile` (serde, versioned), read by the runtime's controller without
//! further parsing. The runtime never looks at TOML or URDF.
//!
//! # QP variables (inverse-dynamics formulation, docs/method.md §5)
//!
//! `x = [v̇ (nv) ; w_0 ; w_1 ; …]` where `w_i` is contact `i`'s force vector: 6 components
//! `(f, n)` in the contact frame for a wrench cone, `3 k` components (one 3D force per corner, in
//! the contact frame) for four forces, 3 for a point contact. Torques are eliminated through
//! the actuated rows of the dynamics, `τ = M_a v̇ + n_a − J_aᵀ w` (fewer variables, and the
//! torque-limit rows are the only place they appear).

use crate::model::Model;
use crate::motor::MotorThermal;
use crate::spatial::V3;
use serde::{Deserialize, Serialize};
use std::ops::Range;

/// Version of the program format; the runtime refuses other versions.
pub const PROGRAM_VERSION: u32 = 6;

/// How tasks become joint torques.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Formulation {
    /// Whole-body inverse-dynamics QP with strict priority levels (docs/method.md §5).
    InverseDynamics,
    /// Pseudoinverse + null-space projection baseline (docs/method.md §3).
    Nullspace,
    /// Position-controlled multi-contact QP over the joint-angle increment (docs/method.md
    /// §6.8, Hiraoka et al. eqs. 2–24): joint-angle commands for position servos.
    Position,
}

/// Which QP backend solves each level.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Backend {
    /// Warm-started dense active set on faer (linear cones only).
    Dense,
    /// clarabel interior point (second-order cones allowed).
    Clarabel,
}

/// Solver settings.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SolverSettings {
    /// Backend used on every level.
    pub backend: Backend,
    /// Iteration cap per level.
    pub max_iterations: u32,
    /// Feasibility/optimality tolerance.
    pub tolerance: f64,
}

/// Force model of a contact.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum ContactModel {
    /// One 6D wrench with the contact wrench cone of a rectangular sole (docs/method.md §4).
    WrenchCone {
        /// Sole half-sizes `(dx, dy)` (m).
        half_size: [f64; 2],
    },
    /// One 3D force per corner (corners in the contact frame, m).
    FourForces {
        /// Corner points in the contact frame.
        corners: Vec<V3>,
    },
    /// A single 3D force at the frame origin.
    Point,
}

/// Friction cone shape.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Cone {
    /// Inner linear pyramid `|f_t,x|, |f_t,y| ≤ μ/√2 · f_n` (conservative, 4 rows).
    Pyramid,
    /// Exact second-order cone `‖f_t‖ ≤ μ f_n` (clarabel backend).
    Exact,
}

/// A contact, resolved.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ContactProgram {
    /// Spec name (handles are resolved from it).
    pub name: String,
    /// Frame where the contact acts; its `z` axis is the contact normal unless `normal` is set.
    pub frame: usize,
    /// For self-contacts (`between`): the other link's frame; the wrench acts equal and opposite
    /// on it and the contact Jacobian is the relative one.
    pub other_frame: Option<usize>,
    /// Contact normal in the frame (unit); `None` = frame `z`.
    pub normal: Option<V3>,
    /// Force model.
    pub model: ContactModel,
    /// Friction coefficient.
    pub mu: f64,
    /// Cone shape.
    pub cone: Cone,
    /// Minimum normal force (N) while active.
    pub fmin: f64,
    /// Maximum normal force (N); infinite when unbounded.
    #[serde(with = "crate::bound")]
    pub fmax: f64,
    /// Active at start.
    pub active: bool,
    /// Weights on the contact's resultant wrench at its frame origin (docs/method.md eq. (5.2));
    /// `None` when off.
    #[serde(default)]
    pub regularization: Option<ContactRegularization>,
    /// Settings of the position formulation (damping control, line contacts, approach, gain
    /// switching; docs/method.md §6.8); the defaults when the spec gives none.
    #[serde(default)]
    pub position: PositionContact,
}

/// A contact's settings in the position formulation (docs/method.md §6.8).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PositionContact {
    /// Damping gain `D_P` of the force rows of eq. 10 (N s/m).
    pub damping_force: f64,
    /// Damping gain `D_R` of the moment rows of eq. 12 (N m s/rad).
    pub damping_moment: f64,
    /// Time constant `T` (both `T_P` and `T_R`) pulling the offset back (s).
    pub time_constant: f64,
    /// Line-contact handling (eq. 18), surface contacts only.
    pub line: Option<LineContact>,
    /// The approach rule of eq. 23.
    pub approach: Option<Approach>,
    /// Gain switching: joints whose servo gains are lowered while this (self-)contact carries
    /// load.
    pub relieve: Option<Relieve>,
}

impl Default for PositionContact {
    fn default() -> Self {
        PositionContact {
            damping_force: 1.0e4,
            damping_moment: 1.0e2,
            time_constant: 1.0,
            line: None,
            approach: None,
            relieve: None,
        }
    }
}

/// Line-contact detection and recovery of a sole (eq. 18).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LineContact {
    /// The measured CoP along an axis, as a fraction of the half-size, beyond which the
    /// contact is a line contact about the other axis.
    pub threshold: f64,
    /// The fraction below which it is a plane contact again (`≤ threshold`).
    pub release: f64,
    /// Angular velocity `v_r` of the recovery rotation (rad/s).
    pub rate: f64,
    /// Weight `W_psup` of the recovery row (level 0).
    pub weight: f64,
    /// Smallest measured normal force at which the CoP is read (N).
    pub min_force: f64,
}

/// The approach rule of eq. 23: an active contact measuring less than `threshold` moves along
/// its `−z` at `speed` until it touches.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Approach {
    /// Normal-force threshold (N).
    pub threshold: f64,
    /// Approach speed `v_z` (m/s).
    pub speed: f64,
    /// Weight `W_pint` of the approach rows (level 0).
    pub weight: f64,
}

/// Gain switching of the joints a self-contact relieves ([H] §IV).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Relieve {
    /// Controlled joints (indices in the joint order) whose gains are scaled.
    pub joints: Vec<usize>,
    /// Gain scale while relieved (0..=1).
    pub gain: f64,
    /// Commanded normal force above which the joints are relieved (N).
    pub force: f64,
}

/// Weights of `‖W^½ w_o‖²`, `w_o = (f, n)` the contact's resultant wrench at its frame origin
/// in its normal frame, `W = diag(t, t, 0, m, m, y)` (docs/method.md eq. (5.2)).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ContactRegularization {
    /// Weight `t` of `f_x² + f_y²`.
    pub tangential: f64,
    /// Weight `m` of `n_x² + n_y²`.
    pub moment: f64,
    /// Weight `y` of `n_z²`.
    pub yaw: f64,
}

impl ContactProgram {
    /// Number of force variables.
    pub fn force_dim(&self) -> usize {
        match &self.model {
            ContactModel::WrenchCone { .. } => 6,
            ContactModel::FourForces { corners } => 3 * corners.len(),
            ContactModel::Point => 3,
        }
    }

    /// Number of kinematic rows (`J_c v̇ = −J̇_c v`): 6 for a sole, 3 for a point.
    pub fn motion_dim(&self) -> usize {
        match self.model {
            ContactModel::Point => 3,
            _ => 6,
        }
    }
}

/// What a task controls.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum TaskKind {
    /// Centre of mass position (3 rows, world axes).
    Com,
    /// Frame pose: position (world axes) then orientation (log map, world axes); 6 rows.
    Frame {
        /// Frame index.
        frame: usize,
    },
    /// Frame origin position (3 rows, world axes).
    Position {
        /// Frame index.
        frame: usize,
    },
    /// Frame orientation (3 rows, log map of `R_ref Rᵀ`, world axes).
    Orientation {
        /// Frame index.
        frame: usize,
    },
    /// Joint positions (one row per listed joint).
    Posture {
        /// Joint indices (`q`/`v` joint order).
        joints: Vec<usize>,
    },
    /// Centroidal angular momentum (3 rows): drives `k_G` to its reference, `kp` acts on it.
    AngularMomentum,
    /// Pose of frame `frame` in frame `relative_to`: position then orientation (log map of
    /// `R_ref Rᵀ`), both in `relative_to`'s axes; 6 rows.
    RelativePose {
        /// The controlled frame `b`.
        frame: usize,
        /// The reference frame `a`.
        relative_to: usize,
    },
}

/// A task, resolved: `J q̈ + J̇ q̇ = a_ref + kp (p_ref − p) + kd (v_ref − v)` on its selected rows.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TaskProgram {
    /// Spec name (handles are resolved from it).
    pub name: String,
    /// What it controls.
    pub kind: TaskKind,
    /// Selected rows of the task's full dimension (axis mask); all `true` when unmasked.
    pub mask: Vec<bool>,
    /// Weight per full-dimension row (within its level).
    pub weight: Vec<f64>,
    /// Proportional gain per row.
    pub kp: Vec<f64>,
    /// Derivative gain per row.
    pub kd: Vec<f64>,
    /// Default position reference: CoM/position `[x y z]`, orientation quaternion `[x y z w]`
    /// (the order of `q`'s base quaternion and of Pinocchio), frame `[x y z, x y z w]`, relative
    /// pose `[x y z, x y z w]` (of `frame` in `relative_to`),
    /// posture one angle per joint, angular momentum `[kx ky kz]`.
    /// Empty = the value at controller start.
    pub reference: Vec<f64>,
    /// Integral action on the error (com tasks; docs/method.md eq. (7.1)); `None` when off.
    #[serde(default)]
    pub integral: Option<IntegralProgram>,
    /// Estimate of the unmodelled acceleration, cancelled (com tasks; docs/method.md eq. (7.4));
    /// `None` when off.
    #[serde(default)]
    pub disturbance: Option<DisturbanceProgram>,
    /// Servo feedback of the task's error (frame, position and orientation tasks;
    /// docs/method.md eq. (7.5)); `None` when off.
    #[serde(default)]
    pub servo: Option<ServoProgram>,
}

/// Offsets the servo targets of the joints moving a task's frame by
/// `clamp(gain · J_jᵀ (J_j J_jᵀ + λ² I)⁻¹ e, ±limit)`, and their velocity targets by the same map
/// of the velocity error, while no active contact holds the frame (docs/method.md eq. (7.5)).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ServoProgram {
    /// Fraction of the first-order joint correction added, ≥ 0.
    pub gain: f64,
    /// Largest offset per joint (rad, m for a prismatic joint), ≥ 0.
    pub limit: f64,
}

/// `a* −= clamp(b̂, ±limit)`, `b̂ ← b̂ + α (a_measured − a_commanded − b̂)`, `α = dt/(T + dt)` per
/// row (docs/method.md eq. (7.4)).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct DisturbanceProgram {
    /// Time constant `T` of the estimate's low-pass filter (s), > 0.
    pub time_constant: f64,
    /// Largest acceleration cancelled per row (m/s²); infinite when unbounded.
    #[serde(with = "crate::bound")]
    pub limit: f64,
}

/// `a* += clamp(gain ∫ (p_ref − p) dt, ±limit)` per row (docs/method.md eq. (7.1)).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct IntegralProgram {
    /// Integral gain `k_i` (1/s³).
    pub gain: f64,
    /// Largest acceleration the integral adds per row (m/s²); infinite when unbounded.
    #[serde(with = "crate::bound")]
    pub limit: f64,
}

impl TaskProgram {
    /// Full dimension before masking.
    pub fn dim(&self) -> usize {
        match &self.kind {
            TaskKind::Frame { .. } | TaskKind::RelativePose { .. } => 6,
            TaskKind::Posture { joints } => joints.len(),
            _ => 3,
        }
    }

    /// Length of the position reference: 3 (CoM, position, angular momentum), 4 (orientation
    /// quaternion), 7 (frame and relative pose: position then quaternion) or one per joint.
    pub fn reference_len(&self) -> usize {
        match &self.kind {
            TaskKind::Orientation { .. } => 4,
            TaskKind::Frame { .. } | TaskKind::RelativePose { .. } => 7,
            _ => self.dim(),
        }
    }

    /// Rows actually in the QP.
    pub fn rows(&self) -> usize {
        self.mask.iter().filter(|m| **m).count()
    }
}

/// One strict priority level: weighted tasks summed in one objective.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LevelProgram {
    /// `(task index, weight multiplier)` in this level.
    pub tasks: Vec<(usize, f64)>,
}

/// Hard limits and regularisation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LimitsProgram {
    /// Torque lower bound per joint (N m); `−∞` when unbounded.
    #[serde(with = "crate::bound::vec")]
    pub torque_lower: Vec<f64>,
    /// Torque upper bound per joint (N m); `+∞` when unbounded.
    #[serde(with = "crate::bound::vec")]
    pub torque_upper: Vec<f64>,
    /// Joint position bounds turned into acceleration bounds over `horizon`.
    pub position: bool,
    /// Joint velocity bounds turned into acceleration bounds over `horizon`.
    pub velocity: bool,
    /// Horizon (s) of the acceleration bounds.
    pub horizon: f64,
    /// Joint position lower bound per joint (rad or m).
    #[serde(with = "crate::bound::vec")]
    pub q_lower: Vec<f64>,
    /// Joint position upper bound per joint.
    #[serde(with = "crate::bound::vec")]
    pub q_upper: Vec<f64>,
    /// Joint velocity bound per joint.
    #[serde(with = "crate::bound::vec")]
    pub v_max: Vec<f64>,
    /// Regularisation weight on `v̇`.
    pub reg_acceleration: f64,
    /// Regularisation weight on `τ`.
    pub reg_torque: f64,
    /// Regularisation weight on contact forces.
    pub reg_wrench: f64,
}

/// A contiguous block of QP variables.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct VarBlock {
    /// What the block holds (`v̇`, `w:left_foot`, …).
    pub name: String,
    /// Column range in `x`.
    pub cols: Range<usize>,
}

/// Kind of a row block.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum RowKind {
    /// `A x = b`.
    Equality,
    /// `l ≤ C x ≤ u`.
    Inequality,
    /// A least-squares objective `‖A x − b‖²`.
    Objective,
}

/// A block of QP rows with its exact structural sparsity.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RowBlock {
    /// What the rows express (`dynamics (floating base)`, `cone:left_foot`, `task:com`, …).
    pub name: String,
    /// Equality, inequality or objective.
    pub kind: RowKind,
    /// Number of rows.
    pub rows: usize,
    /// Columns that can be non-zero (runs of `x` indices), from the kinematic tree.
    pub cols: Vec<Range<usize>>,
    /// Structural non-zeros of the block.
    pub nnz: usize,
}

/// The QP layout decided by the compiler: variables, the hard constraints shared by every level
/// and each level's objective rows.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Layout {
    /// Number of variables.
    pub n: usize,
    /// Variable blocks in order.
    pub variables: Vec<VarBlock>,
    /// Hard constraints (dynamics, contacts, cones, limits).
    pub constraints: Vec<RowBlock>,
    /// Objective row blocks per level.
    pub levels: Vec<Vec<RowBlock>>,
}

/// A compiled whole-body controller.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Program {
    /// Format version ([`PROGRAM_VERSION`]).
    pub version: u32,
    /// The robot.
    pub model: Model,
    /// Control period (s).
    pub dt: f64,
    /// Formulation.
    pub formulation: Formulation,
    /// Solver settings.
    pub solver: SolverSettings,
    /// Joints commanded by the controller (indices); the others are held by a PD at their
    /// initial position and their torque is reported but not optimised for.
    pub controlled: Vec<usize>,
    /// Contacts.
    pub contacts: Vec<ContactProgram>,
    /// Tasks.
    pub tasks: Vec<TaskProgram>,
    /// Strict priority levels, highest first.
    pub levels: Vec<LevelProgram>,
    /// Limits and regularisation.
    pub limits: LimitsProgram,
    /// The QP layout.
    pub layout: Layout,
    /// Motor thermal data and joint-load terms (docs/method.md §6); `None` without `[thermal]`.
    pub thermal: Option<ThermalProgram>,
    /// The tasks and contacts a walking pattern generator drives; `None` without `[walking]`.
    #[serde(default)]
    pub walking: Option<WalkingProgram>,
    /// Torques added after the QP (docs/method.md §7); `None` without `[compensation]`.
    #[serde(default)]
    pub compensation: Option<CompensationProgram>,
}

/// Per-joint torques added to the QP's solution, then clamped to the torque limits
/// (docs/method.md §7). Every vector has one entry per joint (`q`/`v` joint order); zero where
/// a term is off.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CompensationProgram {
    /// Injected damping `d` (N m s/rad): `τ −= d q̇` (eq. (7.2)).
    pub damping: Vec<f64>,
    /// Coulomb friction `f_c` (N m) (eq. (7.3)).
    pub coulomb: Vec<f64>,
    /// Viscous friction `f_v` (N m s/rad) (eq. (7.3)).
    pub viscous: Vec<f64>,
    /// Smoothing velocity `ε` (rad/s) of `tanh(q̇/ε)`, > 0 (eq. (7.3)).
    pub smoothing: Vec<f64>,
}

/// One foot of [`WalkingProgram`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct WalkingFoot {
    /// Index into [`Program::contacts`]: the sole contact released for the swing.
    pub contact: usize,
    /// Index into [`Program::tasks`]: the frame task on the contact's frame that moves the foot.
    pub task: usize,
}

/// The roles of a walking program (`[walking]` of the task file), resolved to indices.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct WalkingProgram {
    /// Index into [`Program::tasks`] of the CoM task.
    pub com: usize,
    /// Index into [`Program::tasks`] of the orientation task turned with the feet, if any.
    pub torso: Option<usize>,
    /// `[left, right]`.
    pub feet: [WalkingFoot; 2],
}

/// The thermal data of one joint's motor.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct JointMotor {
    /// Two-resistor parameters, joint side.
    pub motor: MotorThermal,
    /// Maximum continuous torque `τmct` (N m), computed by the compiler from `motor`.
    pub tau_mct: f64,
    /// The data sheet cited by the spec; empty when none is given.
    pub source: String,
}

/// A joint-load term placed in a priority level.
///
/// Its weight in the level's objective is `weight · multiplier`, times the margin factor of
/// [`ThermalProgram::margin`] when given. It covers the joints [`ThermalProgram::load_joints`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LoadTermProgram {
    /// Index into [`Program::levels`] of the level whose objective holds the term.
    pub level: usize,
    /// The term's own weight (`thermal.minimax.weight` / `thermal.weighted.weight`).
    pub weight: f64,
    /// The stack multiplier (`0.01*thermal.weighted`; 1 in the priority form).
    pub multiplier: f64,
}

impl LoadTermProgram {
    /// `weight · multiplier`, before the margin factor.
    pub fn base_weight(&self) -> f64 {
        self.weight * self.multiplier
    }
}

/// Load-term weights that grow as a core temperature nears its `t_max`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MarginProgram {
    /// Margin `t_max − T1` (K) below which the weights start to grow (> 0).
    pub threshold: f64,
    /// Weight factor at zero margin (≥ 1).
    pub max_scale: f64,
}

impl MarginProgram {
    /// The factor at margin `margin` (K): `1 + (max_scale − 1)·clamp((threshold − m)/threshold,
    /// 0, 1)`; 1 for an infinite margin (no motor data), `max_scale` for a NaN margin.
    pub fn scale(&self, margin: f64) -> f64 {
        let u = (self.threshold - margin) / self.threshold;
        let u = if u.is_nan() { 1.0 } else { u.clamp(0.0, 1.0) };
        1.0 + (self.max_scale - 1.0) * u
    }
}

/// Motor thermal data and joint-load terms (docs/method.md §6, eqs. 2, 14–17).
///
/// # How the QP side uses it
///
/// The load terms are not listed in [`LevelProgram::tasks`]: each enabled term names its level
/// ([`LoadTermProgram::level`]), so a term lives in exactly one level and the task lists stay
/// as they are. Both terms act on the joint torques `τ_i = M_a,i v̇ + n_a,i − J_a,iᵀ w` of
/// [`Self::load_joints`] (the actuated rows already used for the torque limits); `τ` is the
/// controller's torque of the tick (`τ^a + Δτ^c` in the paper's position-controlled form):
///
/// * minimax (eq. 2, first term): an epigraph variable `t` appended after the contact forces
///   (the compiler's layout names its block `t:thermal.minimax`), the level's inequality rows
///   `±τ_i/τmct,i − t ≤ 0` for every load joint, and the objective `W_l t²` with
///   `W_l = base_weight · scale(min_i margin_i)` (one scalar term: the hottest load joint's
///   margin). A strictly lower level keeps `t` at or below its optimum like any objective row.
/// * weighted (eq. 17): objective rows `√W_τ,i · τ_i` with
///   `W_τ,i = base_weight · scale(margin_i) / τmct,i²`.
///
/// With [`Self::margin`] absent every scale is 1. The margins come from a
/// thermal model the runtime steps with the applied torques.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ThermalProgram {
    /// Motor data per joint (length `nj`, joint order); `None` for a joint without any. Locked
    /// joints may have motor data too: their temperatures are modelled but not optimised.
    pub motors: Vec<Option<JointMotor>>,
    /// Controlled joints with motor data, ascending: the joints both load terms cover.
    pub load_joints: Vec<usize>,
    /// The minimax load-ratio term `max_i |τ_i|/τmct,i`, if enabled.
    pub minimax: Option<LoadTermProgram>,
    /// The `1/τmct²`-weighted torque term (eq. 17), if enabled.
    pub weighted: Option<LoadTermProgram>,
    /// Margin-dependent weights, if given.
    pub margin: Option<MarginProgram>,
}

impl ThermalProgram {
    /// `τmct` of joint `joint` (N m), if it has motor data.
    pub fn tau_mct(&self, joint: usize) -> Option<f64> {
        self.motors.get(joint)?.as_ref().map(|m| m.tau_mct)
    }

    /// The margin factor at `margin` (K); 1 without [`Self::margin`].
    pub fn scale(&self, margin: f64) -> f64 {
        self.margin.map_or(1.0, |m| m.scale(margin))
    }

    /// Weight of the minimax term given the smallest margin of the load joints (K); 0 when
    /// the term is disabled.
    pub fn minimax_weight(&self, min_margin: f64) -> f64 {
        self.minimax
            .map_or(0.0, |t| t.base_weight() * self.scale(min_margin))
    }

    /// `W_τ,i` of the weighted term for joint `joint` at its margin (K); 0 when the term is
    /// disabled or the joint has no motor data.
    pub fn weighted_weight(&self, joint: usize, margin: f64) -> f64 {
        match (self.weighted, self.tau_mct(joint)) {
            (Some(t), Some(mct)) => t.base_weight() * self.scale(margin) / (mct * mct),
            _ => 0.0,
        }
    }

    /// The load terms placed in level `level`: minimax first, then weighted.
    pub fn terms_in_level(
        &self,
        level: usize,
    ) -> impl Iterator<Item = (LoadKind, LoadTermProgram)> {
        [
            (LoadKind::Minimax, self.minimax),
            (LoadKind::Weighted, self.weighted),
        ]
        .into_iter()
        .filter_map(move |(k, t)| t.filter(|t| t.level == level).map(|t| (k, t)))
    }
}

/// Which joint-load term.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum LoadKind {
    /// `max_i |τ_i|/τmct,i` through an epigraph variable.
    Minimax,
    /// `Σ_i τ_i²/τmct,i²` (eq. 17).
    Weighted,
}
