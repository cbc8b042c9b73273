//! An estimate of the unmodelled task acceleration, cancelled (docs/method.md eq. (7.4)): the
//! difference between the acceleration the task measures and the one the last solution planned
//! for it (`J v̇* + J̇ v`, recorded after a successful solve; a failed tick records nothing and
//! the next update is skipped), low-passed, is taken away from the next command. Because it
//! compares with the planned acceleration, not the requested one, it does not absorb what the
//! QP could not achieve. A heavier robot or a payload makes the CoM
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
    /// The task acceleration the last solution planned (`J v̇* + J̇ v`).
    planned: Vec<f64>,
    /// Whether the last tick was solved and its velocity and plan are here.
    primed: bool,
}

impl Disturbance {
    /// A zero estimate over `dim` rows.
    pub fn new(dim: usize) -> Disturbance {
        Disturbance {
            estimate: vec![0.0; dim],
            last_velocity: vec![0.0; dim],
            planned: vec![0.0; dim],
            primed: false,
        }
    }

    /// Zeroes the estimate and forgets the last tick.
    pub fn reset(&mut self) {
        self.estimate.fill(0.0);
        self.primed = false;
    }

    /// Updates `b̂ ← clamp(b̂ + α ((v − v_last)/dt − a_planned − b̂), ±limit)`, `α = dt/(T + dt)`,
    /// from the task velocity `velocity` of this tick (when the last tick was solved), then
    /// `rhs −= b̂` (eq. (7.4)). A non-finite update leaves the estimate as it was.
    pub fn step(&mut self, p: &DisturbanceProgram, dt: f64, velocity: &[f64], rhs: &mut [f64]) {
        let alpha = dt / (p.time_constant + dt);
        for i in 0..rhs.len() {
            if self.primed {
                let measured = (velocity[i] - self.last_velocity[i]) / dt;
                let next =
                    self.estimate[i] + alpha * (measured - self.planned[i] - self.estimate[i]);
                if next.is_finite() {
                    self.estimate[i] = next.clamp(-p.limit, p.limit);
                }
            }
            self.last_velocity[i] = velocity[i];
            rhs[i] -= self.estimate[i];
        }
        self.primed = false;
    }

    /// Records the task acceleration `a` the solution plans on row `i` (`J v̇* + J̇ v`); the
    /// next [`Self::step`] compares the measured acceleration with it.
    pub fn record(&mut self, i: usize, a: f64) {
        self.planned[i] = a;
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
                    d.step(&p, dt, &[cd], &mut rhs);
                    d.record(0, rhs[0]); // this plant achieves what is asked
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
