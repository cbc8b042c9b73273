//! `[sensors]`: what a robot measures instead of the simulator's exact state, and when its
//! command lands.
//!
//! ```toml
//! [sensors]
//! seed = 7                 # noise and biases are drawn from it: a run is reproducible
//! delay = 2                # ticks between the measurement and the command it produces acting
//! encoder_bits = 14        # joint encoders: 2^14 counts per turn (0: exact)
//! velocity_filter = 0.002  # joint rates by differences of the counts, low-passed over 2 ms
//! gyro_noise = 0.005       # σ, rad/s, per axis and sample
//! gyro_bias = 0.002        # a constant bias per axis, drawn in ±gyro_bias (rad/s)
//! accel_noise = 0.05       # σ, m/s²
//! accel_bias = 0.02        # m/s², as the gyro's
//! force_noise = 2.0        # σ of each foot's measured normal force (N)
//! estimator = true         # the controller takes the estimate (default); false: the true state
//! ```
//!
//! Every tick the plant's true state gives the measurements: joint angles quantised to the
//! encoder resolution, joint rates from their differences (optionally low-passed), an IMU on the
//! base — gyro `ω + b_g + n_g` and accelerometer `Rᵀ(a − g) + b_a + n_a` in the base frame, `a`
//! the base's world acceleration over the last tick, `g = (0, 0, −9.81)` — and each foot's normal
//! force. With `estimator = true` they feed the state estimator of `wbc-estimator` and the
//! controller runs on its estimate; the estimate and the true state are both recorded.
//!
//! `delay`: the command computed at tick `k` acts from tick `k + delay` on (a first-in
//! first-out queue of commands; until it fills, the first command acts). At the program's rate
//! (1 kHz TALOS, 500 Hz G1) one tick is 1 or 2 ms; the MuJoCo plant steps at its own, faster
//! timestep in between.

use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rand_distr::{Distribution, Normal};
use serde::Deserialize;

use wbc_estimator::{Estimator, EstimatorConfig, Measurement};
use wbc_runtime::program::Program;

use crate::plant::Plant;
use crate::run::RunError;
use crate::scenario::ScenarioError;

/// Gravity along world z (m/s²).
const GRAVITY: f64 = 9.81;

/// `[sensors]` of a scenario (module docs).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct SensorSpec {
    /// Seed of the noise and biases.
    pub seed: u64,
    /// Ticks between a measurement and the command it produces acting on the plant.
    pub delay: usize,
    /// Encoder counts per turn as a power of two (0: exact angles).
    pub encoder_bits: u32,
    /// Time constant of the low-pass on the joint rates (s); 0: plain differences.
    pub velocity_filter: f64,
    /// Gyro white noise σ per axis and sample (rad/s).
    pub gyro_noise: f64,
    /// Half-range of the gyro's constant bias per axis (rad/s).
    pub gyro_bias: f64,
    /// Accelerometer white noise σ (m/s²).
    pub accel_noise: f64,
    /// Half-range of the accelerometer's constant bias per axis (m/s²).
    pub accel_bias: f64,
    /// σ of each foot's measured normal force (N).
    pub force_noise: f64,
    /// The controller takes the estimator's state (true) or the simulator's (false).
    pub estimator: bool,
    /// `[sensors.filter]`: the estimator's tuning, each key optional (default
    /// `wbc_estimator::EstimatorConfig::default()`).
    pub filter: FilterSpec,
}

/// `[sensors.filter]`: the keys of `wbc_estimator::EstimatorConfig`, each optional.
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct FilterSpec {
    /// Gyro white-noise density (rad/s/√Hz).
    pub gyro_noise: Option<f64>,
    /// Accelerometer white-noise density (m/s²/√Hz).
    pub accel_noise: Option<f64>,
    /// Gyro bias random walk (rad/s²/√Hz).
    pub gyro_bias_walk: Option<f64>,
    /// Accelerometer bias random walk (m/s³/√Hz).
    pub accel_bias_walk: Option<f64>,
    /// Random walk of a foot in contact (m/s/√Hz).
    pub foot_contact_walk: Option<f64>,
    /// Random walk of a foot not in contact (m/s/√Hz).
    pub foot_swing_walk: Option<f64>,
    /// σ of a kinematic foot position (m).
    pub kinematics_noise: Option<f64>,
    /// Normal force that makes a foot a contact (N); default a third of the robot's weight.
    pub contact_on: Option<f64>,
    /// Normal force below which it is not (N); default a tenth of the robot's weight.
    pub contact_off: Option<f64>,
}

impl FilterSpec {
    /// The estimator's configuration for a robot of `weight` N: the defaults with these keys
    /// replaced, the contact thresholds by default a third and a tenth of the weight. A foot
    /// taken as a contact as soon as it touches is still moving and rolling: measured on the
    /// non-twin TALOS walk, the estimator's 50 N default let the base velocity estimate jump by
    /// 1.5 cm/s at each touch-down and the walk fell at 6.9 s; at 300 N it walks.
    pub fn config(&self, weight: f64) -> EstimatorConfig {
        let d = EstimatorConfig::default();
        EstimatorConfig {
            gyro_noise: self.gyro_noise.unwrap_or(d.gyro_noise),
            accel_noise: self.accel_noise.unwrap_or(d.accel_noise),
            gyro_bias_walk: self.gyro_bias_walk.unwrap_or(d.gyro_bias_walk),
            accel_bias_walk: self.accel_bias_walk.unwrap_or(d.accel_bias_walk),
            foot_contact_walk: self.foot_contact_walk.unwrap_or(d.foot_contact_walk),
            foot_swing_walk: self.foot_swing_walk.unwrap_or(d.foot_swing_walk),
            kinematics_noise: self.kinematics_noise.unwrap_or(d.kinematics_noise),
            contact_on: self.contact_on.unwrap_or(weight / 3.0),
            contact_off: self.contact_off.unwrap_or(weight / 10.0),
        }
    }
}

impl Default for SensorSpec {
    fn default() -> Self {
        SensorSpec {
            seed: 0,
            delay: 0,
            encoder_bits: 0,
            velocity_filter: 0.0,
            gyro_noise: 0.0,
            gyro_bias: 0.0,
            accel_noise: 0.0,
            accel_bias: 0.0,
            force_noise: 0.0,
            estimator: true,
            filter: FilterSpec::default(),
        }
    }
}

impl SensorSpec {
    /// Values a run can use: finite and non-negative, at most 32 encoder bits, a delay below
    /// 1000 ticks.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        for (key, x) in [
            ("velocity_filter", self.velocity_filter),
            ("gyro_noise", self.gyro_noise),
            ("gyro_bias", self.gyro_bias),
            ("accel_noise", self.accel_noise),
            ("accel_bias", self.accel_bias),
            ("force_noise", self.force_noise),
        ] {
            if !(x.is_finite() && x >= 0.0) {
                return Err(ScenarioError::Invalid(format!(
                    "[sensors] {key} = {x}: must be finite and ≥ 0"
                )));
            }
        }
        if self.encoder_bits > 32 {
            return Err(ScenarioError::Invalid(format!(
                "[sensors] encoder_bits = {}: at most 32 (0 for exact angles)",
                self.encoder_bits
            )));
        }
        if self.delay >= 1000 {
            return Err(ScenarioError::Invalid(format!(
                "[sensors] delay = {} ticks: below 1000",
                self.delay
            )));
        }
        Ok(())
    }
}

/// One tick's measurements (our joint order; IMU in the base frame).
#[derive(Clone, Debug)]
pub struct Measured {
    /// Joint angles as the encoders count them (rad).
    pub joint_q: Vec<f64>,
    /// Joint rates from the counts (rad/s).
    pub joint_v: Vec<f64>,
    /// Gyro (rad/s).
    pub gyro: [f64; 3],
    /// Accelerometer, specific force (m/s²).
    pub accel: [f64; 3],
    /// Normal force per foot (program contact order, N).
    pub foot_force: Vec<f64>,
}

/// The sensors of a run: their noise source, biases and memory (the last counts, the last base
/// velocity).
pub struct SensorModel {
    spec: SensorSpec,
    rng: StdRng,
    dt: f64,
    gyro_bias: [f64; 3],
    accel_bias: [f64; 3],
    /// The last tick's counts (valid once `primed`).
    last_counts: Vec<f64>,
    primed: bool,
    last_base_velocity: Option<Vector3<f64>>,
    /// The measurements of the current tick.
    pub measured: Measured,
}

impl SensorModel {
    /// Sensors for `nj` joints and `nfeet` feet at the controller period `dt`.
    pub fn new(spec: &SensorSpec, nj: usize, nfeet: usize, dt: f64) -> Self {
        let mut rng = StdRng::seed_from_u64(spec.seed);
        let mut bias = |half: f64| -> [f64; 3] {
            if half > 0.0 {
                std::array::from_fn(|_| rng.random_range(-half..=half))
            } else {
                [0.0; 3]
            }
        };
        let gyro_bias = bias(spec.gyro_bias);
        let accel_bias = bias(spec.accel_bias);
        SensorModel {
            spec: spec.clone(),
            rng,
            dt,
            gyro_bias,
            accel_bias,
            last_counts: vec![0.0; nj],
            primed: false,
            last_base_velocity: None,
            measured: Measured {
                joint_q: vec![0.0; nj],
                joint_v: vec![0.0; nj],
                gyro: [0.0; 3],
                accel: [0.0; 3],
                foot_force: vec![0.0; nfeet],
            },
        }
    }

    /// The drawn constant biases: gyro (rad/s) and accelerometer (m/s²).
    pub fn biases(&self) -> ([f64; 3], [f64; 3]) {
        (self.gyro_bias, self.accel_bias)
    }

    fn noise(&mut self, sigma: f64) -> f64 {
        if sigma > 0.0 {
            // σ > 0 and finite (validated): the distribution exists.
            Normal::new(0.0, sigma).map_or(0.0, |n| n.sample(&mut self.rng))
        } else {
            0.0
        }
    }

    /// Measures the true state `(q, v)` (floating base first, our convention: base velocity in
    /// the base frame) and the feet's true normal forces into [`SensorModel::measured`].
    pub fn measure(&mut self, q: &[f64], v: &[f64], foot_force: &[f64]) {
        let nj = self.measured.joint_q.len();
        let (bq, bv) = (q.len() - nj, v.len() - nj);
        // Encoders: counts, then rates by differences (the first tick takes the true rate).
        let resolution = if self.spec.encoder_bits > 0 {
            std::f64::consts::TAU / 2f64.powi(self.spec.encoder_bits as i32)
        } else {
            0.0
        };
        let alpha = self.dt / (self.spec.velocity_filter + self.dt);
        for k in 0..nj {
            let angle = q[bq + k];
            let count = if resolution > 0.0 {
                (angle / resolution).round() * resolution
            } else {
                angle
            };
            let filtered = &mut self.measured.joint_v[k];
            *filtered = if self.primed {
                let rate = (count - self.last_counts[k]) / self.dt;
                *filtered + alpha * (rate - *filtered)
            } else {
                v[bv + k]
            };
            self.measured.joint_q[k] = count;
            self.last_counts[k] = count;
        }
        self.primed = true;
        // IMU on the base: R from the quaternion (x, y, z, w at q[3..7]).
        let rot = UnitQuaternion::from_quaternion(Quaternion::new(q[6], q[3], q[4], q[5]));
        let omega = Vector3::new(v[3], v[4], v[5]);
        let world_velocity = rot * Vector3::new(v[0], v[1], v[2]);
        let accel_world = match self.last_base_velocity {
            Some(last) => (world_velocity - last) / self.dt,
            None => Vector3::zeros(),
        };
        self.last_base_velocity = Some(world_velocity);
        let specific = rot.inverse() * (accel_world + Vector3::new(0.0, 0.0, GRAVITY));
        for i in 0..3 {
            let (gn, an) = (self.spec.gyro_noise, self.spec.accel_noise);
            self.measured.gyro[i] = omega[i] + self.gyro_bias[i] + self.noise(gn);
            self.measured.accel[i] = specific[i] + self.accel_bias[i] + self.noise(an);
        }
        for (f, &force) in foot_force.iter().enumerate() {
            let fn_ = self.spec.force_noise;
            self.measured.foot_force[f] = (force + self.noise(fn_)).max(0.0);
        }
    }
}

/// The sensors of a run and, with `estimator = true`, the estimator the controller reads.
pub struct Sensing<'p> {
    program: &'p Program,
    sensors: SensorModel,
    estimator: Option<Estimator>,
    foot_force: Vec<f64>,
}

impl<'p> Sensing<'p> {
    /// The sensors of `spec` for `program`, the estimator (if asked for) started at the true
    /// initial state `q0` at rest.
    pub fn new(spec: &SensorSpec, program: &'p Program, q0: &[f64]) -> Result<Self, RunError> {
        let model = &program.model;
        let feet: Vec<usize> = program.contacts.iter().map(|c| c.frame).collect();
        let estimator = if spec.estimator {
            let mut e = Estimator::new(
                model,
                &feet,
                None,
                spec.filter.config(model.mass() * GRAVITY),
            )
            .map_err(|e| RunError::Program(format!("estimator: {e}")))?;
            e.reset(q0, &vec![0.0; model.nv()])
                .map_err(|e| RunError::Program(format!("estimator: {e}")))?;
            Some(e)
        } else {
            None
        };
        Ok(Sensing {
            program,
            sensors: SensorModel::new(spec, model.nj(), feet.len(), program.dt),
            estimator,
            foot_force: vec![0.0; feet.len()],
        })
    }

    /// Measures the plant at the true state `(q_true, v_true)`, its feet's normal forces
    /// `foot_force` (the recorder's measurement after the last step; `None` before the first:
    /// the plant is sensed here), and writes the state the controller runs on into `(q, v)`: the estimate, or the true state without an estimator.
    /// Returns the errors of `(q, v)` against the true state (base orientation rad, base
    /// velocity m/s, base position m; NaN without an estimator). A failed estimator update
    /// leaves its last estimate in `(q, v)`.
    pub fn state(
        &mut self,
        plant: &Plant,
        foot_force: Option<&[f64]>,
        q_true: &[f64],
        v_true: &[f64],
        q: &mut [f64],
        v: &mut [f64],
    ) -> [f64; 3] {
        match foot_force {
            Some(forces) => self.foot_force.copy_from_slice(forces),
            None => {
                for (f, foot) in plant.sense().feet.iter().enumerate() {
                    self.foot_force[f] = foot.normal;
                }
            }
        }
        for x in &mut self.foot_force {
            *x = x.max(0.0);
        }
        self.sensors.measure(q_true, v_true, &self.foot_force);
        let Some(est) = &mut self.estimator else {
            q.copy_from_slice(q_true);
            v.copy_from_slice(v_true);
            return [f64::NAN; 3];
        };
        let m = &self.sensors.measured;
        let measurement = Measurement {
            joint_q: &m.joint_q,
            joint_v: &m.joint_v,
            gyro: m.gyro,
            accel: m.accel,
            foot_force: &m.foot_force,
        };
        // On an error the estimator keeps, and writes, its last estimate.
        let _ = est.update(&measurement, self.program.dt, q, v);
        base_errors(q_true, v_true, q, v)
    }
}

/// Base orientation error (rad, the angle of `R Rᵀ_true`), world velocity error (m/s) and
/// position error (m) of `(q, v)` against `(q_true, v_true)`.
pub fn base_errors(q_true: &[f64], v_true: &[f64], q: &[f64], v: &[f64]) -> [f64; 3] {
    let rot = |q: &[f64]| UnitQuaternion::from_quaternion(Quaternion::new(q[6], q[3], q[4], q[5]));
    let (r_true, r) = (rot(q_true), rot(q));
    let angle = (r * r_true.inverse()).angle();
    let vel = |r: &UnitQuaternion<f64>, v: &[f64]| *r * Vector3::new(v[0], v[1], v[2]);
    let dv = (vel(&r, v) - vel(&r_true, v_true)).norm();
    let dp = Vector3::new(q[0] - q_true[0], q[1] - q_true[1], q[2] - q_true[2]).norm();
    [angle, dv, dp]
}

/// The commands between their computation and their action: `delay` ticks of torques, servo
/// targets and servo gain scales.
pub struct CommandQueue {
    /// `delay + 1` slots, command `n` in slot `n % slots` (sized by the first pushes).
    slots: Vec<[Vec<f64>; 4]>,
    capacity: usize,
    /// Commands entered so far.
    entered: usize,
}

impl CommandQueue {
    /// A queue of `delay` ticks (0: every command acts at once).
    pub fn new(delay: usize) -> Self {
        CommandQueue {
            slots: Vec::with_capacity(delay + 1),
            capacity: delay + 1,
            entered: 0,
        }
    }

    /// Enters the tick's command (`tau`, `q_d`, `v_d`, the servo gain scales `gains`) and
    /// returns the one that acts now: the command of `delay` ticks ago, or the first one while
    /// fewer have been entered.
    pub fn push(&mut self, tau: &[f64], q_d: &[f64], v_d: &[f64], gains: &[f64]) -> &[Vec<f64>; 4] {
        let slot = self.entered % self.capacity;
        if slot == self.slots.len() {
            self.slots
                .push([tau.to_vec(), q_d.to_vec(), v_d.to_vec(), gains.to_vec()]);
        } else {
            for (dst, src) in self.slots[slot].iter_mut().zip([tau, q_d, v_d, gains]) {
                dst.copy_from_slice(src);
            }
        }
        self.entered += 1;
        // Command `entered − capacity` (the first while fewer have come): not yet overwritten.
        let acting = self.entered.saturating_sub(self.capacity);
        &self.slots[acting % self.capacity]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn standing(nj: usize) -> (Vec<f64>, Vec<f64>) {
        let mut q = vec![0.0; 7 + nj];
        q[6] = 1.0;
        (q, vec![0.0; 6 + nj])
    }

    #[test]
    fn a_resting_imu_reads_gravity_up_and_quantised_encoders_count() {
        let spec = SensorSpec {
            encoder_bits: 14,
            ..SensorSpec::default()
        };
        let mut s = SensorModel::new(&spec, 2, 2, 0.001);
        let (mut q, v) = standing(2);
        q[7] = 0.1;
        q[8] = -0.3;
        s.measure(&q, &v, &[400.0, 410.0]);
        s.measure(&q, &v, &[400.0, 410.0]);
        let m = &s.measured;
        assert!((m.accel[2] - GRAVITY).abs() < 1e-12 && m.accel[0].abs() < 1e-12);
        let res = std::f64::consts::TAU / 16384.0;
        for (k, x) in [0.1, -0.3].iter().enumerate() {
            assert!((m.joint_q[k] - x).abs() <= res / 2.0 + 1e-15);
            assert!((m.joint_q[k] / res - (m.joint_q[k] / res).round()).abs() < 1e-9);
            assert_eq!(m.joint_v[k], 0.0);
        }
        assert_eq!(m.foot_force, vec![400.0, 410.0]);
    }

    #[test]
    fn a_tilted_base_sees_gravity_in_its_own_axes_and_biases_are_seeded() {
        let spec = SensorSpec {
            gyro_bias: 0.01,
            accel_bias: 0.1,
            seed: 3,
            ..SensorSpec::default()
        };
        let mut a = SensorModel::new(&spec, 0, 0, 0.001);
        let b = SensorModel::new(&spec, 0, 0, 0.001);
        assert_eq!(a.biases(), b.biases());
        assert!(a.biases().0.iter().all(|x| x.abs() <= 0.01));
        assert!(a.biases().0.iter().any(|x| *x != 0.0));
        // Rolled 90° about x, the base's y axis points up: gravity's reaction reads along +y.
        let (mut q, v) = standing(0);
        let h = std::f64::consts::FRAC_1_SQRT_2;
        q[3] = h;
        q[6] = h;
        a.measure(&q, &v, &[]);
        let (_, ba) = a.biases();
        let up = UnitQuaternion::from_quaternion(Quaternion::new(h, h, 0.0, 0.0)).inverse()
            * Vector3::new(0.0, 0.0, GRAVITY);
        for i in 0..3 {
            assert!((a.measured.accel[i] - ba[i] - up[i]).abs() < 1e-9);
        }
        assert!((up[1] - GRAVITY).abs() < 1e-9, "{up:?}");
    }

    #[test]
    fn joint_rates_are_differences_of_the_counts() {
        let spec = SensorSpec::default();
        let dt = 0.002;
        let mut s = SensorModel::new(&spec, 1, 0, dt);
        let (mut q, mut v) = standing(1);
        v[6] = 0.5;
        s.measure(&q, &v, &[]);
        q[7] = 0.5 * dt;
        s.measure(&q, &v, &[]);
        assert!((s.measured.joint_v[0] - 0.5).abs() < 1e-9);
    }

    #[test]
    fn the_queue_delays_by_its_ticks_and_starts_with_the_first_command() {
        let mut c = CommandQueue::new(2);
        let out: Vec<f64> = (0..5)
            .map(|k| c.push(&[k as f64], &[0.0], &[0.0], &[1.0])[0][0])
            .collect();
        assert_eq!(out, vec![0.0, 0.0, 0.0, 1.0, 2.0]);
        let mut now = CommandQueue::new(0);
        assert_eq!(now.push(&[7.0], &[], &[], &[])[0], vec![7.0]);
    }

    #[test]
    fn bad_values_are_refused_with_the_key() {
        for (spec, key) in [
            (
                SensorSpec {
                    gyro_noise: -1.0,
                    ..SensorSpec::default()
                },
                "gyro_noise",
            ),
            (
                SensorSpec {
                    encoder_bits: 40,
                    ..SensorSpec::default()
                },
                "encoder_bits",
            ),
            (
                SensorSpec {
                    delay: 5000,
                    ..SensorSpec::default()
                },
                "delay",
            ),
        ] {
            let e = spec.validate().unwrap_err().to_string();
            assert!(e.contains(key), "{e}");
        }
    }
}
