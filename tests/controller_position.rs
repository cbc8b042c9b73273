//! The position formulation (docs/method.md §6.8) on TALOS, `examples/talos_position.toml`:
//! eq. 4's invariance at rest, the torque the command implies, the line-contact switch and the
//! statics of its edge, the approach rule, the safe command holding the last angles, and the
//! same task file under both formulations.

mod common;

use wbc_compiler::robots::Robot;
use wbc_runtime::controller::{Controller, Position, Target};
use wbc_runtime::dynamics::{self, Data, Reference};
use wbc_runtime::program::Program;

/// The wrenches the torque formulation (the same file) chooses at rest: what force sensors on a
/// robot standing still measure.
fn rest_wrenches(q: &[f64]) -> Vec<[f64; 6]> {
    rest_wrenches_of(
        &common::compile_example_as("talos_position", "inverse_dynamics"),
        q,
    )
}

/// [`rest_wrenches`] of `p` run torque-controlled.
fn rest_wrenches_of(p: &Program, q: &[f64]) -> Vec<[f64; 6]> {
    let mut p = p.clone();
    p.formulation = wbc_runtime::program::Formulation::InverseDynamics;
    let p = &p;
    let mut c = Controller::new(p).unwrap();
    let mut cmd = c.command();
    let v = vec![0.0; p.model.nv()];
    c.step(q, &v, &mut cmd).unwrap();
    p.contacts
        .iter()
        .map(|pc| c.contact_wrench(c.contact(&pc.name).unwrap(), &cmd))
        .collect()
}

/// `Σ_i J_iᵀ w_i` (nv) of the contacts' local Jacobians at `q`.
fn generalized_force(p: &Program, q: &[f64], w: &[[f64; 6]]) -> Vec<f64> {
    let model = &p.model;
    let nv = model.nv();
    let mut data = Data::new(model);
    dynamics::compute_all(model, &mut data, q, &vec![0.0; nv]);
    let mut jac = vec![0.0; 6 * nv];
    let mut out = vec![0.0; nv];
    for (c, wi) in p.contacts.iter().zip(w) {
        dynamics::frame_jacobian(model, &data, c.frame, Reference::Local, &mut jac);
        for col in 0..nv {
            out[col] += (0..6).map(|r| jac[6 * col + r] * wi[r]).sum::<f64>();
        }
    }
    out
}

fn setup() -> (Program, Vec<f64>, Vec<f64>) {
    let p = common::compile_example("talos_position");
    let q = Robot::Talos.standing(&p.model);
    let v = vec![0.0; p.model.nv()];
    (p, q, v)
}

/// Eq. 4 at rest: with the feet measuring the rest wrenches and a CoM target 2 cm aside, the
/// commanded wrenches change (the QP moves load), but their net wrench on the base does not,
/// and the torque the command implies is `τ^a − J_aᵀ Δw` (quasi-static `τ^a`).
#[test]
fn eq4_net_base_wrench_unchanged_and_torque_follows_the_wrench_change() {
    let (p, q, v) = setup();
    let wa = rest_wrenches(&q);
    let mut c = Controller::new(&p).unwrap();
    let mut cmd = c.command();
    let names = ["left_foot", "right_foot", "right_hand"];
    for (i, n) in names.iter().enumerate().take(2) {
        c.set_measured_wrench(c.contact(n).unwrap(), &wa[i])
            .unwrap();
    }
    c.step(&q, &v, &mut cmd).unwrap();
    let com = c.task("com").unwrap();
    let c0 = c.reference(com).position().unwrap();
    c.set_reference(
        com,
        Target::Position(Position([c0[0], c0[1] + 0.02, c0[2]])),
        &[0.0; 3],
        &[0.0; 3],
    )
    .unwrap();
    let mut worst_base: f64 = 0.0;
    let mut moved: f64 = 0.0;
    let mut worst_tau: f64 = 0.0;
    for _ in 0..50 {
        // The tick is assembled at the commanded configuration q^c, not at the measured q.
        let qc = c.position_report().unwrap().configuration.to_vec();
        c.step(&q, &v, &mut cmd).unwrap();
        let wc: Vec<[f64; 6]> = names
            .iter()
            .map(|n| c.contact_wrench(c.contact(n).unwrap(), &cmd))
            .collect();
        let dw: Vec<[f64; 6]> = wc
            .iter()
            .zip(wa.iter().chain(std::iter::once(&[0.0; 6])))
            .map(|(a, b)| std::array::from_fn(|k| a[k] - b[k]))
            .collect();
        let jw = generalized_force(&p, &qc, &dw);
        worst_base = jw[..6].iter().fold(worst_base, |m, x| m.max(x.abs()));
        moved = moved.max(dw.iter().flatten().fold(0.0, |m: f64, x| m.max(x.abs())));
        // τ^c = g_a − Σ J_aᵀ w^c (quasi-static τ^a = g_a − Σ J_aᵀ w^a plus Δτ = −J_aᵀ Δw).
        let model = &p.model;
        let mut data = Data::new(model);
        dynamics::compute_all(model, &mut data, &qc, &v);
        let jwc = generalized_force(&p, &qc, &wc);
        for j in 0..model.nj() {
            let want = data.gravity[6 + j] - jwc[6 + j];
            worst_tau = worst_tau.max((cmd.tau()[j] - want).abs());
        }
    }
    assert!(
        moved > 1.0,
        "the commanded wrenches did not move: {moved} N"
    );
    assert!(
        worst_base < 1e-9,
        "net base wrench changed by {worst_base:e}"
    );
    assert!(
        worst_tau < 1e-9,
        "torque off the wrench change by {worst_tau:e}"
    );
    eprintln!(
        "eq. 4: |J_fbᵀ Δw| ≤ {worst_base:.2e} with |Δw| up to {moved:.1}; τ error {worst_tau:.2e}"
    );
}

/// Eq. 18: the left sole measuring its CoP at 95 % of its half-length toward the toe becomes a
/// line contact; the command then puts its CoP on the line at the threshold toward the toe
/// (`n_y + θ d_x f_z = 0`, θ = 0.9) and turns the sole heel-down; back at the centre, it is flat
/// again.
#[test]
fn line_contact_switch_statics_and_recovery() {
    let (p, q, v) = setup();
    let wa = rest_wrenches(&q);
    let mut c = Controller::new(&p).unwrap();
    let mut cmd = c.command();
    let (left, right) = (
        c.contact("left_foot").unwrap(),
        c.contact("right_foot").unwrap(),
    );
    let fz = wa[0][2];
    let mut toe = wa[0];
    toe[4] = -0.095 * fz;
    c.set_measured_wrench(left, &toe).unwrap();
    c.set_measured_wrench(right, &wa[1]).unwrap();
    c.step(&q, &v, &mut cmd).unwrap();
    assert_eq!(c.position_report().unwrap().line[0], [1, 0]);
    let w = c.contact_wrench(left, &cmd);
    assert!(
        (w[4] + 0.9 * 0.1 * w[2]).abs() < 1e-6,
        "CoP not on the toe line: {w:?}"
    );
    // The sole's commanded rotation rate about y is toward heel-down.
    let model = &p.model;
    let mut data = Data::new(model);
    dynamics::compute_all(model, &mut data, &q, &v);
    let nv = model.nv();
    let mut jac = vec![0.0; 6 * nv];
    dynamics::frame_jacobian(
        model,
        &data,
        p.contacts[0].frame,
        Reference::Local,
        &mut jac,
    );
    let wy: f64 = (0..nv).map(|col| jac[6 * col + 4] * cmd.vdot()[col]).sum();
    assert!(wy < 0.0, "sole rotation rate about y {wy}");
    eprintln!("line contact: sole ω_y = {wy:.4} rad/s (target −0.1)");
    c.set_measured_wrench(left, &wa[0]).unwrap();
    c.step(&q, &v, &mut cmd).unwrap();
    assert_eq!(c.position_report().unwrap().line[0], [0, 0]);
}

/// Eq. 23: the hand contact switched on while measuring nothing approaches: no force, and its
/// frame moves along its −z; once it measures the threshold it is a contact.
#[test]
fn approach_rule_moves_the_hand_until_it_touches() {
    let (p, q, v) = setup();
    let wa = rest_wrenches(&q);
    let mut c = Controller::new(&p).unwrap();
    let mut cmd = c.command();
    let (left, right, hand) = (
        c.contact("left_foot").unwrap(),
        c.contact("right_foot").unwrap(),
        c.contact("right_hand").unwrap(),
    );
    c.set_measured_wrench(left, &wa[0]).unwrap();
    c.set_measured_wrench(right, &wa[1]).unwrap();
    c.set_measured_wrench(hand, &[0.0; 3]).unwrap();
    c.set_contact_active(hand, true).unwrap();
    c.step(&q, &v, &mut cmd).unwrap();
    assert!(c.position_report().unwrap().approaching[2]);
    assert!(c.contact_forces(hand, &cmd).iter().all(|f| f.abs() < 1e-9));
    let model = &p.model;
    let mut data = Data::new(model);
    dynamics::compute_all(model, &mut data, &q, &v);
    let nv = model.nv();
    let mut jac = vec![0.0; 6 * nv];
    dynamics::frame_jacobian(
        model,
        &data,
        p.contacts[2].frame,
        Reference::Local,
        &mut jac,
    );
    let vel: Vec<f64> = (0..3)
        .map(|r| (0..nv).map(|col| jac[6 * col + r] * cmd.vdot()[col]).sum())
        .collect();
    eprintln!("approach: hand velocity {vel:?} (target [0, 0, -0.05])");
    assert!((vel[2] + 0.05).abs() < 0.005, "{vel:?}");
    assert!(vel[0].abs() < 0.005 && vel[1].abs() < 0.005, "{vel:?}");
    c.set_measured_wrench(hand, &[0.0, 0.0, 15.0]).unwrap();
    c.step(&q, &v, &mut cmd).unwrap();
    assert!(!c.position_report().unwrap().approaching[2]);
}

/// A failing tick keeps the last commanded angles; the first tick's command starts from the
/// measured joints.
#[test]
fn safe_command_holds_the_last_angles() {
    let (p, q, v) = setup();
    let mut c = Controller::new(&p).unwrap();
    let mut cmd = c.command();
    c.step(&q, &v, &mut cmd).unwrap();
    let held = cmd.q().to_vec();
    let mut bad = q.clone();
    bad[10] = f64::NAN;
    assert!(c.step(&bad, &v, &mut cmd).is_err());
    assert!(cmd.is_safe());
    assert_eq!(cmd.q(), &held[..]);
    // An impossible force bound: the QP fails, the angles are held.
    let left = c.contact("left_foot").unwrap();
    c.set_contact_force_bounds(left, 1e5, 2e5).unwrap();
    assert!(c.step(&q, &v, &mut cmd).is_err());
    assert!(cmd.is_safe());
    assert_eq!(cmd.q(), &held[..]);
    let nj = p.model.nj();
    let from_q: Vec<f64> = (0..nj).map(|j| q[p.model.joint_q_index(j)]).collect();
    let dmax = held
        .iter()
        .zip(&from_q)
        .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(
        dmax < 1e-3,
        "first command {dmax} rad from the measured joints"
    );
}

/// Eq. 4 with measured wrenches the cones cannot carry (the soles measuring a tangential force
/// of 1.5 μ f_z and a CoP 1.3 times past the sole's side edge, as a robot rolling onto its edges or a
/// foot larger than the controller's sole measure): each is moved into its cone first
/// (`redistribution::carried`), so the QP stays feasible without the `n_b` fallback, and the
/// commanded wrenches respect the cones.
#[test]
fn measured_wrenches_outside_the_cones_are_carried_into_them() {
    let p = common::compile_example("talos_balance_position");
    let q = Robot::Talos.standing(&p.model);
    let v = vec![0.0; p.model.nv()];
    let wa = rest_wrenches_of(&p, &q);
    let mut c = Controller::new(&p).unwrap();
    let mut cmd = c.command();
    let (mu, hy) = (0.3, 0.065);
    for (i, name) in ["left_foot", "right_foot"].iter().enumerate() {
        let mut w = wa[i];
        w[1] = 1.5 * mu * w[2];
        w[3] = 1.3 * hy * w[2];
        c.set_measured_wrench(c.contact(name).unwrap(), &w).unwrap();
    }
    for _ in 0..20 {
        c.step(&q, &v, &mut cmd).unwrap();
    }
    assert_eq!(c.position_report().unwrap().net_fallbacks, 0);
    for name in ["left_foot", "right_foot"] {
        let w = c.contact_wrench(c.contact(name).unwrap(), &cmd);
        assert!(w[1].abs() <= mu * w[2] + 1e-6, "{name}: friction {w:?}");
        assert!(w[3].abs() <= hy * w[2] + 1e-6, "{name}: CoP {w:?}");
    }
}

/// Torque limits (6) where the command cannot move the torque: `τ^c = τ^a` on a joint no active
/// contact's wrench reaches. A measured arm torque 50 % past its limit (a saturated servo, a
/// transient) leaves the tick solvable, with that joint's implied torque the measured one,
/// while a leg joint's limit still binds: the same measurement on a knee fails the tick.
#[test]
fn torque_limits_bind_only_where_the_command_moves_the_torque() {
    let (p, q, v) = setup();
    let model = &p.model;
    let nj = model.nj();
    let joint = |name: &str| (0..nj).find(|&j| model.joint(j).name == name).unwrap();
    let (arm, knee) = (joint("arm_left_5_joint"), joint("leg_left_4_joint"));
    let wa = rest_wrenches(&q);
    // The quasi-static torques of the rest wrenches: what the servos of a still robot carry.
    let mut data = Data::new(model);
    dynamics::compute_all(model, &mut data, &q, &v);
    let jw = generalized_force(&p, &q, &wa);
    let rest: Vec<f64> = (0..nj).map(|j| data.gravity[6 + j] - jw[6 + j]).collect();
    let run = |j: usize| {
        let mut c = Controller::new(&p).unwrap();
        let mut cmd = c.command();
        for (i, n) in ["left_foot", "right_foot"].iter().enumerate() {
            c.set_measured_wrench(c.contact(n).unwrap(), &wa[i])
                .unwrap();
        }
        let mut tau = rest.clone();
        tau[j] = 1.5 * p.limits.torque_upper[j];
        c.set_measured_torques(&tau).unwrap();
        let r = c.step(&q, &v, &mut cmd).map(|_| cmd.tau()[j]);
        (r, tau[j])
    };
    let (arm_tau, measured) = run(arm);
    let arm_tau = arm_tau.expect("an arm torque past its limit fails the tick");
    assert!(
        (arm_tau - measured).abs() < 1e-9,
        "arm: τ^c {arm_tau} against τ^a {measured}"
    );
    // A knee the feet's wrenches reach keeps its limit: 150 % of it cannot be redistributed
    // within the cones, so the tick fails (the safe command holds the angles).
    let (knee_tau, _) = run(knee);
    assert!(
        knee_tau.is_err(),
        "a knee torque past its limit was accepted: {knee_tau:?}"
    );
}

/// A measured wrench on a contact the QP does not see (the hand touching before its contact is
/// switched on) is left out of eq. 4: the feet's commanded wrenches are those of the same tick
/// without it.
#[test]
fn a_released_contacts_measured_wrench_is_not_redistributed() {
    let (p, q, v) = setup();
    let wa = rest_wrenches(&q);
    let feet = |hand: Option<[f64; 3]>| {
        let mut c = Controller::new(&p).unwrap();
        let mut cmd = c.command();
        for (i, n) in ["left_foot", "right_foot"].iter().enumerate() {
            c.set_measured_wrench(c.contact(n).unwrap(), &wa[i])
                .unwrap();
        }
        if let Some(f) = hand {
            c.set_measured_wrench(c.contact("right_hand").unwrap(), &f)
                .unwrap();
        }
        c.step(&q, &v, &mut cmd).unwrap();
        ["left_foot", "right_foot"].map(|n| c.contact_wrench(c.contact(n).unwrap(), &cmd))
    };
    let without = feet(None);
    let with = feet(Some([5.0, -3.0, 40.0]));
    let diff = without
        .iter()
        .flatten()
        .zip(with.iter().flatten())
        .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(diff < 1e-9, "the feet's command moved by {diff:e} N");
}
