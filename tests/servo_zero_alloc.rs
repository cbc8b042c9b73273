//! `Controller::servo_targets`: zero allocations of `step` + `servo_targets` over 5,000 TALOS
//! ticks (a CoM sway, one deliberately infeasible tick), targets consistent with the solution's
//! `v̇`, the hold on a safe command, and errors instead of panics on wrong buffers.

#![allow(clippy::needless_range_loop)]

mod common;

use common::alloc::allocations;
use common::compile_example;
use wbc_compiler::robots::Robot;
use wbc_runtime::controller::{Controller, SetError};

#[global_allocator]
static GLOBAL: common::alloc::Counting = common::alloc::Counting;

#[test]
fn step_and_servo_targets_allocate_nothing_and_follow_vdot() {
    let p = compile_example("talos_tick");
    let model = &p.model;
    let (nj, dt) = (model.nj(), p.dt);
    let q0 = Robot::Talos.standing(model);
    let mut q = q0.clone();
    let mut v = vec![0.0; model.nv()];
    let mut qn = q.clone();
    let mut c = Controller::new(&p).unwrap();
    let mut cmd = c.command();
    let com = c.task("com").unwrap();
    c.step(&q, &v, &mut cmd).unwrap();
    let c0: [f64; 3] = c.reference(com).position().unwrap();
    let (mut q_d, mut v_d) = (vec![0.0; nj], vec![0.0; nj]);
    let (mut checked, mut safe) = (0, 0);
    let before = allocations();
    for i in 0..5_000 {
        common::sway_com(&mut c, com, c0, 0.04, i as f64 * dt);
        if i == 3000 {
            for j in 0..nj {
                let h = c.joint(&model.joint(j).name).unwrap();
                c.set_torque_limits(h, 0.0, 0.0).unwrap();
            }
        }
        if i == 3001 {
            for j in 0..nj {
                let h = c.joint(&model.joint(j).name).unwrap();
                c.set_torque_limits(h, p.limits.torque_lower[j], p.limits.torque_upper[j])
                    .unwrap();
            }
        }
        let _ = c.step(&q, &v, &mut cmd);
        c.servo_targets(&q, &v, &cmd, &mut q_d, &mut v_d).unwrap();
        for k in 0..nj {
            let (iq, iv) = (model.joint_q_index(k), model.joint_v_index(k));
            if cmd.is_safe() {
                assert_eq!((q_d[k], v_d[k]), (q[iq], 0.0));
            } else {
                let a = cmd.vdot()[iv];
                // Constant acceleration over one period, from the measured state.
                assert!((v_d[k] - (v[iv] + a * dt)).abs() < 1e-12);
                assert!((q_d[k] - (q[iq] + v[iv] * dt + 0.5 * a * dt * dt)).abs() < 1e-12);
                // Consistent with v̇: the target velocity change over dt is v̇, and the target
                // position lies at the mean of the two velocities times dt.
                assert!(((v_d[k] - v[iv]) / dt - a).abs() < 1e-6 * (1.0 + a.abs()));
                assert!(((q_d[k] - q[iq]) - 0.5 * (v[iv] + v_d[k]) * dt).abs() < 1e-12);
            }
        }
        if cmd.is_safe() {
            safe += 1;
        } else {
            checked += 1;
        }
        common::euler_plant(model, &cmd, dt, &mut q, &mut v, &mut qn);
        if i % 1000 == 999 {
            q.copy_from_slice(&q0);
            v.fill(0.0);
        }
    }
    let allocs = allocations() - before;
    println!("{checked} solved ticks checked, {safe} safe, {allocs} allocations");
    assert!(safe >= 1, "the infeasible tick must give the safe command");
    assert!(checked >= 4_900);
    assert_eq!(
        allocs, 0,
        "allocations in 5,000 ticks of step + servo_targets"
    );
}

#[test]
fn wrong_buffers_are_errors() {
    let p = compile_example("talos_tick");
    let model = &p.model;
    let nj = model.nj();
    let q = Robot::Talos.standing(model);
    let v = vec![0.0; model.nv()];
    let mut c = Controller::new(&p).unwrap();
    let mut cmd = c.command();
    c.step(&q, &v, &mut cmd).unwrap();
    let (mut q_d, mut v_d) = (vec![0.0; nj], vec![0.0; nj]);
    let mut short = vec![0.0; nj - 1];
    assert_eq!(
        c.servo_targets(&q, &v, &cmd, &mut short, &mut v_d),
        Err(SetError::Length {
            expected: nj,
            got: nj - 1
        })
    );
    assert_eq!(
        c.servo_targets(&q, &v, &cmd, &mut q_d, &mut short),
        Err(SetError::Length {
            expected: nj,
            got: nj - 1
        })
    );
    assert!(matches!(
        c.servo_targets(&q[1..], &v, &cmd, &mut q_d, &mut v_d),
        Err(SetError::Length { .. })
    ));
    let mut bad = v.clone();
    bad[3] = f64::NAN;
    assert_eq!(
        c.servo_targets(&q, &bad, &cmd, &mut q_d, &mut v_d),
        Err(SetError::NonFinite)
    );
    let other = Controller::new(&p).unwrap();
    assert_eq!(
        c.servo_targets(&q, &v, &other.command(), &mut q_d, &mut v_d),
        Err(SetError::ForeignHandle)
    );
}
