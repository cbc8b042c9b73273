//! Every example spec under `examples/` compiles without error, its program round-trips through
//! JSON and instantiates a runtime controller, and the layout facts of TALOS and G1 hold.

#![allow(clippy::single_range_in_vec_init)] // block columns are written as run lists

use std::fs;
use std::ops::Range;
use std::path::PathBuf;
use wbc_compiler::{compile_file, explain::explain, layout};
use wbc_program::json;
use wbc_program::program::{Program, RowBlock, RowKind};
use wbc_spec::SourceMap;

fn examples() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = fs::read_dir("../examples")
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    v.sort();
    v
}

fn compile(name: &str) -> Program {
    let mut sources = SourceMap::new();
    match compile_file(format!("../examples/{name}.toml"), &mut sources) {
        Ok((p, _)) => p,
        Err(d) => panic!("{}", d.render(&sources)),
    }
}

fn block<'a>(p: &'a Program, name: &str) -> &'a RowBlock {
    p.layout
        .constraints
        .iter()
        .chain(p.layout.levels.iter().flatten())
        .find(|b| b.name == name)
        .unwrap_or_else(|| panic!("no block {name}"))
}

#[test]
fn every_example_compiles_and_round_trips() {
    let all = examples();
    assert!(all.len() >= 10, "{} examples", all.len());
    for path in all {
        let mut sources = SourceMap::new();
        let (p, warnings) = match compile_file(&path, &mut sources) {
            Ok(x) => x,
            Err(d) => panic!("{}: {}", path.display(), d.render(&sources)),
        };
        assert!(!warnings.has_errors());
        assert!(
            warnings.is_empty(),
            "{}: {}",
            path.display(),
            warnings.render(&sources)
        );
        let json = json::to_string(&p).unwrap();
        assert_eq!(json::from_str(&json).unwrap(), p, "{}", path.display());
        // Layout invariants: variables tile 0..n, blocks stay inside, nnz ≤ rows × cols.
        let l = &p.layout;
        let mut next = 0;
        for v in &l.variables {
            assert_eq!(v.cols.start, next);
            next = v.cols.end;
        }
        assert_eq!(next, l.n);
        for b in l.constraints.iter().chain(l.levels.iter().flatten()) {
            let cols: usize = b.cols.iter().map(Range::len).sum();
            assert!(b.cols.iter().all(|r| r.end <= l.n), "{}", b.name);
            assert!(
                b.nnz <= b.rows * cols && (b.rows == 0 || b.nnz >= cols),
                "{}",
                b.name
            );
        }
        assert_eq!(l.levels.len(), p.levels.len());
        assert!(!explain(&p, "x").is_empty());
        // The program contract: what the compiler accepts, the runtime instantiates.
        if let Err(e) = wbc_runtime::controller::Controller::new(&p) {
            panic!("{}: Controller::new refuses it: {e}", path.display());
        }
    }
}

#[test]
fn talos_balance_layout() {
    let p = compile("talos_balance");
    let l = &p.layout;
    assert_eq!(p.model.nv(), 38);
    assert_eq!(l.n, 38 + 12);
    let names: Vec<&str> = l.variables.iter().map(|v| v.name.as_str()).collect();
    assert_eq!(names, ["v̇", "w:left_foot", "w:right_foot"]);
    let left_leg = p.model.joint_index("leg_left_1_joint").unwrap() + 6;
    assert_eq!(left_leg, 26);
    let c = block(&p, "contact:left_foot");
    assert_eq!((c.kind, c.rows), (RowKind::Equality, 6));
    assert_eq!(c.cols, vec![0..6, 26..32]);
    // 12 columns × 6 rows, less the base's linear columns in the 3 angular rows.
    assert_eq!(c.nnz, 72 - 9);
    assert_eq!(block(&p, "contact:right_foot").cols, vec![0..6, 32..38]);
    let d = block(&p, "dynamics (floating base)");
    assert_eq!((d.rows, d.cols.clone()), (6, vec![0..50]));
    let cone = block(&p, "cone:left_foot");
    assert_eq!(
        (cone.kind, cone.rows, cone.cols.clone()),
        (RowKind::Inequality, 17, vec![38..44])
    );
    let t = block(&p, "torque limits");
    assert_eq!(t.rows, 32);
    assert_eq!(block(&p, "joint limits").rows, 32);
    // The torso orientation touches the base's angular columns and the two torso joints.
    assert_eq!(block(&p, "task:torso").cols, vec![3..8]);
    assert_eq!(block(&p, "task:com").cols, vec![0..38]);
    assert_eq!(block(&p, "task:posture").rows, 32);
    let b = layout::budget(l);
    assert_eq!(
        (b[0].left, b[0].rows, b[1].left, b[1].rows),
        (26, 6, 20, 32)
    );
    assert_eq!(p.limits.torque_upper[left_leg - 6 + 3], 300.0); // knee effort from the URDF
    assert_eq!(p.tasks[0].reference, vec![0.0, 0.0, 0.88]);
    // Quaternions are stored [x y z w] (the order of q): the identity.
    assert_eq!(p.tasks[1].reference, vec![0.0, 0.0, 0.0, 1.0]);
    assert_eq!(p.tasks[1].weight, vec![1.0, 1.0, 0.1]);
    assert!((p.tasks[0].kd[0] - 2.0 * 10f64.sqrt()).abs() < 1e-12);
    assert!(p.contacts[0].fmax.is_infinite());
}

#[test]
fn contact_variants() {
    let p = compile("talos_four_forces");
    assert_eq!(p.layout.n, 38 + 24);
    assert_eq!(block(&p, "cone:left_foot").rows, 4 * 4 + 1);
    let p = compile("talos_exact_cone");
    assert_eq!(p.solver.backend, wbc_runtime::program::Backend::Dense);
    assert_eq!(block(&p, "cone:left_foot").rows, 13);
    assert_eq!(block(&p, "soc:left_foot").rows, 3);
    let p = compile("talos_hand_support");
    assert_eq!(p.layout.n, 38 + 15);
    assert_eq!(block(&p, "cone:right_hand").rows, 5);
    let hand = block(&p, "contact:right_hand");
    assert_eq!(hand.rows, 3);
    // Base, torso and the right arm's 7 joints.
    assert_eq!(hand.cols.iter().map(Range::len).sum::<usize>(), 6 + 2 + 7);
    let p = compile("talos_thermal");
    assert_eq!(p.layout.variables.last().unwrap().name, layout::MINIMAX_VAR);
    // G1: the sole corners give a rectangle on a frame at the sole centre.
    let p = compile("g1_balance");
    assert_eq!(p.model.nv(), 35);
    let c = &p.contacts[0];
    let f = &p.model.frames[c.frame];
    assert_eq!(f.name, "left_ankle_roll_link@contact:left_foot");
    match &c.model {
        wbc_runtime::program::ContactModel::WrenchCone { half_size } => {
            assert!((half_size[0] - 0.085).abs() < 1e-9 && (half_size[1] - 0.025).abs() < 1e-9)
        }
        m => panic!("{m:?}"),
    }
    let ankle = &p.model.frames[p.model.frame_index("left_ankle_roll_link").unwrap()];
    assert_eq!(f.body, ankle.body);
    let off = ankle.placement.inverse().compose(&f.placement).trans;
    assert!((off - wbc_runtime::spatial::V3::new(0.035, 0.0, -0.035)).norm() < 1e-9);
    let p = compile("g1_four_forces");
    assert_eq!(p.layout.n, 35 + 24);
}

#[test]
fn thermal_program() {
    let p = compile("talos_thermal");
    let th = p.thermal.as_ref().expect("thermal program");
    let nj = p.model.nj();
    assert_eq!(th.motors.len(), nj);
    let name = |k: usize| p.model.joint(k).name.clone();
    for k in 0..nj {
        // Legs and torso have motor data.
        let motor = name(k).starts_with("leg_") || name(k).starts_with("torso_");
        assert_eq!(th.motors[k].is_some(), motor, "{}", name(k));
        if let Some(m) = &th.motors[k] {
            m.motor.validate().unwrap();
            assert_eq!(m.tau_mct, m.motor.tau_mct());
            assert!(m.source.contains("maxon"), "{}", m.source);
        }
    }
    // Every joint is controlled: the load terms cover all joints with motor data.
    let legs: Vec<usize> = (0..nj).filter(|&k| th.motors[k].is_some()).collect();
    assert_eq!(th.load_joints, legs);
    // "com + 0.5*torso / posture / thermal.minimax + 0.01*thermal.weighted"
    let mm = th.minimax.unwrap();
    assert_eq!((mm.level, mm.weight, mm.multiplier), (2, 100.0, 1.0));
    let w = th.weighted.unwrap();
    assert_eq!((w.level, w.weight, w.multiplier), (2, 1.0, 0.01));
    let kinds: Vec<_> = th.terms_in_level(2).map(|(k, _)| k).collect();
    assert_eq!(
        kinds,
        [
            wbc_runtime::program::LoadKind::Minimax,
            wbc_runtime::program::LoadKind::Weighted
        ]
    );
    assert_eq!(th.terms_in_level(0).count(), 0);
    assert_eq!(th.terms_in_level(1).count(), 0);
    let margin = th.margin.unwrap();
    assert_eq!((margin.threshold, margin.max_scale), (20.0, 10.0));
    assert_eq!(th.scale(50.0), 1.0);
    assert_eq!(th.scale(10.0), 5.5);
    assert_eq!(th.scale(-3.0), 10.0);
    let knee = p.model.joint_index("leg_left_4_joint");
    let k = knee.unwrap();
    let mct = th.tau_mct(k).unwrap();
    // The legs' catalogue motor behind 1:160 (examples/talos_thermal.toml).
    assert!((mct - 28.2).abs() < 0.05, "{mct}");
    assert!((th.weighted_weight(k, 0.0) - 0.01 * 10.0 / (mct * mct)).abs() < 1e-15);
    assert_eq!(th.minimax_weight(100.0), 100.0);
    // The layout's load blocks cover the same joints.
    assert_eq!(block(&p, "load:thermal.minimax").kind, RowKind::Inequality);
    let rows = p.layout.levels[2]
        .iter()
        .find(|b| b.name == "load:thermal.weighted")
        .unwrap()
        .rows;
    assert_eq!(rows, legs.len());
    // Without [thermal] there is no thermal program.
    assert!(compile("talos_balance").thermal.is_none());
}

/// The program file refuses another format version, and a file without one, with a message
/// that says what to do.
#[test]
fn program_file_checks_its_version() {
    let p = compile("talos_balance");
    let text = json::to_string(&p).unwrap();
    assert!(
        text.contains("\"inf\""),
        "infinite bounds are written as \"inf\""
    );
    let old = text.replacen(
        &format!("\"version\": {}", wbc_program::PROGRAM_VERSION),
        "\"version\": 2",
        1,
    );
    let err = json::from_str(&old).unwrap_err().to_string();
    assert!(
        err.contains("version 2") && err.contains("recompile"),
        "{err}"
    );
    let err = json::from_str("{\"dt\": 0.001}").unwrap_err().to_string();
    assert!(err.contains("no `version`"), "{err}");
}

/// `[walking]` resolves to the program's task and contact indices, and `[[frame]]`s hang where
/// the task file puts them (G1's sole centre in the ankle-roll link).
#[test]
fn walking_roles_and_user_frames_resolve() {
    let p = compile("g1_walk");
    let w = p.walking.expect("[walking]");
    let task = |i: usize| p.tasks[i].name.as_str();
    let contact = |i: usize| p.contacts[i].name.as_str();
    assert_eq!(task(w.com), "com");
    assert_eq!(task(w.torso.expect("torso")), "torso");
    assert_eq!(
        [contact(w.feet[0].contact), task(w.feet[0].task)],
        ["left_foot", "left_foot_pose"]
    );
    assert_eq!(
        [contact(w.feet[1].contact), task(w.feet[1].task)],
        ["right_foot", "right_foot_pose"]
    );
    let m = &p.model;
    let sole = &m.frames[m.frame_index("left_sole").expect("[[frame]] left_sole")];
    let ankle = &m.frames[m.frame_index("left_ankle_roll_link").unwrap()];
    assert_eq!(sole.body, ankle.body);
    let offset = ankle.placement.inverse().compose(&sole.placement);
    assert!((offset.trans - wbc_program::spatial::V3::new(0.035, 0.0, -0.035)).norm() < 1e-12);
    assert!((offset.rot - wbc_program::spatial::M3::identity()).norm() < 1e-12);
    assert_eq!(
        p.contacts[w.feet[0].contact].frame,
        m.frame_index("left_sole").unwrap()
    );
    assert!(compile("talos_balance").walking.is_none());
}

/// A `[[frame]]` may not reuse a URDF link's name, and its parent must exist.
#[test]
fn user_frames_are_checked_against_the_urdf() {
    let base = fs::read_to_string("../examples/g1_walk.toml").unwrap();
    let check = |from: &str, to: &str, code: &str, needle: &str| {
        let text = base.replacen(from, to, 1);
        assert_ne!(text, base);
        let mut sources = SourceMap::new();
        let mut cache = wbc_compiler::compile::UrdfCache::new();
        let d = wbc_compiler::compile::compile_source(
            &text,
            "../examples/g1_walk_bad.toml",
            &mut sources,
            &mut cache,
        )
        .expect_err("refused");
        let out = d.render(&sources);
        assert!(d.has_code(code) && out.contains(needle), "{out}");
    };
    check(
        "name = \"left_sole\"",
        "name = \"pelvis\"",
        "E130",
        "already a frame of the URDF",
    );
    check(
        "parent = \"left_ankle_roll_link\"",
        "parent = \"left_ankle_rol_link\"",
        "E101",
        "did you mean `left_ankle_roll_link`?",
    );
}

/// `--explain`'s solved sizes are what the runtime allocates: for every example, each level's
/// variables, equality and inequality rows against `Controller::level_problem`, and
/// `Controller::qp_size`.
#[test]
fn explained_solved_sizes_match_the_runtime() {
    use wbc_runtime::controller::Controller;
    for path in examples() {
        let mut sources = SourceMap::new();
        let (p, _) = compile_file(&path, &mut sources).unwrap();
        let c = Controller::new(&p).unwrap();
        let sizes = layout::solved_sizes(&p);
        let name = path.display();
        assert_eq!(sizes.len(), p.levels.len(), "{name}");
        if p.formulation != wbc_program::program::Formulation::InverseDynamics {
            // The nullspace formulation solves no QP: its controller has no level problems.
            continue;
        }
        assert_eq!(c.qp_size(), (sizes[0].full_n, sizes[0].n), "{name}");
        for (k, s) in sizes.iter().enumerate() {
            let qp = c.level_problem(k);
            assert_eq!(
                (qp.n(), qp.m_eq(), qp.m_in(), qp.m_cone()),
                (s.n, s.eq, s.ineq, s.soc),
                "{name} level {k}"
            );
        }
    }
    let p = compile("talos_balance");
    let text = explain(&p, "x");
    assert!(
        text.contains("eliminates the 18 hard equality rows, n = 50 → 32"),
        "{text}"
    );
}
