//! Zero allocation per tick with every joint-load term enabled: 10,000 ticks of TALOS with the
//! minimax and weighted terms and margin-dependent weights (`examples/talos_thermal.toml`), a
//! moving CoM, a foot released and re-activated, a hot motor and the temperature estimate; then
//! 3,000 ticks with everything of issue #7 at once: the load terms, a hand contact and both
//! thigh-on-calf self-contacts (`examples/talos_squat_pads_every_term.toml`).

#![allow(clippy::needless_range_loop)]

mod common;

use common::alloc::{allocations, trace_next};
use wbc_compiler::compile::compile_file;
use wbc_compiler::robots::Robot;
use wbc_runtime::controller::Controller;
use wbc_spec::SourceMap;

#[global_allocator]
static GLOBAL: common::alloc::Counting = common::alloc::Counting;

#[test]
fn ten_thousand_ticks_with_load_terms_allocate_nothing() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/talos_thermal.toml");
    let mut sources = SourceMap::new();
    let p = compile_file(path, &mut sources)
        .unwrap_or_else(|d| panic!("{}", d.render(&sources)))
        .0;
    let th = p.thermal.as_ref().unwrap();
    assert!(th.minimax.is_some() && th.weighted.is_some() && th.margin.is_some());
    let robot = Robot::Talos;
    let knee = p.model.joint_index("leg_left_4_joint").unwrap();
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
    let (mut ok, mut failed, mut ratio_max) = (0, 0, 0.0_f64);
    let mut first_error = None;
    let dt = p.dt;
    let before = allocations();
    for i in 0..10_000 {
        common::sway_com(&mut c, com, c0, 0.03, i as f64 * dt);
        match i {
            3000 => {
                // A hot knee: the margin-dependent weights take over.
                c.thermal_mut()
                    .unwrap()
                    .set_temperatures(knee, 120.0, 100.0)
                    .unwrap();
            }
            4000 => c.set_contact_active(right, false).unwrap(),
            4030 => c.set_contact_active(right, true).unwrap(),
            _ => {}
        }
        if std::env::var_os("WBC_TRACE_ALLOC").is_some() && i == 100 {
            trace_next();
        }
        match c.step(&q, &v, &mut cmd) {
            Ok(_) => {
                ok += 1;
                ratio_max = ratio_max.max(cmd.load_ratio().unwrap());
            }
            Err(e) => {
                first_error.get_or_insert((i, e));
                failed += 1
            }
        }
        common::euler_plant(&p.model, &cmd, dt, &mut q, &mut v, &mut qn);
        if i % 1000 == 999 {
            q.copy_from_slice(&q0);
            v.fill(0.0);
        }
    }
    let allocs = allocations() - before;
    if let Some((i, e)) = first_error {
        println!("first failure at tick {i}: {}", c.describe(&e));
    }
    let hot = c.thermal().unwrap().core_temperatures()[knee];
    println!("{ok} ticks solved, {failed} failed, max load ratio {ratio_max:.3}, hot knee now {hot:.2} °C, {allocs} allocations");
    assert_eq!(
        failed, 0,
        "every tick solves (a released foot and a hot motor included)"
    );
    assert!(ratio_max > 0.0 && ratio_max.is_finite());
    assert_eq!(allocs, 0, "allocations in 10,000 ticks");
    every_term_at_once();
}

/// The squat with both self-contacts, a right-hand point contact and the load terms
/// (`examples/talos_squat_pads_every_term.toml`).
fn every_term_at_once() {
    let p = common::compile_example("talos_squat_pads_every_term");
    assert_eq!(
        p.contacts
            .iter()
            .filter(|c| c.other_frame.is_some())
            .count(),
        2
    );
    let model = &p.model;
    let q = common::talos_squat(model);
    let mut v = vec![0.0; model.nv()];
    let knee = model.joint_v_index(model.joint_index("leg_left_4_joint").unwrap());
    let mut c = Controller::new(&p).unwrap();
    let mut cmd = c.command();
    let pads = [
        c.contact("left_thigh_on_calf").unwrap(),
        c.contact("right_thigh_on_calf").unwrap(),
    ];
    for h in pads {
        c.set_contact_active(h, true).unwrap();
    }
    c.step(&q, &v, &mut cmd)
        .unwrap_or_else(|e| panic!("{}", c.describe(&e)));
    let (mut ok, mut pad_force) = (0, 0.0_f64);
    let before = allocations();
    for i in 0..3000 {
        if i == 1500 {
            c.set_contact_active(pads[1], false).unwrap();
        }
        if i == 1520 {
            c.set_contact_active(pads[1], true).unwrap();
        }
        v[knee] = 0.01 * ((i % 7) as f64 - 3.0);
        if c.step(&q, &v, &mut cmd).is_ok() && !cmd.is_safe() {
            ok += 1;
            pad_force = pad_force.max(c.contact_wrench(pads[0], &cmd)[2]);
        }
    }
    let allocs = allocations() - before;
    let ratio = cmd.load_ratio().unwrap_or(f64::NAN);
    println!("every term: {ok}/3000 ticks solved, thigh-on-calf force up to {pad_force:.1} N, load ratio {ratio:.3}, {allocs} allocations");
    assert!(ok >= 2990, "only {ok} ticks solved");
    assert!(
        pad_force > 1.0,
        "the self-contact carries load: {pad_force} N"
    );
    assert_eq!(allocs, 0, "allocations with every term enabled");
}
