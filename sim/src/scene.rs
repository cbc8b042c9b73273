//! The MuJoCo model of a closed-loop run: the robot from the program's URDF ([`crate::load`]),
//! contact geometry at the soles consistent with the program's contacts, friction, time step.
//!
//! * Every robot geom collides with the floor only (`contype 0, conaffinity 1`; the floor keeps
//!   `contype 1`): no self-collision. A `[table]` ([`crate::table`]) adds a box that collides with
//!   every robot geom and a sphere pad on each table contact.
//! * Soles ([`SoleGeometry`]): `Box` disables the collision geoms of the links rigidly attached to
//!   the contact frame and adds a 2 cm thick box whose bottom face is the program's sole polygon
//!   (its bounding rectangle) in the contact frame's x-y plane; `Urdf` keeps the URDF's collision
//!   geoms (G1's four spheres per foot) and checks their lowest points against the sole; `Auto`
//!   picks `Urdf` when the foot links hold at least three spheres.
//! * Friction: every geom gets `(mu, 0.005, 0.0001)` (MuJoCo takes the larger of two geoms').
//! * Joint damping and frictionloss of the URDF: off by default (the controller does not model
//!   them).

use std::path::{Path, PathBuf};

use mujoco_rs::prelude::*;
use serde::Deserialize;
use wbc_runtime::dynamics::{forward_placements, frame_placement, Data};
use wbc_runtime::model::Model;
use wbc_runtime::program::{ContactModel, Program};
use wbc_runtime::spatial::{Se3, V3};

use crate::load::{urdf_spec, LoadError, LoadOptions, FLOOR};
use crate::pads::{PadOptions, PadPair};
use crate::table::{TableScene, TableSpec};
use crate::terrain::TerrainSpec;

/// Geom group of the URDF's visual meshes (MuJoCo's URDF parser).
pub const VISUAL_GROUP: i32 = 1;
/// Geom group of the robot's collision geoms when the visual meshes are kept (not drawn by
/// default: MuJoCo shows groups 0–2).
pub const HIDDEN_GROUP: i32 = 3;

/// How the soles are made in MuJoCo.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum SoleGeometry {
    /// `Urdf` when the foot links have ≥ 3 sphere geoms, else `Box`.
    #[default]
    Auto,
    /// A box whose bottom face is the sole rectangle (foot collision geoms disabled).
    Box,
    /// The URDF's own collision geoms.
    Urdf,
    /// A sphere pad of a `[table]` contact ([`crate::table`]); not selectable in `[sim]`.
    #[serde(skip)]
    Pad,
}

/// MuJoCo settings of a closed-loop run.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimOptions {
    /// MuJoCo time step (s); the controller period must be a multiple of it.
    pub timestep: f64,
    /// Sliding friction of every geom (MuJoCo side).
    pub mu: f64,
    /// Keep the URDF joint damping and frictionloss.
    pub joint_damping_friction: bool,
    /// Sole geometry.
    pub sole: SoleGeometry,
    /// Elliptic friction cones (else MuJoCo's default pyramid).
    pub elliptic_cones: bool,
    /// MuJoCo's `impratio` (friction-to-normal impedance ratio; elliptic cones).
    pub impratio: f64,
    /// MuJoCo's no-slip iterations (0 = off).
    pub noslip_iterations: i32,
    /// MuJoCo's `solref` `[timeconst, dampratio]` of every contact geom (floor and robot):
    /// the contact's stiffness. MuJoCo's default `[0.02, 1]` is a soft floor: under G1's 5 cm
    /// wide sole its roll stiffness is about the robot's `m g h` (docs/method.md §6.8).
    pub solref: [f64; 2],
    /// Write the MJCF of the model here.
    #[serde(skip)]
    pub save_xml: Option<PathBuf>,
    /// `[sim.pads]`: pads and contact pairs of the `between` contacts ([`crate::pads`]).
    pub pads: PadOptions,
    /// Keep the URDF's visual meshes for rendering (`--video`, `--viewer`): they collide with
    /// nothing and carry no mass (group 1), and the robot's collision geoms move to the hidden
    /// group 3; the dynamics do not change ([`crate::video`]).
    #[serde(skip)]
    pub visual: bool,
    /// Let MuJoCo make unphysical URDF inertias physical ([`LoadOptions::balance_inertia`]):
    /// needed for Romeo, whose URDF MuJoCo refuses otherwise.
    pub balance_inertia: bool,
    /// `[sim.terrain]`: ground blocks and the floor plane's height ([`crate::terrain`]);
    /// default the flat floor at `z = 0`.
    pub terrain: TerrainSpec,
}

impl Default for SimOptions {
    fn default() -> Self {
        Self {
            timestep: 0.0005,
            mu: 1.0,
            joint_damping_friction: false,
            sole: SoleGeometry::Auto,
            elliptic_cones: false,
            impratio: 1.0,
            noslip_iterations: 0,
            solref: [0.02, 1.0],
            save_xml: None,
            pads: PadOptions::default(),
            visual: false,
            balance_inertia: false,
            terrain: TerrainSpec::default(),
        }
    }
}

/// One program contact on the MuJoCo side.
#[derive(Clone, Debug)]
pub struct Foot {
    /// Contact name.
    pub name: String,
    /// Our frame index of the contact.
    pub frame: usize,
    /// MuJoCo body carrying the contact frame (the URDF link of its body).
    pub body: usize,
    /// Contact frame in that MuJoCo body's frame.
    pub placement: Se3,
    /// MuJoCo weld id of the foot (bodies with it are rigidly attached to the sole).
    pub weld: usize,
    /// MuJoCo bodies whose floor contacts are this foot's: those of its weld (URDF scene), or
    /// the whole subtree of the foot's weld body (an MJCF plant: a passive toe is foot).
    pub members: Vec<usize>,
    /// Support polygon in the contact frame's x-y plane (counter-clockwise).
    pub polygon: Vec<[f64; 2]>,
    /// Sole geometry actually used.
    pub geometry: SoleGeometry,
    /// What was checked or built (for reports).
    pub note: String,
    /// A `between` contact (not a foot: no sole, no floor contact of its own).
    pub self_contact: bool,
    /// Its MuJoCo pads and pair, unless `[sim.pads] enabled = false`.
    pub pads: Option<PadPair>,
}

/// A compiled MuJoCo model ready for a closed loop.
pub struct Scene {
    /// The model.
    pub model: MjModel,
    /// The program's contacts, program order.
    pub feet: Vec<Foot>,
    /// Floor geom id.
    pub floor: usize,
    /// Geom ids of the `[sim.terrain]` blocks: ground, as the floor is.
    pub ground: Vec<usize>,
    /// The `[table]` and the pads of its contacts, if the scenario has one.
    pub table: Option<TableScene>,
    /// The body of the free joint (the robot's root).
    pub root_body: usize,
    /// MuJoCo joints the controller does not know, left passive (an MJCF plant).
    pub passive_joints: Vec<String>,
    /// The MJCF file of a `[plant] model`; `None` for the URDF scene.
    pub mjcf: Option<PathBuf>,
    /// What `[plant.error]` changed, one line each (for reports).
    pub notes: Vec<String>,
}

impl Scene {
    /// Whether geom `g` is ground: the floor or a terrain block.
    pub fn is_ground(&self, g: usize) -> bool {
        g == self.floor || self.ground.contains(&g)
    }
}

/// Placement of each frame at the neutral configuration (world = root).
fn neutral_placements(model: &Model) -> Vec<Se3> {
    let mut data = Data::new(model);
    forward_placements(model, &mut data, &model.neutral());
    (0..model.frames.len())
        .map(|f| frame_placement(model, &data, f))
        .collect()
}

/// Convex hull of 2D points, counter-clockwise.
pub fn convex_hull(points: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let mut p = points.to_vec();
    p.sort_by(|a, b| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal));
    p.dedup();
    if p.len() < 3 {
        return p;
    }
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let mut lower: Vec<[f64; 2]> = Vec::new();
    for &q in &p {
        while lower.len() >= 2 && cross(lower[lower.len() - 2], lower[lower.len() - 1], q) <= 0.0 {
            lower.pop();
        }
        lower.push(q);
    }
    let mut upper: Vec<[f64; 2]> = Vec::new();
    for &q in p.iter().rev() {
        while upper.len() >= 2 && cross(upper[upper.len() - 2], upper[upper.len() - 1], q) <= 0.0 {
            upper.pop();
        }
        upper.push(q);
    }
    lower.pop();
    upper.pop();
    lower.extend(upper);
    lower
}

/// Signed distance of `p` to the boundary of the convex polygon (counter-clockwise): positive
/// inside.
pub fn polygon_margin(polygon: &[[f64; 2]], p: [f64; 2]) -> f64 {
    let n = polygon.len();
    if n < 3 {
        return f64::NEG_INFINITY;
    }
    (0..n)
        .map(|i| {
            let a = polygon[i];
            let b = polygon[(i + 1) % n];
            let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
            let len = (ex * ex + ey * ey).sqrt();
            // Inward normal of a counter-clockwise edge: (−ey, ex).
            (-(ey) * (p[0] - a[0]) + ex * (p[1] - a[1])) / len
        })
        .fold(f64::INFINITY, f64::min)
}

/// Height of the sole plane along the contact frame's z: the corners' mean z for four forces,
/// else 0.
pub fn contact_plane_z(model: &ContactModel) -> f64 {
    match model {
        ContactModel::FourForces { corners } if !corners.is_empty() => {
            corners.iter().map(|c| c.z).sum::<f64>() / corners.len() as f64
        }
        _ => 0.0,
    }
}

/// The support polygon of a contact model, in its frame's x-y plane.
pub fn contact_polygon(model: &ContactModel) -> Vec<[f64; 2]> {
    match model {
        ContactModel::WrenchCone {
            half_size: [dx, dy],
        } => {
            vec![[-dx, -dy], [*dx, -dy], [*dx, *dy], [-dx, *dy]]
        }
        ContactModel::FourForces { corners } => {
            convex_hull(&corners.iter().map(|c| [c.x, c.y]).collect::<Vec<_>>())
        }
        ContactModel::Point => {
            let e = 1e-3;
            vec![[-e, -e], [e, -e], [e, e], [-e, e]]
        }
    }
}

fn edit(e: MjEditError) -> LoadError {
    LoadError::Edit(format!("{e:?}"))
}

/// Builds the MuJoCo model of `program`'s robot (URDF at `urdf`) for a closed loop.
pub fn build_scene(
    urdf: &Path,
    program: &Program,
    options: &SimOptions,
) -> Result<Scene, LoadError> {
    build_scene_with(urdf, program, options, None)
}

/// [`build_scene`] with a `[table]`: the table box and a pad per table contact
/// ([`crate::table`]) instead of a sole.
pub fn build_scene_with(
    urdf: &Path,
    program: &Program,
    options: &SimOptions,
    table: Option<&TableSpec>,
) -> Result<Scene, LoadError> {
    let model = &program.model;
    let load = LoadOptions {
        meshes: true,
        joint_damping_friction: options.joint_damping_friction,
        discard_visual: !options.visual,
        balance_inertia: options.balance_inertia,
        ..LoadOptions::default()
    };
    let mut spec = urdf_spec(urdf, &load)?;
    {
        let opt = spec.option_mut();
        opt.timestep = options.timestep;
        opt.cone = if options.elliptic_cones { 1 } else { 0 };
        opt.impratio = options.impratio;
        opt.noslip_iterations = options.noslip_iterations;
    }
    let friction = [options.mu, 0.005, 0.0001];
    for geom in spec.geom_iter_mut() {
        if geom.name() == FLOOR {
            geom.set_contype(1);
            geom.set_conaffinity(1);
        } else if geom.group() == VISUAL_GROUP {
            // MuJoCo's URDF parser puts `<visual>` geoms in group 1 without contacts.
            geom.set_contype(0);
            geom.set_conaffinity(0);
            continue;
        } else {
            if options.visual {
                geom.set_group(HIDDEN_GROUP);
            }
            geom.set_contype(0);
            geom.set_conaffinity(1);
        }
        *geom.friction_mut() = friction;
        *geom.solref_mut() = options.solref;
    }

    let placements = neutral_placements(model);
    let mut feet = Vec::new();
    for c in &program.contacts {
        if c.other_frame.is_some() {
            feet.push(self_contact(
                &mut spec,
                model,
                c,
                &placements,
                &options.pads,
            )?);
            continue;
        }
        let frame = &model.frames[c.frame];
        let body_name = model.bodies[frame.body].name.clone();
        let link_frame = model.frame_index(&body_name).ok_or_else(|| {
            LoadError::Edit(format!(
                "no frame for the link `{body_name}` of contact `{}`",
                c.name
            ))
        })?;
        let placement = placements[link_frame]
            .inverse()
            .compose(&placements[c.frame]);
        if let Some(tb) = table.filter(|t| t.has(&c.name)) {
            feet.push(crate::table::add_pad(
                &mut spec, c, &body_name, &placement, tb,
            )?);
            continue;
        }
        // The URDF links merged into the contact's body: MuJoCo bodies rigidly attached to it.
        let links: Vec<String> = model
            .frames
            .iter()
            .filter(|f| f.body == frame.body)
            .map(|f| f.name.clone())
            .collect();
        let mut spheres = Vec::new();
        for link in &links {
            if let Some(b) = spec.body_mut(link) {
                // Sphere positions in the link frame: only the contact body's own link is checked
                // (other links of the foot would need their own placement).
                for g in b.geom_iter_mut(false) {
                    if g.type_() == MjtGeomBase::mjGEOM_SPHERE && *link == body_name {
                        spheres.push((*g.pos(), g.size()[0]));
                    }
                }
            }
        }
        let polygon = contact_polygon(&c.model);
        let plane = contact_plane_z(&c.model);
        let geometry = match options.sole {
            SoleGeometry::Auto if spheres.len() >= 3 => SoleGeometry::Urdf,
            SoleGeometry::Auto => SoleGeometry::Box,
            g => g,
        };
        let note = match geometry {
            SoleGeometry::Box => {
                for link in &links {
                    if let Some(b) = spec.body_mut(link) {
                        for g in b.geom_iter_mut(false) {
                            g.set_contype(0);
                            g.set_conaffinity(0);
                        }
                    }
                }
                let (xmin, xmax) = minmax(polygon.iter().map(|p| p[0]));
                let (ymin, ymax) = minmax(polygon.iter().map(|p| p[1]));
                let hz = 0.01;
                let centre = V3::new((xmin + xmax) / 2.0, (ymin + ymax) / 2.0, plane + hz);
                let pos = placement.act_point(&centre);
                let q = placement.quaternion();
                let body = spec.body_mut(&body_name).ok_or(LoadError::NoRoot)?;
                let g = body.add_geom();
                g.set_type(MjtGeomBase::mjGEOM_BOX);
                *g.size_mut() = [(xmax - xmin) / 2.0, (ymax - ymin) / 2.0, hz];
                *g.pos_mut() = [pos.x, pos.y, pos.z];
                *g.quat_mut() = [q.w, q.i, q.j, q.k];
                *g.friction_mut() = friction;
                *g.solref_mut() = options.solref;
                g.set_contype(0);
                g.set_conaffinity(1);
                g.set_name(&format!("{}_sole", c.name)).map_err(edit)?;
                format!(
                    "box {:.3} × {:.3} m at the sole frame (bottom face = the program's sole rectangle)",
                    xmax - xmin,
                    ymax - ymin
                )
            }
            _ => {
                // Lowest sphere points in the contact frame: on its plane, inside the polygon?
                let inv = placement.inverse();
                let mut worst_z: f64 = 0.0;
                let mut worst_out: f64 = 0.0;
                for (p, r) in &spheres {
                    let local = inv.act_point(&V3::new(p[0], p[1], p[2]));
                    let bottom = local - V3::z() * *r;
                    worst_z = worst_z.max((bottom.z - plane).abs());
                    worst_out = worst_out.max(-polygon_margin(&polygon, [bottom.x, bottom.y]));
                }
                format!(
                    "{} URDF spheres; their lowest points are {:.1} mm off the sole plane and at most \
                     {:.1} mm outside the program's sole",
                    spheres.len(),
                    worst_z * 1e3,
                    worst_out.max(0.0) * 1e3
                )
            }
        };
        feet.push(Foot {
            name: c.name.clone(),
            frame: c.frame,
            body: 0,
            placement,
            weld: 0,
            members: Vec::new(),
            polygon,
            geometry,
            note,
            self_contact: false,
            pads: None,
        });
    }
    if let Some(tb) = table {
        crate::table::add_table(&mut spec, tb)?;
    }
    if !options.terrain.is_flat() {
        crate::terrain::add_terrain(&mut spec, &options.terrain, friction, options.solref)?;
    }
    if options.visual {
        crate::video::look::dress(&mut spec);
    }
    let mj = spec
        .compile()
        .map_err(|e| LoadError::Compile(format!("{e:?}")))?;
    if let Some(out) = &options.save_xml {
        crate::load::save_xml(&spec, out)?;
    }
    for (foot, c) in feet.iter_mut().zip(&program.contacts) {
        let name = &model.bodies[model.frames[c.frame].body].name;
        foot.body = mj
            .name_to_id(MjtObjBase::mjOBJ_BODY, name)
            .ok_or_else(|| LoadError::Edit(format!("MuJoCo has no body `{name}`")))?;
        foot.weld = mj.body_weldid()[foot.body] as usize;
        foot.members = (0..mj.ffi().nbody as usize)
            .filter(|&b| mj.body_weldid()[b] as usize == foot.weld)
            .collect();
        if let Some(p) = &mut foot.pads {
            crate::pads::resolve(p, &mj)?;
        }
    }
    let floor = mj
        .name_to_id(MjtObjBase::mjOBJ_GEOM, FLOOR)
        .ok_or_else(|| LoadError::Edit("no floor".into()))?;
    let table = match table {
        Some(tb) => Some(crate::table::resolve(&mj, tb, &feet)?),
        None => None,
    };
    let root_body = crate::mjcf::root_body(&mj);
    let ground = crate::terrain::block_geoms(&mj, &options.terrain)?;
    Ok(Scene {
        model: mj,
        feet,
        floor,
        ground,
        table,
        root_body,
        passive_joints: Vec::new(),
        mjcf: None,
        notes: Vec::new(),
    })
}

/// The [`Foot`] of a `between` contact, with its pads added to `spec` unless disabled.
fn self_contact(
    spec: &mut MjSpec,
    model: &Model,
    c: &wbc_runtime::program::ContactProgram,
    placements: &[Se3],
    options: &PadOptions,
) -> Result<Foot, LoadError> {
    let body = model.frames[c.frame].body;
    let link = model.frame_index(&model.bodies[body].name).ok_or_else(|| {
        LoadError::Edit(format!(
            "no frame for the first link of contact `{}`",
            c.name
        ))
    })?;
    let pads = if options.enabled {
        let q = crate::pads::touch_configuration(model, options)?;
        Some(crate::pads::add_pads(spec, model, c, &q, options)?)
    } else {
        None
    };
    let note = match &pads {
        Some(_) => format!(
            "self-contact: box pads {:.3} × {:.3} × {:.3} m on both links, meeting on the contact \
             plane at {:?}, explicit contact pair",
            2.0 * options.half_size[0],
            2.0 * options.half_size[1],
            options.thickness,
            options.touch
        ),
        None => "self-contact: no pads ([sim.pads] enabled = false)".to_string(),
    };
    Ok(Foot {
        name: c.name.clone(),
        frame: c.frame,
        body: 0,
        placement: placements[link].inverse().compose(&placements[c.frame]),
        weld: 0,
        members: Vec::new(),
        polygon: contact_polygon(&c.model),
        geometry: SoleGeometry::Urdf,
        note,
        self_contact: true,
        pads,
    })
}

fn minmax(it: impl Iterator<Item = f64>) -> (f64, f64) {
    it.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
        (a.min(x), b.max(x))
    })
}
