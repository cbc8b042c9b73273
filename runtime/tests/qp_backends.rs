//! Dense active-set and clarabel QP backends: agreement, KKT conditions, warm start, failures.

#![allow(clippy::needless_range_loop)]

use wbc_runtime::qp::synthetic::{planted_qp, wbc_like, WBC_M_EQ, WBC_M_IN, WBC_N};
use wbc_runtime::qp::{
    ClarabelBackend, ClarabelOptions, ConstraintRef, DenseBackend, DenseOptions, Duals, Numerical,
    QpBackend, QpError, QpField, QpProblem,
};

/// Largest KKT violation: stationarity, primal feasibility, dual sign, complementarity.
fn kkt_error(qp: &QpProblem, x: &[f64], d: &Duals) -> f64 {
    let n = qp.n();
    let mut r = vec![0.0; n];
    qp.h_times(x, &mut r);
    for j in 0..n {
        r[j] += qp.g()[j];
        for i in 0..qp.m_eq() {
            r[j] += qp.a()[(i, j)] * d.y_eq[i];
        }
        for i in 0..qp.m_in() {
            r[j] += qp.c()[(i, j)] * d.y_in[i];
        }
        let mut off = 0;
        for &dim in qp.cone_dims() {
            for k in off..off + dim {
                r[j] -= qp.cone_k()[(k, j)] * d.y_cone[k];
            }
            off += dim;
        }
    }
    let scale = 1.0 + qp.g().iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let mut err = r.iter().fold(0.0f64, |m, v| m.max(v.abs())) / scale;
    err = err.max(qp.max_violation(x));
    for i in 0..qp.m_in() {
        let cx: f64 = (0..n).map(|j| qp.c()[(i, j)] * x[j]).sum();
        let y = d.y_in[i];
        if y > 0.0 {
            // Upper side active: u finite, complementary slack.
            err = err.max(if qp.u()[i].is_finite() {
                y * (qp.u()[i] - cx).abs()
            } else {
                y
            });
        } else if y < 0.0 {
            err = err.max(if qp.l()[i].is_finite() {
                -y * (cx - qp.l()[i]).abs()
            } else {
                -y
            });
        }
    }
    err
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
}

fn dense_for(qp: &QpProblem) -> DenseBackend {
    DenseBackend::for_problem(qp, DenseOptions::default())
}

#[test]
fn dense_and_clarabel_agree_on_random_wbc_sized_qps() {
    for (seed, frac) in [(1, 0.0), (2, 0.0), (3, 0.3), (4, 0.5), (5, 0.7), (6, 0.4)] {
        let p = planted_qp(seed, 60, 18, 34, frac);
        let qp = &p.qp;
        let mut x_d = vec![0.0; 60];
        let mut x_c = vec![0.0; 60];
        let mut dense = dense_for(qp);
        let mut clar = ClarabelBackend::new(qp, ClarabelOptions::default());
        let info_d = dense.solve(qp, &mut x_d).expect("dense");
        let info_c = clar.solve(qp, &mut x_c).expect("clarabel");
        assert_eq!(info_d.active_set_size, p.active, "seed {seed}");
        if frac == 0.0 {
            assert_eq!(info_d.active_set_size, 0);
        }
        assert!(max_diff(&x_d, &p.x) < 1e-8, "dense vs planted, seed {seed}");
        assert!(
            max_diff(&x_d, &x_c) < 1e-6,
            "dense vs clarabel, seed {seed}"
        );
        assert!(max_diff(&dense.duals().y_in, &p.y_in) < 1e-7);
        assert!(max_diff(&dense.duals().y_eq, &p.y_eq) < 1e-7);
        assert!(max_diff(&dense.duals().y_in, &clar.duals().y_in) < 1e-5);
        assert!(
            kkt_error(qp, &x_d, dense.duals()) < 1e-9,
            "dense KKT, seed {seed}"
        );
        assert!(
            kkt_error(qp, &x_c, clar.duals()) < 1e-6,
            "clarabel KKT, seed {seed}"
        );
        assert!(
            (info_d.objective - info_c.objective).abs() < 1e-6 * (1.0 + info_d.objective.abs())
        );
        assert!(info_d.primal_residual < 1e-9);
    }
}

#[test]
fn dense_and_clarabel_agree_on_wbc_shaped_qps() {
    for (seed, effort) in [(11, 0.1), (12, 1.0), (13, 5.0), (14, 20.0)] {
        let qp = wbc_like(seed, effort);
        let mut x_d = vec![0.0; WBC_N];
        let mut x_c = vec![0.0; WBC_N];
        let mut dense = dense_for(&qp);
        let mut clar = ClarabelBackend::new(&qp, ClarabelOptions::default());
        let info = dense.solve(&qp, &mut x_d).expect("dense");
        clar.solve(&qp, &mut x_c).expect("clarabel");
        assert!(
            max_diff(&x_d, &x_c) < 1e-6 * (1.0 + x_d.iter().fold(0.0f64, |m, v| m.max(v.abs()))),
            "seed {seed}: {} (active {})",
            max_diff(&x_d, &x_c),
            info.active_set_size
        );
        assert!(kkt_error(&qp, &x_d, dense.duals()) < 1e-8);
        assert_eq!((qp.n(), qp.m_eq(), qp.m_in()), (WBC_N, WBC_M_EQ, WBC_M_IN));
    }
}

#[test]
fn warm_start_reduces_iterations_on_perturbed_resolve() {
    let p = planted_qp(21, 60, 18, 34, 0.4);
    let mut qp = p.qp.clone();
    let mut x = vec![0.0; 60];
    let mut warm = dense_for(&qp);
    let mut cold = DenseBackend::for_problem(
        &qp,
        DenseOptions {
            warm_start: false,
            ..DenseOptions::default()
        },
    );
    warm.solve(&qp, &mut x).unwrap();
    // Perturb the vectors only (matrices unchanged: factorization reuse).
    for (k, g) in qp.g_mut().iter_mut().enumerate() {
        *g += 1e-3 * ((k as f64) * 0.7).sin();
    }
    for (k, b) in qp.b_mut().iter_mut().enumerate() {
        *b += 1e-3 * ((k as f64) * 1.3).cos();
    }
    let mut xw = vec![0.0; 60];
    let mut xc = vec![0.0; 60];
    let iw = warm.solve(&qp, &mut xw).unwrap();
    let ic = cold.solve(&qp, &mut xc).unwrap();
    assert!(iw.warm_started && iw.factorization_reused);
    assert!(!ic.warm_started);
    assert!(
        iw.iterations < ic.iterations,
        "warm {} cold {}",
        iw.iterations,
        ic.iterations
    );
    assert!(max_diff(&xw, &xc) < 1e-9);

    // Perturb the matrices too: the previous active set is re-added; same solution as cold.
    {
        let mut h = qp.h_mut();
        for i in 0..60 {
            h[(i, i)] += 1e-3;
        }
    }
    let mut c = qp.c_mut();
    c[(0, 0)] += 1e-3;
    let iw = warm.solve(&qp, &mut xw).unwrap();
    let ic = cold.solve(&qp, &mut xc).unwrap();
    assert!(iw.warm_started && !iw.factorization_reused);
    assert!(
        iw.iterations <= ic.iterations,
        "warm {} cold {}",
        iw.iterations,
        ic.iterations
    );
    assert!(max_diff(&xw, &xc) < 1e-9);
}

#[test]
fn warm_start_survives_active_set_changes() {
    // Large perturbations change the active set; the warm solver must still be exact.
    let base = planted_qp(31, 40, 10, 30, 0.5);
    let mut qp = base.qp.clone();
    let mut warm = dense_for(&qp);
    let mut clar = ClarabelBackend::new(&qp, ClarabelOptions::default());
    let mut xw = vec![0.0; 40];
    let mut xc = vec![0.0; 40];
    for step in 0..20 {
        for (k, g) in qp.g_mut().iter_mut().enumerate() {
            *g = base.qp.g()[k] + 2.0 * ((k * 7 + step * 3) as f64).sin();
        }
        if step % 3 == 0 {
            let mut h = qp.h_mut();
            h[(0, 0)] += 0.01;
        }
        warm.solve(&qp, &mut xw).unwrap();
        clar.solve(&qp, &mut xc).unwrap();
        assert!(max_diff(&xw, &xc) < 1e-6, "step {step}");
        assert!(kkt_error(&qp, &xw, warm.duals()) < 1e-9);
    }
}

#[test]
fn equality_only_and_unconstrained() {
    let p = planted_qp(41, 30, 12, 0, 0.0);
    let mut x = vec![0.0; 30];
    let mut d = dense_for(&p.qp);
    let info = d.solve(&p.qp, &mut x).unwrap();
    assert!(max_diff(&x, &p.x) < 1e-9);
    assert_eq!(info.iterations, 12);
    let mut c = ClarabelBackend::new(&p.qp, ClarabelOptions::default());
    let mut xc = vec![0.0; 30];
    c.solve(&p.qp, &mut xc).unwrap();
    assert!(max_diff(&x, &xc) < 1e-6);

    let p = planted_qp(42, 20, 0, 0, 0.0);
    let mut d = dense_for(&p.qp);
    let mut x = vec![0.0; 20];
    let info = d.solve(&p.qp, &mut x).unwrap();
    assert_eq!(info.iterations, 0);
    assert!(max_diff(&x, &p.x) < 1e-9);
}

#[test]
fn redundant_and_degenerate_constraints() {
    // Duplicate an equality row (consistent) and an active inequality row.
    let p = planted_qp(51, 20, 5, 10, 0.5);
    let mut qp = QpProblem::new(20, 6, 11);
    {
        let mut a = qp.a_mut();
        for j in 0..20 {
            for i in 0..5 {
                a[(i, j)] = p.qp.a()[(i, j)];
            }
            a[(5, j)] = 2.0 * p.qp.a()[(2, j)];
        }
    }
    for i in 0..5 {
        qp.b_mut()[i] = p.qp.b()[i];
    }
    qp.b_mut()[5] = 2.0 * p.qp.b()[2];
    let act = (0..10).find(|&i| p.y_in[i] != 0.0).expect("an active row");
    {
        let mut c = qp.c_mut();
        for j in 0..20 {
            for i in 0..10 {
                c[(i, j)] = p.qp.c()[(i, j)];
            }
            c[(10, j)] = p.qp.c()[(act, j)];
        }
    }
    for i in 0..10 {
        qp.l_mut()[i] = p.qp.l()[i];
        qp.u_mut()[i] = p.qp.u()[i];
    }
    qp.l_mut()[10] = p.qp.l()[act];
    qp.u_mut()[10] = p.qp.u()[act];
    {
        let mut h = qp.h_mut();
        h.copy_from(p.qp.h());
    }
    qp.g_mut().copy_from_slice(p.qp.g());
    let mut d = dense_for(&qp);
    let mut x = vec![0.0; 20];
    let info = d.solve(&qp, &mut x).unwrap();
    assert_eq!(info.redundant_equalities, 1);
    assert!(max_diff(&x, &p.x) < 1e-8);
    assert!(kkt_error(&qp, &x, d.duals()) < 1e-8);
    // Second solve through the reuse path (redundant row disables it) is still right.
    let info = d.solve(&qp, &mut x).unwrap();
    assert!(!info.factorization_reused || info.redundant_equalities == 1);
    assert!(max_diff(&x, &p.x) < 1e-8);

    // An inconsistent duplicate equality is infeasible and named.
    qp.b_mut()[5] += 1.0;
    let before = x.clone();
    match d.solve(&qp, &mut x) {
        Err(QpError::Infeasible {
            constraint: Some(ConstraintRef::Eq(5)),
        }) => {}
        other => panic!("expected infeasible equality 5, got {other:?}"),
    }
    assert!(d.conflicts().contains(&ConstraintRef::Eq(2)));
    assert_eq!(x, before, "x untouched on error");
}

#[test]
fn infeasible_inequalities_are_reported_with_their_conflict() {
    // x0 + x1 = 0, x0 ≥ 1, x1 ≥ 1 (and some harmless rows).
    let n = 6;
    let mut qp = QpProblem::new(n, 1, 4);
    {
        let mut h = qp.h_mut();
        for i in 0..n {
            h[(i, i)] = 1.0;
        }
    }
    {
        let mut a = qp.a_mut();
        a[(0, 0)] = 1.0;
        a[(0, 1)] = 1.0;
    }
    {
        let mut c = qp.c_mut();
        c[(0, 0)] = 1.0;
        c[(1, 1)] = 1.0;
        c[(2, 2)] = 1.0;
        c[(3, 3)] = 1.0;
    }
    qp.l_mut().copy_from_slice(&[1.0, 1.0, -5.0, -5.0]);
    qp.u_mut().copy_from_slice(&[f64::INFINITY, 2.0, 5.0, 5.0]);
    let mut d = dense_for(&qp);
    let mut x = vec![7.0; n];
    let err = d.solve(&qp, &mut x).unwrap_err();
    let QpError::Infeasible {
        constraint: Some(c),
    } = err
    else {
        panic!("expected Infeasible, got {err:?}");
    };
    assert!(matches!(
        c,
        ConstraintRef::Lower(0) | ConstraintRef::Lower(1)
    ));
    let conf = d.conflicts();
    for need in [
        ConstraintRef::Eq(0),
        ConstraintRef::Lower(0),
        ConstraintRef::Lower(1),
    ] {
        assert!(conf.contains(&need), "{conf:?} lacks {need:?}");
    }
    assert!(x.iter().all(|&v| v == 7.0), "x untouched, no NaN");
    let mut cl = ClarabelBackend::new(&qp, ClarabelOptions::default());
    assert!(matches!(
        cl.solve(&qp, &mut x),
        Err(QpError::Infeasible {
            constraint: Some(_)
        })
    ));
    // Crossed bounds are caught before any maths.
    qp.l_mut()[2] = 6.0;
    assert_eq!(
        d.solve(&qp, &mut x),
        Err(QpError::Infeasible {
            constraint: Some(ConstraintRef::Lower(2))
        })
    );
    // A feasible problem afterwards still solves (no stale state).
    qp.l_mut().copy_from_slice(&[1.0, -1.0, -5.0, -5.0]);
    let info = d.solve(&qp, &mut x).unwrap();
    assert!(info.primal_residual < 1e-12 && x.iter().all(|v| v.is_finite()));
}

#[test]
fn infeasible_random_problem_never_nan() {
    let p = planted_qp(61, 60, 18, 34, 0.4);
    let mut qp = p.qp.clone();
    // Row 0 duplicated with crossing bounds through row 1.
    let r0: Vec<f64> = (0..60).map(|j| qp.c()[(0, j)]).collect();
    {
        let mut c = qp.c_mut();
        for (j, &v) in r0.iter().enumerate() {
            c[(1, j)] = -v;
        }
    }
    let v0: f64 = (0..60).map(|j| r0[j] * p.x[j]).sum();
    qp.l_mut()[0] = v0 + 1.0;
    qp.u_mut()[0] = f64::INFINITY;
    qp.l_mut()[1] = -v0;
    qp.u_mut()[1] = f64::INFINITY;
    let mut d = dense_for(&qp);
    let mut x = vec![0.0; 60];
    match d.solve(&qp, &mut x) {
        Err(QpError::Infeasible {
            constraint: Some(c),
        }) => {
            assert!(d.conflicts().contains(&c));
            assert!(
                d.conflicts().contains(&ConstraintRef::Lower(0))
                    && d.conflicts().contains(&ConstraintRef::Lower(1)),
                "{:?}",
                d.conflicts()
            );
        }
        other => panic!("expected infeasible, got {other:?}"),
    }
    assert!(x.iter().all(|&v| v == 0.0));
}

#[test]
fn non_finite_inputs_are_rejected_before_any_maths() {
    let p = planted_qp(71, 10, 2, 4, 0.5);
    let mut d = dense_for(&p.qp);
    let mut cl = ClarabelBackend::new(&p.qp, ClarabelOptions::default());
    let mut x = vec![0.0; 10];
    type Poison = fn(&mut QpProblem);
    let cases: [(Poison, QpField); 7] = [
        (|q| q.h_mut()[(3, 2)] = f64::NAN, QpField::H),
        (|q| q.g_mut()[1] = f64::INFINITY, QpField::G),
        (|q| q.a_mut()[(1, 0)] = f64::NAN, QpField::A),
        (|q| q.b_mut()[0] = f64::NAN, QpField::B),
        (|q| q.c_mut()[(2, 9)] = f64::NEG_INFINITY, QpField::C),
        (|q| q.l_mut()[3] = f64::INFINITY, QpField::L),
        (|q| q.u_mut()[0] = f64::NAN, QpField::U),
    ];
    for (poison, field) in cases {
        let mut qp = p.qp.clone();
        poison(&mut qp);
        for backend in [&mut d as &mut dyn QpBackend, &mut cl] {
            match backend.solve(&qp, &mut x) {
                Err(QpError::NonFinite(nf)) => assert_eq!(nf.field, field),
                other => panic!("{field:?}: {other:?}"),
            }
        }
        assert!(x.iter().all(|&v| v == 0.0));
    }
    // And the backends still work afterwards.
    d.solve(&p.qp, &mut x).unwrap();
    assert!(max_diff(&x, &p.x) < 1e-8);
}

#[test]
fn limits_and_numerical_errors() {
    let p = planted_qp(81, 30, 5, 20, 0.5);
    let mut d = DenseBackend::for_problem(
        &p.qp,
        DenseOptions {
            max_iter: 7,
            ..DenseOptions::default()
        },
    );
    let mut x = vec![0.0; 30];
    assert_eq!(
        d.solve(&p.qp, &mut x),
        Err(QpError::IterationLimit { iterations: 7 })
    );
    let mut qp = p.qp.clone();
    qp.h_mut()[(4, 4)] = -10.0;
    let mut d = dense_for(&qp);
    assert!(matches!(
        d.solve(&qp, &mut x),
        Err(QpError::Numerical(Numerical::NotPositiveDefinite { .. }))
    ));
    // Dimension mismatch.
    let mut short = vec![0.0; 29];
    assert!(matches!(
        d.solve(&p.qp, &mut short),
        Err(QpError::DimensionMismatch { .. })
    ));
}

#[test]
fn second_order_cones_clarabel_only() {
    // min ½‖f − f_ref‖²  s.t.  ‖(fx, fy)‖ ≤ μ fz,  fz + fx = 10 (equality), fy ≤ 1.
    let mu = 0.5;
    let mut qp = QpProblem::with_cones(3, 1, 1, &[3]);
    {
        let mut h = qp.h_mut();
        for i in 0..3 {
            h[(i, i)] = 1.0;
        }
    }
    let f_ref = [8.0, 3.0, 4.0];
    for i in 0..3 {
        qp.g_mut()[i] = -f_ref[i];
    }
    {
        let mut a = qp.a_mut();
        a[(0, 0)] = 1.0;
        a[(0, 2)] = 1.0;
    }
    qp.b_mut()[0] = 10.0;
    qp.c_mut()[(0, 1)] = 1.0;
    qp.u_mut()[0] = 1.0;
    {
        // s = K f + d = (μ fz, fx, fy).
        let mut k = qp.cone_k_mut();
        k[(0, 2)] = mu;
        k[(1, 0)] = 1.0;
        k[(2, 1)] = 1.0;
    }
    let mut x = vec![0.0; 3];
    let mut d = dense_for(&qp);
    assert!(matches!(d.solve(&qp, &mut x), Err(QpError::Unsupported(_))));
    let mut cl = ClarabelBackend::new(&qp, ClarabelOptions::default());
    let info = cl.solve(&qp, &mut x).unwrap();
    assert!(info.primal_residual < 1e-7);
    assert!(
        kkt_error(&qp, &x, cl.duals()) < 1e-6,
        "{x:?} {:?}",
        cl.duals()
    );
    // The cone is active: ‖(fx, fy)‖ = μ fz.
    let r = (x[0] * x[0] + x[1] * x[1]).sqrt();
    assert!((r - mu * x[2]).abs() < 1e-6, "{x:?}");
    // Cross-check against a fine search over the feasible set's boundary.
    let obj = |f: &[f64]| {
        0.5 * f
            .iter()
            .zip(&f_ref)
            .map(|(a, b)| (a - b) * (a - b))
            .sum::<f64>()
    };
    let mut best = f64::INFINITY;
    for k in 0..=20000 {
        let fz = 4.0 + 6.0 * k as f64 / 20000.0;
        let fx = 10.0 - fz;
        let rem = (mu * fz).powi(2) - fx * fx;
        if rem < 0.0 {
            continue;
        }
        for fy in [rem.sqrt().min(1.0), -rem.sqrt()] {
            best = best.min(obj(&[fx, fy, fz]));
        }
    }
    assert!(
        info.objective <= best + 1e-6,
        "{} vs {best}",
        info.objective
    );
}

#[test]
fn clarabel_reuses_structure_and_rebuilds_when_bounds_change() {
    let p = planted_qp(91, 20, 4, 10, 0.5);
    let mut qp = p.qp.clone();
    let mut cl = ClarabelBackend::new(&qp, ClarabelOptions::default());
    let mut x = vec![0.0; 20];
    for k in 0..3 {
        qp.g_mut()[0] = p.qp.g()[0] + k as f64 * 0.1;
        cl.solve(&qp, &mut x).unwrap();
    }
    assert_eq!(cl.rebuilds(), 0);
    // Make a finite bound infinite: structure changes once.
    let i = (0..10).find(|&i| qp.u()[i].is_finite()).unwrap();
    qp.u_mut()[i] = f64::INFINITY;
    cl.solve(&qp, &mut x).unwrap();
    cl.solve(&qp, &mut x).unwrap();
    assert_eq!(cl.rebuilds(), 1);
    let mut d = dense_for(&qp);
    let mut xd = vec![0.0; 20];
    d.solve(&qp, &mut xd).unwrap();
    assert!(max_diff(&x, &xd) < 1e-6);
}
