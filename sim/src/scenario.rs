//! Scenario files (TOML): the task file a run compiles, the world, the schedule (references,
//! pushes, contact events, a walk, a handover) and the pass criteria. `scenarios/*.toml` at the
//! repository root holds the validation set; every key is documented on the field it fills.
//! The controller always comes from the task file, compiled as `wbc-compile` would: a scenario
//! cannot change the program.
//!
//! ```toml
//! name = "talos_stand_sway"
//! spec = "../examples/talos_balance.toml"   # the task file (relative to this file)
//! duration = 10.0
//!
//! [[reference]]
//! task = "com"
//! sinusoid = { amplitude = [0.0, 0.04, 0.0], frequency = 0.5, ramp = 1.0 }
//!
//! [criteria]
//! com_rms = 0.005
//! slip = 0.001
//! ```

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Deserialize;
use wbc_compiler::robots::Robot;
use wbc_gait::walker::WalkSpec;
use wbc_runtime::program::Program;

use crate::scene::SimOptions;
use crate::table::TableSpec;

/// A closed-loop scenario.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Short identifier (output folder name).
    pub name: String,
    /// One sentence for reports.
    #[serde(default)]
    pub description: String,
    /// The task file (relative to the scenario file), compiled into the program.
    pub spec: PathBuf,
    /// Compiles the task file with this `[controller] formulation` in place of its own
    /// (`"inverse_dynamics"`, `"nullspace"`, `"position"`): one task file run in two
    /// formulations by two scenarios that differ in this line (and their plants).
    #[serde(default)]
    pub formulation: Option<String>,
    /// Compiles the task file with this `[controller.solver] backend` in place of its own
    /// (`"auto"`, `"dense"`, `"clarabel"`): the same program on two backends.
    #[serde(default)]
    pub backend: Option<String>,
    /// Compiles the task file with every contact's `cone` set to this (`"pyramid"`, `"exact"`):
    /// the same task file with exact friction cones.
    #[serde(default)]
    pub cone: Option<String>,
    /// Simulated time (s).
    pub duration: f64,
    /// Contact settling at start (s): the robot starts exactly touching the floor and sinks into
    /// MuJoCo's soft contacts; slip is measured from then on, and force, CoP and friction
    /// metrics ignore it.
    #[serde(default = "default_settle")]
    pub settle: f64,
    /// What `--short` changes.
    #[serde(default)]
    pub short: Short,
    /// MuJoCo settings.
    #[serde(default)]
    pub sim: SimOptions,
    /// The plant: the MuJoCo model, its actuators and deliberate model errors (default: the
    /// URDF scene, ideal torque motors, no error).
    #[serde(default)]
    pub plant: PlantSpec,
    /// `[sensors]`: encoders, IMU, foot forces and the state estimator between the plant and
    /// the controller, and the sensor-to-actuation delay ([`crate::sensors::SensorSpec`]);
    /// without it the controller reads the simulator's exact state at once.
    #[serde(default)]
    pub sensors: Option<crate::sensors::SensorSpec>,
    /// Task references over time (at most one per task).
    #[serde(default)]
    pub reference: Vec<Reference>,
    /// Contact releases and activations.
    #[serde(default)]
    pub contact_event: Vec<ContactEvent>,
    /// External pushes.
    #[serde(default)]
    pub push: Vec<Push>,
    /// Push-recovery search (bisection of the push force per direction).
    #[serde(default)]
    pub push_search: Option<PushSearch>,
    /// A walk (see [`wbc_gait::walker`]): footsteps, ZMP preview, swing feet, contact switches;
    /// the task file's `[walking]` names the tasks and contacts it drives.
    #[serde(default)]
    pub walk: Option<WalkSpec>,
    /// Pass criteria.
    #[serde(default)]
    pub criteria: Criteria,
    /// Fall detection.
    #[serde(default)]
    pub fall: FallDetection,
    /// A controller handover: at `t` a second program (compiled from its own spec) takes over.
    #[serde(default)]
    pub handover: Option<Handover>,
    /// Joint-load metrics over the end of the run ([`crate::joint_load`]).
    #[serde(default)]
    pub joint_load: Option<crate::joint_load::JointLoadSpec>,
    /// A table top in the MuJoCo world and the contacts (hands) that rest on it.
    #[serde(default)]
    pub table: Option<TableSpec>,
    /// Keep every n-th tick in the recording (≥ 1; failed ticks are always kept): long runs
    /// (a 300 s hold) stay small. Falls are still detected every tick.
    #[serde(default = "default_record_every")]
    pub record_every: usize,
    /// Folder of the scenario file (set by [`Scenario::load`]).
    #[serde(skip)]
    pub dir: PathBuf,
}

/// `[plant]`: what the controller runs against (`docs/plants.md`).
///
/// ```toml
/// [plant]
/// model = "../../examples/plants/talos_nontwin.xml"   # relative to the scenario file
///
/// [plant.actuator]          # crate::actuator
/// kind = "pd_servo"
///
/// [plant.error]             # crate::model_error
/// mass_scale = 1.1
/// ```
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlantSpec {
    /// A user's MJCF file (relative to the scenario file), matched to the program by joint and
    /// link names ([`crate::mjcf`]); default the scene generated from the program's URDF
    /// ([`crate::scene`]). Not with `[table]` or `between` contacts.
    pub model: Option<PathBuf>,
    /// `[plant.actuator]`: ideal torque (default), first-order lag or PD servo, saturation
    /// ([`crate::actuator::ActuatorSpec`]).
    pub actuator: crate::actuator::ActuatorSpec,
    /// `[plant.error]`: mass scale, CoM shifts, payloads, joint armature, damping and friction
    /// applied to the compiled MuJoCo model ([`crate::model_error::ModelErrorSpec`]).
    pub error: crate::model_error::ModelErrorSpec,
}

impl Scenario {
    /// The `[plant] model` file, resolved against the scenario folder.
    pub fn plant_model(&self) -> Option<PathBuf> {
        self.plant.model.as_ref().map(|m| self.dir.join(m))
    }

    /// `[plant]` alone: its values, no `[table]` with an MJCF plant.
    fn check_plant(&self) -> Result<(), ScenarioError> {
        if let Some(s) = &self.sensors {
            s.validate()?;
        }
        self.plant.actuator.validate()?;
        self.plant.error.validate()?;
        self.sim
            .terrain
            .validate()
            .map_err(ScenarioError::Invalid)?;
        if self.plant.model.is_some() && !self.sim.terrain.is_flat() {
            return Err(ScenarioError::Invalid(
                "[plant] model: an MJCF plant brings its own ground; [sim.terrain] is for the \
                 generated scene"
                    .into(),
            ));
        }
        if self.plant.model.is_some() && self.table.is_some() {
            return Err(ScenarioError::Invalid(
                "[plant] model: an MJCF plant has no [table] support yet".into(),
            ));
        }
        Ok(())
    }
}

/// The `--short` variant (CI): a shorter duration and a time scale on every event.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Short {
    /// Simulated time (s).
    pub duration: f64,
    /// Factor on every waypoint, contact event and push time (sinusoid frequencies unchanged).
    pub time_scale: f64,
    /// Footsteps of the shortened walk (a regular plan's `steps`, or the first explicit ones).
    pub walk_steps: Option<usize>,
}

impl Default for Short {
    fn default() -> Self {
        Self {
            duration: 3.0,
            time_scale: 1.0,
            walk_steps: None,
        }
    }
}

/// `[handover]`: at scenario time `t` the running controller is replaced by a second one,
/// compiled from `spec` (relative to the scenario file). Every task reference of
/// the second program is cleared, so its controller captures them from the state at its first
/// tick (the switch); `[[handover.reference]]` then moves them (times are scenario times, bases
/// the values at the switch). Its contacts take over the simulator's feet of the same name (the
/// others count as released); it runs at the first program's period. No contact event may act
/// at or after `t`, and walks cannot hand over.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Handover {
    /// Scenario time of the switch (s).
    pub t: f64,
    /// Task file of the second program (relative to the scenario file).
    pub spec: PathBuf,
    /// References of the second program's tasks, from the switch on.
    #[serde(default)]
    pub reference: Vec<Reference>,
}

fn default_settle() -> f64 {
    0.1
}

fn default_record_every() -> usize {
    1
}

/// A task reference.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Reference {
    /// Task name in the program.
    pub task: String,
    /// Sinusoid around the initial value.
    #[serde(default)]
    pub sinusoid: Option<Sinusoid>,
    /// Waypoints joined by minimum-jerk (quintic) segments.
    #[serde(default)]
    pub waypoints: Vec<Waypoint>,
}

/// `p(t) = p0 + e(t) A sin(2π f (t − start))`, `e` a quintic ramp from 0 to 1 over `ramp` s.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sinusoid {
    /// Amplitude per axis (m).
    pub amplitude: [f64; 3],
    /// Frequency (Hz).
    pub frequency: f64,
    /// Start time (s).
    #[serde(default)]
    pub start: f64,
    /// Amplitude ramp duration (s); 0 starts at full amplitude.
    #[serde(default)]
    pub ramp: f64,
}

/// A waypoint of a position-like reference (CoM, frame or position task).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Waypoint {
    /// Time (s).
    pub t: f64,
    /// Offset from the initial value (m), or from the point given by `over`.
    #[serde(default)]
    pub offset: [f64; 3],
    /// Contact name: x-y at that contact's sole frame origin at start (z stays initial).
    #[serde(default)]
    pub over: Option<String>,
    /// Absolute position (world, m) instead of the initial value; `offset` adds to it (not with
    /// `over`).
    #[serde(default)]
    pub at: Option<[f64; 3]>,
    /// Orientation tasks only: the absolute orientation (world, `[roll, pitch, yaw]` rad,
    /// `R = Rz Ry Rx`); a waypoint without it holds the previous one (the first: the initial).
    #[serde(default)]
    pub rpy: Option<[f64; 3]>,
    /// Fraction of the way from the initial value to `over` (1 = right over it).
    #[serde(default = "one")]
    pub fraction: f64,
}

fn one() -> f64 {
    1.0
}

/// At time `t`: activates or releases a contact in the controller, and/or ramps its maximum
/// normal force linearly to `fmax` over `ramp` seconds (to unload a foot before releasing it),
/// and/or its minimum normal force to `fmin` (to press a hand onto a table). An event that
/// activates a contact and gives `fmax` ramps from the contact's `fmin` (it carries nothing yet).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactEvent {
    /// Time (s).
    pub t: f64,
    /// Contact name.
    pub contact: String,
    /// New state.
    #[serde(default)]
    pub active: Option<bool>,
    /// Target maximum normal force (N); the program's `fmin` stays.
    #[serde(default)]
    pub fmax: Option<f64>,
    /// Target minimum normal force (N), ramped from the current one (a press); at most `fmax`.
    #[serde(default)]
    pub fmin: Option<f64>,
    /// Duration of the `fmax` / `fmin` ramp (s).
    #[serde(default)]
    pub ramp: f64,
}

/// A constant force on a body's centre of mass, world axes.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Push {
    /// MuJoCo body (URDF link); default the root.
    #[serde(default)]
    pub body: Option<String>,
    /// Start (s).
    pub start: f64,
    /// Duration (s).
    pub duration: f64,
    /// Force (N).
    pub force: [f64; 3],
}

/// Bisection of the largest push survived in each direction.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PushSearch {
    /// MuJoCo body pushed; default the root.
    #[serde(default)]
    pub body: Option<String>,
    /// Push start (s).
    pub start: f64,
    /// Push duration (s).
    pub duration: f64,
    /// Unit directions by name (world axes).
    pub directions: BTreeMap<String, [f64; 3]>,
    /// Upper end of the search (N).
    pub max_force: f64,
    /// Search resolution (N).
    #[serde(default = "default_resolution")]
    pub resolution: f64,
}

fn default_resolution() -> f64 {
    5.0
}

/// Pass criteria (each optional).
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Criteria {
    /// CoM RMS tracking error (m).
    pub com_rms: Option<f64>,
    /// CoM maximum tracking error (m).
    pub com_max: Option<f64>,
    /// Maximum slip of a contacting sole (m).
    pub slip: Option<f64>,
    /// Largest CoM sag (measured height below the reference) from 2 s on (m).
    pub com_sag: Option<f64>,
    /// Largest tilt of a floor foot while every floor contact is active and touching (double
    /// support), after settling (degrees).
    pub foot_tilt_deg: Option<f64>,
    /// Measured normal force of every active contact stays above this (N).
    pub min_normal_force: Option<f64>,
    /// Minimum CoP margin inside the sole (m).
    pub cop_margin: Option<f64>,
    /// The robot must not fall.
    pub no_fall: Option<bool>,
    /// Largest number of failed ticks.
    pub max_solver_failures: Option<usize>,
    /// Swing-foot (frame task) position error RMS, after its last waypoint (m).
    pub swing_rms: Option<f64>,
    /// Relative pose task: largest position error after settling (m).
    pub relative_position_max: Option<f64>,
    /// Relative pose task: largest orientation error after settling (degrees).
    pub relative_orientation_max_deg: Option<f64>,
    /// Walks: largest horizontal distance of a landed sole from its planned placement (m).
    pub landing_position: Option<f64>,
    /// Walks: largest yaw error of a landed sole (degrees).
    pub landing_yaw_deg: Option<f64>,
    /// Walks: smallest margin of the measured total CoP inside the support polygon (convex hull
    /// of the soles on the ground, m).
    pub support_cop_margin: Option<f64>,
    /// Walks: every planned footstep must land.
    pub all_steps_landed: Option<bool>,
    /// `[table]` contacts: largest horizontal slip of a pad on the table since its activation (m).
    pub table_slip: Option<f64>,
    /// `[table]` contacts: largest measured friction use `|f_t| / (μ f_n)` while pressed.
    pub table_friction_use: Option<f64>,
    /// `[table]` contacts: measured normal force stays above this while pressed (N).
    pub table_min_normal_force: Option<f64>,
    /// `[table]`: no robot geom but the pads touches the table.
    pub no_table_contact: Option<bool>,
}

/// When the robot counts as fallen.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FallDetection {
    /// Base height below this fraction of the initial height.
    pub base_height_fraction: f64,
    /// Any floor contact of a geom that is not part of a foot.
    pub non_foot_contact: bool,
    /// Stop the run once fallen.
    pub stop: bool,
}

impl Default for FallDetection {
    fn default() -> Self {
        Self {
            base_height_fraction: 0.6,
            non_foot_contact: true,
            stop: true,
        }
    }
}

/// Why a scenario cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("cannot read {0}: {1}")]
    Read(PathBuf, std::io::Error),
    /// The TOML is invalid.
    #[error("{0}: {1}")]
    Parse(PathBuf, String),
    /// A value is out of range or names something unknown.
    #[error("{0}")]
    Invalid(String),
}

impl Scenario {
    /// Reads a scenario file.
    pub fn load(path: impl AsRef<Path>) -> Result<Scenario, ScenarioError> {
        let path = path.as_ref();
        let text =
            std::fs::read_to_string(path).map_err(|e| ScenarioError::Read(path.into(), e))?;
        let mut s: Scenario =
            toml::from_str(&text).map_err(|e| ScenarioError::Parse(path.into(), e.to_string()))?;
        s.dir = path.parent().unwrap_or(Path::new(".")).to_path_buf();
        s.robot()?;
        s.check_walk()
            .and_then(|_| s.check_handover())
            .and_then(|_| s.check_table())
            .and_then(|_| s.check_plant())
            .map_err(|e| ScenarioError::Invalid(format!("{}: {e}", path.display())))?;
        Ok(s)
    }

    /// Parses a scenario from TOML text (paths relative to `dir`).
    pub fn from_str(text: &str, dir: &Path) -> Result<Scenario, ScenarioError> {
        let mut s: Scenario = toml::from_str(text)
            .map_err(|e| ScenarioError::Parse(dir.join("<text>"), e.to_string()))?;
        s.dir = dir.to_path_buf();
        s.robot()?;
        s.check_walk()?;
        s.check_handover()?;
        s.check_table()?;
        s.check_plant()?;
        Ok(s)
    }

    /// `[table]` and `record_every` alone (the contacts are checked against the program in
    /// [`Scenario::check`]).
    fn check_table(&self) -> Result<(), ScenarioError> {
        if self.record_every == 0 {
            return Err(ScenarioError::Invalid(
                "`record_every` = 0: keep at least every tick (1) or every n-th (n > 1)".into(),
            ));
        }
        if self.record_every > 1 && self.walk.is_some() {
            return Err(ScenarioError::Invalid(format!(
                "`record_every` = {} with [walk]: the walker reads every tick's measurement; use 1",
                self.record_every
            )));
        }
        for e in &self.contact_event {
            if let Some(f) = e.fmin {
                if !(f.is_finite() && f >= 0.0) {
                    return Err(ScenarioError::Invalid(format!(
                        "contact event at {} s for `{}`: `fmin` = {f} must be finite and ≥ 0",
                        e.t, e.contact
                    )));
                }
            }
            if !(e.ramp.is_finite() && e.ramp >= 0.0) {
                return Err(ScenarioError::Invalid(format!(
                    "contact event at {} s for `{}`: `ramp` = {} must be finite and ≥ 0",
                    e.t, e.contact, e.ramp
                )));
            }
        }
        match &self.table {
            Some(t) => t.validate(),
            None => Ok(()),
        }
    }

    /// The `[walk]` section alone: its values, the walking program it needs, and no contact
    /// events beside it.
    fn check_walk(&self) -> Result<(), ScenarioError> {
        let Some(w) = &self.walk else {
            return Ok(());
        };
        w.validate().map_err(walk_error)?;
        if !self.contact_event.is_empty() {
            return Err(ScenarioError::Invalid(
                "[walk] switches the foot contacts itself: remove the `[[contact_event]]`s".into(),
            ));
        }
        if let Some(n) = self.short.walk_steps {
            if n == 0 {
                return Err(ScenarioError::Invalid(
                    "[short] `walk_steps`: at least one step".into(),
                ));
            }
        }
        Ok(())
    }

    /// The robot whose URDF the task file names.
    pub fn robot(&self) -> Result<Robot, ScenarioError> {
        let spec = self.spec_path();
        let text =
            std::fs::read_to_string(&spec).map_err(|e| ScenarioError::Read(spec.clone(), e))?;
        Robot::KNOWN
            .into_iter()
            .find(|r| {
                let file = r.urdf_relative().rsplit('/').next().unwrap_or("");
                text.contains(file)
            })
            .ok_or_else(|| {
                ScenarioError::Invalid(format!(
                    "{}: the spec's URDF is not TALOS's, G1's or Romeo's",
                    spec.display()
                ))
            })
    }

    /// The task file's path, resolved against the scenario folder.
    pub fn spec_path(&self) -> PathBuf {
        self.dir.join(&self.spec)
    }

    /// Compiles the task file into the program (compiler warnings dropped); a walk needs the
    /// task file's `[walking]` section.
    pub fn build_program(&self) -> Result<Program, ScenarioError> {
        let program = if self.formulation.is_none() && self.backend.is_none() && self.cone.is_none()
        {
            compile_spec(&self.spec_path())?
        } else {
            compile_spec_as(
                &self.spec_path(),
                &Overrides {
                    formulation: self.formulation.as_deref(),
                    backend: self.backend.as_deref(),
                    cone: self.cone.as_deref(),
                },
            )?
        };
        if self.walk.is_some() && program.walking.is_none() {
            return Err(ScenarioError::Invalid(format!(
                "[walk] drives the roles of the task file's [walking] section, and {} has none",
                self.spec_path().display()
            )));
        }
        Ok(program)
    }

    /// The second program of `[handover]` (None without one): compiled, overridden, its task
    /// references cleared (captured at the switch) and its period set to `dt`, the first
    /// program's.
    pub fn build_handover_program(
        &self,
        first: &Program,
    ) -> Result<Option<Program>, ScenarioError> {
        let Some(h) = &self.handover else {
            return Ok(None);
        };
        let spec = self.dir.join(&h.spec);
        let mut p = compile_spec(&spec)
            .map_err(|e| ScenarioError::Invalid(format!("[handover] spec: {e}")))?;
        let (a, b) = (&first.model, &p.model);
        let same = a.nq() == b.nq()
            && a.nv() == b.nv()
            && (0..a.nj()).all(|k| a.joint(k).name == b.joint(k).name);
        if !same {
            return Err(ScenarioError::Invalid(format!(
                "[handover] {}: another robot or joint order than the first program's",
                spec.display()
            )));
        }
        for c in &p.contacts {
            if !first.contacts.iter().any(|f| f.name == c.name) {
                return Err(ScenarioError::Invalid(format!(
                    "[handover] contact `{}`: the first program has no contact (simulated foot) \
                     of that name",
                    c.name
                )));
            }
        }
        for t in &mut p.tasks {
            t.reference.clear();
        }
        p.dt = first.dt;
        for r in &h.reference {
            if !p.tasks.iter().any(|t| t.name == r.task) {
                return Err(ScenarioError::Invalid(format!(
                    "[handover] reference for unknown task `{}` (the second program has: {})",
                    r.task,
                    p.tasks
                        .iter()
                        .map(|t| t.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                )));
            }
            check_reference(r, &p)?;
        }
        Ok(Some(p))
    }

    /// The `[handover]` section alone: its time inside the run, no walk, no contact event at or
    /// after the switch.
    fn check_handover(&self) -> Result<(), ScenarioError> {
        let Some(h) = &self.handover else {
            return Ok(());
        };
        if !(h.t.is_finite() && h.t > self.settle && h.t < self.duration) {
            return Err(ScenarioError::Invalid(format!(
                "[handover] t = {} s: must lie after `settle` ({} s) and before `duration` ({} s)",
                h.t, self.settle, self.duration
            )));
        }
        if self.walk.is_some() {
            return Err(ScenarioError::Invalid(
                "[handover] and [walk] cannot be combined".into(),
            ));
        }
        for e in &self.contact_event {
            if e.t + e.ramp >= h.t {
                return Err(ScenarioError::Invalid(format!(
                    "contact event at {} s (ramp {} s) for `{}` acts at or after the handover at \
                     {} s",
                    e.t, e.ramp, e.contact, h.t
                )));
            }
        }
        Ok(())
    }
}

/// Compiles a spec file into a program (compiler warnings dropped).
pub fn compile_spec(spec: &Path) -> Result<Program, ScenarioError> {
    let mut sources = wbc_spec::SourceMap::new();
    match wbc_compiler::compile::compile_file(spec, &mut sources) {
        Ok((p, _warnings)) => Ok(p),
        Err(diags) => Err(ScenarioError::Invalid(format!(
            "{} does not compile:\n{}",
            spec.display(),
            diags.render(&sources)
        ))),
    }
}

/// The task-file lines a scenario may replace (each spelled as in a task file).
#[derive(Clone, Copy, Debug, Default)]
pub struct Overrides<'a> {
    /// `[controller] formulation`.
    pub formulation: Option<&'a str>,
    /// `[controller.solver] backend`.
    pub backend: Option<&'a str>,
    /// Every contact's `cone`.
    pub cone: Option<&'a str>,
}

/// The keyword `text` of scenario key `key`, or an error listing the valid ones.
fn keyword<K: wbc_spec::Keyword>(key: &str, text: &str) -> Result<K, ScenarioError> {
    K::from_keyword(text).ok_or_else(|| {
        let all: Vec<&str> = K::VARIANTS.iter().map(|v| v.0).collect();
        ScenarioError::Invalid(format!(
            "`{key}` = \"{text}\": expected one of {}",
            all.join(", ")
        ))
    })
}

/// [`compile_spec`] with the lines of `with` replaced.
pub fn compile_spec_as(spec: &Path, with: &Overrides<'_>) -> Result<Program, ScenarioError> {
    let formulation = with
        .formulation
        .map(|f| keyword::<wbc_spec::Formulation>("formulation", f))
        .transpose()?;
    let backend = with
        .backend
        .map(|b| keyword::<wbc_spec::Backend>("backend", b))
        .transpose()?;
    let cone = with
        .cone
        .map(|c| keyword::<wbc_spec::Cone>("cone", c))
        .transpose()?;
    let mut sources = wbc_spec::SourceMap::new();
    let fail = |d: wbc_spec::Diagnostics, sources: &wbc_spec::SourceMap| {
        ScenarioError::Invalid(format!(
            "{} does not compile:\n{}",
            spec.display(),
            d.render(sources)
        ))
    };
    let (mut parsed, _) = wbc_spec::load(spec, &mut sources).map_err(|d| fail(d, &sources))?;
    if let Some(f) = formulation {
        parsed.controller.formulation.value = f;
    }
    if let Some(b) = backend {
        parsed.controller.solver.backend.value = b;
    }
    if let Some(c) = cone {
        for contact in &mut parsed.contacts {
            contact.cone.value = c;
        }
    }
    match wbc_compiler::compile::compile(&parsed, &mut sources) {
        Ok((p, _warnings)) => Ok(p),
        Err(d) => Err(fail(d, &sources)),
    }
}

/// A reference's own consistency: a sinusoid or waypoints, `over` naming a contact of `program`.
fn check_reference(r: &Reference, program: &Program) -> Result<(), ScenarioError> {
    if r.sinusoid.is_some() != r.waypoints.is_empty() {
        return Err(ScenarioError::Invalid(format!(
            "reference of `{}`: give either a sinusoid or waypoints",
            r.task
        )));
    }
    for w in &r.waypoints {
        if w.at.is_some() && w.over.is_some() {
            return Err(ScenarioError::Invalid(format!(
                "reference of `{}`: waypoint at {} s has both `at` and `over`; give one",
                r.task, w.t
            )));
        }
        if let Some(a) = w.at {
            if !a.iter().all(|x| x.is_finite()) {
                return Err(ScenarioError::Invalid(format!(
                    "reference of `{}`: waypoint at {} s: `at` = {a:?} must be finite",
                    r.task, w.t
                )));
            }
        }
        if let Some(c) = &w.over {
            if !program.contacts.iter().any(|x| &x.name == c) {
                return Err(ScenarioError::Invalid(format!(
                    "waypoint over unknown contact `{c}`"
                )));
            }
        }
    }
    Ok(())
}

/// A `[walk]` error as a scenario error naming the key.
pub(crate) fn walk_error(e: wbc_gait::GaitError) -> ScenarioError {
    match e {
        wbc_gait::GaitError::Invalid { key, why } => {
            ScenarioError::Invalid(format!("[walk] `{key}`: {why}"))
        }
        other => ScenarioError::Invalid(format!("[walk]: {other}")),
    }
}

impl Scenario {
    /// Where the program comes from, for reports.
    pub fn program_source(&self) -> String {
        format!("compiled from {}", self.spec_path().display())
    }

    /// The `--short` version: shorter, every event time scaled.
    pub fn shortened(&self) -> Scenario {
        let mut s = self.clone();
        let k = self.short.time_scale;
        s.duration = self.short.duration.min(self.duration);
        for r in &mut s.reference {
            for w in &mut r.waypoints {
                w.t *= k;
            }
            if let Some(sin) = &mut r.sinusoid {
                sin.start *= k;
                sin.ramp *= k;
            }
        }
        for e in &mut s.contact_event {
            e.t *= k;
            e.ramp *= k;
        }
        for p in &mut s.push {
            p.start *= k;
        }
        if let Some(h) = &mut s.handover {
            h.t *= k;
            for r in &mut h.reference {
                for w in &mut r.waypoints {
                    w.t *= k;
                }
                if let Some(sin) = &mut r.sinusoid {
                    sin.start *= k;
                    sin.ramp *= k;
                }
            }
        }
        if let (Some(w), Some(n)) = (&mut s.walk, self.short.walk_steps) {
            if w.steps.is_some() {
                w.steps = Some(n);
            } else {
                w.footstep.truncate(n);
            }
        }
        s
    }

    /// Checks names against a program (tasks, contacts).
    pub fn check(&self, program: &Program) -> Result<(), ScenarioError> {
        for r in &self.reference {
            if !program.tasks.iter().any(|t| t.name == r.task) {
                return Err(ScenarioError::Invalid(format!(
                    "reference for unknown task `{}`",
                    r.task
                )));
            }
            check_reference(r, program)?;
        }
        for e in &self.contact_event {
            if e.active.is_none() && e.fmax.is_none() && e.fmin.is_none() {
                return Err(ScenarioError::Invalid(format!(
                    "event at {} s for `{}` changes nothing (give `active`, `fmax` and/or `fmin`)",
                    e.t, e.contact
                )));
            }
            if !program.contacts.iter().any(|c| c.name == e.contact) {
                return Err(ScenarioError::Invalid(format!(
                    "event for unknown contact `{}`",
                    e.contact
                )));
            }
        }
        if let Some(t) = &self.table {
            t.check_program(program)?;
        }
        let ratio = program.dt / self.sim.timestep;
        if (ratio - ratio.round()).abs() > 1e-9 || ratio.round() < 1.0 {
            return Err(ScenarioError::Invalid(format!(
                "the controller period {} s is not a multiple of the MuJoCo step {} s",
                program.dt, self.sim.timestep
            )));
        }
        Ok(())
    }
}
