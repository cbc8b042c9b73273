//! Contacts: force maps, contact-kinematics rows and friction-cone rows (docs/method.md §4).
//!
//! Forces `w` are expressed in the contact's *normal frame*: the contact frame rotated so that
//! `z` is the contact normal. The wrench they exert on the robot, in the contact frame at its
//! origin, is `G w` with a constant `G` (6 × d); the generalized force is `J_cᵀ G w` with `J_c`
//! the frame's local Jacobian, or for a self-contact the relative one `J_a(p) − J_b(p)`
//! (docs/method.md §6, self-collision as support).

use crate::model::Model;
use crate::program::{Cone, ContactModel, ContactProgram};
use crate::spatial::{skew, M3, V3};

/// Constant data of one contact, derived from the program once.
#[derive(Clone, Debug)]
pub(crate) struct ContactRows {
    /// Number of force variables.
    pub d: usize,
    /// First force variable in `x`.
    pub offset: usize,
    /// Kinematic rows (6 for a sole, 3 for a point).
    pub motion_rows: usize,
    /// `G` (6 × d, column-major): wrench in the contact frame from the force variables.
    pub g: Vec<f64>,
    /// Linear cone rows on the force variables (row-major, `cone_rows × d`), `C w ≤ 0` except
    /// the last row, the normal-force bound `fmin ≤ Σ f_z ≤ fmax`.
    pub cone: Vec<f64>,
    /// Number of linear cone rows.
    pub cone_rows: usize,
    /// Second-order cones `‖(f_x, f_y)‖ ≤ μ f_z`: per cone, the force-variable index of `f_x`.
    pub soc: Vec<usize>,
    /// Friction coefficient (for the second-order cones).
    pub mu: f64,
    /// Normal-force bounds while active.
    pub fmin: f64,
    /// Upper normal-force bound while active.
    pub fmax: f64,
    /// Whether the contact currently carries force.
    pub active: bool,
    /// Self-contact (`between`): the other body `b`, on which the opposite wrench acts.
    pub other: Option<usize>,
    /// Self-contact whose two bodies are joined by fewer joints than the contact has motion
    /// rows (thigh and calf: the knee only): the velocity columns of those joints. `J_rel` has
    /// rank `path.len()` there, so its rows are replaced by the `path.len()` independent rows
    /// `J_pathᵀ J_rel v̇ = −J_pathᵀ (J̇_rel v)` (the least-squares form of `J_rel v̇ = −J̇_rel v`;
    /// the part of the relative drift outside the range of `J_rel` is the joints' to carry).
    /// Empty otherwise.
    pub path: Vec<usize>,
    /// Rows of the contact's Jacobian that its kinematics constrain (3 point, 6 surface), before
    /// the reduction to `path`.
    pub jac_rows: usize,
}

/// Rotation taking `z` onto the unit `normal`.
fn normal_rotation(normal: Option<V3>) -> M3 {
    let Some(n) = normal else {
        return M3::identity();
    };
    let n = n.normalize();
    let z = V3::z();
    if n.dot(&z) < -1.0 + 1e-12 {
        return M3::new(1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0);
    }
    *nalgebra::Rotation3::rotation_between(&z, &n)
        .unwrap_or_else(nalgebra::Rotation3::identity)
        .matrix()
}

/// Appends the 4 rows of the linear friction pyramid `|f_x|, |f_y| ≤ μ̄ f_z` of the 3D force at
/// variables `k..k+3` (rows of width `d`).
fn pyramid_rows(rows: &mut Vec<f64>, d: usize, k: usize, mu_bar: f64) {
    for (t, s) in [(0, 1.0), (0, -1.0), (1, 1.0), (1, -1.0)] {
        let mut r = vec![0.0; d];
        r[k + t] = s;
        r[k + 2] = -mu_bar;
        rows.extend(r);
    }
}

impl ContactRows {
    /// Builds the constant rows of `c`, its force variables starting at `offset`.
    pub fn new(c: &ContactProgram, offset: usize) -> ContactRows {
        let d = c.force_dim();
        let rn = normal_rotation(c.normal);
        let mut g = vec![0.0; 6 * d];
        let exact = c.cone == Cone::Exact;
        // Inner pyramid: |f_t| ≤ μ f_n holds whenever |f_x|, |f_y| ≤ μ/√2 f_n.
        let mu_bar = c.mu / std::f64::consts::SQRT_2;
        let mut cone = Vec::new();
        let mut soc = Vec::new();
        let put = |g: &mut Vec<f64>, r: usize, col: usize, v: f64| g[6 * col + r] = v;
        match &c.model {
            ContactModel::WrenchCone { half_size } => {
                for i in 0..3 {
                    for j in 0..3 {
                        put(&mut g, i, j, rn[(i, j)]);
                        put(&mut g, 3 + i, 3 + j, rn[(i, j)]);
                    }
                }
                let [dx, dy] = *half_size;
                // w = (fx, fy, fz, τx, τy, τz) in the normal frame.
                let mut row = |coef: [f64; 6]| cone.extend_from_slice(&coef);
                if exact {
                    soc.push(0);
                } else {
                    row([1.0, 0.0, -mu_bar, 0.0, 0.0, 0.0]);
                    row([-1.0, 0.0, -mu_bar, 0.0, 0.0, 0.0]);
                    row([0.0, 1.0, -mu_bar, 0.0, 0.0, 0.0]);
                    row([0.0, -1.0, -mu_bar, 0.0, 0.0, 0.0]);
                }
                // Centre of pressure inside the sole.
                row([0.0, 0.0, -dx, 0.0, 1.0, 0.0]);
                row([0.0, 0.0, -dx, 0.0, -1.0, 0.0]);
                row([0.0, 0.0, -dy, 1.0, 0.0, 0.0]);
                row([0.0, 0.0, -dy, -1.0, 0.0, 0.0]);
                // Yaw torque: τmin ≤ τz ≤ τmax, each |a| + |b| bound as four rows.
                let m = mu_bar;
                for s1 in [1.0, -1.0] {
                    for s2 in [1.0, -1.0] {
                        row([s1 * dy, s2 * dx, -m * (dx + dy), -s1 * m, -s2 * m, -1.0]);
                        row([s1 * dy, s2 * dx, -m * (dx + dy), s1 * m, s2 * m, 1.0]);
                    }
                }
                row([0.0, 0.0, 1.0, 0.0, 0.0, 0.0]);
            }
            ContactModel::FourForces { corners } => {
                for (k, p) in corners.iter().enumerate() {
                    let px = skew(p) * rn;
                    for i in 0..3 {
                        for j in 0..3 {
                            put(&mut g, i, 3 * k + j, rn[(i, j)]);
                            put(&mut g, 3 + i, 3 * k + j, px[(i, j)]);
                        }
                    }
                    if exact {
                        soc.push(3 * k);
                    } else {
                        pyramid_rows(&mut cone, d, 3 * k, mu_bar);
                    }
                }
                let mut sum = vec![0.0; d];
                for k in 0..corners.len() {
                    sum[3 * k + 2] = 1.0;
                }
                cone.extend(sum);
            }
            ContactModel::Point => {
                for i in 0..3 {
                    for j in 0..3 {
                        put(&mut g, i, j, rn[(i, j)]);
                    }
                }
                if exact {
                    soc.push(0);
                } else {
                    pyramid_rows(&mut cone, d, 0, mu_bar);
                }
                cone.extend([0.0, 0.0, 1.0]);
            }
        }
        let cone_rows = cone.len() / d;
        ContactRows {
            d,
            offset,
            motion_rows: c.motion_dim(),
            g,
            cone,
            cone_rows,
            soc,
            mu: c.mu,
            fmin: c.fmin,
            fmax: c.fmax,
            active: c.active,
            other: None,
            path: Vec::new(),
            jac_rows: c.motion_dim(),
        }
    }

    /// Makes this a self-contact against body `other`, the contact frame being on body `body`.
    /// Fails when the two bodies share every joint (nothing can move them apart).
    pub fn between(mut self, model: &Model, body: usize, other: usize) -> Result<Self, ()> {
        let path = path_columns(model, body, other);
        if path.is_empty() {
            return Err(());
        }
        if path.len() < self.jac_rows {
            self.motion_rows = path.len();
            self.path = path;
        }
        self.other = Some(other);
        Ok(self)
    }

    /// Bounds `(l, u)` of linear cone row `r`: `(−∞, 0]` for the cone rows, the normal-force
    /// bound for the last row (`[0, 0]` while inactive, which zeroes every force variable).
    pub fn cone_bounds(&self, r: usize) -> (f64, f64) {
        if r + 1 < self.cone_rows {
            (f64::NEG_INFINITY, 0.0)
        } else if self.active {
            (self.fmin, self.fmax)
        } else {
            (0.0, 0.0)
        }
    }

    /// Column `col` of `G` (6 entries).
    pub fn g_col(&self, col: usize) -> &[f64] {
        &self.g[6 * col..6 * col + 6]
    }
}

/// Velocity columns of the joints on the tree path between bodies `a` and `b` (those of one
/// body's ancestors that are not the other's), ascending: the only nonzero columns of their
/// relative Jacobian.
fn path_columns(model: &Model, a: usize, b: usize) -> Vec<usize> {
    let chain = |mut i: usize| {
        let mut c = vec![i];
        while let Some(p) = model.bodies[i].parent {
            c.push(p);
            i = p;
        }
        c
    };
    let (ca, cb) = (chain(a), chain(b));
    let mut cols: Vec<usize> = ca
        .iter()
        .filter(|i| !cb.contains(i))
        .chain(cb.iter().filter(|i| !ca.contains(i)))
        .filter(|&&i| i > 0)
        .map(|&i| model.joint_v_index(i - 1))
        .collect();
    cols.sort_unstable();
    cols
}
