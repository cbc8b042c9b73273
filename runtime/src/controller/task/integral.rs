//! Integral action on a task's error (docs/method.md eq. (7.1)): `a* += clamp(k_i I, ±limit)`
//! with `I = ∫ (p_ref − p) dt`, for what the model gets wrong at steady state (a heavier robot,
//! a payload: a constant acceleration the PD alone would only balance with a constant error).
//!
//! Anti-windup by clamping `I` itself to `±limit/k_i`, so the integral stops growing once its
//! contribution saturates and comes back as soon as the error changes sign.

use crate::program::IntegralProgram;

/// The integral state of one task, preallocated (one entry per task row).
pub(crate) struct Integral {
    /// `I` per row.
    sum: Vec<f64>,
}

impl Integral {
    /// A zero integral over `dim` rows.
    pub fn new(dim: usize) -> Integral {
        Integral {
            sum: vec![0.0; dim],
        }
    }

    /// Zeroes the integral.
    pub fn reset(&mut self) {
        self.sum.fill(0.0);
    }

    /// Integrates `error` over `dt` (explicit Euler, eq. (7.1)) and adds `clamp(k_i I, ±limit)`
    /// to `rhs`, row by row. A non-finite error leaves the integral as it was.
    pub fn step(&mut self, p: &IntegralProgram, dt: f64, error: &[f64], rhs: &mut [f64]) {
        if p.gain <= 0.0 {
            return;
        }
        let cap = p.limit / p.gain;
        for ((s, &e), r) in self.sum.iter_mut().zip(error).zip(rhs) {
            let next = *s + e * dt;
            if next.is_finite() {
                *s = next.clamp(-cap, cap);
            }
            *r += p.gain * *s;
        }
    }

    /// The integral `I` per row.
    #[cfg_attr(not(test), allow(dead_code))]
    pub fn value(&self) -> &[f64] {
        &self.sum
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A double integrator `ë = −kp e − kd ė + b − k_i I` with a constant bias `b` (an
    /// unmodelled acceleration): the PD alone settles at `e = b/kp`, with the integral at 0.
    #[test]
    fn drives_the_steady_state_error_of_a_constant_bias_to_zero() {
        let (kp, kd, dt, bias) = (10.0, 2.0 * 10f64.sqrt(), 1e-3, -0.3);
        let run = |gain: f64| {
            let p = IntegralProgram {
                gain,
                limit: f64::INFINITY,
            };
            let mut it = Integral::new(1);
            let (mut c, mut cd) = (0.0, 0.0); // reference 0, error = −c
            for _ in 0..20_000 {
                let mut rhs = [kp * (0.0 - c) + kd * (0.0 - cd)];
                it.step(&p, dt, &[0.0 - c], &mut rhs);
                let cdd = rhs[0] + bias;
                cd += cdd * dt;
                c += cd * dt;
            }
            c
        };
        assert!((run(0.0) - bias / kp).abs() < 1e-6, "PD alone: e = b/kp");
        assert!(run(5.0).abs() < 1e-6, "with the integral: no steady error");
    }

    #[test]
    fn the_clamp_bounds_the_contribution() {
        let p = IntegralProgram {
            gain: 4.0,
            limit: 0.2,
        };
        let mut it = Integral::new(2);
        let mut rhs = [0.0; 2];
        for _ in 0..10_000 {
            rhs = [0.0; 2];
            it.step(&p, 1e-3, &[1.0, -1.0], &mut rhs);
        }
        assert!((rhs[0] - 0.2).abs() < 1e-12 && (rhs[1] + 0.2).abs() < 1e-12);
        // Unwinds at once when the error changes sign.
        it.step(&p, 1e-3, &[-1.0, 1.0], &mut rhs);
        assert!(it.value()[0] < 0.05);
        it.reset();
        assert_eq!(it.value(), &[0.0, 0.0]);
    }
}
