//! A counting global allocator around 10,000 control ticks of `examples/talos_balance_compensated.toml`
//! (every term of docs/method.md §7 on, and the contact wrench regularisation of eq. (5.2)): a
//! CoM moving sideways, the right foot released and re-activated, the CoM terms reset with each
//! restart of the plant and a deliberately infeasible tick — zero allocations after
//! `Controller::new`.

mod common;

use common::alloc::allocations;
use common::compile_example;
use wbc_compiler::robots::Robot;
use wbc_runtime::controller::Controller;

#[global_allocator]
static GLOBAL: common::alloc::Counting = common::alloc::Counting;

#[test]
fn ten_thousand_compensated_ticks_allocate_nothing() {
    let p = compile_example("talos_balance_compensated");
    let com_task = p.tasks.iter().find(|t| t.name == "com").unwrap();
    assert!(com_task.integral.is_some() && com_task.disturbance.is_some());
    assert!(p.compensation.is_some());
    assert!(p.contacts.iter().all(|c| c.regularization.is_some()));
    let nj = p.model.nj();
    let q0 = Robot::Talos.standing(&p.model);
    let (mut q, mut v, mut qn) = (q0.clone(), vec![0.0; p.model.nv()], q0.clone());
    let mut c = Controller::new(&p).unwrap();
    let mut cmd = c.command();
    let com = c.task("com").unwrap();
    let right = c.contact("right_foot").unwrap();
    c.step(&q, &v, &mut cmd).unwrap();
    let c0: [f64; 3] = c.reference(com).position().unwrap();
    let joints: Vec<_> = (0..nj)
        .map(|j| c.joint(&p.model.joint(j).name).unwrap())
        .collect();
    let (mut ok, mut failed) = (0, 0);
    let before = allocations();
    for i in 0..10_000 {
        common::sway_com(&mut c, com, c0, 0.04, i as f64 * p.dt);
        match i {
            4000 => c.set_contact_active(right, false).unwrap(),
            4030 => c.set_contact_active(right, true).unwrap(),
            7000 => joints
                .iter()
                .for_each(|&h| c.set_torque_limits(h, 0.0, 0.0).unwrap()),
            7001 => joints.iter().enumerate().for_each(|(j, &h)| {
                c.set_torque_limits(h, p.limits.torque_lower[j], p.limits.torque_upper[j])
                    .unwrap()
            }),
            _ => {}
        }
        match c.step(&q, &v, &mut cmd) {
            Ok(_) => ok += 1,
            Err(_) => failed += 1,
        }
        assert!(cmd.tau().iter().all(|t| t.is_finite()));
        common::euler_plant(&p.model, &cmd, p.dt, &mut q, &mut v, &mut qn);
        // The Euler-integrated plant drifts off its contacts slowly: restart it now and then. A
        // state that jumps is not a load to estimate: reset the CoM terms with it.
        if i % 1000 == 999 {
            q.copy_from_slice(&q0);
            v.fill(0.0);
            c.reset_integrals();
        }
    }
    let allocs = allocations() - before;
    println!("{ok} ticks solved, {failed} failed (the infeasible one), {allocs} allocations");
    assert!(failed >= 1, "the infeasible tick must fail");
    assert!(ok >= 9_900, "only {ok} ticks solved");
    assert_eq!(allocs, 0, "allocations in 10,000 ticks");
}
