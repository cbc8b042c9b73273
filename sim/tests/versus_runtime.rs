//! Our runtime's dynamics against MuJoCo's on the same URDF, through the convention maps:
//! frame placements, M, g, n, CoM, CoM Jacobian, frame Jacobians and drifts.

mod common;

use common::{random_q, random_v, rng};
use common::{G1_29DOF, TALOS_REDUCED};
use nalgebra::{DMatrix, DVector, Vector3};
use wbc_runtime::dynamics::{self, Data, Reference};
use wbc_sim::convention::Convention;
use wbc_sim::load::LoadOptions;
use wbc_sim::probe::Probe;

fn compare(rel: &str, frames: &[&str]) {
    let (ours, mj) = common::pair(rel, &LoadOptions::dynamics_only());
    let conv = Convention::new(&ours, &mj).unwrap();
    let mut probe = Probe::new(&mj);
    let mut data = Data::new(&ours);
    let nv = ours.nv();
    let mut r = rng(21);
    for _ in 0..10 {
        let q = random_q(&ours, &mut r);
        let v = random_v(&ours, &mut r, 1.5);
        let (mut qpos, mut qvel) = (vec![0.0; ours.nq()], vec![0.0; nv]);
        conv.qpos_from_q(&q, &mut qpos);
        conv.qvel_from_v(&q, &v, &mut qvel);
        probe.set_state(&qpos, &qvel);
        dynamics::compute_all(&ours, &mut data, &q, &v);

        // Every URDF link frame is the MuJoCo body of the same name.
        for (f, frame) in ours.frames.iter().enumerate() {
            let body = probe.body_id(&frame.name).unwrap();
            let (p, rot) = probe.body_placement(body);
            let x = &data.frame_placements[f];
            assert!(
                (p - x.trans).amax() < 1e-12,
                "{rel}: {} position",
                frame.name
            );
            assert!(
                (rot - x.rot).amax() < 1e-12,
                "{rel}: {} rotation",
                frame.name
            );
        }

        let m_mj = probe.mass_matrix();
        let m = conv.mass_ours_from_mj(&q, &m_mj);
        let m_ours = DMatrix::from_column_slice(nv, nv, &data.mass_matrix);
        let tol_m = 1e-9 * (1.0 + m_ours.amax());
        assert!(
            (&m - &m_ours).amax() < tol_m,
            "{rel}: M differs by {}",
            (&m - &m_ours).amax()
        );

        let g_mj = probe.gravity();
        let mut g = vec![0.0; nv];
        conv.force_ours_from_mj(&q, g_mj.as_slice(), &mut g);
        let dg = common::max_diff(&g, &data.gravity);
        assert!(
            dg < 1e-9 * (1.0 + ours.mass() * 9.81),
            "{rel}: g differs by {dg}"
        );

        let n = conv.bias_ours_from_mj(&q, &v, &m_mj, probe.bias().as_slice());
        let dn = common::max_diff(n.as_slice(), &data.nonlinear);
        assert!(
            dn < 1e-8 * (1.0 + ours.mass() * 9.81),
            "{rel}: n differs by {dn}"
        );

        assert!((probe.com() - data.com).amax() < 1e-12, "{rel}: CoM");
        let jc = conv.jacobian_ours_from_mj(&q, &probe.com_jacobian());
        let jc_ours = DMatrix::from_column_slice(3, nv, &data.com_jacobian);
        assert!((&jc - &jc_ours).amax() < 1e-12, "{rel}: CoM Jacobian");

        let mut jf = vec![0.0; 6 * nv];
        for name in frames {
            let f = ours.frame_index(name).unwrap();
            let body = probe.body_id(name).unwrap();
            let (p, _) = probe.body_placement(body);
            let (jp, jr) = probe.jacobian(body, &p);
            let mut j_mj = DMatrix::zeros(6, nv);
            j_mj.rows_mut(0, 3).copy_from(&jp);
            j_mj.rows_mut(3, 3).copy_from(&jr);
            dynamics::frame_jacobian(&ours, &data, f, Reference::WorldAligned, &mut jf);
            let j_ours = DMatrix::from_column_slice(6, nv, &jf);
            let j = conv.jacobian_ours_from_mj(&q, &j_mj);
            assert!((&j - &j_ours).amax() < 1e-12, "{rel}: {name} Jacobian");

            let (a, alpha) = probe.drift(body, &p);
            let jdot_qvel = DVector::from_iterator(6, a.iter().chain(alpha.iter()).copied());
            let d = conv.drift_ours_from_mj(&q, &v, &j_mj, &jdot_qvel);
            let d_ours = dynamics::frame_drift(&ours, &data, f, Reference::WorldAligned);
            let lin = Vector3::new(d[0], d[1], d[2]);
            let ang = Vector3::new(d[3], d[4], d[5]);
            assert!(
                (lin - d_ours.lin).amax() < 1e-10,
                "{rel}: {name} drift lin {lin} vs {}",
                d_ours.lin
            );
            assert!(
                (ang - d_ours.ang).amax() < 1e-10,
                "{rel}: {name} drift ang {ang} vs {}",
                d_ours.ang
            );
        }
    }
}

#[test]
fn talos_runtime_matches_mujoco() {
    compare(
        TALOS_REDUCED,
        &[
            "left_sole_link",
            "right_sole_link",
            "gripper_left_base_link",
            "torso_2_link",
        ],
    );
}

#[test]
fn g1_runtime_matches_mujoco() {
    compare(
        G1_29DOF,
        &[
            "left_ankle_roll_link",
            "right_ankle_roll_link",
            "left_rubber_hand",
            "torso_link",
        ],
    );
}
