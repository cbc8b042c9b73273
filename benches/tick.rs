//! Criterion benchmark of a full control tick (dynamics + assembly + solve, dense backend) for
//! TALOS and G1 standing: two wrench-cone feet (`examples/<robot>_tick.toml`) or four corner forces
//! per foot (`examples/<robot>_tick_four_forces.toml`), CoM, torso orientation, posture. Group
//! `terms`: what the terms of docs/method.md eq. (5.2) and §7 cost on TALOS, each next to the
//! same task file without them — `talos_tick` against `talos_tick_contact_cost` (the contact
//! wrench regularisation), `talos_balance` against `talos_balance_compensated` (CoM integral,
//! injected damping, friction compensation), and `talos_balance_robust` (the non-twin controller:
//! CoM disturbance estimate and integral, injected damping). Group `servo`: a tick of
//! `examples/<robot>_balance_robust.toml` alone and followed by `Controller::servo_targets`
//! (the PD-servo output path, docs/method.md §5). Group `formulation`: one task file,
//! `examples/<robot>_balance_position.toml`, compiled with `formulation = "inverse_dynamics"`
//! and `"position"` (the latter with the soles' measured wrenches and the joints' measured
//! torques set, as a position-controlled robot's sensors give them: the torque solution's, and
//! the robot measured at its commanded configuration).

#![allow(clippy::needless_range_loop)]

#[path = "../tests/common/mod.rs"]
mod common;

use common::{compile_example, FormulationTwins};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use std::hint::black_box;
use wbc_compiler::robots::Robot;
use wbc_runtime::controller::Controller;

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("tick");
    for robot in Robot::ALL {
        for (name, suffix) in [("wrench", ""), ("four_forces", "_four_forces")] {
            let p = compile_example(&format!("{}_tick{suffix}", robot.name()));
            let q = robot.standing(&p.model);
            let v = vec![0.0; p.model.nv()];
            let mut ctl = Controller::new(&p).unwrap();
            let mut cmd = ctl.command();
            ctl.step(&q, &v, &mut cmd).unwrap();
            g.bench_function(BenchmarkId::new(name, robot.name()), |b| {
                b.iter(|| black_box(ctl.step(&q, &v, &mut cmd).unwrap().iterations))
            });
        }
    }
    g.finish();
    let mut g = c.benchmark_group("terms");
    let robot = Robot::Talos;
    for file in [
        "talos_tick",
        "talos_tick_contact_cost",
        "talos_balance",
        "talos_balance_compensated",
        "talos_balance_robust",
    ] {
        let p = compile_example(file);
        let q = robot.standing(&p.model);
        // A small joint velocity, so damping and friction compute on non-zero rates.
        let mut v = vec![0.0; p.model.nv()];
        for x in &mut v[6..] {
            *x = 0.01;
        }
        let mut ctl = Controller::new(&p).unwrap();
        let mut cmd = ctl.command();
        ctl.step(&q, &v, &mut cmd).unwrap();
        g.bench_function(file, |b| {
            b.iter(|| black_box(ctl.step(&q, &v, &mut cmd).unwrap().iterations))
        });
    }
    g.finish();
    let mut g = c.benchmark_group("servo");
    for robot in Robot::ALL {
        let p = compile_example(&format!("{}_balance_robust", robot.name()));
        let q = robot.standing(&p.model);
        let v = vec![0.0; p.model.nv()];
        let nj = p.model.nj();
        let (mut q_d, mut v_d) = (vec![0.0; nj], vec![0.0; nj]);
        let mut ctl = Controller::new(&p).unwrap();
        let mut cmd = ctl.command();
        ctl.step(&q, &v, &mut cmd).unwrap();
        g.bench_function(BenchmarkId::new("step", robot.name()), |b| {
            b.iter(|| black_box(ctl.step(&q, &v, &mut cmd).unwrap().iterations))
        });
        g.bench_function(BenchmarkId::new("step_servo_targets", robot.name()), |b| {
            b.iter(|| {
                let it = ctl.step(&q, &v, &mut cmd).unwrap().iterations;
                ctl.servo_targets(&q, &v, &cmd, &mut q_d, &mut v_d).unwrap();
                black_box((it, q_d[0]))
            })
        });
    }
    g.finish();
    let mut g = c.benchmark_group("formulation");
    for robot in Robot::ALL {
        let mut twins = FormulationTwins::new(robot);
        let mut qm = twins.q.clone();
        g.bench_function(BenchmarkId::new("inverse_dynamics", robot.name()), |b| {
            b.iter(|| black_box(twins.torque_tick()))
        });
        g.bench_function(BenchmarkId::new("position", robot.name()), |b| {
            b.iter(|| black_box(twins.position_tick(&mut qm)))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
