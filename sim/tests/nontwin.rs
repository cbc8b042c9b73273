//! Plants that are not the controller's model (`[plant]`): the non-twin MJCF files of
//! `examples/plants/` load, match the program by name (the backpack hinge left passive) and run
//! the short stand-sway with PD servos on both robots; the MJCF error cases are errors, not
//! panics; a payload adds its mass where it should.

use std::path::{Path, PathBuf};

use wbc_runtime::program::Program;
use wbc_sim::mjcf::{build_mjcf_scene, MjcfError};
use wbc_sim::mujoco_rs::prelude::*;
use wbc_sim::run::{prepare_plant, run, RunError};
use wbc_sim::scenario::Scenario;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn scenario(name: &str) -> (Scenario, Program) {
    let s = Scenario::load(
        root()
            .join("scenarios/nontwin")
            .join(format!("{name}.toml")),
    )
    .unwrap_or_else(|e| panic!("{name}: {e}"));
    let p = s.build_program().unwrap();
    (s, p)
}

/// A copy of `robot`'s non-twin MJCF with `edit` applied, in a fresh temporary folder.
fn edited(robot: &str, tag: &str, edit: impl Fn(&str) -> String) -> PathBuf {
    let text = std::fs::read_to_string(root().join(format!("examples/plants/{robot}_nontwin.xml")))
        .unwrap();
    let dir = std::env::temp_dir().join(format!("wbc-nontwin-{}-{tag}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{robot}.xml"));
    std::fs::write(&path, edit(&text)).unwrap();
    path
}

fn load(path: &Path, s: &Scenario, p: &Program) -> Result<wbc_sim::scene::Scene, MjcfError> {
    build_mjcf_scene(path, p, &s.sim)
}

#[test]
fn both_plants_match_by_name_and_run_the_short_stand_sway() {
    for (robot, torso) in [("talos", "torso_2_link"), ("g1", "torso_link")] {
        let (s, p) = scenario(&format!("{robot}_stand_sway"));
        let scene = load(&s.plant_model().unwrap(), &s, &p).unwrap();
        assert_eq!(scene.passive_joints, vec!["backpack_hinge".to_string()]);
        let mj = &scene.model;
        // Every joint of the program is matched to the MuJoCo joint of its name.
        for k in 0..p.model.nj() {
            assert!(mj
                .name_to_id(MjtObjBase::mjOBJ_JOINT, &p.model.joint(k).name)
                .is_some());
        }
        // The free joint is `root`, on the program's root body.
        let root_name = mj.id_to_name(MjtObjBase::mjOBJ_BODY, scene.root_body);
        assert_eq!(root_name, Some(p.model.bodies[0].name.as_str()));
        // The feet are the URDF links carrying the contact frames; the backpack is not foot.
        let backpack = mj.name_to_id(MjtObjBase::mjOBJ_BODY, "backpack").unwrap();
        assert_eq!(
            mj.id_to_name(
                MjtObjBase::mjOBJ_BODY,
                mj.body_parentid()[backpack] as usize
            ),
            Some(torso)
        );
        for (f, c) in scene.feet.iter().zip(&p.contacts) {
            let link = &p.model.bodies[p.model.frames[c.frame].body].name;
            assert_eq!(
                mj.id_to_name(MjtObjBase::mjOBJ_BODY, f.body),
                Some(link.as_str())
            );
            assert!(!f.members.contains(&backpack));
        }
        // The file's inertias: the program's (fixed links merged), times the documented
        // factors, plus the backpack.
        let d = match robot {
            "talos" => wbc_sim::nontwin::Differences::talos(),
            _ => wbc_sim::nontwin::Differences::g1(),
        };
        for b in &p.model.bodies {
            let id = mj.name_to_id(MjtObjBase::mjOBJ_BODY, &b.name).unwrap();
            let factor = d
                .heavier
                .iter()
                .find(|(n, _)| *n == b.name)
                .map_or(1.0, |x| x.1);
            assert!(
                (mj.body_mass()[id] - b.inertia.mass * factor).abs() < 1e-5,
                "{robot} {}",
                b.name
            );
        }

        let rec = run(&s.shortened(), &p).unwrap_or_else(|e| panic!("{robot}: {e}"));
        let m = wbc_sim::metrics::compute(&rec);
        println!(
            "{robot}: simulated {:.2} s, CoM RMS {:.2} mm, min CoP margin {:.2} mm, fell {:?}",
            m.simulated,
            m.com_rms * 1e3,
            m.min_cop_margin * 1e3,
            m.fall
        );
        assert!(m.simulated > 0.5, "{robot}: the run must get going");
    }
}

#[test]
fn mjcf_errors_name_the_file_and_what_is_wrong() {
    let (s, p) = scenario("talos_stand_sway");
    let msg = |r: Result<wbc_sim::scene::Scene, MjcfError>| match r {
        Ok(_) => panic!("expected an error"),
        Err(e) => e,
    };

    let e = msg(load(Path::new("/nonexistent/robot.xml"), &s, &p));
    assert!(matches!(e, MjcfError::Read { .. }), "{e}");
    assert!(e.to_string().contains("/nonexistent/robot.xml"));

    let path = edited("talos", "parse", |t| t.replace("</worldbody>", ""));
    let e = msg(load(&path, &s, &p));
    assert!(matches!(e, MjcfError::Parse { .. }), "{e}");
    assert!(e.to_string().contains("talos.xml"), "{e}");

    let path = edited("talos", "joint", |t| {
        t.replace("\"leg_left_4_joint\"", "\"leg_left_4_jnt\"")
    });
    let e = msg(load(&path, &s, &p));
    match &e {
        MjcfError::MissingJoints { joints, .. } => assert_eq!(
            joints,
            &vec![(
                "leg_left_4_joint".to_string(),
                Some("leg_left_4_jnt".to_string())
            )]
        ),
        other => panic!("{other}"),
    }
    assert!(
        e.to_string().contains("did you mean `leg_left_4_jnt`"),
        "{e}"
    );

    let path = edited("talos", "free", |t| {
        t.replace("<freejoint name=\"root\"/>", "")
    });
    let e = msg(load(&path, &s, &p));
    assert!(matches!(e, MjcfError::FreeJoint { count: 0, .. }), "{e}");

    let path = edited("talos", "motor", |t| {
        t.lines()
            .filter(|l| !l.contains("<motor name=\"arm_left_3_joint\""))
            .collect::<Vec<_>>()
            .join("\n")
    });
    let e = msg(load(&path, &s, &p));
    match &e {
        MjcfError::NoActuator { joints, .. } => {
            assert_eq!(joints, &vec!["arm_left_3_joint".to_string()])
        }
        other => panic!("{other}"),
    }

    let path = edited("talos", "floor", |t| {
        t.replace(
            "type=\"plane\" size=\"0 0 0.05\"",
            "type=\"box\" size=\"5 5 0.05\" pos=\"0 0 -0.05\"",
        )
    });
    let e = msg(load(&path, &s, &p));
    assert!(matches!(e, MjcfError::NoFloor { .. }), "{e}");

    // Through the run: the same error, as a RunError (no panic).
    let mut bad = s.clone();
    bad.plant.model = Some(PathBuf::from("missing.xml"));
    match run(&bad.shortened(), &p) {
        Err(RunError::Mjcf(MjcfError::Read { path, .. })) => {
            assert!(path.ends_with("missing.xml"))
        }
        Err(e) => panic!("{e}"),
        Ok(_) => panic!("a missing file must be an error"),
    }
}

#[test]
fn payload_adds_its_mass_and_moves_the_com() {
    let (s, p) = scenario("talos_payload");
    let mut scene = wbc_sim::scene::build_scene(&s.robot().unwrap().urdf(), &p, &s.sim).unwrap();
    let torso = scene
        .model
        .name_to_id(MjtObjBase::mjOBJ_BODY, "torso_2_link")
        .unwrap();
    let (m0, c0) = (
        scene.model.body_mass()[torso],
        scene.model.body_ipos()[torso],
    );
    let total0 = scene.model.body_subtreemass()[scene.root_body];
    let notes = prepare_plant(&mut scene, &p, &s.plant).unwrap();
    assert_eq!(notes.len(), 1, "{notes:?}");
    let mj = &scene.model;
    assert!((mj.body_mass()[torso] - (m0 + 5.0)).abs() < 1e-9);
    // Mass-weighted CoM with the payload at (−0.1, 0, 0.1) in the torso frame.
    for (k, off) in [-0.1, 0.0, 0.1].into_iter().enumerate() {
        let expected = (m0 * c0[k] + 5.0 * off) / (m0 + 5.0);
        assert!((mj.body_ipos()[torso][k] - expected).abs() < 1e-9);
    }
    // mj_setConst ran: the subtree masses follow.
    assert!((mj.body_subtreemass()[scene.root_body] - (total0 + 5.0)).abs() < 1e-9);

    // An unknown link is an error with a did-you-mean.
    let mut bad = s.plant.clone();
    bad.error.payload[0].link = "torso_2_lnk".into();
    let e = prepare_plant(&mut scene, &p, &bad).unwrap_err();
    assert!(e.to_string().contains("did you mean `torso_2_link`"), "{e}");
}

#[test]
fn mass_scale_and_joint_errors_reach_the_model() {
    let (s, p) = scenario("talos_heavier");
    let mut scene = wbc_sim::scene::build_scene(&s.robot().unwrap().urdf(), &p, &s.sim).unwrap();
    let total0 = scene.model.body_subtreemass()[scene.root_body];
    let knee = scene
        .model
        .name_to_id(MjtObjBase::mjOBJ_JOINT, "leg_left_4_joint")
        .unwrap();
    let dof = scene.model.jnt_dofadr()[knee] as usize;
    let mut plant = s.plant.clone();
    plant.error.armature = Some(wbc_sim::model_error::Draw::Value(0.05));
    plant.error.joint.insert(
        "leg_left_4_joint".into(),
        wbc_sim::model_error::JointError {
            frictionloss: Some(wbc_sim::model_error::Draw::Range([0.5, 1.0])),
            ..Default::default()
        },
    );
    prepare_plant(&mut scene, &p, &plant).unwrap();
    let mj = &scene.model;
    assert!((mj.body_subtreemass()[scene.root_body] - 1.1 * total0).abs() < 1e-9);
    assert!((mj.dof_armature()[dof] - 0.05).abs() < 1e-12);
    assert!((0.5..=1.0).contains(&mj.dof_frictionloss()[dof]));
}

/// The writer's check: its files with no difference (`write-plant talos-twin`), driven by ideal
/// torque, track like the URDF scene.
#[test]
fn the_twin_file_behaves_like_the_urdf_scene() {
    for (robot, d) in [
        ("talos", wbc_sim::nontwin::Differences::talos().twin()),
        ("g1", wbc_sim::nontwin::Differences::g1().twin()),
    ] {
        let (s, p) = scenario(&format!("{robot}_stand_sway"));
        let text = wbc_sim::nontwin::write_plant(&p, &d, "test");
        let path = edited(robot, "twin", |_| text.clone());
        let mut twin_file = s.shortened();
        twin_file.plant.model = Some(path);
        twin_file.plant.actuator = Default::default();
        let mut urdf = s.shortened();
        urdf.plant = Default::default();
        let a = wbc_sim::metrics::compute(&run(&twin_file, &p).unwrap());
        let b = wbc_sim::metrics::compute(&run(&urdf, &p).unwrap());
        println!(
            "{robot}: CoM RMS twin file {:.3} mm, URDF scene {:.3} mm",
            a.com_rms * 1e3,
            b.com_rms * 1e3
        );
        assert!(!a.fell && !b.fell);
        assert_eq!(a.failures, 0);
        assert!((a.com_rms - b.com_rms).abs() < 1e-4, "{robot}");
    }
}

/// Every file of `scenarios/nontwin/` parses, names a program that builds, and fits it.
#[test]
fn every_nontwin_scenario_loads() {
    let dir = root().join("scenarios/nontwin");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let s = Scenario::load(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            let p = s.build_program().unwrap();
            s.check(&p).unwrap();
            if let Some(m) = s.plant_model() {
                assert!(m.exists(), "{}", m.display());
            }
            n += 1;
        }
    }
    assert_eq!(
        n, 16,
        "TALOS and G1: stand-sway (PD servo, torque lag), push, walk, heavier, payload, ideal joints (standing, walking)"
    );
}
