//! Spatial algebra: rigid transforms, motion and force vectors, rigid-body inertias.
//!
//! Spatial vectors are stacked linear first, angular second (Pinocchio's order). All dynamics
//! algorithms of this crate work in the *world* frame with spatial quantities taken at the world
//! origin, so composing a tree is mostly additions (see `dynamics`).

use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

/// A 3-vector of `f64`.
pub type V3 = Vector3<f64>;
/// A 3×3 matrix of `f64`.
pub type M3 = Matrix3<f64>;

/// Rigid transform `x_parent = rot · x_child + trans`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Se3 {
    /// Rotation child → parent.
    pub rot: M3,
    /// Origin of the child frame in parent coordinates.
    pub trans: V3,
}

impl Default for Se3 {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl Se3 {
    /// The identity transform.
    pub const IDENTITY: Se3 = Se3 {
        rot: Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
        trans: Vector3::new(0.0, 0.0, 0.0),
    };

    /// Builds a transform from a rotation matrix and a translation.
    pub fn new(rot: M3, trans: V3) -> Self {
        Self { rot, trans }
    }

    /// Builds a transform from roll-pitch-yaw (URDF `rpy`, fixed axes X then Y then Z).
    pub fn from_rpy_xyz(rpy: [f64; 3], xyz: [f64; 3]) -> Self {
        let rot = nalgebra::Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]);
        Self::new(*rot.matrix(), V3::from(xyz))
    }

    /// Composition `self ∘ other` (apply `other` first).
    #[inline(always)]
    pub fn compose(&self, other: &Se3) -> Se3 {
        Se3 {
            rot: self.rot * other.rot,
            trans: self.rot * other.trans + self.trans,
        }
    }

    /// The inverse transform.
    #[inline]
    pub fn inverse(&self) -> Se3 {
        let rt = self.rot.transpose();
        Se3 {
            rot: rt,
            trans: -(rt * self.trans),
        }
    }

    /// Maps a point from child to parent coordinates.
    #[inline(always)]
    pub fn act_point(&self, p: &V3) -> V3 {
        self.rot * p + self.trans
    }

    /// Unit quaternion of the rotation part.
    pub fn quaternion(&self) -> UnitQuaternion<f64> {
        UnitQuaternion::from_matrix(&self.rot)
    }
}

/// Spatial motion vector (velocity or acceleration): `lin` is the velocity of the body-fixed point
/// at the reference origin, `ang` the angular velocity.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Motion {
    /// Linear part.
    pub lin: V3,
    /// Angular part.
    pub ang: V3,
}

/// Spatial force vector: `lin` the force, `ang` the moment about the reference origin.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Force {
    /// Linear part (force).
    pub lin: V3,
    /// Angular part (moment).
    pub ang: V3,
}

impl Motion {
    /// The zero motion.
    pub const ZERO: Motion = Motion {
        lin: Vector3::new(0.0, 0.0, 0.0),
        ang: Vector3::new(0.0, 0.0, 0.0),
    };

    /// Motion cross product `self × m` (derivative of `m` moving with velocity `self`).
    #[inline(always)]
    pub fn cross(&self, m: &Motion) -> Motion {
        Motion {
            lin: self.ang.cross(&m.lin) + self.lin.cross(&m.ang),
            ang: self.ang.cross(&m.ang),
        }
    }

    /// Force cross product `self ×* f`.
    #[inline(always)]
    pub fn cross_force(&self, f: &Force) -> Force {
        Force {
            lin: self.ang.cross(&f.lin),
            ang: self.ang.cross(&f.ang) + self.lin.cross(&f.lin),
        }
    }

    /// `self · f` (power).
    #[inline(always)]
    pub fn dot(&self, f: &Force) -> f64 {
        self.lin.dot(&f.lin) + self.ang.dot(&f.ang)
    }

    /// `s · self`, the motion scaled by a joint rate or acceleration.
    #[inline(always)]
    pub fn scaled(&self, s: f64) -> Motion {
        Motion {
            lin: self.lin * s,
            ang: self.ang * s,
        }
    }

    /// Linear velocity of the body-fixed point at `p` (same reference frame as `self`).
    #[inline(always)]
    pub fn velocity_at(&self, p: &V3) -> V3 {
        self.lin + self.ang.cross(p)
    }
}

impl std::ops::Add for Motion {
    type Output = Motion;
    #[inline(always)]
    fn add(self, o: Motion) -> Motion {
        Motion {
            lin: self.lin + o.lin,
            ang: self.ang + o.ang,
        }
    }
}

impl std::ops::AddAssign for Force {
    #[inline(always)]
    fn add_assign(&mut self, o: Force) {
        self.lin += o.lin;
        self.ang += o.ang;
    }
}

impl std::ops::Add for Force {
    type Output = Force;
    #[inline(always)]
    fn add(self, o: Force) -> Force {
        Force {
            lin: self.lin + o.lin,
            ang: self.ang + o.ang,
        }
    }
}

impl Force {
    /// The zero force.
    pub const ZERO: Force = Force {
        lin: Vector3::new(0.0, 0.0, 0.0),
        ang: Vector3::new(0.0, 0.0, 0.0),
    };
}

/// Body inertia in its own body frame: mass, centre of mass, rotational inertia about the CoM.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct BodyInertia {
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass in the body frame (m).
    pub com: V3,
    /// Rotational inertia about the CoM, body axes (kg m²).
    pub inertia: M3,
}

impl BodyInertia {
    /// A massless body.
    pub const ZERO: BodyInertia = BodyInertia {
        mass: 0.0,
        com: Vector3::new(0.0, 0.0, 0.0),
        inertia: Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    };

    /// Expresses the inertia in the parent frame of `x` (the body frame being the child).
    pub fn transformed(&self, x: &Se3) -> BodyInertia {
        BodyInertia {
            mass: self.mass,
            com: x.act_point(&self.com),
            inertia: x.rot * self.inertia * x.rot.transpose(),
        }
    }

    /// Sum of two rigidly attached inertias expressed in the same frame (parallel-axis theorem).
    pub fn merged(&self, o: &BodyInertia) -> BodyInertia {
        let m = self.mass + o.mass;
        if m <= 0.0 {
            return BodyInertia::ZERO;
        }
        let c = (self.com * self.mass + o.com * o.mass) / m;
        let shift = |b: &BodyInertia| {
            let d = b.com - c;
            b.inertia + (M3::identity() * d.norm_squared() - d * d.transpose()) * b.mass
        };
        BodyInertia {
            mass: m,
            com: c,
            inertia: shift(self) + shift(o),
        }
    }

    /// The spatial inertia about the origin of the frame this inertia is expressed in.
    #[inline(always)]
    pub fn spatial(&self) -> Inertia {
        let h = self.com * self.mass;
        let c = self.com;
        // I_O = I_c − m [c]×² = I_c + m (|c|² I − c cᵀ)
        let io = self.inertia + (M3::identity() * c.norm_squared() - c * c.transpose()) * self.mass;
        Inertia {
            mass: self.mass,
            h,
            rot: io,
        }
    }
}

/// Spatial inertia about a reference origin in the linear representation `(m, h = m c, I_O)`,
/// where sums of bodies are plain sums of the three parts.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Inertia {
    /// Mass.
    pub mass: f64,
    /// First moment `m c` about the origin.
    pub h: V3,
    /// Rotational inertia about the origin.
    pub rot: M3,
}

impl Inertia {
    /// Momentum `I v` of a body moving with spatial velocity `v`.
    #[inline(always)]
    pub fn mul(&self, v: &Motion) -> Force {
        Force {
            lin: v.lin * self.mass - self.h.cross(&v.ang),
            ang: self.rot * v.ang + self.h.cross(&v.lin),
        }
    }

    /// Adds another inertia about the same origin.
    #[inline(always)]
    pub fn add_assign(&mut self, o: &Inertia) {
        self.mass += o.mass;
        self.h += o.h;
        self.rot += o.rot;
    }
}

/// Skew-symmetric matrix `[v]×`.
#[inline(always)]
pub fn skew(v: &V3) -> M3 {
    M3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// Rotation log map: axis-angle vector `θ u` of `r`, accurate near 0 (no `acos`) and near π.
pub fn log3(r: &M3) -> V3 {
    // Skew part gives sin θ · u, the trace gives cos θ.
    let w = V3::new(
        r[(2, 1)] - r[(1, 2)],
        r[(0, 2)] - r[(2, 0)],
        r[(1, 0)] - r[(0, 1)],
    ) * 0.5;
    let s = w.norm();
    let c = ((r.trace() - 1.0) * 0.5).clamp(-1.0, 1.0);
    let th = s.atan2(c);
    if c > 0.0 || s > 1e-3 {
        return if s < 1e-300 { w } else { w * (th / s) };
    }
    // Near π: u uᵀ = (sym(R) − c I) / (1 − c); take the best-conditioned column.
    let b = (r + r.transpose()) * 0.5 - M3::identity() * c;
    let k = (0..3)
        .max_by(|&i, &j| b[(i, i)].total_cmp(&b[(j, j)]))
        .unwrap_or(0);
    let mut u = b.column(k) / b[(k, k)].max(1e-300).sqrt();
    u /= u.norm();
    if u.dot(&w) < 0.0 {
        u = -u;
    }
    u * th
}

/// Rotation exp map of an axis-angle vector.
pub fn exp3(w: &V3) -> M3 {
    *nalgebra::Rotation3::new(*w).matrix()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log3_inverts_exp3_from_tiny_to_near_pi() {
        for &th in &[
            0.0,
            1e-12,
            1e-7,
            1e-3,
            0.5,
            2.0,
            3.0,
            3.0 + 0.14159,
            std::f64::consts::PI - 1e-9,
        ] {
            for axis in [
                V3::new(1.0, 2.0, -0.5),
                V3::new(0.0, 0.0, 1.0),
                V3::new(-1.0, 0.1, 0.1),
            ] {
                let w = axis.normalize() * th;
                let back = log3(&exp3(&w));
                assert!(
                    (back - w).norm() <= 1e-9 * th.max(1e-3),
                    "θ={th}: {back} vs {w}"
                );
            }
        }
    }
}
