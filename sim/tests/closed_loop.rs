//! Closed loop in MuJoCo, shortened (≈ 3 s simulated) scenarios a), c) and d) on TALOS and G1:
//! every pass criterion of the scenario file must hold.

use std::path::PathBuf;

use wbc_sim::metrics;
use wbc_sim::run::run;
use wbc_sim::scenario::Scenario;

fn scenario_file(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../scenarios")
        .join(format!("{name}.toml"))
}

fn passes(name: &str) {
    let scenario = Scenario::load(scenario_file(name))
        .expect("scenario file")
        .shortened();
    let program = scenario.build_program().expect("program");
    let rec = run(&scenario, &program).expect("closed loop");
    let m = metrics::compute(&rec);
    println!("{}", metrics::table(&rec, &m));
    let checks = metrics::check(&m, &scenario.criteria);
    assert!(!checks.is_empty(), "{name}: no criteria");
    let failed: Vec<String> = checks
        .iter()
        .filter(|c| !c.pass)
        .map(|c| format!("{}: {} (bound {})", c.name, c.value, c.bound))
        .collect();
    assert!(
        failed.is_empty(),
        "{name}: {failed:?}; first failures {:?}",
        &rec.failures[..rec.failures.len().min(3)]
    );
    // The short runs cover the whole schedule up to the cut: no fall means every tick ran.
    assert!(
        m.simulated >= scenario.duration - 1e-9,
        "{name}: stopped early"
    );
}

macro_rules! scenario_tests {
    ($($test:ident => $file:literal),* $(,)?) => {
        $(
            #[test]
            fn $test() {
                passes($file);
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
