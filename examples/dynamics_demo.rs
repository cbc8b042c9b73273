//! Loads TALOS and G1 from their URDFs into our model and into MuJoCo, runs a full dynamics
//! update at a random state, and prints what agrees and how long it takes.
//!
//! `cargo run --release --example dynamics_demo`

#![allow(clippy::needless_range_loop)]

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use std::time::Instant;
use wbc::compiler::robots::Robot;
use wbc::runtime::dynamics::{self, Data, Reference};
use wbc::runtime::model::Root;
use wbc_sim::convention::Convention;
use wbc_sim::load::{load_urdf, LoadOptions};
use wbc_sim::probe::Probe;

fn main() {
    for robot in Robot::ALL {
        let path = robot.urdf();
        let model = match wbc::compiler::urdf::load_model(&path, Root::FreeFlyer) {
            Ok(m) => m,
            Err(e) => {
                eprintln!("{e}\nhint: run scripts/setup.sh first");
                std::process::exit(2);
            }
        };
        let mj = load_urdf(&path, &LoadOptions::dynamics_only()).expect("MuJoCo loads the URDF");
        let conv = Convention::new(&model, &mj).expect("joints match by name");
        let mut rng = StdRng::seed_from_u64(1);
        let mut q = model.neutral();
        q[2] = 1.0;
        for x in q[7..].iter_mut() {
            *x = rng.random_range(-0.3..0.3);
        }
        let v: Vec<f64> = (0..model.nv())
            .map(|_| rng.random_range(-1.0..1.0))
            .collect();
        let mut data = Data::new(&model);
        let n = 20_000;
        let t = Instant::now();
        for _ in 0..n {
            dynamics::compute_all(&model, &mut data, &q, &v);
        }
        let us = t.elapsed().as_secs_f64() * 1e6 / n as f64;

        let mut probe = Probe::new(&mj);
        let (mut qpos, mut qvel) = (vec![0.0; mj.nq() as usize], vec![0.0; model.nv()]);
        conv.qpos_from_q(&q, &mut qpos);
        conv.qvel_from_v(&q, &v, &mut qvel);
        probe.set_state(&qpos, &qvel);
        let m_mj = conv.mass_ours_from_mj(&q, &probe.mass_matrix());
        let n_mj = conv.bias_ours_from_mj(&q, &v, &probe.mass_matrix(), probe.bias().as_slice());
        let dm = m_mj
            .iter()
            .zip(&data.mass_matrix)
            .fold(0.0_f64, |a, (x, y)| a.max((x - y).abs()));
        let dn = n_mj
            .iter()
            .zip(&data.nonlinear)
            .fold(0.0_f64, |a, (x, y)| a.max((x - y).abs()));
        println!(
            "{}: nq={} nv={} mass={:.3} kg  CoM=({:.4}, {:.4}, {:.4}) m",
            robot.name(),
            model.nq(),
            model.nv(),
            data.mass,
            data.com.x,
            data.com.y,
            data.com.z
        );
        for name in robot.end_effectors() {
            let f = model.frame_index(name).expect("frame");
            let x = dynamics::frame_placement(&model, &data, f);
            let vel = dynamics::frame_velocity(&model, &data, f, Reference::WorldAligned);
            println!(
                "  {name:<26} at ({:+.4}, {:+.4}, {:+.4}) m, speed {:.3} m/s",
                x.trans.x,
                x.trans.y,
                x.trans.z,
                vel.lin.norm()
            );
        }
        println!("  vs MuJoCo: max |ΔM| = {dm:.1e}, max |Δn| = {dn:.1e};  full update {us:.2} µs");
    }
}
