//! Criterion benchmark: compiling `examples/talos_balance.toml` end to end (spec parse, URDF
//! parse, resolution, layout).

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use wbc_compiler::compile_file;
use wbc_spec::SourceMap;

fn bench(c: &mut Criterion) {
    let spec = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../examples/talos_balance.toml"
    );
    c.bench_function("compile/talos_balance", |b| {
        b.iter(|| {
            let mut sources = SourceMap::new();
            let r = compile_file(black_box(spec), &mut sources);
            assert!(r.is_ok(), "run scripts/setup.sh");
            r
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
