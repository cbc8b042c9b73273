//! The configuration space: `integrate(q, v, dt)` and `difference(q0, q1)`.
//!
//! The free-flyer part lives on SE(3): `integrate` moves the base by the body-frame twist `v dt`
//! (`X₁ = X₀ · exp(v dt)`), `difference` returns the body-frame twist taking `X₀` to `X₁`
//! (`log(X₀⁻¹ X₁)`), so `difference(q, integrate(q, v, 1)) = v`. Joints are Euclidean.

use crate::model::{Model, Root};
use crate::spatial::{exp3, log3, skew, Se3, M3, V3};
use nalgebra::{Quaternion, UnitQuaternion};

/// `V(ω)` of the SE(3) exponential (`t = V ν`), with series near zero.
fn left_jacobian(w: &V3) -> M3 {
    let th2 = w.norm_squared();
    let wx = skew(w);
    let (a, b) = if th2 < 1e-8 {
        (0.5 - th2 / 24.0, 1.0 / 6.0 - th2 / 120.0)
    } else {
        let th = th2.sqrt();
        ((1.0 - th.cos()) / th2, (th - th.sin()) / (th2 * th))
    };
    M3::identity() + wx * a + wx * wx * b
}

/// SE(3) exponential of a body twist `(ν, ω)`.
pub fn exp6(lin: &V3, ang: &V3) -> Se3 {
    Se3::new(exp3(ang), left_jacobian(ang) * lin)
}

/// SE(3) logarithm: the twist `(ν, ω)` with `exp6(ν, ω) = x`.
pub fn log6(x: &Se3) -> (V3, V3) {
    let w = log3(&x.rot);
    let v = left_jacobian(&w).try_inverse().unwrap_or_else(M3::identity) * x.trans;
    (v, w)
}

fn base_placement(q: &[f64]) -> Se3 {
    let uq = UnitQuaternion::from_quaternion(Quaternion::new(q[6], q[3], q[4], q[5]));
    Se3::new(*uq.to_rotation_matrix().matrix(), V3::new(q[0], q[1], q[2]))
}

/// `out = q ⊕ v dt`.
pub fn integrate(model: &Model, q: &[f64], v: &[f64], dt: f64, out: &mut [f64]) {
    let (bq, bv) = (model.base_nq(), model.base_nv());
    if model.root == Root::FreeFlyer {
        // X₀ · exp(v dt) on the quaternion directly: `R₀ exp(ω dt)` and `p₀ + R₀ V(ω dt) ν dt`,
        // no rotation matrix back to a quaternion (an iterative conversion, a tick's µs).
        let lin = V3::new(v[0], v[1], v[2]) * dt;
        let ang = V3::new(v[3], v[4], v[5]) * dt;
        let r0 = UnitQuaternion::from_quaternion(Quaternion::new(q[6], q[3], q[4], q[5]));
        let p = V3::new(q[0], q[1], q[2]) + r0 * (left_jacobian(&ang) * lin);
        let r = r0 * UnitQuaternion::from_scaled_axis(ang);
        out[..3].copy_from_slice(p.as_slice());
        out[3] = r.i;
        out[4] = r.j;
        out[5] = r.k;
        out[6] = r.w;
    }
    for k in 0..model.nj() {
        out[bq + k] = q[bq + k] + v[bv + k] * dt;
    }
}

/// `out = q1 ⊖ q0`, the velocity that reaches `q1` from `q0` in unit time.
pub fn difference(model: &Model, q0: &[f64], q1: &[f64], out: &mut [f64]) {
    let (bq, bv) = (model.base_nq(), model.base_nv());
    if model.root == Root::FreeFlyer {
        let rel = base_placement(q0).inverse().compose(&base_placement(q1));
        let (lin, ang) = log6(&rel);
        out[..3].copy_from_slice(lin.as_slice());
        out[3..6].copy_from_slice(ang.as_slice());
    }
    for k in 0..model.nj() {
        out[bv + k] = q1[bq + k] - q0[bq + k];
    }
}
