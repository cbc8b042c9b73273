//! Dense QP description with storage sized once.
//!
//! ```text
//! minimise   ½ xᵀ H x + gᵀ x
//! subject to A x = b                                  (m_eq rows)
//!            l ≤ C x ≤ u                              (m_in rows, ±∞ allowed)
//!            ‖(C_k x + d_k)[1..]‖ ≤ (C_k x + d_k)[0]  (second-order cones, row groups of K x + d)
//! ```
//!
//! All matrices are column-major faer [`Mat<f64>`]. Only the **lower triangle** of `H` is read
//! (by every backend and by [`QpProblem::objective`]). The cone rows are stacked in one matrix
//! `K` (`m_cone × n`) with offset `d`; cone `k` owns the next `cone_dims()[k]` rows, its first row
//! being the "radius" row.
//!
//! Mutable access to a matrix (`h_mut`, `a_mut`, `c_mut`, `cone_k_mut`) bumps
//! [`QpProblem::matrix_version`]; a backend may reuse its factorizations while the version (and
//! the problem [`id`](QpProblem::id)) is unchanged. Vectors (`g`, `b`, `l`, `u`, `d`) can be
//! written freely.

use super::backend::{ConstraintRef, NonFinite, QpError, QpField};
use super::kernels;
use faer::{Mat, MatMut, MatRef};
use std::sync::atomic::{AtomicU64, Ordering};

static NEXT_ID: AtomicU64 = AtomicU64::new(1);

/// A dense convex QP with optional second-order cones, sized at construction.
#[derive(Debug)]
pub struct QpProblem {
    h: Mat<f64>,
    g: Vec<f64>,
    a: Mat<f64>,
    b: Vec<f64>,
    c: Mat<f64>,
    l: Vec<f64>,
    u: Vec<f64>,
    cone_dims: Vec<usize>,
    cone_k: Mat<f64>,
    cone_d: Vec<f64>,
    id: u64,
    matrix_version: u64,
}

impl Clone for QpProblem {
    /// Copies the data; the clone gets a fresh [`id`](QpProblem::id).
    fn clone(&self) -> Self {
        Self {
            h: self.h.clone(),
            g: self.g.clone(),
            a: self.a.clone(),
            b: self.b.clone(),
            c: self.c.clone(),
            l: self.l.clone(),
            u: self.u.clone(),
            cone_dims: self.cone_dims.clone(),
            cone_k: self.cone_k.clone(),
            cone_d: self.cone_d.clone(),
            id: NEXT_ID.fetch_add(1, Ordering::Relaxed),
            matrix_version: 0,
        }
    }
}

impl QpProblem {
    /// A zero problem with `n` variables, `m_eq` equalities and `m_in` two-sided inequalities
    /// (bounds initialised to `-∞ ≤ C x ≤ +∞`).
    pub fn new(n: usize, m_eq: usize, m_in: usize) -> Self {
        Self::with_cones(n, m_eq, m_in, &[])
    }

    /// Like [`new`](Self::new), plus second-order cones of the given dimensions (each ≥ 1).
    pub fn with_cones(n: usize, m_eq: usize, m_in: usize, cone_dims: &[usize]) -> Self {
        assert!(
            cone_dims.iter().all(|&d| d >= 1),
            "cone dimensions must be >= 1"
        );
        let m_cone: usize = cone_dims.iter().sum();
        Self {
            h: Mat::zeros(n, n),
            g: vec![0.0; n],
            a: Mat::zeros(m_eq, n),
            b: vec![0.0; m_eq],
            c: Mat::zeros(m_in, n),
            l: vec![f64::NEG_INFINITY; m_in],
            u: vec![f64::INFINITY; m_in],
            cone_dims: cone_dims.to_vec(),
            cone_k: Mat::zeros(m_cone, n),
            cone_d: vec![0.0; m_cone],
            id: NEXT_ID.fetch_add(1, Ordering::Relaxed),
            matrix_version: 0,
        }
    }

    /// Number of variables.
    pub fn n(&self) -> usize {
        self.g.len()
    }
    /// Number of equality rows.
    pub fn m_eq(&self) -> usize {
        self.b.len()
    }
    /// Number of two-sided inequality rows.
    pub fn m_in(&self) -> usize {
        self.l.len()
    }
    /// Total number of cone rows (sum of `cone_dims`).
    pub fn m_cone(&self) -> usize {
        self.cone_d.len()
    }
    /// Dimensions of the second-order cones, in row order.
    pub fn cone_dims(&self) -> &[usize] {
        &self.cone_dims
    }
    /// True if the problem has at least one second-order cone.
    pub fn has_cones(&self) -> bool {
        !self.cone_dims.is_empty()
    }
    /// Unique identity of this problem object (clones get a new one).
    pub fn id(&self) -> u64 {
        self.id
    }
    /// Counter bumped by every mutable access to a matrix.
    pub fn matrix_version(&self) -> u64 {
        self.matrix_version
    }

    /// Hessian `H` (only its lower triangle is read).
    pub fn h(&self) -> MatRef<'_, f64> {
        self.h.as_ref()
    }
    /// Mutable Hessian; bumps the matrix version.
    pub fn h_mut(&mut self) -> MatMut<'_, f64> {
        self.matrix_version += 1;
        self.h.as_mut()
    }
    /// Linear cost `g`.
    pub fn g(&self) -> &[f64] {
        &self.g
    }
    /// Mutable linear cost.
    pub fn g_mut(&mut self) -> &mut [f64] {
        &mut self.g
    }
    /// Equality matrix `A` (`m_eq × n`).
    pub fn a(&self) -> MatRef<'_, f64> {
        self.a.as_ref()
    }
    /// Mutable equality matrix; bumps the matrix version.
    pub fn a_mut(&mut self) -> MatMut<'_, f64> {
        self.matrix_version += 1;
        self.a.as_mut()
    }
    /// Equality right-hand side `b`.
    pub fn b(&self) -> &[f64] {
        &self.b
    }
    /// Mutable equality right-hand side.
    pub fn b_mut(&mut self) -> &mut [f64] {
        &mut self.b
    }
    /// Inequality matrix `C` (`m_in × n`).
    pub fn c(&self) -> MatRef<'_, f64> {
        self.c.as_ref()
    }
    /// Mutable inequality matrix; bumps the matrix version.
    pub fn c_mut(&mut self) -> MatMut<'_, f64> {
        self.matrix_version += 1;
        self.c.as_mut()
    }
    /// `H` and `g` at once (bumps the matrix version), for writing the objective.
    pub fn objective_mut(&mut self) -> (MatMut<'_, f64>, &mut [f64]) {
        self.matrix_version += 1;
        (self.h.as_mut(), &mut self.g)
    }
    /// `C`, `l` and `u` at once (bumps the matrix version), for writing inequality rows.
    pub fn ineq_mut(&mut self) -> (MatMut<'_, f64>, &mut [f64], &mut [f64]) {
        self.matrix_version += 1;
        (self.c.as_mut(), &mut self.l, &mut self.u)
    }
    /// Lower bounds `l` (`-∞` allowed).
    pub fn l(&self) -> &[f64] {
        &self.l
    }
    /// Upper bounds `u` (`+∞` allowed).
    pub fn u(&self) -> &[f64] {
        &self.u
    }
    /// Mutable lower bounds.
    pub fn l_mut(&mut self) -> &mut [f64] {
        &mut self.l
    }
    /// Mutable upper bounds.
    pub fn u_mut(&mut self) -> &mut [f64] {
        &mut self.u
    }
    /// Both bound vectors at once, `(l, u)`.
    pub fn bounds_mut(&mut self) -> (&mut [f64], &mut [f64]) {
        (&mut self.l, &mut self.u)
    }
    /// Stacked cone matrix `K` (`m_cone × n`).
    pub fn cone_k(&self) -> MatRef<'_, f64> {
        self.cone_k.as_ref()
    }
    /// Mutable cone matrix; bumps the matrix version.
    pub fn cone_k_mut(&mut self) -> MatMut<'_, f64> {
        self.matrix_version += 1;
        self.cone_k.as_mut()
    }
    /// Stacked cone offset `d`.
    pub fn cone_d(&self) -> &[f64] {
        &self.cone_d
    }
    /// Mutable cone offset.
    pub fn cone_d_mut(&mut self) -> &mut [f64] {
        &mut self.cone_d
    }

    /// Checks every entry: matrices, `g`, `b`, `d` finite; `l` finite or `-∞`; `u` finite or `+∞`.
    pub fn check_finite(&self) -> Result<(), QpError> {
        self.check_entries(true)
    }

    /// [`Self::check_finite`] but for `C`, for a caller that reads every entry of `C` anyway
    /// (the dense backend's row norms) and calls [`Self::check_finite`] when one is not finite.
    /// On a failure the error is [`Self::check_finite`]'s (the fields in the same order).
    pub(crate) fn check_finite_but_c(&self) -> Result<(), QpError> {
        self.check_entries(false).or_else(|_| self.check_finite())
    }

    fn check_entries(&self, with_c: bool) -> Result<(), QpError> {
        fn mat(m: &Mat<f64>, field: QpField) -> Result<(), QpError> {
            // Branch-free scan first; locate the entry only on failure.
            match kernels::first_non_finite_col(m.as_ref()) {
                Some(j) => {
                    let row = m.col_as_slice(j).iter().position(|v| !v.is_finite());
                    let row = row.unwrap_or(0);
                    Err(QpError::NonFinite(NonFinite { field, row, col: j }))
                }
                None => Ok(()),
            }
        }
        fn vec(v: &[f64], field: QpField, ok: impl Fn(f64) -> bool) -> Result<(), QpError> {
            match v.iter().position(|&x| !ok(x)) {
                Some(row) => Err(QpError::NonFinite(NonFinite { field, row, col: 0 })),
                None => Ok(()),
            }
        }
        mat(&self.h, QpField::H)?;
        vec(&self.g, QpField::G, f64::is_finite)?;
        mat(&self.a, QpField::A)?;
        vec(&self.b, QpField::B, f64::is_finite)?;
        if with_c {
            mat(&self.c, QpField::C)?;
        }
        vec(&self.l, QpField::L, |x| {
            x.is_finite() || x == f64::NEG_INFINITY
        })?;
        vec(&self.u, QpField::U, |x| x.is_finite() || x == f64::INFINITY)?;
        mat(&self.cone_k, QpField::ConeK)?;
        vec(&self.cone_d, QpField::ConeD, f64::is_finite)?;
        Ok(())
    }

    /// `½ xᵀ H x + gᵀ x`, reading the lower triangle of `H`.
    pub fn objective(&self, x: &[f64]) -> f64 {
        let n = self.n();
        let mut quad = 0.0;
        for j in 0..n {
            let col = self.h.col_as_slice(j);
            quad += 0.5 * col[j] * x[j] * x[j];
            let mut s = 0.0;
            for i in j + 1..n {
                s += col[i] * x[i];
            }
            quad += s * x[j];
        }
        quad + kernels::dot(&self.g, x)
    }

    /// `out = H x` with `H` taken symmetric from its lower triangle.
    pub fn h_times(&self, x: &[f64], out: &mut [f64]) {
        let n = self.n();
        out[..n].fill(0.0);
        for j in 0..n {
            let col = self.h.col_as_slice(j);
            out[j] += col[j] * x[j];
            let mut s = 0.0;
            for i in j + 1..n {
                out[i] += col[i] * x[j];
                s += col[i] * x[i];
            }
            out[j] += s;
        }
    }

    /// Largest violation of the equality, inequality and cone constraints at `x` (0 if feasible).
    pub fn max_violation(&self, x: &[f64]) -> f64 {
        self.worst_violation(x).0
    }

    /// Largest constraint violation at `x` and the constraint where it occurs (`None` if none is
    /// violated). Allocates scratch; see [`worst_violation_with`](Self::worst_violation_with).
    pub fn worst_violation(&self, x: &[f64]) -> (f64, Option<ConstraintRef>) {
        let mut ax = vec![0.0; self.m_eq()];
        let mut cx = vec![0.0; self.m_in()];
        let mut kx = vec![0.0; self.m_cone()];
        self.worst_violation_with(x, &mut ax, &mut cx, &mut kx)
    }

    /// [`worst_violation`](Self::worst_violation) with caller scratch of lengths `m_eq`, `m_in`,
    /// `m_cone` (no allocation); on return they hold `A x`, `C x` and `K x + d`.
    pub fn worst_violation_with(
        &self,
        x: &[f64],
        ax: &mut [f64],
        cx: &mut [f64],
        kx: &mut [f64],
    ) -> (f64, Option<ConstraintRef>) {
        cx.fill(0.0);
        kernels::gemv_n(cx, self.c.as_ref(), x, 1.0);
        self.worst_violation_given_cx(x, ax, cx, kx)
    }

    /// [`Self::worst_violation_with`] with `C x` given in `cx` (computed by the caller from the
    /// same `x`).
    pub(crate) fn worst_violation_given_cx(
        &self,
        x: &[f64],
        ax: &mut [f64],
        cx: &[f64],
        kx: &mut [f64],
    ) -> (f64, Option<ConstraintRef>) {
        let mut worst = Worst::default();
        self.equality_violation_with(x, ax, &mut worst);
        for (i, &v) in cx.iter().enumerate() {
            worst.bounds(self.l[i], v, self.u[i], i);
        }
        self.cone_violation_with(x, kx, &mut worst);
        (worst.value, worst.at)
    }

    /// The value of [`Self::worst_violation_given_cx`] without its location, the bound rows in
    /// one branch-free pass (a caller that needs the location only above a tolerance asks the
    /// located form then). The same value: the largest violation, at least 0, NaN if one is.
    pub(crate) fn residual_given_cx(
        &self,
        x: &[f64],
        ax: &mut [f64],
        cx: &[f64],
        kx: &mut [f64],
    ) -> f64 {
        let mut worst = Worst::default();
        self.equality_violation_with(x, ax, &mut worst);
        let (mut most, mut nan) = (worst.value, worst.value.is_nan());
        for ((&l, &v), &u) in self.l.iter().zip(cx).zip(&self.u) {
            let (a, b) = (l - v, v - u);
            nan |= a.is_nan() | b.is_nan();
            most = if a > most { a } else { most };
            most = if b > most { b } else { most };
        }
        worst.value = if nan { f64::NAN } else { most };
        self.cone_violation_with(x, kx, &mut worst);
        worst.value
    }

    /// The equality rows' part of [`Self::worst_violation_with`]: `|A x − b|` into `worst`, `A x`
    /// into `ax`.
    pub(crate) fn equality_violation_with(&self, x: &[f64], ax: &mut [f64], worst: &mut Worst) {
        ax.fill(0.0);
        kernels::gemv_n(ax, self.a.as_ref(), x, 1.0);
        for (i, (&v, &b)) in ax.iter().zip(&self.b).enumerate() {
            worst.see((v - b).abs(), ConstraintRef::Eq(i));
        }
    }

    /// The second-order cones' part of [`Self::worst_violation_with`]: `‖s₁‖ − s₀` of `s = K x +
    /// d` into `worst`, `K x + d` into `kx`.
    pub(crate) fn cone_violation_with(&self, x: &[f64], kx: &mut [f64], worst: &mut Worst) {
        kx.fill(0.0);
        kernels::gemv_n(kx, self.cone_k.as_ref(), x, 1.0);
        let mut r0 = 0;
        for (k, &d) in self.cone_dims.iter().enumerate() {
            for (s, &o) in kx[r0..r0 + d].iter_mut().zip(&self.cone_d[r0..r0 + d]) {
                *s += o;
            }
            let t: f64 = kx[r0 + 1..r0 + d].iter().map(|s| s * s).sum();
            worst.see(t.sqrt() - kx[r0], ConstraintRef::Cone(k));
            r0 += d;
        }
    }
}

/// The largest constraint violation seen so far and where it is; a NaN violation counts as the
/// worst.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Worst {
    /// The violation (0 if none is positive).
    pub value: f64,
    /// Where, if any was positive or NaN.
    pub at: Option<ConstraintRef>,
}

impl Worst {
    /// Keeps `v` at `c` if it is worse (or NaN).
    #[inline]
    pub fn see(&mut self, v: f64, c: ConstraintRef) {
        if v.is_nan() || v > self.value {
            *self = Worst {
                value: v,
                at: Some(c),
            };
        }
    }

    /// Row `i`'s value `v` against its bounds `[l, u]`.
    #[inline]
    pub fn bounds(&mut self, l: f64, v: f64, u: f64, i: usize) {
        self.see(l - v, ConstraintRef::Lower(i));
        self.see(v - u, ConstraintRef::Upper(i));
    }
}

/// `Σ_j M[i, j] x[j]` for a column-major matrix.
pub(crate) fn row_dot(m: MatRef<'_, f64>, i: usize, x: &[f64]) -> f64 {
    let mut s = 0.0;
    for (j, &xj) in x.iter().enumerate().take(m.ncols()) {
        s += m[(i, j)] * xj;
    }
    s
}
