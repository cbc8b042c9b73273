//! Contact states: hysteresis of the normal-force thresholds, and a swinging foot that is
//! released (it tells the base nothing while it moves) and re-acquired where it touches down.

mod common;

use common::{base_rot, compile_example, feet};
use wbc_compiler::robots::Robot;
use wbc_estimator::{Estimator, EstimatorConfig, Measurement};
use wbc_runtime::dynamics::{self, Data};
use wbc_runtime::spatial::{log3, V3};

#[test]
fn contact_states_follow_the_force_with_hysteresis() {
    let program = compile_example("talos_balance");
    let model = &program.model;
    let q0 = Robot::Talos.standing(model);
    let config = EstimatorConfig::default(); // on above 50 N, off below 20 N
    let mut est = Estimator::new(model, &feet(&program), None, config).unwrap();
    est.reset(&q0, &vec![0.0; model.nv()]).unwrap();
    assert_eq!(
        est.contacts(),
        &[true, true],
        "reset puts every foot in contact"
    );
    let (mut q, mut v) = (vec![0.0; model.nq()], vec![0.0; model.nv()]);
    let jv = vec![0.0; model.nj()];
    let mut step = |right: f64| {
        let force = [460.0, right];
        let m = Measurement {
            joint_q: &q0[7..],
            joint_v: &jv,
            gyro: [0.0; 3],
            accel: [0.0, 0.0, 9.81],
            foot_force: &force,
        };
        est.update(&m, 1e-3, &mut q, &mut v).unwrap();
        est.contacts()[1]
    };
    let sequence = [
        (30.0, true),  // between the thresholds: stays on
        (20.0, true),  // at contact_off: not below it
        (19.9, false), // below contact_off: off
        (30.0, false), // between: stays off
        (50.0, false), // at contact_on: not above it
        (50.1, true),  // above contact_on: on
        (21.0, true),
        (-5.0, false), // a negative (noisy) reading is below
        (1e4, true),
    ];
    for (k, (f, expected)) in sequence.into_iter().enumerate() {
        assert_eq!(step(f), expected, "step {k}: force {f} N");
    }
}

/// TALOS stands still on its left foot; its right foot leaves contact, the right leg swings
/// (the foot moves ~10 cm in the world) and touches down elsewhere. Returns the largest base
/// position (m) and orientation (deg) errors, and the error of the right foot's estimate at the
/// end (m).
fn swing(release: bool) -> (f64, f64, f64) {
    let program = compile_example("talos_balance");
    let model = &program.model;
    let feet = feet(&program);
    let q0 = Robot::Talos.standing(model);
    let mut est = Estimator::new(model, &feet, None, EstimatorConfig::default()).unwrap();
    est.reset(&q0, &vec![0.0; model.nv()]).unwrap();
    let (mut q, mut v) = (vec![0.0; model.nq()], vec![0.0; model.nv()]);
    let jv = vec![0.0; model.nj()];
    let hip = model.joint_index("leg_right_3_joint").unwrap();
    let knee = model.joint_index("leg_right_4_joint").unwrap();
    let dt = 1e-3;
    let mut jq = q0[7..].to_vec();
    let (mut pos_err, mut rot_err): (f64, f64) = (0.0, 0.0);
    for k in 0..3000 {
        let t = k as f64 * dt;
        // 0–0.5 s both feet down; 0.5–1.5 s the right leg swings to a new posture (smooth
        // ramp); 1.5–3 s it is down again there.
        let s = ((t - 0.5) / 1.0).clamp(0.0, 1.0);
        let ramp = 0.5 - 0.5 * (std::f64::consts::PI * s).cos();
        jq[hip] = q0[7 + hip] - 0.25 * ramp;
        jq[knee] = q0[7 + knee] + 0.2 * ramp;
        let swinging = (0.5..1.5).contains(&t);
        let force = [460.0, if swinging && release { 0.0 } else { 460.0 }];
        let m = Measurement {
            joint_q: &jq,
            joint_v: &jv,
            gyro: [0.0; 3],
            accel: [0.0, 0.0, 9.81],
            foot_force: &force,
        };
        est.update(&m, dt, &mut q, &mut v).unwrap();
        if release {
            assert_eq!(est.contacts()[1], !swinging, "t = {t}");
        }
        pos_err = pos_err.max((V3::new(q[0], q[1], q[2]) - V3::new(q0[0], q0[1], q0[2])).norm());
        let e = log3(&(base_rot(&q).transpose() * base_rot(&q0)));
        rot_err = rot_err.max(e.norm().to_degrees());
    }
    // Where the right foot really is now: kinematics at the true (unchanged) base.
    let mut qt = q0.clone();
    qt[7..].copy_from_slice(&jq);
    let mut data = Data::new(model);
    dynamics::forward_placements(model, &mut data, &qt);
    let truth = dynamics::frame_placement(model, &data, feet[1]).trans;
    let moved = (truth - model.frame_placement_at(&q0, feet[1]).trans).norm();
    assert!(moved > 0.05, "the swing foot moved only {moved} m");
    let p = est.foot_position(1).unwrap();
    let foot_err = (V3::new(p[0], p[1], p[2]) - truth).norm();
    eprintln!(
        "release {release}: base position error {pos_err:.2e} m, orientation {rot_err:.2e} deg, \
         foot moved {moved:.3} m, foot estimate error {foot_err:.2e} m"
    );
    (pos_err, rot_err, foot_err)
}

#[test]
fn a_released_foot_swings_without_moving_the_base_and_is_reacquired() {
    let (pos, rot, foot) = swing(true);
    assert!(pos < 1e-3, "base moved {pos} m");
    assert!(rot < 0.05, "base rotated {rot} deg");
    assert!(foot < 1e-3, "foot re-acquired {foot} m away");
    // The same motion with the foot kept in contact drags the base: the release is what the
    // first run measures.
    let (pos, _, _) = swing(false);
    assert!(
        pos > 5e-3,
        "a foot held in contact moved the base only {pos} m"
    );
}
