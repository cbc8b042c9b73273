//! A counting global allocator around 10,000 `ThermalModel::step` calls (and the per-joint
//! accessors a caller reads every tick): zero allocations after `ThermalModel::new`.

use wbc_runtime::program::{JointMotor, ThermalProgram};
use wbc_runtime::thermal::{MotorThermal, ThermalModel};

#[path = "../../tests/common/alloc.rs"]
mod alloc;
use alloc::allocations;

#[global_allocator]
static GLOBAL: alloc::Counting = alloc::Counting;

#[test]
fn ten_thousand_steps_allocate_nothing() {
    let m = MotorThermal {
        c1: 10.0,
        c2: 300.0,
        r1: 1.2,
        r2: 3.0,
        re: 0.35,
        k: 16.0,
        t_max: 125.0,
        t_air: 25.0,
    };
    // 32 joints, every other one with a motor (TALOS-sized).
    let nj = 32;
    let program = ThermalProgram {
        motors: (0..nj)
            .map(|k| {
                (k % 2 == 0).then(|| JointMotor {
                    motor: m,
                    tau_mct: m.tau_mct(),
                    source: String::new(),
                })
            })
            .collect(),
        load_joints: (0..nj).step_by(2).collect(),
        minimax: None,
        weighted: None,
        margin: None,
    };
    let mut model = ThermalModel::new(&program, 1e-3).unwrap();
    let mut tau = vec![0.0; nj];
    let mut sink = 0.0;
    let before = allocations();
    for n in 0..10_000 {
        for (k, t) in tau.iter_mut().enumerate() {
            *t = 150.0 * ((n + k) as f64 * 1e-3).sin();
        }
        model.step(&tau).unwrap();
        sink += model.core_temperatures()[0] + model.margins()[2] + model.min_margin();
        sink += model.housing_temperatures()[4];
        sink += model.state(6).map_or(0.0, |s| s.time_to_t_max(300.0));
        // An error path allocates nothing either.
        sink += model.step(&tau[..3]).is_err() as u8 as f64;
    }
    let after = allocations();
    assert!(sink.is_finite());
    assert_eq!(after - before, 0, "{} allocations", after - before);
    assert!(model.core_temperatures()[0] > 25.0);
}
