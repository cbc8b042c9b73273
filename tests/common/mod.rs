//! Programs built directly (without the spec compiler) for runtime tests on the real robots.
#![allow(dead_code)]
#![allow(clippy::needless_range_loop)]

pub mod alloc;

use wbc_compiler::robots::Robot;
use wbc_runtime::controller::{Position, Target};
use wbc_runtime::model::{Model, Root};
use wbc_runtime::program::*;
use wbc_runtime::spatial::V3;

/// Which force model the feet use.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Feet {
    /// 6D wrench cone.
    Wrench,
    /// One force per sole corner.
    FourForces,
}

/// TALOS or G1 standing on both feet: CoM, torso orientation, posture in one level, or CoM
/// alone above (torso + posture) when `strict`.
pub fn standing_program(
    robot: Robot,
    feet: Feet,
    cone: Cone,
    backend: Backend,
    strict: bool,
) -> Program {
    let model = wbc_compiler::urdf::load_model(robot.urdf(), Root::FreeFlyer)
        .expect("run scripts/setup.sh");
    let nj = model.nj();
    let [lf, rf, ..] = robot.end_effectors();
    let (half, corners) = match robot {
        Robot::Talos => (
            [0.1, 0.065],
            vec![[0.1, 0.065], [-0.1, 0.065], [-0.1, -0.065], [0.1, -0.065]],
        ),
        Robot::G1 => (
            [0.085, 0.0275],
            vec![[0.12, 0.03], [-0.05, 0.025], [-0.05, -0.025], [0.12, -0.03]],
        ),
    };
    let z = robot.sole_offset();
    let contact = |name: &str, frame: &str| ContactProgram {
        name: name.into(),
        frame: model.frame_index(frame).unwrap(),
        other_frame: None,
        normal: None,
        model: match feet {
            Feet::Wrench => ContactModel::WrenchCone { half_size: half },
            Feet::FourForces => ContactModel::FourForces {
                corners: corners.iter().map(|c| V3::new(c[0], c[1], z)).collect(),
            },
        },
        mu: 0.3,
        cone,
        fmin: 5.0,
        fmax: 1000.0,
        active: true,
    };
    let torso = match robot {
        Robot::Talos => "torso_2_link",
        Robot::G1 => "torso_link",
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
    let tasks = vec![
        task("com", TaskKind::Com, 3, 1.0, 10.0),
        task(
            "torso",
            TaskKind::Orientation {
                frame: model.frame_index(torso).unwrap(),
            },
            3,
            1.0,
            50.0,
        ),
        task(
            "posture",
            TaskKind::Posture {
                joints: (0..nj).collect(),
            },
            nj,
            1e-3,
            5.0,
        ),
    ];
    let levels = if strict {
        vec![
            LevelProgram {
                tasks: vec![(0, 1.0)],
            },
            LevelProgram {
                tasks: vec![(1, 1.0), (2, 1.0)],
            },
        ]
    } else {
        vec![LevelProgram {
            tasks: vec![(0, 1.0), (1, 1.0), (2, 1.0)],
        }]
    };
    let limits = limits(&model);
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
        contacts: vec![contact("left_foot", lf), contact("right_foot", rf)],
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

/// Limits from the URDF, with default regularisation.
pub fn limits(model: &Model) -> LimitsProgram {
    wbc_sim::programs::urdf_limits(model)
}

/// TALOS's half-sitting with the legs in the deep squat of `examples/talos_squat_pads.toml`
/// (hip pitch −1.12, knee 2.3, ankle pitch −1.18 rad).
pub fn talos_squat(model: &Model) -> Vec<f64> {
    let mut q = Robot::Talos.standing(model);
    for (j, x) in [("3", -1.12), ("4", 2.3), ("5", -1.18)] {
        for side in ["left", "right"] {
            let k = model.joint_index(&format!("leg_{side}_{j}_joint")).unwrap();
            q[model.joint_q_index(k)] = x;
        }
    }
    q
}

/// Sets a sideways CoM sway `y = amp · sin(π t)` (0.5 Hz) around `c0`, with its velocity and
/// acceleration as feedforward.
pub fn sway_com(
    c: &mut wbc_runtime::controller::Controller,
    com: wbc_runtime::controller::TaskHandle,
    c0: [f64; 3],
    amp: f64,
    t: f64,
) {
    let w = std::f64::consts::PI;
    let (s, co) = (w * t).sin_cos();
    c.set_reference(
        com,
        Target::Position(Position([c0[0], c0[1] + amp * s, c0[2]])),
        &[0.0, amp * w * co, 0.0],
        &[0.0, -amp * w * w * s, 0.0],
    )
    .unwrap();
}

/// The controller's own model as the plant: `v += v̇ dt` (unless the command is the safe one),
/// `q ← q ⊕ v dt`; `qn` is scratch.
pub fn euler_plant(
    model: &Model,
    cmd: &wbc_runtime::controller::Command,
    dt: f64,
    q: &mut [f64],
    v: &mut [f64],
    qn: &mut [f64],
) {
    if !cmd.is_safe() {
        for (vi, ai) in v.iter_mut().zip(cmd.vdot()) {
            *vi += ai * dt;
        }
    }
    wbc_runtime::configuration::integrate(model, q, v, dt, qn);
    q.copy_from_slice(qn);
}
