//! Zero allocation per tick of the position formulation: 10,000 ticks of TALOS
//! (`examples/talos_position.toml`) with a swaying CoM, measured foot wrenches, a line-contact
//! switch of the left sole and back, the right hand switched on (approaching) and off, and a
//! failing tick (the safe command). The state is held fixed (no plant): the
//! allocation count, not the motion, is under test.

mod common;

use common::alloc::allocations;
use wbc_compiler::robots::Robot;
use wbc_runtime::controller::Controller;

#[global_allocator]
static GLOBAL: common::alloc::Counting = common::alloc::Counting;

#[test]
fn ten_thousand_position_ticks_allocate_nothing() {
    let p = common::compile_example("talos_position");
    let twin = common::compile_example_as("talos_position", "inverse_dynamics");
    let q = Robot::Talos.standing(&p.model);
    let v = vec![0.0; p.model.nv()];
    // The rest wrenches of the torque twin: what the feet measure standing still.
    let mut t = Controller::new(&twin).unwrap();
    let mut tc = t.command();
    t.step(&q, &v, &mut tc).unwrap();
    let wl = t.contact_wrench(t.contact("left_foot").unwrap(), &tc);
    let wr = t.contact_wrench(t.contact("right_foot").unwrap(), &tc);
    let mut c = Controller::new(&p).unwrap();
    let mut cmd = c.command();
    let com = c.task("com").unwrap();
    let (left, right, hand) = (
        c.contact("left_foot").unwrap(),
        c.contact("right_foot").unwrap(),
        c.contact("right_hand").unwrap(),
    );
    c.set_measured_wrench(left, &wl).unwrap();
    c.set_measured_wrench(right, &wr).unwrap();
    c.step(&q, &v, &mut cmd).unwrap();
    let c0: [f64; 3] = c.reference(com).position().unwrap();
    let mut toe = wl;
    toe[4] = -0.095 * wl[2];
    let (mut ok, mut failed, mut lines, mut approaching) = (0, 0, 0, 0);
    let mut first_error = None;
    let before = allocations();
    for i in 0..10_000 {
        common::sway_com(&mut c, com, c0, 0.01, i as f64 * p.dt);
        match i {
            2000 => c.set_measured_wrench(left, &toe).unwrap(),
            2500 => c.set_measured_wrench(left, &wl).unwrap(),
            4000 => {
                c.set_measured_wrench(hand, &[0.0; 3]).unwrap();
                c.set_contact_active(hand, true).unwrap();
            }
            // Released while approaching. (Releasing it after it has touched, an active →
            // inactive switch of a contact under damping control, currently makes level 0
            // cycle in the dense active set: a known bug, see docs/method.md §6.8.)
            4500 => c.set_contact_active(hand, false).unwrap(),
            7000 => c.set_contact_force_bounds(left, 1e5, 2e5).unwrap(),
            7001 => c
                .set_contact_force_bounds(left, 5.0, f64::INFINITY)
                .unwrap(),
            _ => {}
        }
        match c.step(&q, &v, &mut cmd) {
            Ok(_) => ok += 1,
            Err(e) => {
                if first_error.is_none() {
                    first_error = Some((i, e));
                }
                failed += 1
            }
        }
        let r = c.position_report().unwrap();
        lines += usize::from(r.line[0] != [0, 0]);
        approaching += usize::from(r.approaching[2]);
    }
    let allocated = allocations() - before;
    if let Some((i, e)) = first_error {
        eprintln!("first failure, tick {i}: {}", c.describe(&e));
    }
    eprintln!("{ok} ticks ok, {failed} failed, {lines} in line contact, {approaching} approaching");
    assert_eq!(allocated, 0, "{allocated} allocations in 10,000 ticks");
    assert_eq!(failed, 1, "only the impossible force bound fails");
    assert_eq!(lines, 500);
    assert_eq!(approaching, 500);
}
