//! Dense active-set vs clarabel on the TSID TALOS-standing QP shape (62 vars, 18 eq, 34 ineq),
//! for a lightly constrained tick (2 active friction rows) and a heavily constrained one (18).
//!
//! * `dense_cold`: new matrices every solve (factorization), empty starting set.
//! * `dense_warm`: new matrices every solve, previous active set re-added (a control tick).
//! * `dense_warm_same_matrices`: only `g` changes: factorizations reused (cascade levels).
//! * `clarabel`: interior point, structure built once, values updated every solve (clarabel has
//!   no warm start, so cold = warm).
//!
//! Medians: `target/criterion/qp_<case>/<bench>/new/estimates.json`.

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use wbc_runtime::qp::synthetic::{wbc_like, WBC_N};
use wbc_runtime::qp::{ClarabelBackend, ClarabelOptions, DenseBackend, DenseOptions, QpBackend};

fn bench(c: &mut Criterion) {
    for (case, effort) in [("light", 5.0), ("heavy", 20.0)] {
        let mut qp = wbc_like(3, effort);
        let g0 = qp.g().to_vec();
        let mut x = vec![0.0; WBC_N];
        let mut dense = DenseBackend::for_problem(&qp, DenseOptions::default());
        let mut clar = ClarabelBackend::new(&qp, ClarabelOptions::default());
        let cold = {
            dense.reset();
            qp.h_mut();
            dense.solve(&qp, &mut x).unwrap()
        };
        let warm = {
            qp.h_mut();
            dense.solve(&qp, &mut x).unwrap()
        };
        let reuse = dense.solve(&qp, &mut x).unwrap();
        let ci = clar.solve(&qp, &mut x).unwrap();
        eprintln!(
            "{case} (62/18/34): active inequalities {}; dense iterations cold {} / warm {} / \
             same matrices {}; clarabel {} IP iterations",
            cold.active_set_size, cold.iterations, warm.iterations, reuse.iterations, ci.iterations
        );

        let mut group = c.benchmark_group(format!("qp_{case}"));
        group.bench_function("dense_cold", |b| {
            b.iter(|| {
                dense.reset();
                qp.h_mut();
                black_box(dense.solve(black_box(&qp), &mut x).unwrap());
            })
        });
        group.bench_function("dense_warm", |b| {
            b.iter(|| {
                qp.h_mut();
                black_box(dense.solve(black_box(&qp), &mut x).unwrap());
            })
        });
        let mut k = 0u32;
        group.bench_function("dense_warm_same_matrices", |b| {
            b.iter(|| {
                k = k.wrapping_add(1);
                qp.g_mut()[0] = g0[0] * (1.0 + 1e-3 * (k % 2) as f64);
                black_box(dense.solve(black_box(&qp), &mut x).unwrap());
            })
        });
        group.bench_function("clarabel", |b| {
            b.iter(|| {
                black_box(clar.solve(black_box(&qp), &mut x).unwrap());
            })
        });
        group.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
