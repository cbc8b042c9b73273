//! A counting global allocator around 10,000 control ticks on TALOS (default dense backend; linear
//! cones, four forces, exact cones): a CoM moving sideways, friction lowered so the cones bind
//! (ticks 1000–3000), the right foot released and re-activated, and a deliberately infeasible
//! tick (all torque limits at zero) — zero allocations after `Controller::new`.

#![allow(clippy::needless_range_loop)]

mod common;

use common::alloc::{allocations, trace_next};
use common::compile_example;
use wbc_compiler::robots::Robot;
use wbc_runtime::controller::Controller;

#[global_allocator]
static GLOBAL: common::alloc::Counting = common::alloc::Counting;

#[test]
fn ten_thousand_ticks_allocate_nothing() {
    for file in [
        "talos_tick",
        "talos_tick_four_forces",
        "talos_tick_exact_cone",
    ] {
        let robot = Robot::Talos;
        let p = compile_example(file);
        let nj = p.model.nj();
        let q0 = robot.standing(&p.model);
        let mut q = q0.clone();
        let mut v = vec![0.0; p.model.nv()];
        let mut qn = q.clone();
        let mut c = Controller::new(&p).unwrap();
        let mut cmd = c.command();
        let com = c.task("com").unwrap();
        let right = c.contact("right_foot").unwrap();
        let left = c.contact("left_foot").unwrap();
        c.step(&q, &v, &mut cmd).unwrap();
        let c0: [f64; 3] = c.reference(com).position().unwrap();
        let (mut ok, mut failed, mut max_rounds) = (0, 0, 0);
        let dt = p.dt;
        let before = allocations();
        for i in 0..10_000 {
            common::sway_com(&mut c, com, c0, 0.04, i as f64 * dt);
            match i {
                1000 | 3000 => {
                    let mu = if i == 1000 { 0.02 } else { p.contacts[0].mu };
                    c.set_contact_friction(left, mu).unwrap();
                    c.set_contact_friction(right, mu).unwrap();
                }
                4000 => c.set_contact_active(right, false).unwrap(),
                4030 => c.set_contact_active(right, true).unwrap(),
                7000 => {
                    for j in 0..nj {
                        c.set_torque_limits(c.joint(&p.model.joint(j).name).unwrap(), 0.0, 0.0)
                            .unwrap();
                    }
                }
                7001 => {
                    for j in 0..nj {
                        c.set_torque_limits(
                            c.joint(&p.model.joint(j).name).unwrap(),
                            p.limits.torque_lower[j],
                            p.limits.torque_upper[j],
                        )
                        .unwrap();
                    }
                }
                _ => {}
            }
            if std::env::var_os("WBC_TRACE_ALLOC").is_some() && i == 100 {
                trace_next();
            }
            match c.step(&q, &v, &mut cmd) {
                Ok(info) => {
                    ok += 1;
                    max_rounds = max_rounds.max(info.cone_rounds);
                }
                Err(_) => failed += 1,
            }
            common::euler_plant(&p.model, &cmd, dt, &mut q, &mut v, &mut qn);
            // The Euler-integrated plant drifts off its contacts slowly: restart it now and then.
            if i % 1000 == 999 {
                q.copy_from_slice(&q0);
                v.fill(0.0);
            }
        }
        let allocs = allocations() - before;
        println!(
            "{file}: {ok} ticks solved, {failed} failed (the infeasible one), {allocs} allocations, at most {max_rounds} cone rounds per tick"
        );
        if file.ends_with("exact_cone") {
            assert!(
                max_rounds > 1,
                "the exact cones never needed a second round"
            );
        }
        assert!(failed >= 1, "the infeasible tick must fail");
        assert!(ok >= 9_900, "only {ok} ticks solved");
        assert_eq!(allocs, 0, "allocations in 10,000 ticks");
    }
}
