//! The inverse-dynamics controller on TALOS and G1 standing: a static tick balances gravity, the
//! dense backend agrees with clarabel, strict priorities hold, contacts switch.

#![allow(clippy::needless_range_loop)]

mod common;

use common::{compile_example, standing_com_shifted};
use wbc_compiler::robots::Robot;
use wbc_runtime::controller::{Controller, Position, Target};
use wbc_runtime::program::Backend;

/// One tick at the standing pose with `examples/<file>.toml` solved by `backend` (the backend is
/// what this test varies: each must balance the same compiled program).
fn standing_tick(robot: Robot, file: &str, backend: Backend) {
    let mut p = compile_example(file);
    p.solver.backend = backend;
    let q = robot.standing(&p.model);
    let v = vec![0.0; p.model.nv()];
    let mut c = Controller::new(&p).unwrap();
    let mut cmd = c.command();
    let info = c
        .step(&q, &v, &mut cmd)
        .unwrap_or_else(|e| panic!("{}", c.describe(&e)));
    // Net vertical force balances the weight (the robot is at rest, v̇ ≈ 0).
    let fz: f64 = ["left_foot", "right_foot"]
        .iter()
        .map(|n| c.contact_wrench(c.contact(n).unwrap(), &cmd)[2])
        .sum();
    let weight = p.model.mass() * 9.81;
    println!("{file} {backend:?}: Σfz = {fz:.3} N, weight {weight:.3} N, {} iterations, worst violation {:.1e}", info.iterations, info.worst_violation);
    assert!(
        (fz - weight).abs() < 0.05 * weight,
        "Σfz {fz} vs weight {weight}"
    );
    assert!(cmd.tau().iter().all(|t| t.is_finite()));
}

#[test]
fn standing_tick_balances_gravity() {
    for robot in Robot::ALL {
        let name = robot.name();
        for file in [
            format!("{name}_tick"),
            format!("{name}_tick_four_forces"),
            format!("{name}_tick_exact_cone"),
        ] {
            for backend in [Backend::Dense, Backend::Clarabel] {
                standing_tick(robot, &file, backend);
            }
        }
    }
}

/// One tick of `examples/<file>.toml` (its regularisation and tolerance chosen for the
/// interior-point oracle) with the CoM target moved by `shift` (far enough, the CoP rows become
/// active), solved by `backend`: the backend is what the comparison varies.
fn shifted_tick(file: &str, backend: Backend, shift: [f64; 3]) -> (Vec<f64>, Vec<f64>, f64, usize) {
    let mut p = compile_example(file);
    p.solver.backend = backend;
    let (mut c, mut cmd, q, v) = standing_com_shifted(&p, Robot::Talos, shift);
    let info = c
        .step(&q, &v, &mut cmd)
        .unwrap_or_else(|e| panic!("{}", c.describe(&e)));
    let mut x = cmd.vdot().to_vec();
    x.extend(cmd.forces());
    let objective = c.full_problem(0).objective(&x);
    (
        cmd.vdot().to_vec(),
        cmd.forces().to_vec(),
        objective,
        info.active,
    )
}

#[test]
fn dense_backend_matches_clarabel_with_and_without_active_inequalities() {
    for file in ["talos_backends", "talos_backends_four_forces"] {
        for (case, shift) in [
            ("nominal", [0.0, 0.0, 0.0]),
            ("CoM far out", [0.0, 0.6, -0.1]),
        ] {
            let (ad, fd, od, active) = shifted_tick(file, Backend::Dense, shift);
            let (ac, fc, oc, _) = shifted_tick(file, Backend::Clarabel, shift);
            let (dw, da) = (max_diff(&fd, &fc), max_diff(&ad, &ac));
            let scale = fd.iter().fold(1.0_f64, |m, x| m.max(x.abs()));
            println!(
                "{file} {case}: {active} active inequalities; max |Δw| = {dw:.2e} N (scale {scale:.0} N), max |Δv̇| = {da:.2e}, objective dense {od:.12e} clarabel {oc:.12e}"
            );
            // The same QP, the same optimum: every primal variable (N, N m, m/s², rad/s²) to 1e-6.
            assert!(dw <= 1e-6, "{file} {case}: forces differ by {dw}");
            assert!(da <= 1e-6, "{file} {case}: accelerations differ by {da}");
            assert!(
                od <= oc + 1e-12 * oc.abs().max(1.0),
                "dense objective above clarabel's"
            );
            if case == "nominal" {
                assert_eq!(active, 0, "nominal standing has no active inequality");
            } else {
                assert!(active > 0, "the shifted CoM must activate inequalities");
            }
        }
    }
}

/// Max |a − b|.
fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()))
}

/// Residual `J v̇ − rhs` of a task's rows, from a tick's solution (`task_error` gives the
/// position error; the acceleration residual is recomputed here from the program's Jacobians).
fn com_residual(c: &Controller, vdot: &[f64], target_acc: &[f64; 3]) -> f64 {
    let d = c.data();
    let nv = vdot.len();
    let mut r = 0.0_f64;
    for k in 0..3 {
        let mut a = d.com_drift[k];
        for col in 0..nv {
            a += d.com_jacobian[3 * col + k] * vdot[col];
        }
        r = r.max((a - target_acc[k]).abs());
    }
    r
}

#[test]
fn strict_priorities_keep_the_higher_level_optimum() {
    // Level 0: the CoM far to the side (more than the support allows, so the cone and torque
    // limits bound it); level 1: torso + posture pulling the other way.
    for backend in [Backend::Dense, Backend::Clarabel] {
        let robot = Robot::Talos;
        // The same compiled program on each backend (the test runs both).
        let mut strict = compile_example("talos_tick_strict");
        strict.solver.backend = backend;
        // What the test compares: the higher level alone against it with the lower level below.
        let mut alone = strict.clone();
        alone.levels.truncate(1);
        let q = robot.standing(&strict.model);
        let v = vec![0.0; strict.model.nv()];
        let run = |p: &wbc_runtime::program::Program| {
            let mut c = Controller::new(p).unwrap();
            let com = c.task("com").unwrap();
            let mut cmd = c.command();
            // A first tick captures the initial references, then move the CoM target.
            c.step(&q, &v, &mut cmd).unwrap();
            let r = c
                .reference(com)
                .position()
                .expect("a 3D reference")
                .to_vec();
            c.set_reference(
                com,
                Target::Position(Position([r[0] + 0.3, r[1] + 0.4, r[2] - 0.2])),
                &[0.0; 3],
                &[0.0; 3],
            )
            .unwrap();
            if let Some(p) = c.task("posture") {
                let mut pr = c.reference(p).joints().expect("a posture").to_vec();
                for x in pr.iter_mut() {
                    *x += 0.5;
                }
                let n = pr.len();
                assert!(c
                    .set_reference(p, Target::Joints(&pr), &vec![0.0; n], &vec![0.0; n])
                    .is_ok());
            }
            let info = c
                .step(&q, &v, &mut cmd)
                .unwrap_or_else(|e| panic!("{}", c.describe(&e)));
            (c, cmd, info)
        };
        let (c1, cmd1, _) = run(&alone);
        let (c2, cmd2, info2) = run(&strict);
        assert_eq!(info2.levels, 2);
        // Desired CoM acceleration a* = kp e − kd v (+0 feedforward), same in both runs.
        let e = c1.task_error(c1.task("com").unwrap());
        let target = [10.0 * e[0], 10.0 * e[1], 10.0 * e[2]];
        let r1 = com_residual(&c1, cmd1.vdot(), &target);
        let r2 = com_residual(&c2, cmd2.vdot(), &target);
        println!("{backend:?}: CoM residual alone {r1:.6e}, under the lower level {r2:.6e}, |Δv̇_com| = {:.1e}", (r1 - r2).abs());
        assert!(
            r1 > 1e-3,
            "the higher level must be in conflict (residual {r1})"
        );
        assert!(
            (r1 - r2).abs() <= 1e-8 * r1.max(1.0),
            "higher level degraded: {r1} vs {r2}"
        );
        // The lower level did something with what is left: the posture moved toward its target.
        assert!(max_diff(cmd1.vdot(), cmd2.vdot()) > 1e-6);
    }
}

#[test]
fn contacts_switch_without_rebuilding() {
    let robot = Robot::Talos;
    let p = compile_example("talos_tick");
    let q = robot.standing(&p.model);
    let v = vec![0.0; p.model.nv()];
    let mut c = Controller::new(&p).unwrap();
    let mut cmd = c.command();
    let right = c.contact("right_foot").unwrap();
    c.step(&q, &v, &mut cmd).unwrap();
    assert!(c.contact_wrench(right, &cmd)[2] > 100.0);
    c.set_contact_active(right, false).unwrap();
    c.step(&q, &v, &mut cmd)
        .unwrap_or_else(|e| panic!("{}", c.describe(&e)));
    assert!(
        c.contact_forces(right, &cmd).iter().all(|f| f.abs() < 1e-8),
        "released foot carries no force"
    );
    c.set_contact_active(right, true).unwrap();
    c.step(&q, &v, &mut cmd).unwrap();
    assert!(c.contact_wrench(right, &cmd)[2] > 100.0);
}

#[test]
fn failures_name_the_culprit_and_return_the_safe_command() {
    let robot = Robot::Talos;
    let p = compile_example("talos_tick");
    let q = robot.standing(&p.model);
    let v = vec![0.0; p.model.nv()];
    let mut c = Controller::new(&p).unwrap();
    let mut cmd = c.command();
    c.step(&q, &v, &mut cmd).unwrap();
    // NaN in the state: error before any maths, zero torque.
    let mut bad = q.clone();
    bad[9] = f64::NAN;
    let e = c.step(&bad, &v, &mut cmd).unwrap_err();
    assert!(matches!(
        e,
        wbc_runtime::controller::StepError::NonFiniteState { index: 9, .. }
    ));
    assert!(cmd.is_safe() && cmd.tau().iter().all(|t| *t == 0.0));
    // No torque at all: the passive robot held at its feet needs contact wrenches outside the
    // cones, so the QP is infeasible; the safe command is clamped to the (zero) limits.
    let nj = p.model.nj();
    for j in 0..nj {
        assert!(c
            .set_torque_limits(c.joint(&p.model.joint(j).name).unwrap(), 0.0, 0.0)
            .is_ok());
    }
    let e = c.step(&q, &v, &mut cmd).unwrap_err();
    let msg = c.describe(&e);
    println!("{msg}");
    assert!(
        matches!(
            e,
            wbc_runtime::controller::StepError::Solver { level: 0, .. }
        ),
        "{msg}"
    );
    assert!(cmd.is_safe() && cmd.tau().iter().all(|t| *t == 0.0));
    // Limits restored: the next tick succeeds.
    for j in 0..nj {
        assert!(c
            .set_torque_limits(
                c.joint(&p.model.joint(j).name).unwrap(),
                p.limits.torque_lower[j],
                p.limits.torque_upper[j]
            )
            .is_ok());
    }
    c.step(&q, &v, &mut cmd).unwrap();
    assert!(!cmd.is_safe());
}

/// The dense backend solves each level in the null space of the hard equalities; the result is
/// the optimum of the full QP of that level (solved here uncondensed by the same active-set
/// method), with the CoM far out (active inequalities) and with a released contact.
#[test]
fn condensed_levels_solve_the_full_qps() {
    use wbc_runtime::qp::{DenseBackend, DenseOptions, QpBackend};
    for robot in Robot::ALL {
        let name = robot.name();
        for file in [
            format!("{name}_tick_strict"),
            format!("{name}_tick_strict_four_forces"),
        ] {
            let p = compile_example(&file);
            let q = robot.standing(&p.model);
            let v = vec![0.0; p.model.nv()];
            let mut c = Controller::new(&p).unwrap();
            let mut cmd = c.command();
            c.step(&q, &v, &mut cmd).unwrap();
            let com = c.task("com").unwrap();
            let r = c
                .reference(com)
                .position()
                .expect("a 3D reference")
                .to_vec();
            for (case, shift, release) in [
                ("CoM far out", [0.0, 0.3, -0.05], false),
                ("right foot released", [0.0, 0.0, 0.0], true),
            ] {
                c.set_reference(
                    com,
                    Target::Position(Position([
                        r[0] + shift[0],
                        r[1] + shift[1],
                        r[2] + shift[2],
                    ])),
                    &[0.0; 3],
                    &[0.0; 3],
                )
                .unwrap();
                let right = c.contact("right_foot").unwrap();
                c.set_contact_active(right, !release).unwrap();
                let info = c
                    .step(&q, &v, &mut cmd)
                    .unwrap_or_else(|e| panic!("{}", c.describe(&e)));
                let mut x = cmd.vdot().to_vec();
                x.extend(cmd.forces());
                let last = info.levels - 1;
                let full = c.full_problem(last);
                let mut b = DenseBackend::for_problem(&full, DenseOptions::default());
                let mut xf = vec![0.0; full.n()];
                b.solve(&full, &mut xf).expect("full QP");
                let d = max_diff(&x, &xf);
                let scale = xf.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
                println!(
                    "{file} {case}: {} active, max |x_condensed − x_full| = {d:.2e} (scale {scale:.0})",
                    info.active
                );
                assert!(
                    d <= 1e-7 * scale,
                    "{case}: condensed and full differ by {d}"
                );
                c.set_contact_active(right, true).unwrap();
            }
        }
    }
}
