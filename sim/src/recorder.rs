//! The recording of a closed-loop run: a [`Sample`] per kept tick (the controller's side from
//! its step and the schedule, the measured side from the [`Plant`]), the controller's failures,
//! fall detection, and the final [`Recording`].
//!
//! Per tick the [`Recording`] holds the time, the CoM and its reference, per contact the
//! controller's wrench and MuJoCo's measured force, centre of pressure, margin to the sole edge,
//! friction use and slip, the joint torques, the controller's wall-clock time, failures, the base
//! height and floor contacts of non-foot geoms.

use nalgebra::{Matrix3, Vector3};
use wbc_runtime::controller::{Controller, StepError, TickInfo};
use wbc_runtime::program::Program;
use wbc_runtime::thermal::MotorThermal;

use wbc_gait::footsteps::{Footstep, Pose2, Side};
use wbc_gait::pattern::PhaseKind;
use wbc_gait::walker::{Landing, WalkTick};

use crate::plant::Plant;
use crate::run::program_summary;
use crate::scenario::Scenario;
use crate::schedule::{Refs, Schedule};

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
    /// What a force/torque sensor at the contact frame would read: the floor's (a table
    /// contact's: the table's) wrench `(f, n)` on the robot in the frame's axes, the moment
    /// about its origin; `None` for self-contacts.
    pub wrench: Option<[f64; 6]>,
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
    /// CoM of the configuration the position formulation commands after the tick, `c(q^c)`
    /// (m); NaN in the other formulations.
    pub com_cmd: [f64; 3],
    /// Base position (m) and roll, pitch (rad, of the base frame's z axis in the world) at the
    /// tick's true state.
    pub base: [f64; 5],
    /// The same of the commanded configuration `q^c` (position formulation; NaN otherwise).
    pub base_cmd: [f64; 5],
    /// The largest joint-angle error of the servos, `max_j |q^c_j − q_j|` (rad), and the joint
    /// (our joint order); NaN and 0 in the torque formulations.
    pub servo_error: (f64, usize),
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
    /// the soles that carry more than [`crate::plant::FORCE_FLOOR`]; m, > 0 inside); NaN
    /// without force.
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
    /// The estimate's errors against the true state: base orientation (rad), base velocity
    /// (world, m/s), base position (m); NaN without an estimator (`[sensors]`).
    pub estimate_error: [f64; 3],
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
    /// The plant: its model, passive joints, actuators and model errors (`[plant]`).
    pub plant_notes: Vec<String>,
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

/// One control tick as the recorder sees it.
pub struct Tick<'t> {
    /// Tick index (from 0).
    pub index: usize,
    /// Time (s).
    pub t: f64,
    /// The running controller, after its step.
    pub controller: &'t Controller,
    /// What its step returned.
    pub result: &'t Result<TickInfo, StepError>,
    /// The joint torques commanded.
    pub tau: &'t [f64],
    /// Wall-clock and thread CPU time of the step (s).
    pub solve: (f64, f64),
    /// The schedule's references and read-back of the tick.
    pub refs: Refs,
    /// The true CoM (m), from the program's model at the plant's state (the controller's own
    /// is the estimate's, or the position formulation's commanded configuration's).
    pub true_com: [f64; 3],
    /// Errors of the state the controller ran on against the true state: base orientation
    /// (rad), base velocity (world, m/s), base position (m); NaN without an estimator.
    pub estimate_error: [f64; 3],
    /// The CoM of the commanded configuration (position formulation; NaN otherwise).
    pub com_cmd: [f64; 3],
    /// Base position and roll, pitch, true and commanded ([`Sample::base`]).
    pub base: [[f64; 5]; 2],
    /// [`Sample::servo_error`].
    pub servo_error: (f64, usize),
}

/// Builds the [`Recording`] of a run, tick by tick.
pub struct Recorder<'a> {
    scenario: &'a Scenario,
    rec: Recording,
    /// Ticks of the run.
    ticks: usize,
    /// Base height at the start (m), for fall detection.
    base0: f64,
    /// Per contact: the sole origin (x, y) when it became active (after the settling time).
    slip_origin: Vec<Option<[f64; 2]>>,
    /// Each foot's normal force measured after the last tick (N), for the sensors.
    normals: Vec<f64>,
    /// Each foot's force/torque-sensor wrench after the last tick, for the position formulation.
    wrenches: Vec<Option<[f64; 6]>>,
    normals_valid: bool,
}

impl<'a> Recorder<'a> {
    /// The recorder of `ticks` ticks of `scenario` with `program` on `robot`, the plant and the
    /// schedule at their start.
    pub fn new(
        scenario: &'a Scenario,
        program: &Program,
        robot: &str,
        plant: &Plant,
        schedule: &Schedule,
        ticks: usize,
    ) -> Self {
        let model = &program.model;
        let nj = model.nj();
        let scene = plant.scene();
        let events = schedule.events();
        let rec = Recording {
            scenario: scenario.name.clone(),
            robot: robot.to_string(),
            program: program_summary(program),
            feet: program.contacts.iter().map(|c| c.name.clone()).collect(),
            polygons: scene.feet.iter().map(|f| f.polygon.clone()).collect(),
            sole_start: plant.sole_start().to_vec(),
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
            substeps: plant.substeps(),
            weight: model.mass() * model.gravity.norm(),
            samples: Vec::with_capacity(ticks),
            failures: Vec::new(),
            fall: None,
            swing_settled: schedule.swing_settled(),
            sole_notes: scene
                .feet
                .iter()
                .map(|f| format!("{}: {}", f.name, f.note))
                .collect(),
            plant_notes: plant_notes(scenario, scene),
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
        Recorder {
            scenario,
            rec,
            ticks,
            base0: plant.base_height(),
            slip_origin: vec![None; scene.feet.len()],
            normals: vec![0.0; scene.feet.len()],
            wrenches: vec![None; scene.feet.len()],
            normals_valid: false,
        }
    }

    /// The feet of the last recorded sample, if any.
    pub fn last_feet(&self) -> Option<&[FootSample]> {
        self.rec.samples.last().map(|s| s.feet.as_slice())
    }

    /// Each foot's measured normal force after the last recorded tick, recorded or not (N);
    /// `None` before the first.
    pub fn last_normal_forces(&self) -> Option<&[f64]> {
        self.normals_valid.then_some(self.normals.as_slice())
    }

    /// Each foot's sensor wrench after the last tick, recorded or not ([`FootSample::wrench`]);
    /// `None` before the first.
    pub fn last_wrenches(&self) -> Option<&[Option<[f64; 6]>]> {
        self.normals_valid.then_some(self.wrenches.as_slice())
    }

    /// Records `tick` with the plant's measurements after it (a sample every
    /// `record_every` ticks, on failures and at the last tick), and detects a fall. Returns
    /// whether the run stops here (a fall, with `[fall] stop`).
    pub fn record(&mut self, tick: Tick, plant: &Plant) -> bool {
        let rec = &mut self.rec;
        let t = tick.t;
        let iterations = tick.result.as_ref().map_or(0, |i| i.iterations);
        let failed = match tick.result {
            Ok(_) => false,
            Err(e) => {
                if rec.failures.len() < 1000 {
                    rec.failures.push((t, tick.controller.describe(e)));
                }
                true
            }
        };
        let com = Vector3::from(tick.true_com);
        let sensors = plant.sense();
        if let Some(body) = sensors.table_intruder {
            if let Some(tr) = rec.table.as_mut().filter(|r| r.first_intrusion.is_none()) {
                tr.first_intrusion = Some((t, body.to_string()));
            }
        }
        let mut feet = sensors.feet;
        for ((n, w), x) in self.normals.iter_mut().zip(&mut self.wrenches).zip(&feet) {
            (*n, *w) = (x.normal, x.wrench);
        }
        self.normals_valid = true;
        for (f, x) in feet.iter_mut().enumerate() {
            let active = tick.refs.active[f];
            let o = x.sole;
            if active && self.slip_origin[f].is_none() && t >= self.scenario.settle {
                self.slip_origin[f] = Some([o[0], o[1]]);
            }
            if !active {
                self.slip_origin[f] = None;
            }
            x.active = active;
            x.planned = tick.refs.planned[f];
            if !rec.self_contacts[f] {
                x.slip = self.slip_origin[f].map_or(0.0, |s| {
                    ((o[0] - s[0]).powi(2) + (o[1] - s[1]).powi(2)).sqrt()
                });
            }
        }
        let base_height = sensors.base_height;
        let non_foot = sensors.non_foot_contact;
        let keep = tick.index.is_multiple_of(self.scenario.record_every)
            || failed
            || tick.index + 1 == self.ticks;
        if keep {
            rec.samples.push(Sample {
                t,
                com: [com.x, com.y, com.z],
                com_ref: tick.refs.com_ref,
                com_cmd: tick.com_cmd,
                base: tick.base[0],
                base_cmd: tick.base[1],
                servo_error: tick.servo_error,
                feet,
                tau: tick.tau.to_vec(),
                solve: tick.solve.0,
                solve_cpu: tick.solve.1,
                failed,
                iterations,
                base_height,
                non_foot_contact: non_foot,
                swing_error: tick.refs.swing_error,
                relative_pose_error: tick.refs.relative_pose_error,
                cop_total: sensors.cop_total,
                support_margin: sensors.support_margin,
                walk: tick.refs.walk,
                core_temp: match (plant.thermal(), &rec.thermal) {
                    (Some(h), Some(th)) => th
                        .joints
                        .iter()
                        .map(|&k| h.core_temperatures()[k])
                        .collect(),
                    _ => Vec::new(),
                },
                table_contact: sensors.table_contact,
                applied: plant.applied_torques(),
                estimate_error: tick.estimate_error,
            });
        }
        if rec.fall.is_none() {
            let fd = &self.scenario.fall;
            let base0 = self.base0;
            let reason = if base_height < fd.base_height_fraction * base0 {
                Some(format!(
                    "base height {base_height:.3} m < {:.2} × {base0:.3} m",
                    fd.base_height_fraction
                ))
            } else if fd.non_foot_contact && non_foot {
                Some("a non-foot geom touches the floor".to_string())
            } else if !plant.is_finite() {
                Some("the simulation diverged".to_string())
            } else {
                None
            };
            if let Some(r) = reason {
                rec.fall = Some((t, r));
                return fd.stop;
            }
        }
        false
    }

    /// The recording: the final motor temperatures, the walk planned and landed, the handover.
    pub fn finish(self, plant: &Plant, schedule: &Schedule) -> Recording {
        let mut rec = self.rec;
        if let (Some(h), Some(th)) = (plant.thermal(), &mut rec.thermal) {
            th.final_state = th
                .joints
                .iter()
                .map(|&k| [h.core_temperatures()[k], h.housing_temperatures()[k]])
                .collect();
        }
        if let Some(w) = schedule.walker() {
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
                landings: w.landings.clone(),
            });
        }
        rec.handover = schedule.handed_over().cloned();
        rec
    }
}

/// One line per aspect of the plant a run used.
fn plant_notes(scenario: &Scenario, scene: &crate::scene::Scene) -> Vec<String> {
    let mut out = vec![match &scene.mjcf {
        Some(file) => format!(
            "model: {} (passive joints: {})",
            file.display(),
            if scene.passive_joints.is_empty() {
                "none".to_string()
            } else {
                scene.passive_joints.join(", ")
            }
        ),
        None => "model: the URDF scene".to_string(),
    }];
    let a = &scenario.plant.actuator;
    out.push(
        match a.kind {
            crate::actuator::ActuatorKind::Torque => "actuators: ideal torque".to_string(),
            crate::actuator::ActuatorKind::Lag => {
                format!("actuators: first-order lag, T = {} s", a.time_constant)
            }
            crate::actuator::ActuatorKind::PdServo => format!(
                "actuators: PD servo, kp = {} N m/rad, kd = {} N m s/rad ({} joint overrides)",
                a.kp,
                a.kd,
                a.joint.len()
            ),
            crate::actuator::ActuatorKind::PositionServo => format!(
                "actuators: position servo (no feed-forward), kp = {} N m/rad, kd = {} N m s/rad ({} joint overrides)",
                a.kp,
                a.kd,
                a.joint.len()
            ),
        } + if a.saturation {
            ", saturated"
        } else {
            ", unsaturated"
        },
    );
    out.extend(scene.notes.iter().map(|n| format!("model error: {n}")));
    out
}
