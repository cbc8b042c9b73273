//! A counting global allocator around 1,000 ticks of the `nullspace` formulation on TALOS (both
//! feet, CoM swaying, the right foot released and re-activated): zero allocations after
//! `Controller::new`.

mod common;

use common::alloc::allocations;
use common::compile_example;
use wbc_compiler::robots::Robot;
use wbc_runtime::configuration::integrate;
use wbc_runtime::controller::Controller;

#[global_allocator]
static GLOBAL: common::alloc::Counting = common::alloc::Counting;

#[test]
fn a_thousand_nullspace_ticks_allocate_nothing() {
    for file in ["talos_tick_nullspace", "talos_tick_nullspace_four_forces"] {
        let robot = Robot::Talos;
        let p = compile_example(file);
        let q0 = robot.standing(&p.model);
        let mut q = q0.clone();
        let mut v = vec![0.0; p.model.nv()];
        let mut qn = q.clone();
        let mut c = Controller::new(&p).unwrap();
        let mut cmd = c.command();
        let com = c.task("com").unwrap();
        let right = c.contact("right_foot").unwrap();
        c.step(&q, &v, &mut cmd).unwrap();
        let c0: [f64; 3] = c.reference(com).position().unwrap();
        let dt = p.dt;
        let mut ok = 0;
        let before = allocations();
        for i in 0..1_000 {
            common::sway_com(&mut c, com, c0, 0.04, i as f64 * dt);
            match i {
                400 => c.set_contact_active(right, false).unwrap(),
                430 => c.set_contact_active(right, true).unwrap(),
                _ => {}
            }
            if c.step(&q, &v, &mut cmd).is_ok() {
                ok += 1;
            }
            let _ = c.nullspace_report();
            for (vi, ai) in v.iter_mut().zip(cmd.vdot()) {
                *vi += ai * dt;
            }
            integrate(&p.model, &q, &v, dt, &mut qn);
            q.copy_from_slice(&qn);
        }
        let allocs = allocations() - before;
        println!("{file}: {ok} nullspace ticks, {allocs} allocations");
        assert_eq!(ok, 1_000);
        assert_eq!(allocs, 0, "allocations in 1,000 nullspace ticks");
        let _ = q0;
    }
}
