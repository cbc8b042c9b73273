//! A counting global allocator around 10,000 full dynamics updates on TALOS and G1: zero
//! allocations after `Data::new`.

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use wbc_compiler::robots::Robot;
use wbc_compiler::urdf::load_model;
use wbc_runtime::dynamics::{self as dyn_, Data, Reference};
use wbc_runtime::model::Root;

use wbc_runtime::alloc_count::{allocations, Counting};

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn full_dynamics_updates_allocate_nothing() {
    for robot in Robot::ALL {
        let model =
            load_model(robot.urdf(), Root::FreeFlyer).expect("robot URDF (run scripts/setup.sh)");
        let frames: Vec<usize> = robot
            .end_effectors()
            .iter()
            .map(|n| model.frame_index(n).expect("frame"))
            .collect();
        let mut data = Data::new(&model);
        let mut rng = StdRng::seed_from_u64(1);
        let states: Vec<(Vec<f64>, Vec<f64>)> = (0..16)
            .map(|_| {
                let mut q = model.neutral();
                for x in q[7..].iter_mut() {
                    *x += rng.random_range(-0.5..0.5);
                }
                let v = (0..model.nv())
                    .map(|_| rng.random_range(-1.0..1.0))
                    .collect();
                (q, v)
            })
            .collect();
        let mut jac = vec![0.0; 6 * model.nv()];
        let mut tau = vec![0.0; model.nv()];
        let before = allocations();
        let mut check = 0.0;
        for i in 0..10_000 {
            let (q, v) = &states[i % states.len()];
            dyn_::compute_all(&model, &mut data, q, v);
            for &f in &frames {
                dyn_::frame_jacobian(&model, &data, f, Reference::WorldAligned, &mut jac);
                check += dyn_::frame_drift(&model, &data, f, Reference::Local).lin.x;
            }
            tau.copy_from_slice(dyn_::rnea(&model, &mut data, q, v, v));
            check += tau[0] + jac[0];
        }
        let after = allocations();
        assert!(check.is_finite());
        assert_eq!(
            after - before,
            0,
            "{}: allocations in 10,000 updates",
            robot.name()
        );
    }
}
