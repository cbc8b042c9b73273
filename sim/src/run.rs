//! The closed loop: MuJoCo state → our `(q, v)` → [`Controller::step`] → joint torques →
//! `ctrl` → `mj_step` (as many substeps as fit in the controller period), recording every tick.
//!
//! Per tick the [`Recording`] holds the time, the CoM and its reference, per contact the
//! controller's wrench and MuJoCo's measured force, centre of pressure, margin to the sole edge,
//! friction use and slip, the joint torques, the controller's wall-clock time, failures, the base
//! height and floor contacts of non-foot geoms.

use std::time::Instant;

use mujoco_rs::prelude::*;
use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use wbc_runtime::controller::{
    ContactHandle, Controller, Orientation, Pose, Position, Target, TaskHandle,
};
use wbc_runtime::dynamics::{compute_all, frame_placement, Data};
use wbc_runtime::program::{Program, TaskKind};
use wbc_runtime::spatial::{Se3, V3};
use wbc_runtime::thermal::{MotorThermal, ThermalModel};

use wbc_gait::footsteps::{Footstep, Pose2, Side};
use wbc_gait::pattern::PhaseKind;

use crate::convention::Convention;
use crate::scenario::{Push, Reference, Scenario, ScenarioError};
use crate::scene::{build_scene_with, polygon_margin, Scene};
use wbc_gait::walker::{FootMeasure, Landing, WalkTick, Walker};

/// Measured normal force below which a foot's CoP and friction use are not evaluated (N).
pub const FORCE_FLOOR: f64 = 10.0;

/// One contact at one tick.
#[derive(Clone, Debug, Default)]
pub struct FootSample {
    /// Active in the controller.
    pub active: bool,
    /// Controller wrench `(f, n)` in the contact frame.
    pub planned: [f64; 6],
    /// MuJoCo's net contact force on the foot, world axes (N).
    pub measured: [f64; 3],
    /// Measured normal force (along the sole normal, N).
    pub normal: f64,
    /// Measured CoP in the sole frame (x, y); NaN without force.
    pub cop: [f64; 2],
    /// Measured CoP in the world (x, y); NaN without force.
    pub cop_world: [f64; 2],
    /// Signed distance of the measured CoP to the sole edge (m, > 0 inside); NaN without force.
    pub cop_margin: f64,
    /// Measured `|f_t| / (μ f_n)` with the controller's μ; NaN without force.
    pub friction_use: f64,
    /// Horizontal displacement of the sole frame since the contact became active (m).
    pub slip: f64,
    /// MuJoCo reports floor contacts on this foot.
    pub touching: bool,
    /// Sole frame origin, world (m).
    pub sole: [f64; 3],
    /// Sole frame yaw, world (rad).
    pub yaw: f64,
    /// Angle between the contact normal (sole frame z) and world z (rad).
    pub tilt: f64,
}

/// One control tick.
#[derive(Clone, Debug, Default)]
pub struct Sample {
    /// Time (s).
    pub t: f64,
    /// CoM at the tick's state (m).
    pub com: [f64; 3],
    /// CoM reference of the tick (m).
    pub com_ref: [f64; 3],
    /// Per contact (program order).
    pub feet: Vec<FootSample>,
    /// Commanded joint torques (our joint order).
    pub tau: Vec<f64>,
    /// Wall-clock time of `Controller::step` (s).
    pub solve: f64,
    /// CPU time of the calling thread during `Controller::step` (s): the wall-clock time less
    /// preemption by other processes; NaN where unavailable.
    pub solve_cpu: f64,
    /// The tick failed (the safe command was applied).
    pub failed: bool,
    /// QP iterations of the tick (all levels; 0 when it failed).
    pub iterations: usize,
    /// Base (root body) height (m).
    pub base_height: f64,
    /// A non-foot geom touches the floor.
    pub non_foot_contact: bool,
    /// Position error of the swing-foot frame task (m); NaN without one.
    pub swing_error: f64,
    /// Error of the program's first `relative_pose` task at the tick's state: position (m) and
    /// orientation (rad), in its reference frame; NaN without one.
    pub relative_pose_error: [f64; 2],
    /// Measured CoP of all feet together, world (x, y); NaN without force.
    pub cop_total: [f64; 2],
    /// Signed distance of `cop_total` to the edge of the support polygon (the convex hull of
    /// the soles that carry more than [`FORCE_FLOOR`]; m, > 0 inside); NaN without force.
    pub support_margin: f64,
    /// The walker's references (walks only).
    pub walk: Option<WalkTick>,
    /// Core temperature (°C) per joint of [`ThermalRecord::joints`], integrated by the simulator
    /// from the torques MuJoCo applied; empty without thermal data.
    pub core_temp: Vec<f64>,
    /// Joint torques MuJoCo applied in the tick's last substep (our joint order, N m).
    pub applied: Vec<f64>,
    /// A robot geom other than a `[table]` pad touches the table.
    pub table_contact: bool,
}

/// The simulator's own thermal model: the program's motor model integrated every MuJoCo step
/// from the actuator forces actually applied (after clamping), not the controller's torques.
#[derive(Clone, Debug)]
pub struct ThermalRecord {
    /// Joints with motor data (our joint order).
    pub joints: Vec<usize>,
    /// Maximum core temperature per recorded joint (°C).
    pub t_max: Vec<f64>,
    /// Maximum continuous torque per recorded joint (N m).
    pub tau_mct: Vec<f64>,
    /// Motor data per recorded joint.
    pub motors: Vec<MotorThermal>,
    /// Core and housing temperatures `[T1, T2]` (°C) per recorded joint at the end of the run.
    pub final_state: Vec<[f64; 2]>,
}

/// The `[table]` contacts of a run.
#[derive(Clone, Debug)]
pub struct TableRecord {
    /// Per contact (program order): it rests on the table.
    pub contacts: Vec<bool>,
    /// Per contact: scenario time from which it counts as pressed (the end of its last `fmin`
    /// ramp, else its activation; `+∞` if never activated). Normal-force and friction metrics
    /// start there; slip starts at the activation.
    pub pressed: Vec<f64>,
    /// Height of the table top (m).
    pub top: f64,
    /// The first robot geom other than a pad that touched the table: time (s) and its body.
    pub first_intrusion: Option<(f64, String)>,
}

/// What a walk planned and where its feet landed.
#[derive(Clone, Debug)]
pub struct WalkRecord {
    /// Initial sole placements `[left, right]`.
    pub start_feet: [Pose2; 2],
    /// Planned footsteps, in order.
    pub footsteps: Vec<Footstep>,
    /// Landings, in order.
    pub landings: Vec<Landing>,
    /// Scenario time of the pattern's start and end (s).
    pub span: (f64, f64),
    /// Single-support intervals (scenario time, s) with the swinging foot.
    pub swings: Vec<(f64, f64, Side)>,
}

/// Everything a run produced.
#[derive(Clone, Debug)]
pub struct Recording {
    /// Scenario name.
    pub scenario: String,
    /// Robot name.
    pub robot: String,
    /// Program summary (contacts, cone, backend).
    pub program: String,
    /// Contact names.
    pub feet: Vec<String>,
    /// Sole polygons in the sole frames.
    pub polygons: Vec<Vec<[f64; 2]>>,
    /// Sole frame placements at start (world): rotation and origin, for plots.
    pub sole_start: Vec<(Matrix3<f64>, Vector3<f64>)>,
    /// Controller μ per contact.
    pub mu: Vec<f64>,
    /// Joint names.
    pub joints: Vec<String>,
    /// Torque limit per joint (N m).
    pub torque_limit: Vec<f64>,
    /// Controller period (s).
    pub dt: f64,
    /// MuJoCo substeps per tick.
    pub substeps: usize,
    /// Robot weight (N).
    pub weight: f64,
    /// The ticks.
    pub samples: Vec<Sample>,
    /// Failed ticks: time and description.
    pub failures: Vec<(f64, String)>,
    /// Fall: time and reason.
    pub fall: Option<(f64, String)>,
    /// Time of the last waypoint of the swing-foot reference (s), if any.
    pub swing_settled: Option<f64>,
    /// Notes on the MuJoCo soles.
    pub sole_notes: Vec<String>,
    /// Contact settling time excluded from the force metrics (s).
    pub settle: f64,
    /// The walk, if the scenario has one.
    pub walk: Option<WalkRecord>,
    /// The simulator's thermal model, if the program has thermal data.
    pub thermal: Option<ThermalRecord>,
    /// `[handover]`: switch time (s) and the second program's summary.
    pub handover: Option<(f64, String)>,
    /// Per contact: a `between` contact (its sample holds the pad pair's force; the sole
    /// metrics skip it).
    pub self_contacts: Vec<bool>,
    /// The `[table]` contacts, if the scenario has a table.
    pub table: Option<TableRecord>,
}

/// Why a run could not start.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The scenario does not fit the program.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The MuJoCo model could not be built.
    #[error(transparent)]
    Load(#[from] crate::load::LoadError),
    /// Our model and MuJoCo's do not match.
    #[error(transparent)]
    Match(#[from] crate::convention::MatchError),
    /// The controller refused the program.
    #[error("controller: {0}")]
    Program(String),
}

/// A reference plan of one task, evaluated per tick.
struct Plan {
    handle: TaskHandle,
    /// Position reference length (3, or 7 for a frame).
    len: usize,
    /// Task dimension (3 or 6).
    dim: usize,
    /// Initial position reference.
    base: Vec<f64>,
    kind: PlanKind,
    is_com: bool,
}

enum PlanKind {
    Sinusoid {
        amp: [f64; 3],
        freq: f64,
        start: f64,
        ramp: f64,
    },
    /// `(t, position)` knots; minimum-jerk between them.
    Knots(Vec<(f64, [f64; 3])>),
    /// `(t, orientation)` knots of an orientation task; minimum-jerk rotation about the fixed
    /// axis of each segment (world axes).
    Rotations(Vec<(f64, UnitQuaternion<f64>)>),
}

/// Quintic smoothstep `s(u)` and its first two derivatives in `u`.
fn smoothstep(u: f64) -> (f64, f64, f64) {
    if u <= 0.0 {
        return (0.0, 0.0, 0.0);
    }
    if u >= 1.0 {
        return (1.0, 0.0, 0.0);
    }
    let (u2, u3) = (u * u, u * u * u);
    (
        10.0 * u3 - 15.0 * u3 * u + 6.0 * u3 * u2,
        30.0 * u2 - 60.0 * u3 + 30.0 * u2 * u2,
        60.0 * u - 180.0 * u2 + 120.0 * u3,
    )
}

impl Plan {
    /// Offset `(p, v, a)` from the base position at time `t` (3 axes).
    fn offset(&self, t: f64) -> ([f64; 3], [f64; 3], [f64; 3]) {
        let mut p = [0.0; 3];
        let mut v = [0.0; 3];
        let mut a = [0.0; 3];
        match &self.kind {
            PlanKind::Sinusoid {
                amp,
                freq,
                start,
                ramp,
            } => {
                if t < *start {
                    return (p, v, a);
                }
                let w = 2.0 * std::f64::consts::PI * freq;
                let tau = t - start;
                let (e, de, dde) = if *ramp > 0.0 {
                    let (s, ds, dds) = smoothstep(tau / ramp);
                    (s, ds / ramp, dds / (ramp * ramp))
                } else {
                    (1.0, 0.0, 0.0)
                };
                let (s, c) = (w * tau).sin_cos();
                for k in 0..3 {
                    p[k] = amp[k] * e * s;
                    v[k] = amp[k] * (de * s + e * w * c);
                    a[k] = amp[k] * (dde * s + 2.0 * de * w * c - e * w * w * s);
                }
            }
            PlanKind::Rotations(_) => {}
            PlanKind::Knots(knots) => {
                let base = [self.base[0], self.base[1], self.base[2]];
                let rel = |x: &[f64; 3]| [x[0] - base[0], x[1] - base[1], x[2] - base[2]];
                if knots.is_empty() {
                    return (p, v, a);
                }
                if t <= knots[0].0 {
                    return (rel(&knots[0].1), v, a);
                }
                let last = knots[knots.len() - 1];
                if t >= last.0 {
                    return (rel(&last.1), v, a);
                }
                let i = knots.iter().rposition(|k| k.0 <= t).unwrap_or(0);
                let (t0, x0) = knots[i];
                let (t1, x1) = knots[i + 1];
                let d = t1 - t0;
                let (s, ds, dds) = smoothstep((t - t0) / d);
                for k in 0..3 {
                    let delta = x1[k] - x0[k];
                    p[k] = x0[k] - base[k] + delta * s;
                    v[k] = delta * ds / d;
                    a[k] = delta * dds / (d * d);
                }
            }
        }
        (p, v, a)
    }

    /// Orientation, angular velocity and acceleration (world axes) of a rotation plan at `t`.
    fn rotation(knots: &[(f64, UnitQuaternion<f64>)], t: f64) -> (UnitQuaternion<f64>, V3, V3) {
        let zero = V3::zeros();
        let (first, last) = (knots[0], knots[knots.len() - 1]);
        if t <= first.0 {
            return (first.1, zero, zero);
        }
        if t >= last.0 {
            return (last.1, zero, zero);
        }
        let i = knots.iter().rposition(|k| k.0 <= t).unwrap_or(0);
        let ((t0, q0), (t1, q1)) = (knots[i], knots[i + 1]);
        let d = t1 - t0;
        // q1 = exp(r) q0 with r in world axes.
        let r = (q1 * q0.inverse()).scaled_axis();
        let (s, ds, dds) = smoothstep((t - t0) / d);
        (
            UnitQuaternion::from_scaled_axis(r * s) * q0,
            r * (ds / d),
            r * (dds / (d * d)),
        )
    }

    fn apply(&self, c: &mut Controller, t: f64, pos: &mut [f64], vel: &mut [f64], acc: &mut [f64]) {
        if let PlanKind::Rotations(knots) = &self.kind {
            let (q, w, a) = Self::rotation(knots, t);
            pos[..4].copy_from_slice(&[q.i, q.j, q.k, q.w]);
            vel[..3].copy_from_slice(w.as_slice());
            acc[..3].copy_from_slice(a.as_slice());
            let o = Orientation::from_xyzw([q.i, q.j, q.k, q.w]).expect("unit quaternion");
            c.set_reference(self.handle, Target::Orientation(o), &vel[..3], &acc[..3])
                .expect("an orientation reference of the task's size");
            return;
        }
        let (p, v, a) = self.offset(t);
        pos[..self.len].copy_from_slice(&self.base);
        vel[..self.dim].fill(0.0);
        acc[..self.dim].fill(0.0);
        for (x, d) in pos.iter_mut().zip(&p) {
            *x += d;
        }
        vel[..3].copy_from_slice(&v);
        acc[..3].copy_from_slice(&a);
        let p = &pos[..self.len];
        let target = match Pose::from_slice(p) {
            Some(pose) if self.len == 7 => Target::Pose(pose),
            _ => Target::Position(Position::from_slice(p).expect("a 3D reference")),
        };
        c.set_reference(self.handle, target, &vel[..self.dim], &acc[..self.dim])
            .expect("a reference of the task's kind and size");
    }
}

fn plans(
    references: &[Reference],
    program: &Program,
    controller: &Controller,
    data: &Data,
) -> Result<Vec<Plan>, ScenarioError> {
    let model = &program.model;
    let contact_xy = |name: &str| {
        let c = program.contacts.iter().find(|c| c.name == name)?;
        let x = frame_placement(model, data, c.frame);
        Some([x.trans.x, x.trans.y])
    };
    let mut out = Vec::new();
    for r in references {
        let tp = program
            .tasks
            .iter()
            .find(|t| t.name == r.task)
            .ok_or_else(|| ScenarioError::Invalid(format!("unknown task `{}`", r.task)))?;
        let handle = controller.task(&r.task).expect("task exists");
        let (base, len, dim, is_com) = match &tp.kind {
            TaskKind::Com => (data.com.as_slice().to_vec(), 3, 3, true),
            TaskKind::Position { frame } => {
                let x = frame_placement(model, data, *frame);
                (x.trans.as_slice().to_vec(), 3, 3, false)
            }
            TaskKind::Frame { frame } => {
                let x = frame_placement(model, data, *frame);
                let q = x.quaternion();
                let mut b = x.trans.as_slice().to_vec();
                b.extend([q.i, q.j, q.k, q.w]);
                (b, 7, 6, false)
            }
            TaskKind::Orientation { frame } => {
                let x = frame_placement(model, data, *frame);
                let q0 = x.quaternion();
                if r.sinusoid.is_some() {
                    return Err(ScenarioError::Invalid(format!(
                        "reference of orientation task `{}`: give waypoints with `rpy`, not a \
                         sinusoid",
                        r.task
                    )));
                }
                let mut knots = Vec::new();
                let mut prev = q0;
                for w in &r.waypoints {
                    if w.at.is_some() || w.over.is_some() || w.offset != [0.0; 3] {
                        return Err(ScenarioError::Invalid(format!(
                            "reference of orientation task `{}`: waypoint at {} s has a position \
                             (`at`, `over`, `offset`); give `rpy`",
                            r.task, w.t
                        )));
                    }
                    if let Some([roll, pitch, yaw]) = w.rpy {
                        prev = UnitQuaternion::from_euler_angles(roll, pitch, yaw);
                    }
                    knots.push((w.t, prev));
                }
                knots.sort_by(|a, b| a.0.total_cmp(&b.0));
                out.push(Plan {
                    handle,
                    len: 4,
                    dim: 3,
                    base: vec![q0.i, q0.j, q0.k, q0.w],
                    kind: PlanKind::Rotations(knots),
                    is_com: false,
                });
                continue;
            }
            other => {
                return Err(ScenarioError::Invalid(format!(
                    "task `{}` ({other:?}): references are supported for com, position, frame \
                     and orientation tasks",
                    r.task
                )))
            }
        };
        if let Some(w) = r.waypoints.iter().find(|w| w.rpy.is_some()) {
            return Err(ScenarioError::Invalid(format!(
                "reference of `{}`: waypoint at {} s has `rpy`, which only orientation tasks take",
                r.task, w.t
            )));
        }
        let kind = if let Some(s) = &r.sinusoid {
            PlanKind::Sinusoid {
                amp: s.amplitude,
                freq: s.frequency,
                start: s.start,
                ramp: s.ramp,
            }
        } else {
            let mut knots = Vec::new();
            for w in &r.waypoints {
                let mut p = w.at.unwrap_or([base[0], base[1], base[2]]);
                if let Some(c) = &w.over {
                    let xy = contact_xy(c)
                        .ok_or_else(|| ScenarioError::Invalid(format!("unknown contact `{c}`")))?;
                    for k in 0..2 {
                        p[k] += w.fraction * (xy[k] - p[k]);
                    }
                }
                for (x, o) in p.iter_mut().zip(&w.offset) {
                    *x += o;
                }
                knots.push((w.t, p));
            }
            knots.sort_by(|a, b| a.0.total_cmp(&b.0));
            PlanKind::Knots(knots)
        };
        out.push(Plan {
            handle,
            len,
            dim,
            base,
            kind,
            is_com,
        });
    }
    Ok(out)
}

/// Pushes active at time `t`: force per MuJoCo body.
fn push_force(pushes: &[(usize, Push)], t: f64, body: usize) -> [f64; 3] {
    let mut f = [0.0; 3];
    for (b, p) in pushes {
        if *b == body && t >= p.start && t < p.start + p.duration {
            for (x, y) in f.iter_mut().zip(&p.force) {
                *x += y;
            }
        }
    }
    f
}

/// Runs `scenario` with `program` (built from the scenario or compiled from its spec).
pub fn run(scenario: &Scenario, program: &Program) -> Result<Recording, RunError> {
    run_with_pushes(scenario, program, &scenario.push)
}

/// Same as [`run`] with these pushes instead of the scenario's.
pub fn run_with_pushes(
    scenario: &Scenario,
    program: &Program,
    pushes: &[Push],
) -> Result<Recording, RunError> {
    scenario.check(program)?;
    let robot = scenario.robot()?;
    let urdf = robot.urdf();
    let scene: Scene = build_scene_with(&urdf, program, &scenario.sim, scenario.table.as_ref())?;
    let mj = &scene.model;
    let model = &program.model;
    let conv = Convention::new(model, mj)?;
    let mut controller = Controller::new(program).map_err(|e| RunError::Program(e.to_string()))?;
    // The judged temperatures: our own copy of the motor model, stepped at the MuJoCo timestep
    // from the applied actuator forces.
    let mut heat = match &program.thermal {
        Some(th) => Some(
            ThermalModel::new(th, scenario.sim.timestep)
                .map_err(|e| RunError::Program(e.to_string()))?,
        ),
        None => None,
    };
    let mut cmd = controller.command();
    let (nq, nv, nj) = (model.nq(), model.nv(), model.nj());

    // Initial state: the robot's standing configuration, at rest.
    let q0 = robot.standing(model);
    let mut data0 = Data::new(model);
    compute_all(model, &mut data0, &q0, &vec![0.0; nv]);
    let mut plans = plans(&scenario.reference, program, &controller, &data0)?;
    let mut walker = match &scenario.walk {
        Some(w) => {
            let walker = Walker::new(w, program, &controller, &data0)
                .map_err(crate::scenario::walk_error)?;
            if scenario.duration + 1e-9 < walker.end() {
                return Err(ScenarioError::Invalid(format!(
                    "`duration` = {} s ends before the walk does ({:.3} s: [walk] start {} s + \
                     pattern {:.3} s)",
                    scenario.duration,
                    walker.end(),
                    walker.start,
                    walker.pattern.duration()
                ))
                .into());
            }
            Some(walker)
        }
        None => None,
    };

    let mut data = MjData::new(mj);
    {
        let mut qpos = vec![0.0; nq];
        conv.qpos_from_q(&q0, &mut qpos);
        data.qpos_mut().copy_from_slice(&qpos);
        data.qvel_mut().fill(0.0);
    }
    data.forward();
    let root = (1..mj.ffi().nbody as usize)
        .find(|&b| mj.body_parentid()[b] == 0)
        .expect("a root body");
    let pushes: Vec<(usize, Push)> = pushes
        .iter()
        .map(|p| {
            let b = match &p.body {
                Some(name) => mj.name_to_id(MjtObjBase::mjOBJ_BODY, name).ok_or_else(|| {
                    ScenarioError::Invalid(format!("push on unknown body `{name}`"))
                })?,
                None => root,
            };
            Ok((b, p.clone()))
        })
        .collect::<Result<_, ScenarioError>>()?;
    let pushed: Vec<usize> = {
        let mut b: Vec<usize> = pushes.iter().map(|p| p.0).collect();
        b.sort_unstable();
        b.dedup();
        b
    };

    let substeps = (program.dt / scenario.sim.timestep).round() as usize;
    let ticks = (scenario.duration / program.dt).round() as usize;
    let contacts: Vec<ContactHandle> = program
        .contacts
        .iter()
        .map(|c| controller.contact(&c.name).expect("contact exists"))
        .collect();
    let mut swing = plans
        .iter()
        .find(|p| !p.is_com && p.dim == 6)
        .map(|p| p.handle);
    let swing_settled = scenario
        .reference
        .iter()
        .zip(&plans)
        .find(|(_, p)| !p.is_com && p.dim == 6)
        .and_then(|(r, _)| r.waypoints.iter().map(|w| w.t).reduce(f64::max));
    let mut com_task = program
        .tasks
        .iter()
        .find(|t| t.kind == TaskKind::Com)
        .and_then(|t| controller.task(&t.name));
    let relative_task_of = |p: &Program, c: &Controller| {
        p.tasks
            .iter()
            .find(|t| matches!(t.kind, TaskKind::RelativePose { .. }))
            .and_then(|t| c.task(&t.name))
    };
    let mut relative_task = relative_task_of(program, &controller);
    let mut events = scenario.contact_event.clone();
    events.sort_by(|a, b| a.t.total_cmp(&b.t));
    let mut next_event = 0;
    // Current maximum normal force per contact and its ramp `(start, duration, from, to)`.
    let mut fmax_now: Vec<f64> = program.contacts.iter().map(|c| c.fmax).collect();
    let mut ramps: Vec<Option<(f64, f64, f64, f64)>> = vec![None; program.contacts.len()];
    // The same for the minimum normal force (`fmin` events: a press).
    let mut fmin_now: Vec<f64> = program.contacts.iter().map(|c| c.fmin).collect();
    let mut fmin_ramps: Vec<Option<(f64, f64, f64, f64)>> = vec![None; program.contacts.len()];
    let is_table_foot = |f: usize| scene.table.as_ref().is_some_and(|t| t.is_table_foot(f));

    let weight = model.mass() * model.gravity.norm();
    let nfeet = scene.feet.len();
    let sole_world = |data: &MjData<&MjModel>, f: usize| {
        let foot = &scene.feet[f];
        let r = Matrix3::from_row_slice(&data.xmat()[foot.body]);
        let p = Vector3::from(data.xpos()[foot.body]);
        let rot = r * foot.placement.rot;
        let o = p + r * foot.placement.trans;
        (rot, o)
    };
    let sole_start: Vec<_> = (0..nfeet).map(|f| sole_world(&data, f)).collect();
    let mut slip_origin: Vec<Option<[f64; 2]>> = vec![None; nfeet];
    let base0 = data.qpos()[2];

    let mut q = vec![0.0; nq];
    let mut v = vec![0.0; nv];
    let mut ctrl = vec![0.0; mj.ffi().nu as usize];
    let mut pos = vec![0.0; 7];
    let mut vel = vec![0.0; 6];
    let mut acc = vec![0.0; 6];
    let mut rec = Recording {
        scenario: scenario.name.clone(),
        robot: robot.name().to_string(),
        program: program_summary(program),
        feet: program.contacts.iter().map(|c| c.name.clone()).collect(),
        polygons: scene.feet.iter().map(|f| f.polygon.clone()).collect(),
        sole_start: sole_start.clone(),
        mu: program.contacts.iter().map(|c| c.mu).collect(),
        joints: (0..nj).map(|k| model.joint(k).name.clone()).collect(),
        torque_limit: (0..nj)
            .map(|k| {
                program.limits.torque_upper[k]
                    .abs()
                    .min(program.limits.torque_lower[k].abs())
            })
            .collect(),
        dt: program.dt,
        substeps,
        weight,
        samples: Vec::with_capacity(ticks),
        failures: Vec::new(),
        fall: None,
        swing_settled,
        sole_notes: scene
            .feet
            .iter()
            .map(|f| format!("{}: {}", f.name, f.note))
            .collect(),
        settle: scenario.settle,
        walk: None,
        thermal: program.thermal.as_ref().map(|th| {
            let joints: Vec<usize> = (0..nj).filter(|&k| th.motors[k].is_some()).collect();
            ThermalRecord {
                t_max: joints
                    .iter()
                    .filter_map(|&k| th.motors[k].as_ref().map(|m| m.motor.t_max))
                    .collect(),
                tau_mct: joints.iter().filter_map(|&k| th.tau_mct(k)).collect(),
                motors: joints
                    .iter()
                    .filter_map(|&k| th.motors[k].as_ref().map(|m| m.motor))
                    .collect(),
                final_state: Vec::new(),
                joints,
            }
        }),
        handover: None,
        self_contacts: scene.feet.iter().map(|f| f.self_contact).collect(),
        table: scenario.table.as_ref().map(|tb| TableRecord {
            contacts: program.contacts.iter().map(|c| tb.has(&c.name)).collect(),
            pressed: program
                .contacts
                .iter()
                .map(|c| {
                    let mine = events.iter().filter(|e| e.contact == c.name);
                    let on = mine
                        .clone()
                        .filter(|e| e.active == Some(true))
                        .map(|e| e.t)
                        .fold(f64::INFINITY, f64::min);
                    mine.filter(|e| e.fmin.is_some())
                        .map(|e| e.t + e.ramp)
                        .fold(on, |a, b| if a.is_finite() { a.max(b) } else { b })
                })
                .collect(),
            top: tb.top,
            first_intrusion: None,
        }),
    };
    let mut applied = vec![0.0; nj];
    let mut walk_tick: Option<WalkTick> = None;
    let mut handover = prepare_handover(scenario, program)?;
    // Per simulated foot: the running controller's contact and the rigid transform from its
    // contact frame to the foot's (identity before a handover).
    let mut foot_contacts: Vec<Option<(ContactHandle, Se3)>> =
        contacts.iter().map(|&h| Some((h, Se3::IDENTITY))).collect();

    for tick in 0..ticks {
        let t = tick as f64 * program.dt;
        conv.q_from_qpos(data.qpos(), &mut q);
        conv.v_from_qvel(&q, data.qvel(), &mut v);
        if handover.as_ref().is_some_and(|h| t >= h.t - 1e-9) {
            let h = handover.take().expect("checked");
            let mut d2 = Data::new(&h.program.model);
            compute_all(&h.program.model, &mut d2, &q, &v);
            let refs = &scenario.handover.as_ref().expect("a handover").reference;
            plans = self::plans(refs, &h.program, &h.controller, &d2)?;
            controller = h.controller;
            cmd = controller.command();
            foot_contacts = h.feet;
            ramps.iter_mut().for_each(|r| *r = None);
            relative_task = relative_task_of(&h.program, &controller);
            swing = h
                .program
                .tasks
                .iter()
                .find(|t| matches!(t.kind, TaskKind::Frame { .. }))
                .and_then(|t| controller.task(&t.name));
            com_task = h
                .program
                .tasks
                .iter()
                .find(|t| t.kind == TaskKind::Com)
                .and_then(|t| controller.task(&t.name));
            rec.handover = Some((t, program_summary(&h.program)));
        }
        while next_event < events.len() && events[next_event].t <= t + 1e-12 {
            let e = &events[next_event];
            let ci = program
                .contacts
                .iter()
                .position(|c| c.name == e.contact)
                .expect("checked");
            if let Some(a) = e.active {
                controller
                    .set_contact_active(contacts[ci], a)
                    .expect("a contact of this controller");
                if a {
                    fmax_now[ci] = program.contacts[ci].fmax;
                    fmin_now[ci] = program.contacts[ci].fmin;
                    ramps[ci] = None;
                    fmin_ramps[ci] = None;
                    // Bounds the controller rejects leave the previous ones (ignored, as before).
                    let _ = controller.set_contact_force_bounds(
                        contacts[ci],
                        fmin_now[ci],
                        fmax_now[ci],
                    );
                }
            }
            if let Some(target) = e.fmin {
                fmin_ramps[ci] = Some((e.t, e.ramp, fmin_now[ci], target));
            }
            if let Some(target) = e.fmax {
                // A contact activated by this event carries nothing yet: its ramp starts at fmin.
                let from = if e.active == Some(true) {
                    program.contacts[ci].fmin
                } else if fmax_now[ci].is_finite() {
                    fmax_now[ci]
                } else {
                    2.0 * weight
                };
                ramps[ci] = Some((e.t, e.ramp, from, target.max(program.contacts[ci].fmin)));
            }
            next_event += 1;
        }
        for ci in 0..ramps.len() {
            let ramp_at = |(t0, d, from, to): (f64, f64, f64, f64)| {
                let u: f64 = if d > 0.0 {
                    ((t - t0) / d).clamp(0.0, 1.0)
                } else {
                    1.0
                };
                (from + (to - from) * u, u >= 1.0)
            };
            let mut changed = false;
            if let Some(r) = ramps[ci] {
                let (x, done) = ramp_at(r);
                fmax_now[ci] = x;
                changed = true;
                if done {
                    ramps[ci] = None;
                }
            }
            if let Some(r) = fmin_ramps[ci] {
                let (x, done) = ramp_at(r);
                fmin_now[ci] = x;
                changed = true;
                if done {
                    fmin_ramps[ci] = None;
                }
            }
            if changed {
                // A press never asks for more than the maximum (an unloading ramp wins).
                // Bounds the controller rejects leave the previous ones (ignored, as before).
                let _ = controller.set_contact_force_bounds(
                    contacts[ci],
                    fmin_now[ci].min(fmax_now[ci]),
                    fmax_now[ci],
                );
            }
        }
        if let Some(w) = &mut walker {
            // The simulator's feet are the program's contacts, in order.
            let walk_feet = program
                .walking
                .expect("a walker has [walking]")
                .feet
                .map(|f| f.contact);
            let meas: [FootMeasure; 2] = match rec.samples.last() {
                Some(last) => walk_feet.map(|k| {
                    let f = &last.feet[k];
                    FootMeasure {
                        touching: f.touching,
                        normal: f.normal,
                        pos: f.sole,
                        yaw: f.yaw,
                    }
                }),
                None => walk_feet.map(|k| {
                    let (r, o) = &sole_start[k];
                    FootMeasure {
                        touching: true,
                        normal: 0.5 * weight,
                        pos: [o.x, o.y, o.z],
                        yaw: r[(1, 0)].atan2(r[(0, 0)]),
                    }
                }),
            };
            walk_tick = Some(w.update(t, &mut controller, &meas));
        }
        let mut com_ref = [f64::NAN; 3];
        for p in &plans {
            p.apply(&mut controller, t, &mut pos, &mut vel, &mut acc);
            if p.is_com {
                com_ref.copy_from_slice(&pos[..3]);
            }
        }
        let cpu0 = thread_cpu_time();
        let start = Instant::now();
        let result = controller.step(&q, &v, &mut cmd);
        let solve = start.elapsed().as_secs_f64();
        let solve_cpu = thread_cpu_time() - cpu0;
        let iterations = result.as_ref().map_or(0, |i| i.iterations);
        let failed = match &result {
            Ok(_) => false,
            Err(e) => {
                if rec.failures.len() < 1000 {
                    rec.failures.push((t, controller.describe(e)));
                }
                true
            }
        };
        let com = controller.data().com;
        if com_ref[0].is_nan() {
            // Without a CoM plan the reference is the controller's (captured at start).
            if let Some(h) = com_task {
                com_ref = controller.reference(h).position().expect("a CoM task");
            }
        }
        let swing_error = swing.map_or(f64::NAN, |h| {
            let e = controller.task_error(h);
            (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt()
        });
        let relative_pose_error = relative_task.map_or([f64::NAN; 2], |h| {
            let e = controller.task_error(h);
            let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
            [norm(&e[..3]), norm(&e[3..6])]
        });
        let planned: Vec<[f64; 6]> = foot_contacts
            .iter()
            .map(|c| {
                c.as_ref().map_or([0.0; 6], |(h, x)| {
                    wrench_in(x, &controller.contact_wrench(*h, &cmd))
                })
            })
            .collect();
        let active: Vec<bool> = foot_contacts
            .iter()
            .map(|c| {
                c.as_ref()
                    .is_some_and(|(h, _)| controller.contact_active(*h))
            })
            .collect();

        conv.ctrl_from_joint_torques(cmd.tau(), &mut ctrl);
        data.ctrl_mut().copy_from_slice(&ctrl);
        for sub in 0..substeps {
            let ts = t + sub as f64 * scenario.sim.timestep;
            for &b in &pushed {
                let f = push_force(&pushes, ts, b);
                data.xfrc_applied_mut()[b] = [f[0], f[1], f[2], 0.0, 0.0, 0.0];
            }
            data.step();
            if let Some(h) = &mut heat {
                applied.fill(0.0);
                let nu = ctrl.len();
                for (a, f) in data.actuator_force().iter().take(nu).enumerate() {
                    if let Some(k) = conv.actuator_joint(a) {
                        applied[k] += f;
                    }
                }
                h.step(&applied)
                    .map_err(|e| RunError::Program(e.to_string()))?;
            }
        }

        // Measured contacts (last substep).
        let mut force = vec![Vector3::zeros(); nfeet];
        let mut moment_xy = vec![[0.0f64; 2]; nfeet];
        let mut fz_sum = vec![0.0f64; nfeet];
        let mut touching = vec![false; nfeet];
        let mut non_foot = false;
        let mut table_contact = false;
        let ncon = data.ffi().ncon as usize;
        for i in 0..ncon {
            let c = &data.contact()[i];
            let (g1, g2) = (c.geom1 as usize, c.geom2 as usize);
            let table_geom = scene.table.as_ref().map(|tb| tb.geom);
            let (other, on_table) = if g1 == scene.floor {
                (g2, false)
            } else if g2 == scene.floor {
                (g1, false)
            } else if Some(g1) == table_geom {
                (g2, true)
            } else if Some(g2) == table_geom {
                (g1, true)
            } else {
                continue;
            };
            let f = if on_table {
                // Only a pad is a table contact; any other robot geom on the table intrudes.
                match scene.table.as_ref().and_then(|tb| tb.pad_foot(other)) {
                    Some(f) => f,
                    None => {
                        table_contact = true;
                        if let Some(tr) = rec.table.as_mut().filter(|r| r.first_intrusion.is_none())
                        {
                            let body = mj.geom_bodyid()[other] as usize;
                            let name = mj.id_to_name(MjtObjBase::mjOBJ_BODY, body).unwrap_or("?");
                            tr.first_intrusion = Some((t, name.to_string()));
                        }
                        continue;
                    }
                }
            } else {
                let weld = mj.body_weldid()[mj.geom_bodyid()[other] as usize] as usize;
                // A hand resting on a table is not a foot: on the floor it counts as a fall.
                match (0..nfeet).find(|&f| {
                    scene.feet[f].weld == weld && !is_table_foot(f) && !scene.feet[f].self_contact
                }) {
                    Some(f) => f,
                    None => {
                        non_foot = true;
                        continue;
                    }
                }
            };
            touching[f] = true;
            let local = data.contact_force(i);
            let fr = &c.frame;
            let n = Vector3::new(fr[0], fr[1], fr[2]);
            let t1 = Vector3::new(fr[3], fr[4], fr[5]);
            let t2 = Vector3::new(fr[6], fr[7], fr[8]);
            let mut fw = n * local[0] + t1 * local[1] + t2 * local[2];
            // The normal points from geom1 to geom2; the force is on geom2.
            if other == g1 {
                fw = -fw;
            }
            force[f] += fw;
            fz_sum[f] += fw.z;
            moment_xy[f][0] += fw.z * c.pos[0];
            moment_xy[f][1] += fw.z * c.pos[1];
        }
        // Self-contacts: what MuJoCo carries through their pad pairs.
        for (f, foot) in scene.feet.iter().enumerate() {
            if let Some(p) = &foot.pads {
                (force[f], touching[f]) = crate::pads::pair_force(p, &data);
            }
        }
        let mut feet = Vec::with_capacity(nfeet);
        let mut support_pts: Vec<[f64; 2]> = Vec::with_capacity(8 * nfeet);
        for f in 0..nfeet {
            let (rot, o) = sole_world(&data, f);
            if active[f] && slip_origin[f].is_none() && t >= scenario.settle {
                slip_origin[f] = Some([o.x, o.y]);
            }
            if !active[f] {
                slip_origin[f] = None;
            }
            let slip = slip_origin[f].map_or(0.0, |s| {
                ((o.x - s[0]).powi(2) + (o.y - s[1]).powi(2)).sqrt()
            });
            if scene.feet[f].self_contact {
                let local = rot.transpose() * force[f];
                let mut x = self_contact_sample(&program.contacts[f], &local, &force[f]);
                x.active = active[f];
                x.planned = planned[f];
                x.touching = touching[f];
                x.sole = [o.x, o.y, o.z];
                x.yaw = rot[(1, 0)].atan2(rot[(0, 0)]);
                feet.push(x);
                continue;
            }
            // A table contact is measured in world axes (the top's normal is world z), without a
            // CoP: a point contact has none.
            let table_foot = is_table_foot(f);
            let fl = if table_foot {
                force[f]
            } else {
                rot.transpose() * force[f]
            };
            let normal = fl.z;
            let (cop, cop_world, margin, fuse) = if table_foot {
                let fu = if normal > FORCE_FLOOR {
                    (fl.x * fl.x + fl.y * fl.y).sqrt() / (rec.mu[f] * normal)
                } else {
                    f64::NAN
                };
                ([f64::NAN; 2], [f64::NAN; 2], f64::NAN, fu)
            } else if normal > FORCE_FLOOR && fz_sum[f] > 0.0 {
                let cw = [moment_xy[f][0] / fz_sum[f], moment_xy[f][1] / fz_sum[f]];
                // Contact points lie on the floor; project into the sole frame.
                let d = Vector3::new(cw[0] - o.x, cw[1] - o.y, -o.z);
                let l = rot.transpose() * d;
                let cop = [l.x, l.y];
                let m = polygon_margin(&scene.feet[f].polygon, cop);
                let fu = (fl.x * fl.x + fl.y * fl.y).sqrt() / (rec.mu[f] * normal);
                (cop, cw, m, fu)
            } else {
                ([f64::NAN; 2], [f64::NAN; 2], f64::NAN, f64::NAN)
            };
            feet.push(FootSample {
                active: active[f],
                planned: planned[f],
                measured: [force[f].x, force[f].y, force[f].z],
                normal,
                cop,
                cop_world,
                cop_margin: margin,
                friction_use: fuse,
                slip,
                touching: touching[f],
                sole: [o.x, o.y, o.z],
                yaw: rot[(1, 0)].atan2(rot[(0, 0)]),
                tilt: rot[(2, 2)].clamp(-1.0, 1.0).acos(),
            });
            if normal > FORCE_FLOOR && !table_foot {
                for p in &scene.feet[f].polygon {
                    let w = rot * Vector3::new(p[0], p[1], 0.0) + o;
                    support_pts.push([w.x, w.y]);
                }
            }
        }
        // The support polygon and total CoP are the floor's (table contacts left out).
        let on_floor = |f: &usize| !is_table_foot(*f);
        let fz_total: f64 = (0..nfeet).filter(on_floor).map(|f| fz_sum[f]).sum();
        let (cop_total, support_margin) = if fz_total > FORCE_FLOOR {
            let c = [
                (0..nfeet)
                    .filter(on_floor)
                    .map(|f| moment_xy[f][0])
                    .sum::<f64>()
                    / fz_total,
                (0..nfeet)
                    .filter(on_floor)
                    .map(|f| moment_xy[f][1])
                    .sum::<f64>()
                    / fz_total,
            ];
            let hull = wbc_gait::polygon::convex_hull(&support_pts);
            (c, wbc_gait::polygon::margin(&hull, c))
        } else {
            ([f64::NAN; 2], f64::NAN)
        };
        let base_height = data.qpos()[2];
        let keep = tick % scenario.record_every == 0 || failed || tick + 1 == ticks;
        if keep {
            rec.samples.push(Sample {
                t,
                com: [com.x, com.y, com.z],
                com_ref,
                feet,
                tau: cmd.tau().to_vec(),
                solve,
                solve_cpu,
                failed,
                iterations,
                base_height,
                non_foot_contact: non_foot,
                swing_error,
                relative_pose_error,
                cop_total,
                support_margin,
                walk: walk_tick,
                core_temp: match (&heat, &rec.thermal) {
                    (Some(h), Some(th)) => th
                        .joints
                        .iter()
                        .map(|&k| h.core_temperatures()[k])
                        .collect(),
                    _ => Vec::new(),
                },
                table_contact,
                applied: {
                    let mut a = vec![0.0; nj];
                    for (i, f) in data.actuator_force().iter().take(ctrl.len()).enumerate() {
                        if let Some(k) = conv.actuator_joint(i) {
                            a[k] += f;
                        }
                    }
                    a
                },
            });
        }
        if rec.fall.is_none() {
            let fd = &scenario.fall;
            let reason = if base_height < fd.base_height_fraction * base0 {
                Some(format!(
                    "base height {base_height:.3} m < {:.2} × {base0:.3} m",
                    fd.base_height_fraction
                ))
            } else if fd.non_foot_contact && non_foot {
                Some("a non-foot geom touches the floor".to_string())
            } else if !data.qpos().iter().all(|x| x.is_finite()) {
                Some("the simulation diverged".to_string())
            } else {
                None
            };
            if let Some(r) = reason {
                rec.fall = Some((t, r));
                if fd.stop {
                    break;
                }
            }
        }
    }
    if let (Some(h), Some(th)) = (&heat, &mut rec.thermal) {
        th.final_state = th
            .joints
            .iter()
            .map(|&k| [h.core_temperatures()[k], h.housing_temperatures()[k]])
            .collect();
    }
    if let Some(w) = walker {
        let swings = w
            .pattern
            .phases
            .iter()
            .filter_map(|p| match p.kind {
                PhaseKind::Single { stance, .. } => {
                    Some((p.start + w.start, p.end + w.start, stance.other()))
                }
                _ => None,
            })
            .collect();
        rec.walk = Some(WalkRecord {
            start_feet: w.pattern.plan.start,
            footsteps: w.pattern.plan.steps.clone(),
            span: (w.start, w.end()),
            swings,
            landings: w.landings,
        });
    }
    Ok(rec)
}

/// The second controller of a `[handover]`, ready before the run starts.
struct Handover {
    t: f64,
    program: Program,
    controller: Controller,
    /// Per simulated foot (first program's contact order): the second program's contact of that
    /// name and the transform from its frame to the first program's contact frame.
    feet: Vec<Option<(ContactHandle, Se3)>>,
}

fn prepare_handover(scenario: &Scenario, first: &Program) -> Result<Option<Handover>, RunError> {
    let Some(program) = scenario.build_handover_program(first)? else {
        return Ok(None);
    };
    let t = scenario.handover.as_ref().expect("a handover").t;
    if t >= scenario.duration {
        return Err(ScenarioError::Invalid(format!(
            "[handover] t = {t} s is not before `duration` = {} s (with --short: [short] duration)",
            scenario.duration
        ))
        .into());
    }
    let controller = Controller::new(&program).map_err(|e| RunError::Program(e.to_string()))?;
    let mut feet = Vec::with_capacity(first.contacts.len());
    for c1 in &first.contacts {
        let Some(c2) = program.contacts.iter().find(|c| c.name == c1.name) else {
            feet.push(None);
            continue;
        };
        let f1 = &first.model.frames[c1.frame];
        let f2 = &program.model.frames[c2.frame];
        if f1.body != f2.body {
            return Err(ScenarioError::Invalid(format!(
                "[handover] contact `{}`: frame `{}` is on another body than the first program's \
                 `{}`",
                c1.name, f2.name, f1.name
            ))
            .into());
        }
        let x = f1.placement.inverse().compose(&f2.placement);
        let h = controller.contact(&c2.name).expect("contact exists");
        feet.push(Some((h, x)));
    }
    Ok(Some(Handover {
        t,
        program,
        controller,
        feet,
    }))
}

/// A wrench `(f, n)` given in frame 2 expressed in frame 1, `x` the placement of 2 in 1.
fn wrench_in(x: &Se3, w: &[f64; 6]) -> [f64; 6] {
    let f = x.rot * V3::new(w[0], w[1], w[2]);
    let n = x.rot * V3::new(w[3], w[4], w[5]) + x.trans.cross(&f);
    [f.x, f.y, f.z, n.x, n.y, n.z]
}

/// CPU time consumed by the calling thread (s); NaN where unavailable.
pub fn thread_cpu_time() -> f64 {
    #[cfg(unix)]
    {
        let mut ts = libc::timespec {
            tv_sec: 0,
            tv_nsec: 0,
        };
        // SAFETY: `ts` is a valid, writable timespec; the clock id is a constant libc defines.
        let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
        if rc == 0 {
            return ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9;
        }
    }
    f64::NAN
}

/// One line describing a program's contacts and solver.
pub fn program_summary(p: &Program) -> String {
    let c = p.contacts.first();
    let model = c.map_or("none".to_string(), |c| match &c.model {
        wbc_runtime::program::ContactModel::WrenchCone { .. } => "wrench_cone".to_string(),
        wbc_runtime::program::ContactModel::FourForces { .. } => "four_forces".to_string(),
        wbc_runtime::program::ContactModel::Point => "point".to_string(),
    });
    let cone = c.map_or("-".to_string(), |c| format!("{:?}", c.cone).to_lowercase());
    let solver = match p.formulation {
        wbc_runtime::program::Formulation::Nullspace => "nullspace (no QP)".to_string(),
        wbc_runtime::program::Formulation::InverseDynamics => {
            format!("{:?} backend", p.solver.backend)
        }
    };
    format!(
        "{model}, {cone} cone, {solver}, {} levels, {} tasks",
        p.levels.len(),
        p.tasks.len()
    )
}

/// The sample of a `between` contact from the force its pads carry, `local` in the contact
/// frame's axes and `world` in world axes (on the first link): the normal force along the
/// program's normal and the friction use; no CoP, no slip (it is not a sole).
fn self_contact_sample(
    c: &wbc_runtime::program::ContactProgram,
    local: &Vector3<f64>,
    world: &Vector3<f64>,
) -> FootSample {
    let n = c.normal.unwrap_or_else(V3::z);
    let normal = local.dot(&n);
    let tangential = (local - n * normal).norm();
    FootSample {
        measured: [world.x, world.y, world.z],
        normal,
        cop: [f64::NAN; 2],
        cop_world: [f64::NAN; 2],
        cop_margin: f64::NAN,
        friction_use: if normal > FORCE_FLOOR {
            tangential / (c.mu * normal)
        } else {
            f64::NAN
        },
        ..FootSample::default()
    }
}
