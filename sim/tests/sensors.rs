//! Issue #14 in CI: the controller on the state estimate of `wbc-estimator` from simulated
//! encoders, IMU and foot forces at the realistic level (`scenarios/sensors/`, short variants,
//! against their criteria) on TALOS and G1; a small Monte-Carlo batch over randomised plants;
//! the sensor-to-actuation delay acting on the plant.

mod common;

use common::passes;
use wbc_sim::robustness::{monte_carlo, survives, Factor, RealisticLevel};

#[test]
fn talos_stands_and_sways_on_its_estimate() {
    let (_, m) = passes("sensors/talos_stand_sway", &["min CoP margin", "no fall"]);
    assert!(
        m.estimate_orientation_max.is_finite(),
        "the estimate is recorded"
    );
}

#[test]
fn g1_stands_and_sways_on_its_estimate() {
    let (_, m) = passes("sensors/g1_stand_sway", &["min CoP margin", "no fall"]);
    assert!(
        m.estimate_orientation_max.is_finite(),
        "the estimate is recorded"
    );
}

#[test]
fn talos_walks_on_its_estimate() {
    passes("sensors/talos_walk", &["no fall", "footsteps landed"]);
}

#[test]
fn g1_walks_on_its_estimate() {
    passes("sensors/g1_walk", &["no fall", "footsteps landed"]);
}

/// Four plants per robot drawn at the realistic level (short stand-sway): every one stands.
#[test]
fn a_small_monte_carlo_batch_stands() {
    for robot in ["talos", "g1"] {
        let s = common::scenario(&format!("nontwin/{robot}_stand_sway"));
        let p = s.build_program().expect("program");
        let batch = monte_carlo(&s, &p, &RealisticLevel::default(), (0, 4), 2);
        assert_eq!(batch.runs.len(), 4);
        let failed: Vec<_> = batch.runs.iter().filter(|r| r.failure.is_some()).collect();
        assert!(failed.is_empty(), "{robot}: {failed:?}");
    }
}

/// The delay acts: the twin TALOS stands the short sway on its true state at once, and falls
/// with 0.2 s between measurement and action.
#[test]
fn a_long_delay_makes_the_twin_fall() {
    let s = common::scenario("talos_stand_sway");
    let p = s.build_program().expect("program");
    let at_once = survives(&Factor::Delay.apply(&s, &p, 0.0), &p).expect("run");
    assert!(at_once.is_none(), "{at_once:?}");
    let late = survives(&Factor::Delay.apply(&s, &p, 0.2), &p).expect("run");
    assert!(late.is_some(), "0.2 s of delay must be felt");
}

/// Every file of `scenarios/sensors/` parses, names a program that builds and fits it.
#[test]
fn every_sensors_scenario_loads() {
    let dir = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios/sensors");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).expect("scenarios/sensors/") {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let s = wbc_sim::scenario::Scenario::load(&path)
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            assert!(s.sensors.is_some(), "{}: no [sensors]", path.display());
            let p = s.build_program().unwrap();
            s.check(&p).unwrap();
            n += 1;
        }
    }
    assert_eq!(n, 6, "TALOS and G1: stand-sway, push, walk");
}
