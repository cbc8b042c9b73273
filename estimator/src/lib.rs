//! Base state estimation for a floating-base humanoid: a kinematic–inertial extended Kalman
//! filter in the spirit of Bloesch et al., *State estimation for legged robots: consistent fusion
//! of leg kinematics and IMU* (RSS 2012). The equations are docs/method.md §8, "Base state
//! estimation", cited here as (E.n).
//!
//! The filter fuses an IMU on the base body (gyro and accelerometer) with the positions of the
//! feet relative to the base that the joint encoders give through the model's forward
//! kinematics. Its state is the base position, velocity and orientation, one world point per
//! foot and the two IMU biases; a foot in contact is a point that (almost) does not move, which
//! is what makes the base velocity, roll and pitch observable. [`Estimator::update`] writes a
//! full `q` (nq) and `v` (nv) in the runtime's conventions (`wbc_runtime::configuration`): the
//! base pose and body-frame twist from the filter, the joints copied from the encoders.
//!
//! Everything [`Estimator::update`] touches is allocated by [`Estimator::new`]; an update does
//! not allocate, and never panics or writes a non-finite number on bad input.
//!
//! # Units of [`EstimatorConfig`]
//!
//! The process noises are continuous-time densities: `gyro_noise` rad/s/√Hz, `accel_noise`
//! m/s²/√Hz, `gyro_bias_walk` rad/s²/√Hz, `accel_bias_walk` m/s³/√Hz, `foot_contact_walk` and
//! `foot_swing_walk` m/s/√Hz. A white noise of standard deviation σ per sample at period `dt`
//! has density σ·√dt (σ 0.005 rad/s at 1 kHz is 1.6·10⁻⁴ rad/s/√Hz). `kinematics_noise` is the
//! standard deviation (m) of each coordinate of a measured foot position, per update.
//! `contact_on` and `contact_off` are normal forces (N).

// Index loops mirror the equations (rows, columns of the same matrices).
#![allow(clippy::needless_range_loop)]
#![warn(missing_docs)]

use nalgebra::{DMatrix, DVector, Quaternion, UnitQuaternion};
use wbc_runtime::dynamics::{self, Data};
use wbc_runtime::model::{Model, Root};
use wbc_runtime::spatial::{skew, M3, V3};

/// Tuning of the filter (units in the [crate documentation](crate#units-of-estimatorconfig)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EstimatorConfig {
    /// Gyro white-noise density (rad/s/√Hz).
    pub gyro_noise: f64,
    /// Accelerometer white-noise density (m/s²/√Hz).
    pub accel_noise: f64,
    /// Gyro bias random walk (rad/s²/√Hz).
    pub gyro_bias_walk: f64,
    /// Accelerometer bias random walk (m/s³/√Hz).
    pub accel_bias_walk: f64,
    /// Random walk of a foot in contact (m/s/√Hz): slip, rolling of the sole.
    pub foot_contact_walk: f64,
    /// Random walk of a foot not in contact (m/s/√Hz): large, so that the foot follows the
    /// kinematics and tells the base nothing while it swings.
    pub foot_swing_walk: f64,
    /// Standard deviation of each coordinate of a foot position measured by the kinematics (m).
    pub kinematics_noise: f64,
    /// Normal force above which a foot not in contact becomes in contact (N).
    pub contact_on: f64,
    /// Normal force below which a foot in contact leaves contact (N); `< contact_on`.
    pub contact_off: f64,
}

impl Default for EstimatorConfig {
    /// Values for a humanoid with a MEMS IMU at 1 kHz: noise densities a few times those of a
    /// tactical-grade MEMS IMU's data sheet (structural vibration of a walking robot adds to
    /// them), 5 mm of kinematic error (link flexibility and sole rolling dominate the encoders),
    /// contact thresholds well above sensor noise and well below the weight of a 30–100 kg robot
    /// on one foot.
    fn default() -> Self {
        EstimatorConfig {
            gyro_noise: 1e-3,
            accel_noise: 1e-2,
            gyro_bias_walk: 1e-4,
            accel_bias_walk: 1e-3,
            foot_contact_walk: 2e-3,
            foot_swing_walk: 1.0,
            kinematics_noise: 5e-3,
            contact_on: 50.0,
            contact_off: 20.0,
        }
    }
}

/// One sample of the sensors.
#[derive(Clone, Copy, Debug)]
pub struct Measurement<'a> {
    /// Joint positions from the encoders (rad), `nj`, in the model's joint order.
    pub joint_q: &'a [f64],
    /// Joint rates (rad/s), `nj`; copied to the output `v`.
    pub joint_v: &'a [f64],
    /// Gyro: angular velocity of the IMU in its own axes (rad/s).
    pub gyro: [f64; 3],
    /// Accelerometer: specific force `Rᵀ(a − g)` in the IMU axes (m/s²); +9.81 along the
    /// world-up axis at rest.
    pub accel: [f64; 3],
    /// Measured normal force of each foot (N), in the order of `feet` given to
    /// [`Estimator::new`].
    pub foot_force: &'a [f64],
}

/// Why the estimator refused a call. A refused [`Estimator::update`] leaves the estimate as it
/// was and, when `q` and `v` have the right lengths, writes the last estimate into them.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum EstimatorError {
    /// A slice has the wrong length.
    #[error("{what}: expected length {expected}, got {got}")]
    WrongLength {
        /// Which argument.
        what: &'static str,
        /// Required length.
        expected: usize,
        /// Given length.
        got: usize,
    },
    /// A measurement or state holds a NaN or an infinity.
    #[error("non-finite {what}")]
    NonFinite {
        /// Which argument.
        what: &'static str,
    },
    /// A frame index is not a frame of the model.
    #[error("unknown frame {frame} (the model has {count} frames)")]
    UnknownFrame {
        /// The index given.
        frame: usize,
        /// Number of frames of the model.
        count: usize,
    },
    /// The IMU frame is not attached to the base body.
    #[error("IMU frame {0} is not on the base body")]
    ImuNotOnBase(usize),
    /// `dt` is zero, negative or not finite.
    #[error("dt must be positive and finite, got {0}")]
    NonPositiveDt(f64),
    /// The model has a fixed base.
    #[error("the model has a fixed base: nothing to estimate")]
    FixedBase,
    /// A configuration value is out of range.
    #[error("invalid configuration: {0}")]
    InvalidConfig(&'static str),
    /// The base quaternion of `q` has (near) zero norm.
    #[error("the base quaternion of q has zero norm")]
    InvalidQuaternion,
    /// [`Estimator::update`] before [`Estimator::reset`].
    #[error("update before reset: the estimator has no state yet")]
    NotReset,
    /// The innovation covariance is not positive definite, or the update produced a non-finite
    /// state; the update was undone.
    #[error("numerical failure of the filter update; the update was undone")]
    Numerical,
}

// Error-state layout (E.2): δr, δu, δθ, δb_g, δb_a, then δp_i per foot.
const R_: usize = 0;
const U_: usize = 3;
const TH: usize = 6;
const BG: usize = 9;
const BA: usize = 12;
const P0: usize = 15;

// Covariance at reset (standard deviations): the state is "known", not exact.
const INIT_POS: f64 = 1e-3; // m
const INIT_VEL: f64 = 1e-2; // m/s
const INIT_ROLL_PITCH: f64 = 1e-2; // rad (≈ 0.6°)
const INIT_YAW: f64 = 1e-3; // rad
const INIT_GYRO_BIAS: f64 = 5e-3; // rad/s
const INIT_ACCEL_BIAS: f64 = 5e-2; // m/s²
const INIT_FOOT: f64 = 1e-3; // m

/// The nominal state (E.1) and everything a failed update restores.
#[derive(Clone, Debug)]
struct State {
    /// Position of the IMU point (the base origin without an IMU frame) in the world.
    r: V3,
    /// Velocity of the IMU point in the world.
    u: V3,
    /// Base orientation, base → world.
    rot: UnitQuaternion<f64>,
    /// Gyro and accelerometer biases (base axes).
    bg: V3,
    ba: V3,
    /// Foot points in the world.
    feet: Vec<V3>,
    /// Contact state of each foot.
    contacts: Vec<bool>,
}

impl State {
    /// `self = other` without allocating (the derived `clone_from` reallocates the vectors).
    fn assign(&mut self, other: &State) {
        self.r = other.r;
        self.u = other.u;
        self.rot = other.rot;
        self.bg = other.bg;
        self.ba = other.ba;
        self.feet.copy_from_slice(&other.feet);
        self.contacts.copy_from_slice(&other.contacts);
    }
}

/// The filter, with all of its storage.
#[derive(Clone, Debug)]
pub struct Estimator {
    model: Model,
    data: Data,
    feet: Vec<usize>,
    /// IMU → base rotation and IMU origin in the base frame.
    imu_rot: M3,
    imu_pos: V3,
    gravity: V3,
    config: EstimatorConfig,
    initialised: bool,
    x: State,
    x_saved: State,
    /// Error-state covariance `N × N`, `N = 15 + 3 n_feet`.
    p: DMatrix<f64>,
    p_saved: DMatrix<f64>,
    /// Scratch of the prediction and of the Joseph update.
    phi: DMatrix<f64>,
    phi_t: DMatrix<f64>,
    tmp: DMatrix<f64>,
    tmp_t: DMatrix<f64>,
    /// Measurement Jacobian `m × N` (`m = 3 n_feet`) and its transpose.
    h: DMatrix<f64>,
    h_t: DMatrix<f64>,
    /// `P Hᵀ`, gain `K`, its transpose, innovation covariance / its Cholesky factor.
    pht: DMatrix<f64>,
    k: DMatrix<f64>,
    k_t: DMatrix<f64>,
    s: DMatrix<f64>,
    /// Innovation, solve scratch, error-state correction.
    y: DVector<f64>,
    w: DVector<f64>,
    dx: DVector<f64>,
    /// Configuration of the kinematics (base at identity) and the measured foot points.
    q_kin: Vec<f64>,
    kin: Vec<V3>,
    /// The last estimate, written to the outputs.
    q_out: Vec<f64>,
    v_out: Vec<f64>,
    v_saved: Vec<f64>,
    q_saved: Vec<f64>,
}

/// `Γ₁(φ) = ∫₀¹ Exp(sφ) ds` and `Γ₂(φ) = ∫₀¹ (1 − s) Exp(sφ) ds` (E.4), with series near 0.
fn gammas(phi: &V3) -> (M3, M3) {
    let t2 = phi.norm_squared();
    let k = skew(phi);
    let k2 = k * k;
    let (a1, b1, a2, b2) = if t2 < 1e-6 {
        (
            0.5 - t2 / 24.0,
            1.0 / 6.0 - t2 / 120.0,
            1.0 / 6.0 - t2 / 120.0,
            1.0 / 24.0 - t2 / 720.0,
        )
    } else {
        let t = t2.sqrt();
        let (s, c) = t.sin_cos();
        (
            (1.0 - c) / t2,
            (t - s) / (t2 * t),
            (t - s) / (t2 * t),
            (0.5 * t2 + c - 1.0) / (t2 * t2),
        )
    };
    let i = M3::identity();
    (i + k * a1 + k2 * b1, i * 0.5 + k * a2 + k2 * b2)
}

fn set_block(m: &mut DMatrix<f64>, r0: usize, c0: usize, b: &M3) {
    for i in 0..3 {
        for j in 0..3 {
            m[(r0 + i, c0 + j)] = b[(i, j)];
        }
    }
}

fn v3(a: &[f64; 3]) -> V3 {
    V3::new(a[0], a[1], a[2])
}

fn check_len(what: &'static str, expected: usize, got: usize) -> Result<(), EstimatorError> {
    if expected == got {
        Ok(())
    } else {
        Err(EstimatorError::WrongLength {
            what,
            expected,
            got,
        })
    }
}

fn check_finite(what: &'static str, x: &[f64]) -> Result<(), EstimatorError> {
    if x.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(EstimatorError::NonFinite { what })
    }
}

/// `out ← α a b + β out` for column-major dynamic matrices. nalgebra's `gemm` on dynamic sizes
/// goes through `matrixmultiply`, which allocates packing buffers on every call; the matrices
/// here are at most a few tens wide, where these loops are as fast.
fn gemm(out: &mut DMatrix<f64>, alpha: f64, a: &DMatrix<f64>, b: &DMatrix<f64>, beta: f64) {
    let (n, m) = (a.nrows(), a.ncols());
    debug_assert_eq!(b.nrows(), m);
    debug_assert_eq!((out.nrows(), out.ncols()), (n, b.ncols()));
    let a = a.as_slice();
    let bs = b.as_slice();
    for (j, col) in out.as_mut_slice().chunks_exact_mut(n).enumerate() {
        if beta == 0.0 {
            col.fill(0.0);
        } else if beta != 1.0 {
            col.iter_mut().for_each(|x| *x *= beta);
        }
        for k in 0..m {
            let bkj = alpha * bs[j * m + k];
            if bkj != 0.0 {
                for (o, &x) in col.iter_mut().zip(&a[k * n..(k + 1) * n]) {
                    *o += bkj * x;
                }
            }
        }
    }
}

/// In-place Cholesky `S = L Lᵀ` of the lower triangle of a small SPD matrix; `false` if it is
/// not positive definite.
fn cholesky_in_place(s: &mut DMatrix<f64>) -> bool {
    let n = s.nrows();
    for j in 0..n {
        let mut d = s[(j, j)];
        for k in 0..j {
            d -= s[(j, k)] * s[(j, k)];
        }
        if d.is_nan() || d <= 0.0 || d.is_infinite() {
            return false;
        }
        let l = d.sqrt();
        s[(j, j)] = l;
        for i in j + 1..n {
            let mut v = s[(i, j)];
            for k in 0..j {
                v -= s[(i, k)] * s[(j, k)];
            }
            s[(i, j)] = v / l;
        }
    }
    true
}

/// `x ← (L Lᵀ)⁻¹ x` with the factor of [`cholesky_in_place`].
fn cholesky_solve(l: &DMatrix<f64>, x: &mut DVector<f64>) {
    let n = l.nrows();
    for i in 0..n {
        let mut v = x[i];
        for k in 0..i {
            v -= l[(i, k)] * x[k];
        }
        x[i] = v / l[(i, i)];
    }
    for i in (0..n).rev() {
        let mut v = x[i];
        for k in i + 1..n {
            v -= l[(k, i)] * x[k];
        }
        x[i] = v / l[(i, i)];
    }
}

impl Estimator {
    /// An estimator for `model` (floating base) with one foot point per frame of `feet` (the
    /// frame origins are the points), and the IMU at `imu_frame` (a frame on the base body;
    /// `None`: the IMU axes and origin are the base frame's). [`Estimator::reset`] must be called
    /// before the first [`Estimator::update`].
    pub fn new(
        model: &Model,
        feet: &[usize],
        imu_frame: Option<usize>,
        config: EstimatorConfig,
    ) -> Result<Estimator, EstimatorError> {
        if model.root != Root::FreeFlyer {
            return Err(EstimatorError::FixedBase);
        }
        let count = model.frames.len();
        for &f in feet.iter().chain(imu_frame.iter()) {
            if f >= count {
                return Err(EstimatorError::UnknownFrame { frame: f, count });
            }
        }
        if feet.is_empty() {
            return Err(EstimatorError::InvalidConfig("at least one foot is needed"));
        }
        let c = &config;
        let densities = [
            c.gyro_noise,
            c.accel_noise,
            c.gyro_bias_walk,
            c.accel_bias_walk,
            c.foot_contact_walk,
            c.foot_swing_walk,
        ];
        if densities.iter().any(|x| !(x.is_finite() && *x >= 0.0)) {
            return Err(EstimatorError::InvalidConfig(
                "noise densities must be finite and non-negative",
            ));
        }
        if !(c.kinematics_noise.is_finite() && c.kinematics_noise > 0.0) {
            return Err(EstimatorError::InvalidConfig(
                "kinematics_noise must be finite and positive",
            ));
        }
        if !(c.contact_on.is_finite() && c.contact_off.is_finite() && c.contact_off < c.contact_on)
        {
            return Err(EstimatorError::InvalidConfig(
                "contact thresholds must be finite with contact_off < contact_on",
            ));
        }
        if !model.gravity.iter().all(|g| g.is_finite()) {
            return Err(EstimatorError::InvalidConfig("non-finite model gravity"));
        }
        let (imu_rot, imu_pos) = match imu_frame {
            None => (M3::identity(), V3::zeros()),
            Some(f) => {
                let fr = &model.frames[f];
                if fr.body != 0 {
                    return Err(EstimatorError::ImuNotOnBase(f));
                }
                (fr.placement.rot, fr.placement.trans)
            }
        };
        let nf = feet.len();
        let n = P0 + 3 * nf;
        let m = 3 * nf;
        let state = State {
            r: V3::zeros(),
            u: V3::zeros(),
            rot: UnitQuaternion::identity(),
            bg: V3::zeros(),
            ba: V3::zeros(),
            feet: vec![V3::zeros(); nf],
            contacts: vec![true; nf],
        };
        let mut q_kin = model.neutral();
        q_kin[..7].copy_from_slice(&[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]);
        Ok(Estimator {
            model: model.clone(),
            data: Data::new(model),
            feet: feet.to_vec(),
            imu_rot,
            imu_pos,
            gravity: model.gravity,
            config,
            initialised: false,
            x: state.clone(),
            x_saved: state,
            p: DMatrix::zeros(n, n),
            p_saved: DMatrix::zeros(n, n),
            phi: DMatrix::identity(n, n),
            phi_t: DMatrix::identity(n, n),
            tmp: DMatrix::zeros(n, n),
            tmp_t: DMatrix::zeros(n, n),
            h: DMatrix::zeros(m, n),
            h_t: DMatrix::zeros(n, m),
            pht: DMatrix::zeros(n, m),
            k: DMatrix::zeros(n, m),
            k_t: DMatrix::zeros(m, n),
            s: DMatrix::zeros(m, m),
            y: DVector::zeros(m),
            w: DVector::zeros(m),
            dx: DVector::zeros(n),
            q_kin,
            kin: vec![V3::zeros(); nf],
            // Before the first reset a refused update writes the neutral configuration.
            q_out: model.neutral(),
            v_out: vec![0.0; model.nv()],
            q_saved: vec![0.0; model.nq()],
            v_saved: vec![0.0; model.nv()],
        })
    }

    /// Starts from a known state (`q` nq, `v` nv; e.g. the standing pose at rest): base pose and
    /// velocity from `q` and `v`, biases zero, every foot in contact at the point its kinematics
    /// gives, and a small covariance.
    pub fn reset(&mut self, q: &[f64], v: &[f64]) -> Result<(), EstimatorError> {
        check_len("q", self.model.nq(), q.len())?;
        check_len("v", self.model.nv(), v.len())?;
        check_finite("q", q)?;
        check_finite("v", v)?;
        let quat = Quaternion::new(q[6], q[3], q[4], q[5]);
        if quat.norm() < 1e-9 {
            return Err(EstimatorError::InvalidQuaternion);
        }
        let bq = self.model.base_nq();
        self.q_kin[bq..].copy_from_slice(&q[bq..]);
        self.kinematics();
        let x = &mut self.x;
        x.rot = UnitQuaternion::from_quaternion(quat);
        let rot = *x.rot.to_rotation_matrix().matrix();
        // The IMU point: `r = r_base + R p`, `u = R (v_base + ω × p)` (E.10).
        let p_imu = self.imu_pos;
        x.r = V3::new(q[0], q[1], q[2]) + rot * p_imu;
        x.u = rot * (V3::new(v[0], v[1], v[2]) + V3::new(v[3], v[4], v[5]).cross(&p_imu));
        x.bg = V3::zeros();
        x.ba = V3::zeros();
        for (p, s) in x.feet.iter_mut().zip(&self.kin) {
            *p = x.r + rot * s;
        }
        x.contacts.fill(true);
        let p = &mut self.p;
        p.fill(0.0);
        let mut diag = |i0: usize, s: [f64; 3]| {
            for k in 0..3 {
                p[(i0 + k, i0 + k)] = s[k] * s[k];
            }
        };
        diag(R_, [INIT_POS; 3]);
        diag(U_, [INIT_VEL; 3]);
        // Roll and pitch of the body-frame error are those of the world when the base is level;
        // the yaw is the absolute heading, given by `q`.
        diag(TH, [INIT_ROLL_PITCH, INIT_ROLL_PITCH, INIT_YAW]);
        diag(BG, [INIT_GYRO_BIAS; 3]);
        diag(BA, [INIT_ACCEL_BIAS; 3]);
        for i in 0..self.feet.len() {
            diag(P0 + 3 * i, [INIT_FOOT; 3]);
        }
        self.q_out.copy_from_slice(q);
        self.q_out[3..7].copy_from_slice(self.x.rot.coords.as_slice()); // normalised
        self.v_out.copy_from_slice(v);
        self.initialised = true;
        Ok(())
    }

    /// One step: predicts over `dt` (s) with the IMU sample, updates with the foot positions of
    /// the joint encoders, and writes the estimate into `q` (nq) and `v` (nv). The IMU sample is
    /// held over the interval that ends at the measurement (E.3).
    pub fn update(
        &mut self,
        m: &Measurement,
        dt: f64,
        q: &mut [f64],
        v: &mut [f64],
    ) -> Result<(), EstimatorError> {
        check_len("q", self.model.nq(), q.len())?;
        check_len("v", self.model.nv(), v.len())?;
        let r = self.checked_update(m, dt);
        q.copy_from_slice(&self.q_out);
        v.copy_from_slice(&self.v_out);
        r
    }

    fn checked_update(&mut self, m: &Measurement, dt: f64) -> Result<(), EstimatorError> {
        let nj = self.model.nj();
        check_len("joint_q", nj, m.joint_q.len())?;
        check_len("joint_v", nj, m.joint_v.len())?;
        check_len("foot_force", self.feet.len(), m.foot_force.len())?;
        if !self.initialised {
            return Err(EstimatorError::NotReset);
        }
        if !(dt.is_finite() && dt > 0.0) {
            return Err(EstimatorError::NonPositiveDt(dt));
        }
        check_finite("joint_q", m.joint_q)?;
        check_finite("joint_v", m.joint_v)?;
        check_finite("gyro", &m.gyro)?;
        check_finite("accel", &m.accel)?;
        check_finite("foot_force", m.foot_force)?;

        // Keep what a numerical failure restores.
        self.x_saved.assign(&self.x);
        self.p_saved.copy_from(&self.p);
        self.q_saved.copy_from_slice(&self.q_out);
        self.v_saved.copy_from_slice(&self.v_out);

        self.update_contacts(m.foot_force);
        let omega = self.predict(m, dt);
        let bq = self.model.base_nq();
        self.q_kin[bq..].copy_from_slice(m.joint_q);
        self.kinematics();
        let ok = self.correct();
        if ok && self.state_is_finite() {
            self.write_outputs(m, omega);
            Ok(())
        } else {
            self.x.assign(&self.x_saved);
            self.p.copy_from(&self.p_saved);
            self.q_out.copy_from_slice(&self.q_saved);
            self.v_out.copy_from_slice(&self.v_saved);
            Err(EstimatorError::Numerical)
        }
    }

    /// Contact states with hysteresis (E.9).
    fn update_contacts(&mut self, force: &[f64]) {
        let c = &self.config;
        for (on, &f) in self.x.contacts.iter_mut().zip(force) {
            if *on && f < c.contact_off {
                *on = false;
            } else if !*on && f > c.contact_on {
                *on = true;
            }
        }
    }

    /// Foot points relative to the IMU point, in the base axes, from the joints in `q_kin`
    /// (E.6).
    fn kinematics(&mut self) {
        dynamics::forward_placements(&self.model, &mut self.data, &self.q_kin);
        for (s, &f) in self.kin.iter_mut().zip(&self.feet) {
            *s = dynamics::frame_placement(&self.model, &self.data, f).trans - self.imu_pos;
        }
    }

    /// IMU reading in the base axes, bias-corrected: `(ω, f)` of (E.3).
    fn imu_in_base(&self, m: &Measurement) -> (V3, V3) {
        let omega = self.imu_rot * v3(&m.gyro) - self.x.bg;
        // The specific force of the IMU point, which is the point the filter tracks: no
        // lever-arm term.
        let f = self.imu_rot * v3(&m.accel) - self.x.ba;
        (omega, f)
    }

    /// Prediction (E.3)–(E.5); returns the bias-corrected angular velocity.
    fn predict(&mut self, m: &Measurement, dt: f64) -> V3 {
        let (omega, f) = self.imu_in_base(m);
        let phi_v = omega * dt;
        let (g1, g2) = gammas(&phi_v);
        let rot = *self.x.rot.to_rotation_matrix().matrix();
        let g = self.gravity;
        let x = &mut self.x;
        // (E.3)
        let r_new = x.r + x.u * dt + (rot * (g2 * f) + g * 0.5) * (dt * dt);
        x.u += (rot * (g1 * f) + g) * dt;
        x.r = r_new;
        x.rot *= UnitQuaternion::from_scaled_axis(phi_v);
        x.rot.renormalize();

        // (E.4): Φ, identity outside the blocks below (they are rewritten every step).
        let nf = self.feet.len();
        let phi = &mut self.phi;
        let dt2 = dt * dt;
        set_block(phi, R_, U_, &(M3::identity() * dt));
        set_block(phi, R_, TH, &(-rot * skew(&(g2 * f)) * dt2));
        set_block(phi, R_, BA, &(-rot * g2 * dt2));
        set_block(phi, U_, TH, &(-rot * skew(&(g1 * f)) * dt));
        set_block(phi, U_, BA, &(-rot * g1 * dt));
        let exp_neg = *UnitQuaternion::from_scaled_axis(-phi_v)
            .to_rotation_matrix()
            .matrix();
        set_block(phi, TH, TH, &exp_neg);
        set_block(phi, TH, BG, &(-g1.transpose() * dt));
        phi.transpose_to(&mut self.phi_t);

        // P ← Φ P Φᵀ + Q (E.5).
        self.sandwich();
        let c = &self.config;
        let qa = c.accel_noise * c.accel_noise;
        let mut add = |i0: usize, j0: usize, v: f64| {
            for k in 0..3 {
                self.p[(i0 + k, j0 + k)] += v;
            }
        };
        add(R_, R_, qa * dt * dt2 / 3.0);
        add(R_, U_, qa * dt2 / 2.0);
        add(U_, R_, qa * dt2 / 2.0);
        add(U_, U_, qa * dt);
        add(TH, TH, c.gyro_noise * c.gyro_noise * dt);
        add(BG, BG, c.gyro_bias_walk * c.gyro_bias_walk * dt);
        add(BA, BA, c.accel_bias_walk * c.accel_bias_walk * dt);
        for i in 0..nf {
            let w = if self.x.contacts[i] {
                c.foot_contact_walk
            } else {
                c.foot_swing_walk
            };
            add(P0 + 3 * i, P0 + 3 * i, w * w * dt);
        }
        omega
    }

    /// Kinematic update (E.6)–(E.8); `false` if the innovation covariance is not positive
    /// definite.
    fn correct(&mut self) -> bool {
        let rot = *self.x.rot.to_rotation_matrix().matrix();
        let rt = rot.transpose();
        for i in 0..self.feet.len() {
            let s_hat = rt * (self.x.feet[i] - self.x.r);
            let y = self.kin[i] - s_hat;
            for k in 0..3 {
                self.y[3 * i + k] = y[k];
            }
            // (E.7)
            set_block(&mut self.h, 3 * i, R_, &(-rt));
            set_block(&mut self.h, 3 * i, TH, &skew(&s_hat));
            set_block(&mut self.h, 3 * i, P0 + 3 * i, &rt);
        }
        self.h.transpose_to(&mut self.h_t);
        // S = H P Hᵀ + σ² I, K = P Hᵀ S⁻¹ (E.8).
        let sigma2 = self.config.kinematics_noise * self.config.kinematics_noise;
        gemm(&mut self.pht, 1.0, &self.p, &self.h_t, 0.0);
        gemm(&mut self.s, 1.0, &self.h, &self.pht, 0.0);
        for i in 0..self.s.nrows() {
            self.s[(i, i)] += sigma2;
        }
        if !cholesky_in_place(&mut self.s) {
            return false;
        }
        let n = self.p.nrows();
        for row in 0..n {
            for j in 0..self.w.len() {
                self.w[j] = self.pht[(row, j)];
            }
            cholesky_solve(&self.s, &mut self.w);
            for j in 0..self.w.len() {
                self.k[(row, j)] = self.w[j];
            }
        }
        self.dx.gemv(1.0, &self.k, &self.y, 0.0);
        // Joseph form: P ← (I − K H) P (I − K H)ᵀ + σ² K Kᵀ, then symmetrised.
        gemm(&mut self.phi, -1.0, &self.k, &self.h, 0.0);
        for i in 0..n {
            self.phi[(i, i)] += 1.0;
        }
        self.phi.transpose_to(&mut self.phi_t);
        self.sandwich();
        self.k.transpose_to(&mut self.k_t);
        gemm(&mut self.p, sigma2, &self.k, &self.k_t, 1.0);
        for i in 0..n {
            for j in 0..i {
                let a = 0.5 * (self.p[(i, j)] + self.p[(j, i)]);
                self.p[(i, j)] = a;
                self.p[(j, i)] = a;
            }
        }
        // Φ is rebuilt from the identity by the next prediction.
        self.phi.fill_with_identity();
        // Inject the correction into the nominal state.
        let dx = &self.dx;
        let d = |i0: usize| V3::new(dx[i0], dx[i0 + 1], dx[i0 + 2]);
        let x = &mut self.x;
        x.r += d(R_);
        x.u += d(U_);
        x.rot *= UnitQuaternion::from_scaled_axis(d(TH));
        x.rot.renormalize();
        x.bg += d(BG);
        x.ba += d(BA);
        for (i, p) in x.feet.iter_mut().enumerate() {
            *p += d(P0 + 3 * i);
        }
        true
    }

    /// `P ← Φ P Φᵀ` for a sparse `Φ` (the transition, or `I − K H`): as `(P Φᵀ)ᵀ Φᵀ`, `P`
    /// symmetric, so that both products run over the sparse `Φᵀ` and skip its zeros.
    fn sandwich(&mut self) {
        gemm(&mut self.tmp, 1.0, &self.p, &self.phi_t, 0.0);
        self.tmp.transpose_to(&mut self.tmp_t);
        gemm(&mut self.p, 1.0, &self.tmp_t, &self.phi_t, 0.0);
    }

    fn state_is_finite(&self) -> bool {
        let x = &self.x;
        let v = |a: &V3| a.iter().all(|c| c.is_finite());
        v(&x.r)
            && v(&x.u)
            && v(&x.bg)
            && v(&x.ba)
            && x.rot.coords.iter().all(|c| c.is_finite())
            && x.feet.iter().all(v)
            && self.p.iter().all(|c| c.is_finite())
    }

    /// Base pose and body-frame twist of the filter, joints of the encoders (E.10).
    fn write_outputs(&mut self, m: &Measurement, omega: V3) {
        let x = &self.x;
        let q = &mut self.q_out;
        // From the IMU point back to the base origin (E.10).
        let r = x.r - x.rot * self.imu_pos;
        q[..3].copy_from_slice(r.as_slice());
        let c = x.rot.coords; // (i, j, k, w)
        q[3..7].copy_from_slice(c.as_slice());
        let bq = self.model.base_nq();
        q[bq..].copy_from_slice(m.joint_q);
        let vb = x.rot.inverse_transform_vector(&x.u) - omega.cross(&self.imu_pos);
        let v = &mut self.v_out;
        v[..3].copy_from_slice(vb.as_slice());
        v[3..6].copy_from_slice(omega.as_slice());
        let bv = self.model.base_nv();
        v[bv..].copy_from_slice(m.joint_v);
    }

    /// Contact state of each foot, in the order of `feet` given to [`Estimator::new`].
    pub fn contacts(&self) -> &[bool] {
        &self.x.contacts
    }

    /// Trace of the error-state covariance (m², (m/s)², rad², … summed: a health figure, not a
    /// physical quantity).
    pub fn covariance_trace(&self) -> f64 {
        self.p.trace()
    }

    /// The error-state covariance, `N × N` with `N = 15 + 3 n_feet`, in the order `δr, δu, δθ,
    /// δb_g, δb_a, δp_1, …` (E.2).
    pub fn covariance(&self) -> &DMatrix<f64> {
        &self.p
    }

    /// Estimated gyro bias (rad/s, base axes).
    pub fn gyro_bias(&self) -> [f64; 3] {
        [self.x.bg.x, self.x.bg.y, self.x.bg.z]
    }

    /// Estimated accelerometer bias (m/s², base axes).
    pub fn accel_bias(&self) -> [f64; 3] {
        [self.x.ba.x, self.x.ba.y, self.x.ba.z]
    }

    /// Estimated world position of foot `i`.
    pub fn foot_position(&self, i: usize) -> Option<[f64; 3]> {
        self.x.feet.get(i).map(|p| [p.x, p.y, p.z])
    }

    /// The configuration given to [`Estimator::new`].
    pub fn config(&self) -> &EstimatorConfig {
        &self.config
    }
}
