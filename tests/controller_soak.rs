//! Fault soak: many ticks on TALOS with injected faults — NaN/inf in the state, references out
//! of reach, a contact lost mid-stance, a level made infeasible, torque limits too tight. Never a
//! panic, never a non-finite or limit-violating command reported as success, every failure with
//! the safe command. `WBC_SOAK_TICKS` sets the count (default 100,000; the issue note reports
//! 1,000,000).

#![allow(clippy::needless_range_loop)]

mod common;

use common::compile_example;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use wbc_compiler::robots::Robot;
use wbc_runtime::configuration::integrate;
use wbc_runtime::controller::{Controller, Position, StepError, Target};

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Fault {
    None,
    NanState,
    InfState,
    ReferenceOutOfReach,
    ContactLost,
    Infeasible,
    TightTorque,
}

#[test]
fn fault_soak() {
    let ticks: usize = std::env::var("WBC_SOAK_TICKS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(100_000);
    let robot = Robot::Talos;
    let p = compile_example("talos_tick");
    let nj = p.model.nj();
    let q0 = robot.standing(&p.model);
    let (mut q, mut v) = (q0.clone(), vec![0.0; p.model.nv()]);
    let mut qn = q.clone();
    let mut c = Controller::new(&p).unwrap();
    let mut cmd = c.command();
    let com = c.task("com").unwrap();
    let right = c.contact("right_foot").unwrap();
    c.step(&q, &v, &mut cmd).unwrap();
    let c0: [f64; 3] = c.reference(com).position().unwrap();
    let mut rng = StdRng::seed_from_u64(99);
    let mut counts = std::collections::BTreeMap::<Fault, [usize; 2]>::new();
    let (mut lo, mut hi) = (p.limits.torque_lower.clone(), p.limits.torque_upper.clone());
    let mut fault = Fault::None;
    let mut fault_left = 0;
    for i in 0..ticks {
        // Faults last 1–50 ticks; then everything is restored.
        if fault_left == 0 {
            if fault != Fault::None {
                c.set_contact_active(right, true).unwrap();
                c.set_reference(com, Target::Position(Position(c0)), &[0.0; 3], &[0.0; 3])
                    .unwrap();
                lo.copy_from_slice(&p.limits.torque_lower);
                hi.copy_from_slice(&p.limits.torque_upper);
                for j in 0..nj {
                    c.set_torque_limits(c.joint(&p.model.joint(j).name).unwrap(), lo[j], hi[j])
                        .unwrap();
                }
            }
            fault = if rng.random_bool(0.05) {
                match rng.random_range(0..6) {
                    0 => Fault::NanState,
                    1 => Fault::InfState,
                    2 => Fault::ReferenceOutOfReach,
                    3 => Fault::ContactLost,
                    4 => Fault::Infeasible,
                    _ => Fault::TightTorque,
                }
            } else {
                Fault::None
            };
            fault_left = rng.random_range(1..50);
            match fault {
                Fault::ReferenceOutOfReach => {
                    let far = [c0[0] + 5.0, c0[1] - 3.0, c0[2] + 2.0];
                    c.set_reference(com, Target::Position(Position(far)), &[0.0; 3], &[0.0; 3])
                        .unwrap();
                }
                Fault::ContactLost => c.set_contact_active(right, false).unwrap(),
                Fault::Infeasible | Fault::TightTorque => {
                    let s = if fault == Fault::Infeasible {
                        0.0
                    } else {
                        0.05
                    };
                    for j in 0..nj {
                        lo[j] = p.limits.torque_lower[j] * s;
                        hi[j] = p.limits.torque_upper[j] * s;
                        c.set_torque_limits(c.joint(&p.model.joint(j).name).unwrap(), lo[j], hi[j])
                            .unwrap();
                    }
                }
                _ => {}
            }
        }
        fault_left -= 1;
        let mut qs = q.clone();
        match fault {
            Fault::NanState => qs[7 + rng.random_range(0..nj)] = f64::NAN,
            Fault::InfState => {
                let k = rng.random_range(0..v.len());
                v[k] = f64::INFINITY;
            }
            _ => {}
        }
        let r = c.step(&qs, &v, &mut cmd);
        let e = counts.entry(fault).or_default();
        // The command is finite and within the limits in force, success or not.
        assert!(
            cmd.tau().iter().all(|t| t.is_finite()),
            "tick {i}: non-finite torque"
        );
        for j in 0..nj {
            assert!(
                cmd.tau()[j] >= lo[j] - 1e-6 && cmd.tau()[j] <= hi[j] + 1e-6,
                "tick {i} {fault:?}: τ[{j}] = {} outside [{}, {}]",
                cmd.tau()[j],
                lo[j],
                hi[j]
            );
        }
        match r {
            Ok(_) => {
                e[0] += 1;
                assert!(!cmd.is_safe());
                assert!(!matches!(fault, Fault::NanState | Fault::InfState));
            }
            Err(err) => {
                e[1] += 1;
                assert!(cmd.is_safe(), "tick {i}: failure without the safe command");
                if matches!(fault, Fault::NanState | Fault::InfState) {
                    assert!(matches!(err, StepError::NonFiniteState { .. }), "{err:?}");
                }
                if !c.describe(&err).contains(' ') {
                    panic!("undescribed error {err:?}");
                }
            }
        }
        if fault == Fault::InfState {
            v.iter_mut().for_each(|x| {
                if !x.is_finite() {
                    *x = 0.0
                }
            });
        }
        // Plant: the controller's own model; reset to standing when it wandered off.
        if !cmd.is_safe() {
            for (vi, ai) in v.iter_mut().zip(cmd.vdot()) {
                *vi += ai * p.dt;
            }
        } else {
            v.fill(0.0);
        }
        integrate(&p.model, &q, &v, p.dt, &mut qn);
        q.copy_from_slice(&qn);
        if i % 2000 == 0 || v.iter().any(|x| x.abs() > 50.0) || (q[2] - q0[2]).abs() > 0.3 {
            q.copy_from_slice(&q0);
            v.fill(0.0);
        }
    }
    println!("fault soak, {ticks} ticks: fault → [succeeded, failed with the safe command]");
    for (f, [ok, err]) in &counts {
        println!("  {f:?}: {ok} ok, {err} failed");
    }
    assert!(counts.get(&Fault::NanState).is_some_and(|c| c[1] > 0));
}
