//! The embedding API without traps: typed references with one quaternion order (`[x y z w]`),
//! setters that return errors, handles and commands bound to their controller, `step` never
//! panicking on bad input, and a controller loaded from a `program.json`.

use wbc_compiler::compile::compile_file;
use wbc_compiler::robots::Robot;
use wbc_runtime::controller::{
    Controller, Orientation, Pose, Position, SetError, StepError, Target,
};
use wbc_runtime::dynamics::{frame_placement, relative_placement};
use wbc_runtime::program::Program;
use wbc_spec::SourceMap;

fn program(file: &str) -> Program {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(file);
    let mut sources = SourceMap::new();
    compile_file(path, &mut sources)
        .unwrap_or_else(|d| panic!("{}", d.render(&sources)))
        .0
}

#[test]
fn references_are_typed_and_quaternions_are_xyzw() {
    let p = program("talos_bimanual_hold.toml");
    let mut c = Controller::new(&p).unwrap();
    let q = Robot::Talos.standing(&p.model);
    let v = vec![0.0; p.model.nv()];
    let mut cmd = c.command();
    c.step(&q, &v, &mut cmd).unwrap();
    // The spec's `rpy = [0, 0, 0]` torso reference is the identity, stored `[0 0 0 1]`.
    let torso = c.task("torso").unwrap();
    assert_eq!(
        c.reference(torso).orientation(),
        Some(Orientation::IDENTITY)
    );
    // `rpy` of the spec, quaternion of the program and `Orientation::from_rpy` agree.
    let hold = c.task("hold").unwrap();
    let pose = c
        .reference(hold)
        .pose()
        .expect("a relative pose task takes a pose");
    let want = Orientation::from_rpy(0.5136, 0.0844, 2.8228).xyzw();
    for (a, b) in pose.orientation.xyzw().iter().zip(want) {
        assert!((a - b).abs() < 1e-12, "{a} vs {b}");
    }
    assert_eq!(pose.position, Position([-0.1424, -0.8271, 0.2232]));
    // The captured relative pose is the pose of `frame` in `relative_to`, `[x y z w]` order.
    let d = c.data();
    let f = |n: &str| p.model.frames.iter().position(|f| f.name == n).unwrap();
    let x = relative_placement(
        &p.model,
        d,
        f("gripper_right_base_link"),
        f("gripper_left_base_link"),
    );
    let uq = x.quaternion();
    let o = Orientation::from_matrix(&x.rot).xyzw();
    let sign = if o[3] * uq.w < 0.0 { -1.0 } else { 1.0 };
    for (a, b) in o.iter().zip([uq.i, uq.j, uq.k, uq.w]) {
        assert!((a - sign * b).abs() < 1e-12);
    }
    assert!(frame_placement(&p.model, d, f("torso_2_link")).trans.norm() > 0.0);
    // Kind, length and value errors change nothing.
    let com = c.task("com").unwrap();
    let before = c.reference(com).position().unwrap();
    assert_eq!(
        c.set_reference(
            com,
            Target::Orientation(Orientation::IDENTITY),
            &[0.0; 3],
            &[0.0; 3]
        ),
        Err(SetError::WrongKind)
    );
    assert_eq!(
        c.set_reference(
            com,
            Target::Position(Position([0.0; 3])),
            &[0.0; 2],
            &[0.0; 3]
        ),
        Err(SetError::Length {
            expected: 3,
            got: 2
        })
    );
    assert_eq!(
        c.set_reference(
            com,
            Target::Position(Position([f64::NAN, 0.0, 0.0])),
            &[0.0; 3],
            &[0.0; 3]
        ),
        Err(SetError::NonFinite)
    );
    assert_eq!(c.reference(com).position().unwrap(), before);
    let posture = c.task("posture").unwrap();
    assert!(matches!(
        c.set_reference(posture, Target::Joints(&[0.0; 3]), &[0.0; 32], &[0.0; 32]),
        Err(SetError::Length { .. })
    ));
    let pose = Pose {
        position: Position([0.0, -0.5, 0.0]),
        orientation: Orientation::from_xyzw([0.0, 0.0, 0.0, 2.0]).unwrap(),
    };
    assert_eq!(pose.orientation, Orientation::IDENTITY);
    assert!(c
        .set_reference(hold, Target::Pose(pose), &[0.0; 6], &[0.0; 6])
        .is_ok());
    assert!(Orientation::from_xyzw([0.0; 4]).is_none());
}

#[test]
fn handles_commands_and_bad_input_are_errors_not_panics() {
    let p = program("talos_balance.toml");
    let (mut a, b) = (Controller::new(&p).unwrap(), Controller::new(&p).unwrap());
    let q = Robot::Talos.standing(&p.model);
    let v = vec![0.0; p.model.nv()];
    let (mut ca, mut cb) = (a.command(), b.command());
    a.step(&q, &v, &mut ca).unwrap();
    // A command of another controller: refused, zero torque written, nothing else changed.
    assert_eq!(a.step(&q, &v, &mut cb), Err(StepError::ForeignCommand));
    assert!(cb.is_safe() && cb.tau().iter().all(|t| *t == 0.0));
    assert_eq!(cb.tau().len(), p.model.nj());
    // Wrong-length state: an error with the zero command.
    assert!(matches!(
        a.step(&q[1..], &v, &mut ca),
        Err(StepError::StateSize { .. })
    ));
    assert!(ca.is_safe() && ca.tau().iter().all(|t| *t == 0.0));
    assert!(matches!(
        a.step(&q, &v[..3], &mut ca),
        Err(StepError::StateSize { .. })
    ));
    // Handles of another controller are refused by every setter.
    let (ta, tb) = (a.task("com").unwrap(), b.task("com").unwrap());
    assert_ne!(ta, tb);
    let target = Target::Position(Position([0.0, 0.0, 0.9]));
    assert_eq!(
        a.set_reference(tb, target, &[0.0; 3], &[0.0; 3]),
        Err(SetError::ForeignHandle)
    );
    let cbh = b.contact("right_foot").unwrap();
    assert_eq!(
        a.set_contact_active(cbh, false),
        Err(SetError::ForeignHandle)
    );
    assert_eq!(
        a.set_contact_force_bounds(cbh, 0.0, 10.0),
        Err(SetError::ForeignHandle)
    );
    let knee_b = b.joint("leg_left_4_joint").unwrap();
    assert_eq!(
        a.set_torque_limits(knee_b, -1.0, 1.0),
        Err(SetError::ForeignHandle)
    );
    // Joint handles by name; bad bounds are refused.
    let knee = a.joint("leg_left_4_joint").expect("a TALOS joint");
    assert_eq!(
        knee.index(),
        p.model.joint_index("leg_left_4_joint").unwrap()
    );
    assert!(a.joint("no_such_joint").is_none());
    assert_eq!(a.set_torque_limits(knee, 1.0, -1.0), Err(SetError::Bounds));
    assert_eq!(
        a.set_torque_limits(knee, f64::NAN, 1.0),
        Err(SetError::Bounds)
    );
    assert!(a.set_torque_limits(knee, -300.0, 300.0).is_ok());
    let right = a.contact("right_foot").unwrap();
    assert_eq!(
        a.set_contact_force_bounds(right, 10.0, 5.0),
        Err(SetError::Bounds)
    );
    assert!(a
        .set_contact_force_bounds(right, 5.0, f64::INFINITY)
        .is_ok());
    a.step(&q, &v, &mut ca).unwrap();
    assert!(!ca.is_safe());
}

#[test]
fn a_controller_loads_a_program_file() {
    let p = program("talos_balance.toml");
    let path = std::env::temp_dir().join(format!("wbc-api-{}.program.json", std::process::id()));
    std::fs::write(&path, wbc_runtime::json::to_string(&p).unwrap()).unwrap();
    let mut c = Controller::from_file(&path).expect("a program file");
    let _ = std::fs::remove_file(&path);
    assert_eq!(c.program(), &p);
    let q = Robot::Talos.standing(&p.model);
    let v = vec![0.0; p.model.nv()];
    let mut cmd = c.command();
    c.step(&q, &v, &mut cmd).unwrap();
    assert!(Controller::from_file("/no/such/program.json").is_err());
}

/// A program without any priority level (the compiler refuses it as E114; a hand-edited
/// `program.json` could still carry one) is refused by `Controller::new`, not left to `step`.
#[test]
fn a_program_without_levels_is_refused() {
    let mut p = program("talos_balance.toml");
    p.levels.clear();
    let e = Controller::new(&p).err().expect("refused");
    assert!(e.to_string().contains("priority level"), "{e}");
}

/// The controller executes the compiler's variable layout: a program whose layout disagrees
/// with its contacts (a hand-edited `program.json`) is refused with the block named.
#[test]
fn a_program_whose_layout_disagrees_is_refused() {
    let mut p = program("talos_balance.toml");
    p.layout.variables.swap(1, 2);
    let e = Controller::new(&p).err().expect("refused");
    assert!(e.to_string().contains("w:right_foot"), "{e}");
    let mut p = program("talos_balance.toml");
    p.layout.n += 1;
    let e = Controller::new(&p).err().expect("refused");
    assert!(e.to_string().contains("layout"), "{e}");
}
