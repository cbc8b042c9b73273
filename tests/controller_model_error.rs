//! The controller against a robot it does not perfectly know (issue #13), closed loop on our own
//! rigid-body dynamics: the plant is the task file's model with every link 10 % heavier, or with
//! a 5 kg payload on the torso, plus the joint friction `[compensation]` lists; the feet are held
//! by bilateral constraints (the plant solves `[M Jᵀ; J 0] [v̇; −λ] = [Sᵀτ − n; −J̇v − k J v]`).
//! `examples/talos_balance.toml` (no compensation) sags; `examples/talos_balance_compensated.toml`
//! (CoM disturbance estimate and integral, eqs. (7.4), (7.1), damping and friction compensation,
//! eqs. (7.2), (7.3)) must hold the CoM within 5 mm after 2 s (measured: 62 → 0.8 mm with every
//! link 10 % heavier, 32 → 0.6 mm with 5 kg on the torso). `WBC_TRACE_SAG=1` prints the error.

mod common;

use common::compile_example;
use nalgebra::{DMatrix, DVector};
use wbc_compiler::robots::Robot;
use wbc_runtime::controller::Controller;
use wbc_runtime::dynamics::{self, Data, Reference};
use wbc_runtime::model::Model;
use wbc_runtime::program::{CompensationProgram, Program};

/// The plant: its own model, the friction its joints have, and its dynamics data.
struct Plant {
    model: Model,
    friction: Option<CompensationProgram>,
    data: Data,
    feet: Vec<usize>,
}

impl Plant {
    /// `v̇` of the plant under joint torques `tau`, the feet held in place.
    fn vdot(&mut self, q: &[f64], v: &[f64], tau: &[f64]) -> Vec<f64> {
        let (m, nv) = (&self.model, self.model.nv());
        dynamics::compute_all(m, &mut self.data, q, v);
        let k = 6 * self.feet.len();
        let mut a = DMatrix::zeros(nv + k, nv + k);
        let mut b = DVector::zeros(nv + k);
        for i in 0..nv {
            for j in 0..nv {
                a[(i, j)] = self.data.m(i, j);
            }
            b[i] = -self.data.nonlinear[i];
        }
        for (j, &t) in tau.iter().enumerate() {
            let i = m.joint_v_index(j);
            b[i] += t;
            if let Some(f) = &self.friction {
                let qd = v[i];
                b[i] -= f.coulomb[j] * (qd / f.smoothing[j]).tanh() + f.viscous[j] * qd;
            }
        }
        let mut jac = vec![0.0; 6 * nv];
        for (c, &frame) in self.feet.iter().enumerate() {
            dynamics::frame_jacobian(m, &self.data, frame, Reference::WorldAligned, &mut jac);
            let drift = dynamics::frame_drift(m, &self.data, frame, Reference::WorldAligned);
            for r in 0..6 {
                let row = nv + 6 * c + r;
                let mut jv = 0.0;
                for col in 0..nv {
                    let x = jac[col * 6 + r];
                    a[(row, col)] = x;
                    a[(col, row)] = x;
                    jv += x * v[col];
                }
                let d = if r < 3 {
                    drift.lin[r]
                } else {
                    drift.ang[r - 3]
                };
                // Baumgarte term on the velocity: the Euler-integrated feet stay put.
                b[row] = -d - 20.0 * jv;
            }
        }
        let x = a.lu().solve(&b).expect("constrained dynamics");
        x.as_slice()[..nv].to_vec()
    }
}

/// The task file's model with a change of masses: every body scaled by `scale`, and `payload`
/// kg added to the body of frame `torso_2_link` (at its centre of mass, inertia scaled alike).
fn heavier(p: &Program, scale: f64, payload: f64) -> Model {
    let mut m = p.model.clone();
    for b in &mut m.bodies {
        b.inertia.mass *= scale;
        b.inertia.inertia *= scale;
    }
    let torso = m.frames[m.frame_index("torso_2_link").unwrap()].body;
    let inertia = &mut m.bodies[torso].inertia;
    let s = (inertia.mass + payload) / inertia.mass;
    inertia.mass += payload;
    inertia.inertia *= s;
    m
}

/// The CoM task's height error `c_ref,z − c_z` (m) after `seconds` of control of `file` on a
/// plant of `plant_model` with `friction`.
fn sag(file: &str, plant_model: Model, friction: Option<CompensationProgram>, seconds: f64) -> f64 {
    let p = compile_example(file);
    let feet = ["left_sole_link", "right_sole_link"]
        .iter()
        .map(|f| plant_model.frame_index(f).unwrap())
        .collect();
    let mut plant = Plant {
        data: Data::new(&plant_model),
        model: plant_model,
        friction,
        feet,
    };
    let mut q = Robot::Talos.standing(&p.model);
    let mut v = vec![0.0; p.model.nv()];
    let mut qn = q.clone();
    let mut c = Controller::new(&p).unwrap();
    let mut cmd = c.command();
    let com = c.task("com").unwrap();
    let ticks = (seconds / p.dt).round() as usize;
    for i in 0..ticks {
        c.step(&q, &v, &mut cmd).unwrap();
        if std::env::var_os("WBC_TRACE_SAG").is_some() && i % 250 == 0 {
            println!(
                "{file} t = {:.2} s: e = {:?} mm",
                i as f64 * p.dt,
                c.task_error(com)
                    .iter()
                    .map(|x| (x * 1e4).round() / 10.0)
                    .collect::<Vec<_>>()
            );
        }
        let a = plant.vdot(&q, &v, cmd.tau());
        for (vi, ai) in v.iter_mut().zip(&a) {
            *vi += ai * p.dt;
        }
        wbc_runtime::configuration::integrate(&plant.model, &q, &v, p.dt, &mut qn);
        q.copy_from_slice(&qn);
    }
    c.step(&q, &v, &mut cmd).unwrap();
    c.task_error(com)[2]
}

#[test]
fn the_com_integral_holds_the_com_of_a_heavier_robot() {
    let p = compile_example("talos_balance_compensated");
    let friction = p.compensation.clone();
    for (what, scale, payload) in [
        ("every link 10 % heavier", 1.1, 0.0),
        ("5 kg on the torso", 1.0, 5.0),
    ] {
        let plain = sag(
            "talos_balance",
            heavier(&p, scale, payload),
            friction.clone(),
            2.0,
        );
        let comp = sag(
            "talos_balance_compensated",
            heavier(&p, scale, payload),
            friction.clone(),
            2.0,
        );
        println!(
            "{what}: CoM height error after 2 s {:.2} mm without, {:.2} mm with compensation",
            plain * 1e3,
            comp * 1e3
        );
        assert!(comp.abs() <= 5e-3, "{what}: {:.2} mm", comp * 1e3);
        assert!(
            comp.abs() < plain.abs(),
            "{what}: the integral must reduce the sag"
        );
    }
}

#[test]
fn the_terms_keep_the_exact_model_still() {
    // The plant's masses are the model's; its friction is the one `[compensation]` knows.
    let p = compile_example("talos_balance_compensated");
    let plain = sag(
        "talos_balance",
        p.model.clone(),
        p.compensation.clone(),
        2.0,
    );
    let comp = sag(
        "talos_balance_compensated",
        p.model.clone(),
        p.compensation.clone(),
        2.0,
    );
    println!(
        "exact masses, known friction: CoM height error after 2 s {:.2} mm without, {:.2} mm with compensation",
        plain * 1e3,
        comp * 1e3
    );
    assert!(comp.abs() < 1e-3, "{:.3} mm", comp * 1e3);
}
