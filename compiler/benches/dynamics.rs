//! Criterion benchmarks of the rigid-body algorithms on TALOS and G1, named as in
//! `bench/pinocchio` so the two can be compared: rnea, crba, jacobians4 (kinematics + 4 frame
//! Jacobians of feet and hands), com_jacobian (CoM + CoM Jacobian), all_terms (a full update).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use std::hint::black_box;
use wbc_compiler::robots::Robot;
use wbc_compiler::urdf::load_model;
use wbc_runtime::dynamics::{self as dyn_, Data, Reference};
use wbc_runtime::model::Root;

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("dynamics");
    for robot in Robot::ALL {
        let model = load_model(robot.urdf(), Root::FreeFlyer).expect("run scripts/setup.sh");
        let frames: Vec<usize> = robot
            .end_effectors()
            .iter()
            .map(|n| model.frame_index(n).expect("frame"))
            .collect();
        let mut rng = StdRng::seed_from_u64(0);
        let mut q = model.neutral();
        let quat: [f64; 4] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
        let n = quat.iter().map(|x| x * x).sum::<f64>().sqrt();
        for (k, x) in quat.iter().enumerate() {
            q[3 + k] = x / n;
        }
        for x in q[7..].iter_mut() {
            *x = rng.random_range(-1.0..1.0);
        }
        let v: Vec<f64> = (0..model.nv())
            .map(|_| rng.random_range(-1.0..1.0))
            .collect();
        let a: Vec<f64> = (0..model.nv())
            .map(|_| rng.random_range(-1.0..1.0))
            .collect();
        let mut data = Data::new(&model);
        let mut jac = vec![0.0; 6 * model.nv()];
        let name = robot.name();
        g.bench_function(BenchmarkId::new("rnea", name), |b| {
            b.iter(|| black_box(dyn_::rnea(&model, &mut data, &q, &v, &a)[0]))
        });
        g.bench_function(BenchmarkId::new("crba", name), |b| {
            b.iter(|| black_box(dyn_::crba(&model, &mut data, &q)[0]))
        });
        g.bench_function(BenchmarkId::new("jacobians4", name), |b| {
            b.iter(|| {
                dyn_::forward_placements(&model, &mut data, &q);
                for &f in &frames {
                    dyn_::frame_jacobian(&model, &data, f, Reference::WorldAligned, &mut jac);
                    black_box(&jac);
                }
            })
        });
        g.bench_function(BenchmarkId::new("com_jacobian", name), |b| {
            b.iter(|| {
                dyn_::com_jacobian(&model, &mut data, &q);
                black_box(data.com_jacobian[0])
            })
        });
        g.bench_function(BenchmarkId::new("all_terms", name), |b| {
            b.iter(|| {
                dyn_::compute_all(&model, &mut data, &q, &v);
                black_box(data.nonlinear[0])
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
