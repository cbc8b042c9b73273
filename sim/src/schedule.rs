//! The schedule of a run: everything that sets the controller's references and contact states
//! at time `t` — the scenario's contact events with their `fmax` / `fmin` ramps, the task
//! reference plans (sinusoids, minimum-jerk waypoints and rotations), the walker
//! ([`wbc_gait::walker::Walker`]) and the `[handover]` to a second controller — and, after the
//! controller's step, what it made of the simulated feet (their wrenches and states).

use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use wbc_runtime::controller::{
    Command, ContactHandle, Controller, Orientation, Pose, Position, Target, TaskHandle,
};
use wbc_runtime::dynamics::{compute_all, frame_placement, Data};
use wbc_runtime::program::{Program, TaskKind};
use wbc_runtime::spatial::{Se3, V3};

use wbc_gait::walker::{FootMeasure, WalkTick, Walker};

use crate::recorder::FootSample;
use crate::run::{program_summary, RunError};
use crate::scenario::{ContactEvent, Reference, Scenario, ScenarioError};

/// A normal-force ramp `(start, duration, from, to)`.
type Ramp = (f64, f64, f64, f64);

/// The references and contact states of a run over time.
pub struct Schedule<'a> {
    scenario: &'a Scenario,
    /// The first program (the contact events name its contacts).
    program: &'a Program,
    /// The first controller's contact handles, program order.
    contacts: Vec<ContactHandle>,
    /// Contact events by time, and the next one to apply.
    events: Vec<ContactEvent>,
    next_event: usize,
    /// Current maximum normal force per contact and its ramp.
    fmax_now: Vec<f64>,
    ramps: Vec<Option<Ramp>>,
    /// The same for the minimum normal force (`fmin` events: a press).
    fmin_now: Vec<f64>,
    fmin_ramps: Vec<Option<Ramp>>,
    /// Robot weight (N).
    weight: f64,
    plans: Vec<Plan>,
    /// Reference buffers of [`Plan::apply`].
    pos: Vec<f64>,
    vel: Vec<f64>,
    acc: Vec<f64>,
    walker: Option<Walker>,
    /// Sole placements at start (world), the walker's measurement before the first sample.
    sole_start: Vec<(Matrix3<f64>, Vector3<f64>)>,
    handover: Option<Handover>,
    /// `[handover]`: the switch time and the second program's summary, once it happened.
    handed_over: Option<(f64, String)>,
    /// The running controller's swing-foot frame task, CoM task and first relative pose task.
    swing: Option<TaskHandle>,
    com_task: Option<TaskHandle>,
    relative_task: Option<TaskHandle>,
    /// Time of the last waypoint of the swing-foot reference (s), if any.
    swing_settled: Option<f64>,
    /// Per simulated foot: the running controller's contact and the rigid transform from its
    /// contact frame to the foot's (identity before a handover).
    foot_contacts: Vec<Option<(ContactHandle, Se3)>>,
}

/// What the schedule set at one tick and, after the step, read back from the controller.
#[derive(Clone, Debug)]
pub struct Refs {
    /// CoM reference of the tick (m): the CoM plan's, else the controller's (read back).
    pub com_ref: [f64; 3],
    /// The walker's references (walks only).
    pub walk: Option<WalkTick>,
    /// Position error of the swing-foot frame task (m); NaN without one (read back).
    pub swing_error: f64,
    /// Error of the program's first `relative_pose` task: position (m) and orientation (rad);
    /// NaN without one (read back).
    pub relative_pose_error: [f64; 2],
    /// Per simulated foot: the controller's wrench in the foot's contact frame (read back).
    pub planned: Vec<[f64; 6]>,
    /// Per simulated foot: active in the controller (read back).
    pub active: Vec<bool>,
}

impl<'a> Schedule<'a> {
    /// The schedule of `scenario` for `program` and its `controller`, the robot at rest in
    /// configuration `q0` with its soles at `sole_start`. The handover is prepared separately
    /// ([`Schedule::prepare_handover`]).
    pub fn new(
        scenario: &'a Scenario,
        program: &'a Program,
        controller: &Controller,
        q0: &[f64],
        sole_start: &[(Matrix3<f64>, Vector3<f64>)],
    ) -> Result<Self, RunError> {
        let model = &program.model;
        let mut data0 = Data::new(model);
        compute_all(model, &mut data0, q0, &vec![0.0; model.nv()]);
        let plans = plans(&scenario.reference, program, controller, &data0)?;
        let walker = match &scenario.walk {
            Some(w) => {
                let walker = Walker::new(w, program, controller, &data0)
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
        let contacts: Vec<ContactHandle> = program
            .contacts
            .iter()
            .map(|c| controller.contact(&c.name).expect("contact exists"))
            .collect();
        let swing = plans
            .iter()
            .find(|p| !p.is_com && p.dim == 6)
            .map(|p| p.handle);
        let swing_settled = scenario
            .reference
            .iter()
            .zip(&plans)
            .find(|(_, p)| !p.is_com && p.dim == 6)
            .and_then(|(r, _)| r.waypoints.iter().map(|w| w.t).reduce(f64::max));
        let com_task = program
            .tasks
            .iter()
            .find(|t| t.kind == TaskKind::Com)
            .and_then(|t| controller.task(&t.name));
        let relative_task = relative_task_of(program, controller);
        let mut events = scenario.contact_event.clone();
        events.sort_by(|a, b| a.t.total_cmp(&b.t));
        let foot_contacts = contacts.iter().map(|&h| Some((h, Se3::IDENTITY))).collect();
        Ok(Schedule {
            scenario,
            program,
            contacts,
            events,
            next_event: 0,
            fmax_now: program.contacts.iter().map(|c| c.fmax).collect(),
            ramps: vec![None; program.contacts.len()],
            fmin_now: program.contacts.iter().map(|c| c.fmin).collect(),
            fmin_ramps: vec![None; program.contacts.len()],
            weight: model.mass() * model.gravity.norm(),
            plans,
            pos: vec![0.0; 7],
            vel: vec![0.0; 6],
            acc: vec![0.0; 6],
            walker,
            sole_start: sole_start.to_vec(),
            handover: None,
            handed_over: None,
            swing,
            com_task,
            relative_task,
            swing_settled,
            foot_contacts,
        })
    }

    /// Compiles the `[handover]`'s second program and builds its controller, if the scenario
    /// has one.
    pub fn prepare_handover(&mut self) -> Result<(), RunError> {
        self.handover = prepare_handover(self.scenario, self.program)?;
        Ok(())
    }

    /// The contact events, by time.
    pub fn events(&self) -> &[ContactEvent] {
        &self.events
    }

    /// Time of the last waypoint of the swing-foot reference (s), if any.
    pub fn swing_settled(&self) -> Option<f64> {
        self.swing_settled
    }

    /// The walker, if the scenario walks.
    pub fn walker(&self) -> Option<&Walker> {
        self.walker.as_ref()
    }

    /// `[handover]`: the switch time and the second program's summary, once it happened.
    pub fn handed_over(&self) -> Option<&(f64, String)> {
        self.handed_over.as_ref()
    }

    /// Sets the references and contact states of time `t` in `controller`, the robot at
    /// `(q, v)`: the handover (which replaces `controller` and `cmd`), the contact events due
    /// and the force ramps, the walker (fed `last`, the feet of the last recorded sample, or
    /// the start placements before the first) and the reference plans.
    pub fn apply(
        &mut self,
        t: f64,
        controller: &mut Controller,
        cmd: &mut Command,
        q: &[f64],
        v: &[f64],
        last: Option<&[FootSample]>,
    ) -> Result<Refs, RunError> {
        if self.handover.as_ref().is_some_and(|h| t >= h.t - 1e-9) {
            self.hand_over(t, controller, cmd, q, v)?;
        }
        self.contact_events(t, controller);
        self.force_ramps(t, controller);
        let walk = self.walker.as_mut().map(|w| {
            // The simulator's feet are the program's contacts, in order.
            let walk_feet = self
                .program
                .walking
                .expect("a walker has [walking]")
                .feet
                .map(|f| f.contact);
            let meas: [FootMeasure; 2] = match last {
                Some(last) => walk_feet.map(|k| {
                    let f = &last[k];
                    FootMeasure {
                        touching: f.touching,
                        normal: f.normal,
                        pos: f.sole,
                        yaw: f.yaw,
                    }
                }),
                None => walk_feet.map(|k| {
                    let (r, o) = &self.sole_start[k];
                    FootMeasure {
                        touching: true,
                        normal: 0.5 * self.weight,
                        pos: [o.x, o.y, o.z],
                        yaw: r[(1, 0)].atan2(r[(0, 0)]),
                    }
                }),
            };
            w.update(t, controller, &meas)
        });
        let mut com_ref = [f64::NAN; 3];
        for p in &self.plans {
            p.apply(controller, t, &mut self.pos, &mut self.vel, &mut self.acc);
            if p.is_com {
                com_ref.copy_from_slice(&self.pos[..3]);
            }
        }
        Ok(Refs {
            com_ref,
            walk,
            swing_error: f64::NAN,
            relative_pose_error: [f64::NAN; 2],
            planned: Vec::new(),
            active: Vec::new(),
        })
    }

    /// After the controller's step: the CoM reference without a CoM plan (the controller's,
    /// captured at start), the swing-foot error, and per simulated foot the contact wrench and
    /// state.
    pub fn read_back(&self, controller: &Controller, cmd: &Command, refs: &mut Refs) {
        if refs.com_ref[0].is_nan() {
            if let Some(h) = self.com_task {
                refs.com_ref = controller.reference(h).position().expect("a CoM task");
            }
        }
        refs.swing_error = self.swing.map_or(f64::NAN, |h| {
            let e = controller.task_error(h);
            (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt()
        });
        refs.relative_pose_error = self.relative_task.map_or([f64::NAN; 2], |h| {
            let e = controller.task_error(h);
            let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
            [norm(&e[..3]), norm(&e[3..6])]
        });
        refs.planned = self
            .foot_contacts
            .iter()
            .map(|c| {
                c.as_ref().map_or([0.0; 6], |(h, x)| {
                    wrench_in(x, &controller.contact_wrench(*h, cmd))
                })
            })
            .collect();
        refs.active = self
            .foot_contacts
            .iter()
            .map(|c| {
                c.as_ref()
                    .is_some_and(|(h, _)| controller.contact_active(*h))
            })
            .collect();
    }

    /// The `[handover]` at `t`: the second controller takes over, its references planned from
    /// the state `(q, v)`.
    fn hand_over(
        &mut self,
        t: f64,
        controller: &mut Controller,
        cmd: &mut Command,
        q: &[f64],
        v: &[f64],
    ) -> Result<(), RunError> {
        let h = self.handover.take().expect("checked");
        let mut d2 = Data::new(&h.program.model);
        compute_all(&h.program.model, &mut d2, q, v);
        let refs = &self
            .scenario
            .handover
            .as_ref()
            .expect("a handover")
            .reference;
        self.plans = plans(refs, &h.program, &h.controller, &d2)?;
        *controller = h.controller;
        *cmd = controller.command();
        self.foot_contacts = h.feet;
        self.ramps.iter_mut().for_each(|r| *r = None);
        self.relative_task = relative_task_of(&h.program, controller);
        self.swing = h
            .program
            .tasks
            .iter()
            .find(|t| matches!(t.kind, TaskKind::Frame { .. }))
            .and_then(|t| controller.task(&t.name));
        self.com_task = h
            .program
            .tasks
            .iter()
            .find(|t| t.kind == TaskKind::Com)
            .and_then(|t| controller.task(&t.name));
        self.handed_over = Some((t, program_summary(&h.program)));
        Ok(())
    }

    /// Applies the contact events due at `t`: activations, releases, and the start of their
    /// force ramps.
    fn contact_events(&mut self, t: f64, controller: &mut Controller) {
        let program = self.program;
        while self.next_event < self.events.len() && self.events[self.next_event].t <= t + 1e-12 {
            let e = &self.events[self.next_event];
            let ci = program
                .contacts
                .iter()
                .position(|c| c.name == e.contact)
                .expect("checked");
            if let Some(a) = e.active {
                controller
                    .set_contact_active(self.contacts[ci], a)
                    .expect("a contact of this controller");
                if a {
                    self.fmax_now[ci] = program.contacts[ci].fmax;
                    self.fmin_now[ci] = program.contacts[ci].fmin;
                    self.ramps[ci] = None;
                    self.fmin_ramps[ci] = None;
                    // Bounds the controller rejects leave the previous ones (ignored, as before).
                    let _ = controller.set_contact_force_bounds(
                        self.contacts[ci],
                        self.fmin_now[ci],
                        self.fmax_now[ci],
                    );
                }
            }
            if let Some(target) = e.fmin {
                self.fmin_ramps[ci] = Some((e.t, e.ramp, self.fmin_now[ci], target));
            }
            if let Some(target) = e.fmax {
                // A contact activated by this event carries nothing yet: its ramp starts at fmin.
                let from = if e.active == Some(true) {
                    program.contacts[ci].fmin
                } else if self.fmax_now[ci].is_finite() {
                    self.fmax_now[ci]
                } else {
                    2.0 * self.weight
                };
                self.ramps[ci] = Some((e.t, e.ramp, from, target.max(program.contacts[ci].fmin)));
            }
            self.next_event += 1;
        }
    }

    /// Advances the `fmax` / `fmin` ramps to `t` and sets the bounds of the contacts they move.
    fn force_ramps(&mut self, t: f64, controller: &mut Controller) {
        for ci in 0..self.ramps.len() {
            let ramp_at = |(t0, d, from, to): Ramp| {
                let u: f64 = if d > 0.0 {
                    ((t - t0) / d).clamp(0.0, 1.0)
                } else {
                    1.0
                };
                (from + (to - from) * u, u >= 1.0)
            };
            let mut changed = false;
            if let Some(r) = self.ramps[ci] {
                let (x, done) = ramp_at(r);
                self.fmax_now[ci] = x;
                changed = true;
                if done {
                    self.ramps[ci] = None;
                }
            }
            if let Some(r) = self.fmin_ramps[ci] {
                let (x, done) = ramp_at(r);
                self.fmin_now[ci] = x;
                changed = true;
                if done {
                    self.fmin_ramps[ci] = None;
                }
            }
            if changed {
                // A press never asks for more than the maximum (an unloading ramp wins).
                // Bounds the controller rejects leave the previous ones (ignored, as before).
                let _ = controller.set_contact_force_bounds(
                    self.contacts[ci],
                    self.fmin_now[ci].min(self.fmax_now[ci]),
                    self.fmax_now[ci],
                );
            }
        }
    }
}

/// The first `relative_pose` task of `program` in its controller `c`.
fn relative_task_of(program: &Program, c: &Controller) -> Option<TaskHandle> {
    program
        .tasks
        .iter()
        .find(|t| matches!(t.kind, TaskKind::RelativePose { .. }))
        .and_then(|t| c.task(&t.name))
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
