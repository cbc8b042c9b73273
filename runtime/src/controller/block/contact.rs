//! Contacts: force maps, contact-kinematics rows and friction-cone rows (docs/method.md §4).
//!
//! Rows of contact `c` (force variables `w_c` at columns `offset..offset + d`):
//!
//! * kinematics (equality, `motion_rows`): `J_c v̇ = −J̇_c v` while active (columns of the
//!   frame's ancestors), `w_c = 0` (or `G w_c = 0`) while released (its force columns);
//! * linear cone (inequality, `cone_rows`, force columns only): `C w_c ≤ 0` and the normal-force
//!   bound `fmin ≤ Σ f_z ≤ fmax` (`[0, 0]` while released), docs/method.md §4 eqs. 7–9;
//! * exact friction cones (second-order, 3 rows each): `‖(f_x, f_y)‖ ≤ μ f_z`.
//!
//! Forces `w` are expressed in the contact's *normal frame*: the contact frame rotated so that
//! `z` is the contact normal. The wrench they exert on the robot, in the contact frame at its
//! origin, is `G w` with a constant `G` (6 × d); the generalized force is `J_cᵀ G w` with `J_c`
//! the frame's local Jacobian, or for a self-contact the relative one `J_a(p) − J_b(p)`
//! (docs/method.md §6, self-collision as support).

use super::{Basis, IneqRows, Param, RowMap};
use crate::controller::contact_cost::ContactCost;
use crate::controller::state::ContactState;
use crate::dynamics::{self, Data, Reference};
use crate::model::Model;
use crate::program::{Cone, ContactModel, ContactProgram};
use crate::qp::kernels::{dot, gemm_over, transpose};
use crate::qp::problem::Worst;
use crate::qp::{col_slice_mut, QpProblem};
use crate::spatial::{skew, M3, V3};
use faer::{Mat, MatMut, MatRef};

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
    /// The contact frame (on body `a`).
    pub frame: usize,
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
    /// The regularisation of the resultant wrench (docs/method.md eq. (5.2)); no rows when off.
    pub cost: ContactCost,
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

/// Number of linear cone rows of a contact of `model` (the normal-force row included).
fn cone_row_count(model: &ContactModel, exact: bool) -> usize {
    let (pyramids, sole) = match model {
        ContactModel::WrenchCone { .. } => (1, 4 + 8),
        ContactModel::FourForces { corners } => (corners.len(), 0),
        ContactModel::Point => (1, 0),
    };
    let friction = if exact { 0 } else { 4 * pyramids };
    friction + sole + 1
}

/// Writes the linear cone rows of a contact of `model` (row-major, width `d`,
/// [`cone_row_count`] rows) for friction coefficient `mu`, the normal-force row last. Shared by
/// construction and [`ContactRows::set_mu`], so that retuning `μ` rewrites the same rows in
/// place.
fn write_cone_rows(model: &ContactModel, exact: bool, d: usize, mu: f64, out: &mut [f64]) {
    out.fill(0.0);
    let mut r = 0;
    // Inner pyramid: |f_t| ≤ μ f_n holds whenever |f_x|, |f_y| ≤ μ/√2 f_n.
    let mu_bar = mu / std::f64::consts::SQRT_2;
    // The 4 rows |f_x|, |f_y| ≤ μ̄ f_z of the 3D force at variables `k..k+3`, from row `r`.
    let pyramid = |out: &mut [f64], r: usize, k: usize| {
        for (i, (t, s)) in [(0, 1.0), (0, -1.0), (1, 1.0), (1, -1.0)]
            .into_iter()
            .enumerate()
        {
            let row = &mut out[(r + i) * d..(r + i + 1) * d];
            row[k + t] = s;
            row[k + 2] = -mu_bar;
        }
    };
    match model {
        ContactModel::WrenchCone { half_size } => {
            let [dx, dy] = *half_size;
            // w = (fx, fy, fz, τx, τy, τz) in the normal frame.
            let mut row = |coef: [f64; 6]| {
                out[r * d..(r + 1) * d].copy_from_slice(&coef);
                r += 1;
            };
            if !exact {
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
            if !exact {
                for k in 0..corners.len() {
                    pyramid(out, r, 3 * k);
                    r += 4;
                }
            }
            for k in 0..corners.len() {
                out[r * d + 3 * k + 2] = 1.0;
            }
        }
        ContactModel::Point => {
            if !exact {
                pyramid(out, r, 0);
                r += 4;
            }
            out[r * d + 2] = 1.0;
        }
    }
}

impl ContactRows {
    /// Builds the constant rows of `c`, its force variables starting at `offset`.
    pub fn new(c: &ContactProgram, offset: usize) -> ContactRows {
        let d = c.force_dim();
        let rn = normal_rotation(c.normal);
        let mut g = vec![0.0; 6 * d];
        let exact = c.cone == Cone::Exact;
        let mut cone = vec![0.0; cone_row_count(&c.model, exact) * d];
        write_cone_rows(&c.model, exact, d, c.mu, &mut cone);
        let mut soc = Vec::new();
        let put = |g: &mut Vec<f64>, r: usize, col: usize, v: f64| g[6 * col + r] = v;
        match &c.model {
            ContactModel::WrenchCone { .. } => {
                for i in 0..3 {
                    for j in 0..3 {
                        put(&mut g, i, j, rn[(i, j)]);
                        put(&mut g, 3 + i, 3 + j, rn[(i, j)]);
                    }
                }
                if exact {
                    soc.push(0);
                }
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
                    }
                }
            }
            ContactModel::Point => {
                for i in 0..3 {
                    for j in 0..3 {
                        put(&mut g, i, j, rn[(i, j)]);
                    }
                }
                if exact {
                    soc.push(0);
                }
            }
        }
        let cone_rows = cone.len() / d;
        let cost = ContactCost::new(c.regularization.as_ref(), &rn, &g, d);
        ContactRows {
            d,
            offset,
            motion_rows: c.motion_dim(),
            g,
            cone,
            cone_rows,
            soc,
            mu: c.mu,
            frame: c.frame,
            other: None,
            path: Vec::new(),
            jac_rows: c.motion_dim(),
            cost,
        }
    }

    /// Changes the friction coefficient of contact `c` (the program entry this was built
    /// from) to `mu`: rewrites the linear cone rows in place (same rows, same sparsity for
    /// `mu > 0`) and the second-order cones' `μ`. Allocates nothing.
    pub fn set_mu(&mut self, c: &ContactProgram, mu: f64) {
        write_cone_rows(&c.model, c.cone == Cone::Exact, self.d, mu, &mut self.cone);
        self.mu = mu;
    }

    /// Makes this a self-contact against body `other`, the contact frame being on body `body`.
    /// Fails when the two bodies share every joint (nothing can move them apart).
    pub fn between(mut self, model: &Model, body: usize, other: usize) -> Result<Self, ()> {
        let path = model.relative_path_columns(body, other);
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
    pub fn cone_bounds(&self, s: &ContactState, r: usize) -> (f64, f64) {
        if r + 1 < self.cone_rows {
            (f64::NEG_INFINITY, 0.0)
        } else if s.active {
            (s.fmin, s.fmax)
        } else {
            (0.0, 0.0)
        }
    }

    /// The normal force `Σ f_z` of the force variables `w` (the last cone row).
    pub fn normal_force(&self, w: &[f64]) -> f64 {
        let last = &self.cone[(self.cone_rows - 1) * self.d..self.cone_rows * self.d];
        dot(last, w)
    }

    /// Column `col` of `G` (6 entries).
    pub fn g_col(&self, col: usize) -> &[f64] {
        &self.g[6 * col..6 * col + 6]
    }
}

impl ContactRows {
    /// The contact's Jacobian (local axes, `6 × nv`) into `jac` and `K = Gᵀ J_c` (`d × nv`,
    /// column-major) into `k`. A self-contact uses `J_rel = J_a(p) − J_b(p)`, so `J_relᵀ G w`
    /// is `G w` on `a` and its opposite on `b` at the same point (docs/method.md §6.6).
    pub fn jacobians(&self, model: &Model, data: &Data, jac: &mut [f64], k: &mut [f64]) {
        match self.other {
            Some(b) => {
                dynamics::relative_jacobian(model, data, self.frame, b, Reference::Local, jac)
            }
            None => dynamics::frame_jacobian(model, data, self.frame, Reference::Local, jac),
        }
        if self.other.is_some() {
            for col in 0..model.nv() {
                self.k_col(jac, col, k);
            }
            return;
        }
        // J_c is zero outside the columns of the frame's ancestor joints (a foot: its leg and
        // the base), and so is K = Gᵀ J_c: only those columns are formed.
        k.fill(0.0);
        self.k_support(model, data, |col| self.k_col(jac, col, k));
    }

    /// Calls `f` on every column where `K` may be non-zero: the frame's ancestor joints', or
    /// every column for a self-contact.
    #[inline]
    pub fn k_support(&self, model: &Model, data: &Data, mut f: impl FnMut(usize)) {
        if self.other.is_some() {
            (0..model.nv()).for_each(f);
            return;
        }
        let mut b = Some(model.frames[self.frame].body);
        while let Some(bi) = b {
            for col in data.body_dofs(bi) {
                f(col);
            }
            b = model.bodies[bi].parent;
        }
    }

    /// Column `col` of `K = Gᵀ J_c` from that of `J_c`.
    #[inline]
    fn k_col(&self, jac: &[f64], col: usize, k: &mut [f64]) {
        let jc = &jac[6 * col..6 * col + 6];
        for f in 0..self.d {
            let gk = self.g_col(f);
            k[col * self.d + f] = (0..6).map(|r| gk[r] * jc[r]).sum();
        }
    }

    /// The kinematic rows `r0..r0 + motion_rows` of the hard equalities over the full `x`:
    /// `J_c v̇ = −J̇_c v` while active (§5 eq. (5) "contacts do not move"), `w = 0` (or
    /// `G w = 0`) while released. Every column of the rows is written.
    pub fn fill_kinematics(
        &self,
        model: &Model,
        data: &Data,
        s: &ContactState,
        jac: &[f64],
        r0: usize,
        qp: &mut QpProblem,
    ) {
        let (nv, mr) = (model.nv(), self.motion_rows);
        {
            let mut a = qp.a_mut();
            for col in 0..a.ncols() {
                let ac = &mut col_slice_mut(a.as_mut(), col)[r0..r0 + mr];
                set_short(ac, None);
                if col < nv {
                    if s.active && self.path.is_empty() {
                        set_short(ac, Some(&jac[6 * col..6 * col + mr]));
                    } else if s.active {
                        // Reduced self-contact rows: J_pathᵀ J_rel.
                        let jr = self.jac_rows;
                        for (i, &pc) in self.path.iter().enumerate() {
                            ac[i] = (0..jr).map(|r| jac[6 * pc + r] * jac[6 * col + r]).sum();
                        }
                    }
                } else if !s.active && (self.offset..self.offset + self.d).contains(&col) {
                    let f = col - self.offset;
                    for r in 0..mr {
                        ac[r] = if self.d == mr {
                            f64::from(u8::from(f == r))
                        } else {
                            self.g_col(f)[r]
                        };
                    }
                }
            }
        }
        let drift = match self.other {
            Some(o) => dynamics::relative_drift(model, data, self.frame, o, Reference::Local),
            None => dynamics::frame_drift(model, data, self.frame, Reference::Local),
        };
        let d6 = |r: usize| {
            if r < 3 {
                drift.lin[r]
            } else {
                drift.ang[r - 3]
            }
        };
        let b = &mut qp.b_mut()[r0..r0 + mr];
        for r in 0..mr {
            b[r] = if !s.active {
                0.0
            } else if self.path.is_empty() {
                -d6(r)
            } else {
                // Reduced self-contact rows: −J_pathᵀ (J̇_rel v).
                -(0..self.jac_rows)
                    .map(|k| jac[6 * self.path[r] + k] * d6(k))
                    .sum::<f64>()
            };
        }
    }

    /// The linear cone rows `r0..r0 + cone_rows` over `p` (docs/method.md §4 eqs. (4.1)–(4.4)):
    /// they touch the contact's force columns only. A row the hard equalities fix (a released
    /// contact's forces, in the null space) vanishes and is relaxed: the final hard-constraint
    /// check still covers it. `scratch` is `k × cone_rows` at least.
    pub fn fill_cone(
        &self,
        s: &ContactState,
        r0: usize,
        p: &Param<'_>,
        out: &mut IneqRows<'_>,
        scratch: &mut Mat<f64>,
    ) {
        let (nr, d) = (self.cone_rows, self.d);
        // Whether the rows are in place (else in `scratch`, transposed).
        let in_place = match p.basis {
            Basis::Identity => {
                for r in 0..nr {
                    for f in 0..d {
                        out.c[(r0 + r, self.offset + f)] = self.cone[r * d + f];
                    }
                }
                true
            }
            Basis::Null(ns) if (0..d).all(|f| ns.free_index(self.offset + f).is_some()) => {
                // Structured basis with free forces: the rows themselves, written in place (a
                // copy of a non-zero row never vanishes).
                for k in 0..out.c.ncols() {
                    col_slice_mut(out.c.as_mut(), k)[r0..r0 + nr].fill(0.0);
                }
                for f in 0..d {
                    let k = ns.free_index(self.offset + f).expect("free force");
                    let dst = &mut col_slice_mut(out.c.as_mut(), k)[r0..r0 + nr];
                    for (r, o) in dst.iter_mut().enumerate() {
                        *o = self.cone[r * d + f];
                    }
                }
                true
            }
            Basis::Null(ns) => {
                // Z_cᵀ Cᵀ (one product per contact), then transposed into place.
                let cone = MatRef::from_row_major_slice(&self.cone, nr, d);
                gemm_over(
                    scratch.as_mut().subcols_mut(0, nr),
                    ns.zt().subcols(self.offset, d),
                    cone.transpose(),
                    1.0,
                );
                false
            }
        };
        for r in 0..nr {
            let row = r0 + r;
            let a = &self.cone[r * d..(r + 1) * d];
            let (lo, hi) = self.cone_bounds(s, r);
            let gone = !in_place && eliminated(col_slice_mut(scratch.as_mut(), r), dot(a, a));
            if gone {
                out.l[row] = f64::NEG_INFINITY;
                out.u[row] = f64::INFINITY;
            } else {
                let cx: f64 = (0..d).map(|f| a[f] * p.x0(self.offset + f)).sum();
                out.l[row] = lo - cx;
                out.u[row] = hi - cx;
            }
        }
        if !in_place {
            transpose(
                scratch.as_ref().subcols(0, nr),
                out.c.as_mut().subrows_mut(r0, nr),
            );
        }
    }

    /// The linear cone rows' violation by `x` (its force columns), rows from `r0`, into `worst`.
    pub fn cone_violation(&self, s: &ContactState, r0: usize, x: &[f64], worst: &mut Worst) {
        let w = &x[self.offset..self.offset + self.d];
        for (r, a) in self.cone.chunks_exact(self.d).enumerate() {
            let (lo, hi) = self.cone_bounds(s, r);
            worst.bounds(lo, dot(a, w), hi, r0 + r);
        }
    }

    /// The exact friction cones `(μ f_z, f_x, f_y) ∈ SOC` (full `x`; their rows are constant).
    pub fn fill_soc(&self, rows: &RowMap, ci: usize, k: &mut MatMut<'_, f64>) {
        for (s, &fx) in self.soc.iter().enumerate() {
            let r0 = 3 * (rows.soc[ci] + s);
            let col = self.offset + fx;
            k[(r0, col + 2)] = self.mu;
            k[(r0 + 1, col)] = 1.0;
            k[(r0 + 2, col + 1)] = 1.0;
        }
    }
}

/// `dst = src` (zeros for `None`) for the few rows of one contact column: a sole's six written
/// as one fixed-size block, not through a libc call per column.
#[inline(always)]
fn set_short(dst: &mut [f64], src: Option<&[f64]>) {
    match (<&mut [f64; 6]>::try_from(&mut *dst), src) {
        (Ok(d), Some(s)) => *d = <[f64; 6]>::try_from(s).expect("six rows"),
        (Ok(d), None) => *d = [0.0; 6],
        (Err(_), Some(s)) => dst.copy_from_slice(s),
        (Err(_), None) => dst.fill(0.0),
    }
}

/// Whether a condensed row `r Z` vanishes next to its full row (squared norm `full2`): the
/// hard equalities fix it, and what is left is rounding noise, zeroed here.
pub(crate) fn eliminated(row: &mut [f64], full2: f64) -> bool {
    let n2 = dot(row, row);
    let gone = n2 <= 1e-18 * full2;
    if gone {
        row.fill(0.0);
    }
    gone
}
