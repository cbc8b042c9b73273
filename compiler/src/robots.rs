//! Locations of the real robot models provisioned by `scripts/setup.sh`.
//!
//! The URDFs come from PyPI `example-robot-data==6.0.0`, installed under `.deps/py` of the
//! repository (never committed). `WBC_ROBOTS_DIR` overrides the folder holding `talos_data/`,
//! `g1_description/` and `romeo_description/`.

use std::path::PathBuf;

use wbc_program::model::Model;
use wbc_program::spatial::V3;

/// A robot model shipped by example-robot-data.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Robot {
    /// PAL TALOS, reduced model (nv = 38).
    Talos,
    /// Unitree G1, 29 DoF (nv = 35).
    G1,
    /// Aldebaran Romeo, small model (31 joints, nv = 37): the tutorial's robot (docs/tutorial.md).
    Romeo,
}

impl Robot {
    /// The two robots every behaviour is validated on, for tests and benchmarks that cover each.
    pub const ALL: [Robot; 2] = [Robot::Talos, Robot::G1];

    /// Every robot the simulator can stand up (`ALL` and the tutorial's).
    pub const KNOWN: [Robot; 3] = [Robot::Talos, Robot::G1, Robot::Romeo];

    /// Short lowercase name (`talos`, `g1`).
    pub fn name(self) -> &'static str {
        match self {
            Robot::Talos => "talos",
            Robot::G1 => "g1",
            Robot::Romeo => "romeo",
        }
    }

    /// URDF path relative to the robots folder.
    pub fn urdf_relative(self) -> &'static str {
        match self {
            Robot::Talos => "talos_data/robots/talos_reduced.urdf",
            Robot::G1 => "g1_description/urdf/g1_29dof_rev_1_0.urdf",
            Robot::Romeo => "romeo_description/urdf/romeo_small.urdf",
        }
    }

    /// Names of the left foot, right foot, left hand and right hand frames.
    pub fn end_effectors(self) -> [&'static str; 4] {
        match self {
            Robot::Talos => [
                "left_sole_link",
                "right_sole_link",
                "gripper_left_base_link",
                "gripper_right_base_link",
            ],
            Robot::G1 => [
                "left_ankle_roll_link",
                "right_ankle_roll_link",
                "left_rubber_hand",
                "right_rubber_hand",
            ],
            Robot::Romeo => ["l_sole", "r_sole", "l_wrist", "r_wrist"],
        }
    }

    /// Absolute URDF path (the file may be missing if setup has not run).
    pub fn urdf(self) -> PathBuf {
        robots_dir().join(self.urdf_relative())
    }
}

/// The example-robot-data `robots/` folder.
pub fn robots_dir() -> PathBuf {
    if let Some(dir) = std::env::var_os("WBC_ROBOTS_DIR") {
        return PathBuf::from(dir);
    }
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../.deps/py/cmeel.prefix/share/example-robot-data/robots")
}

impl Robot {
    /// A standing configuration with both soles flat on the ground plane `z = 0`: TALOS's and
    /// Romeo's `half_sitting` from their SRDFs, G1 with slightly bent knees (hip pitch −0.312,
    /// knee 0.669, ankle pitch −0.363 rad on both legs, elbows 0.6 rad).
    pub fn standing(self, model: &Model) -> Vec<f64> {
        let mut q = model.neutral();
        let set = |q: &mut Vec<f64>, name: &str, value: f64| {
            if let Some(k) = model.joint_index(name) {
                q[model.joint_q_index(k)] = value;
            }
        };
        match self {
            Robot::Talos | Robot::Romeo => {
                let srdf = robots_dir().join(match self {
                    Robot::Romeo => "romeo_description/srdf/romeo_small.srdf",
                    _ => "talos_data/srdf/talos.srdf",
                });
                let text = std::fs::read_to_string(srdf).unwrap_or_default();
                for (name, value) in group_state(&text, "half_sitting") {
                    set(&mut q, &name, value);
                }
            }
            Robot::G1 => {
                for side in ["left", "right"] {
                    set(&mut q, &format!("{side}_hip_pitch_joint"), -0.312);
                    set(&mut q, &format!("{side}_knee_joint"), 0.669);
                    set(&mut q, &format!("{side}_ankle_pitch_joint"), -0.363);
                    set(&mut q, &format!("{side}_elbow_joint"), 0.6);
                }
            }
        }
        // Put the lowest sole on the ground.
        let bodies = model.body_placements(&q);
        let [l, r, ..] = self.end_effectors();
        let sole_z = |name: &str| {
            let f = &model.frames[model.frame_index(name).expect("foot frame")];
            let x = bodies[f.body].compose(&f.placement);
            (x.rot * V3::new(0.0, 0.0, self.sole_offset()) + x.trans).z
        };
        let z = sole_z(l).min(sole_z(r));
        q[2] -= z;
        q
    }

    /// Height of the sole plane along the foot frame's `z` (m): 0 for TALOS's and Romeo's sole
    /// frames, −0.035 for G1's ankle-roll frames.
    pub fn sole_offset(self) -> f64 {
        match self {
            Robot::Talos | Robot::Romeo => 0.0,
            Robot::G1 => -0.035,
        }
    }
}

/// `(joint, value)` pairs of an SRDF `<group_state name=…>` (single-valued joints only).
fn group_state(srdf: &str, state: &str) -> Vec<(String, f64)> {
    let Some(start) = srdf.find(&format!("<group_state name=\"{state}\"")) else {
        return Vec::new();
    };
    let body = &srdf[start..];
    let body = &body[..body.find("</group_state>").unwrap_or(body.len())];
    let attr = |tag: &str, key: &str| {
        let k = tag.find(&format!("{key}=\""))? + key.len() + 2;
        let e = tag[k..].find('"')? + k;
        Some(tag[k..e].to_string())
    };
    body.split("<joint ")
        .skip(1)
        .filter_map(|tag| {
            let value = attr(tag, "value")?;
            let v: f64 = value.trim().parse().ok()?;
            Some((attr(tag, "name")?, v))
        })
        .collect()
}
