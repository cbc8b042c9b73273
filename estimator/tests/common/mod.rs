//! Helpers of the estimator tests: programs compiled from `examples/`, a seeded Gaussian source,
//! and a synthetic, physically consistent standing trajectory of TALOS (feet fixed in the world,
//! base moving and rotating, legs solved by Newton on the foot Jacobians, IMU exact).
#![allow(dead_code)]
#![allow(clippy::needless_range_loop)]

/// The runtime's counting allocator.
#[allow(unused_imports)] // not every test binary counts allocations
pub use wbc_runtime::alloc_count as alloc;

use nalgebra::{DMatrix, DVector};
use rand::rngs::StdRng;
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use wbc_compiler::robots::Robot;
use wbc_runtime::dynamics::{self, Data, Reference};
use wbc_runtime::model::Model;
use wbc_runtime::program::Program;
use wbc_runtime::spatial::{log3, Se3, M3, V3};

/// The program compiled from `examples/<name>.toml` of the repository.
pub fn compile_example(name: &str) -> Program {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../examples")
        .join(format!("{name}.toml"));
    let mut sources = wbc_spec::SourceMap::new();
    match wbc_compiler::compile_file(&path, &mut sources) {
        Ok((program, _warnings)) => program,
        Err(diagnostics) => panic!(
            "examples/{name}.toml does not compile:\n{}",
            diagnostics.render(&sources)
        ),
    }
}

/// The contact frames of a program (the feet of the balance examples).
pub fn feet(program: &Program) -> Vec<usize> {
    program.contacts.iter().map(|c| c.frame).collect()
}

/// Seeded standard normal samples.
pub struct Gauss {
    rng: StdRng,
}
impl Gauss {
    pub fn new(seed: u64) -> Gauss {
        Gauss {
            rng: StdRng::seed_from_u64(seed),
        }
    }
    pub fn sample(&mut self) -> f64 {
        StandardNormal.sample(&mut self.rng)
    }
}

/// `Rz(ψ) Ry(θ) Rx(φ)`.
pub fn rot_zyx(psi: f64, theta: f64, phi: f64) -> M3 {
    let rz = nalgebra::Rotation3::from_axis_angle(&V3::z_axis(), psi);
    let ry = nalgebra::Rotation3::from_axis_angle(&V3::y_axis(), theta);
    let rx = nalgebra::Rotation3::from_axis_angle(&V3::x_axis(), phi);
    *(rz * ry * rx).matrix()
}

/// True base motion at one instant.
#[derive(Clone, Copy, Debug)]
pub struct BaseSample {
    pub rot: M3,
    pub pos: V3,
    /// World velocity and acceleration of the base origin.
    pub vel: V3,
    pub acc: V3,
    /// Body-frame angular velocity.
    pub omega: V3,
}

/// A smooth base motion around `(r0, R0)`: each coordinate a sinusoid; position amplitudes in m,
/// Euler (ZYX) amplitudes in rad.
#[derive(Clone, Debug)]
pub struct BaseMotion {
    pub r0: V3,
    pub rot0: M3,
    pub pos_amp: [f64; 3],
    pub pos_freq: [f64; 3],
    pub ang_amp: [f64; 3], // roll, pitch, yaw
    pub ang_freq: [f64; 3],
}

fn sinusoid(a: f64, f: f64, t: f64) -> (f64, f64, f64) {
    let w = std::f64::consts::TAU * f;
    let (s, c) = (w * t).sin_cos();
    (a * s, a * w * c, -a * w * w * s)
}

impl BaseMotion {
    pub fn sample(&self, t: f64) -> BaseSample {
        let mut pos = self.r0;
        let mut vel = V3::zeros();
        let mut acc = V3::zeros();
        for k in 0..3 {
            let (x, xd, xdd) = sinusoid(self.pos_amp[k], self.pos_freq[k], t);
            pos[k] += x;
            vel[k] = xd;
            acc[k] = xdd;
        }
        let (phi, phid, _) = sinusoid(self.ang_amp[0], self.ang_freq[0], t);
        let (th, thd, _) = sinusoid(self.ang_amp[1], self.ang_freq[1], t);
        let (psi, psid, _) = sinusoid(self.ang_amp[2], self.ang_freq[2], t);
        // Body angular velocity of Rz(ψ) Ry(θ) Rx(φ); R0 is constant and does not change it.
        let omega = V3::new(
            phid - psid * th.sin(),
            thd * phi.cos() + psid * th.cos() * phi.sin(),
            -thd * phi.sin() + psid * th.cos() * phi.cos(),
        );
        BaseSample {
            rot: self.rot0 * rot_zyx(psi, th, phi),
            pos,
            vel,
            acc,
            omega,
        }
    }
}

/// Indices (into the model's joints) of the joints between frame `frame` and the root, root
/// first.
pub fn chain_joints(model: &Model, frame: usize) -> Vec<usize> {
    let mut out = Vec::new();
    let mut b = model.frames[frame].body;
    while b != 0 {
        out.push(b - 1);
        b = model.bodies[b].parent.unwrap_or(0);
    }
    out.reverse();
    out
}

/// Solves the leg joints of `q` (base pose given) so that each foot frame reaches its world
/// placement `targets[i]`: Newton on the 6×nk frame Jacobian (least squares). Returns the
/// largest final 6-D error.
pub fn solve_legs(
    model: &Model,
    data: &mut Data,
    feet: &[usize],
    targets: &[Se3],
    q: &mut [f64],
) -> f64 {
    let nv = model.nv();
    let mut jac = vec![0.0; 6 * nv];
    let mut worst: f64 = 0.0;
    for (&f, target) in feet.iter().zip(targets) {
        let joints = chain_joints(model, f);
        let mut err_norm = f64::INFINITY;
        for _ in 0..20 {
            dynamics::forward_placements(model, data, q);
            let x = dynamics::frame_placement(model, data, f);
            let dp = target.trans - x.trans;
            let dr = log3(&(target.rot * x.rot.transpose()));
            err_norm = dp.norm() + dr.norm();
            if err_norm < 1e-13 {
                break;
            }
            dynamics::frame_jacobian(model, data, f, Reference::WorldAligned, &mut jac);
            let nk = joints.len();
            let mut a = DMatrix::zeros(6, nk);
            for (c, &k) in joints.iter().enumerate() {
                let col = model.joint_v_index(k);
                for r in 0..6 {
                    a[(r, c)] = jac[6 * col + r];
                }
            }
            let e = DVector::from_iterator(6, dp.iter().chain(dr.iter()).copied());
            let dq = a.svd(true, true).solve(&e, 1e-12).expect("svd");
            for (c, &k) in joints.iter().enumerate() {
                q[model.joint_q_index(k)] += dq[c];
            }
        }
        worst = worst.max(err_norm);
    }
    worst
}

/// A robot standing (TALOS: `examples/talos_balance.toml`) with its base on a [`BaseMotion`]
/// and the feet fixed where they stand: the true states and the exact sensor readings, sample
/// by sample.
pub struct Trajectory {
    pub model: Model,
    pub feet: Vec<usize>,
    pub motion: BaseMotion,
    data: Data,
    targets: Vec<Se3>,
    pub q: Vec<f64>,
    q_prev: Vec<f64>,
    pub v: Vec<f64>,
    pub base: BaseSample,
}

impl Trajectory {
    /// Starts at `t = 0`; `amp` scales the default motion (1: 2–3 cm, 3–5°).
    pub fn talos(amp: f64) -> Trajectory {
        Trajectory::new(Robot::Talos, "talos_balance", amp)
    }

    /// [`Trajectory::talos`] for any robot standing with the contacts of `example`.
    pub fn new(robot: Robot, example: &str, amp: f64) -> Trajectory {
        let program = compile_example(example);
        let model = program.model.clone();
        let feet = feet(&program);
        let q0 = robot.standing(&model);
        let data = Data::new(&model);
        let targets: Vec<Se3> = feet
            .iter()
            .map(|&f| model.frame_placement_at(&q0, f))
            .collect();
        let uq = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
            q0[6], q0[3], q0[4], q0[5],
        ));
        let motion = BaseMotion {
            r0: V3::new(q0[0], q0[1], q0[2]),
            rot0: *uq.to_rotation_matrix().matrix(),
            pos_amp: [0.02 * amp, 0.03 * amp, 0.02 * amp],
            pos_freq: [0.5, 0.3, 0.7],
            ang_amp: [
                3f64.to_radians() * amp,
                4f64.to_radians() * amp,
                5f64.to_radians() * amp,
            ],
            ang_freq: [0.4, 0.6, 0.25],
        };
        let mut tr = Trajectory {
            v: vec![0.0; model.nv()],
            q_prev: q0.clone(),
            q: q0,
            base: motion.sample(0.0),
            model,
            feet,
            motion,
            data,
            targets,
        };
        tr.set_time(0.0, None);
        tr
    }

    /// Moves to time `t`; joint rates by the backward difference over `dt` (zero without one).
    pub fn set_time(&mut self, t: f64, dt: Option<f64>) {
        self.q_prev.copy_from_slice(&self.q);
        let b = self.motion.sample(t);
        let x = Se3::new(b.rot, b.pos);
        let uq = x.quaternion();
        self.q[..3].copy_from_slice(b.pos.as_slice());
        self.q[3..7].copy_from_slice(&[uq.i, uq.j, uq.k, uq.w]);
        let err = solve_legs(
            &self.model,
            &mut self.data,
            &self.feet,
            &self.targets,
            &mut self.q,
        );
        assert!(err < 1e-9, "leg IK did not converge: {err}");
        let vb = b.rot.transpose() * b.vel;
        self.v[..3].copy_from_slice(vb.as_slice());
        self.v[3..6].copy_from_slice(b.omega.as_slice());
        for k in 0..self.model.nj() {
            let (iq, iv) = (self.model.joint_q_index(k), self.model.joint_v_index(k));
            self.v[iv] = dt.map_or(0.0, |dt| (self.q[iq] - self.q_prev[iq]) / dt);
        }
        self.base = b;
    }

    /// Exact gyro and accelerometer readings (IMU at the base origin, base axes).
    pub fn imu(&self) -> ([f64; 3], [f64; 3]) {
        self.imu_of(&self.base)
    }

    /// Exact IMU readings at time `t` (the state is not moved).
    pub fn imu_at(&self, t: f64) -> ([f64; 3], [f64; 3]) {
        self.imu_of(&self.motion.sample(t))
    }

    fn imu_of(&self, b: &BaseSample) -> ([f64; 3], [f64; 3]) {
        let f = b.rot.transpose() * (b.acc - self.model.gravity);
        ([b.omega.x, b.omega.y, b.omega.z], [f.x, f.y, f.z])
    }
}

/// Encoder reading with `bits` per turn.
pub fn quantise(x: f64, bits: u32) -> f64 {
    let step = std::f64::consts::TAU / f64::from(1u32 << bits);
    (x / step).round() * step
}

/// Rotation of the base quaternion of `q`.
pub fn base_rot(q: &[f64]) -> M3 {
    let uq = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
        q[6], q[3], q[4], q[5],
    ));
    *uq.to_rotation_matrix().matrix()
}
