//! The relative pose task closed loop (docs/method.md §2.1): TALOS holds its right gripper at a
//! fixed pose in its left gripper's frame while the torso turns and pitches
//! (`scenarios/talos_bimanual_hold.toml`, shortened); the relative pose error stays within the
//! scenario's bounds (max position and orientation error), with every other criterion.

mod common;

use common::passes;
use wbc_sim::metrics;
use wbc_sim::run::run;
use wbc_sim::scenario::Scenario;

#[test]
fn talos_bimanual_hold() {
    let (_, m) = passes(
        "talos_bimanual_hold",
        &[
            "relative pose max position error",
            "relative pose max orientation error",
        ],
    );
    println!(
        "relative pose error: position RMS {:.3} mm, max {:.3} mm; orientation RMS {:.4}°, max {:.4}°",
        m.relative_position_rms * 1e3,
        m.relative_position_max * 1e3,
        m.relative_orientation_rms.to_degrees(),
        m.relative_orientation_max.to_degrees()
    );
    assert!(m.relative_position_max.is_finite() && m.relative_orientation_max.is_finite());
}

/// The whole 8 s scenario (not shortened): `cargo test -p wbc-sim --test relative_pose -- --ignored`.
#[test]
#[ignore = "8 s of closed loop; the shortened run above is the CI check"]
fn talos_bimanual_hold_full_length() {
    let scenario = Scenario::load(common::scenario_file("talos_bimanual_hold")).expect("scenario");
    let program = scenario.build_program().expect("program");
    let rec = run(&scenario, &program).expect("closed loop");
    let m = metrics::compute(&rec);
    println!("{}", metrics::table(&rec, &m));
    let failed: Vec<_> = metrics::check(&m, &scenario.criteria)
        .into_iter()
        .filter(|c| !c.pass)
        .map(|c| format!("{}: {} (bound {})", c.name, c.value, c.bound))
        .collect();
    assert!(failed.is_empty(), "{failed:?}");
}
