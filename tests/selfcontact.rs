//! Self-collision (`between`) contacts on TALOS (docs/method.md §6, self-collision support): the
//! relative Jacobian and drift against finite differences, the generalized force of a
//! self-contact wrench, and the controller's use of it (condensed dense and clarabel paths).

#![allow(clippy::needless_range_loop)]

use wbc_compiler::compile::compile_file;
use wbc_compiler::robots::Robot;
use wbc_compiler::urdf::load_model;
use wbc_runtime::configuration::integrate;
use wbc_runtime::controller::{Controller, ProgramError, HARD_TOLERANCE};
use wbc_runtime::dynamics::{self, Data, Reference};
use wbc_runtime::model::{Frame, Model, Root};
use wbc_runtime::program::{Backend, Formulation, Program};
use wbc_runtime::spatial::{log3, Se3, M3, V3};
use wbc_spec::SourceMap;

/// Deterministic values in [−1, 1).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
}

/// TALOS with a frame on the left thigh at a pad's contact point, and one on the left gripper.
fn talos_with_pad_frames() -> (Model, usize, usize) {
    let mut model = load_model(Robot::Talos.urdf(), Root::FreeFlyer).expect("run scripts/setup.sh");
    let add = |model: &mut Model, link: &str, p: V3| {
        let body = model.frames[model.frame_index(link).unwrap()].body;
        model.frames.push(Frame {
            name: format!("{link}@pad"),
            body,
            placement: Se3::new(M3::identity(), p),
        });
        model.frames.len() - 1
    };
    let thigh = add(
        &mut model,
        "leg_left_3_link",
        V3::new(-0.0817, 0.0, -0.1974),
    );
    let hand = add(
        &mut model,
        "gripper_left_base_link",
        V3::new(0.0, 0.02, -0.05),
    );
    (model, thigh, hand)
}

fn body_of(model: &Model, link: &str) -> usize {
    model.frames[model.frame_index(link).unwrap()].body
}

/// Relative position (world) of the contact point on `a` and the point of `b` that coincided with
/// it at the reference state, and both rotations, at configuration `q`.
fn relative(model: &Model, frame: usize, b: usize, pb_local: &V3, q: &[f64]) -> (V3, M3, M3) {
    let mut d = Data::new(model);
    dynamics::forward_placements(model, &mut d, q);
    let xa = dynamics::frame_placement(model, &d, frame);
    let xb = d.body_placements[b];
    (xa.trans - xb.act_point(pb_local), xa.rot, xb.rot)
}

#[test]
fn relative_jacobian_and_drift_match_finite_differences() {
    let (model, thigh, hand) = talos_with_pad_frames();
    let calf = body_of(&model, "leg_left_4_link");
    let thigh_body = body_of(&model, "leg_left_3_link");
    let nv = model.nv();
    let mut rng = Lcg(7);
    // Thigh on calf (one joint between them) and hand on thigh (a long tree path).
    for (frame, b) in [(thigh, calf), (hand, thigh_body)] {
        for _ in 0..3 {
            let mut q = Robot::Talos.standing(&model);
            q[3] = 0.1 * rng.next();
            q[4] = 0.1 * rng.next();
            q[5] = 0.1 * rng.next();
            let nrm = (1.0 - q[3] * q[3] - q[4] * q[4] - q[5] * q[5]).sqrt();
            q[6] = nrm;
            for j in 7..q.len() {
                q[j] += 0.3 * rng.next();
            }
            let v: Vec<f64> = (0..nv).map(|_| rng.next()).collect();
            let mut data = Data::new(&model);
            dynamics::compute_all(&model, &mut data, &q, &v);
            let mut jac = vec![0.0; 6 * nv];
            dynamics::relative_jacobian(&model, &data, frame, b, Reference::Local, &mut jac);
            let drift = dynamics::relative_drift(&model, &data, frame, b, Reference::Local);
            let xa = dynamics::frame_placement(&model, &data, frame);
            let pb_local = data.body_placements[b].inverse().act_point(&xa.trans);
            // J_rel v against the central difference of the relative position and rotation.
            let h = 1e-6;
            let mut qp = q.clone();
            let mut qm = q.clone();
            integrate(&model, &q, &v, h, &mut qp);
            integrate(&model, &q, &v, -h, &mut qm);
            let (rp, rap, rbp) = relative(&model, frame, b, &pb_local, &qp);
            let (rm, ram, rbm) = relative(&model, frame, b, &pb_local, &qm);
            let lin_fd = xa.rot.transpose() * (rp - rm) / (2.0 * h);
            let wa = log3(&(rap * ram.transpose())) / (2.0 * h);
            let wb = log3(&(rbp * rbm.transpose())) / (2.0 * h);
            let ang_fd = xa.rot.transpose() * (wa - wb);
            let mut jv = [0.0; 6];
            for c in 0..nv {
                for r in 0..6 {
                    jv[r] += jac[6 * c + r] * v[c];
                }
            }
            for k in 0..3 {
                assert!(
                    (jv[k] - lin_fd[k]).abs() < 1e-6,
                    "lin {k}: {} vs {}",
                    jv[k],
                    lin_fd[k]
                );
                assert!(
                    (jv[3 + k] - ang_fd[k]).abs() < 1e-6,
                    "ang {k}: {} vs {}",
                    jv[3 + k],
                    ang_fd[k]
                );
            }
            // The shared joints (the floating base included) cancel exactly.
            assert!(jac[..36].iter().all(|&x| x == 0.0));
            // Drift: the relative acceleration along v̇ = 0 (constant v), second difference.
            let h = 1e-4;
            integrate(&model, &q, &v, h, &mut qp);
            integrate(&model, &q, &v, -h, &mut qm);
            let (rp, ..) = relative(&model, frame, b, &pb_local, &qp);
            let (r0, ..) = relative(&model, frame, b, &pb_local, &q);
            let (rm, ..) = relative(&model, frame, b, &pb_local, &qm);
            let acc_fd = xa.rot.transpose() * (rp - r0 * 2.0 + rm) / (h * h);
            let omega = |qx: &[f64]| {
                let mut d = Data::new(&model);
                dynamics::forward_kinematics(&model, &mut d, qx, &v);
                d.body_velocities[model.frames[frame].body].ang - d.body_velocities[b].ang
            };
            let alpha_fd = xa.rot.transpose() * (omega(&qp) - omega(&qm)) / (2.0 * h);
            let scale = 1.0 + drift.lin.norm();
            for k in 0..3 {
                assert!(
                    (drift.lin[k] - acc_fd[k]).abs() < 1e-4 * scale,
                    "drift lin {k}: {} vs {}",
                    drift.lin[k],
                    acc_fd[k]
                );
                assert!(
                    (drift.ang[k] - alpha_fd[k]).abs() < 1e-5 * scale,
                    "drift ang {k}: {} vs {}",
                    drift.ang[k],
                    alpha_fd[k]
                );
            }
            // Not trivially zero: the bodies move relative to each other.
            assert!(drift.lin.norm() > 1e-3 && lin_fd.norm() > 1e-3);
        }
    }
}

#[test]
fn generalized_force_is_equal_and_opposite() {
    let (model, thigh, _) = talos_with_pad_frames();
    let calf = body_of(&model, "leg_left_4_link");
    let nv = model.nv();
    let q = Robot::Talos.standing(&model);
    let mut data = Data::new(&model);
    dynamics::compute_all(&model, &mut data, &q, &vec![0.0; nv]);
    let (mut jrel, mut ja, mut jb) = (vec![0.0; 6 * nv], vec![0.0; 6 * nv], vec![0.0; 6 * nv]);
    dynamics::relative_jacobian(&model, &data, thigh, calf, Reference::Local, &mut jrel);
    dynamics::frame_jacobian(&model, &data, thigh, Reference::Local, &mut ja);
    let x = dynamics::frame_placement(&model, &data, thigh);
    dynamics::point_jacobian(&model, &data, calf, &x, Reference::Local, &mut jb);
    let w = [120.0, -15.0, 40.0, 0.0, 0.0, 0.0];
    let knee = model.joint_v_index(model.joint_index("leg_left_4_joint").unwrap());
    for c in 0..nv {
        let g_rel: f64 = (0..6).map(|r| jrel[6 * c + r] * w[r]).sum();
        let g_a: f64 = (0..6).map(|r| ja[6 * c + r] * w[r]).sum();
        let g_b: f64 = (0..6).map(|r| jb[6 * c + r] * w[r]).sum();
        assert!((g_rel - (g_a - g_b)).abs() < 1e-12, "column {c}");
        if c == knee {
            // Only the knee feels an internal thigh–calf force: −(r × f)·axis, r from the knee.
            assert!(g_rel.abs() > 1.0);
        } else {
            assert!(g_rel.abs() < 1e-12, "column {c}: {g_rel}");
        }
    }
}

/// `examples/talos_squat_pads.toml` (the pads start released) solved by `backend`: the tests
/// cover the condensed dense and the clarabel paths with the same program.
fn squat_program(backend: Backend) -> Program {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/talos_squat_pads.toml");
    let mut sources = SourceMap::new();
    let (mut p, _) =
        compile_file(path, &mut sources).unwrap_or_else(|d| panic!("{}", d.render(&sources)));
    p.solver.backend = backend;
    p
}

fn squat_state(model: &Model) -> (Vec<f64>, Vec<f64>) {
    let mut q = Robot::Talos.standing(model);
    for (j, x) in [("3", -1.12), ("4", 2.3), ("5", -1.18)] {
        for side in ["left", "right"] {
            let k = model.joint_index(&format!("leg_{side}_{j}_joint")).unwrap();
            q[model.joint_q_index(k)] = x;
        }
    }
    let mut rng = Lcg(3);
    let v = (0..model.nv()).map(|_| 0.05 * rng.next()).collect();
    (q, v)
}

#[test]
fn controller_applies_self_contact_wrenches_equal_and_opposite() {
    for backend in [Backend::Dense, Backend::Clarabel] {
        let p = squat_program(backend);
        let model = &p.model;
        let (nv, nj, bnv) = (model.nv(), model.nj(), model.base_nv());
        let (q, v) = squat_state(model);
        let mut c = Controller::new(&p).unwrap();
        // Every contact active: the feet from the start, the pads activated as a scenario does.
        for ct in &p.contacts {
            c.set_contact_active(c.contact(&ct.name).unwrap(), true)
                .unwrap();
        }
        let mut cmd = c.command();
        let info = c
            .step(&q, &v, &mut cmd)
            .unwrap_or_else(|e| panic!("{backend:?}: {}", c.describe(&e)));
        assert!(info.worst_violation <= HARD_TOLERANCE);
        let data = c.data();
        // M v̇ + n = Sᵀ τ + Σ J_cᵀ G w, a self-contact's G w acting on a and −G w on b.
        let mut rhs = vec![0.0; nv];
        rhs[bnv..bnv + nj].copy_from_slice(cmd.tau());
        let mut rhs_wrong = rhs.clone();
        let mut jac = vec![0.0; 6 * nv];
        let mut pad_force = 0.0_f64;
        for ct in &p.contacts {
            let h = c.contact(&ct.name).unwrap();
            let w = c.contact_wrench(h, &cmd);
            dynamics::frame_jacobian(model, data, ct.frame, Reference::Local, &mut jac);
            for col in 0..nv {
                let g: f64 = (0..6).map(|r| jac[6 * col + r] * w[r]).sum();
                rhs[col] += g;
                rhs_wrong[col] += g;
            }
            if let Some(other) = ct.other_frame {
                let b = model.frames[other].body;
                let x = dynamics::frame_placement(model, data, ct.frame);
                dynamics::point_jacobian(model, data, b, &x, Reference::Local, &mut jac);
                for col in 0..nv {
                    let g: f64 = (0..6).map(|r| jac[6 * col + r] * w[r]).sum();
                    rhs[col] -= g;
                    rhs_wrong[col] += g;
                }
                let n = ct.normal.unwrap();
                pad_force = pad_force.max(n.dot(&V3::new(w[0], w[1], w[2])));
            }
        }
        let mut worst = 0.0_f64;
        let mut worst_wrong = 0.0_f64;
        for r in 0..nv {
            let lhs: f64 =
                (0..nv).map(|k| data.m(r, k) * cmd.vdot()[k]).sum::<f64>() + data.nonlinear[r];
            worst = worst.max((lhs - rhs[r]).abs());
            worst_wrong = worst_wrong.max((lhs - rhs_wrong[r]).abs());
        }
        assert!(
            pad_force > 50.0,
            "{backend:?}: the pads carry {pad_force} N"
        );
        assert!(worst < 1e-5, "{backend:?}: dynamics residual {worst}");
        assert!(
            worst_wrong > 10.0,
            "{backend:?}: same-sign residual only {worst_wrong}"
        );
        // The knee does not accelerate against the pads: J_path·(J_rel v̇ + J̇_rel v) = 0.
        for ct in p.contacts.iter().filter(|c| c.other_frame.is_some()) {
            let b = model.frames[ct.other_frame.unwrap()].body;
            dynamics::relative_jacobian(model, data, ct.frame, b, Reference::Local, &mut jac);
            let d = dynamics::relative_drift(model, data, ct.frame, b, Reference::Local);
            let knee = (0..nv).rev().find(|&col| jac[6 * col] != 0.0).unwrap();
            let acc: f64 = (0..3)
                .map(|r| {
                    jac[6 * knee + r]
                        * ((0..nv).map(|k| jac[6 * k + r] * cmd.vdot()[k]).sum::<f64>() + d.lin[r])
                })
                .sum();
            assert!(acc.abs() < 1e-6, "{backend:?}: {}", acc);
        }
    }
}

#[test]
fn released_self_contacts_carry_nothing_and_nullspace_refuses_them() {
    let mut p = squat_program(Backend::Dense);
    // The task file starts with the feet active and the pads released.
    assert!(p
        .contacts
        .iter()
        .all(|c| c.active == c.other_frame.is_none()));
    let (q, v) = squat_state(&p.model);
    let mut c = Controller::new(&p).unwrap();
    let mut cmd = c.command();
    c.step(&q, &v, &mut cmd).unwrap();
    for name in ["left_thigh_on_calf", "right_thigh_on_calf"] {
        let w = c.contact_wrench(c.contact(name).unwrap(), &cmd);
        assert!(w.iter().all(|x| x.abs() < 1e-9), "{name}: {w:?}");
    }
    p.formulation = Formulation::Nullspace;
    match Controller::new(&p) {
        Err(ProgramError::Unsupported(s)) => assert!(s.contains("nullspace"), "{s}"),
        other => panic!("expected a refusal, got {:?}", other.err()),
    }
}

#[test]
fn contact_position_places_the_contact_frame_on_its_link() {
    let p = squat_program(Backend::Dense);
    let m = &p.model;
    for (name, link) in [
        ("left_thigh_on_calf", "leg_left_3_link"),
        ("right_thigh_on_calf", "leg_right_3_link"),
    ] {
        let c = p.contacts.iter().find(|c| c.name == name).unwrap();
        let f = &m.frames[c.frame];
        let l = &m.frames[m.frame_index(link).unwrap()];
        assert_eq!(f.body, l.body, "{name}");
        // The contact frame is the link frame translated by `position` (same axes).
        let rel = l.placement.inverse().compose(&f.placement);
        assert!(
            (rel.trans - V3::new(-0.081697, 0.0, -0.197447)).norm() < 1e-12,
            "{name}"
        );
        assert!((rel.rot - M3::identity()).norm() < 1e-12, "{name}");
        let other = m.frames[c.other_frame.unwrap()].body;
        assert_eq!(m.bodies[other].name, link.replace("_3_", "_4_"));
    }
}
