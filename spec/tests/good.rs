//! Realistic specs that must load without any diagnostic.

use std::path::Path;
use wbc_spec::*;

fn load_good(name: &str) -> Spec {
    let path = Path::new("tests/good").join(name);
    let mut sources = SourceMap::new();
    match load(&path, &mut sources) {
        Ok((spec, warnings)) => {
            assert!(
                warnings.is_empty(),
                "{name}: unexpected warnings:\n{}",
                warnings.render(&sources)
            );
            spec
        }
        Err(d) => panic!("{name} failed:\n{}", d.render(&sources)),
    }
}

#[test]
fn every_good_spec_loads_cleanly() {
    let mut n = 0;
    for e in std::fs::read_dir("tests/good").unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "toml") {
            load_good(p.file_name().unwrap().to_str().unwrap());
            n += 1;
        }
    }
    assert!(n >= 4, "expected the good corpus, found {n} specs");
}

#[test]
fn talos_double_support() {
    let s = load_good("talos_double_support.toml");
    assert_eq!(s.contacts.len(), 2);
    let lf = s.contact("left_foot").unwrap();
    assert_eq!(lf.frame.value, "left_sole_link");
    assert_eq!(lf.model.value, ContactModel::WrenchCone);
    assert_eq!(lf.mu.value, 0.3);
    assert!(matches!(&lf.sole, Some(Sole::HalfSize(h)) if h.value == [0.1, 0.065]));
    assert_eq!(lf.sole.as_ref().unwrap().corners()[0], [0.1, 0.065, 0.0]);
    assert_eq!(lf.fmax.as_ref().unwrap().value, 1000.0);
    // Levels: com + 0.5*torso / posture
    assert_eq!(s.levels.len(), 2);
    let (com, torso, posture) = (
        s.task_index("com").unwrap(),
        s.task_index("torso").unwrap(),
        s.task_index("posture").unwrap(),
    );
    assert_eq!(s.levels[0].tasks, vec![(com, 1.0), (torso, 0.5)]);
    assert_eq!(s.levels[1].tasks, vec![(posture, 1.0)]);
    // Default critically damped kd.
    let c = s.task("com").unwrap();
    assert!((c.kd.value.get(0) - 2.0 * 10f64.sqrt()).abs() < 1e-12);
    assert_eq!(
        s.task("posture").unwrap().kd.value,
        AxisValues::Uniform(4.0)
    );
    let t = s.task("torso").unwrap();
    assert_eq!(t.frame.as_ref().unwrap().value, "torso_2_link");
    assert_eq!(t.mask.as_ref().unwrap().value, vec![true, true, true]);
    assert_eq!(t.weight.value, AxisValues::PerAxis(vec![1.0, 1.0, 0.1]));
    // The URDF path is resolved relative to the spec file.
    assert!(s.robot.urdf_path.starts_with("tests/good"));
    assert!(s.robot.urdf_path.ends_with("talos_reduced.urdf"));
    let cj = s.robot.controlled_joints.as_ref().unwrap();
    assert!(cj.iter().any(|g| g.matches("leg_left_4_joint")));
    match &s
        .task("posture")
        .unwrap()
        .reference
        .posture
        .as_ref()
        .unwrap()
        .value
    {
        Posture::Joints(j) => {
            assert_eq!(j.len(), 8);
            assert!(j[1].0.matches("leg_right_4_joint"));
            assert_eq!(j[1].1.value, 0.859395);
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(s.limits.torque.len(), 1);
    assert_eq!(s.limits.torque[0].lower, -5.0);
    assert!(s.thermal.is_none());
}

#[test]
fn four_forces_with_priorities() {
    let s = load_good("talos_four_forces.toml");
    assert!(s
        .contacts
        .iter()
        .all(|c| c.model.value == ContactModel::FourForces));
    assert_eq!(s.controller.dt.value, 0.002);
    assert_eq!(s.controller.formulation.value, Formulation::InverseDynamics);
    assert_eq!(s.controller.solver.backend.value, Backend::Auto);
    assert_eq!(s.levels.len(), 3);
    assert_eq!(s.levels[0].tasks, vec![(0, 1.0), (1, 1.0)]);
    assert_eq!(s.levels[1].tasks, vec![(2, 1.0)]);
    assert_eq!(s.levels[2].tasks, vec![(3, 1.0)]);
    assert_eq!(s.contacts[1].fmin.value, 0.0);
    let kd = &s.tasks[0].kd.value;
    assert!((kd.get(2) - 2.0 * 20f64.sqrt()).abs() < 1e-12);
    assert_eq!(
        s.task("posture")
            .unwrap()
            .reference
            .posture
            .as_ref()
            .unwrap()
            .value,
        Posture::Initial
    );
}

#[test]
fn thermal_and_self_contact() {
    let s = load_good("talos_thermal.toml");
    let th = s.thermal.as_ref().unwrap();
    assert_eq!(th.motors.len(), 2);
    assert_eq!(th.motors[0].t_air.value, 25.0); // from [thermal]
    assert_eq!(th.motors[1].t_air.value, 30.0); // own value
    let knee = th.motor_for("leg_left_4_joint").unwrap();
    let expect: f64 = 4.08 * ((155.0f64 - 25.0) / (0.386 * (1.02 + 3.62))).sqrt();
    assert!((knee.tau_mct() - expect).abs() < 1e-9);
    assert!(th.motor_for("arm_left_1_joint").is_none());
    let m = th.margin.as_ref().unwrap();
    assert_eq!(m.scale(30.0), 1.0);
    assert_eq!(m.scale(0.0), 10.0);
    assert!((m.scale(10.0) - 5.5).abs() < 1e-12);
    assert_eq!(s.levels.len(), 1);
    assert_eq!(
        s.levels[0].loads,
        vec![(LoadTerm::Minimax, 1.0), (LoadTerm::Weighted, 0.01)]
    );
    assert_eq!(s.levels[0].tasks.len(), 3);
    let sc = s.contact("right_thigh_on_calf").unwrap();
    assert_eq!(sc.frame.value, "leg_right_3_link");
    assert_eq!(sc.between.as_ref().unwrap()[1].value, "leg_right_4_link");
    assert!(!sc.active.value);
    assert_eq!(s.controller.solver.backend.value, Backend::Clarabel);
    assert_eq!(
        s.task("com").unwrap().mask.as_ref().unwrap().value,
        vec![true, true, false]
    );
    assert_eq!(
        s.task("torso").unwrap().mask.as_ref().unwrap().value,
        vec![false, false, false, true, true, true]
    );
}

#[test]
fn g1_corners_and_per_axis() {
    let s = load_good("g1_single_support.toml");
    let c = &s.contacts[0];
    assert_eq!(c.cone.value, Cone::Exact);
    assert_eq!(c.sole.as_ref().unwrap().corners().len(), 4);
    assert_eq!(s.levels.len(), 3);
    assert_eq!(s.levels[1].tasks.len(), 3);
    let rf = s.task("right_foot").unwrap();
    assert_eq!(rf.kp.value.expand(6)[3], 50.0);
    assert!(rf.reference.orientation.is_some());
    assert_eq!(s.limits.torque[0].joints.as_str(), "*_knee_joint");
    assert_eq!(
        (s.limits.torque[0].lower, s.limits.torque[0].upper),
        (-90.0, 90.0)
    );
    assert_eq!(s.controller.solver.max_iterations.value, 50);
}

#[test]
fn spans_point_at_values() {
    let mut sources = SourceMap::new();
    let (s, _) = load("tests/good/talos_double_support.toml", &mut sources).unwrap();
    let lf = s.contact("left_foot").unwrap();
    assert_eq!(sources.snippet(lf.frame.span), "\"left_sole_link\"");
    assert_eq!(sources.snippet(lf.mu.span), "0.3");
    let file = sources.get(s.file).unwrap();
    let (line, col) = file.line_col(lf.mu.span.start);
    assert_eq!(file.line_text(line - 1), "mu = 0.3");
    assert_eq!(col, 6);
    let g = &s.task("posture").unwrap().joints.as_ref().unwrap()[0];
    assert_eq!(sources.snippet(g.span()), "\"*\"");
}

#[test]
fn rpy_to_quaternion() {
    let q = Orientation::Rpy([0.0, 0.0, std::f64::consts::FRAC_PI_2]).to_quaternion_wxyz();
    let h = std::f64::consts::FRAC_1_SQRT_2;
    assert!((q[0] - h).abs() < 1e-12 && (q[3] - h).abs() < 1e-12);
    assert!(q[1].abs() < 1e-12 && q[2].abs() < 1e-12);
}

#[test]
fn io_error_is_e000() {
    let mut sources = SourceMap::new();
    let err = load("tests/good/does_not_exist.toml", &mut sources).unwrap_err();
    assert!(err.has_code(codes::IO));
    assert!(err
        .render(&sources)
        .starts_with("error[E000]: cannot read spec file"));
}

#[test]
fn json_rendering_has_the_same_fields() {
    let mut sources = SourceMap::new();
    let src = "[robot]\nurdf = \"r.urdf\"\n[[contact]]\nname = \"l\"\nframe = \"f\"\nmu = -1\nhalf_size = [0.1, 0.1]\n";
    let err = parse_str(src, "x.toml", &mut sources).unwrap_err();
    let json = err.to_json(&sources);
    let d = json
        .as_array()
        .unwrap()
        .iter()
        .find(|d| d["severity"] == "error")
        .unwrap();
    assert_eq!(d["severity"], "error");
    assert_eq!(d["code"], codes::NOT_POSITIVE);
    assert_eq!(d["file"], "x.toml");
    assert_eq!(d["line"], 6);
    assert_eq!(d["column"], 6);
    assert_eq!(d["end_column"], 8);
    assert!(d["hint"].as_str().unwrap().contains("mu"));
    let text: serde_json::Value = serde_json::from_str(&err.render_json(&sources)).unwrap();
    assert_eq!(text, json);
}

#[test]
fn compiler_api() {
    // The compiler builds its own diagnostics against spec spans and renders them together.
    let mut sources = SourceMap::new();
    let (s, _) = load("tests/good/talos_double_support.toml", &mut sources).unwrap();
    let frame = &s.contact("left_foot").unwrap().frame;
    let links = ["left_sole_link_x", "right_sole_link", "base_link"];
    let mut diags = Diagnostics::new();
    let hint = did_you_mean("left_sole_lnk", &links).map(|b| format!("did you mean `{b}`?"));
    diags.push(
        Diagnostic::error("E101", frame.span, "frame not in URDF")
            .with_hint_opt(hint)
            .with_label("unknown frame"),
    );
    let out = diags.render(&sources);
    assert!(out.starts_with("tests/good/talos_double_support.toml:"));
    assert!(out.contains("^^^^^^^^^^^^^^^^ unknown frame"));
    assert!(out.contains("hint: did you mean `left_sole_link_x`?"));
}
