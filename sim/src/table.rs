//! `[table]`: a static box in the MuJoCo world (a table top) and a pad on every program contact
//! that rests on it (a hand), plus the measurements of those contacts (slip of the pad on the
//! table, normal force and friction use from MuJoCo's contacts, robot geoms touching the table).
//!
//! ```toml
//! [table]
//! top = 0.70                  # height of the top face (m, world z)
//! center = [0.45, -0.20]      # centre of the top, world x, y (m)
//! size = [0.40, 0.60]         # extent along world x, y (m)
//! thickness = 0.04            # the box spans [top − thickness, top]; the space below is free
//! mu = 0.8                    # friction of the top and of the pads (MuJoCo side)
//! contacts = ["right_hand"]   # program contacts that rest on it (inactive at start)
//! pad_radius = 0.02           # radius of each contact's pad sphere (m)
//! pad_depth = 0.17            # the pad's lowest point below the contact frame origin (m)
//! ```
//!
//! Collisions: the table is one box geom on the world body with `contype = conaffinity = 1`, so
//! it collides with *every* robot geom (robot geoms have `contype 0, conaffinity 1`: they collide
//! with the floor and the table, never with each other). Each table contact gets a sphere pad on
//! the body of its frame, whose lowest point along the contact normal lies `pad_depth` below the
//! frame origin. Table contacts on the pad are the contact's measured force; a table contact on
//! any other robot geom is recorded as an intrusion ([`crate::run::Sample::table_contact`]).
//! The contact's other collision geoms stay on: a gripper that tilts until its fingers touch the
//! table shows up as an intrusion instead of passing through.
//!
//! The controller's point contact acts at the frame origin. For TALOS's `gripper_right_base_link`
//! (the flange of the gripper, its `z` axis up the forearm, the three fixed fingertips down to
//! 0.152 m along −z) no URDF frame lies on the gripper's surface: the pad sits under the closed
//! fingertips (`pad_depth = 0.17`), on the line of the contact normal, so a normal force along
//! the gripper axis acts on the same line in both; a friction force `f_t` at the pad is the
//! controller's force at the origin plus an unmodelled moment `pad_depth · |f_t|` that the arm
//! holds. The slip is measured at the pad's lowest point.

use std::collections::BTreeSet;

use mujoco_rs::prelude::*;
use serde::Deserialize;
use wbc_runtime::program::{ContactProgram, Program};
use wbc_runtime::spatial::{Se3, V3};

use crate::load::LoadError;
use crate::scenario::ScenarioError;
use crate::scene::{contact_polygon, Foot, SoleGeometry};

/// Name of the table geom in the MuJoCo model.
pub const TABLE: &str = "table";

/// Thickness of a box pad (m).
pub const PAD_THICKNESS: f64 = 0.01;

/// The `[table]` section of a scenario.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TableSpec {
    /// Height of the top face (m, world z).
    pub top: f64,
    /// Centre of the top, world x, y (m).
    pub center: [f64; 2],
    /// Extent along world x and y (m).
    pub size: [f64; 2],
    /// Thickness (m): the box spans `[top − thickness, top]`; below it is free space.
    #[serde(default = "default_thickness")]
    pub thickness: f64,
    /// Sliding friction of the top and of the pads (MuJoCo side).
    #[serde(default = "default_mu")]
    pub mu: f64,
    /// Program contacts that rest on the table: each gets a pad; all must be inactive at start.
    pub contacts: Vec<String>,
    /// Radius of each pad sphere (m).
    #[serde(default = "default_pad_radius")]
    pub pad_radius: f64,
    /// A flat pad instead of a sphere: a box with this extent (m) along the contact frame's
    /// x and y (the tangent plane when the normal is the frame's z), 1 cm thick.
    #[serde(default)]
    pub pad_size: Option<[f64; 2]>,
    /// Depth of the pad's lowest point below the contact frame origin, along −normal (m).
    #[serde(default)]
    pub pad_depth: f64,
}

fn default_thickness() -> f64 {
    0.04
}
fn default_mu() -> f64 {
    0.8
}
fn default_pad_radius() -> f64 {
    0.02
}

fn invalid(msg: String) -> ScenarioError {
    ScenarioError::Invalid(format!("[table] {msg}"))
}

impl TableSpec {
    /// The section's own values: finite, positive sizes, the box above the floor, named contacts.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        let finite = |key: &str, v: f64| {
            if v.is_finite() {
                Ok(())
            } else {
                Err(invalid(format!("`{key}` = {v}: must be finite")))
            }
        };
        let positive = |key: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(invalid(format!("`{key}` = {v}: must be finite and > 0")))
            }
        };
        finite("top", self.top)?;
        finite("center[0]", self.center[0])?;
        finite("center[1]", self.center[1])?;
        positive("size[0]", self.size[0])?;
        positive("size[1]", self.size[1])?;
        positive("thickness", self.thickness)?;
        positive("mu", self.mu)?;
        positive("pad_radius", self.pad_radius)?;
        if let Some([x, y]) = self.pad_size {
            positive("pad_size[0]", x)?;
            positive("pad_size[1]", y)?;
        }
        if !(self.pad_depth.is_finite() && self.pad_depth >= 0.0) {
            return Err(invalid(format!(
                "`pad_depth` = {}: must be finite and ≥ 0",
                self.pad_depth
            )));
        }
        if self.top - self.thickness < 0.0 {
            return Err(invalid(format!(
                "`top` = {} m with `thickness` = {} m: the box would reach below the floor",
                self.top, self.thickness
            )));
        }
        if self.contacts.is_empty() {
            return Err(invalid(
                "`contacts` is empty: name the program contacts that rest on the table".into(),
            ));
        }
        let mut seen = BTreeSet::new();
        for c in &self.contacts {
            if !seen.insert(c) {
                return Err(invalid(format!("`contacts`: `{c}` is listed twice")));
            }
        }
        Ok(())
    }

    /// Against the program: every listed contact exists and is inactive at start (the robot
    /// starts with its hands off the table; a `[[contact_event]]` activates them).
    pub fn check_program(&self, program: &Program) -> Result<(), ScenarioError> {
        for name in &self.contacts {
            let Some(c) = program.contacts.iter().find(|c| &c.name == name) else {
                return Err(invalid(format!(
                    "`contacts`: the program has no contact `{name}` (it has: {})",
                    program
                        .contacts
                        .iter()
                        .map(|c| c.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                )));
            };
            if c.active {
                return Err(invalid(format!(
                    "`contacts`: `{name}` is active at start, but the robot starts off the table: \
                     give it `active = false` in the spec and activate it with a \
                     `[[contact_event]]` once the hand is on the top"
                )));
            }
            if c.other_frame.is_some() {
                return Err(invalid(format!(
                    "`contacts`: `{name}` is a self-contact (`between`), not a contact with the \
                     table"
                )));
            }
        }
        Ok(())
    }

    /// Whether `name` rests on the table.
    pub fn has(&self, name: &str) -> bool {
        self.contacts.iter().any(|c| c == name)
    }
}

/// The table in a compiled scene.
#[derive(Clone, Debug)]
pub struct TableScene {
    /// The section it was built from.
    pub spec: TableSpec,
    /// MuJoCo geom id of the table.
    pub geom: usize,
    /// `(foot index, pad geom id)` per table contact.
    pub pads: Vec<(usize, usize)>,
}

impl TableScene {
    /// The foot (program contact) whose pad is geom `g`.
    pub fn pad_foot(&self, g: usize) -> Option<usize> {
        self.pads.iter().find(|p| p.1 == g).map(|p| p.0)
    }

    /// Whether foot `f` rests on the table.
    pub fn is_table_foot(&self, f: usize) -> bool {
        self.pads.iter().any(|p| p.0 == f)
    }
}

fn edit(e: MjEditError) -> LoadError {
    LoadError::Edit(format!("{e:?}"))
}

/// Name of the pad geom of contact `contact`.
pub fn pad_name(contact: &str) -> String {
    format!("{contact}_pad")
}

/// Adds the table box to the world body of `spec`.
pub fn add_table(spec: &mut MjSpec, table: &TableSpec) -> Result<(), LoadError> {
    let g = spec.world_body_mut().add_geom();
    g.set_type(MjtGeomBase::mjGEOM_BOX);
    *g.size_mut() = [
        table.size[0] / 2.0,
        table.size[1] / 2.0,
        table.thickness / 2.0,
    ];
    *g.pos_mut() = [
        table.center[0],
        table.center[1],
        table.top - table.thickness / 2.0,
    ];
    *g.friction_mut() = [table.mu, 0.005, 0.0001];
    g.set_contype(1);
    g.set_conaffinity(1);
    g.set_name(TABLE).map_err(edit)
}

/// Unit contact normal of `c` in its frame (the frame's `z` unless the spec gives one).
pub fn contact_normal(c: &ContactProgram) -> V3 {
    c.normal
        .map(|n| n / n.norm().max(f64::MIN_POSITIVE))
        .unwrap_or_else(V3::z)
}

/// Adds the pad of table contact `c` to MuJoCo body `body` (whose frame holds the contact frame
/// at `placement`) and returns the contact's [`Foot`]: its `placement` is the pad's lowest point
/// (the measured contact point) with the contact frame's orientation.
pub fn add_pad(
    spec: &mut MjSpec,
    c: &ContactProgram,
    body: &str,
    placement: &Se3,
    table: &TableSpec,
) -> Result<Foot, LoadError> {
    let n = contact_normal(c);
    let lowest = -n * table.pad_depth;
    // Half the pad's extent along the normal: the sphere's radius, or half the box's 1 cm.
    let (r, shape) = match table.pad_size {
        Some([x, y]) => (
            PAD_THICKNESS / 2.0,
            format!("box pad {x:.3} × {y:.3} × {PAD_THICKNESS:.3} m"),
        ),
        None => (
            table.pad_radius,
            format!("sphere pad r = {:.3} m", table.pad_radius),
        ),
    };
    let centre = placement.act_point(&(n * (r - table.pad_depth)));
    let b = spec
        .body_mut(body)
        .ok_or_else(|| LoadError::Edit(format!("no MuJoCo body `{body}` for `{}`", c.name)))?;
    let g = b.add_geom();
    match table.pad_size {
        Some([x, y]) => {
            // Box axes: the contact frame's, its z along the normal only when the normal is z
            // (a tilted normal keeps the frame's axes).
            let q = placement.quaternion();
            g.set_type(MjtGeomBase::mjGEOM_BOX);
            *g.size_mut() = [x / 2.0, y / 2.0, r];
            *g.quat_mut() = [q.w, q.i, q.j, q.k];
        }
        None => {
            g.set_type(MjtGeomBase::mjGEOM_SPHERE);
            *g.size_mut() = [r, 0.0, 0.0];
        }
    }
    *g.pos_mut() = [centre.x, centre.y, centre.z];
    *g.friction_mut() = [table.mu, 0.005, 0.0001];
    g.set_contype(0);
    g.set_conaffinity(1);
    g.set_name(&pad_name(&c.name)).map_err(edit)?;
    let point = placement.compose(&Se3::new(nalgebra::Matrix3::identity(), lowest));
    Ok(Foot {
        name: c.name.clone(),
        frame: c.frame,
        body: 0,
        placement: point,
        weld: 0,
        members: Vec::new(),
        polygon: contact_polygon(&c.model),
        geometry: SoleGeometry::Pad,
        note: format!(
            "{shape}, lowest point {:.3} m below the contact frame along −normal; on a {:.2} × \
             {:.2} × {:.2} m table, top at z = {:.3} m",
            table.pad_depth, table.size[0], table.size[1], table.thickness, table.top
        ),
        self_contact: false,
        pads: None,
    })
}

/// Resolves the table's and pads' geom ids in the compiled model.
pub fn resolve(mj: &MjModel, table: &TableSpec, feet: &[Foot]) -> Result<TableScene, LoadError> {
    let geom = mj
        .name_to_id(MjtObjBase::mjOBJ_GEOM, TABLE)
        .ok_or_else(|| LoadError::Edit("no table geom".into()))?;
    let mut pads = Vec::new();
    for (f, foot) in feet.iter().enumerate() {
        if table.has(&foot.name) {
            let name = pad_name(&foot.name);
            let g = mj
                .name_to_id(MjtObjBase::mjOBJ_GEOM, &name)
                .ok_or_else(|| LoadError::Edit(format!("no pad geom `{name}`")))?;
            pads.push((f, g));
        }
    }
    Ok(TableScene {
        spec: table.clone(),
        geom,
        pads,
    })
}

/// Measured figures of the `[table]` contacts over a run.
#[derive(Clone, Debug, Default)]
pub struct TableMetrics {
    /// Largest horizontal displacement of a pad's lowest point since its activation, while it
    /// touches the table (m).
    pub max_slip: f64,
    /// Smallest measured normal force while pressed (active, from the end of its press ramp; N);
    /// `+∞` without pressed ticks.
    pub min_normal: f64,
    /// Largest measured friction use `|f_t| / (μ f_n)` while pressed (controller μ).
    pub max_friction_use: f64,
    /// Largest measured normal force while active (N).
    pub max_normal: f64,
    /// Mean measured normal force while pressed (N).
    pub mean_normal: f64,
    /// Recorded ticks while pressed.
    pub pressed_ticks: usize,
    /// First time a robot geom other than a pad touched the table (s).
    pub intrusion: Option<f64>,
}

/// The table metrics of a recording (`None` without a `[table]`), over the ticks from
/// `rec.settle` on.
pub fn table_metrics(rec: &crate::run::Recording) -> Option<TableMetrics> {
    let tb = rec.table.as_ref()?;
    let mut m = TableMetrics {
        min_normal: f64::INFINITY,
        ..TableMetrics::default()
    };
    let mut sum = 0.0;
    for s in rec.samples.iter().filter(|s| s.t >= rec.settle) {
        if s.table_contact && m.intrusion.is_none() {
            m.intrusion = Some(s.t);
        }
        for (k, f) in s.feet.iter().enumerate() {
            if !tb.contacts[k] || !f.active {
                continue;
            }
            if f.touching {
                m.max_slip = m.max_slip.max(f.slip);
            }
            m.max_normal = m.max_normal.max(f.normal);
            if s.t >= tb.pressed[k] {
                m.pressed_ticks += 1;
                sum += f.normal;
                m.min_normal = m.min_normal.min(f.normal);
                // Below the force floor the ratio is not evaluated (NaN): count it as 1.
                let fu = if f.friction_use.is_finite() {
                    f.friction_use
                } else {
                    1.0
                };
                m.max_friction_use = m.max_friction_use.max(fu);
            }
        }
    }
    if m.pressed_ticks > 0 {
        m.mean_normal = sum / m.pressed_ticks as f64;
    }
    Some(m)
}
