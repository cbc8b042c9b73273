//! Null-space condensation of the hard equalities (docs/method.md §5, dynamics and contact rows).
//!
//! The floating-base rows of the dynamics and the contact rows `E x = e` hold in every level, so
//! they are eliminated once per tick instead of being handed to the solver: with the Householder
//! QR `Eᵀ = Q [R; 0]`, every solution is `x = x_p + Z z` where `x_p = Q [R⁻ᵀ e; 0]` and
//! `Z = Q [0; I]` (orthonormal, `E Z = 0`). A level's QP then has `n − m` variables, no hard
//! equality and the same inequality rows, `C Z z ∈ [l − C x_p, u − C x_p]`; its Hessian is
//! `Zᵀ H Z`, formed from the weighted task rows `(J Z)` rather than from `H` itself.
//!
//! All storage is sized in [`NullSpace::new`]; [`NullSpace::factor`] allocates nothing.

use super::contact::ContactRows;
use super::load::{level_rows, Loads, RowView};
use super::{Controller, RowMap, MIN_REGULARIZATION};
use crate::dynamics::Data;
use crate::program::Program;
use crate::qp::kernels::{
    axpy, copy, dot, gemm_lower, gemm_over, gemv_n, householder_qr, sparse_rows_times, transpose,
    wy_triangle, SparseRows,
};
use crate::qp::QpProblem;
use faer::{Mat, MatRef};

/// The null-space basis of `m` hard equality rows over `n` variables, refreshed every tick.
///
/// The QR is our own unblocked Householder loop on the column-major dot and axpy kernels: at
/// these sizes (`n ≈ 50`, `m ≈ 18`) faer's blocked QR and Householder application spend several
/// times more in dispatch than in arithmetic. `Z` is formed in one product through the compact
/// WY form `Q = I − V T Vᵀ`: `Z = [0; I] − V (V₂ Tᵀ)ᵀ`, `V₂` the rows of `V` below `m` (the
/// gemm kernel takes its right operand with any strides, so no transposed copy is made).
pub(super) struct NullSpace {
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
}

impl NullSpace {
    /// Storage for `m ≤ n` equality rows over `n` variables.
    pub fn new(n: usize, m: usize) -> NullSpace {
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
            let dst = col_mut(&mut self.v, i);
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
        Ok(())
    }

    /// The basis `Z` (`n × (n − m)`).
    pub fn z(&self) -> MatRef<'_, f64> {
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
        x.copy_from_slice(&self.xp);
        for (j, &zj) in z.iter().enumerate() {
            axpy(zj, col(&self.z, j), x);
        }
    }
}

/// Whether a condensed row `r Z` vanishes next to its full row (squared norm `full2`): the
/// hard equalities fix it, and what is left is rounding noise, zeroed here.
fn eliminated(row: &mut [f64], full2: f64) -> bool {
    let n2 = dot(row, row);
    let gone = n2 <= 1e-18 * full2;
    if gone {
        row.fill(0.0);
    }
    gone
}

/// Column `j` of a column-major matrix.
#[inline(always)]
fn col(m: &Mat<f64>, j: usize) -> &[f64] {
    m.col(j)
        .try_as_col_major()
        .expect("column-major")
        .as_slice()
}

/// Mutable column `j` of a column-major matrix.
#[inline(always)]
fn col_mut(m: &mut Mat<f64>, j: usize) -> &mut [f64] {
    m.col_mut(j)
        .try_as_col_major_mut()
        .expect("column-major")
        .as_slice_mut()
}

/// The hard rows of a tick and what they are built from.
pub(super) struct HardRows<'a> {
    /// Hard equality and inequality rows over the full `x`.
    pub qp: &'a QpProblem,
    /// Where each block starts.
    pub rows: &'a RowMap,
    /// The contacts' constant rows.
    pub contacts: &'a [ContactRows],
    /// `T` (`nj × n`, column-major).
    pub tmat: &'a [f64],
}

/// The per-tick condensed pieces shared by every level (sized once).
pub(super) struct Condensed {
    /// `x = x_p + Z z`.
    pub ns: NullSpace,
    /// `T Z` (`nj × nz`) and its transpose: the torques' dependence on `z`.
    tz: Mat<f64>,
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
    /// Scratch: the row lists of the sparse `T`.
    sparse: SparseRows,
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
                axpy(s * a, ns.z_row(c), out);
            }
            ax += a * x[c];
            a2 += a * a;
        }
    }
    (ax, a2)
}

impl Condensed {
    /// Storage for `n` variables, `m` hard equalities, `nj` joints, `m_in` inequality rows and
    /// at most `rows` task rows in one level.
    pub fn new(n: usize, m: usize, nj: usize, m_in: usize, rows: usize) -> Condensed {
        let nz = n - m;
        Condensed {
            ns: NullSpace::new(n, m),
            tz: Mat::zeros(nj, nz),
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
            sparse: SparseRows::new(nj, n),
        }
    }

    /// Eliminates the hard equalities of `hard` and condenses what every level shares: the
    /// torque map, the regularisation and the inequality rows. Fails with a dependent row.
    pub fn condense_hard(
        &mut self,
        h: HardRows<'_>,
        data: &Data,
        program: &Program,
        loads: &Loads,
    ) -> Result<(), usize> {
        let HardRows {
            qp: hard,
            rows,
            contacts,
            tmat,
        } = h;
        self.ns.factor(hard.a(), hard.b())?;
        let model = &program.model;
        let lim = &program.limits;
        let (n, nj, nv, bnv) = (hard.n(), model.nj(), model.nv(), model.base_nv());
        let nw = n - nv;
        let ns = &self.ns;
        let (z, zt, xp) = (ns.z(), ns.zt(), ns.xp());
        // Torques τ = T x + n_a = (T Z) z + (T x_p + n_a). T is sparse (a foot's forces act on
        // its leg, the mass matrix follows the tree): (T Z)ᵀ is formed from its non-zeros.
        let tm = MatRef::from_column_major_slice(tmat, nj, n);
        sparse_rows_times(self.tzt.as_mut(), tm, zt, &mut self.sparse);
        transpose(self.tzt.as_ref(), self.tz.as_mut());
        self.txp.copy_from_slice(&data.nonlinear[bnv..bnv + nj]);
        gemv_n(&mut self.txp, tm, xp, 1.0);
        // Zᵀ D Z with D = diag(d_v on v̇, d_w on w) and Zᵀ Z = I: d_v I + (d_w − d_v) Z_wᵀ Z_w.
        let reg = |r: f64| r.max(MIN_REGULARIZATION);
        let (dv, dw) = (reg(lim.reg_acceleration), reg(lim.reg_wrench));
        self.h.fill(0.0);
        for i in 0..ns.nz() {
            self.h[(i, i)] = dv;
        }
        if nw > 0 && dw != dv {
            let zwt = zt.subcols(nv, nw);
            gemm_lower(self.h.as_mut(), zwt, zwt.transpose(), dw - dv);
        }
        let et = lim.reg_torque;
        if et > 0.0 {
            let tzt = self.tzt.as_ref();
            gemm_lower(self.h.as_mut(), tzt, tzt.transpose(), et);
        }
        // Zᵀ D x_p = (d_w − d_v) Z_wᵀ x_p,w: x_p, the minimum-norm solution, is orthogonal to
        // the null space (Zᵀ x_p = 0).
        self.g.fill(0.0);
        gemv_n(&mut self.g, zt.subcols(nv, nw), &xp[nv..], dw - dv);
        if et > 0.0 {
            gemv_n(&mut self.g, self.tzt.as_ref(), &self.txp, et);
        }
        // C Z and C x_p by blocks: cone rows act on their contact's forces, torque rows are T,
        // joint-limit rows select v̇_a.
        let (l, u) = (hard.l(), hard.u());
        for (ci, c) in contacts.iter().enumerate() {
            // The contact's cone rows times Z, transposed: Z_cᵀ Cᵀ (one product per contact).
            let (r0, nr, fw) = (rows.cone[ci], c.cone_rows, c.offset..c.offset + c.d);
            let cone = MatRef::from_row_major_slice(&c.cone, nr, c.d);
            gemm_over(
                self.czt.as_mut().subcols_mut(0, nr),
                zt.subcols(c.offset, c.d),
                cone.transpose(),
                1.0,
            );
            for r in 0..nr {
                let row = r0 + r;
                let a = &c.cone[r * c.d..(r + 1) * c.d];
                let cx = dot(a, &xp[fw.clone()]);
                if eliminated(col_mut(&mut self.czt, r), dot(a, a)) {
                    // The row is fixed by the hard equalities (a released contact's forces):
                    // nothing to enforce here, the final hard check still covers it.
                    self.lz[row] = f64::NEG_INFINITY;
                    self.uz[row] = f64::INFINITY;
                } else {
                    self.lz[row] = l[row] - cx;
                    self.uz[row] = u[row] - cx;
                }
            }
            transpose(
                self.czt.as_ref().subcols(0, nr),
                self.cz.as_mut().subrows_mut(r0, nr),
            );
        }
        copy(
            self.tz.as_ref(),
            self.cz.as_mut().subrows_mut(rows.torque, nj),
        );
        if let Some(r0) = rows.joint_limits {
            copy(z.subrows(bnv, nj), self.cz.as_mut().subrows_mut(r0, nj));
        }
        for r in 0..nj {
            let row = rows.torque + r;
            let cx = self.txp[r] - data.nonlinear[bnv + r];
            self.lz[row] = l[row] - cx;
            self.uz[row] = u[row] - cx;
            if let Some(r0) = rows.joint_limits {
                let cx = xp[bnv + r];
                self.lz[r0 + r] = l[r0 + r] - cx;
                self.uz[r0 + r] = u[r0 + r] - cx;
            }
        }
        // Epigraph rows ±T_j Z/τmct,j − Z_t (eq. 2): rows of T Z scaled, minus the row of t.
        if let (Some(r0), Some(tc)) = (rows.load, loads.t_col) {
            let zt_row = ns.z_row(tc);
            for (i, j, inv) in loads.scaled() {
                let tzj = col(&self.tzt, j);
                for (jj, (&a, &e)) in tzj.iter().zip(zt_row).enumerate() {
                    self.cz[(r0 + 2 * i, jj)] = inv * a - e;
                    self.cz[(r0 + 2 * i + 1, jj)] = -inv * a - e;
                }
                let tx = inv * (self.txp[j] - data.nonlinear[bnv + j]);
                for (row, sign) in [(r0 + 2 * i, 1.0), (r0 + 2 * i + 1, -1.0)] {
                    let cx = sign * tx - xp[tc];
                    self.lz[row] = l[row] - cx;
                    self.uz[row] = u[row] - cx;
                }
            }
        }
        Ok(())
    }
}

impl Controller {
    /// Level `k`'s condensed QP over `z`: its tasks `Σ w ‖J (x_p + Z z) − rhs‖²` on top of the
    /// shared part, the rows inherited from higher levels `J Z z = J (x*_{k−1} − x_p)`, and the
    /// condensed inequalities.
    pub(super) fn assemble_condensed_level(&mut self, k: usize) {
        let c = self.condensed.as_mut().expect("condensed controller");
        let (before, rest) = self.levels.split_at_mut(k);
        let level = &mut rest[0];
        let xp = c.ns.xp();
        let (nj, bnv) = (self.program.model.nj(), self.program.model.base_nv());
        let na = &self.data.nonlinear[bnv..bnv + nj];
        let view = |src| RowView::new(src, &self.tasks, &self.loads, &self.tmat, na);
        let mut p = 0;
        for (src, w) in level_rows(&self.program, &self.loads, k) {
            let row = view(src);
            let s = w.max(0.0).sqrt();
            let (ax, _) = row_times_z(&c.ns, &c.tzt, &row, s, xp, col_mut(&mut c.yt, p));
            c.yr[p] = s * (ax - row.b());
            p += 1;
        }
        let qp = &mut level.qp;
        {
            // H = shared + Yᵀ Y (Y = the weighted task rows times Z).
            let yt = c.yt.as_ref().subcols(0, p);
            let mut h = qp.h_mut();
            copy(c.h.as_ref(), h.as_mut());
            gemm_lower(h, yt, yt.transpose(), 1.0);
        }
        {
            let g = qp.g_mut();
            g.copy_from_slice(&c.g);
            gemv_n(g, c.yt.as_ref().subcols(0, p), &c.yr[..p], 1.0);
        }
        if k > 0 {
            let prev = &before[k - 1].x;
            for (i, &src) in level.inherited.iter().enumerate() {
                let row = view(src);
                let (axp, full) = row_times_z(&c.ns, &c.tzt, &row, 1.0, xp, &mut c.jz);
                // A row the hard equalities already fix (a pose task on a foot in contact)
                // leaves only rounding noise: keep it out of the active set.
                let fixed = eliminated(&mut c.jz, full);
                let mut a = qp.a_mut();
                for (j, &v) in c.jz.iter().enumerate() {
                    a[(i, j)] = v;
                }
                let b = row.dot(prev) - axp;
                qp.b_mut()[i] = if fixed { 0.0 } else { b };
            }
        }
        {
            copy(c.cz.as_ref(), qp.c_mut());
        }
        let (l, u) = qp.bounds_mut();
        l.copy_from_slice(&c.lz);
        u.copy_from_slice(&c.uz);
        relax_epigraph(&self.rows, &self.loads, k, l, u);
    }
}

/// Above the minimax term's level the epigraph rows are not constraints yet: `t` is free there.
pub(super) fn relax_epigraph(rows: &RowMap, loads: &Loads, k: usize, l: &mut [f64], u: &mut [f64]) {
    if let Some(r0) = rows.load {
        if !loads.enforced(k) {
            let r = r0..r0 + loads.epigraph_rows();
            l[r.clone()].fill(f64::NEG_INFINITY);
            u[r].fill(f64::INFINITY);
        }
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
        let zv = [0.3, -0.7, 1.1, 0.2, -0.4];
        let mut x = vec![0.0; n];
        ns.expand(&zv, &mut x);
        for i in 0..m {
            let r: f64 = (0..n).map(|j| e[(i, j)] * x[j]).sum();
            assert!((r - rhs[i]).abs() < 1e-12);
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
