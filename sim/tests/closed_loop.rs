//! Closed loop in MuJoCo, shortened (≈ 3 s simulated) scenarios a), c) and d) on TALOS and G1:
//! every pass criterion of the scenario file must hold.

use std::path::PathBuf;

mod common;

use common::passes;
use wbc_sim::scenario::Scenario;

macro_rules! scenario_tests {
    ($($test:ident => $file:literal),* $(,)?) => {
        $(
            #[test]
            fn $test() {
                passes($file, &[]);
            }
        )*
    };
}

scenario_tests! {
    talos_stand_sway_four_forces => "talos_stand_sway_four_forces",
    talos_stand_sway_exact => "talos_stand_sway_exact",
    talos_single_support => "talos_single_support",
    talos_single_support_four_forces => "talos_single_support_four_forces",
    talos_single_support_exact => "talos_single_support_exact",
    g1_stand_sway => "g1_stand_sway",
    g1_stand_sway_four_forces => "g1_stand_sway_four_forces",
    g1_stand_sway_exact => "g1_stand_sway_exact",
    g1_single_support => "g1_single_support",
    g1_single_support_four_forces => "g1_single_support_four_forces",
    g1_single_support_exact => "g1_single_support_exact",
}

/// TALOS's stand-sway passes, and what a force/torque sensor at each sole reads
/// (`FootSample::wrench`) agrees with the separately measured CoP and force, and the feet carry
/// the robot's weight.
#[test]
fn talos_stand_sway() {
    let (rec, _) = passes("talos_stand_sway", &[]);
    let mut checked = 0;
    for s in &rec.samples[rec.samples.len() / 2..] {
        let mut fz = 0.0;
        for foot in &s.feet {
            let w = foot.wrench.expect("a floor foot has a sensor");
            assert!(
                (w[2] - foot.normal).abs() < 1e-9,
                "{w:?} vs {}",
                foot.normal
            );
            fz += w[2];
            if foot.normal > 50.0 {
                // Contact points on the sole plane: n_x = y f_z, n_y = −x f_z.
                let cop = [-w[4] / w[2], w[3] / w[2]];
                for k in 0..2 {
                    assert!(
                        (cop[k] - foot.cop[k]).abs() < 1e-3,
                        "{cop:?} vs {:?}",
                        foot.cop
                    );
                }
                checked += 1;
            }
        }
        // Quasi-static: within 10 % of the weight at every tick of the second half.
        assert!(
            (fz - rec.weight).abs() < 0.1 * rec.weight,
            "{fz} N of {} N",
            rec.weight
        );
    }
    assert!(checked > 1000, "{checked}");
}

/// Every scenario file parses and names a program that builds.
#[test]
fn every_scenario_file_loads() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).expect("scenarios/") {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let s = Scenario::load(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            let p = s
                .build_program()
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            s.check(&p)
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            n += 1;
        }
    }
    assert!(n >= 14, "{n} scenario files");
}
