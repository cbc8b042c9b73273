//! The per-joint thermal model the controller steps (`ThermalModel`), on the motor data of
//! `examples/talos_thermal.toml`: every joint with a motor follows its own two-resistor model
//! exactly, the joints without one have none, and bad input is refused. (The single-motor model
//! is tested in `runtime/tests/thermal.rs`, which needs no program.)

mod common;

use wbc_runtime::thermal::{ThermalError, ThermalModel, ThermalState};

#[test]
fn thermal_model_steps_every_motor() {
    let p = common::compile_example("talos_thermal");
    let th = p.thermal.as_ref().expect("[thermal] in talos_thermal.toml");
    let nj = p.model.nj();
    let joint = |name: &str| p.model.joint_index(name).unwrap();
    let (knee, torso, arm) = (
        joint("leg_left_4_joint"),
        joint("torso_1_joint"),
        joint("arm_left_1_joint"),
    );
    let motor = |j: usize| th.motors[j].as_ref().unwrap().motor;
    let dt = 1e-3;
    let mut model = ThermalModel::new(th, dt).unwrap();
    assert_eq!(model.joints(), nj);
    // Motor data for the legs and the torso only.
    let with_motor: Vec<usize> = (0..nj)
        .filter(|&j| {
            let name = &p.model.joint(j).name;
            name.starts_with("leg_") || name.starts_with("torso_")
        })
        .collect();
    assert_eq!(model.motor_joints().collect::<Vec<_>>(), with_motor);
    assert!(model.core_temperatures()[arm].is_nan());
    assert_eq!(model.margins()[arm], f64::INFINITY);
    // t_max 125 °C, t_air 25 °C.
    assert_eq!(model.margins()[knee], 100.0);
    let mut tau = vec![0.0; nj];
    tau[knee] = 60.0;
    tau[torso] = 5.0;
    tau[arm] = 1e3;
    let mut a = ThermalState::new(motor(knee), dt).unwrap();
    let mut b = ThermalState::new(motor(torso), dt).unwrap();
    for _ in 0..5000 {
        model.step(&tau).unwrap();
        a.step(tau[knee], dt);
        b.step(tau[torso], dt);
    }
    assert_eq!(model.core_temperatures()[knee], a.t1);
    assert_eq!(model.housing_temperatures()[torso], b.t2);
    assert_eq!(model.margins()[torso], b.margin());
    // Every other joint with a motor stayed at the ambient temperature.
    assert_eq!(model.min_margin(), a.margin().min(b.margin()));
    assert_eq!(model.state(knee).unwrap().t1, a.t1);
    assert!(model.state(arm).is_none());
    assert_eq!(
        model.step(&[0.0; 2]),
        Err(ThermalError::Length {
            expected: nj,
            got: 2
        })
    );
    model.set_temperatures(knee, 90.0, 60.0).unwrap();
    assert_eq!(model.margins()[knee], 35.0);
    assert!(model.set_temperatures(nj + 5, 0.0, 0.0).is_err());
    // A program with a bad motor (what this test varies) is refused, as is a bad period.
    let mut bad = th.clone();
    bad.motors[knee].as_mut().unwrap().motor.re = -1.0;
    assert!(ThermalModel::new(&bad, dt).is_err());
    assert!(ThermalModel::new(th, f64::NAN).is_err());
}
