//! TEMPORARY (deleted together with `common::standing_program`): every task file written to
//! replace the hand-built standing programs compiles to the program the builder made, field by
//! field (contacts, tasks, levels, limits, model, solver, ...; `layout` is not compared, the
//! builder leaves it empty), with the modifications the tests applied to it. The only expected
//! differences are G1's wrench-cone soles, where the builder is wrong (a rectangle centred at the
//! ankle-roll frame origin) and the compiler derives the sole from its corners.

mod common;

use common::{standing_program, Feet};
use wbc_compiler::robots::Robot;
use wbc_runtime::model::Frame;
use wbc_runtime::program::*;

/// `a == b`, NaN equal to NaN.
fn same(a: f64, b: f64) -> bool {
    a == b || (a.is_nan() && b.is_nan())
}

fn same_vec(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| same(*x, *y))
}

fn frame_text(f: &Frame, model: &wbc_runtime::model::Model) -> String {
    let t = f.placement.trans;
    let r = f.placement.rot;
    let row = |i: usize| format!("[{:?}, {:?}, {:?}]", r[(i, 0)], r[(i, 1)], r[(i, 2)]);
    format!(
        "`{}` on body `{}` at ({:?}, {:?}, {:?}) in body coordinates, rotation rows {}, {}, {}",
        f.name,
        model.bodies[f.body].name,
        t.x,
        t.y,
        t.z,
        row(0),
        row(1),
        row(2)
    )
}

fn check(d: &mut Vec<String>, name: &str, eq: bool, cv: String, bv: String) {
    if !eq {
        d.push(format!("{name}: compiled {cv}, builder {bv}"));
    }
}

/// Every difference between the compiled program `c` and the builder's `b`, one line each.
fn differences(c: &Program, b: &Program) -> Vec<String> {
    let mut d = Vec::new();
    check(
        &mut d,
        "version",
        c.version == b.version,
        c.version.to_string(),
        b.version.to_string(),
    );
    check(
        &mut d,
        "dt",
        same(c.dt, b.dt),
        format!("{:?}", c.dt),
        format!("{:?}", b.dt),
    );
    check(
        &mut d,
        "formulation",
        c.formulation == b.formulation,
        format!("{:?}", c.formulation),
        format!("{:?}", b.formulation),
    );
    check(
        &mut d,
        "solver",
        c.solver == b.solver,
        format!("{:?}", c.solver),
        format!("{:?}", b.solver),
    );
    check(
        &mut d,
        "controlled",
        c.controlled == b.controlled,
        format!("{:?}", c.controlled),
        format!("{:?}", b.controlled),
    );
    check(
        &mut d,
        "thermal",
        c.thermal == b.thermal,
        format!("{:?}", c.thermal.is_some()),
        format!("{:?}", b.thermal.is_some()),
    );
    // The model: the compiler appends synthetic contact frames after the URDF's.
    let nb = b.model.frames.len();
    let mut cm = c.model.clone();
    let extra: Vec<Frame> = if cm.frames.len() >= nb {
        cm.frames.split_off(nb)
    } else {
        Vec::new()
    };
    check(
        &mut d,
        "model (URDF frames and bodies)",
        cm == b.model,
        "differs".into(),
        "".into(),
    );
    for f in &extra {
        d.push(format!(
            "model.frames: compiled has the synthetic frame {}, builder none",
            frame_text(f, &c.model)
        ));
    }
    // Contacts, field by field.
    check(
        &mut d,
        "contacts.len()",
        c.contacts.len() == b.contacts.len(),
        c.contacts.len().to_string(),
        b.contacts.len().to_string(),
    );
    for (cc, bc) in c.contacts.iter().zip(&b.contacts) {
        let n = format!("contacts[{}]", bc.name);
        check(
            &mut d,
            &format!("{n}.name"),
            cc.name == bc.name,
            cc.name.clone(),
            bc.name.clone(),
        );
        check(
            &mut d,
            &format!("{n}.frame"),
            cc.frame == bc.frame,
            frame_text(&c.model.frames[cc.frame], &c.model),
            frame_text(&b.model.frames[bc.frame], &b.model),
        );
        check(
            &mut d,
            &format!("{n}.other_frame"),
            cc.other_frame == bc.other_frame,
            format!("{:?}", cc.other_frame),
            format!("{:?}", bc.other_frame),
        );
        check(
            &mut d,
            &format!("{n}.normal"),
            cc.normal == bc.normal,
            format!("{:?}", cc.normal),
            format!("{:?}", bc.normal),
        );
        check(
            &mut d,
            &format!("{n}.model"),
            cc.model == bc.model,
            format!("{:?}", cc.model),
            format!("{:?}", bc.model),
        );
        check(
            &mut d,
            &format!("{n}.mu"),
            same(cc.mu, bc.mu),
            format!("{:?}", cc.mu),
            format!("{:?}", bc.mu),
        );
        check(
            &mut d,
            &format!("{n}.cone"),
            cc.cone == bc.cone,
            format!("{:?}", cc.cone),
            format!("{:?}", bc.cone),
        );
        check(
            &mut d,
            &format!("{n}.fmin"),
            same(cc.fmin, bc.fmin),
            format!("{:?}", cc.fmin),
            format!("{:?}", bc.fmin),
        );
        check(
            &mut d,
            &format!("{n}.fmax"),
            same(cc.fmax, bc.fmax),
            format!("{:?}", cc.fmax),
            format!("{:?}", bc.fmax),
        );
        check(
            &mut d,
            &format!("{n}.active"),
            cc.active == bc.active,
            cc.active.to_string(),
            bc.active.to_string(),
        );
    }
    // Tasks, field by field.
    check(
        &mut d,
        "tasks.len()",
        c.tasks.len() == b.tasks.len(),
        c.tasks.len().to_string(),
        b.tasks.len().to_string(),
    );
    for (ct, bt) in c.tasks.iter().zip(&b.tasks) {
        let n = format!("tasks[{}]", bt.name);
        check(
            &mut d,
            &format!("{n}.name"),
            ct.name == bt.name,
            ct.name.clone(),
            bt.name.clone(),
        );
        check(
            &mut d,
            &format!("{n}.kind"),
            ct.kind == bt.kind,
            format!("{:?}", ct.kind),
            format!("{:?}", bt.kind),
        );
        check(
            &mut d,
            &format!("{n}.mask"),
            ct.mask == bt.mask,
            format!("{:?}", ct.mask),
            format!("{:?}", bt.mask),
        );
        for (name, cv, bv) in [
            ("weight", &ct.weight, &bt.weight),
            ("kp", &ct.kp, &bt.kp),
            ("kd", &ct.kd, &bt.kd),
            ("reference", &ct.reference, &bt.reference),
        ] {
            check(
                &mut d,
                &format!("{n}.{name}"),
                same_vec(cv, bv),
                format!("{cv:?}"),
                format!("{bv:?}"),
            );
        }
    }
    check(
        &mut d,
        "levels",
        c.levels == b.levels,
        format!("{:?}", c.levels),
        format!("{:?}", b.levels),
    );
    // Limits, field by field.
    let (cl, bl) = (&c.limits, &b.limits);
    for (name, cv, bv) in [
        ("torque_lower", &cl.torque_lower, &bl.torque_lower),
        ("torque_upper", &cl.torque_upper, &bl.torque_upper),
        ("q_lower", &cl.q_lower, &bl.q_lower),
        ("q_upper", &cl.q_upper, &bl.q_upper),
        ("v_max", &cl.v_max, &bl.v_max),
    ] {
        check(
            &mut d,
            &format!("limits.{name}"),
            same_vec(cv, bv),
            format!("{cv:?}"),
            format!("{bv:?}"),
        );
    }
    for (name, cv, bv) in [
        ("horizon", cl.horizon, bl.horizon),
        ("reg_acceleration", cl.reg_acceleration, bl.reg_acceleration),
        ("reg_torque", cl.reg_torque, bl.reg_torque),
        ("reg_wrench", cl.reg_wrench, bl.reg_wrench),
    ] {
        check(
            &mut d,
            &format!("limits.{name}"),
            same(cv, bv),
            format!("{cv:?}"),
            format!("{bv:?}"),
        );
    }
    check(
        &mut d,
        "limits.position/velocity",
        (cl.position, cl.velocity) == (bl.position, bl.velocity),
        format!("{:?}", (cl.position, cl.velocity)),
        format!("{:?}", (bl.position, bl.velocity)),
    );
    d
}

/// The builder's program as the tests used it (with their modifications).
fn builder(file: &str) -> Program {
    let robot = if file.starts_with("g1") {
        Robot::G1
    } else {
        Robot::Talos
    };
    let feet = if file.contains("four_forces") {
        Feet::FourForces
    } else {
        Feet::Wrench
    };
    let nullspace = file.contains("nullspace");
    let strict = file.contains("strict") || nullspace;
    let (cone, backend) = if file.contains("exact_cone") {
        (Cone::Exact, Backend::Clarabel)
    } else {
        (Cone::Pyramid, Backend::Dense)
    };
    let mut p = standing_program(robot, feet, cone, backend, strict);
    if nullspace {
        // controller_nullspace_alloc.rs: the strict program with the baseline formulation.
        p.formulation = Formulation::Nullspace;
    }
    if file.starts_with("talos_nullspace") {
        // controller_nullspace.rs: levels com / torso / posture, the left foot alone or both.
        let level = |t: usize| LevelProgram {
            tasks: vec![(t, 1.0)],
        };
        p.levels = vec![level(0), level(1), level(2)];
        if file.ends_with("left_foot") {
            p.contacts.truncate(1);
        }
    }
    if file.starts_with("talos_backends") {
        // controller_talos.rs, dense against clarabel.
        p.limits.reg_acceleration = 1e-3;
        p.limits.reg_wrench = 1e-4;
        p.solver.tolerance = 1e-13;
    }
    p
}

#[test]
fn task_files_compile_to_the_builders_programs() {
    let files = [
        "talos_tick",
        "talos_tick_four_forces",
        "talos_tick_exact_cone",
        "talos_tick_strict",
        "talos_tick_strict_four_forces",
        "talos_backends",
        "talos_backends_four_forces",
        "talos_tick_nullspace",
        "talos_tick_nullspace_four_forces",
        "talos_nullspace",
        "talos_nullspace_left_foot",
        "g1_tick",
        "g1_tick_four_forces",
        "g1_tick_exact_cone",
        "g1_tick_strict",
        "g1_tick_strict_four_forces",
    ];
    for file in files {
        let c = common::compile_example(file);
        let b = builder(file);
        let d = differences(&c, &b);
        println!("examples/{file}.toml: {} difference(s)", d.len());
        for line in &d {
            println!("    {line}");
        }
        let g1_wrench = file.starts_with("g1") && !file.contains("four_forces");
        if !g1_wrench {
            assert!(d.is_empty(), "{file}: {d:#?}");
            continue;
        }
        // G1 with wrench-cone feet: the sole (frame and half-size) and the two synthetic frames
        // at the sole centres, nothing else.
        assert_eq!(d.len(), 6, "{file}: {d:#?}");
        for (k, side) in ["left", "right"].iter().enumerate() {
            let name = format!("{side}_foot");
            let (cc, bc) = (&c.contacts[k], &b.contacts[k]);
            assert_eq!(cc.name, name);
            let (fc, fb) = (&c.model.frames[cc.frame], &b.model.frames[bc.frame]);
            assert_eq!(fb.name, format!("{side}_ankle_roll_link"));
            assert_eq!(fc.name, format!("{side}_ankle_roll_link@contact:{name}"));
            assert_eq!(fc.body, fb.body);
            assert_eq!(fc.placement.rot, fb.placement.rot);
            let off = fb.placement.rot.transpose() * (fc.placement.trans - fb.placement.trans);
            println!(
                "    {name}: the compiled contact frame is `{}` translated by ({:?}, {:?}, {:?}) in its own axes",
                fb.name, off.x, off.y, off.z
            );
            assert!((off - nalgebra::Vector3::new(0.035, 0.0, -0.035)).norm() < 1e-12);
            let ContactModel::WrenchCone { half_size } = cc.model else {
                panic!()
            };
            assert!((half_size[0] - 0.085).abs() < 1e-12 && (half_size[1] - 0.025).abs() < 1e-12);
            assert_eq!(
                bc.model,
                ContactModel::WrenchCone {
                    half_size: [0.085, 0.0275]
                }
            );
        }
    }
}
