//! Per-joint thermal estimate stepped with the commanded torques: the motor model of
//! [`wbc_program::motor`] (two-resistor, exact discretisation) for every joint with motor data.

use wbc_program::motor::positive;
pub use wbc_program::motor::{Discrete, MotorThermal, ThermalError};

use crate::program::ThermalProgram;

/// Core and housing temperatures of one motor with its exact per-period update.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThermalState {
    /// The motor.
    pub motor: MotorThermal,
    /// Core temperature `T1` (°C).
    pub t1: f64,
    /// Housing temperature `T2` (°C).
    pub t2: f64,
    discrete: Discrete,
}

impl ThermalState {
    /// A motor at ambient temperature, its update precomputed for period `dt` (s).
    pub fn new(motor: MotorThermal, dt: f64) -> Result<Self, ThermalError> {
        motor.validate()?;
        positive("dt", dt)?;
        Ok(Self {
            motor,
            t1: motor.t_air,
            t2: motor.t_air,
            discrete: motor.discretise(dt),
        })
    }

    /// The precomputed update.
    pub fn discrete(&self) -> &Discrete {
        &self.discrete
    }

    /// Advances by `dt` (s) with `tau` (N m) held; allocation-free. The precomputed update is
    /// used when `dt` is the construction period, otherwise it is recomputed (two `exp`); a
    /// `dt` that is not finite and > 0 leaves the state unchanged.
    pub fn step(&mut self, tau: f64, dt: f64) {
        if !(dt.is_finite() && dt > 0.0) {
            return;
        }
        if dt != self.discrete.dt {
            self.discrete = self.motor.discretise(dt);
        }
        let air = self.motor.t_air;
        let y = self
            .discrete
            .apply([self.t1 - air, self.t2 - air], self.motor.heat(tau));
        self.t1 = y[0] + air;
        self.t2 = y[1] + air;
    }

    /// Temperature margin `Tmax − T1` (K).
    pub fn margin(&self) -> f64 {
        self.motor.t_max - self.t1
    }

    /// Time (s) until the core reaches `t_max` with `tau` held ([`MotorThermal::time_to_t_max`]).
    pub fn time_to_t_max(&self, tau: f64) -> f64 {
        self.motor.time_to_t_max([self.t1, self.t2], tau)
    }
}

/// The thermal states of every joint with motor data, advanced once per period from the
/// joint torques. Everything is allocated in [`ThermalModel::new`]; [`ThermalModel::step`]
/// allocates nothing.
#[derive(Clone, Debug)]
pub struct ThermalModel {
    dt: f64,
    /// `(joint, state)` of the joints with motor data, in joint order.
    states: Vec<(usize, ThermalState)>,
    /// Core temperature per joint (°C); NaN without motor data.
    t1: Vec<f64>,
    /// Housing temperature per joint (°C); NaN without motor data.
    t2: Vec<f64>,
    /// `Tmax − T1` per joint (K); `+∞` without motor data.
    margin: Vec<f64>,
}

impl ThermalModel {
    /// All motors of `program` at ambient temperature, updated every `dt` (s).
    pub fn new(program: &ThermalProgram, dt: f64) -> Result<Self, ThermalError> {
        positive("dt", dt)?;
        let nj = program.motors.len();
        let mut states = Vec::new();
        for (k, m) in program.motors.iter().enumerate() {
            if let Some(m) = m {
                states.push((k, ThermalState::new(m.motor, dt)?));
            }
        }
        let mut model = Self {
            dt,
            states,
            t1: vec![f64::NAN; nj],
            t2: vec![f64::NAN; nj],
            margin: vec![f64::INFINITY; nj],
        };
        model.publish();
        Ok(model)
    }

    fn publish(&mut self) {
        for (k, s) in &self.states {
            self.t1[*k] = s.t1;
            self.t2[*k] = s.t2;
            self.margin[*k] = s.margin();
        }
    }

    /// The update period (s).
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Number of joints (the length of the torque vector).
    pub fn joints(&self) -> usize {
        self.t1.len()
    }

    /// Advances every motor by one period with the joint torques `tau` (N m, one per joint)
    /// held; allocation-free.
    pub fn step(&mut self, tau: &[f64]) -> Result<(), ThermalError> {
        if tau.len() != self.t1.len() {
            return Err(ThermalError::Length {
                expected: self.t1.len(),
                got: tau.len(),
            });
        }
        let dt = self.dt;
        for (k, s) in &mut self.states {
            s.step(tau[*k], dt);
        }
        self.publish();
        Ok(())
    }

    /// Core temperature `T1` per joint (°C); NaN for a joint without motor data.
    pub fn core_temperatures(&self) -> &[f64] {
        &self.t1
    }

    /// Housing temperature `T2` per joint (°C); NaN for a joint without motor data.
    pub fn housing_temperatures(&self) -> &[f64] {
        &self.t2
    }

    /// Margin `Tmax − T1` per joint (K); `+∞` for a joint without motor data.
    pub fn margins(&self) -> &[f64] {
        &self.margin
    }

    /// The smallest margin over the joints with motor data (K); `+∞` without any.
    pub fn min_margin(&self) -> f64 {
        self.margin.iter().copied().fold(f64::INFINITY, f64::min)
    }

    /// The state of joint `joint`, if it has motor data.
    pub fn state(&self, joint: usize) -> Option<&ThermalState> {
        self.states
            .iter()
            .find(|(k, _)| *k == joint)
            .map(|(_, s)| s)
    }

    /// Sets joint `joint`'s core and housing temperatures (°C), e.g. from a measurement; a
    /// joint without motor data is left alone.
    pub fn set_temperatures(&mut self, joint: usize, t1: f64, t2: f64) -> Result<(), ThermalError> {
        if joint >= self.t1.len() {
            return Err(ThermalError::Joint { joint });
        }
        if let Some((_, s)) = self.states.iter_mut().find(|(k, _)| *k == joint) {
            s.t1 = t1;
            s.t2 = t2;
        }
        self.publish();
        Ok(())
    }

    /// Joints with motor data, in joint order.
    pub fn motor_joints(&self) -> impl Iterator<Item = usize> + '_ {
        self.states.iter().map(|(k, _)| *k)
    }
}
