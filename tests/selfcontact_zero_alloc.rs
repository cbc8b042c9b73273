//! Zero allocation in `Controller::step` with self-collision (`between`) contacts: TALOS in the
//! squat of `examples/talos_squat_pads.toml`, both thigh-on-calf contacts active, released and
//! re-activated, on the condensed dense path (the clarabel backend allocates in every solve by
//! design: `runtime/src/qp/clarabel.rs`).

mod common;

use common::alloc::{allocations, trace_next};
use wbc_compiler::compile::compile_file;
use wbc_runtime::controller::Controller;
use wbc_runtime::program::Backend;
use wbc_spec::SourceMap;

#[global_allocator]
static GLOBAL: common::alloc::Counting = common::alloc::Counting;

#[test]
fn ticks_with_self_contacts_allocate_nothing() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/talos_squat_pads.toml");
    for (backend, ticks) in [(Backend::Dense, 3000)] {
        let mut sources = SourceMap::new();
        let (mut p, _) =
            compile_file(&path, &mut sources).unwrap_or_else(|d| panic!("{}", d.render(&sources)));
        p.solver.backend = backend;
        let model = &p.model;
        let q = common::talos_squat(model);
        let mut v = vec![0.0; model.nv()];
        let mut c = Controller::new(&p).unwrap();
        let pads = [
            c.contact("left_thigh_on_calf").unwrap(),
            c.contact("right_thigh_on_calf").unwrap(),
        ];
        let knee = model.joint_v_index(model.joint_index("leg_left_4_joint").unwrap());
        let mut cmd = c.command();
        for h in pads {
            c.set_contact_active(h, true).unwrap();
        }
        c.step(&q, &v, &mut cmd).unwrap();
        let mut ok = 0;
        let before = allocations();
        for i in 0..ticks {
            if i == ticks / 2 {
                c.set_contact_active(pads[1], false).unwrap();
            }
            if i == ticks / 2 + 20 {
                c.set_contact_active(pads[1], true).unwrap();
            }
            v[knee] = 0.01 * ((i % 7) as f64 - 3.0);
            if std::env::var_os("WBC_TRACE_ALLOC").is_some() && i == 10 {
                trace_next();
            }
            if c.step(&q, &v, &mut cmd).is_ok() && !cmd.is_safe() {
                ok += 1;
            }
        }
        let allocs = allocations() - before;
        println!("{backend:?}: {ok}/{ticks} ticks solved, {allocs} allocations");
        assert_eq!(ok, ticks, "{backend:?}: every tick solves");
        assert_eq!(allocs, 0, "{backend:?}: allocations in {ticks} ticks");
    }
}
