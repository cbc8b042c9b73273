//! The control tick with exact (second-order) friction cones beside the pyramid tick, in one
//! process, in alternating blocks (`scripts/bench_exact_cone.sh`).
//!
//! ```text
//! cargo run --release --example exact_cone_tick [-- --rounds R --ticks N --block B]
//! ```
//!
//! Per robot (TALOS, G1), standing with the CoM reference swaying sideways (as in
//! `examples/tick_profile.rs`), four loops take turns in blocks of `B` ticks:
//!
//! * `pyramid`: `examples/<robot>_tick.toml` (linear cones, dense backend);
//! * `exact`: `examples/<robot>_tick_exact_cone.toml` (the same problem with second-order cones,
//!   dense backend: the sequential linearisation of docs/method.md §5.1);
//! * `pyramid, low μ`, `exact, low μ`: the same two with both feet at a friction coefficient
//!   ([`low_mu`]) the sway's sideways force reaches, so that the cones are active for part of
//!   every sway period.
//!
//! and, with fewer ticks (it is ~100 times slower), `clarabel`: the exact-cone file on the
//! interior-point backend, the oracle. Printed per round and loop: median and p99 (µs), for the
//! exact loops the cone rounds per tick (mean and max), for the low-friction loops the share of
//! ticks with a foot force on its cone's surface; then per robot the medians over rounds and
//! the ratios exact / pyramid (median and range over the rounds).

#![allow(clippy::needless_range_loop)]

#[path = "../tests/common/mod.rs"]
mod common;

use common::{compile_example, SwayingTick};
use std::time::Instant;
use wbc::compiler::robots::Robot;
use wbc::runtime::program::Backend;

/// One timed loop.
struct Loop {
    name: &'static str,
    tick: SwayingTick,
    /// Ticks per block, relative to `B`.
    share: f64,
    times: Vec<f64>,
    rounds: Vec<usize>,
    /// Friction coefficient of both feet.
    mu: f64,
    /// Ticks with a foot's force on its cone's surface (or the pyramid's, within 1e-6).
    on_surface: usize,
}

impl Loop {
    fn new(name: &'static str, robot: Robot, file: &str, backend: Backend, mu: f64) -> Loop {
        let mut p = compile_example(&format!("{}_{file}", robot.name()));
        p.solver.backend = backend;
        let q = robot.standing(&p.model);
        let v = vec![0.0; p.model.nv()];
        let mut tick = SwayingTick::new(&p, q, v).unwrap_or_else(|e| panic!("{name}: {e}"));
        for foot in ["left_foot", "right_foot"] {
            let h = tick.ctl.contact(foot).expect("a foot contact");
            tick.ctl.set_contact_friction(h, mu).expect("friction");
        }
        let share = if backend == Backend::Clarabel {
            0.02
        } else {
            1.0
        };
        Loop {
            name,
            tick,
            share,
            times: Vec::new(),
            rounds: Vec::new(),
            mu,
            on_surface: 0,
        }
    }

    fn run(&mut self, n: usize, record: bool) {
        for _ in 0..n {
            self.tick.sway();
            let t = Instant::now();
            let info = self
                .tick
                .step()
                .unwrap_or_else(|e| panic!("{}: {}", self.name, self.tick.ctl.describe(&e)));
            let dt = t.elapsed().as_secs_f64();
            if record {
                self.times.push(dt);
                self.rounds.push(info.cone_rounds);
                // Wrench-cone feet: (f_x, f_y, f_z, τ) per foot, in the foot's frame.
                let f = self.tick.cmd.forces();
                let mu = self.mu;
                let on = f.chunks(6).any(|w| {
                    // The pyramid is the inner one, |f_x|, |f_y| ≤ μ/√2 f_z.
                    let r = if self.name.starts_with("pyramid") {
                        w[0].abs().max(w[1].abs()) * std::f64::consts::SQRT_2
                    } else {
                        w[0].hypot(w[1])
                    };
                    r >= mu * w[2] * (1.0 - 1e-6)
                });
                self.on_surface += on as usize;
            }
        }
    }
}

/// A friction coefficient at which the sway's sideways force reaches the exact cone for part of
/// every period (TALOS needs up to ~0.02 of its weight sideways, G1 ~0.01).
fn low_mu(robot: Robot) -> f64 {
    match robot {
        Robot::Talos => 0.02,
        _ => 0.005,
    }
}

fn pct(v: &[f64], p: f64) -> f64 {
    let mut v = v.to_vec();
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * p) as usize] * 1e6
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn arg(args: &[String], key: &str, default: usize) -> usize {
    args.iter()
        .position(|a| a == key)
        .and_then(|i| args.get(i + 1))
        .map(|s| s.parse().unwrap_or_else(|_| panic!("{key}: a number")))
        .unwrap_or(default)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let rounds = arg(&args, "--rounds", 5);
    let ticks = arg(&args, "--ticks", 4000);
    let block = arg(&args, "--block", 50);
    println!("# {rounds} rounds of {ticks} ticks per loop (clarabel: 2 %), blocks of {block}");
    for robot in Robot::ALL {
        let mut loops = vec![
            Loop::new("pyramid", robot, "tick", Backend::Dense, 0.3),
            Loop::new("exact", robot, "tick_exact_cone", Backend::Dense, 0.3),
            Loop::new(
                "pyramid, low μ",
                robot,
                "tick",
                Backend::Dense,
                low_mu(robot),
            ),
            Loop::new(
                "exact, low μ",
                robot,
                "tick_exact_cone",
                Backend::Dense,
                low_mu(robot),
            ),
            Loop::new("clarabel", robot, "tick_exact_cone", Backend::Clarabel, 0.3),
        ];
        for l in &mut loops {
            l.run(200, false);
        }
        // Per loop and round: (median, p99).
        let mut stats: Vec<Vec<(f64, f64)>> = vec![Vec::new(); loops.len()];
        for round in 0..rounds {
            for l in &mut loops {
                l.times.clear();
                l.rounds.clear();
                l.on_surface = 0;
            }
            let mut done = 0;
            let mut turn = 0;
            while done < ticks {
                let count = loops.len();
                for i in 0..count {
                    let l = &mut loops[(i + turn) % count];
                    let n = ((block as f64 * l.share).ceil() as usize).max(1);
                    l.run(n, true);
                }
                done += block;
                turn += 1;
            }
            let mut line = format!("{:5} round {round}:", robot.name());
            for (i, l) in loops.iter().enumerate() {
                let (p50, p99) = (pct(&l.times, 0.5), pct(&l.times, 0.99));
                stats[i].push((p50, p99));
                line += &format!(" | {} {p50:.1} / {p99:.1} µs", l.name);
                if l.mu < 0.3 {
                    let share = 100.0 * l.on_surface as f64 / l.times.len() as f64;
                    line += &format!(" [{share:.0} % of ticks on a cone's surface]");
                }
                if l.name.starts_with("exact") {
                    let mean = l.rounds.iter().sum::<usize>() as f64 / l.rounds.len() as f64;
                    let max = l.rounds.iter().max().copied().unwrap_or(0);
                    line += &format!(" ({mean:.2} rounds, max {max})");
                }
            }
            println!("{line}");
        }
        let med = |i: usize, k: usize| {
            let mut v: Vec<f64> = stats[i]
                .iter()
                .map(|s| if k == 0 { s.0 } else { s.1 })
                .collect();
            median(&mut v)
        };
        let mut line = format!("{:5} medians over rounds (median / p99 µs):", robot.name());
        for (i, l) in loops.iter().enumerate() {
            line += &format!(" | {} {:.1} / {:.1}", l.name, med(i, 0), med(i, 1));
        }
        println!("{line}");
        let ratio = |a: usize, b: usize| {
            let mut r: Vec<f64> = stats[a]
                .iter()
                .zip(&stats[b])
                .map(|(x, y)| x.0 / y.0)
                .collect();
            let (lo, hi) = r
                .iter()
                .fold((f64::MAX, f64::MIN), |(l, h), &x| (l.min(x), h.max(x)));
            (median(&mut r), lo, hi)
        };
        let (r, lo, hi) = ratio(1, 0);
        let (ra, loa, hia) = ratio(3, 2);
        let (rc, _, _) = ratio(4, 1);
        println!(
            "{:5} exact / pyramid: {r:.2} ({lo:.2}–{hi:.2}); at low μ: {ra:.2} ({loa:.2}–{hia:.2}); clarabel / exact: {rc:.0}",
            robot.name()
        );
    }
}
