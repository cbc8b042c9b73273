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
    talos_stand_sway => "talos_stand_sway",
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
