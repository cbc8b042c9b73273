//! The configuration space on TALOS's free-flyer model: `integrate` moves the base by the body
//! twist `v dt` on SE(3) (`X₁ = X₀ · exp(v dt)`, compared with the SE(3) exponential composed
//! as matrices) and the joints linearly, and `difference` inverts it.

mod common;

use wbc_compiler::robots::Robot;
use wbc_runtime::configuration::{difference, exp6, integrate};
use wbc_runtime::spatial::{Se3, V3};

#[test]
fn integrate_is_the_se3_exponential_and_difference_inverts_it() {
    let p = common::compile_example("talos_balance");
    let model = &p.model;
    let (nq, nv) = (model.nq(), model.nv());
    let mut q = Robot::Talos.standing(model);
    // A tilted, turned base away from the origin.
    let (c, s) = (0.3f64.cos(), 0.3f64.sin());
    let axis = V3::new(0.2, -0.5, 0.8).normalize() * s;
    q[..7].copy_from_slice(&[0.4, -0.2, 1.1, axis.x, axis.y, axis.z, c]);
    let v: Vec<f64> = (0..nv)
        .map(|k| 0.7 * ((k as f64) * 1.3).sin() - 0.2)
        .collect();
    let dt = 0.05;
    let mut out = vec![0.0; nq];
    integrate(model, &q, &v, dt, &mut out);
    // The base against X₀ · exp(v dt) as rotation matrices.
    let quat = |q: &[f64]| {
        nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q[6], q[3], q[4], q[5]))
    };
    let x0 = Se3::new(
        *quat(&q).to_rotation_matrix().matrix(),
        V3::new(q[0], q[1], q[2]),
    );
    let lin = V3::new(v[0], v[1], v[2]) * dt;
    let ang = V3::new(v[3], v[4], v[5]) * dt;
    let x1 = x0.compose(&exp6(&lin, &ang));
    let r1 = *quat(&out).to_rotation_matrix().matrix();
    assert!(
        (r1 - x1.rot).norm() < 1e-12,
        "rotation {}",
        (r1 - x1.rot).norm()
    );
    assert!((V3::new(out[0], out[1], out[2]) - x1.trans).norm() < 1e-12);
    let qn: f64 = out[3..7].iter().map(|x| x * x).sum();
    assert!((qn - 1.0).abs() < 1e-12, "unit quaternion: {qn}");
    // difference inverts integrate (body twist per unit time).
    let mut back = vec![0.0; nv];
    difference(model, &q, &out, &mut back);
    for k in 0..nv {
        assert!(
            (back[k] - v[k] * dt).abs() < 1e-10,
            "v[{k}]: {} vs {}",
            back[k],
            v[k] * dt
        );
    }
}
