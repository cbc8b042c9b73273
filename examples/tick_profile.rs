//! Times 20,000 control ticks of TALOS and G1 standing (`examples/talos_tick.toml`,
//! `examples/g1_tick.toml`: dense backend, two wrench-cone feet, CoM, torso orientation, posture)
//! with a CoM moving sideways; prints median and p99 of the tick and its split into dynamics,
//! assembly and solve, plus the QP iterations.
//!
//! `cargo run --release --example tick_profile`

#![allow(clippy::needless_range_loop)]

#[path = "../tests/common/mod.rs"]
mod common;

use common::SwayingTick;
use std::time::Instant;
use wbc::compiler::robots::Robot;

fn pct(v: &mut [f64], p: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * p) as usize] * 1e6
}

fn main() {
    let only = std::env::var("WBC_ROBOT").ok();
    for robot in Robot::ALL {
        if only.as_deref().is_some_and(|o| o != robot.name()) {
            continue;
        }
        let mut s = SwayingTick::standing(robot);
        let n: usize = std::env::var("WBC_TICKS")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(20_000);
        let (mut total, mut dynm, mut asm, mut sol, mut its) =
            (vec![], vec![], vec![], vec![], vec![]);
        for _ in 0..n {
            s.sway();
            let t = Instant::now();
            let info = s.step().expect("tick");
            total.push(t.elapsed().as_secs_f64());
            dynm.push(info.dynamics_time);
            asm.push(info.assembly_time);
            sol.push(info.solve_time);
            its.push(info.iterations as f64 * 1e-6);
        }
        println!(
            "{:5}: tick median {:6.1} µs p99 {:6.1} µs | dynamics {:5.1} | assembly {:5.1} | solve {:5.1} µs (medians) | iterations median {:.0} | n = {} vars, {} eq, {} ineq",
            robot.name(),
            pct(&mut total, 0.5),
            pct(&mut total, 0.99),
            pct(&mut dynm, 0.5),
            pct(&mut asm, 0.5),
            pct(&mut sol, 0.5),
            pct(&mut its, 0.5),
            s.ctl.n(),
            s.ctl.level_problem(0).m_eq(),
            s.ctl.level_problem(0).m_in(),
        );
    }
}
