//! The IMU side: an IMU frame offset from the base origin (G1's `imu_in_pelvis`), and constant
//! gyro and accelerometer biases that the filter estimates.

mod common;

use common::{base_rot, Trajectory};
use wbc_compiler::robots::Robot;
use wbc_estimator::{Estimator, EstimatorConfig, Measurement};
use wbc_runtime::spatial::{log3, M3, V3};

/// Runs `est` on `tr` for `seconds` (1 kHz, noise-free encoders) with the IMU readings of
/// `imu(tr, t)`; returns the largest orientation error (deg), velocity RMS (m/s), largest
/// position error (m) and largest tilt (roll/pitch) error (deg), from `settle` s on.
fn run(
    tr: &mut Trajectory,
    est: &mut Estimator,
    seconds: f64,
    settle: f64,
    imu: impl Fn(&Trajectory, f64) -> ([f64; 3], [f64; 3]),
) -> (f64, f64, f64, f64) {
    let dt = 1e-3;
    let model = tr.model.clone();
    let (mut q, mut v) = (vec![0.0; model.nq()], vec![0.0; model.nv()]);
    let force = [300.0, 300.0];
    let (mut rot, mut sv, mut pos, mut tilt): (f64, f64, f64, f64) = (0.0, 0.0, 0.0, 0.0);
    let steps = (seconds / dt).round() as usize;
    for k in 1..=steps {
        let t = k as f64 * dt;
        tr.set_time(t, Some(dt));
        let (gyro, accel) = imu(tr, t);
        let m = Measurement {
            joint_q: &tr.q[7..],
            joint_v: &tr.v[6..],
            gyro,
            accel,
            foot_force: &force,
        };
        est.update(&m, dt, &mut q, &mut v).unwrap();
        if t < settle {
            continue;
        }
        let e = log3(&(base_rot(&q).transpose() * tr.base.rot));
        rot = rot.max(e.norm().to_degrees());
        let up = V3::z();
        let t = (base_rot(&q).transpose() * up).angle(&(tr.base.rot.transpose() * up));
        tilt = tilt.max(t.to_degrees());
        sv += (V3::new(v[0], v[1], v[2]) - V3::new(tr.v[0], tr.v[1], tr.v[2])).norm_squared();
        pos = pos.max((V3::new(q[0], q[1], q[2]) - tr.base.pos).norm());
    }
    let counted = steps - (settle / dt).round() as usize + 1;
    (rot, (sv / counted as f64).sqrt(), pos, tilt)
}

#[test]
fn an_imu_offset_from_the_base_is_accounted_for() {
    let mut tr = Trajectory::new(Robot::G1, "g1_balance", 0.5);
    let model = tr.model.clone();
    let imu = model.frame_index("imu_in_pelvis").expect("G1 IMU frame");
    assert_eq!(model.frames[imu].body, 0, "imu_in_pelvis is on the pelvis");
    let x = model.frames[imu].placement;
    assert!(x.trans.norm() > 0.02, "offset {:?}", x.trans);
    let (r_bi, p): (M3, V3) = (x.rot, x.trans);
    // Readings of an IMU at `p` with axes `r_bi`: ω in its axes; the specific force of its
    // point, tangential and centripetal terms included (the filter leaves out the former).
    let reading = move |tr: &Trajectory, t: f64| {
        let b = tr.motion.sample(t);
        let h = 1e-5;
        let wdot = (tr.motion.sample(t + h).omega - tr.motion.sample(t - h).omega) / (2.0 * h);
        let f = b.rot.transpose() * (b.acc - tr.model.gravity)
            + wdot.cross(&p)
            + b.omega.cross(&b.omega.cross(&p));
        let (w, f) = (r_bi.transpose() * b.omega, r_bi.transpose() * f);
        ([w.x, w.y, w.z], [f.x, f.y, f.z])
    };
    let config = EstimatorConfig::default();
    let q0 = tr.q.clone();
    let v0 = tr.v.clone();
    let mut est = Estimator::new(&model, &tr.feet, Some(imu), config).unwrap();
    est.reset(&q0, &v0).unwrap();
    let with = run(&mut tr, &mut est, 5.0, 0.0, reading);
    // The same readings taken as if the IMU were at the base origin with the base's axes.
    let mut tr = Trajectory::new(Robot::G1, "g1_balance", 0.5);
    let mut est = Estimator::new(&model, &tr.feet, None, config).unwrap();
    est.reset(&q0, &v0).unwrap();
    let without = run(&mut tr, &mut est, 5.0, 0.0, reading);
    eprintln!(
        "IMU offset {:?} m: with the frame {with:?}, ignored {without:?} (deg, m/s, m)",
        p.as_slice()
    );
    // Measured: 0.0092 deg, 0.19 mm/s RMS, 0.13 mm with the frame; 0.40 deg, 6.7 mm/s, 5.5 mm
    // ignoring it.
    assert!(with.0 < 0.03 && with.1 < 1e-3 && with.2 < 1e-3, "{with:?}");
    assert!(
        without.0 > 5.0 * with.0 || without.1 > 5.0 * with.1,
        "{without:?}"
    );
}

#[test]
fn constant_imu_biases_are_estimated() {
    let mut tr = Trajectory::talos(1.0);
    let model = tr.model.clone();
    let bg = V3::new(0.01, -0.02, 0.005);
    let ba = V3::new(0.1, -0.05, 0.08);
    let mut est = Estimator::new(&model, &tr.feet, None, EstimatorConfig::default()).unwrap();
    est.reset(&tr.q.clone(), &tr.v.clone()).unwrap();
    let (rot, vel, pos, tilt) = run(&mut tr, &mut est, 10.0, 5.0, |tr, t| {
        let (w, f) = tr.imu_at(t);
        (
            [w[0] + bg.x, w[1] + bg.y, w[2] + bg.z],
            [f[0] + ba.x, f[1] + ba.y, f[2] + ba.z],
        )
    });
    let bg_hat = V3::from(est.gyro_bias());
    let ba_hat = V3::from(est.accel_bias());
    eprintln!(
        "biases: gyro {:?} (true {:?}), accel {:?} (true {:?}); errors over the last 5 s \
         {rot:.3} deg (tilt {tilt:.3} deg), {vel:.2e} m/s RMS, {pos:.2e} m",
        bg_hat.as_slice(),
        bg.as_slice(),
        ba_hat.as_slice(),
        ba.as_slice()
    );
    // The horizontal gyro bias shows in the tilt at once; the vertical one only through the
    // two feet's fixed yaw, slowly (foot random walk), and until it has converged the heading
    // drifts: yaw is not observable, so the whole orientation error is not bounded by 0.5° here,
    // the tilt is, once the motion has told the accelerometer bias from a tilt (both read as a
    // horizontal specific force at first: 0.1 m/s² is 0.58°).
    assert!((bg_hat.xy() - bg.xy()).norm() < 5e-4, "{bg_hat:?}");
    assert!((bg_hat.z - bg.z).abs() < 3e-3, "{bg_hat:?}");
    assert!((ba_hat - ba).norm() < 3e-2, "{ba_hat:?}");
    assert!(tilt < 0.5 && vel < 0.02, "{tilt} deg, {vel} m/s");
}
