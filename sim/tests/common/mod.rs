//! Shared test helpers: the two robots on both sides, random states, and scenario runs against
//! their own pass criteria.
#![allow(dead_code)]

use mujoco_rs::prelude::MjModel;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use std::path::PathBuf;
use wbc_runtime::model::{Model, Root};
use wbc_sim::load::{load_urdf, LoadOptions};
use wbc_sim::metrics::{self, Metrics};
use wbc_sim::run::{run, Recording};
use wbc_sim::scenario::Scenario;

/// TALOS reduced, relative to the robots folder.
pub const TALOS_REDUCED: &str = "talos_data/robots/talos_reduced.urdf";
/// Unitree G1 29-DoF, relative to the robots folder.
pub const G1_29DOF: &str = "g1_description/urdf/g1_29dof_rev_1_0.urdf";

/// A file of the robots folder.
pub fn robot_file(rel: &str) -> std::path::PathBuf {
    wbc_compiler::robots::robots_dir().join(rel)
}

/// Our model and MuJoCo's of one URDF.
pub fn pair(rel: &str, options: &LoadOptions) -> (Model, MjModel) {
    let path = robot_file(rel);
    let ours = wbc_compiler::urdf::load_model(&path, options.root).expect("our URDF loader");
    let mj = load_urdf(&path, options).expect("MuJoCo loader");
    (ours, mj)
}

/// A seeded generator.
pub fn rng(seed: u64) -> StdRng {
    StdRng::seed_from_u64(seed)
}

/// A random configuration: base anywhere near the origin with a random orientation, joints within
/// their limits (or ±π).
pub fn random_q(model: &Model, rng: &mut StdRng) -> Vec<f64> {
    let mut q = model.neutral();
    if model.root == Root::FreeFlyer {
        for x in &mut q[0..3] {
            *x = rng.random_range(-1.0..1.0);
        }
        let mut quat = [0.0; 4];
        let n = loop {
            for x in &mut quat {
                *x = rng.random_range(-1.0..1.0);
            }
            let n = quat.iter().map(|x| x * x).sum::<f64>().sqrt();
            if n > 0.1 {
                break n;
            }
        };
        for (d, s) in q[3..7].iter_mut().zip(quat) {
            *d = s / n;
        }
    }
    for k in 0..model.nj() {
        let l = model.joint(k).limits;
        let (lo, hi) = (
            l.lower.max(-std::f64::consts::PI),
            l.upper.min(std::f64::consts::PI),
        );
        q[model.joint_q_index(k)] = rng.random_range(lo..hi);
    }
    q
}

/// A random velocity with entries in ±`scale`.
pub fn random_v(model: &Model, rng: &mut StdRng, scale: f64) -> Vec<f64> {
    (0..model.nv())
        .map(|_| rng.random_range(-scale..scale))
        .collect()
}

/// Largest absolute entry of `a − b`.
pub fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// `scenarios/<name>.toml`.
pub fn scenario_file(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../scenarios")
        .join(format!("{name}.toml"))
}

/// The shortened (CI) variant of `scenarios/<name>.toml`.
pub fn scenario(name: &str) -> Scenario {
    Scenario::load(scenario_file(name))
        .expect("scenario file")
        .shortened()
}

/// Runs the CI variant of a scenario and asserts every pass criterion of its file (the ones
/// named in `required` must be among them) and that the run reached its end.
pub fn passes(name: &str, required: &[&str]) -> (Recording, Metrics) {
    let scenario = scenario(name);
    let program = scenario.build_program().expect("program");
    let rec = run(&scenario, &program).expect("closed loop");
    let m = metrics::compute(&rec);
    println!("{}", metrics::table(&rec, &m));
    let checks = metrics::check(&m, &scenario.criteria);
    assert!(!checks.is_empty(), "{name}: no criteria");
    for key in required {
        assert!(
            checks.iter().any(|c| c.name == *key),
            "{name}: criterion `{key}` missing"
        );
    }
    let failed: Vec<String> = checks
        .iter()
        .filter(|c| !c.pass)
        .map(|c| format!("{}: {} (bound {})", c.name, c.value, c.bound))
        .collect();
    assert!(
        failed.is_empty(),
        "{name}: {failed:?}; first failures {:?}",
        &rec.failures[..rec.failures.len().min(3)]
    );
    // The short runs cover the whole schedule up to the cut: no fall means every tick ran.
    assert!(
        m.simulated >= scenario.duration - 1e-9,
        "{name}: stopped early"
    );
    (rec, m)
}
