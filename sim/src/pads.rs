//! Self-collision pads: the MuJoCo side of a program's `between` contacts (docs/method.md §6,
//! self-collision support).
//!
//! MuJoCo never collides a body with its parent, and our scene lets robot geoms touch the floor
//! only, so a thigh cannot rest on its calf by itself. For each `between` contact this module adds
//! two box pads, one on each link, and an explicit `<contact><pair>` between them (pairs bypass
//! both filters). The pads meet on the program's contact plane — through the contact point,
//! normal to the contact normal — at a *touch configuration* ([`PadOptions::touch`]: the standing
//! pose with the given joint angles): the pad on the contact's first link lies on the normal's
//! side of the plane (the normal points into that link), the other pad on the other side, each
//! [`PadOptions::thickness`] thick. They model cushions fitted to the robot: TALOS's collision
//! shells are ≈ 6 cm from the thigh and calf axes, which do not reach the plane at the squat's
//! knee angle (see `examples/talos_squat_pads.toml`).
//!
//! [`pair_force`] measures what MuJoCo carries through a pair (the force on the first link).

use std::collections::BTreeMap;

use mujoco_rs::prelude::*;
use nalgebra::{Matrix3, Vector3};
use serde::Deserialize;
use wbc_runtime::dynamics::{forward_placements, frame_placement, Data};
use wbc_runtime::model::Model;
use wbc_runtime::program::ContactProgram;
use wbc_runtime::spatial::{Se3, V3};

use crate::load::LoadError;

/// `[sim.pads]`: the pads of the `between` contacts.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PadOptions {
    /// Build the pads and their pairs (`false`: no pad, the links pass through each other as
    /// before, e.g. for the baseline of a comparison).
    pub enabled: bool,
    /// Pad thickness along the contact normal (m), each pad.
    pub thickness: f64,
    /// Half extents of each pad in the contact plane (m).
    pub half_size: [f64; 2],
    /// Joint angles (rad) of the touch configuration, by joint name; the other joints stay at
    /// zero (they do not move the two links relative to each other).
    pub touch: BTreeMap<String, f64>,
    /// Sliding friction of the pair.
    pub mu: f64,
}

impl Default for PadOptions {
    fn default() -> Self {
        Self {
            enabled: true,
            thickness: 0.025,
            half_size: [0.04, 0.04],
            touch: BTreeMap::new(),
            mu: 1.0,
        }
    }
}

/// The two pad geoms of one `between` contact (names; ids once compiled).
#[derive(Clone, Debug)]
pub struct PadPair {
    /// Geom names: on the contact's first link, on the other link.
    pub names: [String; 2],
    /// MuJoCo geom ids (set after compilation).
    pub geoms: [usize; 2],
    /// The contact normal in the first link's contact frame.
    pub normal: V3,
}

/// The touch configuration: the neutral one with the joint angles of `options.touch`.
pub fn touch_configuration(model: &Model, options: &PadOptions) -> Result<Vec<f64>, LoadError> {
    let mut q = model.neutral();
    for (name, &angle) in &options.touch {
        let k = model.joint_index(name).ok_or_else(|| {
            LoadError::Edit(format!("[sim.pads] touch: no joint `{name}` in the model"))
        })?;
        if !angle.is_finite() {
            return Err(LoadError::Edit(format!(
                "[sim.pads] touch: `{name}` = {angle} is not finite"
            )));
        }
        q[model.joint_q_index(k)] = angle;
    }
    Ok(q)
}

/// Adds the pads of `between` contact `c` and their pair to `spec`, placed at configuration `q`.
pub fn add_pads(
    spec: &mut MjSpec,
    model: &Model,
    c: &ContactProgram,
    q: &[f64],
    options: &PadOptions,
) -> Result<PadPair, LoadError> {
    let t = options.thickness;
    let [hx, hy] = options.half_size;
    if !(t > 0.0 && hx > 0.0 && hy > 0.0 && t.is_finite() && hx.is_finite() && hy.is_finite()) {
        return Err(LoadError::Edit(format!(
            "[sim.pads]: thickness {t} m and half_size [{hx}, {hy}] m must be positive"
        )));
    }
    let other = c.other_frame.ok_or_else(|| {
        LoadError::Edit(format!("contact `{}` is not a `between` contact", c.name))
    })?;
    let mut data = Data::new(model);
    forward_placements(model, &mut data, q);
    let x = frame_placement(model, &data, c.frame);
    let n_local = c.normal.unwrap_or_else(V3::z).normalize();
    let n = x.rot * n_local;
    // Pad axes: z along the normal.
    let rot = *nalgebra::Rotation3::rotation_between(&V3::z(), &n)
        .unwrap_or_else(nalgebra::Rotation3::identity)
        .matrix();
    let bodies = [model.frames[c.frame].body, model.frames[other].body];
    let names = [format!("{}_pad_a", c.name), format!("{}_pad_b", c.name)];
    for (side, (&body, name)) in bodies.iter().zip(&names).enumerate() {
        let sign = if side == 0 { 1.0 } else { -1.0 };
        let centre = Se3::new(rot, x.trans + n * (sign * t / 2.0));
        // MuJoCo's body frame is the URDF link's frame (our bodies turn joint axes onto z).
        let link = &model.bodies[body].name;
        let link_frame = model
            .frame_index(link)
            .ok_or_else(|| LoadError::Edit(format!("no frame for the link `{link}` of a pad")))?;
        let local = frame_placement(model, &data, link_frame)
            .inverse()
            .compose(&centre);
        let b = spec
            .body_mut(link)
            .ok_or_else(|| LoadError::Edit(format!("MuJoCo has no body `{link}` for a pad")))?;
        let g = b.add_geom();
        g.set_type(MjtGeomBase::mjGEOM_BOX);
        *g.size_mut() = [hx, hy, t / 2.0];
        *g.pos_mut() = [local.trans.x, local.trans.y, local.trans.z];
        let qu = local.quaternion();
        *g.quat_mut() = [qu.w, qu.i, qu.j, qu.k];
        // Only the explicit pair below collides them (not with the floor, not with other geoms).
        g.set_contype(0);
        g.set_conaffinity(0);
        g.set_name(name)
            .map_err(|e| LoadError::Edit(format!("{e:?}")))?;
    }
    let pair = spec.add_pair();
    pair.set_geomname1(&names[0]);
    pair.set_geomname2(&names[1]);
    pair.set_condim(3);
    *pair.friction_mut() = [options.mu, options.mu, 0.005, 0.0001, 0.0001];
    Ok(PadPair {
        names,
        geoms: [0, 0],
        normal: n_local,
    })
}

/// Resolves the pad geom ids in the compiled model.
pub fn resolve(pair: &mut PadPair, mj: &MjModel) -> Result<(), LoadError> {
    for (id, name) in pair.geoms.iter_mut().zip(&pair.names) {
        *id = mj
            .name_to_id(MjtObjBase::mjOBJ_GEOM, name)
            .ok_or_else(|| LoadError::Edit(format!("MuJoCo has no geom `{name}`")))?;
    }
    Ok(())
}

/// Net force MuJoCo's contacts between the two pads exert on the first pad (world axes, N) and
/// whether they touch.
pub fn pair_force(pair: &PadPair, data: &MjData<&MjModel>) -> (Vector3<f64>, bool) {
    let mut total = Vector3::zeros();
    let mut touching = false;
    for i in 0..data.ffi().ncon as usize {
        let c = &data.contact()[i];
        let (g1, g2) = (c.geom1 as usize, c.geom2 as usize);
        let on_a = if g1 == pair.geoms[0] && g2 == pair.geoms[1] {
            false
        } else if g1 == pair.geoms[1] && g2 == pair.geoms[0] {
            true
        } else {
            continue;
        };
        touching = true;
        let local = data.contact_force(i);
        let fr = &c.frame;
        let frame = Matrix3::new(
            fr[0], fr[3], fr[6], fr[1], fr[4], fr[7], fr[2], fr[5], fr[8],
        );
        // The contact force acts on geom2 along the frame (normal from geom1 to geom2).
        let f = frame * Vector3::new(local[0], local[1], local[2]);
        total += if on_a { f } else { -f };
    }
    (total, touching)
}
