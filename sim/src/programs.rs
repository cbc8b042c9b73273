//! Controller programs built in code for the closed-loop scenarios (until the spec compiler
//! writes them from `examples/*.toml`): TALOS or G1 balancing on both feet, or standing on one
//! foot with a frame task on the other, or walking with a frame task on each foot.
//!
//! The stack follows the examples: level 0 holds the CoM and the torso orientation, level 1 the
//! posture and (single support, walking) the foot poses. Soles:
//!
//! * TALOS: the `*_sole_link` frames, a ±0.10 × ±0.065 m rectangle centred on them;
//! * G1: a frame `*_sole` added to the model at the centre of the four collision spheres of the
//!   ankle-roll link (`(0.035, 0, −0.035)` in that link), a ±0.085 × ±0.025 m rectangle (the largest
//!   axis-aligned rectangle inside the spheres' trapezoid) for the wrench cone, the sphere bottoms
//!   themselves for four forces.

use serde::Deserialize;
use wbc_compiler::robots::Robot;
use wbc_runtime::model::{Frame, Model, Root};
use wbc_runtime::program::*;
use wbc_runtime::spatial::{Se3, M3, V3};

/// Force model of the feet.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Feet {
    /// 6D wrench with the contact wrench cone of the sole rectangle.
    WrenchCone,
    /// One 3D force per sole corner.
    FourForces,
}

/// What the program is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Behaviour {
    /// Both feet in contact: CoM, torso, posture.
    Balance,
    /// Same, plus a 6D frame task on the right foot (to lift it once its contact is released).
    SingleSupport,
    /// Both feet in contact and a 6D frame task on each foot: the walking pattern of the
    /// scenario's `[walk]` releases, swings and lands them in turn.
    Walk,
}

/// Gains and weights of a code-built program (the scenario may override them).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Tuning {
    /// CoM proportional gain (1/s²); kd = 2√kp.
    pub com_kp: f64,
    /// CoM weight.
    pub com_weight: f64,
    /// Torso orientation gain.
    pub torso_kp: f64,
    /// Torso orientation weight.
    pub torso_weight: f64,
    /// Swing foot pose gain.
    pub foot_kp: f64,
    /// Swing foot pose weight.
    pub foot_weight: f64,
    /// Posture gain.
    pub posture_kp: f64,
    /// Posture weight.
    pub posture_weight: f64,
    /// Friction coefficient the controller assumes.
    pub mu: f64,
    /// Minimum normal force of an active contact (N).
    pub fmin: f64,
    /// Put the posture in a second strict level (else one weighted level).
    pub strict_posture: bool,
    /// Regularisation weight on `v̇`.
    pub reg_acceleration: f64,
    /// Regularisation weight on `τ`.
    pub reg_torque: f64,
    /// Regularisation weight on the contact force variables (keeps the CoP off the sole edges).
    pub reg_wrench: f64,
}

impl Default for Tuning {
    fn default() -> Self {
        Self {
            com_kp: 10.0,
            com_weight: 1.0,
            torso_kp: 50.0,
            torso_weight: 1.0,
            foot_kp: 100.0,
            foot_weight: 1.0,
            posture_kp: 5.0,
            posture_weight: 1e-3,
            mu: 0.3,
            fmin: 5.0,
            strict_posture: true,
            reg_acceleration: 1e-6,
            reg_torque: 1e-8,
            reg_wrench: 1e-8,
        }
    }
}

/// Names of the contacts and tasks of the programs built here.
pub mod names {
    /// Left foot contact.
    pub const LEFT_FOOT: &str = "left_foot";
    /// Right foot contact.
    pub const RIGHT_FOOT: &str = "right_foot";
    /// CoM task.
    pub const COM: &str = "com";
    /// Torso orientation task.
    pub const TORSO: &str = "torso";
    /// Right (swing) foot frame task of single-support and walking programs.
    pub const SWING: &str = "right_foot_pose";
    /// Left foot frame task of walking programs.
    pub const LEFT_SWING: &str = "left_foot_pose";
    /// Posture task.
    pub const POSTURE: &str = "posture";
}

/// Sole frames of a robot's feet (left, right) in the model returned by [`robot_model`].
pub fn sole_frames(robot: Robot) -> [&'static str; 2] {
    match robot {
        Robot::Talos => ["left_sole_link", "right_sole_link"],
        Robot::G1 => ["left_sole", "right_sole"],
    }
}

/// G1: centre of the sole (the four collision spheres' bottoms) in the ankle-roll link.
const G1_SOLE_CENTER: [f64; 3] = [0.035, 0.0, -0.035];

/// The robot's model with the sole frames of [`sole_frames`] (added for G1).
pub fn robot_model(robot: Robot) -> Model {
    let mut model = wbc_compiler::urdf::load_model(robot.urdf(), Root::FreeFlyer)
        .expect("run scripts/setup.sh");
    if robot == Robot::G1 {
        for (side, sole) in ["left", "right"].iter().zip(sole_frames(robot)) {
            let ankle = model
                .frame_index(&format!("{side}_ankle_roll_link"))
                .expect("G1 ankle roll link");
            let parent = model.frames[ankle].clone();
            let offset = Se3::new(M3::identity(), V3::from(G1_SOLE_CENTER));
            model.frames.push(Frame {
                name: sole.to_string(),
                body: parent.body,
                placement: parent.placement.compose(&offset),
            });
        }
    }
    model
}

/// Sole rectangle half sizes of the wrench cone (m).
pub fn sole_half_size(robot: Robot) -> [f64; 2] {
    match robot {
        Robot::Talos => [0.1, 0.065],
        Robot::G1 => [0.085, 0.025],
    }
}

/// Sole corners of the four-forces model, in the sole frame (m).
pub fn sole_corners(robot: Robot) -> Vec<V3> {
    match robot {
        Robot::Talos => [[0.1, 0.065], [-0.1, 0.065], [-0.1, -0.065], [0.1, -0.065]]
            .iter()
            .map(|c| V3::new(c[0], c[1], 0.0))
            .collect(),
        Robot::G1 => [[0.12, 0.03], [-0.05, 0.025], [-0.05, -0.025], [0.12, -0.03]]
            .iter()
            .map(|c| V3::new(c[0] - G1_SOLE_CENTER[0], c[1], 0.0))
            .collect(),
    }
}

/// Torso frame of the orientation task.
pub fn torso_frame(robot: Robot) -> &'static str {
    match robot {
        Robot::Talos => "torso_2_link",
        Robot::G1 => "torso_link",
    }
}

/// A program for `robot` with feet `feet`, cone `cone` and backend `backend`.
pub fn program(
    robot: Robot,
    behaviour: Behaviour,
    feet: Feet,
    cone: Cone,
    backend: Backend,
    tuning: &Tuning,
) -> Program {
    let model = robot_model(robot);
    let nj = model.nj();
    let [lf, rf] = sole_frames(robot);
    let contact = |name: &str, frame: &str| ContactProgram {
        name: name.into(),
        frame: model.frame_index(frame).expect("sole frame"),
        other_frame: None,
        normal: None,
        model: match feet {
            Feet::WrenchCone => ContactModel::WrenchCone {
                half_size: sole_half_size(robot),
            },
            Feet::FourForces => ContactModel::FourForces {
                corners: sole_corners(robot),
            },
        },
        mu: tuning.mu,
        cone,
        fmin: tuning.fmin,
        fmax: 5.0 * model.mass() * 9.81,
        active: true,
    };
    let task = |name: &str, kind: TaskKind, dim: usize, w: f64, kp: f64| TaskProgram {
        name: name.into(),
        kind,
        mask: vec![true; dim],
        weight: vec![w; dim],
        kp: vec![kp; dim],
        kd: vec![2.0 * kp.sqrt(); dim],
        reference: Vec::new(),
    };
    let mut tasks = vec![
        task(
            names::COM,
            TaskKind::Com,
            3,
            tuning.com_weight,
            tuning.com_kp,
        ),
        task(
            names::TORSO,
            TaskKind::Orientation {
                frame: model.frame_index(torso_frame(robot)).expect("torso"),
            },
            3,
            tuning.torso_weight,
            tuning.torso_kp,
        ),
    ];
    if behaviour == Behaviour::Walk {
        tasks.push(task(
            names::LEFT_SWING,
            TaskKind::Frame {
                frame: model.frame_index(lf).expect("sole frame"),
            },
            6,
            tuning.foot_weight,
            tuning.foot_kp,
        ));
    }
    if behaviour != Behaviour::Balance {
        tasks.push(task(
            names::SWING,
            TaskKind::Frame {
                frame: model.frame_index(rf).expect("sole frame"),
            },
            6,
            tuning.foot_weight,
            tuning.foot_kp,
        ));
    }
    let posture = tasks.len();
    tasks.push(task(
        names::POSTURE,
        TaskKind::Posture {
            joints: (0..nj).collect(),
        },
        nj,
        tuning.posture_weight,
        tuning.posture_kp,
    ));
    // The swing-foot tasks sit with the posture in the last level: a task of a higher level
    // becomes an equality of the levels below, and while its foot is still in contact those rows
    // repeat the contact's own rows (a rank-deficient equality block, which the interior-point
    // backend does not always survive).
    let swing: Vec<usize> = (2..posture).collect();
    let top: Vec<(usize, f64)> = (0..posture)
        .filter(|t| !swing.contains(t) || !tuning.strict_posture)
        .map(|t| (t, 1.0))
        .collect();
    let levels = if tuning.strict_posture {
        let mut last: Vec<(usize, f64)> = swing.iter().map(|&s| (s, 1.0)).collect();
        last.push((posture, 1.0));
        vec![LevelProgram { tasks: top }, LevelProgram { tasks: last }]
    } else {
        let mut all = top;
        all.push((posture, 1.0));
        vec![LevelProgram { tasks: all }]
    };
    let mut limits = urdf_limits(&model);
    limits.reg_acceleration = tuning.reg_acceleration;
    limits.reg_torque = tuning.reg_torque;
    limits.reg_wrench = tuning.reg_wrench;
    Program {
        version: PROGRAM_VERSION,
        dt: 0.001,
        formulation: Formulation::InverseDynamics,
        solver: SolverSettings {
            backend,
            max_iterations: 200,
            tolerance: 1e-8,
        },
        controlled: (0..nj).collect(),
        contacts: vec![
            contact(names::LEFT_FOOT, lf),
            contact(names::RIGHT_FOOT, rf),
        ],
        tasks,
        levels,
        limits,
        layout: Layout {
            n: 0,
            variables: vec![],
            constraints: vec![],
            levels: vec![],
        },
        model,
        thermal: None,
        walking: None,
    }
}

/// Torque, position and velocity limits from the URDF, light regularisation.
pub fn urdf_limits(model: &Model) -> LimitsProgram {
    let nj = model.nj();
    let j = |k: usize| model.joint(k).limits;
    LimitsProgram {
        torque_lower: (0..nj)
            .map(|k| -j(k).effort.unwrap_or(f64::INFINITY))
            .collect(),
        torque_upper: (0..nj)
            .map(|k| j(k).effort.unwrap_or(f64::INFINITY))
            .collect(),
        position: true,
        velocity: true,
        horizon: 0.05,
        q_lower: (0..nj).map(|k| j(k).lower).collect(),
        q_upper: (0..nj).map(|k| j(k).upper).collect(),
        v_max: (0..nj).map(|k| j(k).velocity).collect(),
        reg_acceleration: 1e-6,
        reg_torque: 1e-8,
        reg_wrench: 1e-8,
    }
}
