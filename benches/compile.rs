//! Criterion benchmark of compiling a task file (issue #18 item 5): `examples/talos_walk.toml`
//! (TALOS walking: two wrench-cone feet, CoM, torso, two foot poses, posture, two levels)
//! through `wbc_compiler::compile_file` — reading and parsing the TOML, reading and parsing
//! TALOS's URDF (no cache kept between iterations), resolving frames and joints, and building
//! the program; then the same followed by `Controller::new` (the runtime's one-time
//! allocation of every buffer), and `wbc::check::check_file` (what `wbc-compile` runs: the
//! compilation plus the checks at rest and a dry first tick); and, for the split, the URDF
//! alone (`wbc_compiler::urdf::load_model`: reading, XML parsing, the kinematic model).
//!
//! `cargo bench --bench compile`

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::path::PathBuf;
use wbc_runtime::controller::Controller;

fn spec() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("examples/talos_walk.toml")
}

fn bench(c: &mut Criterion) {
    let path = spec();
    let mut g = c.benchmark_group("compile");
    g.bench_function("talos_walk", |b| {
        b.iter(|| {
            let mut sources = wbc_spec::SourceMap::new();
            let (p, _) = wbc_compiler::compile_file(&path, &mut sources).expect("compiles");
            black_box(p.model.nv())
        })
    });
    g.bench_function("talos_walk + Controller::new", |b| {
        b.iter(|| {
            let mut sources = wbc_spec::SourceMap::new();
            let (p, _) = wbc_compiler::compile_file(&path, &mut sources).expect("compiles");
            black_box(Controller::new(&p).expect("a controller").n())
        })
    });
    g.bench_function("talos_walk check (wbc-compile)", |b| {
        b.iter(|| {
            let mut sources = wbc_spec::SourceMap::new();
            let (p, _) = wbc::check::check_file(&path, &mut sources).expect("checks");
            black_box(p.model.nv())
        })
    });
    let urdf = wbc_compiler::robots::Robot::Talos.urdf();
    g.bench_function("talos_reduced.urdf alone", |b| {
        b.iter(|| {
            let m = wbc_compiler::urdf::load_model(&urdf, wbc_runtime::model::Root::FreeFlyer)
                .expect("a model");
            black_box(m.nv())
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
