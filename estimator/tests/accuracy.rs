//! Accuracy on a synthetic, physically consistent trajectory: TALOS standing with both feet fixed
//! in the world while its base moves (2–3 cm) and rotates (3–5°) on sinusoids for 10 s; legs
//! solved by Newton on the foot Jacobians at every sample, IMU readings exact from the base
//! motion, then (in the noisy run) seeded Gaussian noise on the IMU and 14-bit encoders.

mod common;

use common::{base_rot, quantise, Gauss, Trajectory};
use wbc_compiler::robots::Robot;
use wbc_estimator::{Estimator, EstimatorConfig, Measurement};
use wbc_runtime::spatial::{log3, V3};

#[derive(Debug)]
struct Stats {
    /// Largest orientation error (deg), and of its tilt (roll/pitch) part.
    max_orientation_deg: f64,
    max_tilt_deg: f64,
    /// RMS of the body-frame base velocity error (m/s) and the largest (m/s).
    vel_rms: f64,
    vel_max: f64,
    /// Base position error at the end and the largest (m).
    pos_final: f64,
    pos_max: f64,
    /// RMS of the angular-velocity output error (rad/s), against the truth at the IMU's sample.
    omega_rms: f64,
}

fn run(noise: bool, midpoint_imu: bool, seconds: f64) -> Stats {
    run_on(Trajectory::talos(1.0), noise, 7, midpoint_imu, seconds)
}

fn run_on(mut tr: Trajectory, noise: bool, seed: u64, midpoint_imu: bool, seconds: f64) -> Stats {
    let dt = 1e-3;
    let model = tr.model.clone();
    let (nq, nv, nj) = (model.nq(), model.nv(), model.nj());
    let mut est = Estimator::new(&model, &tr.feet, None, EstimatorConfig::default()).unwrap();
    est.reset(&tr.q, &tr.v).unwrap();
    let mut g = Gauss::new(seed);
    let (mut q, mut v) = (vec![0.0; nq], vec![0.0; nv]);
    let mut jq = vec![0.0; nj];
    let mut jv = vec![0.0; nj];
    let force = [460.0, 460.0];
    let steps = (seconds / dt).round() as usize;
    let mut s = Stats {
        max_orientation_deg: 0.0,
        max_tilt_deg: 0.0,
        vel_rms: 0.0,
        vel_max: 0.0,
        pos_final: 0.0,
        pos_max: 0.0,
        omega_rms: 0.0,
    };
    let (mut sv, mut sw) = (0.0, 0.0);
    for k in 1..=steps {
        let t = k as f64 * dt;
        tr.set_time(t, Some(dt));
        // At the middle of the interval the filter holds the reading over, the sample is the
        // second-order-accurate one of a constant-rate integration (E.3); a real IMU gives the
        // one at the end.
        let t_imu = if midpoint_imu { t - 0.5 * dt } else { t };
        let (mut gyro, mut accel) = tr.imu_at(t_imu);
        let omega_true = tr.motion.sample(t_imu).omega;
        for i in 0..nj {
            let x = tr.q[model.joint_q_index(i)];
            jq[i] = if noise { quantise(x, 14) } else { x };
            jv[i] = tr.v[model.joint_v_index(i)];
        }
        if noise {
            for i in 0..3 {
                gyro[i] += 0.005 * g.sample();
                accel[i] += 0.05 * g.sample();
            }
        }
        let m = Measurement {
            joint_q: &jq,
            joint_v: &jv,
            gyro,
            accel,
            foot_force: &force,
        };
        est.update(&m, dt, &mut q, &mut v).unwrap();
        assert!(q.iter().chain(&v).all(|x| x.is_finite()));
        let r_hat = base_rot(&q);
        let e = log3(&(r_hat.transpose() * tr.base.rot));
        // Tilt: the angle between the estimated and the true world-up axis in the base frame.
        let up = V3::z();
        let tilt = (r_hat.transpose() * up).angle(&(tr.base.rot.transpose() * up));
        s.max_orientation_deg = s.max_orientation_deg.max(e.norm().to_degrees());
        s.max_tilt_deg = s.max_tilt_deg.max(tilt.to_degrees());
        let dv = V3::new(v[0], v[1], v[2]) - V3::new(tr.v[0], tr.v[1], tr.v[2]);
        sv += dv.norm_squared();
        s.vel_max = s.vel_max.max(dv.norm());
        let dw = V3::new(v[3], v[4], v[5]) - omega_true;
        sw += dw.norm_squared();
        let dp = (V3::new(q[0], q[1], q[2]) - tr.base.pos).norm();
        s.pos_max = s.pos_max.max(dp);
        s.pos_final = dp;
        // Joints are the encoder readings, unchanged.
        assert_eq!(&q[model.base_nq()..], &jq[..]);
        assert_eq!(&v[model.base_nv()..], &jv[..]);
    }
    s.vel_rms = (sv / steps as f64).sqrt();
    s.omega_rms = (sw / steps as f64).sqrt();
    eprintln!(
        "noise {noise} (seed {seed}), midpoint IMU {midpoint_imu}: {s:?}, covariance trace {:.3e}",
        est.covariance_trace()
    );
    s
}

#[test]
fn exact_sensors_track_the_base_closely() {
    let s = run(false, true, 10.0);
    // Measured: 8.4e-6 deg, 3.1e-7 m/s, 1.1e-7 m, 2.8e-8 rad/s.
    assert!(s.max_orientation_deg < 1e-4, "{s:?}");
    assert!(s.vel_rms < 3e-6, "{s:?}");
    assert!(s.pos_max < 1e-6, "{s:?}");
    assert!(s.omega_rms < 3e-7, "{s:?}");
}

#[test]
fn noisy_imu_and_14_bit_encoders_stay_within_bounds() {
    let s = run(true, false, 10.0);
    // Measured (seed 7): 0.167 deg (tilt 0.055 deg, the rest yaw drift), 1.29 mm/s RMS,
    // 1.1 mm largest position error.
    assert!(s.max_orientation_deg < 0.5, "{s:?}");
    assert!(s.vel_rms < 0.02, "{s:?}");
    assert!(s.pos_max < 0.01, "{s:?}");
}

#[test]
fn exact_sensors_sampled_at_the_interval_end() {
    let s = run(false, false, 10.0);
    // Measured: 0.021 deg, 0.48 mm/s, 0.36 mm: the reading held over the interval lags the
    // motion by dt/2, which the filter partly takes for biases.
    assert!(s.max_orientation_deg < 0.05, "{s:?}");
    assert!(s.vel_rms < 2e-3, "{s:?}");
    assert!(s.pos_max < 2e-3, "{s:?}");
}

#[test]
fn noisy_runs_over_seeds_and_on_g1() {
    // Five more noise draws on TALOS, and G1 (smaller: half the motion) with the same sensors.
    let mut worst = (0.0f64, 0.0f64, 0.0f64);
    for seed in 1..=5 {
        let s = run_on(Trajectory::talos(1.0), true, seed, false, 10.0);
        worst = (
            worst.0.max(s.max_orientation_deg),
            worst.1.max(s.vel_rms),
            worst.2.max(s.pos_max),
        );
    }
    let g1 = run_on(
        Trajectory::new(Robot::G1, "g1_balance", 0.5),
        true,
        11,
        false,
        10.0,
    );
    eprintln!("TALOS worst of 5 seeds (deg, m/s RMS, m): {worst:?}; G1: {g1:?}");
    assert!(
        worst.0 < 0.5 && worst.1 < 0.02 && worst.2 < 0.01,
        "{worst:?}"
    );
    assert!(
        g1.max_orientation_deg < 0.5 && g1.vel_rms < 0.02 && g1.pos_max < 0.01,
        "{g1:?}"
    );
}
