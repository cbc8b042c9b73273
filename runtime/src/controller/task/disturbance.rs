//! An estimate of the unmodelled task acceleration, cancelled (docs/method.md eq. (7.4)): the
//! difference between the acceleration the task measures and the one it commanded a tick ago,
//! low-passed, is taken away from the next command. A heavier robot or a payload makes the CoM
//! fall short of what the QP asks by a near-constant `b`; the estimate converges to `b` at the
//! filter's rate, independently of the task's `kp`, where an integral (eq. (7.1)) is bounded by
//! the PD's own poles.

use crate::program::DisturbanceProgram;

/// The estimate of one task, preallocated (one entry per task row).
pub(crate) struct Disturbance {
    /// `b̂` per row.
    estimate: Vec<f64>,
    /// The task velocity at the last tick.
    last_velocity: Vec<f64>,
    /// The task acceleration commanded at the last tick (`rhs + drift`).
    commanded: Vec<f64>,
    /// Whether the last tick's values are there.
    primed: bool,
}

impl Disturbance {
    /// A zero estimate over `dim` rows.
    pub fn new(dim: usize) -> Disturbance {
        Disturbance {
            estimate: vec![0.0; dim],
            last_velocity: vec![0.0; dim],
            commanded: vec![0.0; dim],
            primed: false,
        }
    }

    /// Zeroes the estimate and forgets the last tick.
    pub fn reset(&mut self) {
        self.estimate.fill(0.0);
        self.primed = false;
    }

    /// Updates `b̂ ← clamp(b̂ + α ((v − v_last)/dt − a_commanded − b̂), ±limit)`, `α = dt/(T + dt)`,
    /// from the task velocity `velocity` and drift `drift` of this tick, then `rhs −= b̂`
    /// (eq. (7.4)). A non-finite update leaves the estimate as it was.
    pub fn step(
        &mut self,
        p: &DisturbanceProgram,
        dt: f64,
        velocity: &[f64],
        drift: &[f64],
        rhs: &mut [f64],
    ) {
        let alpha = dt / (p.time_constant + dt);
        for i in 0..rhs.len() {
            if self.primed {
                let measured = (velocity[i] - self.last_velocity[i]) / dt;
                let next =
                    self.estimate[i] + alpha * (measured - self.commanded[i] - self.estimate[i]);
                if next.is_finite() {
                    self.estimate[i] = next.clamp(-p.limit, p.limit);
                }
            }
            self.last_velocity[i] = velocity[i];
            rhs[i] -= self.estimate[i];
            self.commanded[i] = rhs[i] + drift[i];
        }
        self.primed = true;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A double integrator `c̈ = a* + b` under a PD with a constant unmodelled `b`: the PD alone
    /// settles at `e = b/kp`; with the estimate the error vanishes.
    #[test]
    fn cancels_a_constant_bias() {
        let (kp, kd, dt, bias) = (10.0, 2.0 * 10f64.sqrt(), 1e-3, -0.6);
        let run = |on: bool| {
            let p = DisturbanceProgram {
                time_constant: 0.05,
                limit: 2.0,
            };
            let mut d = Disturbance::new(1);
            let (mut c, mut cd) = (0.0f64, 0.0f64);
            for _ in 0..5000 {
                let mut rhs = [kp * (0.0 - c) + kd * (0.0 - cd)];
                if on {
                    d.step(&p, dt, &[cd], &[0.0], &mut rhs);
                }
                cd += (rhs[0] + bias) * dt;
                c += cd * dt;
            }
            c
        };
        assert!((run(false) - bias / kp).abs() < 1e-3, "PD alone: e = b/kp");
        assert!(run(true).abs() < 1e-4, "with the estimate: {}", run(true));
    }
}
