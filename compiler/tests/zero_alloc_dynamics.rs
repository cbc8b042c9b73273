//! A counting global allocator around 10,000 full dynamics updates on TALOS and G1: zero
//! allocations after `Data::new`.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use wbc_compiler::robots::Robot;
use wbc_compiler::urdf::load_model;
use wbc_runtime::dynamics::{self as dyn_, Data, Reference};
use wbc_runtime::model::Root;

struct Counting;
static ALLOCS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.realloc(p, l, n) }
    }
}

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
        let before = ALLOCS.load(Ordering::SeqCst);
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
        let after = ALLOCS.load(Ordering::SeqCst);
        assert!(check.is_finite());
        assert_eq!(
            after - before,
            0,
            "{}: allocations in 10,000 updates",
            robot.name()
        );
    }
}
