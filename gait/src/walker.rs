//! The walking driver: a [`WalkSpec`] (footsteps, timing, switch ramps — a scenario's `[walk]`
//! section, or a robot's own configuration) becomes a walking pattern (footsteps → ZMP
//! reference → CoM by preview control → swing trajectories), and a [`Walker`] drives a
//! [`Controller`] along it every tick, through the roles the task file's `[walking]` names
//! ([`WalkingProgram`]):
//!
//! * the CoM task follows the pattern's CoM (position, velocity and acceleration feedforward);
//! * the torso orientation task (if `[walking]` names one) turns with the mean yaw of the feet
//!   references;
//! * each foot's pose task follows its swing trajectory, from the sole placement measured at
//!   lift-off to the planned footstep (the pose task of a foot in contact changes nothing: its
//!   rows repeat the contact's);
//! * contact switches: in each double support the maximum normal force of the foot about to
//!   swing ramps down to `fmin` in step with the ZMP transfer, and the contact is released at the
//!   planned lift-off; at touch-down (the planned time once the foot measures a normal force, or
//!   earlier in the last fifth of the swing when it touches, or a timeout while the foot
//!   reference keeps descending) the contact is activated with its maximum normal force ramping
//!   up from `fmin`. The bands `fmin … fmin + margin · weight · ramp` of both feet always
//!   leave room for the weight, so the wrenches move smoothly between the feet.
//!
//! The walker needs no simulator: each tick it takes the feet's measured state
//! ([`FootMeasure`]: touching, normal force, sole position and yaw — from a simulator or from the
//! robot's force sensors and kinematics) and sets the controller's references and contact
//! states.
//!
//! ```toml
//! [walk]
//! start = 0.2                 # s: the pattern starts (after the contacts settle)
//! steps = 10                  # footsteps, each `length` ahead of the previous one
//! length = 0.15               # m (0 walks in place)
//! yaw_deg = 0.0               # total turn over the steps (positive: left)
//! single_support = 0.6        # s
//! double_support = 0.2        # s
//! swing_height = 0.05         # m
//! ```

use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};
use serde::Deserialize;
use wbc_runtime::controller::{
    ContactHandle, Controller, Orientation, Pose, Position, Target, TaskHandle,
};
use wbc_runtime::dynamics::{frame_placement, Data};
use wbc_runtime::program::{Program, TaskKind, WalkingProgram};

use crate::footsteps::{Footstep, FootstepPlan, Pose2, Side, StepParams};
use crate::pattern::{PatternParams, PhaseKind, Timing, WalkPattern};
use crate::swing::{swing, FootPose};
use crate::{wrap_angle, GaitError};

/// What to walk: a regular footstep plan (`steps`, `length`, `width`,
/// `yaw_deg`) or explicit `[[walk.footstep]]`s, the phase durations and the switch ramps.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WalkSpec {
    /// Time at which the pattern starts (s, on the clock passed to [`Walker::update`]).
    pub start: f64,
    /// Footsteps of a regular plan (the closing step not included).
    pub steps: Option<usize>,
    /// Advance of each footstep over the previous one along the heading (m).
    pub length: f64,
    /// Lateral distance between the feet (m); default: as they stand.
    pub width: Option<f64>,
    /// Total heading change over the footsteps (degrees, positive turns left).
    pub yaw_deg: f64,
    /// First swing foot, `left` or `right` (default: the left one when turning left).
    pub first: Option<String>,
    /// End with a closing step that puts the trailing foot beside the leading one.
    pub close: bool,
    /// Explicit footsteps instead of a regular plan, in the initial walking frame (origin
    /// between the feet, x forward).
    pub footstep: Vec<FootstepSpec>,
    /// Initial double support (s): the CoM moves onto the first stance foot.
    pub initial_double_support: f64,
    /// Single support (swing) duration (s).
    pub single_support: f64,
    /// Double support between steps (s).
    pub double_support: f64,
    /// Final double support (s): back between the feet, at rest.
    pub final_double_support: f64,
    /// Clearance of the swing foot at mid-swing (m).
    pub swing_height: f64,
    /// ZMP point in the stance sole during single support: forward, inward (m).
    pub zmp_offset: [f64; 2],
    /// Preview control sampling period (s).
    pub preview_dt: f64,
    /// Preview horizon (s).
    pub preview_horizon: f64,
    /// Preview weight on the ZMP error.
    pub preview_q: f64,
    /// Preview weight on the CoM jerk.
    pub preview_r: f64,
    /// Width of the normal-force bands of loading and unloading feet, in robot weights.
    pub force_margin: f64,
    /// Duration of the normal-force ramp of a foot after touch-down (s); default: the double
    /// support.
    pub load_ramp: Option<f64>,
    /// Normal force that counts as touch-down (N).
    pub touch_force: f64,
    /// Descent speed of a foot reference that has not touched at its planned time (m/s).
    pub touchdown_speed: f64,
    /// Longest wait for a touch-down before the contact is activated anyway (s).
    pub touchdown_timeout: f64,
}

impl Default for WalkSpec {
    fn default() -> Self {
        let t = Timing::default();
        let p = PatternParams::default();
        WalkSpec {
            start: 0.2,
            steps: None,
            length: 0.0,
            width: None,
            yaw_deg: 0.0,
            first: None,
            close: true,
            footstep: Vec::new(),
            initial_double_support: t.initial,
            single_support: t.single,
            double_support: t.double,
            final_double_support: t.last,
            swing_height: p.swing_height,
            zmp_offset: p.zmp_offset,
            preview_dt: p.preview_dt,
            preview_horizon: p.preview_horizon,
            preview_q: p.preview_q,
            preview_r: p.preview_r,
            force_margin: 1.5,
            load_ramp: None,
            touch_force: 10.0,
            touchdown_speed: 0.05,
            touchdown_timeout: 0.1,
        }
    }
}

/// An explicit footstep.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FootstepSpec {
    /// `left` or `right`.
    pub foot: String,
    /// Forward position in the initial walking frame (m).
    pub x: f64,
    /// Lateral position (m, left positive).
    pub y: f64,
    /// Yaw (degrees).
    #[serde(default)]
    pub yaw_deg: f64,
}

fn bad(key: &str, why: impl std::fmt::Display) -> GaitError {
    crate::invalid(key, why.to_string())
}

fn side(key: &str, s: &str) -> Result<Side, GaitError> {
    match s {
        "left" => Ok(Side::Left),
        "right" => Ok(Side::Right),
        other => Err(bad(key, format!("`{other}` is neither `left` nor `right`"))),
    }
}

/// A pattern error with the key renamed to this struct's field.
fn gait(e: GaitError) -> GaitError {
    match e {
        GaitError::Invalid { key, why } => {
            let key = match key.as_str() {
                "yaw" => "yaw_deg".to_string(),
                "preview_weights" => "preview_q`/`preview_r".to_string(),
                "com_height" => "(initial CoM height above the soles)".to_string(),
                _ => key,
            };
            bad(&key, why)
        }
        other => other,
    }
}

impl WalkSpec {
    /// Checks the values that do not need the robot; every error names its key.
    pub fn validate(&self) -> Result<(), GaitError> {
        let fin = |key: &str, x: f64| {
            if x.is_finite() {
                Ok(())
            } else {
                Err(bad(key, "must be finite"))
            }
        };
        fin("start", self.start)?;
        if self.start < 0.0 {
            return Err(bad("start", format!("{} s must be ≥ 0", self.start)));
        }
        match (self.steps, self.footstep.is_empty()) {
            (None, true) => {
                return Err(bad(
                    "steps",
                    "give `steps` (a regular plan) or `[[walk.footstep]]` entries",
                ))
            }
            (Some(_), false) => {
                return Err(bad(
                    "footstep",
                    "give either `steps` (a regular plan) or explicit footsteps, not both",
                ))
            }
            _ => {}
        }
        if let Some(f) = &self.first {
            side("first", f)?;
        }
        for (i, f) in self.footstep.iter().enumerate() {
            let key = format!("footstep[{i}]");
            side(&format!("{key}.foot"), &f.foot)?;
            if !(f.x.is_finite() && f.y.is_finite() && f.yaw_deg.is_finite()) {
                return Err(bad(&key, "x, y and yaw_deg must be finite"));
            }
        }
        if !(self.force_margin.is_finite() && self.force_margin >= 1.0 && self.force_margin <= 10.0)
        {
            return Err(bad(
                "force_margin",
                format!(
                    "{} must be in [1, 10] robot weights (below 1 the feet cannot carry the robot)",
                    self.force_margin
                ),
            ));
        }
        if let Some(r) = self.load_ramp {
            if !(r.is_finite() && r > 0.0 && r <= 5.0) {
                return Err(bad("load_ramp", format!("{r} s must be in (0, 5] s")));
            }
        }
        // Timing, swing and preview values, on a stand-in robot (the footsteps themselves are
        // checked against the robot's feet when the run starts).
        let feet = [Pose2::new(0.0, 0.1, 0.0), Pose2::new(0.0, -0.1, 0.0)];
        let stand_in = FootstepPlan {
            start: feet,
            steps: vec![Footstep {
                side: Side::Right,
                pose: Pose2::new(0.1, -0.1, 0.0),
            }],
        };
        WalkPattern::new(stand_in, self.params(), [0.0, 0.0, 0.8], 0.0).map_err(gait)?;
        for (key, x, lo, hi) in [
            ("touch_force", self.touch_force, 0.0, 1e4),
            ("touchdown_speed", self.touchdown_speed, 0.0, 1.0),
            ("touchdown_timeout", self.touchdown_timeout, 0.0, 2.0),
        ] {
            if !(x.is_finite() && x >= lo && x <= hi) {
                return Err(bad(key, format!("{x} must be in [{lo}, {hi}]")));
            }
        }
        Ok(())
    }

    fn params(&self) -> PatternParams {
        PatternParams {
            timing: Timing {
                initial: self.initial_double_support,
                single: self.single_support,
                double: self.double_support,
                last: self.final_double_support,
            },
            swing_height: self.swing_height,
            zmp_offset: self.zmp_offset,
            preview_dt: self.preview_dt,
            preview_horizon: self.preview_horizon,
            preview_q: self.preview_q,
            preview_r: self.preview_r,
            gravity: 9.81,
        }
    }

    /// The footstep plan from the initial sole placements `[left, right]`.
    pub fn plan(&self, start: [Pose2; 2]) -> Result<FootstepPlan, GaitError> {
        self.validate()?;
        if let Some(n) = self.steps {
            let p = StepParams {
                steps: n,
                length: self.length,
                width: self.width,
                yaw: self.yaw_deg.to_radians(),
                first: self
                    .first
                    .as_deref()
                    .map(|f| side("first", f))
                    .transpose()?,
                close: self.close,
            };
            return FootstepPlan::regular(start, &p).map_err(gait);
        }
        let [l, r] = start;
        let frame = Pose2::new(
            0.5 * (l.x + r.x),
            0.5 * (l.y + r.y),
            l.yaw + 0.5 * wrap_angle(r.yaw - l.yaw),
        );
        let mut steps = Vec::with_capacity(self.footstep.len());
        for (i, f) in self.footstep.iter().enumerate() {
            steps.push(Footstep {
                side: side(&format!("footstep[{i}].foot"), &f.foot)?,
                pose: frame.then(f.x, f.y, f.yaw_deg.to_radians()),
            });
        }
        let plan = FootstepPlan { start, steps };
        plan.check().map_err(gait)?;
        Ok(plan)
    }

    /// The walking pattern for a robot whose CoM starts at `com0` above soles at `ground`.
    pub fn pattern(
        &self,
        start: [Pose2; 2],
        com0: [f64; 3],
        ground: f64,
    ) -> Result<WalkPattern, GaitError> {
        let plan = self.plan(start)?;
        WalkPattern::new(plan, self.params(), com0, ground).map_err(gait)
    }
}

/// What the walker needs to know about a foot, measured after the last tick.
#[derive(Clone, Copy, Debug, Default)]
pub struct FootMeasure {
    /// Floor contacts on the foot.
    pub touching: bool,
    /// Normal force (N).
    pub normal: f64,
    /// Sole frame origin (m).
    pub pos: [f64; 3],
    /// Sole yaw (rad).
    pub yaw: f64,
}

/// A foot landing: planned against measured at the contact activation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Landing {
    /// Footstep index.
    pub step: usize,
    /// The foot.
    pub side: Side,
    /// Planned touch-down time (scenario time, s).
    pub planned_t: f64,
    /// Contact activation time (s).
    pub t: f64,
    /// Planned placement.
    pub planned: Pose2,
    /// Measured placement.
    pub actual: Pose2,
    /// Horizontal position error (m).
    pub position_error: f64,
    /// Yaw error (rad).
    pub yaw_error: f64,
    /// Activated by the timeout, without a measured touch.
    pub timeout: bool,
}

/// The walker's references of one tick, for the recording.
#[derive(Clone, Copy, Debug, Default)]
pub struct WalkTick {
    /// CoM reference (m).
    pub com: [f64; 3],
    /// ZMP reference (m).
    pub zmp_ref: [f64; 2],
    /// ZMP of the planned CoM on the cart-table model (m).
    pub zmp_plan: [f64; 2],
    /// Foot position references `[left, right]` (m).
    pub foot_ref: [[f64; 3]; 2],
    /// Feet in contact in the controller `[left, right]`.
    pub active: [bool; 2],
    /// Maximum normal force bound of each foot (N).
    pub fmax: [f64; 2],
}

#[derive(Clone, Copy, Debug)]
enum FootState {
    /// In contact; `loaded_at` is the activation time while the load ramp runs.
    Stance { loaded_at: Option<f64> },
    /// Released and swinging from `from`.
    Swing { step: usize, from: FootPose },
    /// Past the planned touch-down, reference descending, waiting for a touch.
    Landing { step: usize, since: f64 },
}

/// Drives a [`Controller`] along a walking pattern.
pub struct Walker {
    /// The pattern (times relative to [`Walker::start`]).
    pub pattern: WalkPattern,
    /// Time at which the pattern starts (s).
    pub start: f64,
    /// Landings so far.
    pub landings: Vec<Landing>,
    spec: WalkSpec,
    com: TaskHandle,
    /// The torso task with its initial orientation.
    torso: Option<(TaskHandle, Matrix3<f64>)>,
    yaw0: f64,
    feet: [TaskHandle; 2],
    contacts: [ContactHandle; 2],
    fmin: [f64; 2],
    fmax: [f64; 2],
    weight: f64,
    state: [FootState; 2],
    /// Last footstep landed by each foot (an early landing must not release it again).
    landed: [Option<usize>; 2],
}

fn yaw_of(r: &Matrix3<f64>) -> f64 {
    r[(1, 0)].atan2(r[(0, 0)])
}

fn mean_yaw(a: f64, b: f64) -> f64 {
    wrap_angle(a + 0.5 * wrap_angle(b - a))
}

impl Walker {
    /// A walker for `program`, whose `[walking]` section names the roles, starting from the
    /// dynamics `data0` of the initial state (sole placements, CoM).
    pub fn new(
        spec: &WalkSpec,
        program: &Program,
        controller: &Controller,
        data0: &Data,
    ) -> Result<Walker, GaitError> {
        let roles: &WalkingProgram = program.walking.as_ref().ok_or_else(|| {
            GaitError::Program(
                "the task file has no [walking] section naming the CoM task and each foot's \
                 contact and frame task"
                    .into(),
            )
        })?;
        let model = &program.model;
        let task = |i: usize| {
            let name = &program.tasks[i].name;
            controller
                .task(name)
                .ok_or_else(|| GaitError::Program(format!("the controller has no task `{name}`")))
        };
        let contact = |i: usize| {
            let name = &program.contacts[i].name;
            controller.contact(name).ok_or_else(|| {
                GaitError::Program(format!("the controller has no contact `{name}`"))
            })
        };
        let mut sole = [(Matrix3::identity(), Vector3::zeros()); 2];
        let mut fmin = [0.0; 2];
        let mut fmax = [0.0; 2];
        for (k, foot) in roles.feet.iter().enumerate() {
            let cp = &program.contacts[foot.contact];
            let x = frame_placement(model, data0, cp.frame);
            sole[k] = (x.rot, x.trans);
            fmin[k] = cp.fmin;
            fmax[k] = cp.fmax;
        }
        let torso = match roles.torso {
            Some(i) => match program.tasks[i].kind {
                TaskKind::Orientation { frame } => {
                    Some((task(i)?, frame_placement(model, data0, frame).rot))
                }
                _ => {
                    return Err(GaitError::Program(format!(
                        "[walking] torso `{}` is not an orientation task",
                        program.tasks[i].name
                    )))
                }
            },
            None => None,
        };
        let start = [0, 1].map(|k| {
            let (r, p) = &sole[k];
            Pose2::new(p.x, p.y, yaw_of(r))
        });
        let ground = 0.5 * (sole[0].1.z + sole[1].1.z);
        let com0 = [data0.com.x, data0.com.y, data0.com.z];
        let pattern = spec.pattern(start, com0, ground)?;
        Ok(Walker {
            start: spec.start,
            landings: Vec::new(),
            spec: spec.clone(),
            com: task(roles.com)?,
            torso,
            yaw0: mean_yaw(start[0].yaw, start[1].yaw),
            feet: [task(roles.feet[0].task)?, task(roles.feet[1].task)?],
            contacts: [
                contact(roles.feet[0].contact)?,
                contact(roles.feet[1].contact)?,
            ],
            fmin,
            fmax,
            weight: model.mass() * model.gravity.norm(),
            state: [FootState::Stance { loaded_at: None }; 2],
            landed: [None; 2],
            pattern,
        })
    }

    /// Time at which the pattern ends (s).
    pub fn end(&self) -> f64 {
        self.start + self.pattern.duration()
    }

    /// Sets the references and contact states of the tick at time `t` from the measurements
    /// `meas` (`[left, right]`) of the last tick.
    pub fn update(&mut self, t: f64, c: &mut Controller, meas: &[FootMeasure; 2]) -> WalkTick {
        let tau = t - self.start;
        let s = self.pattern.sample(tau);
        let mut out = WalkTick {
            com: s.com,
            zmp_ref: s.zmp_ref,
            zmp_plan: s.zmp,
            ..WalkTick::default()
        };
        c.set_reference(
            self.com,
            Target::Position(Position(s.com)),
            &s.com_vel,
            &s.com_acc,
        )
        .expect("a CoM reference");

        let phase = self.pattern.phases[s.phase];
        let single = self.pattern.params.timing.single;
        let mut yaw = [0.0; 2];
        let mut yaw_rate = [0.0; 2];
        let mut yaw_acc = [0.0; 2];
        for side in [Side::Left, Side::Right] {
            let k = side.index();
            let fr = s.feet[k];
            let m = &meas[k];
            // State transitions.
            match self.state[k] {
                FootState::Stance { .. }
                    if !fr.support && tau >= 0.0 && fr.swing.map(|w| w.0) != self.landed[k] =>
                {
                    let (step, _, _) = fr.swing.expect("a swinging foot has a swing");
                    c.set_contact_active(self.contacts[k], false)
                        .expect("a contact of this controller");
                    self.state[k] = FootState::Swing {
                        step,
                        from: FootPose {
                            pos: m.pos,
                            yaw: m.yaw,
                        },
                    };
                }
                FootState::Swing { step, .. } => {
                    let elapsed = fr.swing.map(|(_, e, _)| e);
                    let touched = m.touching && m.normal > self.spec.touch_force;
                    if fr.support {
                        self.state[k] = FootState::Landing { step, since: t };
                    } else if touched && elapsed.is_some_and(|e| e > 0.8 * single) {
                        self.land(k, step, t, m, false, c);
                    }
                }
                _ => {}
            }
            if let FootState::Landing { step, since } = self.state[k] {
                let touched = m.touching && m.normal > self.spec.touch_force;
                let timeout = t - since >= self.spec.touchdown_timeout;
                if touched || timeout {
                    self.land(k, step, t, m, !touched, c);
                }
            }
            // Pose references.
            let (pos, vel, acc) = match self.state[k] {
                FootState::Stance { .. } => {
                    yaw[k] = m.yaw;
                    (m.pos, [0.0; 3], [0.0; 3])
                }
                FootState::Swing { step, from } => {
                    let (_, e, d) = fr.swing.unwrap_or((step, single, single));
                    let to = self.pattern.plan.steps[step].pose;
                    let to = FootPose {
                        pos: [to.x, to.y, self.pattern.ground],
                        yaw: to.yaw,
                    };
                    let sw = swing(&from, &to, self.pattern.params.swing_height, d, e);
                    (yaw[k], yaw_rate[k], yaw_acc[k]) = (sw.yaw, sw.yaw_rate, sw.yaw_acc);
                    (sw.pos, sw.vel, sw.acc)
                }
                FootState::Landing { step, since } => {
                    let to = self.pattern.plan.steps[step].pose;
                    let v = self.spec.touchdown_speed;
                    yaw[k] = to.yaw;
                    (
                        [to.x, to.y, self.pattern.ground - v * (t - since)],
                        [0.0, 0.0, -v],
                        [0.0; 3],
                    )
                }
            };
            let q = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw[k]);
            let p7 = Pose {
                position: Position(pos),
                orientation: Orientation::from_xyzw([q.i, q.j, q.k, q.w]).expect("unit"),
            };
            let v6 = [vel[0], vel[1], vel[2], 0.0, 0.0, yaw_rate[k]];
            let a6 = [acc[0], acc[1], acc[2], 0.0, 0.0, yaw_acc[k]];
            c.set_reference(self.feet[k], Target::Pose(p7), &v6, &a6)
                .expect("a foot pose reference");
            out.foot_ref[k] = pos;

            // Normal-force bands.
            let band = self.spec.force_margin * self.weight;
            let load_ramp = self
                .spec
                .load_ramp
                .unwrap_or(self.pattern.params.timing.double)
                .max(1e-9);
            let mut fmax = self.fmax[k];
            if let FootState::Stance { loaded_at } = &mut self.state[k] {
                if let Some(t0) = *loaded_at {
                    let r = (t - t0) / load_ramp;
                    if r >= 1.0 {
                        *loaded_at = None;
                    } else {
                        fmax = fmax.min(self.fmin[k] + band * r.max(0.0));
                    }
                }
                if let PhaseKind::Double {
                    delay,
                    transfer,
                    leaving: Some(l),
                    ..
                } = phase.kind
                {
                    if l == side && tau >= 0.0 {
                        let u = if transfer > 0.0 {
                            ((tau - phase.start - delay) / transfer).clamp(0.0, 1.0)
                        } else {
                            1.0
                        };
                        fmax = fmax.min(self.fmin[k] + band * (1.0 - u));
                    }
                }
                // Bounds the controller rejects leave the previous ones (ignored, as before).
                let _ = c.set_contact_force_bounds(self.contacts[k], self.fmin[k], fmax);
                out.active[k] = true;
            }
            out.fmax[k] = if out.active[k] { fmax } else { 0.0 };
        }

        // Torso: the initial orientation turned by the mean yaw change of the feet.
        if let Some((torso, torso0)) = self.torso {
            let dyaw = wrap_angle(mean_yaw(yaw[0], yaw[1]) - self.yaw0);
            let r = Rotation3::from_axis_angle(&Vector3::z_axis(), dyaw).matrix() * torso0;
            let q = UnitQuaternion::from_matrix(&r);
            let wz = 0.5 * (yaw_rate[0] + yaw_rate[1]);
            let az = 0.5 * (yaw_acc[0] + yaw_acc[1]);
            c.set_reference(
                torso,
                Target::Orientation(Orientation::from_xyzw([q.i, q.j, q.k, q.w]).expect("unit")),
                &[0.0, 0.0, wz],
                &[0.0, 0.0, az],
            )
            .expect("a torso orientation reference");
        }
        out
    }

    fn land(
        &mut self,
        k: usize,
        step: usize,
        t: f64,
        m: &FootMeasure,
        timeout: bool,
        c: &mut Controller,
    ) {
        let planned = self.pattern.plan.steps[step].pose;
        let td = self.pattern.touchdown(step).unwrap_or(0.0) + self.start;
        self.landings.push(Landing {
            step,
            side: self.pattern.plan.steps[step].side,
            planned_t: td,
            t,
            planned,
            actual: Pose2::new(m.pos[0], m.pos[1], m.yaw),
            position_error: ((m.pos[0] - planned.x).powi(2) + (m.pos[1] - planned.y).powi(2))
                .sqrt(),
            yaw_error: wrap_angle(m.yaw - planned.yaw),
            timeout,
        });
        // Bounds the controller rejects leave the previous ones (ignored, as before).
        let _ = c.set_contact_force_bounds(self.contacts[k], self.fmin[k], self.fmin[k]);
        c.set_contact_active(self.contacts[k], true)
            .expect("a contact of this controller");
        self.state[k] = FootState::Stance { loaded_at: Some(t) };
        self.landed[k] = Some(step);
    }
}
