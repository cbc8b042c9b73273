//! Issue #7: a hand on a table (`[table]`, `wbc_sim::table`) and the thermal hold harness
//! (`wbc_sim::endurance`), on TALOS in MuJoCo. CI runs the short variant of
//! `scenarios/talos_table_hold.toml` (reach, press, hold) and checks bad `[table]` input.

mod common;

use std::path::PathBuf;

use common::{passes, scenario};
use wbc_sim::endurance;
use wbc_sim::metrics;
use wbc_sim::run::run;
use wbc_sim::scenario::Scenario;

/// The short hold: the hand lands on the table and stays (slip, force, friction, no other
/// geom on the table, no fall), the knees heat up, and the time-to-t_max prediction is finite,
/// after the run's end, and consistent with the closed-form evolution of the final state.
#[test]
fn hand_on_table_hold_short() {
    let (rec, m) = passes(
        "talos_table_hold",
        &[
            "no fall",
            "max hand slip on the table",
            "max hand friction use (pressed)",
            "min hand normal force (pressed)",
            "no robot geom but the pads on the table",
        ],
    );
    let t = m.table.as_ref().expect("table metrics");
    assert!(t.pressed_ticks > 50, "{} pressed ticks", t.pressed_ticks);
    assert!(t.max_slip < 0.01, "hand slip {} m", t.max_slip);
    assert!(
        t.mean_normal > 15.0 && t.mean_normal < 205.0,
        "mean hand normal force {} N (press at least 20 N, at most 200 N)",
        t.mean_normal
    );
    // The hand is not touching before its activation: the first samples have no hand force.
    let hand = rec.feet.iter().position(|f| f == "right_hand").unwrap();
    assert!(rec.samples[0].feet[hand].normal.abs() < 1e-9);
    assert!(!rec.samples[0].feet[hand].active);

    let th = m.thermal.as_ref().expect("thermal summary");
    let knee = th
        .joints
        .iter()
        .find(|j| j.joint == "leg_left_4_joint")
        .expect("left knee has motor data");
    assert!(
        knee.t1 > knee.t2 && knee.t1 > 30.0,
        "the knee heats up: T1 {} °C, T2 {} °C",
        knee.t1,
        knee.t2
    );
    // Monotonic rise of the hottest core from the simulator's copy.
    let i = rec
        .thermal
        .as_ref()
        .unwrap()
        .joints
        .iter()
        .position(|&k| rec.joints[k] == "leg_left_4_joint")
        .unwrap();
    let temps: Vec<f64> = rec.samples.iter().map(|s| s.core_temp[i]).collect();
    assert!(temps.windows(2).all(|w| w[1] >= w[0] - 1e-9));
    assert!(th.reached.is_none(), "6 s are not enough to reach t_max");
    let (t_pred, joint) = th.predicted.clone().expect("a prediction");
    assert!(
        t_pred.is_finite() && t_pred > th.end,
        "predicted {t_pred} s, run end {}",
        th.end
    );
    assert!(joint.contains("_4_joint"), "a knee first: {joint}");
    // Consistency: evolving the final state with the held torque for the predicted remainder
    // lands on t_max, and the prediction is that of the hottest-bound motor.
    let motor = &rec.thermal.as_ref().unwrap().motors[i];
    let j = th.joints.iter().find(|j| j.joint == joint).unwrap();
    let k = rec
        .thermal
        .as_ref()
        .unwrap()
        .joints
        .iter()
        .position(|&k| rec.joints[k] == joint);
    let mk = &rec.thermal.as_ref().unwrap().motors[k.unwrap()];
    let end_state = mk.evolve([j.t1, j.t2], j.tau_rms, j.remaining);
    assert!(
        (end_state[0] - j.t_max).abs() < 1e-6,
        "T1 after the predicted time: {} °C, t_max {} °C",
        end_state[0],
        j.t_max
    );
    assert!(motor.t_max > 100.0);
    assert!(th.time_to_t_max().is_finite());
}

/// The twin with the load terms compiles into a program with the same contacts and motor data
/// (its stack has the two extra terms) and its `[table]` checks pass.
#[test]
fn thermal_twin_builds() {
    let a = scenario("talos_table_hold");
    let b = scenario("talos_table_hold_thermal");
    let pa = a.build_program().expect("program");
    let pb = b.build_program().expect("program");
    a.check(&pa).unwrap();
    b.check(&pb).unwrap();
    assert_eq!(pa.contacts.len(), pb.contacts.len());
    let ta = pa.thermal.as_ref().expect("motor data without load terms");
    let tb = pb.thermal.as_ref().expect("motor data with load terms");
    assert_eq!(ta.motors.len(), tb.motors.len());
    assert_eq!(a.table, b.table);
}

fn scenarios_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios")
}

/// A scenario text with `table` as its `[table]` section and `extra` appended.
fn with_table(table: &str, extra: &str) -> String {
    format!(
        "name = \"t\"\nspec = \"../examples/talos_table_reach.toml\"\nduration = 1.0\n{extra}\n[table]\n{table}\n"
    )
}

const TABLE: &str =
    "top = 0.62\ncenter = [0.47, -0.15]\nsize = [0.5, 0.9]\ncontacts = [\"right_hand\"]";

/// Bad `[table]` input gives an error that names the key and why, never a panic.
#[test]
fn bad_table_input_is_an_error() {
    let dir = scenarios_dir();
    let err = |text: String| -> String {
        match Scenario::from_str(&text, &dir) {
            Err(e) => e.to_string(),
            Ok(s) => {
                let p = s.build_program().expect("program");
                s.check(&p).expect_err("an error").to_string()
            }
        }
    };
    let cases: Vec<(String, &str)> = vec![
        (
            with_table(&TABLE.replace("[0.5, 0.9]", "[0.0, 0.9]"), ""),
            "`size[0]`",
        ),
        (
            with_table(&format!("{TABLE}\nthickness = 0.7"), ""),
            "below the floor",
        ),
        (
            with_table(&TABLE.replace("right_hand", "left_hand"), ""),
            "no contact `left_hand`",
        ),
        (
            with_table(&TABLE.replace("right_hand", "left_foot"), ""),
            "active at start",
        ),
        (with_table(&format!("{TABLE}\nheight = 1.0"), ""), "height"),
        (
            with_table(&format!("{TABLE}\npad_depth = -0.1"), ""),
            "`pad_depth`",
        ),
        (
            with_table(&format!("{TABLE}\npad_size = [0.1, -1.0]"), ""),
            "`pad_size[1]`",
        ),
        (
            with_table(TABLE, "record_every = 0"),
            "`record_every` = 0",
        ),
        (
            with_table(
                TABLE,
                "[[contact_event]]\nt = 0.5\ncontact = \"right_hand\"\nfmin = -3.0",
            ),
            "`fmin` = -3",
        ),
        (
            with_table(
                TABLE,
                "[[reference]]\ntask = \"right_reach\"\nwaypoints = [{ t = 0.5, at = [0.1, 0.2, 0.3], over = \"left_foot\" }]",
            ),
            "both `at` and `over`",
        ),
    ];
    for (text, needle) in cases {
        let e = err(text.clone());
        assert!(
            e.contains(needle),
            "error `{e}` should mention {needle}\n{text}"
        );
    }
    // A table criterion without a table fails the run instead of passing silently.
    let s = Scenario::from_str(
        "name = \"t\"\nspec = \"../examples/talos_balance.toml\"\nduration = 0.05\n[criteria]\ntable_slip = 0.01",
        &dir,
    )
    .unwrap();
    let p = s.build_program().unwrap();
    let rec = run(&s, &p).unwrap();
    let m = metrics::compute(&rec);
    let checks = metrics::check(&m, &s.criteria);
    assert!(checks.iter().any(|c| c.name == "table criteria" && !c.pass));
    assert!(
        endurance::summary(&rec).is_none(),
        "no thermal data, no summary"
    );
}

/// Scenario 1 in short: with the load terms (last level: they redistribute the contacts'
/// internal wrench, the hand's share included) the hottest motor's predicted time to `t_max`
/// is clearly longer than without, and the hold still meets every criterion.
#[test]
fn load_terms_lengthen_the_short_hold() {
    let required = ["no fall", "max hand slip on the table"];
    let (_, without) = passes("talos_table_hold", &required);
    let (_, with) = passes("talos_table_hold_thermal", &required);
    let t0 = without.thermal.as_ref().unwrap().time_to_t_max();
    let t1 = with.thermal.as_ref().unwrap().time_to_t_max();
    println!("time to t_max: {t0:.1} s without the load terms, {t1:.1} s with");
    assert!(t1 > 1.3 * t0, "with {t1} s vs without {t0} s");
}
