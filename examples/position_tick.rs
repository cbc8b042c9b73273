//! The position formulation's tick beside the torque formulation's, paired: one task file
//! (`examples/<robot>_balance_position.toml`) compiled both ways, 40 alternating blocks of 1,000
//! ticks each, TALOS and G1 standing; prints both medians and the median ratio of the paired
//! blocks (a shared, noisy machine drifts between blocks, not within a pair). The position
//! controller measures the torque solution's wrenches and torques and its own commanded
//! configuration (stiff servos tracking).
//!
//! `cargo run --release --example position_tick`

#[path = "../tests/common/mod.rs"]
mod common;

use common::{compile_example, compile_example_as};
use std::hint::black_box;
use std::time::Instant;
use wbc::compiler::robots::Robot;
use wbc::runtime::controller::Controller;

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    const BLOCKS: usize = 40;
    const TICKS: usize = 1000;
    for robot in Robot::ALL {
        let file = format!("{}_balance_position", robot.name());
        let torque = compile_example_as(&file, "inverse_dynamics");
        let q = robot.standing(&torque.model);
        let v = vec![0.0; torque.model.nv()];
        let mut t = Controller::new(&torque).unwrap();
        let mut tc = t.command();
        t.step(&q, &v, &mut tc).unwrap();
        let position = compile_example(&file);
        let mut p = Controller::new(&position).unwrap();
        let mut pc = p.command();
        for c in &position.contacts {
            let w = t.contact_wrench(t.contact(&c.name).unwrap(), &tc);
            p.set_measured_wrench(p.contact(&c.name).unwrap(), &w[..c.motion_dim()])
                .unwrap();
        }
        p.set_measured_torques(tc.tau()).unwrap();
        p.step(&q, &v, &mut pc).unwrap();
        let mut qm = q.clone();
        let (mut ts, mut ps, mut ratios) = (vec![], vec![], vec![]);
        for _ in 0..BLOCKS {
            let start = Instant::now();
            for _ in 0..TICKS {
                black_box(t.step(&q, &v, &mut tc).unwrap());
            }
            let a = start.elapsed().as_secs_f64() / TICKS as f64;
            let start = Instant::now();
            for _ in 0..TICKS {
                qm.copy_from_slice(p.position_report().unwrap().configuration);
                black_box(p.step(&qm, &v, &mut pc).unwrap());
            }
            let b = start.elapsed().as_secs_f64() / TICKS as f64;
            ts.push(a * 1e6);
            ps.push(b * 1e6);
            ratios.push(b / a);
        }
        let r = median(&mut ratios);
        println!(
            "{}: tick median torque {:.1} µs, position {:.1} µs; position/torque {:.3} (quartiles {:.3}–{:.3}, {BLOCKS} paired blocks of {TICKS})",
            robot.name(),
            median(&mut ts),
            median(&mut ps),
            r,
            ratios[BLOCKS / 4],
            ratios[3 * BLOCKS / 4],
        );
    }
}
