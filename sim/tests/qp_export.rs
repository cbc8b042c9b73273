//! `wbc-sim export-qp` (`wbc_sim::qp_export`): a short window of the TALOS walk, written and read
//! back as JSON, has the documented fields, and every exported solution satisfies its exported
//! constraints and is the minimiser our dense backend finds for the exported problem.

use std::path::Path;

use serde_json::Value;
use wbc_runtime::qp::{DenseBackend, DenseOptions, QpBackend, QpProblem};
use wbc_sim::qp_export;
use wbc_sim::scenario::Scenario;

fn nums(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("an array")
        .iter()
        .map(|x| x.as_f64().expect("a number"))
        .collect()
}

fn bounds(v: &Value, inf: f64) -> Vec<f64> {
    v.as_array()
        .expect("an array")
        .iter()
        .map(|x| x.as_f64().unwrap_or(inf))
        .collect()
}

#[test]
fn exported_qps_read_back_and_their_solutions_are_feasible_and_optimal() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let scenario = Scenario::load(root.join("scenarios/talos_walk.toml")).unwrap();
    let program = scenario.build_program().unwrap();
    // Ticks 1190..1210: the first foot lifts off at 1.2 s.
    let export = qp_export::export(&scenario, &program, 1190, 20).unwrap();
    let dir = std::env::temp_dir().join(format!("wbc-qp-export-{}", std::process::id()));
    let file = dir.join("walk.json");
    qp_export::write(&export, &file).unwrap();
    let doc: Value = serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();

    assert_eq!(doc["format"], qp_export::FORMAT);
    assert_eq!(doc["levels"], 2);
    assert_eq!(doc["ticks"], 20);
    assert_eq!(doc["failed_ticks"], 0);
    assert_eq!(doc["condensed"], true);
    let qps = doc["qps"].as_array().unwrap();
    assert_eq!(qps.len(), 40);
    for (i, q) in qps.iter().enumerate() {
        assert_eq!(q["tick"].as_u64().unwrap() as usize, 1190 + i / 2);
        assert_eq!(q["level"].as_u64().unwrap() as usize, i % 2);
        let n = q["n"].as_u64().unwrap() as usize;
        let me = q["m_eq"].as_u64().unwrap() as usize;
        let mi = q["m_in"].as_u64().unwrap() as usize;
        let (h, g, a, b, c) = (
            nums(&q["H"]),
            nums(&q["g"]),
            nums(&q["A"]),
            nums(&q["b"]),
            nums(&q["C"]),
        );
        let (l, u) = (
            bounds(&q["l"], f64::NEG_INFINITY),
            bounds(&q["u"], f64::INFINITY),
        );
        let x = nums(&q["x"]);
        assert_eq!(
            (
                h.len(),
                g.len(),
                a.len(),
                b.len(),
                c.len(),
                l.len(),
                x.len()
            ),
            (n * n, n, me * n, me, mi * n, mi, n)
        );
        let mut qp = QpProblem::new(n, me, mi);
        {
            let mut hm = qp.h_mut();
            for r in 0..n {
                for s in 0..n {
                    assert_eq!(h[r * n + s], h[s * n + r], "H is symmetric");
                    hm[(r, s)] = h[r * n + s];
                }
            }
        }
        qp.g_mut().copy_from_slice(&g);
        {
            let mut am = qp.a_mut();
            for r in 0..me {
                for s in 0..n {
                    am[(r, s)] = a[r * n + s];
                }
            }
        }
        qp.b_mut().copy_from_slice(&b);
        {
            let (mut cm, lm, um) = qp.ineq_mut();
            for r in 0..mi {
                for s in 0..n {
                    cm[(r, s)] = c[r * n + s];
                }
            }
            lm.copy_from_slice(&l);
            um.copy_from_slice(&u);
        }
        let viol = qp.max_violation(&x);
        assert!(
            viol <= 1e-6,
            "QP {i}: the solution violates a constraint by {viol:e}"
        );
        assert!((qp.objective(&x) - q["objective"].as_f64().unwrap()).abs() <= 1e-9);
        // A cold solve of the exported problem finds the same minimiser (strictly convex).
        let mut cold = DenseBackend::for_problem(&qp, DenseOptions::default());
        let mut z = vec![0.0; n];
        cold.solve(&qp, &mut z).unwrap();
        let scale = x.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        let d = z
            .iter()
            .zip(&x)
            .fold(0.0f64, |m, (p, r)| m.max((p - r).abs()));
        assert!(d <= 1e-8 * scale, "QP {i}: cold solve differs by {d:e}");
        assert_eq!(q["replay_diff"].as_f64().unwrap(), 0.0);
    }
}
