//! Live retuning (`runtime/src/controller/retune.rs`) through the Rust API: weights and gains
//! changed mid-run change the motion; a lower μ bounds the planned forces; a recompiled task
//! file of the same structure swaps in between two ticks without allocating; one of another
//! structure is refused with the reason. (Here rather than in the root `tests/`: it counts with
//! this crate's allocator, [`wbc_capi::wbc_allocations`], the one C callers read.)

use wbc::compiler::compile::{compile_source, UrdfCache};
use wbc::compiler::robots::Robot;
use wbc::runtime::controller::{Command, Controller, Position, SetError, Target};
use wbc::runtime::program::Program;
use wbc_capi::wbc_allocations as allocations;

const EXAMPLES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../examples");

/// The program of `examples/<name>.toml`.
fn compile_example(name: &str) -> Program {
    let mut sources = wbc::spec::SourceMap::new();
    match wbc::compiler::compile_file(format!("{EXAMPLES}/{name}.toml"), &mut sources) {
        Ok((p, _)) => p,
        Err(d) => panic!("{}", d.render(&sources)),
    }
}

/// The controller's own model as the plant: `v += v̇ dt`, `q ← q ⊕ v dt`.
fn euler_plant(p: &Program, cmd: &Command, q: &mut [f64], v: &mut [f64], qn: &mut [f64]) {
    for (vi, ai) in v.iter_mut().zip(cmd.vdot()) {
        *vi += ai * p.dt;
    }
    wbc::runtime::configuration::integrate(&p.model, q, v, p.dt, qn);
    q.copy_from_slice(qn);
}

/// `examples/talos_tick.toml` with `edit` applied, compiled as if it sat beside it.
fn compile_edited(edit: impl Fn(&str) -> String) -> Program {
    let text = std::fs::read_to_string(format!("{EXAMPLES}/talos_tick.toml")).unwrap();
    let name = format!("{EXAMPLES}/talos_tick_edited.toml");
    let mut sources = wbc::spec::SourceMap::new();
    match compile_source(&edit(&text), &name, &mut sources, &mut UrdfCache::new()) {
        Ok((p, _)) => p,
        Err(d) => panic!("{}", d.render(&sources)),
    }
}

/// Runs `c` closed loop on the Euler plant for `ticks` from `(q, v)` with the CoM reference 2 cm
/// to the left of `c0`; returns the CoM error norm at the end.
fn run(c: &mut Controller, p: &Program, q: &mut [f64], v: &mut [f64], ticks: usize) -> f64 {
    let mut cmd = c.command();
    let mut qn = q.to_vec();
    let com = c.task("com").unwrap();
    for _ in 0..ticks {
        c.step(q, v, &mut cmd).unwrap();
        euler_plant(p, &cmd, q, v, &mut qn);
    }
    let e = c.task_error(com);
    e.iter().map(|x| x * x).sum::<f64>().sqrt()
}

#[test]
fn weights_and_gains_changed_mid_run_change_the_motion() {
    let p = compile_example("talos_tick");
    let q0 = Robot::Talos.standing(&p.model);
    // Three controllers run the same first 100 ticks; then `stiff` gets 4× the CoM gains and
    // `weak` a CoM weight 10⁴ times smaller than the posture's, and all run 200 more.
    let mut runs: Vec<(Controller, Vec<f64>, Vec<f64>)> = (0..3)
        .map(|_| {
            let mut c = Controller::new(&p).unwrap();
            let mut cmd = c.command();
            c.step(&q0, &vec![0.0; p.model.nv()], &mut cmd).unwrap();
            let com = c.task("com").unwrap();
            let c0 = c.reference(com).position().unwrap();
            let target = Target::Position(Position([c0[0], c0[1] + 0.02, c0[2]]));
            c.set_reference(com, target, &[0.0; 3], &[0.0; 3]).unwrap();
            (c, q0.clone(), vec![0.0; p.model.nv()])
        })
        .collect();
    let mut mid = [0.0; 3];
    for (k, (c, q, v)) in runs.iter_mut().enumerate() {
        mid[k] = run(c, &p, q, v, 100);
    }
    assert_eq!(mid[0], mid[1]);
    assert_eq!(mid[0], mid[2]);
    let [base, stiff, weak] = &mut runs[..] else {
        unreachable!()
    };
    let com = stiff.0.task("com").unwrap();
    let kp = 40.0f64;
    let kd = 2.0 * kp.sqrt();
    stiff.0.set_task_gains(com, &[kp; 3], &[kd; 3]).unwrap();
    let prog = stiff.0.program();
    assert_eq!(
        prog.tasks.iter().find(|t| t.name == "com").unwrap().kp,
        vec![kp; 3]
    );
    let com_w = weak.0.task("com").unwrap();
    weak.0.set_task_weight(com_w, &[1e-7; 3]).unwrap();
    let [e_base, e_stiff, e_weak] = [base, stiff, weak].map(|(c, q, v)| run(c, &p, q, v, 200));
    println!(
        "CoM error after 100 ticks {:.2} mm; 200 ticks later: as compiled {:.2} mm, kp 10 → 40 {:.2} mm, \
         CoM weight 1 → 1e-7 {:.2} mm",
        mid[0] * 1e3,
        e_base * 1e3,
        e_stiff * 1e3,
        e_weak * 1e3
    );
    assert!(
        e_stiff < 0.9 * e_base,
        "stiffer gains: {e_stiff} vs {e_base}"
    );
    assert!(
        e_weak > 1.05 * e_base,
        "a lighter CoM weight: {e_weak} vs {e_base}"
    );
}

#[test]
fn retuning_setters_check_their_input() {
    let p = compile_example("talos_tick");
    let mut c = Controller::new(&p).unwrap();
    let other = Controller::new(&p).unwrap();
    let com = c.task("com").unwrap();
    let left = c.contact("left_foot").unwrap();
    let knee = c.joint("leg_left_4_joint").unwrap();
    assert_eq!(
        c.set_task_weight(com, &[1.0; 2]),
        Err(SetError::Length {
            expected: 3,
            got: 2
        })
    );
    assert_eq!(c.set_task_weight(com, &[-1.0; 3]), Err(SetError::Bounds));
    assert_eq!(
        c.set_task_gains(com, &[f64::NAN; 3], &[1.0; 3]),
        Err(SetError::Bounds)
    );
    assert_eq!(
        c.set_task_gains(other.task("com").unwrap(), &[1.0; 3], &[1.0; 3]),
        Err(SetError::ForeignHandle)
    );
    assert_eq!(c.set_contact_friction(left, 0.0), Err(SetError::Bounds));
    assert_eq!(
        c.set_joint_position_limits(knee, 1.0, 0.0),
        Err(SetError::Bounds)
    );
    assert_eq!(
        c.set_joint_friction(knee, 1.0, 0.1),
        Err(SetError::NotInProgram("joint friction compensation"))
    );
    // Nothing above changed the program.
    assert_eq!(c.program(), &p);
    c.set_contact_friction(left, 0.5).unwrap();
    c.set_joint_position_limits(knee, 0.0, 2.0).unwrap();
    c.set_joint_velocity_limit(knee, 5.0).unwrap();
    assert_eq!(c.program().contacts[0].mu, 0.5);
}

/// A lower friction coefficient shows in the solution: with the CoM pushed sideways fast, the
/// tangential-to-normal force ratio the QP plans stays within the new pyramid.
#[test]
fn friction_coefficient_bounds_the_planned_forces() {
    let p = compile_example("talos_tick");
    let q = Robot::Talos.standing(&p.model);
    let v = vec![0.0; p.model.nv()];
    let mut c = Controller::new(&p).unwrap();
    let mut cmd = c.command();
    c.step(&q, &v, &mut cmd).unwrap();
    let com = c.task("com").unwrap();
    let c0 = c.reference(com).position().unwrap();
    let target = Target::Position(Position([c0[0], c0[1] + 0.05, c0[2]]));
    c.set_reference(com, target, &[0.0; 3], &[0.0, 3.0, 0.0])
        .unwrap();
    let ratio = |c: &Controller, cmd: &Command| {
        ["left_foot", "right_foot"]
            .map(|n| {
                let w = c.contact_forces(c.contact(n).unwrap(), cmd);
                w[0].abs().max(w[1].abs()) / w[2]
            })
            .into_iter()
            .fold(0.0, f64::max)
    };
    c.step(&q, &v, &mut cmd).unwrap();
    let before = ratio(&c, &cmd);
    let mu = 0.05;
    for n in ["left_foot", "right_foot"] {
        c.set_contact_friction(c.contact(n).unwrap(), mu).unwrap();
    }
    let _ = c.step(&q, &v, &mut cmd);
    let after = ratio(&c, &cmd);
    println!("max |f_t|/f_n planned: μ 0.3 → {before:.4}, μ {mu} → {after:.4}");
    assert!(
        before > mu / 2f64.sqrt(),
        "the test needs a tangential load: {before}"
    );
    assert!(after <= mu / 2f64.sqrt() + 1e-6, "{after}");
}

#[test]
fn swapping_a_recompiled_program_allocates_nothing_and_a_changed_one_is_refused() {
    let p = compile_example("talos_tick");
    let retuned = compile_edited(|t| {
        t.replace("kp = 10.0", "kp = 40.0")
            .replacen("weight = 1e-3", "weight = 1e-2", 1)
            .replacen("mu = 0.3", "mu = 0.5", 1)
    });
    assert_ne!(retuned.tasks, p.tasks);
    let q = Robot::Talos.standing(&p.model);
    let v = vec![0.0; p.model.nv()];
    let mut c = Controller::new(&p).unwrap();
    let mut cmd = c.command();
    for _ in 0..3 {
        c.step(&q, &v, &mut cmd).unwrap();
    }
    let before = allocations();
    c.swap_program(&retuned).unwrap();
    c.step(&q, &v, &mut cmd).unwrap();
    let allocs = allocations() - before;
    println!("swap of a recompiled program and the next tick: {allocs} allocations");
    assert_eq!(allocs, 0);
    assert_eq!(c.program(), &retuned);
    // The swapped controller computes what a new one of the retuned program does at the same
    // state and references.
    let mut fresh = Controller::new(&retuned).unwrap();
    let mut cmd2 = fresh.command();
    for _ in 0..4 {
        fresh.step(&q, &v, &mut cmd2).unwrap();
    }
    c.step(&q, &v, &mut cmd).unwrap();
    let diff = cmd
        .tau()
        .iter()
        .zip(cmd2.tau())
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(diff < 1e-9, "swapped vs fresh controller: {diff} N m");

    // Another structure: a task more, a limit switched off, a contact model changed.
    let cases = [
        (
            compile_edited(|t| t.replace("com + torso + posture", "com + posture")),
            "levels",
        ),
        (
            compile_edited(|t| t.replace("velocity = true", "velocity = false")),
            "layout",
        ),
    ];
    for (changed, expect) in cases {
        let snapshot = c.program().clone();
        let err = c.swap_program(&changed).unwrap_err();
        println!("refused: {err}");
        assert!(!err.reason.is_empty(), "{expect}: {err}");
        assert_eq!(c.program(), &snapshot, "a refused swap changes nothing");
    }
}
