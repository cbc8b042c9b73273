//! Exact (second-order) friction cones on the dense backend (docs/method.md §5.1) against the
//! clarabel oracle on TALOS (wrench cones, four forces) and G1: the same compiled program, the
//! backend switched, the same optimum to 1e-6 on every primal variable — with the cones
//! inactive, with the CoP rows active, and with the friction cones themselves active (low
//! friction, the CoM target far out).

mod common;

use common::{compile_example, standing_com_shifted};
use wbc_compiler::robots::Robot;
use wbc_runtime::program::Backend;

/// What one case's tick gives.
struct Tick {
    vdot: Vec<f64>,
    forces: Vec<f64>,
    /// Cone rounds of the first tick after the change (from the nominal tick's linearisation)
    /// and of the tick after it.
    rounds: [usize; 2],
    /// Cones with the solution on their surface.
    on_surface: usize,
    /// The full conic QP's objective and largest violation at the solution.
    objective: f64,
    violation: f64,
}

/// A tick of the program `file` solved by `backend`, after a nominal one: the CoM target moved
/// by `shift`, both feet at friction `mu`.
fn tick(file: &str, backend: Backend, shift: [f64; 3], mu: f64) -> Tick {
    let mut p = compile_example(file);
    p.solver.backend = backend;
    let robot = if file.starts_with("g1") {
        Robot::G1
    } else {
        Robot::Talos
    };
    let (mut c, mut cmd, q, v) = standing_com_shifted(&p, robot, shift);
    for name in ["left_foot", "right_foot"] {
        let h = c.contact(name).unwrap();
        c.set_contact_friction(h, mu).unwrap();
    }
    // Twice: the second tick starts from the first one's linearisation, as in a control loop.
    let first = c
        .step(&q, &v, &mut cmd)
        .unwrap_or_else(|e| panic!("{}", c.describe(&e)));
    let info = c
        .step(&q, &v, &mut cmd)
        .unwrap_or_else(|e| panic!("{}", c.describe(&e)));
    // The force variables are in each contact's frame: (f_x, f_y, f_z) first in a wrench, or
    // one triple per corner.
    let block = if file.contains("four_forces") { 3 } else { 6 };
    let on_surface = cmd
        .forces()
        .chunks(block)
        .filter(|f| f[0].hypot(f[1]) >= mu * f[2] * (1.0 - 1e-6))
        .count();
    let mut x = cmd.vdot().to_vec();
    x.extend(cmd.forces());
    let full = c.full_problem(info.levels - 1);
    Tick {
        vdot: cmd.vdot().to_vec(),
        forces: cmd.forces().to_vec(),
        rounds: [first.cone_rounds, info.cone_rounds],
        on_surface,
        objective: full.objective(&x),
        violation: full.max_violation(&x),
    }
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn dense_exact_cones_match_clarabel() {
    let mut active_somewhere = false;
    for file in [
        "talos_backends_exact_cone",
        "talos_backends_four_forces_exact_cone",
        "g1_backends_exact_cone",
    ] {
        for (case, shift, mu) in [
            ("nominal", [0.0; 3], 0.3),
            ("CoM far out", [0.0, 0.6, -0.1], 0.3),
            ("CoM far out, μ 0.1", [0.0, 0.6, -0.1], 0.1),
            ("CoM forward, μ 0.05", [0.3, 0.2, 0.0], 0.05),
        ] {
            let d = tick(file, Backend::Dense, shift, mu);
            let c = tick(file, Backend::Clarabel, shift, mu);
            let (dw, da) = (max_diff(&d.forces, &c.forces), max_diff(&d.vdot, &c.vdot));
            println!(
                "{file} {case}: {} cones on their surface, rounds {:?}; max |Δw| = {dw:.2e}, max |Δv̇| = {da:.2e}, objective dense {:.15e} clarabel {:.15e}, violation dense {:.1e}",
                d.on_surface, d.rounds, d.objective, c.objective, d.violation
            );
            // The same conic problem, the same optimum: every primal variable to 1e-6.
            assert!(dw <= 1e-6, "{file} {case}: forces differ by {dw}");
            assert!(da <= 1e-6, "{file} {case}: accelerations differ by {da}");
            assert!(
                d.violation <= 1e-9,
                "{file} {case}: violation {}",
                d.violation
            );
            assert!(
                d.objective <= c.objective + 1e-12 * c.objective.abs().max(1.0),
                "{file} {case}: dense objective above clarabel's"
            );
            active_somewhere |= d.on_surface > 0;
        }
    }
    assert!(active_somewhere, "no case put a cone on its surface");
}
