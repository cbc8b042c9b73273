//! Null-space condensation of the hard equalities (docs/method.md §5, dynamics and contact rows).
//!
//! The floating-base rows of the dynamics and the contact rows `E x = e` hold in every level, so
//! they are eliminated once per tick instead of being handed to the solver: every solution is
//! `x = x_p + Z z` with `E Z = 0`. A level's QP then has `n − m` variables, no hard equality and
//! the same inequality rows, `C Z z ∈ [l − C x_p, u − C x_p]`; its Hessian is `Zᵀ H Z`, formed
//! from the weighted task rows `(J Z)` rather than from `H` itself. Two bases:
//!
//! * **structured** (eq. (5.5), used whenever it applies): `m` pivot columns `S` are chosen from
//!   the structure ([`super::elimination::Pivots`]: one sole's wrench, else the base
//!   accelerations, for the floating-base rows, each foot's leg joints for its rows) and the
//!   others `F` stay free, `x_F = z`, `x_S = E_S⁻¹ (e − E_F z)`, so `Z = Π [Z_S; I]` with
//!   `Z_S = −E_S⁻¹ E_F` and `x_p = Π [E_S⁻¹ e; 0]`. `Z_S` costs `|R|` solves with `E_S` (`R` the
//!   rows non-zero over `F`: the floating-base rows with `v̇_b` pivots, all with a sole's
//!   wrench), factored by its blocks (eq. (5.6), [`super::elimination::BlockLu`]: a `6 × 6` LU
//!   per foot and one of the base's Schur complement) or, when a block is ill-conditioned,
//!   whole. Rows over free columns (the cones over the other contacts' forces, the joint limits,
//!   a posture row) are copies; `Z` is not orthonormal, so `Zᵀ D Z = D_F + Z_Sᵀ D_S Z_S` and
//!   `Zᵀ D x_p = Z_Sᵀ D_S x_p,S` are formed exactly (the same strictly convex QP, another
//!   parametrisation: the same optimum);
//! * **QR** (the fallback when the structure does not allow pivots or `E_S` is ill-conditioned):
//!   with the Householder QR `Eᵀ = Q [R; 0]`, `x_p = Q [R⁻ᵀ e; 0]` (minimum norm) and
//!   `Z = Q [0; I]` (orthonormal).
//!
//! The inequality rows over `z` are written by the same block code as the full ones
//! ([`crate::controller::block`], through [`Param`] with `M = Z`); a task row's condensed row is
//! its row times `Z`, whatever its kind. All storage is sized in [`NullSpace::with_blocks`] and
//! [`CondensedQp::new`]; a tick allocates nothing.

use super::super::block::contact::eliminated;
use super::super::block::{self, epigraph, Basis, IneqRows, Param};
use super::super::load::{level_row_count, level_rows, Loads, RowView};
use super::super::{Command, Plan, StepError, TickInfo, MIN_REGULARIZATION};
use super::cones::{self, ConeCuts};
use super::elimination::{PivotLu, Pivots, Z_MAX};
use super::levels::{self, Level};
use super::{Formulation, Tick};
use crate::program::Program;
use crate::qp::kernels::{
    axpy, copy, dot, gemm_lower, gemm_over, gemv_n, householder_qr, sparse_rows_times, transpose,
    wy_triangle, SparseRows,
};
use crate::qp::{col_slice_mut, ConstraintRef, Numerical, QpError, QpProblem};
use faer::{Mat, MatRef};

/// The null-space basis of `m` hard equality rows over `n` variables, refreshed every tick:
/// structured ([`Self::factor_structured`]) or orthonormal ([`Self::factor`]).
///
/// The QR is our own unblocked Householder loop on the column-major dot and axpy kernels: at
/// these sizes (`n ≈ 50`, `m ≈ 18`) faer's blocked QR and Householder application spend several
/// times more in dispatch than in arithmetic. `Z` is formed in one product through the compact
/// WY form `Q = I − V T Vᵀ`: `Z = [0; I] − V (V₂ Tᵀ)ᵀ`, `V₂` the rows of `V` below `m` (the
/// gemm kernel takes its right operand with any strides, so no transposed copy is made).
pub(crate) struct NullSpace {
    n: usize,
    m: usize,
    /// `Eᵀ` (`n × m`), overwritten by `R` (upper triangle) and the Householder vectors below.
    qr: Mat<f64>,
    /// Householder scalars `τ_i` (`H_i = I − τ_i v_i v_iᵀ`).
    tau: Vec<f64>,
    /// The Householder vectors `V` (`n × m`, unit diagonal, zero above).
    v: Mat<f64>,
    /// The triangular factor `T` of `Q = H_0 ⋯ H_{m−1} = I − V T Vᵀ`.
    t: Mat<f64>,
    /// `V₂ Tᵀ` (`(n − m) × m`).
    tvt: Mat<f64>,
    /// `Z` (`n × (n − m)`), orthonormal, `E Z = 0`.
    z: Mat<f64>,
    /// `Zᵀ` (`(n − m) × n`): its columns are the rows of `Z`, contiguous for row combinations.
    zt: Mat<f64>,
    /// Particular solution `x_p` (minimum norm) of `E x = e`.
    xp: Vec<f64>,
    /// Scratch of length `m`.
    y: Vec<f64>,
    y2: Vec<f64>,
    /// Whether this tick's basis is the structured one (else the QR one).
    structured: bool,
    /// Per column of `x`: its index in `z` when it is free (structured basis), else `NONE`.
    free: Vec<usize>,
    /// Per column of `x`: its index among the pivots `S` (structured basis), else `NONE`.
    pivot: Vec<usize>,
    /// The pivot columns `S`, one per row, and the free ones `F` in order.
    cols: Vec<usize>,
    free_cols: Vec<usize>,
    /// `E_S`, factored.
    lu: PivotLu,
    /// The rows `R` of `E` with a non-zero over the free columns.
    rows: Vec<usize>,
    /// `E_Fᵀ` on the rows `R` (`nz × m`, the first `|R|` columns used).
    eft: Mat<f64>,
    /// `E_S⁻¹ e_r` for `r ∈ R` (`m × m`, the first `|R|` columns used).
    p: Mat<f64>,
    /// The pivot rows of `Z` as columns, `Z_Sᵀ = −E_Fᵀ E_S⁻ᵀ` (`nz × m`, eq. (5.5)).
    zs: Mat<f64>,
    /// Per pivot, the length of its row of `Z_S` up to the last non-zero: a foot's leg joints
    /// move with the base accelerations only, the first free columns (eq. (5.6): `x_i` solves
    /// the foot's own rows, which touch the base and the leg).
    zs_len: Vec<usize>,
    /// Whether `zt`'s free columns hold the unit vectors of the pivots `zt_pivots` (not before
    /// the first structured basis, nor after a QR one).
    zt_units: bool,
    zt_pivots: Vec<usize>,
}

/// "Not a free column" / "not a pivot column".
const NONE: usize = usize::MAX;

impl NullSpace {
    /// Storage for `m ≤ n` equality rows over `n` variables.
    #[cfg(test)]
    pub fn new(n: usize, m: usize) -> NullSpace {
        Self::with_blocks(n, m, None)
    }

    /// Storage for `m ≤ n` equality rows over `n` variables whose structured basis has `nb`
    /// floating-base rows and then one block of rows per contact, of the sizes `blocks`
    /// ([`super::elimination::BlockLu`]).
    pub fn with_blocks(n: usize, m: usize, blocks: Option<(usize, &[usize])>) -> NullSpace {
        let nz = n - m;
        NullSpace {
            n,
            m,
            qr: Mat::zeros(n, m),
            tau: vec![0.0; m],
            v: Mat::zeros(n, m),
            t: Mat::zeros(m, m),
            tvt: Mat::zeros(nz, m),
            z: Mat::zeros(n, nz),
            zt: Mat::zeros(nz, n),
            xp: vec![0.0; n],
            y: vec![0.0; m],
            y2: vec![0.0; m],
            structured: false,
            free: vec![NONE; n],
            pivot: vec![NONE; n],
            cols: vec![0; m],
            free_cols: Vec::with_capacity(n),
            lu: PivotLu::new(m, blocks),
            rows: Vec::with_capacity(m),
            eft: Mat::zeros(nz, m),
            p: Mat::zeros(m, m),
            zs: Mat::zeros(nz, m),
            zs_len: vec![nz; m],
            zt_units: false,
            zt_pivots: Vec::with_capacity(m),
        }
    }

    /// Dimension `n − m` of the null space.
    pub fn nz(&self) -> usize {
        self.n - self.m
    }

    /// Factors `E` (`m × n`) and forms `x_p` and `Z` for `E x = e`. Fails with the first row of
    /// `E` that is (numerically) a combination of the rows before it.
    pub fn factor(&mut self, e_mat: MatRef<'_, f64>, e: &[f64]) -> Result<(), usize> {
        let (n, m) = (self.n, self.m);
        self.structured = false;
        self.free.fill(NONE);
        self.pivot.fill(NONE);
        transpose(e_mat, self.qr.as_mut());
        let mut scale = 0.0_f64;
        for i in 0..m {
            scale = scale.max(dot(col(&self.qr, i), col(&self.qr, i)));
        }
        let tol = 1e-12 * scale.sqrt().max(1.0);
        householder_qr(self.qr.as_mut(), &mut self.tau, tol)?;
        // V explicit (unit diagonal, zeros above) and the WY triangle T.
        for i in 0..m {
            let src = col(&self.qr, i);
            let dst = col_slice_mut(self.v.as_mut(), i);
            dst[..i].fill(0.0);
            dst[i] = 1.0;
            dst[i + 1..].copy_from_slice(&src[i + 1..]);
        }
        wy_triangle(self.v.as_ref(), &self.tau, self.t.as_mut(), &mut self.y);
        // x_p = Q [y; 0] with Rᵀ y = e (forward substitution on the transposed triangle).
        for i in 0..m {
            let r = col(&self.qr, i);
            let s = e[i] - dot(&r[..i], &self.y[..i]);
            self.y[i] = s / r[i];
        }
        // Q [y; 0] = [y; 0] − V T (V₁ᵀ y), V₁ the top m × m block of V.
        for k in 0..m {
            self.y2[k] = dot(&col(&self.v, k)[k..m], &self.y[k..m]);
        }
        for r in 0..m {
            let mut s = 0.0;
            for k in r..m {
                s += self.t[(r, k)] * self.y2[k];
            }
            self.y2[r] = s;
        }
        self.xp[..m].copy_from_slice(&self.y);
        self.xp[m..].fill(0.0);
        for k in 0..m {
            axpy(-self.y2[k], col(&self.v, k), &mut self.xp);
        }
        // Z = [0; I] − V (V₂ Tᵀ)ᵀ.
        let v2 = self.v.as_ref().subrows(m, n - m);
        gemm_over(self.tvt.as_mut(), v2, self.t.as_ref().transpose(), 1.0);
        gemm_over(
            self.z.as_mut(),
            self.v.as_ref(),
            self.tvt.as_ref().transpose(),
            -1.0,
        );
        for j in 0..n - m {
            self.z[(m + j, j)] += 1.0;
        }
        transpose(self.z.as_ref(), self.zt.as_mut());
        self.zt_units = false;
        Ok(())
    }

    /// The structured basis (module docs, eq. (5.5)) for `E x = e` with the pivot columns
    /// `cols` (one per row): `x_S = E_S⁻¹ (e − E_F z)`, `x_F = z`. `false`, leaving the basis
    /// unusable, when `E_S` is singular, its condition estimate exceeds
    /// [`super::elimination::COND_MAX`] or a row of `Z_S` exceeds in norm [`Z_MAX`]: the caller then
    /// tries other pivots or factors with [`Self::factor`].
    pub fn factor_structured(&mut self, e_mat: MatRef<'_, f64>, e: &[f64], cols: &[usize]) -> bool {
        let (n, m) = (self.n, self.m);
        let nz = n - m;
        self.structured = false;
        self.free.fill(0);
        self.pivot.fill(NONE);
        for (r, &c) in cols.iter().enumerate() {
            self.free[c] = NONE;
            self.pivot[c] = r;
        }
        let mut k = 0;
        for f in self.free.iter_mut().filter(|f| **f != NONE) {
            *f = k;
            k += 1;
        }
        self.cols.copy_from_slice(cols);
        if m > 0 && !self.lu.factor(m, |r| col_ref(e_mat, cols[r])) {
            self.free.fill(NONE);
            self.pivot.fill(NONE);
            return false;
        }
        // E_F is zero outside a few rows (the floating-base ones for feet): Z_Sᵀ = −E_Fᵀ P_Rᵀ
        // with P_R = E_S⁻¹ restricted to those rows' unit vectors.
        // The scan stops once every row is found (with an anchor, the first free column, a
        // base acceleration, reaches them all).
        self.y.fill(0.0);
        let mut found = 0;
        for c in 0..n {
            if found == m {
                break;
            }
            if self.free[c] != NONE {
                for (y, &v) in self.y.iter_mut().zip(col_ref(e_mat, c)) {
                    if v != 0.0 && *y == 0.0 {
                        *y = 1.0;
                        found += 1;
                    }
                }
            }
        }
        self.rows.clear();
        self.rows.extend((0..m).filter(|&i| self.y[i] != 0.0));
        self.free_cols.clear();
        self.free_cols
            .extend((0..n).filter(|&c| self.free[c] != NONE));
        let nr = self.rows.len();
        if nr == m {
            // Every row: E_Fᵀ, transposed run by run of consecutive free columns.
            for_free_runs(&self.free_cols, |f0, c0, len| {
                let dst = self.eft.as_mut().subrows_mut(f0, len);
                transpose(e_mat.subcols(c0, len), dst);
            });
        } else {
            for (f, &c) in self.free_cols.iter().enumerate() {
                let src = col_ref(e_mat, c);
                for (rho, &i) in self.rows.iter().enumerate() {
                    self.eft[(f, rho)] = src[i];
                }
            }
        }
        for rho in 0..nr {
            let i = self.rows[rho];
            self.lu.solve_unit(i, col_slice_mut(self.p.as_mut(), rho));
        }
        self.zs_len.fill(nz);
        match self.lu.decoupled().filter(|_| nr == m && nr > 0) {
            Some((nb, zero)) => {
                // Z_Sᵀ = −E_Fᵀ E_S⁻ᵀ by the blocks of E_S: a contact block with W_i = 0 only
                // reads its own rows of E_F, which end early (a foot's rows touch v̇_b among the
                // free columns): a 6 × 6 product on their leading rows. The others in full.
                let (eft, p) = (self.eft.as_ref(), self.p.as_ref());
                gemm_over(
                    self.zs.as_mut().subcols_mut(0, nb),
                    eft,
                    p.submatrix(0, 0, nb, nr).transpose(),
                    -1.0,
                );
                for (i, &z) in zero.iter().enumerate() {
                    let r0 = nb + 6 * i;
                    let lead = if z {
                        (r0..r0 + 6).map(|c| nonzero_len(col(&self.eft, c))).max()
                    } else {
                        None
                    };
                    let lead = lead.unwrap_or(nz);
                    let b = p.submatrix(r0, 0, 6, nr).transpose();
                    let (a, b) = if lead < nz {
                        (eft.submatrix(0, r0, lead, 6), b.subrows(r0, 6))
                    } else {
                        (eft.subrows(0, lead), b)
                    };
                    let mut dst = self.zs.as_mut().subcols_mut(r0, 6);
                    gemm_over(dst.as_mut().subrows_mut(0, lead), a, b, -1.0);
                    dst.subrows_mut(lead, nz - lead).fill(0.0);
                    self.zs_len[r0..r0 + 6].fill(lead);
                }
            }
            None if nr > 0 => gemm_over(
                self.zs.as_mut(),
                self.eft.as_ref().subcols(0, nr),
                self.p.as_ref().subcols(0, nr).transpose(),
                -1.0,
            ),
            None => self.zs.fill(0.0),
        }
        // Each row of Z_S within Z_MAX in norm (one vectorised dot a row; NaN and ∞ fail too).
        let too_large = |r: usize| {
            let s = dot(col(&self.zs, r), col(&self.zs, r));
            !s.is_finite() || s > Z_MAX * Z_MAX
        };
        if (0..m).any(too_large) {
            // E_S is nearly singular.
            self.free.fill(NONE);
            self.pivot.fill(NONE);
            return false;
        }
        for (r, len) in self.zs_len.iter_mut().enumerate() {
            *len = nonzero_len(&col(&self.zs, r)[..*len]);
        }
        // x_p: x_S = E_S⁻¹ e, x_F = 0.
        self.y.copy_from_slice(e);
        if m > 0 {
            self.lu.solve(&mut self.y);
        }
        self.xp.fill(0.0);
        for (r, &c) in cols.iter().enumerate() {
            self.xp[c] = self.y[r];
        }
        // Zᵀ: unit columns for the free variables (in place from the last tick when it had the
        // same pivots), Z_S's rows for the pivots.
        let units = !self.zt_units || self.zt_pivots != cols;
        for c in 0..n {
            let dst = col_slice_mut(self.zt.as_mut(), c);
            match (self.free[c], self.pivot[c]) {
                (NONE, r) => dst.copy_from_slice(col(&self.zs, r)),
                (f, _) if units => {
                    dst.fill(0.0);
                    dst[f] = 1.0;
                }
                _ => {}
            }
        }
        if units {
            self.zt_pivots.clear();
            self.zt_pivots.extend_from_slice(cols);
            self.zt_units = true;
        }
        debug_assert_eq!(k, nz);
        self.structured = true;
        true
    }

    /// Whether the basis is the structured one (else the orthonormal QR one).
    #[inline]
    pub fn structured(&self) -> bool {
        self.structured
    }

    /// The index in `z` of column `c` of `x` when it is free (structured basis): row `c` of `Z`
    /// is then the unit vector of that index.
    #[inline]
    pub fn free_index(&self, c: usize) -> Option<usize> {
        let f = self.free[c];
        (f != NONE).then_some(f)
    }

    /// The index among the pivots of column `c` (structured basis): row `c` of `Z` is then
    /// column `r` of [`Self::zs`].
    #[inline]
    pub fn pivot_index(&self, c: usize) -> Option<usize> {
        let r = self.pivot[c];
        (r != NONE).then_some(r)
    }

    /// The pivot columns `S` (structured basis).
    pub fn pivots(&self) -> &[usize] {
        &self.cols
    }

    /// The free columns `F`, in the order of `z` (structured basis).
    pub fn free_cols(&self) -> &[usize] {
        &self.free_cols
    }

    /// `E_Fᵀ` on the rows `R` with a non-zero over the free columns (`nz × |R|`) and
    /// `P = E_S⁻¹ I_R` (`m × |R|`): `Z_Sᵀ = −E_Fᵀ Pᵀ` (structured basis, eq. (5.7)).
    pub fn rank_factors(&self) -> (MatRef<'_, f64>, MatRef<'_, f64>) {
        let nr = self.rows.len();
        (
            self.eft.as_ref().subcols(0, nr),
            self.p.as_ref().subcols(0, nr),
        )
    }

    /// `Z_Sᵀ` (`(n − m) × m`): column `r` is row `S_r` of `Z` (structured basis).
    pub fn zs(&self) -> MatRef<'_, f64> {
        self.zs.as_ref()
    }

    /// `out += alpha · (row c of Z)`: one entry for a free column of the structured basis, the
    /// leading non-zeros for a pivot ([`Self::z_row_lead`]).
    #[inline(always)]
    pub fn add_z_row(&self, c: usize, alpha: f64, out: &mut [f64]) {
        match self.free[c] {
            NONE => {
                let z = self.z_row_lead(c);
                axpy(alpha, z, &mut out[..z.len()]);
            }
            f => out[f] += alpha,
        }
    }

    /// Row `c` of `Z` up to its last non-zero for a pivot of the structured basis (the rest is
    /// zero), else the whole row.
    #[inline]
    pub fn z_row_lead(&self, c: usize) -> &[f64] {
        let z = self.z_row(c);
        match self.pivot[c] {
            NONE => z,
            r => &z[..self.zs_len[r]],
        }
    }

    /// Per pivot, the length of its row of `Z_S` up to the last non-zero (structured basis).
    pub fn zs_len(&self) -> &[usize] {
        &self.zs_len
    }

    /// The basis `Z` (`n × (n − m)`; the QR basis only).
    pub fn z(&self) -> MatRef<'_, f64> {
        debug_assert!(!self.structured);
        self.z.as_ref()
    }

    /// `Zᵀ` (`(n − m) × n`).
    pub fn zt(&self) -> MatRef<'_, f64> {
        self.zt.as_ref()
    }

    /// Row `i` of `Z` (contiguous).
    #[inline]
    pub fn z_row(&self, i: usize) -> &[f64] {
        col(&self.zt, i)
    }

    /// The particular solution `x_p`.
    pub fn xp(&self) -> &[f64] {
        &self.xp
    }

    /// `x = x_p + Z z`.
    pub fn expand(&self, z: &[f64], x: &mut [f64]) {
        if self.structured {
            for c in 0..self.n {
                x[c] = match (self.free[c], self.pivot[c]) {
                    (NONE, r) => self.xp[c] + dot(col(&self.zs, r), z),
                    (f, _) => z[f],
                };
            }
            return;
        }
        x.copy_from_slice(&self.xp);
        for (j, &zj) in z.iter().enumerate() {
            axpy(zj, col(&self.z, j), x);
        }
    }
}

/// Calls `f(f0, c0, len)` for each run of consecutive columns `c0..c0 + len` in `free` (sorted),
/// `f0` the run's first index in `free`.
fn for_free_runs(free: &[usize], mut f: impl FnMut(usize, usize, usize)) {
    let mut f0 = 0;
    while f0 < free.len() {
        let mut len = 1;
        while f0 + len < free.len() && free[f0 + len] == free[f0] + len {
            len += 1;
        }
        f(f0, free[f0], len);
        f0 += len;
    }
}

/// One past the last non-zero of `z` (0 if none); four entries a test (`±0` have no bits but the
/// sign's).
#[inline]
fn nonzero_len(z: &[f64]) -> usize {
    let nz = |v: &f64| v.to_bits() << 1 != 0;
    let mut end = z.len();
    while end >= 4 {
        let c = &z[end - 4..end];
        if (c[0].to_bits() | c[1].to_bits() | c[2].to_bits() | c[3].to_bits()) << 1 != 0 {
            break;
        }
        end -= 4;
    }
    z[..end].iter().rposition(nz).map_or(0, |i| i + 1)
}

/// Calls `f(i, v[i])` for the non-zeros of `v` in order, four entries a test where all are zero
/// (a pivot's column of `T` holds its leg's joints only).
#[inline]
fn for_nonzeros(v: &[f64], mut f: impl FnMut(usize, f64)) {
    let mut chunks = v.chunks_exact(4);
    let mut i = 0;
    for c in chunks.by_ref() {
        if (c[0].to_bits() | c[1].to_bits() | c[2].to_bits() | c[3].to_bits()) << 1 != 0 {
            for (k, &t) in c.iter().enumerate() {
                if t != 0.0 {
                    f(i + k, t);
                }
            }
        }
        i += 4;
    }
    for (k, &t) in chunks.remainder().iter().enumerate() {
        if t != 0.0 {
            f(i + k, t);
        }
    }
}

/// `dst[..rows, at] = s · src[..rows, r]`.
#[inline(always)]
fn scaled_col(
    src: MatRef<'_, f64>,
    r: usize,
    s: f64,
    rows: usize,
    dst: faer::MatMut<'_, f64>,
    at: usize,
) {
    let d = &mut col_slice_mut(dst, at)[..rows];
    for (o, &z) in d.iter_mut().zip(col_ref(src, r)) {
        *o = s * z;
    }
}

/// Column `j` of a column-major view.
#[inline(always)]
fn col_ref<'a>(m: MatRef<'a, f64>, j: usize) -> &'a [f64] {
    m.col(j)
        .try_as_col_major()
        .expect("column-major")
        .as_slice()
}

/// Column `j` of a column-major matrix.
#[inline(always)]
pub(crate) fn col(m: &Mat<f64>, j: usize) -> &[f64] {
    col_ref(m.as_ref(), j)
}

/// The dense formulation: per tick the hard equalities are eliminated once, then every level
/// solves a QP over `z` (sized once).
pub(crate) struct CondensedQp {
    /// `x = x_p + Z z`.
    ns: NullSpace,
    /// `(T Z)ᵀ` (`nz × nj`): the torques' dependence on `z`, a joint's row contiguous (the
    /// torque-limit rows read it transposed).
    tzt: Mat<f64>,
    /// `T x_p + n_a`: the torques at `z = 0`.
    txp: Vec<f64>,
    /// `Zᵀ D Z + ε_τ (T Z)ᵀ (T Z)`: the Hessian part common to all levels.
    h: Mat<f64>,
    /// `Zᵀ D x_p + ε_τ (T Z)ᵀ (T x_p + n_a)`: the common linear part.
    g: Vec<f64>,
    /// `C Z` (`m_in × nz`).
    cz: Mat<f64>,
    /// Scratch for blocks of `(C Z)ᵀ` (`nz × m_in`).
    czt: Mat<f64>,
    /// `l − C x_p` and `u − C x_p`.
    lz: Vec<f64>,
    uz: Vec<f64>,
    /// A level's weighted task rows times `Z`, transposed (`nz × rows`).
    yt: Mat<f64>,
    /// Their weighted residuals at `x_p`.
    yr: Vec<f64>,
    /// One row times `Z`.
    jz: Vec<f64>,
    /// The contacts' wrench-cost rows times `Z`, transposed (`nz × Σ rows`), eq. (5.2).
    ct: Mat<f64>,
    /// Their values at `x_p`.
    cr: Vec<f64>,
    /// Scratch: the row lists of the sparse `T`.
    sparse: SparseRows,
    /// The pivot columns of the structured basis.
    pivots: Pivots,
    /// Structured basis: `D_S`, the regularisation on the pivot columns.
    dpiv: Vec<f64>,
    /// A level's weights on the pivot rows of `Z` (`D_S` and its single-column rows) and their
    /// linear coefficients.
    wpiv: Vec<f64>,
    beta: Vec<f64>,
    /// The pivots' weights in the rank-`|R|` form, eq. (5.7): `G = Pᵀ W_S P` (`|R| × |R|`, in
    /// an `m × m` buffer).
    gpiv: Mat<f64>,
    /// `E_Fᵀ G` (`nz × |R|`, eq. (5.7)) or, when `|R|` is near `m`, `Z_Sᵀ √W_S` (`nz × m`).
    zsw: Mat<f64>,
    /// Test hook: always the QR basis.
    force_qr: bool,
    /// The exact friction cones' rows over `z` and their linearisations (their cut rows follow
    /// the `m_in` linear rows in every level's QP).
    cones: ConeCuts,
    levels: Vec<Level>,
}

/// `out = s · a Z` for the objective row `a` (a torque row is a row of `T Z`, already formed),
/// and in the same pass over the row's support `(a · x, ‖a‖²)`.
fn row_times_z(
    ns: &NullSpace,
    tzt: &Mat<f64>,
    row: &RowView<'_>,
    s: f64,
    x: &[f64],
    out: &mut [f64],
) -> (f64, f64) {
    let (mut ax, mut a2) = (0.0, 0.0);
    let torque = row.torque_joint();
    match torque {
        Some(j) => {
            for (o, &v) in out.iter_mut().zip(col(tzt, j)) {
                *o = s * v;
            }
        }
        None => out.fill(0.0),
    }
    for &c in row.support {
        let a = row.a(c);
        if a != 0.0 {
            if torque.is_none() {
                ns.add_z_row(c, s * a, out);
            }
            ax += a * x[c];
            a2 += a * a;
        }
    }
    (ax, a2)
}

/// `(T Z)ᵀ` (`nz × nj`) for the structured basis from the column-major `T` (`nj × n`): the free
/// columns of `T` are rows of the result (transposed run by run: free columns come in a few
/// contiguous runs), and a pivot column `c` adds `T_jc · Z_S` row to the columns `j` where it is
/// non-zero (a leg's columns touch its own joints only), read down the contiguous column of `T`.
/// Each output column receives the pivots in their order, as a row-by-row loop would.
fn tz_structured(ns: &NullSpace, tm: MatRef<'_, f64>, mut tzt: faer::MatMut<'_, f64>) {
    for_free_runs(ns.free_cols(), |f0, c0, len| {
        transpose(tm.subcols(c0, len), tzt.as_mut().subrows_mut(f0, len));
    });
    for &c in ns.pivots() {
        let tc = col_ref(tm, c);
        let zc = ns.z_row_lead(c);
        for_nonzeros(tc, |j, t| {
            axpy(t, zc, &mut col_slice_mut(tzt.as_mut(), j)[..zc.len()]);
        });
    }
}

impl CondensedQp {
    /// Storage for `program` laid out by `plan`.
    pub fn new(program: &Program, plan: &Plan, loads: &Loads) -> CondensedQp {
        let (n, m, nj, m_in) = (plan.n, plan.rows.eq, program.model.nj(), plan.rows.ineq);
        let rows = (0..program.levels.len())
            .map(|k| level_row_count(program, k))
            .max()
            .unwrap_or(0);
        let nz = n - m;
        let cost_rows: usize = plan.contacts.iter().map(|c| c.cost.rows).sum();
        let nc = plan.rows.cone_dims.len();
        let pivots = Pivots::new(program, plan);
        CondensedQp {
            ns: NullSpace::with_blocks(n, m, Some((plan.rows.fb, &pivots.blocks))),
            tzt: Mat::zeros(nz, nj),
            txp: vec![0.0; nj],
            h: Mat::zeros(nz, nz),
            g: vec![0.0; nz],
            cz: Mat::zeros(m_in, nz),
            czt: Mat::zeros(nz, m_in),
            lz: vec![0.0; m_in],
            uz: vec![0.0; m_in],
            yt: Mat::zeros(nz, rows),
            yr: vec![0.0; rows],
            jz: vec![0.0; nz],
            ct: Mat::zeros(nz, cost_rows),
            cr: vec![0.0; cost_rows],
            sparse: SparseRows::new(nj, n),
            pivots,
            dpiv: vec![0.0; m],
            wpiv: vec![0.0; m],
            beta: vec![0.0; m],
            gpiv: Mat::zeros(m, m),
            zsw: Mat::zeros(nz, m),
            force_qr: false,
            cones: ConeCuts::new(nc, nz, program.levels.len()),
            levels: levels::build(program, plan, loads, nz, |inherited| {
                QpProblem::new(nz, inherited, m_in + cones::ROWS * nc)
            }),
        }
    }

    /// Eliminates the hard equalities and condenses what every level shares: the torque map,
    /// the regularisation and the inequality rows. Fails with a dependent row.
    fn condense_hard(&mut self, tick: &Tick<'_>, anchor: bool) -> Result<(), usize> {
        let (program, ws) = (tick.program, &*tick.ws);
        let hard = &ws.hard;
        // The anchored pivots first; when they fail (a nearly singular block: E_S is then block
        // triangular, and the base no longer helps a short chain), v̇_b; then the QR basis.
        let (pivots, ns) = (&mut self.pivots, &mut self.ns);
        let mut attempt = |anchor: bool| {
            let ok = pivots.choose(tick.plan, tick.state, anchor)
                && ns.factor_structured(hard.a(), hard.b(), &pivots.cols);
            (ok, pivots.anchored)
        };
        let structured = !self.force_qr
            && match attempt(anchor) {
                (true, _) => true,
                (false, anchored) => anchored && attempt(false).0,
            };
        if !structured {
            self.ns.factor(hard.a(), hard.b())?;
        }
        let model = &program.model;
        let lim = &program.limits;
        let (n, nj, nv) = (hard.n(), model.nj(), model.nv());
        let nw = n - nv;
        let ns = &self.ns;
        let (zt, xp) = (ns.zt(), ns.xp());
        // Torques τ = T x + n_a = (T Z) z + (T x_p + n_a). T is sparse (a foot's forces act on
        // its leg, the mass matrix follows the tree): (T Z)ᵀ is formed from its non-zeros.
        let tm = MatRef::from_column_major_slice(&ws.tmat, nj, n);
        self.txp.copy_from_slice(ws.na(program));
        if structured {
            tz_structured(ns, tm, self.tzt.as_mut());
            for &c in ns.pivots() {
                axpy(xp[c], &ws.tmat[c * nj..(c + 1) * nj], &mut self.txp);
            }
        } else {
            sparse_rows_times(self.tzt.as_mut(), tm, zt, &mut self.sparse);
            gemv_n(&mut self.txp, tm, xp, 1.0);
        }
        let reg = |r: f64| r.max(MIN_REGULARIZATION);
        let (dv, dw) = (reg(lim.reg_acceleration), reg(lim.reg_wrench));
        let d = |c: usize| if c < nv { dv } else { dw };
        // With one level its QP holds the shared part itself (no copy per tick).
        let (mut h, g) = match &mut self.levels[..] {
            [one] => one.qp.objective_mut(),
            _ => (self.h.as_mut(), &mut self.g[..]),
        };
        h.fill(0.0);
        g.fill(0.0);
        if structured {
            // Zᵀ D Z = D_F + Z_Sᵀ D_S Z_S: the diagonal here, the pivots' part in each level
            // (with the level's single-column rows, `assemble_level`). Zᵀ D x_p = Z_Sᵀ D_S x_p,S.
            for c in 0..n {
                if let Some(f) = ns.free_index(c) {
                    h[(f, f)] = d(c);
                }
            }
            for (r, &c) in ns.pivots().iter().enumerate() {
                self.dpiv[r] = d(c);
                self.beta[r] = d(c) * xp[c];
            }
            gemv_n(g, ns.zs(), &self.beta, 1.0);
        } else {
            // Zᵀ D Z with D = diag(d_v on v̇, d_w on w) and Zᵀ Z = I: d_v I + (d_w − d_v) Z_wᵀ Z_w.
            for i in 0..ns.nz() {
                h[(i, i)] = dv;
            }
            if nw > 0 && dw != dv {
                let zwt = zt.subcols(nv, nw);
                gemm_lower(h.as_mut(), zwt, zwt.transpose(), dw - dv);
            }
            // Zᵀ D x_p = (d_w − d_v) Z_wᵀ x_p,w: x_p, the minimum-norm solution, is orthogonal
            // to the null space (Zᵀ x_p = 0).
            gemv_n(g, zt.subcols(nv, nw), &xp[nv..], dw - dv);
        }
        let et = lim.reg_torque;
        if et > 0.0 {
            let tzt = self.tzt.as_ref();
            gemm_lower(h.as_mut(), tzt, tzt.transpose(), et);
            gemv_n(g, tzt, &self.txp, et);
        }
        // The contacts' wrench regularisation, eq. (5.2): rows S_i Z_i and their values S_i x_p,i
        // (added to the lowest level only, see `contact_cost`).
        let mut p = 0;
        for (c, &sc) in tick.plan.contacts.iter().zip(&ws.cost_scale) {
            for k in 0..c.cost.rows {
                let out = col_slice_mut(self.ct.as_mut(), p);
                out.fill(0.0);
                for (j, &s) in c.cost.row(k).iter().enumerate() {
                    if s != 0.0 {
                        ns.add_z_row(c.offset + j, sc * s, out);
                    }
                }
                self.cr[p] = sc * c.cost.apply(k, &xp[c.offset..c.offset + c.d]);
                p += 1;
            }
        }
        // The inequality blocks over z: C Z and the bounds shifted by C x_p.
        let p = Param {
            basis: Basis::Null(&self.ns),
            tm: self.tzt.as_ref().transpose(),
            tau0: &self.txp,
        };
        let m_in = self.lz.len();
        let mut out = match &mut self.levels[..] {
            [one] => {
                let (c, l, u) = one.qp.ineq_mut();
                IneqRows {
                    c: c.subrows_mut(0, m_in),
                    l: &mut l[..m_in],
                    u: &mut u[..m_in],
                }
            }
            _ => IneqRows {
                c: self.cz.as_mut(),
                l: &mut self.lz,
                u: &mut self.uz,
            },
        };
        block::fill_inequalities(
            program,
            tick.plan,
            tick.state,
            &ws.loads,
            &ws.joint_bounds,
            &p,
            &mut out,
            &mut self.czt,
        );
        if self.cones.count() > 0 {
            self.cones.condense(&self.ns, hard.cone_k(), hard.cone_d());
        }
        Ok(())
    }

    /// Level `k`'s condensed QP over `z`: its tasks `Σ w ‖J (x_p + Z z) − rhs‖²` on top of the
    /// shared part, the rows inherited from higher levels `J Z z = J (x*_{k−1} − x_p)`, and the
    /// condensed inequalities.
    fn assemble_level(&mut self, tick: &Tick<'_>, k: usize) {
        let (program, ws) = (tick.program, &*tick.ws);
        let lowest = k + 1 == self.levels.len();
        // One level: `condense_hard` wrote the shared part into its QP.
        let shared = self.levels.len() > 1;
        let (before, rest) = self.levels.split_at_mut(k);
        let level = &mut rest[0];
        let xp = self.ns.xp();
        let na = ws.na(program);
        let view = |src| RowView::new(src, &ws.tasks, &ws.loads, &ws.tmat, na);
        let structured = self.ns.structured();
        let qp = &mut level.qp;
        if shared {
            copy(self.h.as_ref(), qp.h_mut());
            qp.g_mut().copy_from_slice(&self.g);
        }
        if structured {
            self.wpiv.copy_from_slice(&self.dpiv);
            self.beta.fill(0.0);
        }
        let mut p = 0;
        // Internal iteration (the chained row iterator folds without a state check per row).
        let (ns, tzt, yt, yr) = (&self.ns, &self.tzt, &mut self.yt, &mut self.yr);
        let (wpiv, beta) = (&mut self.wpiv, &mut self.beta);
        level_rows(program, &ws.loads, k).for_each(|(src, w)| {
            let row = view(src);
            let s = w.max(0.0).sqrt();
            if structured && row.support.len() == 1 && row.torque_joint().is_none() {
                // A single-column row (a posture joint, `t`): `w a² e eᵀ` on the diagonal, or
                // on the pivot's weight for Z_Sᵀ W Z_S.
                let c = row.support[0];
                let a = row.a(c);
                let (wa2, lin) = (s * s * a * a, s * s * a * (a * xp[c] - row.b()));
                match (ns.free_index(c), ns.pivot_index(c)) {
                    (Some(f), _) => {
                        qp.h_mut()[(f, f)] += wa2;
                        qp.g_mut()[f] += lin;
                    }
                    (None, Some(r)) => {
                        wpiv[r] += wa2;
                        beta[r] += lin;
                    }
                    (None, None) => unreachable!("a structured column is free or a pivot"),
                }
                return;
            }
            let (ax, _) = row_times_z(ns, tzt, &row, s, xp, col_slice_mut(yt.as_mut(), p));
            yr[p] = s * (ax - row.b());
            p += 1;
        });
        {
            // H = shared + Z_Sᵀ W Z_S (structured) + Yᵀ Y (Y = the weighted task rows times Z).
            let yt = self.yt.as_ref().subcols(0, p);
            let mut h = qp.h_mut();
            if structured && !self.wpiv.is_empty() {
                let (eft, pr) = self.ns.rank_factors();
                let nr = pr.ncols();
                if 2 * nr <= self.wpiv.len() {
                    // Z_Sᵀ W_S Z_S = E_Fᵀ (Pᵀ W_S P) E_F (5.7): a product of inner size |R|.
                    let mut gm = self.gpiv.as_mut().submatrix_mut(0, 0, nr, nr);
                    for a in 0..nr {
                        let pa = col_ref(pr, a);
                        for b in 0..=a {
                            let pb = col_ref(pr, b);
                            let mut sum = 0.0;
                            for ((&w, &x), &y) in self.wpiv.iter().zip(pa).zip(pb) {
                                sum += w * x * y;
                            }
                            gm[(a, b)] = sum;
                            gm[(b, a)] = sum;
                        }
                    }
                    let f = self.zsw.as_mut().subcols_mut(0, nr);
                    gemm_over(f, eft, self.gpiv.as_ref().submatrix(0, 0, nr, nr), 1.0);
                    let f = self.zsw.as_ref().subcols(0, nr);
                    gemm_lower(h.as_mut(), f, eft.transpose(), 1.0);
                } else {
                    // |R| near m (the base accelerations free): (√W_S Z_S)ᵀ (√W_S Z_S), the
                    // rows of Z_S that end early (a foot's leg joints) on the leading block.
                    let (zs, len) = (self.ns.zs(), self.ns.zs_len());
                    let nz = zs.nrows();
                    let short = |r: usize| 2 * len[r] <= nz;
                    let mut k = 0;
                    for r in (0..len.len()).filter(|&r| !short(r)) {
                        scaled_col(zs, r, self.wpiv[r].sqrt(), nz, self.zsw.as_mut(), k);
                        k += 1;
                    }
                    let long = k;
                    let lead = (0..len.len()).filter(|&r| short(r)).map(|r| len[r]).max();
                    let lead = lead.unwrap_or(0);
                    for r in (0..len.len()).filter(|&r| short(r)) {
                        scaled_col(zs, r, self.wpiv[r].sqrt(), lead, self.zsw.as_mut(), k);
                        k += 1;
                    }
                    if long > 0 {
                        let a = self.zsw.as_ref().subcols(0, long);
                        gemm_lower(h.as_mut(), a, a.transpose(), 1.0);
                    }
                    if lead > 0 {
                        let a = self.zsw.as_ref().submatrix(0, long, lead, k - long);
                        let hl = h.as_mut().submatrix_mut(0, 0, lead, lead);
                        gemm_lower(hl, a, a.transpose(), 1.0);
                    }
                }
            }
            gemm_lower(h.as_mut(), yt, yt.transpose(), 1.0);
            if lowest && !self.cr.is_empty() {
                let ct = self.ct.as_ref();
                gemm_lower(h, ct, ct.transpose(), 1.0);
            }
        }
        {
            let g = qp.g_mut();
            if structured {
                gemv_n(g, self.ns.zs(), &self.beta, 1.0);
            }
            gemv_n(g, self.yt.as_ref().subcols(0, p), &self.yr[..p], 1.0);
            if lowest && !self.cr.is_empty() {
                gemv_n(g, self.ct.as_ref(), &self.cr, 1.0);
            }
        }
        if k > 0 {
            let prev = &before[k - 1].x;
            for (i, &src) in level.inherited.iter().enumerate() {
                let row = view(src);
                let (axp, full) = row_times_z(&self.ns, &self.tzt, &row, 1.0, xp, &mut self.jz);
                // A row the hard equalities already fix (a pose task on a foot in contact)
                // leaves only rounding noise: keep it out of the active set.
                let fixed = eliminated(&mut self.jz, full);
                let mut a = qp.a_mut();
                for (j, &v) in self.jz.iter().enumerate() {
                    a[(i, j)] = v;
                }
                let b = row.dot(prev) - axp;
                qp.b_mut()[i] = if fixed { 0.0 } else { b };
            }
        }
        let m_in = self.lz.len();
        if shared {
            copy(self.cz.as_ref(), qp.c_mut().subrows_mut(0, m_in));
        }
        let (l, u) = qp.bounds_mut();
        let (l, u) = (&mut l[..m_in], &mut u[..m_in]);
        if shared {
            l.copy_from_slice(&self.lz);
            u.copy_from_slice(&self.uz);
        }
        epigraph::relax(&tick.plan.rows, &ws.loads, k, l, u);
    }

    /// Solves level `k`'s assembled QP into `z`; with exact cones, in rounds of cuts and
    /// curvature (see [`cones`]) until the conic problem is solved.
    fn solve_level(&mut self, k: usize, plan: &Plan, info: &mut TickInfo) -> Result<(), StepError> {
        let level = &mut self.levels[k];
        if self.cones.count() == 0 {
            return solve_once(level, k, plan, info);
        }
        let first = self.lz.len();
        self.cones.keep_base(&level.qp);
        let mut worst = 0;
        for _ in 0..cones::MAX_ROUNDS {
            self.cones.linearise(k, first, &mut level.qp);
            solve_once(level, k, plan, info)?;
            info.cone_rounds += 1;
            match self.cones.advance(k, first, &level.z, level.y_in()) {
                None => return Ok(()),
                Some(c) => worst = c,
            }
        }
        Err(cones::not_converged(k, worst, plan))
    }
}

/// One solve of `level`'s QP, counted into `info`.
fn solve_once(
    level: &mut Level,
    k: usize,
    plan: &Plan,
    info: &mut TickInfo,
) -> Result<(), StepError> {
    let ts = std::time::Instant::now();
    let result = level.solve(k, true, plan);
    info.solve_time += ts.elapsed().as_secs_f64();
    let si = result?;
    info.iterations += si.iterations;
    info.active = si.active_set_size;
    Ok(())
}

impl CondensedQp {
    /// One tick with the structured basis anchored on a sole's wrench if `anchor` (see
    /// [`Self::condense_hard`]).
    fn step_with(
        &mut self,
        tick: &mut Tick<'_>,
        anchor: bool,
        cmd: &mut Command,
    ) -> Result<TickInfo, StepError> {
        let plan = tick.plan;
        self.condense_hard(tick, anchor)
            .map_err(|row| StepError::Solver {
                level: 0,
                error: QpError::Numerical(Numerical::Solver(
                    "the hard equality rows are linearly dependent",
                )),
                culprit: Some(plan.rows.locate(ConstraintRef::Eq(row), &[])),
            })?;
        let mut info = TickInfo::default();
        for k in 0..self.levels.len() {
            self.assemble_level(tick, k);
            if let Err(e) = self.solve_level(k, plan, &mut info) {
                self.cones.reset();
                return Err(e);
            }
            info.levels += 1;
            let level = &mut self.levels[k];
            self.ns.expand(&level.z, &mut level.x);
        }
        let x = &self.levels[self.levels.len() - 1].x;
        let (program, state) = (tick.program, tick.state);
        info.worst_violation = tick.ws.accept(program, plan, state, x, cmd)?;
        Ok(info)
    }
}

impl Formulation for CondensedQp {
    fn step(&mut self, mut tick: Tick<'_>, cmd: &mut Command) -> Result<TickInfo, StepError> {
        match self.step_with(&mut tick, true, cmd) {
            // A tick the anchored basis fails (measured: 1 of 10,000 ticks of the thermal soak,
            // the active set's iteration limit) is retried once with v̇_b pivots.
            Err(_) if self.ns.structured() && self.pivots.anchored => {
                self.step_with(&mut tick, false, cmd)
            }
            r => r,
        }
    }

    fn reads_full_inequalities(&self) -> bool {
        false
    }

    fn level_problem(&self, k: usize) -> Option<&QpProblem> {
        self.levels.get(k).map(|l| &l.qp)
    }

    fn force_qr_basis(&mut self, on: bool) {
        self.force_qr = on;
    }

    fn structured_basis(&self) -> Option<bool> {
        Some(self.ns.structured())
    }

    fn level_solution(&self, k: usize) -> Option<&[f64]> {
        self.levels.get(k).map(|l| &l.z[..])
    }

    fn full_problem(&self, parts: super::full::Parts<'_>, k: usize) -> Option<QpProblem> {
        let prev = k.checked_sub(1).map(|j| &self.levels[j].x[..]);
        Some(super::full::rebuild(
            parts,
            &self.levels[k].inherited,
            prev,
            k,
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn basis_spans_the_null_space_and_solves_the_rows() {
        let (n, m) = (9, 4);
        let e = Mat::from_fn(m, n, |i, j| {
            ((i * 7 + j * 3) % 5) as f64 - 1.5 + (i == j) as u8 as f64
        });
        let rhs = [1.0, -2.0, 0.5, 3.0];
        let mut ns = NullSpace::new(n, m);
        ns.factor(e.as_ref(), &rhs).unwrap();
        let z = ns.z();
        let ez = &e * z;
        assert!(ez.norm_max() < 1e-13);
        let ztz = z.transpose() * z;
        for i in 0..n - m {
            for j in 0..n - m {
                let want = if i == j { 1.0 } else { 0.0 };
                assert!((ztz[(i, j)] - want).abs() < 1e-13);
            }
        }
        expanded_solves_the_rows(&ns, e.as_ref(), &rhs);
    }

    /// The test point in the null-space coordinates (`n − m = 5`).
    const ZV: [f64; 5] = [0.3, -0.7, 1.1, 0.2, -0.4];

    /// `x = x_p + Z ZV` satisfies `E x = rhs`; returns `x`.
    fn expanded_solves_the_rows(ns: &NullSpace, e: MatRef<'_, f64>, rhs: &[f64]) -> Vec<f64> {
        let mut x = vec![0.0; e.ncols()];
        ns.expand(&ZV, &mut x);
        for i in 0..e.nrows() {
            let r: f64 = (0..e.ncols()).map(|j| e[(i, j)] * x[j]).sum();
            assert!((r - rhs[i]).abs() < 1e-12);
        }
        x
    }

    #[test]
    fn structured_basis_spans_the_null_space_and_solves_the_rows() {
        let (n, m) = (9, 4);
        let e = Mat::from_fn(m, n, |i, j| {
            ((i * 7 + j * 3) % 5) as f64 - 1.5 + 3.0 * (i == j) as u8 as f64
        });
        let rhs = [1.0, -2.0, 0.5, 3.0];
        let mut ns = NullSpace::new(n, m);
        assert!(ns.factor_structured(e.as_ref(), &rhs, &[0, 1, 2, 3]));
        let z = Mat::from_fn(n, n - m, |i, j| ns.z_row(i)[j]);
        let ez = &e * &z;
        assert!(ez.norm_max() < 1e-13, "{ez:?}");
        let x = expanded_solves_the_rows(&ns, e.as_ref(), &rhs);
        for j in 0..n - m {
            assert_eq!(x[m + j], ZV[j]);
        }
    }

    #[test]
    fn dependent_rows_are_reported() {
        let (n, m) = (6, 3);
        let mut e = Mat::from_fn(m, n, |i, j| (i + 2 * j) as f64 + (i * j) as f64 * 0.5);
        for j in 0..n {
            e[(2, j)] = e[(0, j)] - 2.0 * e[(1, j)];
        }
        let mut ns = NullSpace::new(n, m);
        assert_eq!(ns.factor(e.as_ref(), &[1.0, 2.0, 3.0]), Err(2));
    }
}
