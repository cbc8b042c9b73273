//! Dense, warm-started dual active-set QP backend (Goldfarb–Idnani), allocation-free per solve.
//!
//! # Method
//!
//! With `H = L Lᵀ` (faer Cholesky, in preallocated storage) the change of variables `ξ = Lᵀ x`
//! turns the QP into a least-distance problem `min ½‖ξ‖² + g̃ᵀξ` with `g̃ = L⁻¹ g` and constraint
//! normals `G = L⁻¹ [Aᵀ Cᵀ]` (the equality part bordered onto the factorization, an inequality
//! row's only when it enters the active set: one triangular solve). The
//! dual method of Goldfarb and Idnani starts at the unconstrained minimum `ξ = −g̃`, adds the
//! equalities, then repeatedly adds the most violated inequality (violations scaled by the row
//! norm of `C`), taking partial steps that drop active inequalities whose multiplier would turn
//! negative. Every iterate is the optimum of the problem restricted to its active set, so the
//! method needs no feasible start, and infeasibility shows up exactly when a violated constraint
//! is linearly dependent on the active set with no multiplier to trade: that constraint and the
//! active rows of its combination are reported (see [`QpBackend::conflicts`]).
//!
//! The active set is kept as a thin QR factorization `G_A = Q₁ R`, with `Q₁` explicit (`n × q`)
//! and updated by classical Gram–Schmidt with one selective re-orthogonalisation (`n × q` work per
//! addition) and by Givens rotations on removal. Linearly dependent equality rows that agree with
//! the others are skipped (counted in [`SolveInfo::redundant_equalities`]); inconsistent ones are
//! reported as infeasible.
//!
//! # Warm start
//!
//! * Matrices unchanged since the last solve (same problem [`id`](QpProblem::id) and
//!   [`matrix_version`](QpProblem::matrix_version)): the Cholesky factor, `G` and the QR of the
//!   last active set are reused; the iterate and multipliers on that set are recomputed in
//!   `O(n q)`. This is the case inside a strict-priority cascade and when only `g`, `b`, `l`, `u`
//!   change.
//! * Matrices changed: after the equalities, the previous active inequalities are re-added as
//!   equalities.
//!
//! In both cases active rows with a negative multiplier are then dropped one by one (each drop
//! moves to the optimum of the remaining set) before the ordinary dual iterations resume, so the
//! result is the same as from a cold start.
//!
//! # Allocation
//!
//! Everything is sized in [`DenseBackend::new`]; [`QpBackend::solve`] performs no heap
//! allocation, on success or on any error path (pinned by `runtime/tests/qp_alloc.rs`).

use super::backend::{check_dims, ConstraintRef, Duals, Numerical, QpBackend, QpError, SolveInfo};
use super::kernels::{
    add_row_squares, axpy, bordered_cholesky, copy, dot, gemv_n, gemv_t, rot, trsv_lower,
    trsv_lower_t,
};
use super::problem::QpProblem;
use faer::Mat;

/// Settings of the dense backend.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DenseOptions {
    /// Cap on active-set changes (additions and removals, equalities included) per solve.
    pub max_iter: usize,
    /// A row counts as satisfied when its violation divided by `‖C[i, :]‖` is at most this.
    pub feasibility_tol: f64,
    /// A constraint is linearly dependent on the active set when the part of its (transformed)
    /// normal outside the active span is at most this fraction of its norm.
    pub dependency_tol: f64,
    /// Added to the diagonal of `H` before factorization.
    pub regularization: f64,
    /// Start from the previous active set (and reuse factorizations when matrices are unchanged).
    pub warm_start: bool,
    /// A result violating a constraint by more than this is an error, never a success.
    pub residual_tol: f64,
}

impl Default for DenseOptions {
    fn default() -> Self {
        Self {
            max_iter: 1000,
            feasibility_tol: 1e-10,
            dependency_tol: 1e-10,
            regularization: 0.0,
            warm_start: true,
            residual_tol: 1e-6,
        }
    }
}

/// No side of an inequality row is active.
const INACTIVE: u8 = 0;
/// The lower side of an inequality row is active.
const LOWER: u8 = 1;
/// The upper side of an inequality row is active.
const UPPER: u8 = 2;
/// Relative independent part below which an equality row is added after the others.
const EQ_DEFER: f64 = 1e-3;

/// Outcome of adding a constraint as an equality.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Added {
    Yes,
    Dependent,
    Deferred,
}

/// A row violated within tolerance yet dependent on the active set: not added, not picked
/// again in this solve.
const SKIPPED: u8 = 3;

/// Goldfarb–Idnani dual active-set solver for strictly convex dense QPs (no cones).
pub struct DenseBackend {
    n: usize,
    m_eq: usize,
    m_in: usize,
    opts: DenseOptions,
    /// `[L; G_eqᵀ]`: Cholesky factor of `H + ρI` (lower triangle of the top `n × n` block) over
    /// the transformed equality normals `G_eqᵀ = A L⁻ᵀ` (rows `n..n+m_eq`). Inequality normals
    /// are transformed only when their row enters the active set ([`Self::load_normal`]): most
    /// rows never do, and the bordered factorization would cost `m_in n²/2` for all of them.
    t: Mat<f64>,
    /// Scratch `L⁻ᵀ v` (n).
    dx: Vec<f64>,
    /// Row `j` of `L` during the factorization.
    lrow: Vec<f64>,
    /// `1 / ‖C[i, :]‖` (1 for zero rows), scaling the violations.
    inv_cnorm: Vec<f64>,
    /// `(problem id, matrix version)` that `t` was computed for.
    fact_key: Option<(u64, u64)>,
    /// Orthonormal basis of the active normals (first `q` columns used).
    q1: Mat<f64>,
    /// Upper-triangular `R` of `G_A = Q₁ R`.
    r: Mat<f64>,
    /// Active constraints (encoded, see [`Self::decode`]) in factorization order.
    act: Vec<usize>,
    /// Multipliers of the active constraints (`Hx + g = Σ u_j n_j` with normals pointing inward).
    uact: Vec<f64>,
    /// Active side of each inequality row.
    side: Vec<u8>,
    /// Active inequalities of the last successful solve.
    prev_act: Vec<usize>,
    /// Equality rows whose independent part was small when first met, added after the others.
    deferred: Vec<usize>,
    /// `act`, `q1`, `r` hold the final active set of the last successful solve, for `fact_key`.
    set_valid: bool,
    /// Some equality row was skipped as redundant in the retained factorization.
    had_redundant: bool,
    gt: Vec<f64>,
    xi: Vec<f64>,
    cx: Vec<f64>,
    w: Vec<f64>,
    w2: Vec<f64>,
    cv: Vec<f64>,
    rv: Vec<f64>,
    xs: Vec<f64>,
    ax: Vec<f64>,
    cxs: Vec<f64>,
    /// Whether `dx = L⁻ᵀ ξ` and `cx = C dx` are exact for the current `ξ` (set by
    /// [`Self::recompute_cx`], cleared by every incremental update): the final residual check
    /// then reads them instead of repeating the same two products.
    cx_fresh: bool,
    duals: Duals,
    conflicts: Vec<ConstraintRef>,
}

impl std::fmt::Debug for DenseBackend {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("DenseBackend")
            .field("n", &self.n)
            .field("m_eq", &self.m_eq)
            .field("m_in", &self.m_in)
            .field("opts", &self.opts)
            .field("active", &self.act.len())
            .finish()
    }
}

/// Iteration bookkeeping of one solve.
struct Progress {
    iterations: usize,
    max_iter: usize,
}

impl Progress {
    fn step(&mut self) -> Result<(), QpError> {
        if self.iterations >= self.max_iter {
            return Err(QpError::IterationLimit {
                iterations: self.iterations,
            });
        }
        self.iterations += 1;
        Ok(())
    }
}

impl DenseBackend {
    /// A solver for problems with `n` variables, `m_eq` equalities and `m_in` inequality rows.
    pub fn new(n: usize, m_eq: usize, m_in: usize, opts: DenseOptions) -> Self {
        // Decide the kernel path here: its first call reads `WBC_KERNELS` (an `OsString`, a
        // heap allocation), which must not happen in the first solve.
        let _ = super::kernels::kernel_path();
        Self {
            n,
            m_eq,
            m_in,
            opts,
            t: Mat::zeros(n + m_eq, n),
            dx: vec![0.0; n],
            lrow: vec![0.0; 4 * n],
            inv_cnorm: vec![1.0; m_in],
            fact_key: None,
            q1: Mat::zeros(n, n),
            r: Mat::zeros(n, n),
            act: Vec::with_capacity(n),
            uact: Vec::with_capacity(n),
            side: vec![INACTIVE; m_in],
            prev_act: Vec::with_capacity(n),
            deferred: Vec::with_capacity(m_eq),
            set_valid: false,
            had_redundant: false,
            gt: vec![0.0; n],
            xi: vec![0.0; n],
            cx: vec![0.0; m_in],
            w: vec![0.0; n],
            w2: vec![0.0; n],
            cv: vec![0.0; n],
            rv: vec![0.0; n],
            xs: vec![0.0; n],
            ax: vec![0.0; m_eq],
            cxs: vec![0.0; m_in],
            cx_fresh: false,
            duals: Duals::new(m_eq, m_in, 0),
            conflicts: Vec::with_capacity(n + 2),
        }
    }

    /// A solver sized for `qp` (cones are rejected at solve time).
    pub fn for_problem(qp: &QpProblem, opts: DenseOptions) -> Self {
        Self::new(qp.n(), qp.m_eq(), qp.m_in(), opts)
    }

    /// Current settings.
    pub fn options(&self) -> &DenseOptions {
        &self.opts
    }

    /// Mutable settings (take effect at the next solve, which refactorizes).
    pub fn options_mut(&mut self) -> &mut DenseOptions {
        self.invalidate();
        &mut self.opts
    }

    /// Forces the next solve to refactorize `H` and rebuild the active set from scratch.
    pub fn invalidate(&mut self) {
        self.fact_key = None;
        self.set_valid = false;
    }

    /// The constraint a coded index stands for.
    fn decode(&self, k: usize) -> ConstraintRef {
        if k < self.m_eq {
            ConstraintRef::Eq(k)
        } else if k < self.m_eq + self.m_in {
            ConstraintRef::Lower(k - self.m_eq)
        } else {
            ConstraintRef::Upper(k - self.m_eq - self.m_in)
        }
    }

    /// Copies the transformed normal of constraint `k` into `self.w`; returns its right-hand
    /// side (the constraint reads `wᵀ ξ ≥ rhs`, or `=` for equalities).
    fn load_normal(&mut self, qp: &QpProblem, k: usize) -> f64 {
        match self.decode(k) {
            ConstraintRef::Eq(i) => {
                self.copy_row(self.n + i, 1.0);
                qp.b()[i]
            }
            ConstraintRef::Lower(i) => {
                self.transform_row(qp, i, 1.0);
                qp.l()[i]
            }
            ConstraintRef::Upper(i) => {
                self.transform_row(qp, i, -1.0);
                -qp.u()[i]
            }
            ConstraintRef::Cone(_) => unreachable!("the dense backend has no cone rows"),
        }
    }

    /// `w = sign · L⁻¹ C[i, :]ᵀ`: the transformed normal of inequality row `i`.
    fn transform_row(&mut self, qp: &QpProblem, i: usize, sign: f64) {
        let c = qp.c();
        for (j, w) in self.w.iter_mut().enumerate() {
            *w = sign * c[(i, j)];
        }
        trsv_lower(self.t.as_ref().subrows(0, self.n), &mut self.w);
    }

    /// `w = sign · T[r, :]`.
    fn copy_row(&mut self, r: usize, sign: f64) {
        let row = self.t.as_ref().row(r);
        for (j, w) in self.w.iter_mut().enumerate() {
            *w = sign * row[j];
        }
    }

    /// Right-hand side of constraint `k` (see [`Self::load_normal`]).
    fn rhs(&self, qp: &QpProblem, k: usize) -> f64 {
        match self.decode(k) {
            ConstraintRef::Eq(i) => qp.b()[i],
            ConstraintRef::Lower(i) => qp.l()[i],
            ConstraintRef::Upper(i) => -qp.u()[i],
            ConstraintRef::Cone(_) => unreachable!("the dense backend has no cone rows"),
        }
    }

    /// Projects `w` on the active span: `cv = Q₁ᵀ w`, `w2 = w − Q₁ cv` (classical Gram–Schmidt,
    /// re-run once when cancellation is large). Returns `(‖w2‖, ‖w‖)`.
    fn project(&mut self) -> (f64, f64) {
        let q = self.act.len();
        let nw = dot(&self.w, &self.w).sqrt();
        self.w2.copy_from_slice(&self.w);
        if q == 0 {
            return (nw, nw);
        }
        let q1 = self.q1.as_ref().subcols(0, q);
        gemv_t(&mut self.cv[..q], q1, &self.w, 1.0, false);
        gemv_n(&mut self.w2, q1, &self.cv[..q], -1.0);
        let mut nw2 = dot(&self.w2, &self.w2).sqrt();
        if nw2 < std::f64::consts::FRAC_1_SQRT_2 * nw {
            gemv_t(&mut self.rv[..q], q1, &self.w2, 1.0, false);
            gemv_n(&mut self.w2, q1, &self.rv[..q], -1.0);
            axpy(1.0, &self.rv[..q], &mut self.cv[..q]);
            nw2 = dot(&self.w2, &self.w2).sqrt();
        }
        (nw2, nw)
    }

    /// `rv = R⁻¹ cv` over the active block (back substitution).
    fn dual_direction(&mut self) {
        let q = self.act.len();
        self.rv[..q].copy_from_slice(&self.cv[..q]);
        for j in (0..q).rev() {
            let col = self.r.col_as_slice(j);
            let rj = self.rv[j] / col[j];
            self.rv[j] = rj;
            axpy(-rj, &col[..j], &mut self.rv[..j]);
        }
    }

    /// Appends constraint `k` (whose projection is in `cv`, `w2`, with `‖w2‖ = nw2`) to the
    /// active set with multiplier `u`.
    fn append(&mut self, k: usize, u: f64, nw2: f64) {
        let q = self.act.len();
        let inv = 1.0 / nw2;
        for (d, &s) in self.q1.col_as_slice_mut(q).iter_mut().zip(&self.w2) {
            *d = s * inv;
        }
        let rc = self.r.col_as_slice_mut(q);
        rc[..q].copy_from_slice(&self.cv[..q]);
        rc[q] = nw2;
        self.act.push(k);
        self.uact.push(u);
        match self.decode(k) {
            ConstraintRef::Lower(i) => self.side[i] = LOWER,
            ConstraintRef::Upper(i) => self.side[i] = UPPER,
            _ => {}
        }
    }

    /// Removes the active constraint at position `pos`, restoring the QR with Givens rotations.
    fn remove(&mut self, pos: usize) {
        let q = self.act.len();
        // Shift the columns of R after `pos` one to the left (rows 0..=j+1 are non-zero).
        for j in pos..q - 1 {
            let (left, right) = self.r.as_mut().split_at_col_mut(j + 1);
            let src = right.col(0);
            let mut dst = left.col_mut(j);
            for i in 0..=j + 1 {
                dst[i] = src[i];
            }
        }
        // R is now upper Hessenberg from column `pos`: rotate rows (j, j+1) back to triangle.
        for j in pos..q - 1 {
            let a = self.r[(j, j)];
            let b = self.r[(j + 1, j)];
            let h = a.hypot(b);
            if h == 0.0 {
                continue;
            }
            let (c, s) = (a / h, b / h);
            self.r[(j, j)] = h;
            self.r[(j + 1, j)] = 0.0;
            for col in j + 1..q - 1 {
                let rc = self.r.col_as_slice_mut(col);
                let (x, y) = (rc[j], rc[j + 1]);
                rc[j] = c * x + s * y;
                rc[j + 1] = -s * x + c * y;
            }
            let (left, right) = self.q1.as_mut().split_at_col_mut(j + 1);
            let qa = left
                .col_mut(j)
                .try_as_col_major_mut()
                .unwrap()
                .as_slice_mut();
            let qb = right
                .col_mut(0)
                .try_as_col_major_mut()
                .unwrap()
                .as_slice_mut();
            rot(c, s, qa, qb);
        }
        match self.decode(self.act[pos]) {
            ConstraintRef::Lower(i) | ConstraintRef::Upper(i) => self.side[i] = INACTIVE,
            _ => {}
        }
        self.act.remove(pos);
        self.uact.remove(pos);
    }

    /// `cx += t · C L⁻ᵀ w2` (the change of `C x` for a step `t · w2` in `ξ`).
    fn update_cx(&mut self, qp: &QpProblem, t: f64) {
        self.cx_fresh = false;
        self.dx.copy_from_slice(&self.w2);
        trsv_lower_t(self.t.as_ref().subrows(0, self.n), &mut self.dx);
        gemv_n(&mut self.cx, qp.c(), &self.dx, t);
    }

    /// `cx = C L⁻ᵀ ξ = C x`.
    fn recompute_cx(&mut self, qp: &QpProblem) {
        self.dx.copy_from_slice(&self.xi);
        trsv_lower_t(self.t.as_ref().subrows(0, self.n), &mut self.dx);
        self.cx.fill(0.0);
        gemv_n(&mut self.cx, qp.c(), &self.dx, 1.0);
        self.cx_fresh = true;
    }

    /// Cholesky of `H + ρI` bordered by the equality rows (the inequality row scales are
    /// [`Self::row_scales`], computed with the finiteness check before).
    ///
    /// Left-looking Cholesky over the first `n` columns of the tall matrix `T = [H; A]`:
    /// column `j` gets `T[j.., j] −= T[j.., ..j] · L[j, ..j]ᵀ` (one SIMD matrix-vector product)
    /// and is scaled by its pivot. The top block becomes `L`, and the bottom block
    /// `A L⁻ᵀ = G_eqᵀ`, the transformed equality normals, at no extra pass. faer's matvec
    /// kernels use no scratch, so this allocates nothing on any thread.
    fn factor(&mut self, qp: &QpProblem) -> Result<(), QpError> {
        self.fact_key = None;
        self.set_valid = false;
        let (n, me) = (self.n, self.m_eq);
        copy(qp.h(), self.t.as_mut().subrows_mut(0, n));
        copy(qp.a(), self.t.as_mut().subrows_mut(n, me));
        bordered_cholesky(self.t.as_mut(), n, self.opts.regularization, &mut self.lrow)
            .map_err(|pivot| QpError::Numerical(Numerical::NotPositiveDefinite { pivot }))?;
        self.fact_key = Some((qp.id(), qp.matrix_version()));
        Ok(())
    }

    /// The inequality row scales `1 / ‖C[i, :]‖` (1 for zero rows); `false` if some squared
    /// norm is not finite, which every non-finite entry of `C` makes its row's (and overflow).
    fn row_scales(&mut self, qp: &QpProblem) -> bool {
        self.inv_cnorm.fill(0.0);
        add_row_squares(qp.c(), &mut self.inv_cnorm);
        let finite = self.inv_cnorm.iter().all(|s| s.is_finite());
        for s in &mut self.inv_cnorm {
            *s = if *s > 0.0 { 1.0 / s.sqrt() } else { 1.0 };
        }
        finite
    }

    /// Adds constraint `k` as an equality (full step, any multiplier sign). Returns `false` if
    /// it is linearly dependent on the active set (and then adds nothing).
    fn force_add(&mut self, qp: &QpProblem, k: usize) -> Result<bool, QpError> {
        self.force_add_unless(qp, k, 0.0).map(|a| a == Added::Yes)
    }

    /// [`Self::force_add`], except that a row whose independent part is below `defer` of its
    /// norm (but not dependent) is left out and reported as [`Added::Deferred`].
    fn force_add_unless(&mut self, qp: &QpProblem, k: usize, defer: f64) -> Result<Added, QpError> {
        let rhs = self.load_normal(qp, k);
        let (nw2, nw) = self.project();
        if nw2 <= self.opts.dependency_tol * nw || nw2 == 0.0 {
            return Ok(Added::Dependent);
        }
        if nw2 < defer * nw {
            return Ok(Added::Deferred);
        }
        self.dual_direction();
        let s = dot(&self.w, &self.xi) - rhs;
        let t = -s / (nw2 * nw2);
        axpy(t, &self.w2, &mut self.xi);
        let q = self.act.len();
        for j in 0..q {
            self.uact[j] -= t * self.rv[j];
        }
        self.append(k, t, nw2);
        Ok(Added::Yes)
    }

    /// Records the conflict set of constraint `k` (dependent on the active set with the
    /// combination in `rv`) and returns the infeasibility error.
    fn infeasible(&mut self, k: usize) -> QpError {
        self.conflicts.clear();
        let c = self.decode(k);
        self.conflicts.push(c);
        let scale = self.rv[..self.act.len()]
            .iter()
            .fold(0.0f64, |m, v| m.max(v.abs()));
        for j in 0..self.act.len() {
            if self.rv[j].abs() > 1e-12 * scale {
                let cj = self.decode(self.act[j]);
                self.conflicts.push(cj);
            }
        }
        QpError::Infeasible {
            constraint: Some(c),
        }
    }

    /// Recomputes `ξ` and the multipliers on the retained active set (matrices unchanged).
    fn restart_on_active_set(&mut self, qp: &QpProblem) {
        let q = self.act.len();
        // y = R⁻ᵀ b_A (forward substitution), h = Q₁ᵀ g̃, R u = y + h.
        for j in 0..q {
            let col = self.r.col_as_slice(j);
            let mut s = self.rhs(qp, self.act[j]);
            s -= dot(&col[..j], &self.cv[..j]);
            self.cv[j] = s / col[j];
        }
        for j in 0..q {
            self.cv[j] += dot(self.q1.col_as_slice(j), &self.gt);
        }
        for (x, &g) in self.xi.iter_mut().zip(&self.gt) {
            *x = -g;
        }
        for j in 0..q {
            axpy(self.cv[j], self.q1.col_as_slice(j), &mut self.xi);
        }
        self.dual_direction();
        self.uact[..q].copy_from_slice(&self.rv[..q]);
    }

    fn solve_inner(&mut self, qp: &QpProblem) -> Result<SolveInfo, QpError> {
        let mut prog = Progress {
            iterations: 0,
            max_iter: self.opts.max_iter,
        };
        let reuse = self.fact_key == Some((qp.id(), qp.matrix_version()));
        if !reuse {
            self.factor(qp)?;
        }
        self.gt.copy_from_slice(qp.g());
        trsv_lower(self.t.as_ref().subrows(0, self.n), &mut self.gt);

        let warm = self.opts.warm_start;
        let mut factorization_reused = false;
        let mut warm_started = false;
        if warm && reuse && self.set_valid && !self.had_redundant {
            // Drop active rows whose bound has become infinite, then re-solve on the set.
            let mut j = self.m_eq;
            while j < self.act.len() {
                if self.rhs(qp, self.act[j]).is_finite() {
                    j += 1;
                } else {
                    self.remove(j);
                }
            }
            self.restart_on_active_set(qp);
            factorization_reused = true;
            warm_started = true;
        } else {
            self.set_valid = false;
            self.act.clear();
            self.uact.clear();
            self.side.fill(INACTIVE);
            self.had_redundant = false;
            for (x, &g) in self.xi.iter_mut().zip(&self.gt) {
                *x = -g;
            }
            // Equalities, in order; dependent rows must agree with the others. Stacked rows of
            // higher levels are often dependent, and greedy elimination in row order can meet a
            // row that is independent only by a sliver (1e-8 of its norm) of the rows before
            // it, while later rows span the same space well: such a row waits until the others
            // are in, and is then usually dependent (checked) or well separated.
            self.deferred.clear();
            for pass in 0..2 {
                let count = if pass == 0 {
                    self.m_eq
                } else {
                    self.deferred.len()
                };
                for p in 0..count {
                    let i = if pass == 0 { p } else { self.deferred[p] };
                    prog.step()?;
                    let defer = if pass == 0 { EQ_DEFER } else { 0.0 };
                    match self.force_add_unless(qp, i, defer)? {
                        Added::Yes => {}
                        Added::Deferred => self.deferred.push(i),
                        Added::Dependent => {
                            let res = dot(&self.w, &self.xi) - qp.b()[i];
                            let scale = 1.0 + qp.b()[i].abs();
                            if res.abs() > 1e3 * self.opts.feasibility_tol * scale {
                                self.dual_direction();
                                return Err(self.infeasible(i));
                            }
                            self.had_redundant = true;
                        }
                    }
                }
            }
            if warm && !self.prev_act.is_empty() {
                warm_started = true;
                for p in 0..self.prev_act.len() {
                    let k = self.prev_act[p];
                    let row = match self.decode(k) {
                        ConstraintRef::Lower(i) | ConstraintRef::Upper(i) => i,
                        _ => continue,
                    };
                    if self.side[row] != INACTIVE
                        || !self.rhs(qp, k).is_finite()
                        || self.act.len() >= self.n
                    {
                        continue;
                    }
                    prog.step()?;
                    self.force_add(qp, k)?;
                }
            }
        }
        self.recompute_cx(qp);

        // Drop active inequalities with negative multipliers (after a warm start).
        loop {
            let mut pos = usize::MAX;
            let mut most = 0.0;
            for j in 0..self.act.len() {
                if self.act[j] >= self.m_eq && self.uact[j] < most {
                    most = self.uact[j];
                    pos = j;
                }
            }
            if pos == usize::MAX {
                break;
            }
            prog.step()?;
            let k = self.act[pos];
            let uk = self.uact[pos];
            self.remove(pos);
            self.load_normal(qp, k);
            self.project();
            self.dual_direction();
            axpy(-uk, &self.w2, &mut self.xi);
            for j in 0..self.act.len() {
                self.uact[j] += uk * self.rv[j];
            }
            self.update_cx(qp, -uk);
        }

        // Goldfarb–Idnani iterations.
        let (l, u) = (qp.l(), qp.u());
        loop {
            let mut best = 0.0;
            let mut pick = usize::MAX;
            for i in 0..self.m_in {
                if self.side[i] != INACTIVE {
                    continue;
                }
                let s = self.inv_cnorm[i];
                let lo = (l[i] - self.cx[i]) * s;
                if lo > best {
                    best = lo;
                    pick = self.m_eq + i;
                }
                let up = (self.cx[i] - u[i]) * s;
                if up > best {
                    best = up;
                    pick = self.m_eq + self.m_in + i;
                }
            }
            if pick == usize::MAX || best <= self.opts.feasibility_tol {
                break;
            }
            let k = pick;
            let rhs = self.load_normal(qp, k);
            let mut s_p = dot(&self.w, &self.xi) - rhs;
            let mut u_p = 0.0;
            loop {
                prog.step()?;
                let (nw2, nw) = self.project();
                self.dual_direction();
                let q = self.act.len();
                // Partial (dual) step: largest move keeping active multipliers non-negative.
                let mut t1 = f64::INFINITY;
                let mut drop = usize::MAX;
                for j in 0..q {
                    if self.act[j] >= self.m_eq && self.rv[j] > 0.0 {
                        let ratio = self.uact[j] / self.rv[j];
                        if ratio < t1 {
                            t1 = ratio;
                            drop = j;
                        }
                    }
                }
                let dependent = nw2 <= self.opts.dependency_tol * nw || nw2 == 0.0;
                let t2 = if dependent {
                    f64::INFINITY
                } else {
                    (-s_p / (nw2 * nw2)).max(0.0)
                };
                // A row violated only at rounding level yet implied by the active set (the
                // optimum of a higher priority level sitting on a bound, inherited as
                // equalities) is satisfied as far as the active set can tell: skip it, before
                // any dual step (dropping active rows for a rounding-level violation along a
                // dependent normal only trades noise for huge multipliers). The final residual
                // check still bounds its violation.
                if dependent && u_p == 0.0 && best <= 1e3 * self.opts.feasibility_tol {
                    let row = match self.decode(k) {
                        ConstraintRef::Lower(i) | ConstraintRef::Upper(i) => i,
                        _ => return Err(self.infeasible(k)),
                    };
                    self.side[row] = SKIPPED;
                    break;
                }
                if t1 == f64::INFINITY && t2 == f64::INFINITY {
                    if u_p == 0.0 && best <= 1e3 * self.opts.feasibility_tol {
                        let row = match self.decode(k) {
                            ConstraintRef::Lower(i) | ConstraintRef::Upper(i) => i,
                            _ => return Err(self.infeasible(k)),
                        };
                        self.side[row] = SKIPPED;
                        break;
                    }
                    return Err(self.infeasible(k));
                }
                let t = t1.min(t2);
                for j in 0..q {
                    self.uact[j] -= t * self.rv[j];
                }
                u_p += t;
                if !dependent {
                    axpy(t, &self.w2, &mut self.xi);
                    s_p += t * nw2 * nw2;
                    self.update_cx(qp, t);
                }
                if t2 <= t1 {
                    if q >= self.n {
                        return Err(self.infeasible(k));
                    }
                    self.append(k, u_p, nw2);
                    break;
                }
                self.uact[drop] = 0.0;
                self.remove(drop);
            }
        }

        // Back to x = L⁻ᵀ ξ; multipliers in the public sign convention. With no step since
        // `recompute_cx`, x and C x are `dx` and `cx` already (the same products, bit for bit).
        let fresh = self.cx_fresh;
        if fresh {
            self.xs.copy_from_slice(&self.dx);
        } else {
            self.xs.copy_from_slice(&self.xi);
            trsv_lower_t(self.t.as_ref().subrows(0, self.n), &mut self.xs);
        }
        if self.xs.iter().any(|v| !v.is_finite()) {
            return Err(QpError::Numerical(Numerical::NonFiniteIterate));
        }
        if !fresh {
            self.cxs.fill(0.0);
            gemv_n(&mut self.cxs, qp.c(), &self.xs, 1.0);
        }
        let cx = if fresh { &self.cx } else { &self.cxs };
        let residual = qp.residual_given_cx(&self.xs, &mut self.ax, cx, &mut []);
        if residual > self.opts.residual_tol {
            // Located only now (the same value).
            let (residual, worst) =
                qp.worst_violation_given_cx(&self.xs, &mut self.ax, cx, &mut []);
            return Err(QpError::Numerical(Numerical::ResidualTooLarge {
                residual,
                worst: worst.unwrap_or(ConstraintRef::Eq(0)),
            }));
        }
        self.duals.y_eq.fill(0.0);
        self.duals.y_in.fill(0.0);
        let mut active = 0;
        for j in 0..self.act.len() {
            let uj = self.uact[j];
            match self.decode(self.act[j]) {
                ConstraintRef::Eq(i) => self.duals.y_eq[i] = -uj,
                ConstraintRef::Lower(i) => {
                    self.duals.y_in[i] = -uj;
                    active += 1;
                }
                ConstraintRef::Upper(i) => {
                    self.duals.y_in[i] = uj;
                    active += 1;
                }
                ConstraintRef::Cone(_) => {}
            }
        }
        self.prev_act.clear();
        for j in 0..self.act.len() {
            if self.act[j] >= self.m_eq {
                self.prev_act.push(self.act[j]);
            }
        }
        self.set_valid = true;
        let redundant = self.m_eq - self.act.iter().filter(|&&k| k < self.m_eq).count();
        Ok(SolveInfo {
            iterations: prog.iterations,
            active_set_size: active,
            // ½xᵀHx = ½‖ξ‖² − ½ρ‖x‖² since ξ = Lᵀx with LLᵀ = H + ρI.
            objective: 0.5 * dot(&self.xi, &self.xi)
                - 0.5 * self.opts.regularization * dot(&self.xs, &self.xs)
                + dot(qp.g(), &self.xs),
            primal_residual: residual,
            warm_started,
            factorization_reused,
            redundant_equalities: redundant,
        })
    }
}

impl QpBackend for DenseBackend {
    fn solve(&mut self, qp: &QpProblem, x: &mut [f64]) -> Result<SolveInfo, QpError> {
        check_dims(qp, x, self.n, self.m_eq, self.m_in)?;
        self.conflicts.clear();
        for s in &mut self.side {
            if *s == SKIPPED {
                *s = INACTIVE;
            }
        }
        if qp.has_cones() {
            return Err(QpError::Unsupported(
                "second-order cones: use the clarabel backend, or linearise them (the controller's exact cones)",
            ));
        }
        if self.fact_key == Some((qp.id(), qp.matrix_version())) {
            qp.check_finite()?;
        } else {
            // New matrices: the row scales the solve needs read all of C, and check it.
            qp.check_finite_but_c()?;
            if !self.row_scales(qp) {
                qp.check_finite()?;
            }
        }
        for i in 0..self.m_in {
            if qp.l()[i] > qp.u()[i] {
                self.conflicts.push(ConstraintRef::Lower(i));
                self.conflicts.push(ConstraintRef::Upper(i));
                return Err(QpError::Infeasible {
                    constraint: Some(ConstraintRef::Lower(i)),
                });
            }
        }
        match self.solve_inner(qp) {
            Ok(info) => {
                x.copy_from_slice(&self.xs);
                Ok(info)
            }
            Err(e) => {
                self.set_valid = false;
                Err(e)
            }
        }
    }

    fn duals(&self) -> &Duals {
        &self.duals
    }

    fn conflicts(&self) -> &[ConstraintRef] {
        &self.conflicts
    }

    fn reset(&mut self) {
        self.prev_act.clear();
        self.set_valid = false;
    }
}
