//! Criterion benchmark of a full control tick (dynamics + assembly + solve, dense backend) for
//! TALOS and G1 standing: two wrench-cone feet (`examples/<robot>_tick.toml`) or four corner forces
//! per foot (`examples/<robot>_tick_four_forces.toml`), CoM, torso orientation, posture.

#![allow(clippy::needless_range_loop)]

#[path = "../tests/common/mod.rs"]
mod common;

use common::compile_example;
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use std::hint::black_box;
use wbc_compiler::robots::Robot;
use wbc_runtime::controller::Controller;

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("tick");
    for robot in Robot::ALL {
        for (name, suffix) in [("wrench", ""), ("four_forces", "_four_forces")] {
            let p = compile_example(&format!("{}_tick{suffix}", robot.name()));
            let q = robot.standing(&p.model);
            let v = vec![0.0; p.model.nv()];
            let mut ctl = Controller::new(&p).unwrap();
            let mut cmd = ctl.command();
            ctl.step(&q, &v, &mut cmd).unwrap();
            g.bench_function(BenchmarkId::new(name, robot.name()), |b| {
                b.iter(|| black_box(ctl.step(&q, &v, &mut cmd).unwrap().iterations))
            });
        }
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
