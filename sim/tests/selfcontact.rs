//! Issue #7, scenario 2 (CI-short, 4.5 s): TALOS squats (knee 2.3 rad) and rests the backs of its
//! thighs on its calves through one `between` contact per leg, MuJoCo carrying the load through
//! the pad pairs, against the same program and squat without them. Asserted: neither falls nor
//! fails a tick, the pads carry a real force in MuJoCo close to the planned one, and the applied
//! knee torques and the legs' maximum load ratio |τ|/τmct drop by more than half.

use std::path::PathBuf;

use wbc_sim::joint_load::{self, JointLoad};
use wbc_sim::metrics;
use wbc_sim::run::run;
use wbc_sim::scenario::Scenario;

fn go(name: &str) -> (JointLoad, metrics::Metrics) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("../scenarios/{name}.toml"));
    let s = Scenario::load(path).expect("scenario file").shortened();
    let program = s.build_program().expect("program");
    let rec = run(&s, &program).expect("closed loop");
    let normals: Vec<_> = program
        .contacts
        .iter()
        .map(|c| c.normal.map(|n| [n.x, n.y, n.z]))
        .collect();
    let l = joint_load::compute(&rec, s.joint_load.as_ref().expect("[joint_load]"), &normals);
    print!("{name}:{}", joint_load::table(&l));
    (l, metrics::compute(&rec))
}

/// Neither run fell nor failed a tick.
fn both_stood(runs: [(&JointLoad, &metrics::Metrics); 2]) {
    for (l, m) in runs {
        assert!(!l.fell && !m.fell, "fell: {:?}", m.fall);
        assert_eq!(m.failures, 0);
    }
}

/// Each knee's applied torque with the pads is below `factor` of the torque without them.
fn knees_drop(without: &JointLoad, with: &JointLoad, factor: f64) {
    for ((j, tw), (_, tp)) in without.torque.iter().zip(&with.torque) {
        assert!(
            *tp < factor * tw,
            "{j}: {tp} N m with the pads, {tw} N m without"
        );
    }
}

#[test]
fn thighs_resting_on_calves_unload_the_knees() {
    let (without, mw) = go("talos_squat");
    let (with, mp) = go("talos_squat_pads");
    both_stood([(&without, &mw), (&with, &mp)]);
    // Without pads nothing touches; with them each pair carries hundreds of newtons, near plan.
    assert!(without.pads.iter().all(|p| p.1.abs() < 1e-9));
    assert_eq!(with.pads.len(), 2);
    for (name, measured, planned) in &with.pads {
        assert!(*measured > 100.0, "{name}: {measured} N");
        assert!(
            (measured - planned).abs() < 0.25 * planned,
            "{name}: {measured} vs {planned} N"
        );
    }
    for (j, tw) in &without.torque {
        assert!(*tw > 60.0, "{j}: the squat loads the knee ({tw} N m)");
    }
    knees_drop(&without, &with, 0.5);
    assert!(with.max_ratio.0 < 0.5 * without.max_ratio.0);
}

/// Issue #15: the same squat position-controlled (`scenarios/position/talos_squat{,_pads}.toml`,
/// `examples/talos_squat_pads_position.toml`: the torque runs' task file with `formulation =
/// "position"` and the position tables, on stiff position servos). No
/// sensor measures a self-contact, so its damping runs open loop and the pads carry load only
/// through the paper's gain switching (`[contact.relieve]`: knee gains at 10 % while the pad is
/// commanded more than 20 N). Asserted: neither run falls or fails a tick, the pads carry more
/// than 100 N each in MuJoCo, and the knee torques drop by more than half (measured, full
/// length: 118–119 N m without, 18–19 N m with).
#[test]
fn position_gain_switching_rests_the_thighs_on_the_calves() {
    let (without, mw) = go("position/talos_squat");
    let (with, mp) = go("position/talos_squat_pads");
    both_stood([(&without, &mw), (&with, &mp)]);
    for (name, measured, _) in &with.pads {
        assert!(*measured > 100.0, "{name}: {measured} N");
    }
    for (j, tw) in &without.torque {
        assert!(*tw > 60.0, "{j}: the squat loads the knee ({tw} N m)");
    }
    knees_drop(&without, &with, 0.5);
}

/// The same position-controlled on G1 (`scenarios/position/g1_squat{,_pads}.toml`,
/// `examples/g1_squat_pads_position.toml`; stiff servos kp 10000, kd 30): the pads carry more
/// than 50 N each in MuJoCo and the knee torques drop by more than 30 % over the short run's
/// last second (measured: 28.3 → 17.9 N m; the load is still moving onto the pads 1.3 s after the
/// short run's 0.9 s ramp; full length, 8 s: 28.2 → 10.0 N m, torque-controlled 11.3 N m).
#[test]
fn g1_position_gain_switching_rests_the_thighs_on_the_calves() {
    let (without, mw) = go("position/g1_squat");
    let (with, mp) = go("position/g1_squat_pads");
    both_stood([(&without, &mw), (&with, &mp)]);
    for (name, measured, _) in &with.pads {
        assert!(*measured > 50.0, "{name}: {measured} N");
    }
    knees_drop(&without, &with, 0.7);
}

/// The same on G1 (knee 2.5 rad, pads 0.12 m from the knee): the knee torques drop by more
/// than 40 % (measured 60 %), the hip pitch then limits the load ratio (41 % lower).
#[test]
fn g1_thighs_resting_on_calves_unload_the_knees() {
    let (without, mw) = go("g1_squat");
    let (with, mp) = go("g1_squat_pads");
    both_stood([(&without, &mw), (&with, &mp)]);
    for (name, measured, planned) in &with.pads {
        assert!(*measured > 50.0, "{name}: {measured} N");
        assert!(
            (measured - planned).abs() < 0.25 * planned,
            "{name}: {measured} vs {planned} N"
        );
    }
    knees_drop(&without, &with, 0.6);
    assert!(with.max_ratio.0 < 0.8 * without.max_ratio.0);
}

#[test]
fn bad_pad_settings_are_errors() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios");
    let text = std::fs::read_to_string(dir.join("talos_squat_pads.toml")).unwrap();
    let touch = "touch = { leg_left_4_joint = 2.3, leg_right_4_joint = 2.3 }";
    assert!(text.contains(touch));
    for (bad, expect) in [
        (
            text.replace(touch, "touch = { knee = 2.3 }"),
            "no joint `knee`",
        ),
        (
            text.replace("thickness = 0.025", "thickness = -0.01"),
            "must be positive",
        ),
    ] {
        let s = Scenario::from_str(&bad, &dir).expect("parses").shortened();
        let program = s.build_program().expect("program");
        match run(&s, &program) {
            Err(e) => assert!(e.to_string().contains(expect), "{e}"),
            Ok(_) => panic!("expected an error containing `{expect}`"),
        }
    }
}
