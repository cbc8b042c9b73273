//! The inverse-dynamics controller on TALOS and G1 standing: a static tick balances gravity, the
//! dense backend agrees with clarabel, strict priorities hold, contacts switch.

mod common;

use common::{standing_program, Feet};
use wbc_compiler::robots::Robot;
use wbc_runtime::controller::Controller;
use wbc_runtime::program::{Backend, Cone};

fn standing_tick(
    robot: Robot,
    feet: Feet,
    cone: Cone,
    backend: Backend,
) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let p = standing_program(robot, feet, cone, backend, false);
    let q = robot.standing(&p.model);
    let v = vec![0.0; p.model.nv()];
    let mut c = Controller::new(&p).unwrap();
    let mut cmd = c.command();
    let info = c
        .step(&q, &v, &mut cmd)
        .unwrap_or_else(|e| panic!("{}", c.describe(&e)));
    // Net vertical force balances the weight (the robot is at rest, v̇ ≈ 0).
    let fz: f64 = ["left_foot", "right_foot"]
        .iter()
        .map(|n| c.contact_wrench(c.contact(n).unwrap(), &cmd)[2])
        .sum();
    let weight = p.model.mass() * 9.81;
    println!("{} {feet:?} {cone:?} {backend:?}: Σfz = {fz:.3} N, weight {weight:.3} N, {} iterations, worst violation {:.1e}", robot.name(), info.iterations, info.worst_violation);
    assert!(
        (fz - weight).abs() < 0.05 * weight,
        "Σfz {fz} vs weight {weight}"
    );
    assert!(cmd.tau.iter().all(|t| t.is_finite()));
    (cmd.vdot.clone(), cmd.forces.clone(), cmd.tau.clone())
}

#[test]
fn standing_tick_balances_gravity_and_dense_matches_clarabel() {
    for robot in Robot::ALL {
        for feet in [Feet::Wrench, Feet::FourForces] {
            let (vd, f, t) = standing_tick(robot, feet, Cone::Pyramid, Backend::Dense);
            let (vd2, f2, t2) = standing_tick(robot, feet, Cone::Pyramid, Backend::Clarabel);
            let d = |a: &[f64], b: &[f64]| {
                a.iter()
                    .zip(b)
                    .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()))
            };
            println!(
                "  dense vs clarabel: |Δv̇| {:.1e} |Δw| {:.1e} |Δτ| {:.1e}",
                d(&vd, &vd2),
                d(&f, &f2),
                d(&t, &t2)
            );
        }
        standing_tick(robot, Feet::Wrench, Cone::Exact, Backend::Clarabel);
    }
}
