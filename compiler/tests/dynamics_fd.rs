//! Finite-difference and identity checks of every Jacobian, drift and dynamics term on random
//! trees (≥ 12 joints; revolute, continuous, prismatic, fixed; free-flyer and fixed roots).

mod common;

use nalgebra::{DMatrix, DVector};
use rand::rngs::StdRng;
use rand::SeedableRng;
use wbc_compiler::urdf::model_from_str;
use wbc_runtime::configuration::{difference, integrate};
use wbc_runtime::dynamics::{self as dyn_, Data, Reference};
use wbc_runtime::model::{Model, Root};
use wbc_runtime::spatial::V3;

const EPS: f64 = 1e-6;

fn models() -> Vec<Model> {
    let mut out = Vec::new();
    for seed in 0..4 {
        let urdf = common::random_urdf(seed, 18);
        for root in [Root::FreeFlyer, Root::Fixed] {
            let m = model_from_str(&urdf, root).expect("random URDF loads");
            assert!(m.nj() >= 12, "only {} joints", m.nj());
            out.push(m);
        }
    }
    out
}

fn q_at(model: &Model, q: &[f64], v: &[f64], t: f64) -> Vec<f64> {
    let mut out = vec![0.0; model.nq()];
    integrate(model, q, v, t, &mut out);
    out
}

fn assert_close(what: &str, a: &[f64], b: &[f64], tol: f64) {
    let scale = b.iter().fold(1.0_f64, |m, x| m.max(x.abs()));
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(
            (x - y).abs() <= tol * scale,
            "{what}[{i}]: {x} vs {y} (scale {scale})"
        );
    }
}

/// `J v` from a column-major 6 × nv Jacobian.
fn jv(j: &[f64], v: &[f64]) -> [f64; 6] {
    let mut out = [0.0; 6];
    for (c, vc) in v.iter().enumerate() {
        for r in 0..6 {
            out[r] += j[6 * c + r] * vc;
        }
    }
    out
}

#[test]
fn frame_jacobians_and_drifts_match_finite_differences() {
    let mut rng = StdRng::seed_from_u64(7);
    for model in models() {
        let mut d = Data::new(&model);
        let (mut dp, mut dm) = (Data::new(&model), Data::new(&model));
        for _ in 0..3 {
            let (q, v) = common::random_state(&model, &mut rng);
            dyn_::forward_kinematics(&model, &mut d, &q, &v);
            let (qp, qm) = (q_at(&model, &q, &v, EPS), q_at(&model, &q, &v, -EPS));
            dyn_::forward_kinematics(&model, &mut dp, &qp, &v);
            dyn_::forward_kinematics(&model, &mut dm, &qm, &v);
            let mut j = vec![0.0; 6 * model.nv()];
            let mut jl = vec![0.0; 6 * model.nv()];
            let (mut jp, mut jm) = (j.clone(), j.clone());
            for f in 0..model.frames.len() {
                dyn_::frame_jacobian(&model, &d, f, Reference::WorldAligned, &mut j);
                let xp = dyn_::frame_placement(&model, &dp, f);
                let xm = dyn_::frame_placement(&model, &dm, f);
                // Velocity: central difference of origin position and orientation.
                let lin = (xp.trans - xm.trans) / (2.0 * EPS);
                // Small rotation: vee of its skew part (acos-based logs lose digits near 0).
                let dr = xp.rot * xm.rot.transpose();
                let ang = V3::new(
                    dr[(2, 1)] - dr[(1, 2)],
                    dr[(0, 2)] - dr[(2, 0)],
                    dr[(1, 0)] - dr[(0, 1)],
                ) / (4.0 * EPS);
                let fd = [lin.x, lin.y, lin.z, ang.x, ang.y, ang.z];
                assert_close("J v", &jv(&j, &v), &fd, 1e-6);
                let vel = dyn_::frame_velocity(&model, &d, f, Reference::WorldAligned);
                let vel = [
                    vel.lin.x, vel.lin.y, vel.lin.z, vel.ang.x, vel.ang.y, vel.ang.z,
                ];
                assert_close("frame velocity", &vel, &fd, 1e-6);
                // Local Jacobian is the world-aligned one rotated into the frame.
                dyn_::frame_jacobian(&model, &d, f, Reference::Local, &mut jl);
                let x = dyn_::frame_placement(&model, &d, f);
                let jvl = jv(&jl, &v);
                let jvw = jv(&j, &v);
                let rl = x.rot.transpose() * V3::new(jvw[0], jvw[1], jvw[2]);
                let ra = x.rot.transpose() * V3::new(jvw[3], jvw[4], jvw[5]);
                assert_close(
                    "local J v",
                    &jvl,
                    &[rl.x, rl.y, rl.z, ra.x, ra.y, ra.z],
                    1e-12,
                );
                // Drift: d/dt (J v) along q(t) = q ⊕ t v with v̇ = 0.
                dyn_::frame_jacobian(&model, &dp, f, Reference::WorldAligned, &mut jp);
                dyn_::frame_jacobian(&model, &dm, f, Reference::WorldAligned, &mut jm);
                let (ap, am) = (jv(&jp, &v), jv(&jm, &v));
                let fd_drift: Vec<f64> = (0..6).map(|r| (ap[r] - am[r]) / (2.0 * EPS)).collect();
                let a = dyn_::frame_drift(&model, &d, f, Reference::WorldAligned);
                let a = [a.lin.x, a.lin.y, a.lin.z, a.ang.x, a.ang.y, a.ang.z];
                assert_close("drift", &a, &fd_drift, 1e-5);
            }
        }
    }
}

/// Relative pose of frame `b` in frame `a` (docs/method.md §2.1): `J_rel v` against the central
/// difference of the relative placement, the velocity function against `J_rel v`, the drift
/// against the difference of `J_rel v` along `q(t) = q ⊕ t v`; and zero columns off the path.
#[test]
fn relative_pose_jacobian_and_drift_match_finite_differences() {
    let mut rng = StdRng::seed_from_u64(11);
    let mut pairs = 0;
    for model in models() {
        let mut d = Data::new(&model);
        let (mut dp, mut dm) = (Data::new(&model), Data::new(&model));
        let nv = model.nv();
        let (mut j, mut jp, mut jm, mut s) = (
            vec![0.0; 6 * nv],
            vec![0.0; 6 * nv],
            vec![0.0; 6 * nv],
            vec![0.0; 6 * nv],
        );
        let nf = model.frames.len();
        for _ in 0..3 {
            let (q, v) = common::random_state(&model, &mut rng);
            dyn_::forward_kinematics(&model, &mut d, &q, &v);
            let (qp, qm) = (q_at(&model, &q, &v, EPS), q_at(&model, &q, &v, -EPS));
            dyn_::forward_kinematics(&model, &mut dp, &qp, &v);
            dyn_::forward_kinematics(&model, &mut dm, &qm, &v);
            for k in 0..8 {
                let (b, a) = ((7 * k + 3) % nf, (5 * k + 1) % nf);
                if a == b {
                    continue;
                }
                pairs += 1;
                dyn_::frame_relative_jacobian(&model, &d, b, a, &mut s, &mut j);
                let xp = dyn_::relative_placement(&model, &dp, b, a);
                let xm = dyn_::relative_placement(&model, &dm, b, a);
                let lin = (xp.trans - xm.trans) / (2.0 * EPS);
                // Ṙ = [ω_rel]× R: ω_rel is the vee of (R₊ R₋ᵀ − I)/(2ε), in a's axes.
                let dr = xp.rot * xm.rot.transpose();
                let ang = V3::new(
                    dr[(2, 1)] - dr[(1, 2)],
                    dr[(0, 2)] - dr[(2, 0)],
                    dr[(1, 0)] - dr[(0, 1)],
                ) / (4.0 * EPS);
                let fd = [lin.x, lin.y, lin.z, ang.x, ang.y, ang.z];
                assert_close("J_rel v", &jv(&j, &v), &fd, 1e-6);
                let vel = dyn_::frame_relative_velocity(&model, &d, b, a);
                let vel = [
                    vel.lin.x, vel.lin.y, vel.lin.z, vel.ang.x, vel.ang.y, vel.ang.z,
                ];
                assert_close("relative velocity", &vel, &jv(&j, &v), 1e-12);
                dyn_::frame_relative_jacobian(&model, &dp, b, a, &mut s, &mut jp);
                dyn_::frame_relative_jacobian(&model, &dm, b, a, &mut s, &mut jm);
                let (ap, am) = (jv(&jp, &v), jv(&jm, &v));
                let fd_drift: Vec<f64> = (0..6).map(|r| (ap[r] - am[r]) / (2.0 * EPS)).collect();
                let a0 = dyn_::frame_relative_drift(&model, &d, b, a);
                let a0 = [a0.lin.x, a0.lin.y, a0.lin.z, a0.ang.x, a0.ang.y, a0.ang.z];
                assert_close("relative drift", &a0, &fd_drift, 1e-5);
                // Joints moving both frames (the shared chain) do not move one in the other.
                let chain = |f: usize| {
                    let mut c = Vec::new();
                    let mut i = Some(model.frames[f].body);
                    while let Some(bi) = i {
                        c.push(bi);
                        i = model.bodies[bi].parent;
                    }
                    c
                };
                let (ca, cb) = (chain(a), chain(b));
                for &bi in ca.iter().filter(|i| cb.contains(i)) {
                    let cols = if bi == 0 {
                        0..model.base_nv()
                    } else {
                        let c = model.joint_v_index(bi - 1);
                        c..c + 1
                    };
                    for c in cols {
                        let col = &j[6 * c..6 * c + 6];
                        assert!(
                            col.iter().all(|x| x.abs() < 1e-12),
                            "shared column {c}: {col:?}"
                        );
                    }
                }
            }
        }
    }
    assert!(pairs > 50, "only {pairs} frame pairs");
}

#[test]
fn com_and_centroidal_terms_match_finite_differences() {
    let mut rng = StdRng::seed_from_u64(11);
    for model in models() {
        let nv = model.nv();
        let (mut d, mut dp, mut dm) = (Data::new(&model), Data::new(&model), Data::new(&model));
        for _ in 0..3 {
            let (q, v) = common::random_state(&model, &mut rng);
            dyn_::compute_all(&model, &mut d, &q, &v);
            let (qp, qm) = (q_at(&model, &q, &v, EPS), q_at(&model, &q, &v, -EPS));
            dyn_::compute_all(&model, &mut dp, &qp, &v);
            dyn_::compute_all(&model, &mut dm, &qm, &v);
            let jc = DMatrix::from_column_slice(3, nv, &d.com_jacobian);
            let vv = DVector::from_column_slice(&v);
            let fd_vel = (dp.com - dm.com) / (2.0 * EPS);
            assert_close("J_com v", (&jc * &vv).as_slice(), fd_vel.as_slice(), 1e-6);
            assert_close(
                "com velocity",
                d.com_velocity.as_slice(),
                fd_vel.as_slice(),
                1e-6,
            );
            let jcp = DMatrix::from_column_slice(3, nv, &dp.com_jacobian);
            let jcm = DMatrix::from_column_slice(3, nv, &dm.com_jacobian);
            let fd_drift = (&jcp * &vv - &jcm * &vv) / (2.0 * EPS);
            assert_close(
                "com drift",
                d.com_drift.as_slice(),
                fd_drift.as_slice(),
                1e-5,
            );
            // Centroidal momentum and its drift.
            let ag = DMatrix::from_column_slice(6, nv, &d.centroidal_matrix);
            let h = &ag * &vv;
            let hm = [
                d.centroidal_momentum.lin.as_slice(),
                d.centroidal_momentum.ang.as_slice(),
            ]
            .concat();
            assert_close("A_G v", h.as_slice(), &hm, 1e-10);
            assert_close(
                "linear momentum",
                &h.as_slice()[..3],
                (fd_vel * d.mass).as_slice(),
                1e-6,
            );
            let agp = DMatrix::from_column_slice(6, nv, &dp.centroidal_matrix);
            let agm = DMatrix::from_column_slice(6, nv, &dm.centroidal_matrix);
            let fd = (&agp * &vv - &agm * &vv) / (2.0 * EPS);
            let hd = [
                d.centroidal_drift.lin.as_slice(),
                d.centroidal_drift.ang.as_slice(),
            ]
            .concat();
            assert_close("centroidal drift", &hd, fd.as_slice(), 1e-5);
            // com_jacobian() alone agrees with compute_all.
            let mut d2 = Data::new(&model);
            dyn_::com_jacobian(&model, &mut d2, &q);
            assert_close("com_jacobian()", &d2.com_jacobian, &d.com_jacobian, 1e-12);
            assert_close("com", d2.com.as_slice(), d.com.as_slice(), 1e-12);
        }
    }
}

#[test]
fn dynamics_terms_are_consistent_and_match_lagrange() {
    let mut rng = StdRng::seed_from_u64(3);
    for model in models() {
        let nv = model.nv();
        let mut d = Data::new(&model);
        let mut r = Data::new(&model);
        for _ in 0..3 {
            let (q, v) = common::random_state(&model, &mut rng);
            let a: Vec<f64> = common::random_state(&model, &mut rng).1;
            dyn_::compute_all(&model, &mut d, &q, &v);
            let m = DMatrix::from_column_slice(nv, nv, &d.mass_matrix);
            assert!((&m - m.transpose()).amax() < 1e-12, "M symmetric");
            assert!(m.clone().cholesky().is_some(), "M positive definite");
            // RNEA: τ(q, v, a) = M a + n; n = τ(q, v, 0); g = τ(q, 0, 0).
            let zeros = vec![0.0; nv];
            let tau = dyn_::rnea(&model, &mut r, &q, &v, &a).to_vec();
            let ma = &m * DVector::from_column_slice(&a);
            let expect: Vec<f64> = (0..nv).map(|i| ma[i] + d.nonlinear[i]).collect();
            assert_close("rnea = M a + n", &tau, &expect, 1e-10);
            let n = dyn_::rnea(&model, &mut r, &q, &v, &zeros).to_vec();
            assert_close("n", &n, &d.nonlinear, 1e-10);
            let g = dyn_::rnea(&model, &mut r, &q, &zeros, &zeros).to_vec();
            assert_close("g", &g, &d.gravity, 1e-10);
            // CRBA alone gives the same M.
            dyn_::crba(&model, &mut r, &q);
            assert_close("crba", &r.mass_matrix, &d.mass_matrix, 1e-12);
            // Gravity is the gradient of the potential: g = −m J_comᵀ g⃗.
            let jc = DMatrix::from_column_slice(3, nv, &d.com_jacobian);
            let gv = DVector::from_column_slice(model.gravity.as_slice());
            let g_pot = -(jc.transpose() * gv) * d.mass;
            assert_close("g = ∂U/∂q", &d.gravity, g_pot.as_slice(), 1e-10);
            // Kinetic energy: ½ vᵀ M v equals the sum over bodies.
            let vv = DVector::from_column_slice(&v);
            let t_m = 0.5 * vv.dot(&(&m * &vv));
            let t_b: f64 = (0..model.bodies.len())
                .map(|i| {
                    let x = d.body_placements[i];
                    let inertia = model.bodies[i].inertia.transformed(&x).spatial();
                    0.5 * d.body_velocities[i].dot(&inertia.mul(&d.body_velocities[i]))
                })
                .sum();
            assert!((t_m - t_b).abs() < 1e-10 * t_m.max(1.0));
            if model.root == Root::Fixed {
                // Lagrange: C v = Ṁ v − ∂T/∂q (coordinates are Euclidean for a fixed base).
                let cv: Vec<f64> = (0..nv).map(|i| d.nonlinear[i] - d.gravity[i]).collect();
                let mut mdot_v = vec![0.0; nv];
                let mut dt_dq = vec![0.0; nv];
                let mut tmp = Data::new(&model);
                let mass = |dd: &mut Data, qq: &[f64]| {
                    dyn_::crba(&model, dd, qq);
                    DMatrix::from_column_slice(nv, nv, &dd.mass_matrix)
                };
                let mp = mass(&mut tmp, &q_at(&model, &q, &v, EPS));
                let mm = mass(&mut tmp, &q_at(&model, &q, &v, -EPS));
                let md = (mp - mm) * vv.clone() / (2.0 * EPS);
                mdot_v.copy_from_slice(md.as_slice());
                for (k, dk) in dt_dq.iter_mut().enumerate() {
                    let mut e = vec![0.0; nv];
                    e[k] = 1.0;
                    let mp = mass(&mut tmp, &q_at(&model, &q, &e, EPS));
                    let mm = mass(&mut tmp, &q_at(&model, &q, &e, -EPS));
                    *dk = 0.5 * vv.dot(&((mp - mm) * &vv)) / (2.0 * EPS);
                }
                let lag: Vec<f64> = (0..nv).map(|i| mdot_v[i] - dt_dq[i]).collect();
                assert_close("C v (Lagrange)", &cv, &lag, 1e-6);
            }
        }
    }
}

#[test]
fn integrate_and_difference_are_inverse() {
    let mut rng = StdRng::seed_from_u64(5);
    for model in models() {
        for _ in 0..5 {
            let (q, v) = common::random_state(&model, &mut rng);
            let q1 = q_at(&model, &q, &v, 0.7);
            let mut dv = vec![0.0; model.nv()];
            difference(&model, &q, &q1, &mut dv);
            let expect: Vec<f64> = v.iter().map(|x| x * 0.7).collect();
            assert_close("difference(q, q ⊕ 0.7 v)", &dv, &expect, 1e-9);
        }
    }
}

#[test]
fn unsupported_urdf_features_are_named() {
    let base = r#"<robot name="r"><link name="a"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>"#;
    let cases = [
        (
            r#"<link name="b"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link><joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/><mimic joint="k"/></joint>"#,
            "joint `j` has a <mimic>",
        ),
        (
            r#"<link name="b"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link><joint name="p" type="planar"><parent link="a"/><child link="b"/></joint>"#,
            "joint `p` is of type `planar`",
        ),
        (
            r#"<link name="b"/><joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#,
            "link `b` is moved by joint `j` but it and its subtree have no <inertial>",
        ),
        (
            r#"<joint name="j" type="fixed"><parent link="a"/><child link="zz"/></joint>"#,
            "joint `j` references unknown link `zz`",
        ),
    ];
    for (extra, msg) in cases {
        let err = model_from_str(&format!("{base}{extra}</robot>"), Root::FreeFlyer).unwrap_err();
        assert!(err.to_string().contains(msg), "{err} should contain {msg}");
    }
}
