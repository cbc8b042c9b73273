//! Issue #5 e): the `nullspace` baseline (docs/method.md §3) on scenario a), TALOS, shortened (CI).
//! The program, references and simulator are those of `talos_stand_sway`; only the formulation
//! differs. What holds, and is asserted:
//!
//! * every tick computes a command (the baseline has no failure mode besides a non-finite
//!   state), and while the sway is small it tracks the CoM as well as the QP;
//! * its contact wrenches are the minimum-norm split of the floating-base rows: equal normal
//!   forces on both feet and the sway's moment taken as ankle torques, so the planned centre of
//!   pressure leaves the sole a few centimetres into the sway (the QP keeps it inside);
//! * the feet then roll and the robot falls within the first sway period, which the QP on the
//!   same scenario does not (`closed_loop.rs` asserts its criteria).

mod common;

use common::scenario;
use wbc_sim::metrics;
use wbc_sim::run::run;

#[test]
fn talos_stand_sway_nullspace_baseline() {
    let s = scenario("talos_stand_sway_nullspace");
    let program = s.build_program().expect("program");
    assert_eq!(
        program.formulation,
        wbc_runtime::program::Formulation::Nullspace
    );
    let rec = run(&s, &program).expect("closed loop");
    let m = metrics::compute(&rec);
    println!("{}", metrics::table(&rec, &m));
    assert_eq!(
        m.failures,
        0,
        "{:?}",
        &rec.failures[..rec.failures.len().min(3)]
    );

    // Early tracking: the first 0.4 s (sway below 1.5 cm), CoM error under 1 mm.
    let early = rec
        .samples
        .iter()
        .filter(|x| x.t < 0.4)
        .map(|x| {
            (0..3)
                .map(|k| (x.com[k] - x.com_ref[k]).powi(2))
                .sum::<f64>()
                .sqrt()
        })
        .fold(0.0, f64::max);
    assert!(early < 1e-3, "early CoM error {early} m");

    // The planned CoP leaves the sole while the feet still carry the robot.
    let first_out = rec.samples.iter().find(|x| {
        x.feet.iter().enumerate().any(|(k, f)| {
            let w = f.planned;
            w[2] > 10.0
                && wbc_sim::scene::polygon_margin(&rec.polygons[k], [-w[4] / w[2], w[3] / w[2]])
                    < 0.0
        })
    });
    let first_out = first_out.expect("the planned CoP stays in the soles").t;
    println!("planned CoP first outside a sole at {first_out:.3} s");
    assert!(m.min_planned_cop_margin < 0.0);
    assert!(
        (0.3..1.0).contains(&first_out),
        "planned CoP outside at {first_out} s"
    );
    // The feet share the load equally (minimum norm), whatever the CoM does.
    let x = rec.samples.iter().find(|x| x.t >= 0.3).unwrap();
    let (l, r) = (x.feet[0].planned[2], x.feet[1].planned[2]);
    assert!((l - r).abs() < 0.02 * (l + r), "normal forces {l} N, {r} N");

    // And the robot falls, after the CoP left the sole.
    let (t_fall, why) = m.fall.clone().expect("the baseline falls in scenario a)");
    println!("fell at {t_fall:.3} s: {why}");
    assert!(t_fall > first_out && t_fall < 2.0, "fell at {t_fall} s");
}

/// The QP on the same shortened scenario keeps its planned CoP inside the soles.
#[test]
fn talos_stand_sway_qp_keeps_the_planned_cop_inside() {
    let s = scenario("talos_stand_sway");
    let program = s.build_program().expect("program");
    let rec = run(&s, &program).expect("closed loop");
    let m = metrics::compute(&rec);
    assert!(!m.fell);
    assert!(
        m.min_planned_cop_margin > -1e-4,
        "{}",
        m.min_planned_cop_margin
    );
    assert!(
        m.min_planned_normal >= 5.0 - 1e-6,
        "{}",
        m.min_planned_normal
    );
}
