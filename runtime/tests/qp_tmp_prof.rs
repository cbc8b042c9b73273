use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::*;
use faer::linalg::triangular_solve::*;
use faer::{Mat, Par};
use std::time::Instant;
use wbc_runtime::qp::synthetic::*;
use wbc_runtime::qp::*;

#[test]
fn prof() {
    for effort in [5.0, 20.0, 50.0, 100.0] {
        let qp = wbc_like(3, effort);
        let mut d = DenseBackend::for_problem(&qp, DenseOptions::default());
        let mut x = vec![0.0; 62];
        let i = d.solve(&qp, &mut x).unwrap();
        println!(
            "effort {effort}: active {} iters {}",
            i.active_set_size, i.iterations
        );
    }
    let qp = wbc_like(3, 5.0);
    let n = 62;
    let mut l = Mat::<f64>::zeros(n, n);
    let mut buf = MemBuffer::new(cholesky_in_place_scratch::<f64>(
        n,
        Par::Seq,
        Default::default(),
    ));
    let mut ge = Mat::<f64>::zeros(n, 18);
    let mut gi = Mat::<f64>::zeros(n, 34);
    let reps = 20000;
    let t = Instant::now();
    for _ in 0..reps {
        l.copy_from(qp.h());
        cholesky_in_place(
            l.as_mut(),
            LltRegularization::default(),
            Par::Seq,
            MemStack::new(&mut buf),
            Default::default(),
        )
        .unwrap();
    }
    println!(
        "chol {:.2} us",
        t.elapsed().as_secs_f64() * 1e6 / reps as f64
    );
    let t = Instant::now();
    for _ in 0..reps {
        ge.copy_from(qp.a().transpose());
        solve_lower_triangular_in_place(l.as_ref(), ge.as_mut(), Par::Seq);
    }
    println!(
        "trsm 18 {:.2} us",
        t.elapsed().as_secs_f64() * 1e6 / reps as f64
    );
    let t = Instant::now();
    for _ in 0..reps {
        gi.copy_from(qp.c().transpose());
        solve_lower_triangular_in_place(l.as_ref(), gi.as_mut(), Par::Seq);
    }
    println!(
        "trsm 34 {:.2} us",
        t.elapsed().as_secs_f64() * 1e6 / reps as f64
    );
    let mut d = DenseBackend::for_problem(&qp, DenseOptions::default());
    let mut q2 = qp.clone();
    let t = Instant::now();
    for _ in 0..reps {
        q2.h_mut();
        d.reset();
        d.solve(&q2, &mut vec![0.0; 62]).unwrap();
    }
    println!(
        "solve cold {:.2} us",
        t.elapsed().as_secs_f64() * 1e6 / reps as f64
    );
}
#[test]
fn prof2() {
    let qp = wbc_like(3, 5.0);
    let mut d = DenseBackend::for_problem(&qp, DenseOptions::default());
    let reps = 20000;
    let t = Instant::now();
    for _ in 0..reps {
        d.tmp_factor(&qp);
    }
    println!(
        "factor {:.2} us",
        t.elapsed().as_secs_f64() * 1e6 / reps as f64
    );
    let t = Instant::now();
    for _ in 0..reps {
        qp.check_finite().unwrap();
    }
    println!(
        "check_finite {:.2} us",
        t.elapsed().as_secs_f64() * 1e6 / reps as f64
    );
    let mut x = vec![0.0; 62];
    let mut dd = DenseBackend::for_problem(
        &qp,
        DenseOptions {
            warm_start: false,
            ..Default::default()
        },
    );
    dd.solve(&qp, &mut x).unwrap();
    let t = Instant::now();
    for _ in 0..reps {
        dd.solve(&qp, &mut x).unwrap();
    }
    println!(
        "cold no refactor {:.2} us",
        t.elapsed().as_secs_f64() * 1e6 / reps as f64
    );
}
#[test]
fn prof3() {
    use faer::linalg::matmul::matmul;
    use faer::{Accum, ColMut, ColRef};
    let n = 62;
    let q = 20;
    let a = Mat::<f64>::from_fn(n, q, |i, j| (i * 7 + j) as f64 * 1e-3);
    let x = vec![1.0; q];
    let xt = vec![1.0; n];
    let mut y = vec![0.0; n];
    let mut yt = vec![0.0; q];
    let reps = 200000;
    let t = Instant::now();
    for _ in 0..reps {
        matmul(
            ColMut::from_slice_mut(&mut y),
            Accum::Add,
            a.as_ref(),
            ColRef::from_slice(&x),
            -1.0,
            Par::Seq,
        );
    }
    println!(
        "gemv colmajor 62x20 {:.1} ns",
        t.elapsed().as_secs_f64() * 1e9 / reps as f64
    );
    let t = Instant::now();
    for _ in 0..reps {
        matmul(
            ColMut::from_slice_mut(&mut yt),
            Accum::Replace,
            a.as_ref().transpose(),
            ColRef::from_slice(&xt),
            1.0,
            Par::Seq,
        );
    }
    println!(
        "gemv rowmajor 20x62 {:.1} ns",
        t.elapsed().as_secs_f64() * 1e9 / reps as f64
    );
    let t = Instant::now();
    for _ in 0..reps {
        for j in 0..q {
            let c = a.col_as_slice(j);
            let s = x[j];
            for (yi, &ci) in y.iter_mut().zip(c) {
                *yi -= s * ci;
            }
        }
        std::hint::black_box(&mut y);
    }
    println!(
        "manual axpy 62x20 {:.1} ns",
        t.elapsed().as_secs_f64() * 1e9 / reps as f64
    );
    let l = Mat::<f64>::from_fn(n, n, |i, j| {
        if i == j {
            2.0
        } else if i > j {
            0.01
        } else {
            0.0
        }
    });
    let mut v = vec![1.0; n];
    let t = Instant::now();
    for _ in 0..reps / 10 {
        solve_lower_triangular_in_place(
            l.as_ref(),
            ColMut::from_slice_mut(&mut v).as_mat_mut(),
            Par::Seq,
        );
    }
    println!(
        "trsv 62 {:.1} ns",
        t.elapsed().as_secs_f64() * 1e9 / (reps / 10) as f64
    );
    let qp = wbc_like(3, 5.0);
    let t = Instant::now();
    for _ in 0..reps / 10 {
        std::hint::black_box(qp.worst_violation_with(&v, &mut [0.0; 18], &mut [0.0; 34], &mut []));
    }
    println!(
        "worst_violation {:.1} ns",
        t.elapsed().as_secs_f64() * 1e9 / (reps / 10) as f64
    );
}
