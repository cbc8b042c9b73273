//! The structured elimination of the hard equalities (docs/method.md §5) against the orthonormal
//! QR basis it replaces on the dense backend: the same tick programs, at the same moving states
//! (the CoM reference swaying, the state integrated from the commands, joint velocities
//! non-zero), give the same commands up to rounding; a released foot and a straight knee (the
//! QR fallback) too.

mod common;

use common::{compile_example, euler_plant, SwayingTick};
use wbc::compiler::robots::Robot;
use wbc_runtime::controller::Command;

/// `max |a − b| / max(1, max |b|)`.
fn rel(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
    a.iter()
        .zip(b)
        .fold(0.0_f64, |m, (p, q)| m.max((p - q).abs()))
        / scale
}

/// [`rel`] over torques, accelerations and forces, the worst of the three.
fn rel_diff(a: &Command, b: &Command) -> f64 {
    rel(a.tau(), b.tau())
        .max(rel(a.vdot(), b.vdot()))
        .max(rel(a.forces(), b.forces()))
}

/// The last level's full QP (hard equalities kept) of `c`'s last tick solved by the dense
/// backend (by clarabel with exact cones, which the full QP keeps as second-order cones):
/// `[v̇; w]` relative to `cmd`'s, the yardstick of what rounding leaves.
fn full_qp_diff(c: &wbc_runtime::controller::Controller, cmd: &Command, levels: usize) -> f64 {
    use wbc_runtime::qp::{
        ClarabelBackend, ClarabelOptions, DenseBackend, DenseOptions, QpBackend,
    };
    let full = c.full_problem(levels - 1);
    let mut xf = vec![0.0; full.n()];
    if full.cone_dims().is_empty() {
        let mut b = DenseBackend::for_problem(&full, DenseOptions::default());
        b.solve(&full, &mut xf).expect("full QP");
    } else {
        let mut b = ClarabelBackend::new(&full, ClarabelOptions::default());
        b.solve(&full, &mut xf).expect("full conic QP");
    }
    let nv = cmd.vdot().len();
    rel(cmd.vdot(), &xf[..nv]).max(rel(cmd.forces(), &xf[nv..nv + cmd.forces().len()]))
}

/// What [`compare`] measured.
struct Agreement {
    /// Largest relative difference of the two controllers' commands.
    bases: f64,
    /// Largest relative difference of the QR controller's solution from the full QP's.
    qr_vs_full: f64,
    /// The same for the structured controller.
    structured_vs_full: f64,
    /// Ticks that took the structured basis.
    structured: usize,
}

/// The two controllers of `file` at a state moving away from standing, over `ticks` ticks.
fn compare(
    file: &str,
    robot: Robot,
    ticks: usize,
    edit: impl Fn(&mut [f64], &mut [f64]),
) -> Agreement {
    let p = compile_example(file);
    let mut q = robot.standing(&p.model);
    let mut v: Vec<f64> = (0..p.model.nv())
        .map(|i| if i < 6 { 0.0 } else { 0.05 * (i as f64).sin() })
        .collect();
    edit(&mut q, &mut v);
    let mut a =
        SwayingTick::new(&p, q.clone(), v.clone()).unwrap_or_else(|e| panic!("{file}: {e}"));
    let mut b = SwayingTick::new(&p, q.clone(), v.clone()).unwrap();
    b.ctl.force_qr_elimination(true);
    let mut qn = q.clone();
    let mut out = Agreement {
        bases: 0.0,
        qr_vs_full: 0.0,
        structured_vs_full: 0.0,
        structured: 0,
    };
    for k in 0..ticks {
        a.sway();
        b.sway();
        a.step()
            .unwrap_or_else(|e| panic!("{file} tick {k}: {}", a.ctl.describe(&e)));
        let info = b
            .step()
            .unwrap_or_else(|e| panic!("{file} tick {k} (QR): {}", b.ctl.describe(&e)));
        assert_eq!(b.ctl.structured_elimination(), Some(false));
        out.structured += usize::from(a.ctl.structured_elimination() == Some(true));
        out.bases = out.bases.max(rel_diff(&a.cmd, &b.cmd));
        if k % 20 == 0 {
            out.qr_vs_full = out
                .qr_vs_full
                .max(full_qp_diff(&b.ctl, &b.cmd, info.levels));
            out.structured_vs_full =
                out.structured_vs_full
                    .max(full_qp_diff(&a.ctl, &a.cmd, info.levels));
        }
        euler_plant(&p.model, &a.cmd, p.dt, &mut a.q, &mut a.v, &mut qn);
        b.q.copy_from_slice(&a.q);
        b.v.copy_from_slice(&a.v);
    }
    out
}

const TICKS: usize = 200;
/// Agreement asked of the two bases (relative to the largest entry of each command vector), and
/// of the structured basis with the full QP. Measured: ≤ 1.5e-8 between the bases with wrench
/// contacts (the QR basis's own error; the structured one meets the full QP to 1e-13 there),
/// ≤ 4e-8 with four corner forces (base rows solved for v̇_b, see docs/method.md §5), 4.9e-8 at
/// straight knees.
const TOL: f64 = 1e-7;

#[test]
fn structured_and_qr_bases_give_the_same_ticks() {
    for robot in Robot::ALL {
        let name = robot.name();
        for file in [
            format!("{name}_tick"),
            format!("{name}_tick_strict"),
            format!("{name}_tick_four_forces"),
            format!("{name}_tick_strict_four_forces"),
            format!("{name}_four_forces"),
            format!("{name}_lift_foot_four_forces"),
            format!("{name}_tick_exact_cone"),
        ] {
            let a = compare(&file, robot, TICKS, |_, _| {});
            println!(
                "{file}: structured vs QR max relative difference {:.2e} (vs full QP: QR {:.2e}, structured {:.2e}), structured {} of {TICKS} ticks",
                a.bases, a.qr_vs_full, a.structured_vs_full, a.structured
            );
            assert_eq!(
                a.structured, TICKS,
                "{file}: the structured basis applies at standing"
            );
            assert!(
                a.bases <= TOL,
                "{file}: structured and QR bases differ by {:.2e}",
                a.bases
            );
            // The exact-cone files' full QP is clarabel's, an interior-point yardstick (~1e-5).
            if !file.ends_with("exact_cone") {
                assert!(
                    a.structured_vs_full <= TOL,
                    "{file}: structured basis and full QP differ by {:.2e}",
                    a.structured_vs_full
                );
            }
        }
    }
}

/// A released foot: its rows `w = 0` are solved for its forces (wrench cone), or the QR basis
/// takes over (four corner forces, `G w = 0`).
#[test]
fn released_foot_agrees() {
    for robot in Robot::ALL {
        let name = robot.name();
        for (file, structured_expected) in [
            (format!("{name}_tick_strict"), true),
            (format!("{name}_tick_strict_four_forces"), false),
        ] {
            let p = compile_example(&file);
            let q = robot.standing(&p.model);
            let v = vec![0.0; p.model.nv()];
            let mut a = SwayingTick::new(&p, q.clone(), v.clone()).unwrap();
            let mut b = SwayingTick::new(&p, q, v).unwrap();
            b.ctl.force_qr_elimination(true);
            for s in [&mut a, &mut b] {
                let right = s.ctl.contact("right_foot").unwrap();
                s.ctl.set_contact_active(right, false).unwrap();
            }
            let mut worst = 0.0_f64;
            for _ in 0..20 {
                a.sway();
                b.sway();
                a.step()
                    .unwrap_or_else(|e| panic!("{file}: {}", a.ctl.describe(&e)));
                b.step()
                    .unwrap_or_else(|e| panic!("{file}: {}", b.ctl.describe(&e)));
                assert_eq!(a.ctl.structured_elimination(), Some(structured_expected));
                worst = worst.max(rel_diff(&a.cmd, &b.cmd));
            }
            println!("{file} right foot released: max relative difference {worst:.2e}");
            assert!(worst <= TOL, "{file}: {worst:.2e}");
        }
    }
}

/// Straight knees make a leg's own 6 × 6 Jacobian singular; `E_S` (base and legs together) may
/// stay regular, and whichever basis the condition estimate picks, the ticks agree.
#[test]
fn straight_knees_agree() {
    let robot = Robot::Talos;
    let p = compile_example("talos_tick");
    let knees: Vec<usize> = ["left", "right"]
        .iter()
        .map(|s| {
            let j = p.model.joint_index(&format!("leg_{s}_4_joint")).unwrap();
            p.model.joint_q_index(j)
        })
        .collect();
    let a = compare("talos_tick", robot, 20, |q, _| {
        for &k in &knees {
            q[k] = 0.0;
        }
    });
    println!(
        "talos_tick, straight knees: structured vs QR max relative difference {:.2e} (QR vs full QP {:.2e}), structured {} of 20 ticks",
        a.bases, a.qr_vs_full, a.structured
    );
    assert!(a.bases <= TOL, "{:.2e}", a.bases);
}
