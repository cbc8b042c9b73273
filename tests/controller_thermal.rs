//! The joint-load terms in the QP (docs/method.md §6, eqs. 2 and 17) on TALOS with the motor data of
//! `examples/talos_thermal.toml`: the epigraph variable is the true maximum load ratio at the
//! optimum, the terms lower the load, both backends and both QP forms agree, and a hot motor is
//! unloaded by the margin-dependent weights, and a hand support takes load off the legs.

#![allow(clippy::needless_range_loop)]

mod common;

use wbc_compiler::compile::compile_file;
use wbc_compiler::robots::Robot;
use wbc_runtime::controller::{Command, Controller};
use wbc_runtime::program::{Backend, Program};
use wbc_runtime::qp::{DenseBackend, DenseOptions, QpBackend};
use wbc_spec::SourceMap;

/// The program of `examples/<name>.toml`.
fn compile(name: &str) -> Program {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("examples/{name}.toml"));
    let mut sources = SourceMap::new();
    compile_file(path, &mut sources)
        .unwrap_or_else(|d| panic!("{}", d.render(&sources)))
        .0
}

fn thermal_program() -> Program {
    compile("talos_thermal")
}

/// The same program without the load terms in its stack (motor data kept): with and without
/// them is the comparison the tests make, so the compiled program is edited here.
fn without_terms(p: &Program) -> Program {
    let mut p = p.clone();
    let th = p.thermal.as_mut().unwrap();
    let had_minimax = th.minimax.take().is_some();
    th.weighted = None;
    // The layout follows: without the minimax term there is no epigraph variable (the
    // controller refuses a layout that does not match its program).
    if had_minimax {
        p.layout.variables.retain(|b| b.name != "t:thermal.minimax");
        p.layout.n -= 1;
    }
    p
}

/// `max_j |τ_j|/τmct,j` over the load joints, and the joint where it is reached.
fn max_ratio(p: &Program, tau: &[f64]) -> (f64, usize) {
    let th = p.thermal.as_ref().unwrap();
    th.load_joints
        .iter()
        .map(|&j| (tau[j].abs() / th.tau_mct(j).unwrap(), j))
        .fold((0.0, 0), |m, r| if r.0 > m.0 { r } else { m })
}

/// Two ticks at the standing pose, the second with the CoM target moved by `shift`.
fn tick(p: &Program, shift: [f64; 3]) -> (Controller, Command) {
    let (mut c, mut cmd, q, v) = common::standing_com_shifted(p, Robot::Talos, shift);
    c.step(&q, &v, &mut cmd)
        .unwrap_or_else(|e| panic!("{}", c.describe(&e)));
    (c, cmd)
}

const SHIFTS: [[f64; 3]; 3] = [[0.0, 0.0, 0.0], [0.0, 0.05, 0.0], [0.03, -0.04, -0.02]];

#[test]
fn epigraph_is_the_max_load_ratio_and_lowers_it() {
    let p = thermal_program();
    assert!(p.thermal.as_ref().unwrap().minimax.is_some());
    for backend in [Backend::Dense, Backend::Clarabel] {
        let mut p = p.clone();
        p.solver.backend = backend;
        if backend == Backend::Clarabel {
            // The interior-point method needs the better-conditioned regularisation below the
            // first level (21 inherited equalities there); see controller_talos.rs.
            p.limits.reg_acceleration = 1e-3;
            p.limits.reg_wrench = 1e-4;
            p.solver.tolerance = 1e-12;
        }
        for shift in SHIFTS {
            let (_, cmd) = tick(&p, shift);
            let t = cmd.load_ratio().expect("minimax term in the program");
            let (max, j) = max_ratio(&p, cmd.tau());
            let (_, cmd0) = tick(&without_terms(&p), shift);
            assert!(cmd0.load_ratio().is_none());
            let (max0, j0) = max_ratio(&p, cmd0.tau());
            println!(
                "{backend:?} shift {shift:?}: t = {t:.6}, max |τ|/τmct = {max:.6} at `{}`; without the terms {max0:.6} at `{}`",
                p.model.joint(j).name,
                p.model.joint(j0).name
            );
            let tol = if backend == Backend::Dense {
                1e-8
            } else {
                1e-6
            };
            assert!((t - max).abs() <= tol * max.max(1.0), "t {t} vs max {max}");
            assert!(
                max < max0,
                "load terms must lower the max ratio: {max} vs {max0}"
            );
        }
    }
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()))
}

fn solution(cmd: &Command) -> Vec<f64> {
    let mut x = cmd.vdot().to_vec();
    x.extend(cmd.forces());
    x.extend(cmd.load_ratio());
    x
}

#[test]
fn backends_and_qp_forms_agree_with_load_terms() {
    // Better-conditioned regularisation and a tight tolerance for the interior-point oracle (as
    // controller_talos.rs).
    let p = compile("talos_thermal_backends");
    for shift in SHIFTS {
        let (c, cmd) = tick(&p, shift);
        let x = solution(&cmd);
        let mut pc = p.clone();
        pc.solver.backend = Backend::Clarabel;
        let (_, cmdc) = tick(&pc, shift);
        let xc = solution(&cmdc);
        let d = max_diff(&x, &xc);
        // The condensed solution against the last level's full QP solved uncondensed.
        let last = p.levels.len() - 1;
        let full = c.full_problem(last);
        assert_eq!(full.n(), x.len());
        let mut b = DenseBackend::for_problem(&full, DenseOptions::default());
        let mut xf = vec![0.0; full.n()];
        b.solve(&full, &mut xf).expect("full QP");
        let df = max_diff(&x, &xf);
        let scale = xf.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
        println!(
            "shift {shift:?}: max |x_dense − x_clarabel| = {d:.2e}, max |x_condensed − x_full| = {df:.2e} (scale {scale:.0})"
        );
        assert!(d <= 1e-6, "dense vs clarabel: {d}");
        assert!(df <= 1e-7 * scale, "condensed vs full: {df}");
    }
}

#[test]
fn a_hot_motor_is_unloaded() {
    // The weighted term alone, so each joint's own margin scales its own weight.
    let p = compile("talos_thermal_weighted");
    let knee = p.model.joint_index("leg_left_4_joint").unwrap();
    let q = Robot::Talos.standing(&p.model);
    let v = vec![0.0; p.model.nv()];
    let run = |hot: bool| {
        let mut c = Controller::new(&p).unwrap();
        let mut cmd = c.command();
        if hot {
            let t_max = p.thermal.as_ref().unwrap().motors[knee]
                .as_ref()
                .unwrap()
                .motor
                .t_max;
            c.thermal_mut()
                .unwrap()
                .set_temperatures(knee, t_max - 1.0, t_max - 10.0)
                .unwrap();
        }
        for _ in 0..3 {
            c.step(&q, &v, &mut cmd)
                .unwrap_or_else(|e| panic!("{}", c.describe(&e)));
        }
        let margin = c.thermal().unwrap().margins()[knee];
        (cmd.tau()[knee], margin)
    };
    let (cold, m_cold) = run(false);
    let (hot, m_hot) = run(true);
    println!(
        "left knee: {cold:.3} N m at margin {m_cold:.2} K, {hot:.3} N m at margin {m_hot:.2} K"
    );
    assert!(m_hot < 2.0 && m_cold > 90.0);
    assert!(
        hot.abs() < cold.abs() - 0.1,
        "hot knee {hot} vs cold {cold}"
    );
}

#[test]
fn the_estimate_heats_with_the_commanded_torques() {
    let p = thermal_program();
    let (c, cmd) = tick(&p, [0.0; 3]);
    let th = c.thermal().unwrap();
    let knee = p.model.joint_index("leg_left_4_joint").unwrap();
    let t_air = 25.0;
    assert!(cmd.tau()[knee].abs() > 10.0);
    assert!(th.core_temperatures()[knee] > t_air);
    // Arms have no motor data in this spec.
    let arm = p.model.joint_index("arm_left_1_joint").unwrap();
    assert!(th.core_temperatures()[arm].is_nan());
}

/// `examples/talos_hand_support_thermal.toml` (two feet and the right hand on a support, the motor
/// data of `examples/talos_thermal.toml`, the load terms in the last level), or without the load
/// terms `examples/talos_hand_support_motors.toml`.
fn hand_support_program(with_terms: bool) -> Program {
    compile(if with_terms {
        "talos_hand_support_thermal"
    } else {
        "talos_hand_support_motors"
    })
}

#[test]
fn a_hand_support_takes_load_off_the_legs() {
    let mut out = Vec::new();
    for with in [false, true] {
        let p = hand_support_program(with);
        let (c, cmd) = tick(&p, [0.0; 3]);
        let hand = c.contact_wrench(c.contact("right_hand").unwrap(), &cmd);
        let (max, j) = max_ratio(&p, cmd.tau());
        let knees: Vec<f64> = ["leg_left_4_joint", "leg_right_4_joint"]
            .iter()
            .map(|n| cmd.tau()[p.model.joint_index(n).unwrap()])
            .collect();
        println!(
            "load terms {with}: hand force {:.1} N (normal {:.1}), max ratio {max:.3} at `{}`, knees {:.1} / {:.1} N m",
            (hand[0].powi(2) + hand[1].powi(2) + hand[2].powi(2)).sqrt(),
            hand[2],
            p.model.joint(j).name,
            knees[0],
            knees[1]
        );
        out.push((max, hand[2]));
    }
    let ((max0, _), (max1, fn1)) = (out[0], out[1]);
    assert!(fn1 > 20.0, "the hand carries load: {fn1} N");
    assert!(
        max1 < 0.95 * max0,
        "max ratio {max1} vs {max0} without the terms"
    );
}
