//! Every `EstimatorError`: refused calls leave the estimate as it was, the outputs hold the last
//! estimate, nothing panics and nothing non-finite is written.

mod common;

use common::{compile_example, feet};
use wbc_compiler::robots::Robot;
use wbc_estimator::{Estimator, EstimatorConfig, EstimatorError, Measurement};
use wbc_runtime::model::Root;

fn setup() -> (wbc_runtime::program::Program, Vec<f64>) {
    let program = compile_example("talos_balance");
    let q0 = Robot::Talos.standing(&program.model);
    (program, q0)
}

#[test]
fn new_rejects_bad_models_frames_and_configurations() {
    let (program, _) = setup();
    let model = &program.model;
    let f = feet(&program);
    let n = model.frames.len();
    let c = EstimatorConfig::default();
    let err = |r: Result<Estimator, EstimatorError>| r.expect_err("should be refused");
    assert_eq!(
        err(Estimator::new(model, &[f[0], n + 3], None, c)),
        EstimatorError::UnknownFrame {
            frame: n + 3,
            count: n
        }
    );
    assert_eq!(
        err(Estimator::new(model, &f, Some(n), c)),
        EstimatorError::UnknownFrame { frame: n, count: n }
    );
    // A foot frame is not on the base body.
    assert_eq!(
        err(Estimator::new(model, &f, Some(f[0]), c)),
        EstimatorError::ImuNotOnBase(f[0])
    );
    let mut fixed = model.clone();
    fixed.root = Root::Fixed;
    assert_eq!(
        err(Estimator::new(&fixed, &f, None, c)),
        EstimatorError::FixedBase
    );
    assert!(matches!(
        err(Estimator::new(model, &[], None, c)),
        EstimatorError::InvalidConfig(_)
    ));
    let bad = [
        EstimatorConfig {
            contact_off: 60.0,
            ..c
        },
        EstimatorConfig {
            contact_on: f64::NAN,
            ..c
        },
        EstimatorConfig {
            gyro_noise: -1.0,
            ..c
        },
        EstimatorConfig {
            foot_swing_walk: f64::INFINITY,
            ..c
        },
        EstimatorConfig {
            kinematics_noise: 0.0,
            ..c
        },
    ];
    for b in bad {
        assert!(
            matches!(
                err(Estimator::new(model, &f, None, b)),
                EstimatorError::InvalidConfig(_)
            ),
            "{b:?}"
        );
    }
    // The base's own frames are accepted as IMU frames.
    let base_frame = (0..n).find(|&i| model.frames[i].body == 0).unwrap();
    assert!(Estimator::new(model, &f, Some(base_frame), c).is_ok());
}

#[test]
fn reset_rejects_bad_states() {
    let (program, q0) = setup();
    let model = &program.model;
    let (nq, nv) = (model.nq(), model.nv());
    let mut est = Estimator::new(model, &feet(&program), None, Default::default()).unwrap();
    let v0 = vec![0.0; nv];
    assert_eq!(
        est.reset(&q0[..nq - 1], &v0),
        Err(EstimatorError::WrongLength {
            what: "q",
            expected: nq,
            got: nq - 1
        })
    );
    assert_eq!(
        est.reset(&q0, &[0.0; 3]),
        Err(EstimatorError::WrongLength {
            what: "v",
            expected: nv,
            got: 3
        })
    );
    let mut qn = q0.clone();
    qn[10] = f64::NAN;
    assert_eq!(
        est.reset(&qn, &v0),
        Err(EstimatorError::NonFinite { what: "q" })
    );
    let mut vn = v0.clone();
    vn[2] = f64::INFINITY;
    assert_eq!(
        est.reset(&q0, &vn),
        Err(EstimatorError::NonFinite { what: "v" })
    );
    let mut qz = q0.clone();
    qz[3..7].fill(0.0);
    assert_eq!(est.reset(&qz, &v0), Err(EstimatorError::InvalidQuaternion));
    // Nothing was accepted: still no state.
    let (mut q, mut v) = (vec![0.0; nq], vec![0.0; nv]);
    let m = Measurement {
        joint_q: &q0[7..],
        joint_v: &v0[6..],
        gyro: [0.0; 3],
        accel: [0.0, 0.0, 9.81],
        foot_force: &[400.0, 400.0],
    };
    assert_eq!(
        est.update(&m, 1e-3, &mut q, &mut v),
        Err(EstimatorError::NotReset)
    );
    // Before any reset the outputs are the neutral configuration at rest.
    assert_eq!(q, model.neutral());
    assert!(v.iter().all(|&x| x == 0.0));
    // A non-unit quaternion is normalised, at reset and in the outputs.
    let mut q2 = q0.clone();
    for x in &mut q2[3..7] {
        *x *= 3.0;
    }
    est.reset(&q2, &v0).unwrap();
    let mut bad = m;
    bad.gyro[0] = f64::NAN;
    assert!(est.update(&bad, 1e-3, &mut q, &mut v).is_err());
    assert_eq!(&q[3..7], &q0[3..7]);
    est.update(&m, 1e-3, &mut q, &mut v).unwrap();
    let norm: f64 = q[3..7].iter().map(|x| x * x).sum::<f64>().sqrt();
    assert!((norm - 1.0).abs() < 1e-12);
}

#[test]
fn refused_updates_leave_the_estimate_and_write_the_last_one() {
    let (program, q0) = setup();
    let model = &program.model;
    let (nq, nv, nj) = (model.nq(), model.nv(), model.nj());
    let f = feet(&program);
    let v0 = vec![0.0; nv];
    // `a` sees every bad call between good ones, `b` only the good ones: they must agree
    // bit for bit.
    let mut a = Estimator::new(model, &f, None, Default::default()).unwrap();
    let mut b = a.clone();
    a.reset(&q0, &v0).unwrap();
    b.reset(&q0, &v0).unwrap();
    let (mut qa, mut va) = (vec![0.0; nq], vec![0.0; nv]);
    let (mut qb, mut vb) = (vec![0.0; nq], vec![0.0; nv]);
    let mut jq = q0[7..].to_vec();
    let jv = vec![0.01; nj];
    let force = [400.0, 10.0];
    let good = |jq: &[f64], k: usize| -> ([f64; 3], [f64; 3]) {
        let s = (k as f64 * 0.37).sin();
        let _ = jq;
        (
            [0.01 * s, -0.02 * s, 0.005],
            [0.1 * s, 0.05, 9.81 + 0.2 * s],
        )
    };
    let short = vec![0.0; nj - 1];
    let mut bad_cases = 0;
    for k in 0..40 {
        jq[3] = q0[7 + 3] + 0.01 * (k as f64 * 0.1).sin();
        let (gyro, accel) = good(&jq, k);
        let m = Measurement {
            joint_q: &jq,
            joint_v: &jv,
            gyro,
            accel,
            foot_force: &force,
        };
        b.update(&m, 1e-3, &mut qb, &mut vb).unwrap();
        let (q_last, v_last) = (qa.clone(), va.clone());
        let expect_last = |qa: &[f64], va: &[f64]| {
            if k > 0 {
                assert_eq!(qa, &q_last[..]);
                assert_eq!(va, &v_last[..]);
            }
        };
        // One refused call of each kind, cycling.
        let mut jq_bad = jq.clone();
        let mut jv_bad = jv.clone();
        let mut fb = force;
        let mut mb = m;
        let mut dt = 1e-3;
        let expected = match k % 13 {
            0 => {
                mb.joint_q = &short;
                EstimatorError::WrongLength {
                    what: "joint_q",
                    expected: nj,
                    got: nj - 1,
                }
            }
            1 => {
                mb.joint_v = &short;
                EstimatorError::WrongLength {
                    what: "joint_v",
                    expected: nj,
                    got: nj - 1,
                }
            }
            2 => {
                mb.foot_force = &fb[..1];
                EstimatorError::WrongLength {
                    what: "foot_force",
                    expected: 2,
                    got: 1,
                }
            }
            3 => {
                dt = 0.0;
                EstimatorError::NonPositiveDt(0.0)
            }
            4 => {
                dt = -1e-3;
                EstimatorError::NonPositiveDt(-1e-3)
            }
            5 => {
                dt = f64::INFINITY;
                EstimatorError::NonPositiveDt(f64::INFINITY)
            }
            6 => {
                mb.gyro[2] = f64::NAN;
                EstimatorError::NonFinite { what: "gyro" }
            }
            7 => {
                mb.accel[0] = f64::NEG_INFINITY;
                EstimatorError::NonFinite { what: "accel" }
            }
            8 => {
                jq_bad[5] = f64::NAN;
                mb.joint_q = &jq_bad;
                EstimatorError::NonFinite { what: "joint_q" }
            }
            9 => {
                jv_bad[0] = f64::NAN;
                mb.joint_v = &jv_bad;
                EstimatorError::NonFinite { what: "joint_v" }
            }
            10 => {
                fb[1] = f64::NAN;
                mb.foot_force = &fb;
                EstimatorError::NonFinite { what: "foot_force" }
            }
            11 => {
                // Finite but absurd: the prediction overflows; the update is undone.
                mb.gyro = [1e308, -1e308, 1e308];
                EstimatorError::Numerical
            }
            _ => {
                // Output slices of the wrong length: nothing can be written.
                let mut q_short = vec![0.0; nq - 1];
                assert_eq!(
                    a.update(&m, 1e-3, &mut q_short, &mut va),
                    Err(EstimatorError::WrongLength {
                        what: "q",
                        expected: nq,
                        got: nq - 1
                    })
                );
                let mut v_long = vec![0.0; nv + 1];
                assert_eq!(
                    a.update(&m, 1e-3, &mut qa, &mut v_long),
                    Err(EstimatorError::WrongLength {
                        what: "v",
                        expected: nv,
                        got: nv + 1
                    })
                );
                assert!(q_short.iter().chain(&v_long).all(|&x| x == 0.0));
                bad_cases += 1;
                a.update(&m, 1e-3, &mut qa, &mut va).unwrap();
                assert_eq!((&qa, &va), (&qb, &vb));
                continue;
            }
        };
        let trace = a.covariance_trace();
        let contacts = a.contacts().to_vec();
        assert_eq!(a.update(&mb, dt, &mut qa, &mut va), Err(expected));
        bad_cases += 1;
        expect_last(&qa, &va);
        assert!(qa.iter().chain(&va).all(|x| x.is_finite()));
        assert_eq!(a.covariance_trace(), trace);
        assert_eq!(a.contacts(), &contacts[..]);
        a.update(&m, 1e-3, &mut qa, &mut va).unwrap();
        assert_eq!((&qa, &va), (&qb, &vb), "step {k}");
    }
    assert_eq!(bad_cases, 40);
    // The right foot (10 N) was released at the first update.
    assert_eq!(a.contacts(), &[true, false]);
}
