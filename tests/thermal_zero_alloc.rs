//! A counting global allocator around 10,000 `ThermalModel::step` calls (and the per-joint
//! accessors a caller reads every tick) on the motor data of `examples/talos_thermal.toml`: zero
//! allocations after `ThermalModel::new`.

mod common;

use common::alloc::allocations;
use wbc_runtime::thermal::ThermalModel;

#[global_allocator]
static GLOBAL: common::alloc::Counting = common::alloc::Counting;

#[test]
fn ten_thousand_steps_allocate_nothing() {
    let p = common::compile_example("talos_thermal");
    let program = p.thermal.as_ref().expect("[thermal] in talos_thermal.toml");
    let nj = p.model.nj();
    // Joints read below: two with a motor (a knee, the first torso joint), one without (an arm).
    let joint = |name: &str| p.model.joint_index(name).unwrap();
    let (knee, torso, arm) = (
        joint("leg_left_4_joint"),
        joint("torso_1_joint"),
        joint("arm_left_1_joint"),
    );
    assert!(program.motors[knee].is_some() && program.motors[arm].is_none());
    let mut model = ThermalModel::new(program, 1e-3).unwrap();
    let mut tau = vec![0.0; nj];
    let mut sink = 0.0;
    let before = allocations();
    for n in 0..10_000 {
        for (k, t) in tau.iter_mut().enumerate() {
            *t = 150.0 * ((n + k) as f64 * 1e-3).sin();
        }
        model.step(&tau).unwrap();
        sink += model.core_temperatures()[knee] + model.margins()[torso] + model.min_margin();
        sink += model.housing_temperatures()[torso] + model.margins()[arm].min(0.0);
        sink += model.state(knee).map_or(0.0, |s| s.time_to_t_max(300.0));
        // An error path allocates nothing either.
        sink += model.step(&tau[..3]).is_err() as u8 as f64;
    }
    let after = allocations();
    assert!(sink.is_finite());
    assert_eq!(after - before, 0, "{} allocations", after - before);
    assert!(model.core_temperatures()[knee] > 25.0);
}
