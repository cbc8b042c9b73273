//! The contact wrench regularisation (docs/method.md eq. (5.2)) on TALOS, from the task files in
//! `examples/`: with it the planned centre of pressure of each foot leaves the sole edge, and the
//! condensed dense formulation solves the same QP as the full one (clarabel).

mod common;

use common::compile_example;
use wbc_compiler::robots::Robot;
use wbc_runtime::controller::{Controller, Position, Target};
use wbc_runtime::program::Backend;

/// Planned CoP margins (m) of both feet, and all forces, after a few ticks at the standing state
/// with the CoM reference of the stand-sway scenarios at phase `phase` (rad) of its sinusoid:
/// `y = 0.04 sin φ`, 0.5 Hz, with its velocity and acceleration as feedforward.
fn planned(file: &str, backend: Backend, phase: f64) -> ([f64; 2], Vec<f64>) {
    let mut p = compile_example(file);
    p.solver.backend = backend;
    let q = Robot::Talos.standing(&p.model);
    let v = vec![0.0; p.model.nv()];
    let mut c = Controller::new(&p).unwrap();
    let mut cmd = c.command();
    c.step(&q, &v, &mut cmd).unwrap();
    let com = c.task("com").unwrap();
    let r = c.reference(com).position().unwrap();
    let (w, amp) = (std::f64::consts::PI, 0.04);
    let (sn, cs) = phase.sin_cos();
    let target = Target::Position(Position([r[0], r[1] + amp * sn, r[2]]));
    let (vel, acc) = ([0.0, amp * w * cs, 0.0], [0.0, -amp * w * w * sn, 0.0]);
    c.set_reference(com, target, &vel, &acc).unwrap();
    // The cost's scale follows the last solution's normal forces: a few ticks settle it.
    for _ in 0..5 {
        c.step(&q, &v, &mut cmd)
            .unwrap_or_else(|e| panic!("{}", c.describe(&e)));
    }
    let mut margins = [0.0; 2];
    for (m, name) in margins.iter_mut().zip(["left_foot", "right_foot"]) {
        let w = c.contact_wrench(c.contact(name).unwrap(), &cmd);
        let (x, y) = (-w[4] / w[2], w[3] / w[2]);
        *m = (0.1 - x.abs()).min(0.065 - y.abs());
    }
    (margins, cmd.forces().to_vec())
}

#[test]
fn the_cost_moves_the_cop_off_the_sole_edge() {
    for phase in [0.5, 1.0, std::f64::consts::FRAC_PI_2] {
        let (plain, _) = planned("talos_tick", Backend::Dense, phase);
        let (cost, _) = planned("talos_tick_contact_cost", Backend::Dense, phase);
        println!(
            "phase {phase:.2}: planned CoP margins {plain:?} m without, {cost:?} m with the cost"
        );
        assert!(
            cost.iter().all(|&m| m >= 0.02),
            "with: both CoPs ≥ 2 cm inside"
        );
        assert!(cost[0].min(cost[1]) > plain[0].min(plain[1]));
    }
}

#[test]
fn condensed_and_full_formulations_agree_with_the_cost() {
    for file in ["talos_tick_contact_cost", "talos_balance"] {
        let (_, dense) = planned(file, Backend::Dense, 1.0);
        let (_, full) = planned(file, Backend::Clarabel, 1.0);
        let diff = dense
            .iter()
            .zip(&full)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        println!("{file}: max |Δw| dense vs clarabel = {diff:.2e} N");
        assert!(diff < 1e-4, "{file}: forces differ by {diff} N");
    }
}
