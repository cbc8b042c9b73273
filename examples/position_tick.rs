//! The position formulation's tick beside the torque formulation's, paired: one task file
//! (`examples/<robot>_balance_position.toml`) compiled both ways, 40 alternating blocks of 1,000
//! ticks each, TALOS and G1 standing; prints both medians and the median ratio of the paired
//! blocks (a shared, noisy machine drifts between blocks, not within a pair). The position
//! controller measures the torque solution's wrenches and torques and its own commanded
//! configuration (stiff servos tracking).
//!
//! `cargo run --release --example position_tick`; `WBC_BLOCKS`, `WBC_ROBOT` and
//! `WBC_FORMULATION=torque|position` (one side only) shorten it for callgrind.

#[path = "../tests/common/mod.rs"]
mod common;

use common::FormulationTwins;
use std::hint::black_box;
use std::time::Instant;
use wbc::compiler::robots::Robot;

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    // `WBC_BLOCKS` shortens the run (e.g. under callgrind); `WBC_ROBOT` picks one robot.
    let blocks: usize = std::env::var("WBC_BLOCKS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(40);
    const TICKS: usize = 1000;
    let only = std::env::var("WBC_ROBOT").ok();
    // `WBC_FORMULATION=torque|position` ticks one side only (for callgrind's instruction counts).
    let side = std::env::var("WBC_FORMULATION").ok();
    let (run_torque, run_position) = (
        side.as_deref() != Some("position"),
        side.as_deref() != Some("torque"),
    );
    for robot in Robot::ALL {
        if only.as_deref().is_some_and(|o| o != robot.name()) {
            continue;
        }
        let mut twins = FormulationTwins::new(robot);
        let mut qm = twins.q.clone();
        let (mut ts, mut ps, mut ratios) = (vec![], vec![], vec![]);
        for _ in 0..blocks {
            let start = Instant::now();
            for _ in 0..TICKS * usize::from(run_torque) {
                black_box(twins.torque_tick());
            }
            let a = start.elapsed().as_secs_f64() / TICKS as f64;
            let start = Instant::now();
            for _ in 0..TICKS * usize::from(run_position) {
                black_box(twins.position_tick(&mut qm));
            }
            let b = start.elapsed().as_secs_f64() / TICKS as f64;
            ts.push(a * 1e6);
            ps.push(b * 1e6);
            ratios.push(b / a);
        }
        let r = median(&mut ratios);
        println!(
            "{}: tick median torque {:.1} µs, position {:.1} µs; position/torque {:.3} (quartiles {:.3}–{:.3}, {blocks} paired blocks of {TICKS})",
            robot.name(),
            median(&mut ts),
            median(&mut ps),
            r,
            ratios[blocks / 4],
            ratios[3 * blocks / 4],
        );
    }
}
