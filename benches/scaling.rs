//! Criterion benchmark of how the control tick's cost grows (issue #18 item 3): one tick of every
//! configuration of `examples/scaling/` (`tests/common/scaling.rs`) at its task file's initial
//! state, in group `scaling` with ids `<axis>/<file>` — contacts (TALOS in a deep squat on 2, 4,
//! 6, 8 contacts: soles, hands, thighs on calves, back and head), strict priority levels (TALOS
//! standing, the same five tasks in 1–4 levels) and joints (G1 29, TALOS reduced 32, G1 with
//! hands 43). `cargo bench --bench scaling`; `examples/scaling.rs` (`scripts/bench_scaling.sh`)
//! times the same configurations interleaved, fits the growth and draws it.

#[path = "../tests/common/mod.rs"]
mod common;

use common::scaling::CASES;
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use std::hint::black_box;
use wbc_runtime::controller::Controller;

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("scaling");
    for case in CASES {
        let l = case.load();
        let mut ctl = Controller::new(&l.program).unwrap();
        let mut cmd = ctl.command();
        ctl.step(&l.q, &l.v, &mut cmd).unwrap();
        g.bench_function(BenchmarkId::new(case.axis.name(), case.file), |b| {
            b.iter(|| black_box(ctl.step(&l.q, &l.v, &mut cmd).unwrap().iterations))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
