//! Motor thermal model, the data of a compiled program and the math on it (docs/method.md §6, eqs. 14–16): the two-resistor model of a motor's core
//! (winding, `T1`) and housing (`T2`),
//!
//! ```text
//! C1 dT1/dt = Re (τ/K)² − (T1 − T2)/R1
//! C2 dT2/dt = (T1 − T2)/R1 − (T2 − Tair)/R2
//! ```
//!
//! and its maximum continuous torque `Re (τmct/K)² = (Tmax − Tair)/(R1 + R2)`.
//!
//! # Discretisation
//!
//! With `y = T − Tair` the model is linear, `ẏ = A y + b Q` with `Q = Re (τ/K)²`,
//! `b = (1/C1, 0)` and
//!
//! ```text
//! A = [ −1/(C1 R1)          1/(C1 R1)        ]
//!     [  1/(C2 R1)   −(1/R1 + 1/R2)/C2       ]
//! ```
//!
//! Its steady state for a constant `Q` is `y* = Q (R1 + R2, R2)`. For a torque held over `dt`
//! the update is exact: `y(t + dt) = y* + Φ (y(t) − y*) = Φ y(t) + (I − Φ) y* `, `Φ = e^{A dt}`.
//! `A` always has two distinct negative real eigenvalues (`det A = 1/(C1 C2 R1 R2) > 0` and the
//! discriminant `(a − d)² + 4 a c > 0` with `a, c > 0` the off-diagonal magnitudes), a slow
//! `λs` and a fast `λf`. `N = A − λs I` has eigenvalues `δ = λf − λs < 0` and 0, so `N² = δ N`
//! (Cayley–Hamilton) and
//!
//! ```text
//! Φ = e^{λs dt} (I + φ N),   φ = (e^{δ dt} − 1)/δ = expm1(δ dt)/δ ∈ (0, dt]
//! I − Φ = −expm1(λs dt) I − e^{λs dt} φ N
//! ```
//!
//! This closed form is used instead of the textbook
//! `(e^{λ1 t}(A − λ2 I) − e^{λ2 t}(A − λ1 I))/(λ1 − λ2)` because it has no cancellation for small
//! `dt` (`expm1` keeps `φ` and `I − Φ` accurate to rounding), and none for close eigenvalues
//! either (`φ → dt` as `δ → 0`). `λf` is computed as `(tr − √disc)/2` (both terms negative)
//! and `λs = det/λf`, so neither root suffers cancellation. `Φ` and `(I − Φ) y*/Q` are computed
//! once per motor and period ([`Discrete`]); a tick is then four multiply-adds.

use serde::{Deserialize, Serialize};

/// Why thermal data or a thermal step was refused.
#[derive(Clone, Debug, PartialEq)]
pub enum ThermalError {
    /// A parameter that must be finite and > 0 is not.
    NotPositive {
        /// Parameter name (`c1`, `r2`, `dt`, …).
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// `t_max` is not above `t_air` (or one of them is not finite).
    Temperatures {
        /// Maximum core temperature (°C).
        t_max: f64,
        /// Ambient temperature (°C).
        t_air: f64,
    },
    /// A torque vector of the wrong length.
    Length {
        /// Expected length (joints).
        expected: usize,
        /// Given length.
        got: usize,
    },
    /// Thermal data of a joint index the torque vector does not have.
    Joint {
        /// The joint index.
        joint: usize,
    },
}

impl std::fmt::Display for ThermalError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ThermalError::NotPositive { name, value } => {
                write!(
                    f,
                    "thermal parameter `{name}` = {value} must be finite and > 0"
                )
            }
            ThermalError::Temperatures { t_max, t_air } => write!(
                f,
                "thermal `t_max` = {t_max} °C must be finite and above `t_air` = {t_air} °C"
            ),
            ThermalError::Length { expected, got } => {
                write!(f, "thermal model: {got} torques given, {expected} expected")
            }
            ThermalError::Joint { joint } => {
                write!(f, "thermal model: joint index {joint} out of range")
            }
        }
    }
}

impl std::error::Error for ThermalError {}

/// `Ok` when `value` is finite and > 0, else [`ThermalError::NotPositive`] naming `name`.
pub fn positive(name: &'static str, value: f64) -> Result<(), ThermalError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(ThermalError::NotPositive { name, value })
    }
}

/// Two-resistor thermal parameters of one motor, joint side (SI units, °C).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MotorThermal {
    /// Core (winding) heat capacity `C1` (J/K).
    pub c1: f64,
    /// Housing heat capacity `C2` (J/K).
    pub c2: f64,
    /// Core-to-housing thermal resistance `R1` (K/W).
    pub r1: f64,
    /// Housing-to-air thermal resistance `R2` (K/W).
    pub r2: f64,
    /// Winding electrical resistance `Re` (Ω).
    pub re: f64,
    /// Joint-side torque constant `K` (N m/A: motor torque constant × gear ratio).
    pub k: f64,
    /// Maximum core temperature `Tmax` (°C).
    pub t_max: f64,
    /// Ambient temperature `Tair` (°C).
    pub t_air: f64,
}

impl MotorThermal {
    /// Checks every parameter: capacities, resistances and `K` finite and > 0, `t_max > t_air`.
    pub fn validate(&self) -> Result<(), ThermalError> {
        positive("c1", self.c1)?;
        positive("c2", self.c2)?;
        positive("r1", self.r1)?;
        positive("r2", self.r2)?;
        positive("re", self.re)?;
        positive("k", self.k)?;
        if !(self.t_max.is_finite() && self.t_air.is_finite() && self.t_max > self.t_air) {
            return Err(ThermalError::Temperatures {
                t_max: self.t_max,
                t_air: self.t_air,
            });
        }
        Ok(())
    }

    /// Maximum continuous torque `τmct = K √((Tmax − Tair)/(Re (R1 + R2)))` (N m, eq. 16).
    pub fn tau_mct(&self) -> f64 {
        let heat = (self.t_max - self.t_air) / (self.r1 + self.r2);
        self.k * (heat / self.re).max(0.0).sqrt()
    }

    /// Heat input `Q = Re (τ/K)²` (W, eq. 15).
    pub fn heat(&self, tau: f64) -> f64 {
        let i = tau / self.k;
        self.re * i * i
    }

    /// Steady state `[T1, T2]` (°C) for a constant torque: `Tair + Q (R1 + R2)`, `Tair + Q R2`.
    pub fn steady_state(&self, tau: f64) -> [f64; 2] {
        let q = self.heat(tau);
        [
            self.t_air + q * (self.r1 + self.r2),
            self.t_air + q * self.r2,
        ]
    }

    /// The system matrix `A` of `ẏ = A y + b Q` (1/s), row-major.
    pub fn system(&self) -> [[f64; 2]; 2] {
        let a = 1.0 / (self.c1 * self.r1);
        let c = 1.0 / (self.c2 * self.r1);
        let d = (1.0 / self.r1 + 1.0 / self.r2) / self.c2;
        [[-a, a], [c, -d]]
    }

    /// Eigenvalues `(λs, λf)` of [`Self::system`] (1/s): slow and fast, `λf < λs < 0`.
    pub fn eigenvalues(&self) -> (f64, f64) {
        let [[a11, a12], [a21, a22]] = self.system();
        let tr = a11 + a22;
        let det = a11 * a22 - a12 * a21;
        // (a11 − a22)² + 4 a12 a21: a sum of non-negative terms, no cancellation.
        let disc = (a11 - a22) * (a11 - a22) + 4.0 * a12 * a21;
        let fast = 0.5 * (tr - disc.sqrt());
        (det / fast, fast)
    }

    /// The exact update over a period `dt` (s) with the torque held constant.
    pub fn discretise(&self, dt: f64) -> Discrete {
        let (ls, lf) = self.eigenvalues();
        let delta = lf - ls;
        let phi = if delta != 0.0 {
            (delta * dt).exp_m1() / delta
        } else {
            dt
        };
        let a = self.system();
        let n = [[a[0][0] - ls, a[0][1]], [a[1][0], a[1][1] - ls]];
        let e = (ls * dt).exp();
        let em1 = (ls * dt).exp_m1();
        let mut transition = [[0.0; 2]; 2];
        let mut one_minus = [[0.0; 2]; 2];
        for i in 0..2 {
            for j in 0..2 {
                let id = if i == j { 1.0 } else { 0.0 };
                transition[i][j] = e * (id + phi * n[i][j]);
                one_minus[i][j] = -em1 * id - e * phi * n[i][j];
            }
        }
        let s = [self.r1 + self.r2, self.r2];
        Discrete {
            dt,
            transition,
            gain: [
                one_minus[0][0] * s[0] + one_minus[0][1] * s[1],
                one_minus[1][0] * s[0] + one_minus[1][1] * s[1],
            ],
        }
    }

    /// Temperatures `[T1, T2]` (°C) at time `t` ≥ 0 from `state` with `tau` held (exact).
    pub fn evolve(&self, state: [f64; 2], tau: f64, t: f64) -> [f64; 2] {
        let d = self.discretise(t);
        let y = d.apply(
            [state[0] - self.t_air, state[1] - self.t_air],
            self.heat(tau),
        );
        [y[0] + self.t_air, y[1] + self.t_air]
    }

    /// Time (s) until the core reaches `t_max` from `state` (°C) with `tau` held constant;
    /// 0 if it is already there, `+∞` if it never gets there (a steady state within `1e-12`
    /// relative of `Tmax`, i.e. `τmct` up to rounding, counts as never).
    ///
    /// The core temperature is `T1(t) = T1* + α e^{λs t} + β e^{λf t}`. Its derivative has at
    /// most one zero, `t* = ln(−α λs/(β λf))/(λf − λs)`, so `T1 − Tmax` is monotonic on
    /// `[0, t*]` and `[t*, ∞)`: the first crossing is bracketed on one of them (the second
    /// bracket's upper end by doubling) and found by bisection to rounding.
    pub fn time_to_t_max(&self, state: [f64; 2], tau: f64) -> f64 {
        let ymax = self.t_max - self.t_air;
        let y0 = [state[0] - self.t_air, state[1] - self.t_air];
        if y0[0] >= ymax {
            return 0.0;
        }
        let q = self.heat(tau);
        let s1 = q * (self.r1 + self.r2);
        let (ls, lf) = self.eigenvalues();
        let delta = lf - ls;
        // e0 = y0 − y*, T1 − T1* = (u − w/δ) e^{λs t} + (w/δ) e^{λf t} with w = (N e0)_1.
        let e0 = [y0[0] - s1, y0[1] - q * self.r2];
        let a = self.system();
        let u = e0[0];
        let w = (a[0][0] - ls) * e0[0] + a[0][1] * e0[1];
        let beta = w / delta;
        let alpha = u - beta;
        let g = |t: f64| s1 - ymax + alpha * (ls * t).exp() + beta * (lf * t).exp();
        let ratio = -alpha * ls / (beta * lf);
        let t_star = if ratio > 0.0 && ratio.is_finite() {
            let t = ratio.ln() / delta;
            if t > 0.0 && t.is_finite() {
                Some(t)
            } else {
                None
            }
        } else {
            None
        };
        if let Some(ts) = t_star {
            if g(ts) >= 0.0 {
                return bisect(&g, 0.0, ts);
            }
        }
        // A steady state within rounding of Tmax (a torque of τmct) only approaches it.
        if s1 - ymax <= 1e-12 * ymax {
            return f64::INFINITY;
        }
        let lo = t_star.unwrap_or(0.0);
        let mut hi = lo + 1.0 / -ls;
        let mut k = 0;
        while g(hi) < 0.0 {
            hi = lo + 2.0 * (hi - lo);
            k += 1;
            if k > 2000 || !hi.is_finite() {
                return f64::INFINITY;
            }
        }
        bisect(&g, lo, hi)
    }
}

/// Root of a monotonic `g` on `[lo, hi]` with `g(lo) < 0 ≤ g(hi)`, by bisection to rounding.
fn bisect(g: &impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if g(mid) >= 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    hi
}

/// The exact update of one motor over one period: `y ← Φ y + gain · Q` with `y = T − Tair`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Discrete {
    /// The period (s) it was computed for.
    pub dt: f64,
    /// `Φ = e^{A dt}`, row-major.
    pub transition: [[f64; 2]; 2],
    /// `(I − Φ) (R1 + R2, R2)`: the response to a unit heat input (K/W).
    pub gain: [f64; 2],
}

impl Discrete {
    /// One period from `y` (K above ambient) with heat input `q` (W).
    pub fn apply(&self, y: [f64; 2], q: f64) -> [f64; 2] {
        let p = &self.transition;
        [
            p[0][0] * y[0] + p[0][1] * y[1] + self.gain[0] * q,
            p[1][0] * y[0] + p[1][1] * y[1] + self.gain[1] * q,
        ]
    }
}
