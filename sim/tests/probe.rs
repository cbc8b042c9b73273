//! MuJoCo-side dynamics quantities: structural checks and finite-difference checks.

mod common;

use common::{random_q, random_v, rng};
use common::{G1_29DOF, TALOS_REDUCED};
use nalgebra::{DVector, Matrix3, Vector3};
use wbc_sim::convention::{quat_wxyz_rotation, Convention};
use wbc_sim::load::LoadOptions;
use wbc_sim::probe::Probe;

const G: f64 = 9.81;

/// Generalized gravity: base force = m g (world, upward), base torque = (c − p) × m g in the base
/// frame; in our coordinates the force is `Rᵀ (0, 0, m g)`.
fn gravity_is_weight(rel: &str) {
    let (ours, mj) = common::pair(rel, &LoadOptions::dynamics_only());
    let conv = Convention::new(&ours, &mj).unwrap();
    let mut probe = Probe::new(&mj);
    let m = ours.mass();
    let mut r = rng(11);
    for _ in 0..20 {
        let q = random_q(&ours, &mut r);
        let v = random_v(&ours, &mut r, 1.0);
        let (mut qpos, mut qvel) = (vec![0.0; ours.nq()], vec![0.0; ours.nv()]);
        conv.qpos_from_q(&q, &mut qpos);
        conv.qvel_from_v(&q, &v, &mut qvel);
        probe.set_state(&qpos, &qvel);
        let bias = probe.bias();
        let g = probe.gravity();
        assert_eq!(probe.bias(), bias, "gravity() restores the state");

        let weight = Vector3::new(0.0, 0.0, m * G);
        assert!(
            (g.fixed_rows::<3>(0) - weight).amax() < 1e-9,
            "{}",
            g.fixed_rows::<3>(0)
        );
        let rot = quat_wxyz_rotation(&qpos[3..7]);
        let p = Vector3::new(qpos[0], qpos[1], qpos[2]);
        let torque = rot.transpose() * (probe.com() - p).cross(&weight);
        assert!((g.fixed_rows::<3>(3) - torque).amax() < 1e-9);

        let mut g_ours = vec![0.0; ours.nv()];
        conv.force_ours_from_mj(&q, g.as_slice(), &mut g_ours);
        let lin = rot.transpose() * weight;
        assert!((Vector3::from_column_slice(&g_ours[0..3]) - lin).amax() < 1e-9);
    }
}

#[test]
fn talos_gravity_is_weight() {
    gravity_is_weight(TALOS_REDUCED);
}

#[test]
fn g1_gravity_is_weight() {
    gravity_is_weight(G1_29DOF);
}

/// Mass matrix, CoM Jacobian and root Jacobians have the structure the free joint implies.
#[test]
fn free_joint_structure() {
    let (ours, mj) = common::pair(TALOS_REDUCED, &LoadOptions::dynamics_only());
    let conv = Convention::new(&ours, &mj).unwrap();
    let mut probe = Probe::new(&mj);
    let mut r = rng(3);
    let q = random_q(&ours, &mut r);
    let (mut qpos, qvel) = (vec![0.0; ours.nq()], vec![0.0; ours.nv()]);
    conv.qpos_from_q(&q, &mut qpos);
    probe.set_state(&qpos, &qvel);

    let mm = probe.mass_matrix();
    assert!((&mm - mm.transpose()).amax() < 1e-12);
    let m = ours.mass();
    assert!((mm.fixed_view::<3, 3>(0, 0) - Matrix3::identity() * m).amax() < 1e-9);

    let jc = probe.com_jacobian();
    assert!((jc.fixed_view::<3, 3>(0, 0) - Matrix3::identity()).amax() < 1e-12);

    let root = probe.root_body();
    assert_eq!(probe.body_id(&ours.bodies[0].name), Some(root));
    let (p, rot) = probe.body_placement(root);
    assert!((p - Vector3::new(qpos[0], qpos[1], qpos[2])).amax() < 1e-15);
    assert!((rot - conv.base_rotation(&q)).amax() < 1e-15);
    let (jp, jr) = probe.jacobian(root, &p);
    assert!((jp.fixed_view::<3, 3>(0, 0) - Matrix3::identity()).amax() < 1e-15);
    assert!(jp.fixed_view::<3, 3>(0, 3).amax() < 1e-15);
    assert!(
        (jr.fixed_view::<3, 3>(0, 3) - rot).amax() < 1e-15,
        "body ω → world"
    );
}

/// `J̇ qvel` from `mj_jacDot` equals the second derivative of a body point along the motion at
/// constant `qvel` (central differences, `mj_integratePos`).
#[test]
fn jacobian_dot_matches_finite_differences() {
    for rel in [TALOS_REDUCED, G1_29DOF] {
        let (ours, mj) = common::pair(rel, &LoadOptions::dynamics_only());
        let conv = Convention::new(&ours, &mj).unwrap();
        let mut probe = Probe::new(&mj);
        let mut r = rng(5);
        let frame = if rel == TALOS_REDUCED {
            "left_sole_link"
        } else {
            "left_ankle_roll_link"
        };
        let body = probe.body_id(frame).unwrap();
        for _ in 0..5 {
            let q = random_q(&ours, &mut r);
            let v = random_v(&ours, &mut r, 1.0);
            let (mut qpos, mut qvel) = (vec![0.0; ours.nq()], vec![0.0; ours.nv()]);
            conv.qpos_from_q(&q, &mut qpos);
            conv.qvel_from_v(&q, &v, &mut qvel);
            probe.set_state(&qpos, &qvel);
            let (p0, rot0) = probe.body_placement(body);
            let offset = rot0.transpose() * Vector3::new(0.03, -0.02, -0.01); // body-fixed point
            let point = p0 + rot0 * offset;
            let (acc, alpha) = probe.drift(body, &point);

            let h = 1e-4;
            let mut at = |dt: f64| {
                let mut qp = qpos.clone();
                mj.integrate_pos(&mut qp, &qvel, dt);
                probe.set_state(&qp, &qvel);
                let (p, rot) = probe.body_placement(body);
                let (_, jr) = probe.jacobian(body, &(p + rot * offset));
                (p + rot * offset, jr * DVector::from_column_slice(&qvel))
            };
            let (pp, wp) = at(h);
            let (pm, wm) = at(-h);
            let fd_acc = (pp - 2.0 * point + pm) / (h * h);
            let fd_alpha = (wp - wm) / (2.0 * h);
            let fd_alpha = Vector3::new(fd_alpha[0], fd_alpha[1], fd_alpha[2]);
            let scale = 1.0 + acc.norm();
            assert!(
                (fd_acc - acc).norm() < 1e-5 * scale,
                "{rel}: {acc} vs {fd_acc}"
            );
            assert!(
                (fd_alpha - alpha).norm() < 1e-6 * (1.0 + alpha.norm()),
                "{rel}: {alpha} vs {fd_alpha}"
            );
        }
    }
}
