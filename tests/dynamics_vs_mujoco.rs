//! Our rigid-body dynamics against MuJoCo's on the same URDF (TALOS reduced and G1), at 25
//! random states each, through the convention maps of `wbc_sim::convention`: M, bias forces,
//! generalized gravity, CoM, CoM Jacobian, and the placements, Jacobians and drifts of both feet
//! and both hands. Every quantity's max relative error (max |ours − mj| / max |mj|) must be
//! ≤ 1e-8; the test prints them.

#![allow(clippy::needless_range_loop)]

use nalgebra::{DMatrix, DVector};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use std::collections::BTreeMap;
use wbc_compiler::robots::Robot;
use wbc_runtime::dynamics::{self, Data, Reference};
use wbc_runtime::model::{Model, Root};
use wbc_sim::convention::Convention;
use wbc_sim::load::{load_urdf, LoadOptions};
use wbc_sim::probe::Probe;

const STATES: usize = 25;
const TOL: f64 = 1e-8;

/// Worst relative error per quantity.
#[derive(Default)]
struct Errors(BTreeMap<String, f64>);

impl Errors {
    fn add(&mut self, what: &str, ours: &[f64], mj: &[f64]) {
        assert_eq!(ours.len(), mj.len(), "{what}: sizes");
        let scale = mj.iter().fold(1e-300_f64, |m, x| m.max(x.abs()));
        let diff = ours
            .iter()
            .zip(mj)
            .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
        let e = self.0.entry(what.to_string()).or_insert(0.0);
        *e = e.max(diff / scale);
    }
}

fn random_state(model: &Model, rng: &mut StdRng) -> (Vec<f64>, Vec<f64>) {
    let mut q = model.neutral();
    for x in &mut q[0..3] {
        *x = rng.random_range(-1.0..1.0);
    }
    let quat: [f64; 4] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
    let n = quat.iter().map(|x| x * x).sum::<f64>().sqrt();
    for (k, x) in quat.iter().enumerate() {
        q[3 + k] = x / n;
    }
    for k in 0..model.nj() {
        let l = model.joint(k).limits;
        let (lo, hi) = (l.lower.max(-3.0), l.upper.min(3.0));
        q[model.joint_q_index(k)] = rng.random_range(lo..hi);
    }
    let v = (0..model.nv())
        .map(|_| rng.random_range(-1.5..1.5))
        .collect();
    (q, v)
}

fn compare(robot: Robot) -> Errors {
    let path = robot.urdf();
    let ours =
        wbc_compiler::urdf::load_model(&path, Root::FreeFlyer).expect("run scripts/setup.sh");
    let mj = load_urdf(&path, &LoadOptions::dynamics_only()).expect("MuJoCo loads the URDF");
    let conv = Convention::new(&ours, &mj).expect("joints match by name");
    let mut probe = Probe::new(&mj);
    let mut data = Data::new(&ours);
    let nv = ours.nv();
    let mut rng = StdRng::seed_from_u64(21);
    let mut err = Errors::default();
    let mut jf = vec![0.0; 6 * nv];
    for _ in 0..STATES {
        let (q, v) = random_state(&ours, &mut rng);
        let (mut qpos, mut qvel) = (vec![0.0; mj.nq() as usize], vec![0.0; nv]);
        conv.qpos_from_q(&q, &mut qpos);
        conv.qvel_from_v(&q, &v, &mut qvel);
        probe.set_state(&qpos, &qvel);
        dynamics::compute_all(&ours, &mut data, &q, &v);

        let m_mj = probe.mass_matrix();
        let m = conv.mass_ours_from_mj(&q, &m_mj);
        err.add("M", &data.mass_matrix, m.as_slice());
        let mut g = vec![0.0; nv];
        conv.force_ours_from_mj(&q, probe.gravity().as_slice(), &mut g);
        err.add("gravity g(q)", &data.gravity, &g);
        let n = conv.bias_ours_from_mj(&q, &v, &m_mj, probe.bias().as_slice());
        err.add("bias n(q,v)", &data.nonlinear, n.as_slice());
        err.add("CoM", data.com.as_slice(), probe.com().as_slice());
        let jc = conv.jacobian_ours_from_mj(&q, &probe.com_jacobian());
        err.add("CoM Jacobian", &data.com_jacobian, jc.as_slice());

        for name in robot.end_effectors() {
            let f = ours.frame_index(name).expect("frame");
            let body = probe.body_id(name).expect("MuJoCo body of the same name");
            let (p, rot) = probe.body_placement(body);
            let x = dynamics::frame_placement(&ours, &data, f);
            err.add("frame position", x.trans.as_slice(), p.as_slice());
            err.add("frame rotation", x.rot.as_slice(), rot.as_slice());
            let (jp, jr) = probe.jacobian(body, &p);
            let mut j_mj = DMatrix::zeros(6, nv);
            j_mj.rows_mut(0, 3).copy_from(&jp);
            j_mj.rows_mut(3, 3).copy_from(&jr);
            dynamics::frame_jacobian(&ours, &data, f, Reference::WorldAligned, &mut jf);
            err.add(
                "frame Jacobian",
                &jf,
                conv.jacobian_ours_from_mj(&q, &j_mj).as_slice(),
            );
            let (a, alpha) = probe.drift(body, &p);
            let jdot_qvel = DVector::from_iterator(6, a.iter().chain(alpha.iter()).copied());
            let d = conv.drift_ours_from_mj(&q, &v, &j_mj, &jdot_qvel);
            let d_ours = dynamics::frame_drift(&ours, &data, f, Reference::WorldAligned);
            let ours6 = [d_ours.lin.as_slice(), d_ours.ang.as_slice()].concat();
            err.add("frame drift J̇v", &ours6, d.as_slice());
        }
    }
    err
}

fn check(robot: Robot) {
    let err = compare(robot);
    println!("{} vs MuJoCo 3.17, {STATES} random states:", robot.name());
    for (what, e) in &err.0 {
        println!("  {what:<16} max rel err {e:.2e}");
    }
    for (what, e) in &err.0 {
        assert!(
            *e <= TOL,
            "{}: {what} relative error {e:e} > {TOL:e}",
            robot.name()
        );
    }
    assert_eq!(err.0.len(), 9, "every quantity compared");
}

#[test]
fn talos_dynamics_match_mujoco() {
    check(Robot::Talos);
}

#[test]
fn g1_dynamics_match_mujoco() {
    check(Robot::G1);
}
