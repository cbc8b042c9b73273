//! `[plant.error]`: deliberate differences between the plant and the controller's model,
//! applied to the compiled MuJoCo model (the URDF scene or a user's MJCF alike).
//!
//! ```toml
//! [plant.error]
//! seed = 7                          # draws of every range below
//! mass_scale = 1.1                  # every body: mass and inertia × 1.1 (or a range [lo, hi])
//! com_shift = [0.0, 0.0, -0.01]     # every body: CoM shift in its frame (m), per axis a value or a range
//! link.torso_2_link = { mass_scale = 1.2, com_shift = [0.01, 0.0, 0.0] }   # one link instead
//! payload = [{ link = "torso_2_link", mass = 5.0, offset = [-0.1, 0.0, 0.2] }]
//! armature = [0.0, 0.05]            # every controlled joint: added armature (kg m²)
//! damping = 0.5                     # … added viscous damping (N m s/rad)
//! frictionloss = 0.5                # … added Coulomb friction (N m)
//! joint.leg_left_4_joint = { armature = 0.1 }   # one joint instead
//! ideal_joints = false              # true: zero the file's damping and friction first
//! ```
//!
//! Every number may be a value or a range `[lo, hi]` drawn uniformly (one draw per body or
//! joint and key, from `seed`). Order: link scale, then CoM shift, then payloads combined into
//! the body (mass, CoM, inertia by the parallel-axis theorem, re-diagonalised into MuJoCo's
//! `body_inertia` / `body_iquat`), then the joint terms added to the file's, and finally
//! `mj_setConst` so that MuJoCo's derived constants follow.

use std::collections::BTreeMap;

use mujoco_rs::prelude::*;
use nalgebra::{Matrix3, Rotation3, SymmetricEigen, UnitQuaternion, Vector3};
use serde::Deserialize;

use crate::scenario::ScenarioError;

/// A value, or a range `[lo, hi]` drawn uniformly from the seed.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum Draw {
    /// Fixed.
    Value(f64),
    /// Uniform in `[lo, hi]`.
    Range([f64; 2]),
}

impl Draw {
    fn check(&self, key: &str) -> Result<(), ScenarioError> {
        let ok = match self {
            Draw::Value(v) => v.is_finite(),
            Draw::Range([a, b]) => a.is_finite() && b.is_finite() && a <= b,
        };
        if ok {
            Ok(())
        } else {
            Err(ScenarioError::Invalid(format!(
                "[plant.error] `{key}` = {self:?}: a finite value or a range [lo, hi] with lo ≤ hi"
            )))
        }
    }

    /// [`Draw::check`], and never below zero.
    fn check_nonnegative(&self, key: &str) -> Result<(), ScenarioError> {
        self.check(key)?;
        let lo = match *self {
            Draw::Value(v) => v,
            Draw::Range([a, _]) => a,
        };
        if lo < 0.0 {
            return Err(ScenarioError::Invalid(format!(
                "[plant.error] `{key}` = {self:?}: must be ≥ 0 (an addition to the model's own)"
            )));
        }
        Ok(())
    }

    fn draw(&self, rng: &mut SplitMix) -> f64 {
        match *self {
            Draw::Value(v) => v,
            Draw::Range([a, b]) => a + (b - a) * rng.unit(),
        }
    }
}

/// Errors of one link (`[plant.error.link.<name>]`), replacing the all-links values.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkError {
    /// Factor on the link's mass and inertia.
    pub mass_scale: Option<Draw>,
    /// CoM shift in the link frame (m), per axis.
    pub com_shift: Option<[Draw; 3]>,
}

/// A point mass (with an optional inertia of its own) rigidly added to a link.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Payload {
    /// The MuJoCo body (URDF link name).
    pub link: String,
    /// Mass (kg, > 0).
    pub mass: Draw,
    /// Its centre in the link frame (m); default the link origin.
    #[serde(default)]
    pub offset: [f64; 3],
    /// Its own principal inertia about its centre, link axes (kg m²); default a point mass.
    #[serde(default)]
    pub inertia: [f64; 3],
}

/// Errors of one joint (`[plant.error.joint.<name>]`), replacing the all-joints values.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointError {
    /// Added armature (kg m²).
    pub armature: Option<Draw>,
    /// Added viscous damping (N m s/rad).
    pub damping: Option<Draw>,
    /// Added Coulomb friction (`frictionloss`, N m).
    pub frictionloss: Option<Draw>,
}

/// `[plant.error]`.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ModelErrorSpec {
    /// Seed of the range draws; default 0.
    pub seed: u64,
    /// Factor on every body's mass and inertia.
    pub mass_scale: Option<Draw>,
    /// CoM shift of every body, in its frame (m), per axis.
    pub com_shift: Option<[Draw; 3]>,
    /// Single links, by MuJoCo body name (their values replace the two above).
    pub link: BTreeMap<String, LinkError>,
    /// Payloads added after the scaling and shifts.
    pub payload: Vec<Payload>,
    /// Armature added to every controlled joint (kg m²).
    pub armature: Option<Draw>,
    /// Viscous damping added to every controlled joint (N m s/rad).
    pub damping: Option<Draw>,
    /// Coulomb friction added to every controlled joint (N m).
    pub frictionloss: Option<Draw>,
    /// Single joints, by name (their values replace the three above).
    pub joint: BTreeMap<String, JointError>,
    /// Zero the model's own joint damping and frictionloss before adding the above.
    pub ideal_joints: bool,
}

/// A small deterministic generator (SplitMix64) for the range draws.
struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Mass, CoM and rotational inertia (about the CoM, body axes) of a MuJoCo body.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MassProps {
    /// Mass (kg).
    pub mass: f64,
    /// CoM in the body frame (m).
    pub com: Vector3<f64>,
    /// Inertia about the CoM, body axes (kg m²).
    pub inertia: Matrix3<f64>,
}

impl MassProps {
    /// From MuJoCo's `body_mass`, `body_ipos`, `body_iquat` (w x y z) and `body_inertia`.
    pub fn from_mujoco(mass: f64, ipos: [f64; 3], iquat: [f64; 4], diag: [f64; 3]) -> Self {
        let r = crate::convention::quat_wxyz_rotation(&iquat);
        Self {
            mass,
            com: Vector3::from(ipos),
            inertia: r * Matrix3::from_diagonal(&Vector3::from(diag)) * r.transpose(),
        }
    }

    /// Both rigidly joined: total mass, mass-weighted CoM, inertias moved to the new CoM by the
    /// parallel-axis theorem `I + m (|d|² 1 − d dᵀ)`.
    pub fn combine(&self, other: &MassProps) -> MassProps {
        let mass = self.mass + other.mass;
        if mass <= 0.0 {
            return *self;
        }
        let com = (self.com * self.mass + other.com * other.mass) / mass;
        let shift = |p: &MassProps| {
            let d = p.com - com;
            p.inertia + (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * p.mass
        };
        MassProps {
            mass,
            com,
            inertia: shift(self) + shift(other),
        }
    }

    /// MuJoCo's representation: `body_ipos`, `body_iquat` (w x y z, a proper rotation whose
    /// columns are the principal axes) and `body_inertia` (the principal moments).
    pub fn to_mujoco(&self) -> ([f64; 3], [f64; 4], [f64; 3]) {
        let sym = (self.inertia + self.inertia.transpose()) * 0.5;
        let eig = SymmetricEigen::new(sym);
        let mut axes = eig.eigenvectors;
        if axes.determinant() < 0.0 {
            axes.column_mut(2).neg_mut();
        }
        let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(axes));
        let d = eig.eigenvalues;
        (
            [self.com.x, self.com.y, self.com.z],
            [q.w, q.i, q.j, q.k],
            [d[0].max(0.0), d[1].max(0.0), d[2].max(0.0)],
        )
    }
}

impl ModelErrorSpec {
    /// Whether the section changes anything.
    pub fn is_empty(&self) -> bool {
        *self == ModelErrorSpec::default()
    }

    /// The values alone (finite numbers, ordered ranges, positive payload masses).
    pub fn validate(&self) -> Result<(), ScenarioError> {
        let draws3 = |key: &str, d: &Option<[Draw; 3]>| -> Result<(), ScenarioError> {
            d.iter().flatten().try_for_each(|x| x.check(key))
        };
        if let Some(d) = &self.mass_scale {
            d.check("mass_scale")?;
        }
        for (key, d) in [
            ("armature", &self.armature),
            ("damping", &self.damping),
            ("frictionloss", &self.frictionloss),
        ] {
            if let Some(d) = d {
                d.check_nonnegative(key)?;
            }
        }
        draws3("com_shift", &self.com_shift)?;
        for (name, l) in &self.link {
            if let Some(d) = &l.mass_scale {
                d.check(&format!("link.{name}.mass_scale"))?;
            }
            draws3(&format!("link.{name}.com_shift"), &l.com_shift)?;
        }
        for (name, j) in &self.joint {
            for (key, d) in [
                ("armature", &j.armature),
                ("damping", &j.damping),
                ("frictionloss", &j.frictionloss),
            ] {
                if let Some(d) = d {
                    d.check_nonnegative(&format!("joint.{name}.{key}"))?;
                }
            }
        }
        for p in &self.payload {
            p.mass.check("payload.mass")?;
            let positive = match p.mass {
                Draw::Value(m) => m > 0.0,
                Draw::Range([a, _]) => a > 0.0,
            };
            let finite = p.offset.iter().chain(&p.inertia).all(|x| x.is_finite());
            if !positive || !finite || p.inertia.iter().any(|&i| i < 0.0) {
                return Err(ScenarioError::Invalid(format!(
                    "[plant.error] payload on `{}`: mass > 0, a finite offset, inertia ≥ 0",
                    p.link
                )));
            }
        }
        Ok(())
    }

    /// Applies the errors to `mj`; `joints` are the controlled joints (our order) with their
    /// MuJoCo dof index. Returns one line per change for reports.
    pub fn apply(
        &self,
        mj: &mut MjModel,
        joints: &[(String, usize)],
    ) -> Result<Vec<String>, ScenarioError> {
        self.validate()?;
        let mut rng = SplitMix(self.seed);
        let mut notes = Vec::new();
        let nbody = mj.ffi().nbody as usize;
        let body_names: Vec<String> = (1..nbody)
            .map(|b| {
                mj.id_to_name(MjtObjBase::mjOBJ_BODY, b)
                    .unwrap_or("")
                    .to_string()
            })
            .collect();
        let body = |name: &str, key: &str| -> Result<usize, ScenarioError> {
            mj.name_to_id(MjtObjBase::mjOBJ_BODY, name).ok_or_else(|| {
                ScenarioError::Invalid(format!(
                    "[plant.error] `{key}`: the plant has no body `{name}`{}",
                    crate::mjcf::did_you_mean(name, body_names.iter().map(String::as_str))
                ))
            })
        };
        for name in self.link.keys() {
            body(name, &format!("link.{name}"))?;
        }
        let payloads: Vec<usize> = self
            .payload
            .iter()
            .map(|p| body(&p.link, "payload.link"))
            .collect::<Result<_, _>>()?;
        let names: Vec<&str> = joints.iter().map(|(n, _)| n.as_str()).collect();
        for name in self.joint.keys() {
            if !names.contains(&name.as_str()) {
                return Err(ScenarioError::Invalid(format!(
                    "[plant.error] `joint.{name}`: no controlled joint of that name{}",
                    crate::mjcf::did_you_mean(name, names.iter().copied())
                )));
            }
        }

        // Links: scale, then shift.
        for b in 1..nbody {
            let own = self.link.get(&body_names[b - 1]);
            let scale = own
                .and_then(|l| l.mass_scale)
                .or(self.mass_scale)
                .map(|d| d.draw(&mut rng));
            let shift = own.and_then(|l| l.com_shift).or(self.com_shift).map(|d| {
                [
                    d[0].draw(&mut rng),
                    d[1].draw(&mut rng),
                    d[2].draw(&mut rng),
                ]
            });
            if let Some(s) = scale {
                if s.is_nan() || s <= 0.0 {
                    return Err(ScenarioError::Invalid(format!(
                        "[plant.error] mass scale {s} of `{}`: must be > 0",
                        body_names[b - 1]
                    )));
                }
                mj.body_mass_mut()[b] *= s;
                for x in &mut mj.body_inertia_mut()[b] {
                    *x *= s;
                }
            }
            if let Some(d) = shift {
                for (x, dx) in mj.body_ipos_mut()[b].iter_mut().zip(d) {
                    *x += dx;
                }
            }
            if own.is_some() {
                notes.push(format!(
                    "link `{}`: mass × {:.4}, CoM shift {:?} m",
                    body_names[b - 1],
                    scale.unwrap_or(1.0),
                    shift.unwrap_or([0.0; 3])
                ));
            }
        }
        if let Some(s) = self.mass_scale {
            notes.push(format!("every link: mass and inertia × {s:?}"));
        }
        if let Some(s) = self.com_shift {
            notes.push(format!("every link: CoM shift {s:?} m"));
        }

        for (p, &b) in self.payload.iter().zip(&payloads) {
            let m = p.mass.draw(&mut rng);
            let here = MassProps::from_mujoco(
                mj.body_mass()[b],
                mj.body_ipos()[b],
                mj.body_iquat()[b],
                mj.body_inertia()[b],
            );
            let load = MassProps {
                mass: m,
                com: Vector3::from(p.offset),
                inertia: Matrix3::from_diagonal(&Vector3::from(p.inertia)),
            };
            let sum = here.combine(&load);
            let (ipos, iquat, diag) = sum.to_mujoco();
            mj.body_mass_mut()[b] = sum.mass;
            mj.body_ipos_mut()[b] = ipos;
            mj.body_iquat_mut()[b] = iquat;
            mj.body_inertia_mut()[b] = diag;
            notes.push(format!(
                "payload {m:.3} kg on `{}` at {:?} m",
                p.link, p.offset
            ));
        }

        if self.ideal_joints {
            mj.dof_damping_mut().fill(0.0);
            mj.dof_frictionloss_mut().fill(0.0);
            notes.push("the model's joint damping and frictionloss zeroed".into());
        }
        for (name, dof) in joints {
            let own = self.joint.get(name);
            let pick =
                |f: fn(&JointError) -> Option<Draw>, all: Option<Draw>| own.and_then(f).or(all);
            if let Some(d) = pick(|j| j.armature, self.armature) {
                mj.dof_armature_mut()[*dof] += d.draw(&mut rng);
            }
            if let Some(d) = pick(|j| j.damping, self.damping) {
                mj.dof_damping_mut()[*dof] += d.draw(&mut rng);
            }
            if let Some(d) = pick(|j| j.frictionloss, self.frictionloss) {
                mj.dof_frictionloss_mut()[*dof] += d.draw(&mut rng);
            }
        }
        for (key, d) in [
            ("armature", self.armature),
            ("damping", self.damping),
            ("frictionloss", self.frictionloss),
        ] {
            if let Some(d) = d {
                notes.push(format!("every controlled joint: {key} + {d:?}"));
            }
        }
        for name in self.joint.keys() {
            notes.push(format!(
                "joint `{name}`: its own armature / damping / friction"
            ));
        }
        // MuJoCo's derived constants (subtree masses, inverse weights, actuator scales).
        MjData::new(&mut *mj).set_const();
        Ok(notes)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn payload_combination_is_the_parallel_axis_sum() {
        // A 2 kg body, CoM at the origin, I = diag(1, 2, 3) rotated 30° about z.
        let r = Rotation3::from_axis_angle(&Vector3::z_axis(), 0.5);
        let q = UnitQuaternion::from_rotation_matrix(&r);
        let a = MassProps::from_mujoco(2.0, [0.0; 3], [q.w, q.i, q.j, q.k], [1.0, 2.0, 3.0]);
        let p = MassProps {
            mass: 1.0,
            com: Vector3::new(0.3, 0.0, 0.0),
            inertia: Matrix3::zeros(),
        };
        let s = a.combine(&p);
        assert!((s.mass - 3.0).abs() < 1e-12);
        assert!((s.com - Vector3::new(0.1, 0.0, 0.0)).norm() < 1e-12);
        // About the new CoM: body 2 kg at −0.1, point 1 kg at +0.2 along x → + m d² on y and z.
        let extra = 2.0 * 0.01 + 1.0 * 0.04;
        let expected = a.inertia + Matrix3::from_diagonal(&Vector3::new(0.0, extra, extra));
        assert!((s.inertia - expected).norm() < 1e-12);
        // MuJoCo's diagonal form gives the same tensor back.
        let (ipos, iquat, diag) = s.to_mujoco();
        let back = MassProps::from_mujoco(s.mass, ipos, iquat, diag);
        assert!((back.inertia - s.inertia).norm() < 1e-10);
        assert!((back.com - s.com).norm() < 1e-12);
        let rq = crate::convention::quat_wxyz_rotation(&iquat);
        assert!((rq.determinant() - 1.0).abs() < 1e-10);
    }

    #[test]
    fn ranges_are_drawn_inside_and_reproducibly() {
        let d = Draw::Range([0.9, 1.1]);
        let mut a = SplitMix(3);
        let mut b = SplitMix(3);
        for _ in 0..100 {
            let x = d.draw(&mut a);
            assert!((0.9..=1.1).contains(&x));
            assert_eq!(x, d.draw(&mut b));
        }
        assert!(Draw::Range([1.0, 0.0]).check("k").is_err());
        let spec = ModelErrorSpec {
            damping: Some(Draw::Range([-0.1, 0.1])),
            ..ModelErrorSpec::default()
        };
        assert!(spec.validate().unwrap_err().to_string().contains("damping"));
    }
}
