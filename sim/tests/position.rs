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

/// Hiraoka et al.'s hold, position-controlled (CI-short, 8.5 s): TALOS reaches over the table,
/// its hand contact switched on 7 mm above the top comes down by the approach rule (eq. 23)
/// and is then under damping control on its wrist force/torque sensor; every criterion of the
/// file (no fall, hand slip ≤ 1 cm, hand friction use < 1, pressed force > 5 N, feet slip, no
/// robot geom on the table) holds.
#[test]
fn talos_table_hold_position_controlled() {
    let (_, m) = passes(
        "position/talos_table_hold",
        &[
            "no fall",
            "max hand slip on the table",
            "min hand normal force (pressed)",
        ],
    );
    println!("table hold, position: {} failed ticks", m.failures);
}

/// Issue #15's line-contact scenario (CI-short, 6 s): the left foot on a 3° slope the
/// controller does not know, so that its sole first touches along the heel edge; the CoM then
/// moves 5 cm toward that foot. With line-contact handling (eq. 18) the sole turns onto the slope
/// and every criterion of the file holds; the same task file without its `[contact.line]`
/// tables rocks on the edge and falls.
#[test]
fn line_contacts_keep_talos_up_on_an_unknown_slope() {
    let (rec, m) = passes(
        "position/talos_wedge",
        &["no fall", "solver failures", "CoM RMS error"],
    );
    // The sole lies on the slope at the end (3° within 0.5°).
    let tilt = rec.samples.last().unwrap().feet[0].tilt.to_degrees();
    assert!((tilt - 3.0).abs() < 0.5, "left sole tilt {tilt:.2}°");
    let without = common::scenario("position/talos_wedge_no_line");
    let program = without.build_program().expect("program");
    let rec_without = wbc_sim::run::run(&without, &program).expect("closed loop");
    let m_without = wbc_sim::metrics::compute(&rec_without);
    assert!(m_without.fell, "without line-contact handling it stood");
    println!(
        "slope: with line contacts CoM RMS {:.2} mm, tilt {tilt:.2}°; without, fell at {:?}",
        1e3 * m.com_rms,
        m_without.fall
    );
}
