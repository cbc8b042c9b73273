//! `Estimator::update` allocates nothing after `new` and `reset`: 10,000 updates on TALOS with
//! IMU and encoder noise, contact switches of each foot, and refused calls mixed in.

mod common;

use common::alloc::{allocations, Counting};
use common::{compile_example, feet, quantise, Gauss};
use wbc_compiler::robots::Robot;
use wbc_estimator::{Estimator, EstimatorConfig, Measurement};

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn ten_thousand_updates_allocate_nothing() {
    let program = compile_example("talos_balance");
    let model = &program.model;
    let feet = feet(&program);
    let q0 = Robot::Talos.standing(model);
    let v0 = vec![0.0; model.nv()];
    let nj = model.nj();
    let mut est = Estimator::new(model, &feet, None, EstimatorConfig::default()).unwrap();
    est.reset(&q0, &v0).unwrap();
    let mut q = vec![0.0; model.nq()];
    let mut v = vec![0.0; model.nv()];
    let mut jq = vec![0.0; nj];
    let jv = vec![0.0; nj];
    let mut force = [0.0; 2];
    let mut g = Gauss::new(3);
    let mut switches = 0;
    let mut refused = 0;
    let mut last = est.contacts().to_vec();

    let before = allocations();
    for k in 0..10_000 {
        for i in 0..nj {
            jq[i] = quantise(q0[7 + i] + 1e-3 * g.sample(), 14);
        }
        // Each foot leaves contact for 150 ms in every 500 ms, the two out of phase.
        for (i, f) in force.iter_mut().enumerate() {
            let phase = (k + 250 * i) % 500;
            *f = if phase < 150 { 5.0 } else { 460.0 } + 3.0 * g.sample();
        }
        let mut m = Measurement {
            joint_q: &jq,
            joint_v: &jv,
            gyro: [0.005 * g.sample(), 0.005 * g.sample(), 0.005 * g.sample()],
            accel: [
                0.05 * g.sample(),
                0.05 * g.sample(),
                9.81 + 0.05 * g.sample(),
            ],
            foot_force: &force,
        };
        if k % 1000 == 999 {
            m.gyro[1] = f64::NAN;
            assert!(est.update(&m, 1e-3, &mut q, &mut v).is_err());
            assert!(est.update(&m, 0.0, &mut q, &mut v).is_err());
            refused += 1;
            continue;
        }
        est.update(&m, 1e-3, &mut q, &mut v).unwrap();
        let c = est.contacts();
        switches += c.iter().zip(&last).filter(|(a, b)| a != b).count();
        last.copy_from_slice(c);
    }
    let after = allocations();
    assert_eq!(
        after - before,
        0,
        "update allocated {} times",
        after - before
    );
    // 20 cycles of 2 feet, 2 switches each (the last half cycle of one foot excepted).
    assert!(switches >= 78, "{switches} contact switches");
    assert_eq!(refused, 10);
    assert!(q.iter().chain(&v).all(|x| x.is_finite()));
    assert!(
        (q[2] - q0[2]).abs() < 0.01,
        "base height drifted: {}",
        q[2] - q0[2]
    );
}
