//! The `nullspace` formulation (docs/method.md §3) on TALOS: one 6D foot contact as in the lecture,
//! then both feet stacked. Every identity is checked against the dynamics data directly (not the
//! controller's own task rows): the CoM and torso tasks are met, the contact does not accelerate,
//! the full floating-base dynamics hold with the returned torques and wrench, and the posture
//! level lives in the null space of the levels above it.

#![allow(clippy::needless_range_loop)]

mod common;

use common::compile_example;
use wbc_compiler::robots::Robot;
use wbc_runtime::controller::{Command, Controller, Position, StepError, Target};
use wbc_runtime::dynamics::{frame_drift, frame_jacobian, frame_velocity, Reference};
use wbc_runtime::program::{Formulation, Program};

/// TALOS nullspace program, levels `com / torso / posture`, on the left foot only (`single`,
/// `examples/talos_nullspace_left_foot.toml`) or on both feet (`examples/talos_nullspace.toml`).
/// Without `with_posture` the posture level is dropped: the comparison with and without it is
/// what `posture_lives_in_the_null_space_of_the_levels_above` tests.
fn program(single: bool, with_posture: bool) -> Program {
    let mut p = compile_example(if single {
        "talos_nullspace_left_foot"
    } else {
        "talos_nullspace"
    });
    assert_eq!(p.levels.len(), 3);
    if !with_posture {
        p.levels.truncate(2);
    }
    p
}

/// A standing state off the reference: joint offsets and velocities (deterministic).
fn state(p: &Program) -> (Vec<f64>, Vec<f64>) {
    let model = &p.model;
    let mut q = Robot::Talos.standing(model);
    let mut v = vec![0.0; model.nv()];
    for j in 0..model.nj() {
        let s = (1.7 * j as f64 + 0.3).sin();
        q[model.joint_q_index(j)] += 0.03 * s;
        v[model.joint_v_index(j)] = 0.2 * (0.9 * j as f64).cos();
    }
    for (k, vk) in v.iter_mut().take(6).enumerate() {
        *vk = 0.05 * (k as f64 - 2.5);
    }
    (q, v)
}

/// Steps twice at the same state (the first tick captures the references at the state) with a
/// CoM reference 2 cm to the side, moving; returns the CoM reference `(p, v, a)`.
fn run(c: &mut Controller, q: &[f64], v: &[f64], cmd: &mut Command) -> [[f64; 3]; 3] {
    c.step(q, v, cmd).expect("first tick");
    let com = c.task("com").unwrap();
    let p0 = c.data().com;
    let r = [
        [p0.x + 0.01, p0.y + 0.02, p0.z - 0.01],
        [0.0, 0.05, 0.0],
        [0.0, -0.3, 0.1],
    ];
    assert!(c
        .set_reference(com, Target::Position(Position(r[0])), &r[1], &r[2])
        .is_ok());
    c.step(q, v, cmd).expect("second tick");
    r
}

fn max_abs(x: &[f64]) -> f64 {
    x.iter().fold(0.0, |m, y| m.max(y.abs()))
}

/// `J_G q̈ + J̇_G q̇ − a*` with `a* = a_ref + kp (p_ref − p) + kd (v_ref − v)`, computed here.
fn com_residual(c: &Controller, r: &[[f64; 3]; 3], cmd: &Command) -> [f64; 3] {
    let d = c.data();
    let nv = c.program().model.nv();
    let t = &c.program().tasks[0];
    let mut out = [0.0; 3];
    for k in 0..3 {
        let jq: f64 = (0..nv)
            .map(|i| d.com_jacobian[3 * i + k] * cmd.vdot()[i])
            .sum();
        let a = r[2][k] + t.kp[k] * (r[0][k] - d.com[k]) + t.kd[k] * (r[1][k] - d.com_velocity[k]);
        out[k] = jq + d.com_drift[k] - a;
    }
    out
}

/// `J q̈ + J̇ q̇` of a frame (6, linear first) in `reference` axes.
fn frame_acceleration(
    c: &Controller,
    frame: usize,
    reference: Reference,
    vdot: &[f64],
) -> [f64; 6] {
    let model = &c.program().model;
    let nv = model.nv();
    let mut jac = vec![0.0; 6 * nv];
    frame_jacobian(model, c.data(), frame, reference, &mut jac);
    let drift = frame_drift(model, c.data(), frame, reference);
    let mut out = [0.0; 6];
    for r in 0..6 {
        out[r] = (0..nv).map(|i| jac[6 * i + r] * vdot[i]).sum::<f64>()
            + if r < 3 {
                drift.lin[r]
            } else {
                drift.ang[r - 3]
            };
    }
    out
}

/// `M q̈ + n − Sᵀ τ − Σ J_cᵀ w` over the active contacts (local frames, wrench in them).
fn dynamics_residual(c: &Controller, cmd: &Command) -> Vec<f64> {
    let p = c.program();
    let model = &p.model;
    let nv = model.nv();
    let d = c.data();
    let mut res: Vec<f64> = (0..nv)
        .map(|r| {
            d.nonlinear[r]
                + (0..nv)
                    .map(|i| d.mass_matrix[i * nv + r] * cmd.vdot()[i])
                    .sum::<f64>()
        })
        .collect();
    for j in 0..model.nj() {
        res[model.joint_v_index(j)] -= cmd.tau()[j];
    }
    let mut jac = vec![0.0; 6 * nv];
    for cp in &p.contacts {
        let h = c.contact(&cp.name).unwrap();
        if !c.contact_active(h) {
            continue;
        }
        let w = c.contact_wrench(h, cmd);
        frame_jacobian(model, d, cp.frame, Reference::Local, &mut jac);
        for i in 0..nv {
            res[i] -= (0..6).map(|r| jac[6 * i + r] * w[r]).sum::<f64>();
        }
    }
    res
}

#[test]
fn single_contact_meets_the_tasks_the_contact_and_the_dynamics() {
    let p = program(true, true);
    let (q, v) = state(&p);
    let mut c = Controller::new(&p).expect("nullspace program");
    let mut cmd = c.command();
    let r = run(&mut c, &q, &v, &mut cmd);
    assert!(!cmd.is_safe());

    let e = com_residual(&c, &r, &cmd);
    assert!(max_abs(&e) < 1e-8, "CoM residual {e:?}");

    // Torso: its reference was captured at this very state, so a* = −kd ω.
    let torso = &p.tasks[1];
    let frame = match torso.kind {
        wbc_runtime::program::TaskKind::Orientation { frame } => frame,
        _ => unreachable!(),
    };
    let a = frame_acceleration(&c, frame, Reference::WorldAligned, cmd.vdot());
    let w = frame_velocity(&p.model, c.data(), frame, Reference::WorldAligned).ang;
    let e: Vec<f64> = (0..3).map(|k| a[3 + k] + torso.kd[k] * w[k]).collect();
    assert!(max_abs(&e) < 1e-8, "torso residual {e:?}");

    let foot = frame_acceleration(&c, p.contacts[0].frame, Reference::Local, cmd.vdot());
    assert!(max_abs(&foot) < 1e-8, "contact acceleration {foot:?}");

    let res = dynamics_residual(&c, &cmd);
    assert!(max_abs(&res) < 1e-8, "dynamics residual {res:?}");

    let report = *c.nullspace_report().expect("nullspace report");
    assert!(report.floating_base < 1e-8, "{report:?}");
    println!("single contact: {report:?}");
    let h = c.contact("left_foot").unwrap();
    let fz = c.contact_wrench(h, &cmd)[2];
    let weight = p.model.mass() * 9.81;
    assert!(
        (fz - weight).abs() < 0.5 * weight,
        "normal force {fz} N, weight {weight} N"
    );
}

#[test]
fn posture_lives_in_the_null_space_of_the_levels_above() {
    let (q, v) = state(&program(true, true));
    let mut out = Vec::new();
    for with_posture in [true, false] {
        let p = program(true, with_posture);
        let mut c = Controller::new(&p).unwrap();
        let mut cmd = c.command();
        let r = run(&mut c, &q, &v, &mut cmd);
        let e = com_residual(&c, &r, &cmd);
        assert!(
            max_abs(&e) < 1e-8,
            "CoM residual {e:?} (posture {with_posture})"
        );
        let d = c.data();
        let nv = p.model.nv();
        let jq: Vec<f64> = (0..3)
            .map(|k| {
                (0..nv)
                    .map(|i| d.com_jacobian[3 * i + k] * cmd.vdot()[i])
                    .sum()
            })
            .collect();
        out.push((cmd.vdot().to_vec(), jq));
    }
    let dq: Vec<f64> = out[0].0.iter().zip(&out[1].0).map(|(a, b)| a - b).collect();
    let dj: Vec<f64> = out[0].1.iter().zip(&out[1].1).map(|(a, b)| a - b).collect();
    assert!(
        max_abs(&dq) > 1e-2,
        "the posture level changed nothing: {dq:?}"
    );
    assert!(
        max_abs(&dj) < 1e-9,
        "the posture level moved the CoM: {dj:?}"
    );
}

#[test]
fn both_feet_stacked_hold_the_contacts_and_the_dynamics() {
    let p = program(false, true);
    let (q, v) = state(&p);
    let mut c = Controller::new(&p).unwrap();
    let mut cmd = c.command();
    let r = run(&mut c, &q, &v, &mut cmd);
    let e = com_residual(&c, &r, &cmd);
    assert!(max_abs(&e) < 1e-8, "CoM residual {e:?}");
    for cp in &p.contacts {
        let a = frame_acceleration(&c, cp.frame, Reference::Local, cmd.vdot());
        assert!(
            max_abs(&a) < 1e-8,
            "{}: contact acceleration {a:?}",
            cp.name
        );
    }
    let res = dynamics_residual(&c, &cmd);
    assert!(max_abs(&res) < 1e-8, "dynamics residual {res:?}");
    // Both feet carry load (minimum-norm distribution), their sum the weight plus M_fb q̈ terms.
    let fz: Vec<f64> = ["left_foot", "right_foot"]
        .iter()
        .map(|n| c.contact_wrench(c.contact(n).unwrap(), &cmd)[2])
        .collect();
    assert!(fz.iter().all(|f| *f > 50.0), "normal forces {fz:?}");
    // Releasing one foot leaves a single contact: still consistent.
    c.set_contact_active(c.contact("right_foot").unwrap(), false)
        .unwrap();
    c.step(&q, &v, &mut cmd).unwrap();
    assert_eq!(&cmd.forces()[6..12], &[0.0; 6]);
    let res = dynamics_residual(&c, &cmd);
    assert!(
        max_abs(&res) < 1e-8,
        "dynamics residual after release {res:?}"
    );
}

#[test]
fn violations_are_reported_not_enforced() {
    let p = program(true, true);
    let (q, v) = state(&p);
    let mut c = Controller::new(&p).unwrap();
    let mut cmd = c.command();
    c.step(&q, &v, &mut cmd).unwrap();
    // Torque limits of ±1 N m: the QP would fail; the baseline returns its torques and says so.
    for j in 0..p.model.nj() {
        c.set_torque_limits(c.joint(&p.model.joint(j).name).unwrap(), -1.0, 1.0)
            .unwrap();
    }
    let info = c
        .step(&q, &v, &mut cmd)
        .expect("the baseline does not enforce limits");
    let report = *c.nullspace_report().unwrap();
    let worst_tau = max_abs(cmd.tau());
    assert!(worst_tau > 10.0);
    assert!(
        (report.torque - (worst_tau - 1.0)).abs() < 1e-6,
        "{report:?}, |τ| ≤ {worst_tau}"
    );
    assert_eq!(info.worst_violation, report.worst);
    assert!(report.worst >= report.torque);
    // The QP formulation has no report.
    let mut qp = p.clone();
    qp.formulation = Formulation::InverseDynamics;
    assert!(Controller::new(&qp).unwrap().nullspace_report().is_none());
}

#[test]
fn non_finite_state_takes_the_qp_error_path() {
    let p = program(true, true);
    let (mut q, v) = state(&p);
    let mut c = Controller::new(&p).unwrap();
    let mut cmd = c.command();
    q[9] = f64::NAN;
    let e = c.step(&q, &v, &mut cmd).unwrap_err();
    assert!(
        matches!(e, StepError::NonFiniteState { index: 9, .. }),
        "{e:?}"
    );
    assert!(cmd.is_safe() && cmd.tau().iter().all(|t| *t == 0.0));
}
