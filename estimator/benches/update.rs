//! One `Estimator::update` (IMU prediction + leg-kinematics update of 2 feet, N = 21) on TALOS
//! (`examples/talos_balance.toml`, nv = 38) and G1 (`examples/g1_balance.toml`, nv = 35),
//! standing, with noisy readings cycled from a precomputed table so that every update does the
//! full work. Medians: `target/criterion/estimator_update/<robot>/new/estimates.json`.

use criterion::{criterion_group, criterion_main, Criterion};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use std::hint::black_box;
use wbc_compiler::robots::Robot;
use wbc_estimator::{Estimator, EstimatorConfig, Measurement};

fn compile(name: &str) -> wbc_runtime::program::Program {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../examples")
        .join(format!("{name}.toml"));
    let mut sources = wbc_spec::SourceMap::new();
    match wbc_compiler::compile_file(&path, &mut sources) {
        Ok((program, _)) => program,
        Err(d) => panic!("{name} does not compile:\n{}", d.render(&sources)),
    }
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("estimator_update");
    for (robot, example) in [(Robot::Talos, "talos_balance"), (Robot::G1, "g1_balance")] {
        let program = compile(example);
        let model = &program.model;
        let feet: Vec<usize> = program.contacts.iter().map(|c| c.frame).collect();
        let q0 = robot.standing(model);
        let mut est = Estimator::new(model, &feet, None, EstimatorConfig::default()).unwrap();
        est.reset(&q0, &vec![0.0; model.nv()]).unwrap();
        let mut rng = StdRng::seed_from_u64(1);
        let nj = model.nj();
        let table: Vec<(Vec<f64>, [f64; 3], [f64; 3])> = (0..64)
            .map(|_| {
                let jq = q0[7..]
                    .iter()
                    .map(|x| x + 1e-4 * (rng.random::<f64>() - 0.5))
                    .collect();
                let mut n = || 0.01 * (rng.random::<f64>() - 0.5);
                (jq, [n(), n(), n()], [n(), n(), 9.81 + n()])
            })
            .collect();
        let jv = vec![0.0; nj];
        let force = [300.0, 300.0];
        let (mut q, mut v) = (vec![0.0; model.nq()], vec![0.0; model.nv()]);
        let mut k = 0;
        group.bench_function(robot.name(), |b| {
            b.iter(|| {
                let (jq, gyro, accel) = &table[k % table.len()];
                k += 1;
                let m = Measurement {
                    joint_q: jq,
                    joint_v: &jv,
                    gyro: *gyro,
                    accel: *accel,
                    foot_force: &force,
                };
                est.update(black_box(&m), 1e-3, &mut q, &mut v).unwrap();
                black_box(&q);
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
