//! A plant from a user's MJCF file (`[plant] model = "…"`): the robot as the file has it, matched
//! to the controller's model by name. See `docs/plants.md`.
//!
//! * Joints: every joint of the program must be a MuJoCo hinge or slide of the same name;
//!   MuJoCo joints the program does not know (a passive toe, a backpack hinge) stay passive.
//! * The free joint: the file's only `<freejoint>`, whatever its name or its body's.
//! * Actuators: each controlled joint needs one actuator with a joint transmission on it, a
//!   plain motor (fixed gain, no bias): the plant writes `ctrl = τ / (gear · gain)`.
//! * Feet: the MuJoCo body named as the contact frame, else the one named as the URDF link of
//!   the frame's body (a fixed frame such as `left_sole_link` or a `[[frame]]` is placed in it
//!   by our model). Its contact geometry is the file's; the sole polygon of the metrics is the
//!   program's. Every body of the subtree of the foot's weld counts as foot.
//! * Floor: the plane geom named `floor`, else the first plane attached to the world.
//! * The time step and contact options come from `[sim]` (`timestep`, `elliptic_cones`,
//!   `impratio`, `noslip_iterations`); friction, damping and geometry are the file's.

use std::path::{Path, PathBuf};

use mujoco_rs::prelude::*;
use wbc_runtime::program::Program;
use wbc_runtime::spatial::Se3;

use crate::scene::{contact_polygon, Foot, Scene, SimOptions, SoleGeometry};

/// Why an MJCF file cannot be the plant of a program.
#[derive(Debug, thiserror::Error)]
pub enum MjcfError {
    /// The file cannot be read.
    #[error("[plant] model {path}: cannot read: {source}")]
    Read {
        /// The file.
        path: PathBuf,
        /// I/O error.
        source: std::io::Error,
    },
    /// MuJoCo's parser or compiler rejected it.
    #[error("[plant] model {path}: MuJoCo: {message}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// MuJoCo's message.
        message: String,
    },
    /// Joints of the program the file lacks (with a close name of the file, when there is one).
    #[error("[plant] model {path}: no joint for {}", list_missing(.joints))]
    MissingJoints {
        /// The file.
        path: PathBuf,
        /// Program joint, and the file's closest name.
        joints: Vec<(String, Option<String>)>,
    },
    /// A joint of the program has another kind in the file.
    #[error(
        "[plant] model {path}: joint `{joint}` is {found} in the file, the program's is {expected}"
    )]
    JointKind {
        /// The file.
        path: PathBuf,
        /// Joint name.
        joint: String,
        /// Program kind.
        expected: String,
        /// File kind.
        found: String,
    },
    /// Not exactly one free joint.
    #[error("[plant] model {path}: {count} free joints; the robot needs exactly one (`<freejoint/>` on its root body)")]
    FreeJoint {
        /// The file.
        path: PathBuf,
        /// Free joints found.
        count: usize,
    },
    /// Controlled joints no actuator drives.
    #[error("[plant] model {path}: no actuator drives {} (add a `<motor joint=\"…\"/>` each)", .joints.join(", "))]
    NoActuator {
        /// The file.
        path: PathBuf,
        /// Joint names.
        joints: Vec<String>,
    },
    /// An actuator that is not a plain motor.
    #[error("[plant] model {path}: actuator `{actuator}` on `{joint}` is not a motor (fixed gain, no bias); the plant's own actuator model drives the joint, use `<motor>`")]
    NotMotor {
        /// The file.
        path: PathBuf,
        /// Actuator name.
        actuator: String,
        /// Joint name.
        joint: String,
    },
    /// No floor plane.
    #[error(
        "[plant] model {path}: no floor (a plane geom named `floor`, or a plane on the world body)"
    )]
    NoFloor {
        /// The file.
        path: PathBuf,
    },
    /// No body for a contact.
    #[error("[plant] model {path}: contact `{contact}`: no body `{frame}` nor `{link}`{hint}")]
    NoFootBody {
        /// The file.
        path: PathBuf,
        /// Contact name.
        contact: String,
        /// Its frame.
        frame: String,
        /// The URDF link of the frame's body.
        link: String,
        /// A did-you-mean.
        hint: String,
    },
    /// What an MJCF plant does not do yet.
    #[error("[plant] model {path}: {what}")]
    Unsupported {
        /// The file.
        path: PathBuf,
        /// What.
        what: String,
    },
}

fn list_missing(joints: &[(String, Option<String>)]) -> String {
    joints
        .iter()
        .map(|(j, near)| match near {
            Some(n) => format!("`{j}` (did you mean `{n}`?)"),
            None => format!("`{j}`"),
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// The closest of `candidates` to `name` by edit distance, if close enough to be a typo or a
/// naming variant (at most a quarter of the name).
pub fn closest<'a>(name: &str, candidates: impl Iterator<Item = &'a str>) -> Option<String> {
    candidates
        .map(|c| (levenshtein(name, c), c))
        .filter(|(d, _)| *d <= name.chars().count().div_ceil(4))
        .min_by_key(|(d, _)| *d)
        .map(|(_, c)| c.to_string())
}

/// `" (did you mean `x`?)"` or nothing.
pub fn did_you_mean<'a>(name: &str, candidates: impl Iterator<Item = &'a str>) -> String {
    closest(name, candidates).map_or(String::new(), |c| format!(" (did you mean `{c}`?)"))
}

fn levenshtein(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != *cb)).min(row[j] + 1).min(cur + 1);
            prev = cur;
        }
    }
    row[b.len()]
}

/// The URDF link frame of our body `b` in that body's frame (identity if it has no frame).
pub fn link_placement(model: &wbc_runtime::model::Model, b: usize) -> Se3 {
    model
        .frame_index(&model.bodies[b].name)
        .map_or(Se3::default(), |f| model.frames[f].placement)
}

/// The body of the model's free joint, if it has one.
pub fn free_joint_body(mj: &MjModel) -> Option<usize> {
    (0..mj.ffi().njnt as usize)
        .find(|&j| mj.jnt_type()[j] == MjtJoint::mjJNT_FREE)
        .map(|j| mj.jnt_bodyid()[j] as usize)
}

/// The robot's root: the free joint's body, else the first child of the world.
pub fn root_body(mj: &MjModel) -> usize {
    free_joint_body(mj).unwrap_or_else(|| {
        (1..mj.ffi().nbody as usize)
            .find(|&b| mj.body_parentid()[b] == 0)
            .unwrap_or(0)
    })
}

/// The floor: the plane named `floor`, else the first plane geom on the world body.
pub fn find_floor(mj: &MjModel) -> Option<usize> {
    let plane = |g: usize| mj.geom_type()[g] == MjtGeomBase::mjGEOM_PLANE;
    mj.name_to_id(MjtObjBase::mjOBJ_GEOM, crate::load::FLOOR)
        .filter(|&g| plane(g))
        .or_else(|| (0..mj.ffi().ngeom as usize).find(|&g| plane(g) && mj.geom_bodyid()[g] == 0))
}

/// Names of MuJoCo objects of one type.
fn names(mj: &MjModel, ty: MjtObjBase, n: usize) -> Vec<String> {
    (0..n)
        .map(|i| mj.id_to_name(ty, i).unwrap_or("").to_string())
        .collect()
}

/// Builds the plant of `program` from the MJCF file at `path`.
pub fn build_mjcf_scene(
    path: &Path,
    program: &Program,
    options: &SimOptions,
) -> Result<Scene, MjcfError> {
    let p = || path.to_path_buf();
    std::fs::metadata(path).map_err(|source| MjcfError::Read { path: p(), source })?;
    let parse = |e: MjEditError| MjcfError::Parse {
        path: p(),
        message: match e {
            MjEditError::ParseFailed(m) | MjEditError::CompileFailed(m) => m,
            other => format!("{other:?}"),
        },
    };
    let mut spec = MjSpec::from_xml(path).map_err(parse)?;
    {
        let opt = spec.option_mut();
        opt.timestep = options.timestep;
        opt.cone = if options.elliptic_cones { 1 } else { 0 };
        opt.impratio = options.impratio;
        opt.noslip_iterations = options.noslip_iterations;
    }
    let mj = spec.compile().map_err(parse)?;
    if let Some(out) = &options.save_xml {
        spec.save_xml(out).map_err(parse)?;
    }
    let model = &program.model;
    let f = mj.ffi();
    let (njnt, nbody, nu) = (f.njnt as usize, f.nbody as usize, f.nu as usize);
    let joint_names = names(&mj, MjtObjBase::mjOBJ_JOINT, njnt);
    let body_names = names(&mj, MjtObjBase::mjOBJ_BODY, nbody);

    let free = (0..njnt)
        .filter(|&j| mj.jnt_type()[j] == MjtJoint::mjJNT_FREE)
        .count();
    if free != 1 {
        return Err(MjcfError::FreeJoint {
            path: p(),
            count: free,
        });
    }

    // Joints by name.
    let one_dof = |j: usize| {
        matches!(
            mj.jnt_type()[j],
            MjtJoint::mjJNT_HINGE | MjtJoint::mjJNT_SLIDE
        )
    };
    let mut missing = Vec::new();
    let mut ids = Vec::with_capacity(model.nj());
    for k in 0..model.nj() {
        let joint = model.joint(k);
        match mj.name_to_id(MjtObjBase::mjOBJ_JOINT, &joint.name) {
            Some(id) => {
                let hinge = mj.jnt_type()[id] == MjtJoint::mjJNT_HINGE;
                let revolute = joint.kind == wbc_runtime::model::JointKind::Revolute;
                if !one_dof(id) || hinge != revolute {
                    return Err(MjcfError::JointKind {
                        path: p(),
                        joint: joint.name.clone(),
                        expected: format!("{:?}", joint.kind),
                        found: format!("{:?}", mj.jnt_type()[id]),
                    });
                }
                ids.push(id);
            }
            None => {
                // Only the file's joints no program joint takes are candidates.
                let taken = |n: &str| model.joint_index(n).is_some();
                let near = closest(
                    &joint.name,
                    (0..njnt)
                        .filter(|&j| one_dof(j) && !taken(&joint_names[j]))
                        .map(|j| joint_names[j].as_str()),
                );
                missing.push((joint.name.clone(), near));
            }
        }
    }
    if !missing.is_empty() {
        return Err(MjcfError::MissingJoints {
            path: p(),
            joints: missing,
        });
    }
    let passive_joints: Vec<String> = (0..njnt)
        .filter(|j| mj.jnt_type()[*j] != MjtJoint::mjJNT_FREE && !ids.contains(j))
        .map(|j| joint_names[j].clone())
        .collect();

    // One motor per controlled joint.
    let mut undriven = Vec::new();
    for (k, &id) in ids.iter().enumerate() {
        let a = (0..nu).find(|&a| {
            mj.actuator_trntype()[a] == MjtTrn::mjTRN_JOINT
                && mj.actuator_trnid()[a][0] as usize == id
        });
        match a {
            None => undriven.push(model.joint(k).name.clone()),
            Some(a) => {
                if mj.actuator_gaintype()[a] != MjtGain::mjGAIN_FIXED
                    || mj.actuator_biastype()[a] != MjtBias::mjBIAS_NONE
                {
                    return Err(MjcfError::NotMotor {
                        path: p(),
                        actuator: mj
                            .id_to_name(MjtObjBase::mjOBJ_ACTUATOR, a)
                            .unwrap_or("<unnamed>")
                            .to_string(),
                        joint: model.joint(k).name.clone(),
                    });
                }
            }
        }
    }
    if !undriven.is_empty() {
        return Err(MjcfError::NoActuator {
            path: p(),
            joints: undriven,
        });
    }

    let floor = find_floor(&mj).ok_or_else(|| MjcfError::NoFloor { path: p() })?;

    // Feet.
    let mut feet = Vec::new();
    for c in &program.contacts {
        if c.other_frame.is_some() {
            return Err(MjcfError::Unsupported {
                path: p(),
                what: format!(
                    "contact `{}` is between two links; an MJCF plant has no pads yet",
                    c.name
                ),
            });
        }
        let frame = &model.frames[c.frame];
        let link = &model.bodies[frame.body].name;
        let (body, placement) = match mj.name_to_id(MjtObjBase::mjOBJ_BODY, &frame.name) {
            Some(b) => (b, Se3::default()),
            // A MuJoCo body frame is its URDF link's frame, not our (joint-axis) body frame.
            None => match mj.name_to_id(MjtObjBase::mjOBJ_BODY, link) {
                Some(b) => (
                    b,
                    link_placement(model, frame.body)
                        .inverse()
                        .compose(&frame.placement),
                ),
                None => {
                    return Err(MjcfError::NoFootBody {
                        path: p(),
                        contact: c.name.clone(),
                        frame: frame.name.clone(),
                        link: link.clone(),
                        hint: did_you_mean(link, body_names.iter().map(String::as_str)),
                    })
                }
            },
        };
        let weld = mj.body_weldid()[body] as usize;
        let members: Vec<usize> = (0..nbody)
            .filter(|&b| {
                let mut x = b;
                loop {
                    if x == weld {
                        return true;
                    }
                    if x == 0 {
                        return false;
                    }
                    x = mj.body_parentid()[x] as usize;
                }
            })
            .collect();
        let colliding = (0..mj.ffi().ngeom as usize)
            .filter(|&g| members.contains(&(mj.geom_bodyid()[g] as usize)))
            .filter(|&g| {
                let (ct, ca) = (mj.geom_contype()[g], mj.geom_conaffinity()[g]);
                let (fct, fca) = (mj.geom_contype()[floor], mj.geom_conaffinity()[floor]);
                (ct & fca) != 0 || (fct & ca) != 0
            })
            .count();
        feet.push(Foot {
            name: c.name.clone(),
            frame: c.frame,
            body,
            placement,
            weld,
            members,
            polygon: contact_polygon(&c.model),
            geometry: SoleGeometry::Urdf,
            note: format!(
                "MJCF body `{}`: {colliding} geoms that collide with the floor (the file's); the \
                 metrics' sole is the program's",
                body_names[body]
            ),
            self_contact: false,
            pads: None,
        });
    }
    Ok(Scene {
        root_body: root_body(&mj),
        model: mj,
        feet,
        floor,
        ground: Vec::new(),
        table: None,
        passive_joints,
        mjcf: Some(p()),
        notes: Vec::new(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn did_you_mean_finds_close_names_only() {
        let c = ["leg_left_1_joint", "leg_right_1_joint", "torso_1_joint"];
        assert_eq!(
            closest("leg_left_1_jnt", c.iter().copied()).as_deref(),
            Some("leg_left_1_joint")
        );
        assert_eq!(closest("head_2_joint", c.iter().copied()), None);
        assert_eq!(levenshtein("kitten", "sitting"), 3);
    }
}
