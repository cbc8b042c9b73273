//! ZMP preview control on the cart-table model (Kajita et al., ICRA 2003).
//!
//! One horizontal axis of the CoM at constant height `z_c` is a triple integrator of the jerk
//! `u` sampled at `T`: `x = (c, ċ, c̈)`, `x⁺ = A x + B u`, whose zero-moment point is
//! `p = C x = c − (z_c/g) c̈` (the linear inverted pendulum, seen as a cart on a table). The
//! controller minimises `Σ Q (p_ref − p)² + R u²` over an infinite horizon knowing `p_ref` over
//! the next `N` samples:
//!
//! ```text
//! u_k = −K x_k + Σ_{j=1..N} f_j p_ref(k + j)
//! K   = (R + BᵀPB)⁻¹ BᵀPA,   f_j = (R + BᵀPB)⁻¹ Bᵀ ((A − BK)ᵀ)^{j−1} CᵀQ
//! ```
//!
//! with `P` the solution of the discrete algebraic Riccati equation, computed once by iteration.

use nalgebra::{Matrix3, RowVector3, Vector3};

use crate::{invalid, GaitError};

/// Cart-table state of one axis: position, velocity, acceleration.
pub type CartState = [f64; 3];

/// The preview controller of one axis (the same gains serve x and y).
#[derive(Clone, Debug)]
pub struct PreviewController {
    /// Sampling period `T` (s).
    pub dt: f64,
    /// CoM height `z_c` (m).
    pub height: f64,
    /// Gravity (m/s²).
    pub gravity: f64,
    a: Matrix3<f64>,
    b: Vector3<f64>,
    c: RowVector3<f64>,
    k: RowVector3<f64>,
    f: Vec<f64>,
}

impl PreviewController {
    /// Gains for period `dt`, CoM height `height`, weights `q` (ZMP error) and `r` (jerk) and a
    /// preview horizon of `horizon` seconds.
    pub fn new(
        dt: f64,
        height: f64,
        gravity: f64,
        q: f64,
        r: f64,
        horizon: f64,
    ) -> Result<PreviewController, GaitError> {
        let pos = |x: f64| x.is_finite() && x > 0.0;
        if !pos(dt) || dt > 0.1 {
            return Err(invalid("preview_dt", format!("{dt} s must be in (0, 0.1]")));
        }
        if !pos(height) {
            return Err(invalid("com_height", format!("{height} m must be > 0")));
        }
        if !pos(gravity) {
            return Err(invalid("gravity", format!("{gravity} must be > 0")));
        }
        if !pos(q) || !pos(r) {
            return Err(invalid(
                "preview_weights",
                format!("Q = {q} and R = {r} must both be > 0"),
            ));
        }
        if !pos(horizon) || horizon / dt > 1e5 {
            return Err(invalid(
                "preview_horizon",
                format!("{horizon} s must be > 0 and at most 1e5 samples"),
            ));
        }
        let t = dt;
        let a = Matrix3::new(1.0, t, t * t / 2.0, 0.0, 1.0, t, 0.0, 0.0, 1.0);
        let b = Vector3::new(t * t * t / 6.0, t * t / 2.0, t);
        let c = RowVector3::new(1.0, 0.0, -height / gravity);
        let qx = c.transpose() * q * c;
        // Riccati iteration from P = CᵀQC.
        let mut p = qx;
        let mut converged = false;
        for _ in 0..200_000 {
            let s = r + (b.transpose() * p * b)[0];
            let pb = p * b;
            let next = qx + a.transpose() * p * a - a.transpose() * pb * (pb.transpose() * a) / s;
            let next = 0.5 * (next + next.transpose());
            let diff = (next - p).abs().max();
            p = next;
            if diff <= 1e-12 * p.abs().max().max(1e-300) {
                converged = true;
                break;
            }
        }
        if !converged || !p.iter().all(|x| x.is_finite()) {
            return Err(GaitError::Riccati(format!(
                "T = {dt} s, z_c = {height} m, Q = {q}, R = {r}"
            )));
        }
        let s = r + (b.transpose() * p * b)[0];
        let k = (b.transpose() * p * a) / s;
        let ac = a - b * k;
        let n = (horizon / dt).round().max(1.0) as usize;
        let mut f = Vec::with_capacity(n);
        let mut x = c.transpose() * q; // ((A − BK)ᵀ)^{j−1} CᵀQ
        for _ in 0..n {
            f.push((b.transpose() * x)[0] / s);
            x = ac.transpose() * x;
        }
        // Beyond the horizon the reference is taken as held at its last previewed value: the
        // tail of the series, Σ_{j>N} f_j = (R + BᵀPB)⁻¹ Bᵀ (I − (A − BK)ᵀ)⁻¹ ((A − BK)ᵀ)^N CᵀQ,
        // joins the last gain. Then Σ f_j = K₁ and the CoM comes to rest exactly on a constant
        // reference (a truncated series leaves an offset proportional to the position).
        let tail = (Matrix3::identity() - ac.transpose())
            .try_inverse()
            .ok_or_else(|| GaitError::Riccati("the closed loop has a unit eigenvalue".into()))?
            * x;
        if let Some(last) = f.last_mut() {
            *last += (b.transpose() * tail)[0] / s;
        }
        Ok(PreviewController {
            dt,
            height,
            gravity,
            a,
            b,
            c,
            k,
            f,
        })
    }

    /// State feedback gain `K`.
    pub fn feedback_gain(&self) -> [f64; 3] {
        [self.k[0], self.k[1], self.k[2]]
    }

    /// Preview gains `f_1 … f_N`.
    pub fn preview_gains(&self) -> &[f64] {
        &self.f
    }

    /// ZMP of a state: `c − (z_c/g) c̈`.
    pub fn zmp(&self, x: &CartState) -> f64 {
        (self.c * Vector3::from(*x))[0]
    }

    /// The jerk at state `x` given the future reference `future(j) = p_ref(k + j)`, j = 1..N.
    pub fn control(&self, x: &CartState, future: impl Fn(usize) -> f64) -> f64 {
        let mut u = -(self.k * Vector3::from(*x))[0];
        for (j, fj) in self.f.iter().enumerate() {
            u += fj * future(j + 1);
        }
        u
    }

    /// Next state under jerk `u`.
    pub fn advance(&self, x: &CartState, u: f64) -> CartState {
        let n = self.a * Vector3::from(*x) + self.b * u;
        [n[0], n[1], n[2]]
    }

    /// Runs the controller along `reference` (one ZMP value per sample; held at its last value
    /// beyond the end) from `x0`: the state at every sample and the jerk applied after it.
    pub fn simulate(&self, reference: &[f64], x0: CartState) -> Vec<(CartState, f64)> {
        let last = reference.last().copied().unwrap_or(x0[0]);
        let at = |i: usize| reference.get(i).copied().unwrap_or(last);
        let mut out = Vec::with_capacity(reference.len());
        let mut x = x0;
        for k in 0..reference.len() {
            let u = self.control(&x, |j| at(k + j));
            out.push((x, u));
            x = self.advance(&x, u);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ctrl() -> PreviewController {
        PreviewController::new(0.005, 0.87, 9.81, 1.0, 1e-6, 1.6).unwrap()
    }

    #[test]
    fn gains_are_stable_and_preview_decays() {
        let c = ctrl();
        let ac = c.a - c.b * c.k;
        let eig = ac.complex_eigenvalues();
        for e in eig.iter() {
            assert!(e.norm() < 1.0, "closed loop eigenvalue {e}");
        }
        let f = c.preview_gains();
        assert_eq!(f.len(), 320);
        // The preview gains fade out within the horizon (the last one holds the tail).
        assert!(
            f[f.len() - 2].abs() < 1e-2 * f[0].abs(),
            "{} vs {}",
            f[f.len() - 2],
            f[0]
        );
        // At rest on the reference the command is zero: K₁ = Σ f_j.
        let sum: f64 = f.iter().sum();
        assert!(
            (sum - c.k[0]).abs() < 1e-9 * c.k[0].abs(),
            "{sum} vs {}",
            c.k[0]
        );
    }

    #[test]
    fn zmp_tracks_a_step_reference() {
        let c = ctrl();
        // 2 s at 0, then 0.1 m for 3 s.
        let r: Vec<f64> = (0..1000).map(|k| if k < 400 { 0.0 } else { 0.1 }).collect();
        let traj = c.simulate(&r, [0.0; 3]);
        // The CoM ends at rest on the reference.
        let (x, _) = traj[traj.len() - 1];
        assert!((x[0] - 0.1).abs() < 1e-4, "{x:?}");
        assert!(x[1].abs() < 1e-4, "{x:?}");
        // The ZMP follows the reference, except right around the jump, where the preview
        // anticipates it (the ZMP steps back before the CoM sets off, overshoots after).
        let mut worst = 0.0f64;
        for (k, (x, _)) in traj.iter().enumerate() {
            let e = (c.zmp(x) - r[k]).abs();
            if !(360..=440).contains(&k) {
                assert!(e < 5e-3, "k = {k}: {} vs {}", c.zmp(x), r[k]);
            }
            worst = worst.max(e);
        }
        // Even at the jump the ZMP stays within the jump's size.
        assert!(worst < 0.1, "{worst}");
    }

    #[test]
    fn bad_parameters_name_the_key() {
        let e = PreviewController::new(0.005, -1.0, 9.81, 1.0, 1e-6, 1.6).unwrap_err();
        assert!(e.to_string().contains("com_height"), "{e}");
        let e = PreviewController::new(0.0, 0.8, 9.81, 1.0, 1e-6, 1.6).unwrap_err();
        assert!(e.to_string().contains("preview_dt"), "{e}");
        let e = PreviewController::new(0.005, 0.8, 9.81, 1.0, 0.0, 1.6).unwrap_err();
        assert!(e.to_string().contains("preview_weights"), "{e}");
    }
}
