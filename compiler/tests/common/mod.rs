//! Random robots for tests: URDF text of a random tree with every supported joint type.

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

fn v3(rng: &mut StdRng, s: f64) -> String {
    let x: [f64; 3] = std::array::from_fn(|_| rng.random_range(-s..s));
    format!("{} {} {}", x[0], x[1], x[2])
}

/// A random positive-definite inertia satisfying the triangle inequality.
fn inertia(rng: &mut StdRng) -> String {
    let d: [f64; 3] = std::array::from_fn(|_| rng.random_range(0.01..0.05));
    let (a, b, c) = (d[1] + d[2], d[0] + d[2], d[0] + d[1]);
    let o = 0.2 * d[0].min(d[1]).min(d[2]);
    format!(
        r#"<inertia ixx="{a}" iyy="{b}" izz="{c}" ixy="{}" ixz="{}" iyz="{}"/>"#,
        rng.random_range(-o..o),
        rng.random_range(-o..o),
        rng.random_range(-o..o)
    )
}

/// URDF of a random tree of `n` links (`n − 1` joints): revolute, continuous, prismatic and
/// fixed joints with random axes, origins and inertias.
pub fn random_urdf(seed: u64, n: usize) -> String {
    let mut rng = StdRng::seed_from_u64(seed);
    let mut s = String::from("<robot name=\"random\">\n");
    for i in 0..n {
        s += &format!(
            "<link name=\"l{i}\"><inertial><origin xyz=\"{}\" rpy=\"{}\"/><mass value=\"{}\"/>{}</inertial></link>\n",
            v3(&mut rng, 0.1),
            v3(&mut rng, 3.0),
            rng.random_range(0.5..3.0),
            inertia(&mut rng)
        );
    }
    let kinds = ["revolute", "continuous", "prismatic", "fixed"];
    for i in 1..n {
        let parent = rng.random_range(0..i);
        let kind = kinds[i % 4];
        let axis = match i % 3 {
            0 => v3(&mut rng, 1.0),
            1 => "0 0 -1".to_string(),
            _ => "0 1 0".to_string(),
        };
        s += &format!(
            "<joint name=\"j{i}\" type=\"{kind}\"><parent link=\"l{parent}\"/><child link=\"l{i}\"/><origin xyz=\"{}\" rpy=\"{}\"/><axis xyz=\"{axis}\"/><limit lower=\"-2\" upper=\"2\" effort=\"50\" velocity=\"5\"/></joint>\n",
            v3(&mut rng, 0.4),
            v3(&mut rng, 3.0),
        );
    }
    s + "</robot>\n"
}

/// A random configuration and velocity for `model` (unit base quaternion).
#[allow(dead_code)]
pub fn random_state(model: &wbc_runtime::model::Model, rng: &mut StdRng) -> (Vec<f64>, Vec<f64>) {
    let mut q: Vec<f64> = (0..model.nq())
        .map(|_| rng.random_range(-1.5..1.5))
        .collect();
    if model.base_nq() == 7 {
        let n = (q[3] * q[3] + q[4] * q[4] + q[5] * q[5] + q[6] * q[6]).sqrt();
        for x in &mut q[3..7] {
            *x /= n;
        }
    }
    let v = (0..model.nv())
        .map(|_| rng.random_range(-2.0..2.0))
        .collect();
    (q, v)
}
