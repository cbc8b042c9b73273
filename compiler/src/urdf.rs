//! URDF → runtime [`Model`]: a kinematic tree with fixed joints merged into their parents.
//!
//! Supported: revolute, continuous (a revolute without position limits, one coordinate),
//! prismatic and fixed joints; a free-flyer or fixed root. Mimic joints, floating, planar and
//! spherical child joints, and moving links without inertia are rejected with an error naming
//! the element.

use std::collections::HashMap;
use std::path::Path;

use nalgebra::{Matrix3, Rotation3, Unit};
use wbc_program::model::{Body, Frame, Joint, JointKind, JointLimits, Model, Root};
use wbc_program::spatial::{BodyInertia, Se3, M3, V3};

/// Why a URDF cannot become a model.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum UrdfError {
    /// The file could not be read or parsed as URDF.
    #[error("cannot read URDF {path}: {reason}")]
    Read {
        /// File path.
        path: String,
        /// Parser message.
        reason: String,
    },
    /// A joint mimics another (coupled joints are not supported).
    #[error("joint `{joint}` has a <mimic> element: mimic joints are not supported")]
    Mimic {
        /// Joint name.
        joint: String,
    },
    /// A joint type that a child link cannot have in a humanoid tree.
    #[error("joint `{joint}` is of type `{kind}`: only revolute, continuous, prismatic and fixed joints are supported below the root")]
    UnsupportedJoint {
        /// Joint name.
        joint: String,
        /// URDF joint type.
        kind: String,
    },
    /// A moving link (or its whole subtree) has no mass, so its joint has zero inertia.
    #[error("link `{link}` is moved by joint `{joint}` but it and its subtree have no <inertial>: the joint would have zero inertia")]
    MissingInertial {
        /// Link name.
        link: String,
        /// Joint moving it.
        joint: String,
    },
    /// A joint references a link that is not declared.
    #[error("joint `{joint}` references unknown link `{link}`")]
    UnknownLink {
        /// Joint name.
        joint: String,
        /// Missing link name.
        link: String,
    },
    /// The links do not form a single tree.
    #[error("URDF links do not form one tree: {reason}")]
    NotATree {
        /// What is wrong.
        reason: String,
    },
    /// A joint axis of zero length.
    #[error("joint `{joint}` has a zero axis")]
    ZeroAxis {
        /// Joint name.
        joint: String,
    },
    /// A non-finite or negative inertial value.
    #[error("link `{link}` has an invalid <inertial>: {reason}")]
    BadInertial {
        /// Link name.
        link: String,
        /// What is wrong.
        reason: String,
    },
}

/// Reads a URDF file into a model with the given root attachment.
pub fn load_model(path: impl AsRef<Path>, root: Root) -> Result<Model, UrdfError> {
    let path = path.as_ref();
    let robot = urdf_rs::read_file(path).map_err(|e| UrdfError::Read {
        path: path.display().to_string(),
        reason: e.to_string(),
    })?;
    build_model(&robot, root)
}

/// Parses URDF text into a model with the given root attachment.
pub fn model_from_str(urdf: &str, root: Root) -> Result<Model, UrdfError> {
    let robot = urdf_rs::read_from_string(urdf).map_err(|e| UrdfError::Read {
        path: "<string>".into(),
        reason: e.to_string(),
    })?;
    build_model(&robot, root)
}

fn pose(p: &urdf_rs::Pose) -> Se3 {
    Se3::from_rpy_xyz(p.rpy.0, p.xyz.0)
}

/// Rotation taking local `+z` onto `axis`; an exact signed permutation when the axis is ±x, ±y
/// or ±z (the runtime's kinematics then composes by shuffling columns).
fn align_z_to(axis: &V3) -> M3 {
    let exact = |a: V3, b: V3, c: V3| M3::from_columns(&[a, b, c]);
    let (x, y, z) = (V3::x(), V3::y(), V3::z());
    for (dir, r) in [
        (z, M3::identity()),
        (-z, exact(x, -y, -z)),
        (x, exact(y, z, x)),
        (-x, exact(-y, z, -x)),
        (y, exact(z, x, y)),
        (-y, exact(-z, x, -y)),
    ] {
        if (axis - dir).norm() < 1e-12 {
            return r;
        }
    }
    *Rotation3::rotation_between(&z, axis)
        .unwrap_or_else(Rotation3::identity)
        .matrix()
}

/// The link's inertia in the link frame.
fn link_inertia(link: &urdf_rs::Link) -> Result<BodyInertia, UrdfError> {
    let i = &link.inertial;
    let t = &i.inertia;
    let m = Matrix3::new(
        t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz,
    );
    let bad = |reason: &str| UrdfError::BadInertial {
        link: link.name.clone(),
        reason: reason.into(),
    };
    if !i.mass.value.is_finite() || i.mass.value < 0.0 {
        return Err(bad("mass must be finite and ≥ 0"));
    }
    if m.iter().any(|x| !x.is_finite()) {
        return Err(bad("inertia must be finite"));
    }
    let origin = pose(&i.origin);
    Ok(BodyInertia {
        mass: i.mass.value,
        com: origin.trans,
        inertia: origin.rot * m * origin.rot.transpose(),
    })
}

fn joint_limits(j: &urdf_rs::Joint, continuous: bool) -> JointLimits {
    let l = &j.limit;
    let (lower, upper) = if continuous || (l.lower == 0.0 && l.upper == 0.0) {
        (f64::NEG_INFINITY, f64::INFINITY)
    } else {
        (l.lower, l.upper)
    };
    JointLimits {
        lower,
        upper,
        velocity: if l.velocity > 0.0 {
            l.velocity
        } else {
            f64::INFINITY
        },
        effort: (l.effort > 0.0 && l.effort.is_finite()).then_some(l.effort),
    }
}

struct Builder<'a> {
    robot: &'a urdf_rs::Robot,
    links: HashMap<&'a str, usize>,
    children: Vec<Vec<usize>>, // per link: joint indices whose parent is that link
    bodies: Vec<Body>,
    frames: Vec<Frame>,
    visited: Vec<bool>,
}

impl<'a> Builder<'a> {
    /// Attaches `link` (reached through a chain of fixed joints) to `body` at `placement`.
    fn attach(&mut self, link: usize, body: usize, placement: Se3) -> Result<(), UrdfError> {
        if std::mem::replace(&mut self.visited[link], true) {
            return Err(UrdfError::NotATree {
                reason: format!("link `{}` is reached twice", self.robot.links[link].name),
            });
        }
        let l = &self.robot.links[link];
        self.frames.push(Frame {
            name: l.name.clone(),
            body,
            placement,
        });
        let inertia = link_inertia(l)?.transformed(&placement);
        let b = &mut self.bodies[body];
        b.inertia = b.inertia.merged(&inertia);
        for &ji in &self.children[link].clone() {
            let j = &self.robot.joints[ji];
            let child = self.links[j.child.link.as_str()];
            let origin = placement.compose(&pose(&j.origin));
            let kind = match j.joint_type {
                urdf_rs::JointType::Fixed => {
                    self.attach(child, body, origin)?;
                    continue;
                }
                // A mimic element on a fixed joint (TALOS grippers) couples nothing.
                _ if j.mimic.is_some() => {
                    return Err(UrdfError::Mimic {
                        joint: j.name.clone(),
                    })
                }
                urdf_rs::JointType::Revolute => (JointKind::Revolute, false),
                urdf_rs::JointType::Continuous => (JointKind::Revolute, true),
                urdf_rs::JointType::Prismatic => (JointKind::Prismatic, false),
                ref other => {
                    return Err(UrdfError::UnsupportedJoint {
                        joint: j.name.clone(),
                        kind: format!("{other:?}").to_lowercase(),
                    })
                }
            };
            let axis = V3::from(j.axis.xyz.0);
            let norm = axis.norm();
            if norm.is_nan() || norm <= 1e-12 {
                return Err(UrdfError::ZeroAxis {
                    joint: j.name.clone(),
                });
            }
            let align = align_z_to(&Unit::new_normalize(axis));
            let new_body = self.bodies.len();
            self.bodies.push(Body {
                name: self.robot.links[child].name.clone(),
                parent: Some(body),
                joint: Some(Joint {
                    name: j.name.clone(),
                    kind: kind.0,
                    limits: joint_limits(j, kind.1),
                }),
                tree: Se3::new(origin.rot * align, origin.trans),
                inertia: BodyInertia::ZERO,
            });
            // The URDF child link frame seen from the axis-aligned body frame.
            self.attach(child, new_body, Se3::new(align.transpose(), V3::zeros()))?;
        }
        Ok(())
    }
}

/// Builds a model from a parsed URDF.
pub fn build_model(robot: &urdf_rs::Robot, root: Root) -> Result<Model, UrdfError> {
    let links: HashMap<&str, usize> = robot
        .links
        .iter()
        .enumerate()
        .map(|(i, l)| (l.name.as_str(), i))
        .collect();
    let mut children = vec![Vec::new(); robot.links.len()];
    let mut is_child = vec![false; robot.links.len()];
    for (ji, j) in robot.joints.iter().enumerate() {
        for name in [&j.parent.link, &j.child.link] {
            if !links.contains_key(name.as_str()) {
                return Err(UrdfError::UnknownLink {
                    joint: j.name.clone(),
                    link: name.clone(),
                });
            }
        }
        let c = links[j.child.link.as_str()];
        if std::mem::replace(&mut is_child[c], true) {
            return Err(UrdfError::NotATree {
                reason: format!("link `{}` has two parent joints", j.child.link),
            });
        }
        children[links[j.parent.link.as_str()]].push(ji);
    }
    let roots: Vec<usize> = (0..robot.links.len()).filter(|&i| !is_child[i]).collect();
    let root_link = match roots.as_slice() {
        [r] => *r,
        [] => {
            return Err(UrdfError::NotATree {
                reason: "no root link (every link is a child)".into(),
            })
        }
        many => {
            return Err(UrdfError::NotATree {
                reason: format!(
                    "{} root links: {}",
                    many.len(),
                    many.iter()
                        .map(|&i| robot.links[i].name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            })
        }
    };
    let mut b = Builder {
        robot,
        links,
        children,
        bodies: vec![Body {
            name: robot.links[root_link].name.clone(),
            parent: None,
            joint: None,
            tree: Se3::IDENTITY,
            inertia: BodyInertia::ZERO,
        }],
        frames: Vec::new(),
        visited: vec![false; robot.links.len()],
    };
    b.attach(root_link, 0, Se3::IDENTITY)?;
    let model = Model {
        root,
        root_placement: Se3::IDENTITY,
        bodies: b.bodies,
        frames: b.frames,
        gravity: V3::new(0.0, 0.0, -9.81),
    };
    check_inertia(&model)?;
    Ok(model)
}

/// Every joint must move some mass: its subtree's mass or rotational inertia is non-zero.
fn check_inertia(model: &Model) -> Result<(), UrdfError> {
    let n = model.bodies.len();
    let mut weight = vec![0.0; n];
    for i in (1..n).rev() {
        let b = &model.bodies[i];
        weight[i] += b.inertia.mass + b.inertia.inertia.trace();
        if weight[i] <= 0.0 {
            return Err(UrdfError::MissingInertial {
                link: b.name.clone(),
                joint: b.joint.as_ref().map(|j| j.name.clone()).unwrap_or_default(),
            });
        }
        if let Some(p) = b.parent {
            weight[p] += weight[i];
        }
    }
    Ok(())
}
