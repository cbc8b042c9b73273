//! Issue #15 in CI: one task file run in both formulations. `examples/{talos,g1}_balance_position.toml`
//! stand-sway (short) position-controlled on stiff position servos, with damping control closed
//! on the soles' force/torque sensors (`scenarios/position/*_stand_sway.toml`), and
//! torque-controlled from the same file with only `formulation` changed
//! (`*_stand_sway_torque.toml`), each against every pass criterion of its file; TALOS lifting a
//! foot the same two ways (`scenarios/position/talos_single_support{,_torque}.toml`).

mod common;

use common::passes;
use wbc_runtime::program::Formulation;

/// Both scenarios of `robot` pass, and they ran the two formulations of one task file.
fn both_formulations(robot: &str, run: &str) {
    let position = common::scenario(&format!("position/{robot}_{run}"));
    let torque = common::scenario(&format!("position/{robot}_{run}_torque"));
    assert_eq!(position.spec_path(), torque.spec_path(), "one task file");
    assert_eq!(
        position.build_program().unwrap().formulation,
        Formulation::Position
    );
    assert_eq!(
        torque.build_program().unwrap().formulation,
        Formulation::InverseDynamics
    );
    let required = ["CoM RMS error", "no fall", "solver failures"];
    let (_, mp) = passes(&format!("position/{robot}_{run}"), &required);
    let (_, mt) = passes(&format!("position/{robot}_{run}_torque"), &required);
    println!(
        "{robot} {run}: CoM RMS {:.2} mm position, {:.2} mm torque",
        1e3 * mp.com_rms,
        1e3 * mt.com_rms
    );
}

#[test]
fn talos_stand_sway_in_both_formulations() {
    both_formulations("talos", "stand_sway");
}

#[test]
fn talos_single_support_in_both_formulations() {
    both_formulations("talos", "single_support");
}

#[test]
fn g1_stand_sway_in_both_formulations() {
    both_formulations("g1", "stand_sway");
}
