//! `[sim.terrain]`: ground that is not one flat floor, unknown to the controller — a ledge, a
//! narrow beam, a step — made of axis-aligned boxes, with the floor plane lowered below them.
//!
//! ```toml
//! [sim.terrain]
//! floor = -0.30                       # height of the floor plane (m, world z; default 0)
//!
//! [[sim.terrain.block]]               # ground under the right foot and behind the left one
//! from = [-1.0, -1.0, -0.30]          # one corner (m, world)
//! to = [0.05, 1.0, 0.0]               # the opposite corner; its top face is ground
//! rotate = [0.0, 3.0, 0.0]            # roll, pitch, yaw (deg) about the top face's centre
//! ```
//!
//! Every block collides with every robot geom, as the floor does, and counts as floor for the
//! measurements ([`crate::scene::Scene::is_ground`]): a sole on a block is a sole on the ground,
//! any other robot geom on it is a fall. The robot starts on the plane `z = 0`, so the top faces
//! under its soles should be there. The sole measurements (CoP, tilt) take contact points at
//! `z = 0` ([`crate::plant`]): blocks whose top is elsewhere are obstacles, not supports.

use mujoco_rs::prelude::*;
use serde::Deserialize;

use crate::load::{LoadError, FLOOR};

/// Name prefix of the block geoms in the MuJoCo model (`terrain_block_0`, …).
pub const BLOCK_PREFIX: &str = "terrain_block_";

/// The `[sim.terrain]` section.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TerrainSpec {
    /// Height of the floor plane (m, world z); below 0 it is the bottom of a drop.
    pub floor: f64,
    /// The ground blocks.
    #[serde(rename = "block")]
    pub blocks: Vec<Block>,
}

/// One axis-aligned box of ground.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Block {
    /// One corner (m, world).
    pub from: [f64; 3],
    /// The opposite corner (m, world).
    pub to: [f64; 3],
    /// Roll, pitch, yaw (deg, `R = R_z(yaw) R_y(pitch) R_x(roll)`) of the box about the centre
    /// of its top face: a pitched block is a slope through that point. Default level.
    #[serde(default)]
    pub rotate: [f64; 3],
}

impl Block {
    /// MuJoCo's `pos` and `quat` of the box: the top face's centre stays where `from`/`to` put
    /// it, the box turned about it by `rotate`.
    fn pose(&self) -> ([f64; 3], [f64; 4]) {
        let mid = |a: usize| (self.to[a] + self.from[a]) / 2.0;
        let top = self.to[2].max(self.from[2]);
        let half_z = (self.to[2] - self.from[2]).abs() / 2.0;
        let [r, p, y] = self.rotate.map(f64::to_radians);
        let q = nalgebra::UnitQuaternion::from_euler_angles(r, p, y);
        let c = nalgebra::Vector3::new(mid(0), mid(1), top)
            + q * nalgebra::Vector3::new(0.0, 0.0, -half_z);
        ([c.x, c.y, c.z], [q.w, q.i, q.j, q.k])
    }
}

impl TerrainSpec {
    /// The flat floor at `z = 0` and nothing else.
    pub fn is_flat(&self) -> bool {
        self.floor == 0.0 && self.blocks.is_empty()
    }

    /// Finite values, blocks with extent along every axis, a floor not above the start plane.
    pub fn validate(&self) -> Result<(), String> {
        if !self.floor.is_finite() || self.floor > 0.0 {
            return Err(format!(
                "[sim.terrain] floor = {}: the floor plane must lie at or below z = 0, where the \
                 robot starts (raise ground with a block instead)",
                self.floor
            ));
        }
        for (i, b) in self.blocks.iter().enumerate() {
            for a in 0..3 {
                let (lo, hi) = (b.from[a], b.to[a]);
                if !b.rotate[a].is_finite() || b.rotate[a].abs() > 90.0 {
                    return Err(format!(
                        "[[sim.terrain.block]] #{}: rotate = {:?}: angles are degrees within ±90",
                        i + 1,
                        b.rotate
                    ));
                }
                if !lo.is_finite() || !hi.is_finite() || (hi - lo).abs() < 1e-6 {
                    return Err(format!(
                        "[[sim.terrain.block]] #{} (from {:?} to {:?}): no extent along {}; \
                         `from` and `to` are opposite corners",
                        i + 1,
                        b.from,
                        b.to,
                        ["x", "y", "z"][a]
                    ));
                }
            }
        }
        Ok(())
    }
}

/// Moves the floor plane of `spec` to the terrain's height and adds its blocks to the world
/// body, with the floor's friction and `solref`.
pub fn add_terrain(
    spec: &mut MjSpec,
    terrain: &TerrainSpec,
    friction: [f64; 3],
    solref: [f64; 2],
) -> Result<(), LoadError> {
    let edit = |e: MjEditError| LoadError::Edit(format!("{e:?}"));
    for geom in spec.geom_iter_mut() {
        if geom.name() == FLOOR {
            geom.pos_mut()[2] = terrain.floor;
        }
    }
    for (i, b) in terrain.blocks.iter().enumerate() {
        let g = spec.world_body_mut().add_geom();
        g.set_type(MjtGeomBase::mjGEOM_BOX);
        let half = |a: usize| (b.to[a] - b.from[a]).abs() / 2.0;
        let (pos, quat) = b.pose();
        *g.size_mut() = [half(0), half(1), half(2)];
        *g.pos_mut() = pos;
        *g.quat_mut() = quat;
        *g.friction_mut() = friction;
        *g.solref_mut() = solref;
        g.set_contype(1);
        g.set_conaffinity(1);
        g.set_name(&format!("{BLOCK_PREFIX}{i}")).map_err(edit)?;
    }
    Ok(())
}

/// The geom ids of the blocks in the compiled model.
pub fn block_geoms(mj: &MjModel, terrain: &TerrainSpec) -> Result<Vec<usize>, LoadError> {
    (0..terrain.blocks.len())
        .map(|i| {
            let name = format!("{BLOCK_PREFIX}{i}");
            mj.name_to_id(MjtObjBase::mjOBJ_GEOM, &name)
                .ok_or_else(|| LoadError::Edit(format!("MuJoCo has no geom `{name}`")))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validation_names_the_block_and_axis() {
        let mut t = TerrainSpec {
            floor: -0.3,
            blocks: vec![Block {
                from: [0.0, -1.0, -0.3],
                to: [0.0, 1.0, 0.0],
                rotate: [0.0; 3],
            }],
        };
        let e = t.validate().unwrap_err();
        assert!(e.contains("#1") && e.contains("along x"), "{e}");
        t.blocks[0].to[0] = 0.5;
        assert!(t.validate().is_ok());
        t.blocks[0].rotate[1] = 120.0;
        assert!(t.validate().unwrap_err().contains("degrees"));
        t.blocks[0].rotate[1] = 0.0;
        t.floor = 0.1;
        assert!(t.validate().unwrap_err().contains("at or below z = 0"));
    }

    /// A pitched block turns about its top face's centre: that point stays, the top face
    /// through it slopes down along +x by the pitch.
    #[test]
    fn a_pitched_block_turns_about_its_top_centre() {
        let b = Block {
            from: [-0.5, 0.0, -0.3],
            to: [0.5, 1.0, 0.0],
            rotate: [0.0, 3.0, 0.0],
        };
        let (pos, quat) = b.pose();
        let q = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
            quat[0], quat[1], quat[2], quat[3],
        ));
        let top = nalgebra::Vector3::from(pos) + q * nalgebra::Vector3::new(0.0, 0.0, 0.15);
        assert!((top - nalgebra::Vector3::new(0.0, 0.5, 0.0)).norm() < 1e-12);
        // 0.2 m along the top face toward +x lies 0.2 sin 3° lower.
        let p = top + q * nalgebra::Vector3::new(0.2, 0.0, 0.0);
        assert!((p.z + 0.2 * 3f64.to_radians().sin()).abs() < 1e-12);
    }
}
