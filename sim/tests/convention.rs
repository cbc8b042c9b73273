//! Our (q, v) ↔ MuJoCo (qpos, qvel): round trips and the force, Jacobian and mass maps.

mod common;

use common::{max_diff, random_q, random_v, rng};
use common::{G1_29DOF, TALOS_REDUCED};
use nalgebra::{DMatrix, DVector};
use rand::Rng;
use wbc_sim::convention::Convention;
use wbc_sim::load::LoadOptions;

fn round_trips(rel: &str) {
    let (ours, mj) = common::pair(rel, &LoadOptions::dynamics_only());
    let conv = Convention::new(&ours, &mj).unwrap();
    let (nq, nv) = (ours.nq(), ours.nv());
    let mut r = rng(7);
    for _ in 0..50 {
        let q = random_q(&ours, &mut r);
        let v = random_v(&ours, &mut r, 2.0);

        let mut qpos = vec![f64::NAN; nq];
        conv.qpos_from_q(&q, &mut qpos);
        let mut back = vec![f64::NAN; nq];
        conv.q_from_qpos(&qpos, &mut back);
        assert_eq!(back, q, "q → qpos → q is exact");
        assert_eq!(
            (qpos[3], &qpos[4..7]),
            (q[6], &q[3..6]),
            "quaternion w first"
        );
        for k in 0..ours.nj() {
            assert_eq!(qpos[conv.mj_qpos(k)], q[ours.joint_q_index(k)]);
        }

        let mut qvel = vec![f64::NAN; nv];
        conv.qvel_from_v(&q, &v, &mut qvel);
        let mut vb = vec![f64::NAN; nv];
        conv.v_from_qvel(&q, &qvel, &mut vb);
        assert!(
            max_diff(&vb, &v) < 1e-15 * 4.0,
            "v round trip {}",
            max_diff(&vb, &v)
        );
        assert_eq!(
            &qvel[3..6],
            &v[3..6],
            "angular velocity stays in the base frame"
        );
        let r_base = conv.base_rotation(&q);
        let lin = r_base * nalgebra::Vector3::new(v[0], v[1], v[2]);
        assert!(max_diff(&qvel[0..3], lin.as_slice()) < 1e-15 * 8.0);

        // Power is invariant: f·v = f_mj·qvel.
        let f = random_v(&ours, &mut r, 50.0);
        let mut f_mj = vec![f64::NAN; nv];
        conv.force_mj_from_ours(&q, &f, &mut f_mj);
        let p: f64 = f.iter().zip(&v).map(|(a, b)| a * b).sum();
        let p_mj: f64 = f_mj.iter().zip(&qvel).map(|(a, b)| a * b).sum();
        assert!((p - p_mj).abs() < 1e-12 * (1.0 + p.abs()), "{p} vs {p_mj}");
        let mut fb = vec![f64::NAN; nv];
        conv.force_ours_from_mj(&q, &f_mj, &mut fb);
        assert!(max_diff(&fb, &f) < 1e-13);

        // T is orthogonal and its inverse is its transpose.
        let t = conv.velocity_map(&q);
        let ti = conv.velocity_map_inverse(&q);
        assert!((&ti - t.transpose()).amax() == 0.0);
        assert!((&ti * &t - DMatrix::identity(nv, nv)).amax() < 1e-15 * 4.0);
        assert!(max_diff((&t * DVector::from_column_slice(&v)).as_slice(), &qvel) < 1e-15 * 8.0);

        // Jacobian and mass maps: inverse of each other, and consistent with the vector maps.
        let j = DMatrix::from_fn(6, nv, |_, _| r.random_range(-1.0..1.0));
        let j_mj = conv.jacobian_mj_from_ours(&q, &j);
        assert!((conv.jacobian_ours_from_mj(&q, &j_mj) - &j).amax() < 1e-14);
        let xdot = &j * DVector::from_column_slice(&v);
        let xdot_mj = &j_mj * DVector::from_column_slice(&qvel);
        assert!((xdot - xdot_mj).amax() < 1e-13, "J v = J_mj qvel");
        let a = DMatrix::from_fn(nv, nv, |_, _| r.random_range(-1.0..1.0));
        let m = &a * a.transpose();
        let m_mj = conv.mass_mj_from_ours(&q, &m);
        assert!((conv.mass_ours_from_mj(&q, &m_mj) - &m).amax() < 1e-12);
        let ke = DVector::from_column_slice(&v).dot(&(&m * DVector::from_column_slice(&v)));
        let ke_mj =
            DVector::from_column_slice(&qvel).dot(&(&m_mj * DVector::from_column_slice(&qvel)));
        assert!(
            (ke - ke_mj).abs() < 1e-10 * ke.abs(),
            "kinetic energy invariant"
        );

        // Accelerations: v̇ → qacc → v̇.
        let vdot = random_v(&ours, &mut r, 5.0);
        let mut qacc = vec![f64::NAN; nv];
        conv.qacc_from_vdot(&q, &v, &vdot, &mut qacc);
        let mut vdb = vec![f64::NAN; nv];
        conv.vdot_from_qacc(&q, &v, &qacc, &mut vdb);
        assert!(max_diff(&vdb, &vdot) < 1e-13);
    }
}

#[test]
fn talos_round_trips() {
    round_trips(TALOS_REDUCED);
}

#[test]
fn g1_round_trips() {
    round_trips(G1_29DOF);
}

/// MuJoCo's URDF import keeps the URDF's depth-first joint order on these robots; the
/// convention does not rely on it (joints are matched by name), this only documents it.
#[test]
fn joint_order_is_documented() {
    for rel in [TALOS_REDUCED, G1_29DOF] {
        let (ours, mj) = common::pair(rel, &LoadOptions::dynamics_only());
        let conv = Convention::new(&ours, &mj).unwrap();
        let identity = (0..ours.nj()).all(|k| conv.mj_dof(k) == 6 + k);
        eprintln!("{rel}: MuJoCo joint order equals ours: {identity}");
    }
}
