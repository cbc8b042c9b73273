//! Issue #5 e), single contact: the QP brings TALOS onto its left foot, then at 3.0 s hands over
//! (`[handover]`) to `examples/talos_single_support.toml` (one contact) compiled either as the QP
//! or as the `nullspace` baseline; both then sway the CoM laterally at 0.5 Hz. CI-short (5 s).
//! What holds, and is asserted:
//!
//! * ±1.5 cm: both formulations hold with identical contact metrics (on one rigid contact the
//!   wrench is fully determined, the QP's inequalities are all inactive);
//! * ±4 cm: the QP keeps its planned CoP inside the sole (at the edge) and stands through the
//!   short window; the baseline plans a CoP far outside the sole and falls within a second of
//!   full amplitude.

use std::path::{Path, PathBuf};

use wbc_runtime::program::Formulation;
use wbc_sim::metrics::{self, Metrics};
use wbc_sim::run::{run, Recording};
use wbc_sim::scenario::Scenario;

fn dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios")
}

/// Runs the shortened scenario: the recording, the whole-run and the post-switch metrics.
fn go(name: &str, formulation: Formulation) -> (Recording, Metrics, Metrics, Scenario) {
    let s = Scenario::load(dir().join(format!("{name}.toml")))
        .expect("scenario file")
        .shortened();
    let program = s.build_program().expect("program");
    let second = s
        .build_handover_program(&program)
        .expect("handover program")
        .expect("a handover");
    assert_eq!(second.formulation, formulation);
    assert_eq!(second.contacts.len(), 1);
    let rec = run(&s, &program).expect("closed loop");
    let (t, _) = rec.handover.clone().expect("the handover took place");
    assert!((t - 3.0).abs() < 1e-9, "switch at {t} s");
    let m = metrics::compute(&rec);
    let after = metrics::compute_after(&rec, t);
    println!("{}", metrics::table(&rec, &after));
    (rec, m, after, s)
}

#[test]
fn small_sway_on_one_foot_both_hold() {
    let (_, m, qp, s) = go("talos_single_contact_sway", Formulation::InverseDynamics);
    for c in metrics::check(&m, &s.criteria) {
        assert!(
            c.pass,
            "QP twin: {} = {} (bound {})",
            c.name, c.value, c.bound
        );
    }
    let (_, mn, ns, s) = go(
        "talos_single_contact_sway_nullspace",
        Formulation::Nullspace,
    );
    for c in metrics::check(&mn, &s.criteria) {
        assert!(
            c.pass,
            "nullspace: {} = {} (bound {})",
            c.name, c.value, c.bound
        );
    }
    for a in [&qp, &ns] {
        assert!(!a.fell && a.failures == 0);
        assert!(a.com_max < 1e-3, "CoM max {}", a.com_max);
        assert!(
            a.min_planned_cop_margin > 0.02,
            "{}",
            a.min_planned_cop_margin
        );
        assert!(a.min_cop_margin > 0.02, "{}", a.min_cop_margin);
        assert!(a.min_normal > 800.0, "{}", a.min_normal);
        assert!(a.max_friction_use < 0.2, "{}", a.max_friction_use);
    }
    // One contact: the same wrench either way.
    assert!((qp.min_planned_cop_margin - ns.min_planned_cop_margin).abs() < 1e-3);
    assert!((qp.min_planned_normal - ns.min_planned_normal).abs() < 5.0);
}

#[test]
fn large_sway_on_one_foot_only_the_qp_holds() {
    let (_, _, qp, _) = go(
        "talos_single_contact_sway_large",
        Formulation::InverseDynamics,
    );
    assert!(!qp.fell, "{:?}", qp.fall);
    assert!(
        qp.min_planned_cop_margin > -1e-4,
        "{}",
        qp.min_planned_cop_margin
    );
    assert!(qp.min_planned_cop_margin < 1e-3, "the CoP reaches the edge");

    let (rec, _, ns, _) = go(
        "talos_single_contact_sway_large_nullspace",
        Formulation::Nullspace,
    );
    assert_eq!(ns.failures, 0, "nothing bounds the baseline");
    assert!(
        ns.min_planned_cop_margin < -0.01,
        "{}",
        ns.min_planned_cop_margin
    );
    let (t_fall, why) = rec.fall.clone().expect("the baseline falls");
    println!("fell at {t_fall:.3} s: {why}");
    assert!((3.5..5.0).contains(&t_fall), "fell at {t_fall} s");
}

#[test]
fn bad_handover_input_is_an_error() {
    let base = std::fs::read_to_string(dir().join("talos_single_contact_sway_nullspace.toml"))
        .expect("file");
    let d: &Path = &dir();
    let late = base.replace("t = 3.0\nspec", "t = 12.0\nspec");
    let e = Scenario::from_str(&late, d).expect_err("t after duration");
    assert!(e.to_string().contains("[handover] t"), "{e}");
    let task = base.replace(
        "[[handover.reference]]\ntask = \"com\"",
        "[[handover.reference]]\ntask = \"nope\"",
    );
    let s = Scenario::from_str(&task, d).expect("parses");
    let p = s.build_program().expect("program");
    let e = s.build_handover_program(&p).expect_err("unknown task");
    assert!(e.to_string().contains("unknown task `nope`"), "{e}");
    let spec = base.replace(
        "spec = \"../examples/talos_single_support_nullspace.toml\"",
        "spec = \"../examples/none.toml\"",
    );
    assert_ne!(spec, base);
    let s = Scenario::from_str(&spec, d).expect("parses");
    assert!(s.build_handover_program(&p).is_err());
}
