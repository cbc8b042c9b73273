//! The structured elimination of the hard equalities (docs/method.md §5, "structured
//! elimination"): which variables the rows `E x = e` are solved for, and the small dense LU that
//! solves them.
//!
//! The floating-base rows (1.2) are solved for the wrench of the first active contact with six
//! force variables (the anchor; `v̇_b` when there is none), each active contact's rows
//! `J_c v̇ = −J̇_c v` for as many joint accelerations of its own chain (the joints nearest the
//! contact frame), a released contact's rows `w_c = 0` for its force variables. With those `m`
//! pivot columns `S` and the others `F`, `E x = e` reads `E_S x_S + E_F x_F = e`, so `x_F = z`
//! is free and `x_S = E_S⁻¹ (e − E_F z)`: `Z = Π [−E_S⁻¹ E_F; I]`. The anchor keeps `Z`
//! well-conditioned where `v̇_b` pivots do not (docs/method.md §5): a free contact wrench is then
//! an internal force, balanced by the anchor's, instead of a large base acceleration nearly
//! parallel to the other feet's. A foot's rows touch the base and its leg only, so `Z` is the
//! identity but for `m` rows. `E_S` has the arrow pattern of eq. (5.6) (base rows and columns
//! first, then one diagonal block per contact), and [`BlockLu`] factors it by
//! blocks: one `6 × 6` LU per sole and one of the base's Schur complement; when a block is
//! ill-conditioned (a straight knee) or the pattern does not hold, [`SmallLu`] factors `E_S`
//! whole. When `E_S` is ill-conditioned (or a row of `Z_S` has a norm beyond [`Z_MAX`]) with the
//! anchor's pivots, the caller tries `v̇_b`'s; when the structure does not allow pivots at all
//! (a self-contact, a chain shorter than its rows, two contacts on one chain, a released contact
//! with `G w = 0` rows) or `E_S` is ill-conditioned, it keeps the QR basis.

use super::super::Plan;
use crate::controller::state::State;
use crate::program::Program;

/// Condition number (1-norm estimate, rows equilibrated) above which `E_S` is not used: the
/// QR basis is taken instead, so the basis never loses more than about `1e−16 · COND_MAX`.
pub const COND_MAX: f64 = 1e7;

/// The largest norm of a row of `Z_S` a structured basis may have (~1 for unit steps of the
/// free variables, ~10³ for an anchor's wrench per unit base acceleration): beyond it `E_S` is
/// nearly singular though its condition estimate (a lower bound) missed it, as for a point
/// contact pivoting on three wrist joints whose axes pass near the point.
pub const Z_MAX: f64 = 1e6;

/// The pivot columns of the structured elimination, chosen from the contacts' activity.
pub(crate) struct Pivots {
    /// Per contact, the joint velocity columns its motion rows may be solved for, deepest (nearest
    /// the contact frame) last; empty when the contact cannot pivot on joints.
    chains: Vec<Vec<usize>>,
    /// Base velocity columns (`0..6` with a free-flyer root).
    base: usize,
    /// This tick's pivot columns, one per hard equality row.
    pub cols: Vec<usize>,
    /// The contacts' row counts, in row order after the `base` floating-base rows: the diagonal
    /// blocks of `E_S` ([`BlockLu`]).
    pub blocks: Vec<usize>,
    /// Scratch: columns taken.
    used: Vec<bool>,
    /// Whether the last choice solves the floating-base rows for an anchor's wrench.
    pub anchored: bool,
}

impl Pivots {
    /// The candidate chains of `program`'s contacts laid out by `plan`.
    pub fn new(program: &Program, plan: &Plan) -> Pivots {
        let model = &program.model;
        let base = model.base_nv();
        let chains = plan
            .contacts
            .iter()
            .map(|c| {
                if c.other.is_some() || !c.path.is_empty() {
                    return Vec::new();
                }
                let cols = super::super::task::frame_support(model, c.frame);
                cols.into_iter().filter(|&col| col >= base).collect()
            })
            .collect();
        Pivots {
            chains,
            base: if plan.rows.fb > 0 { base } else { 0 },
            cols: Vec::with_capacity(plan.rows.eq),
            blocks: plan.contacts.iter().map(|c| c.motion_rows).collect(),
            used: vec![false; plan.n],
            anchored: false,
        }
    }

    /// Chooses one pivot column per hard equality row, in row order, for the contacts' activity
    /// in `state`, the floating-base rows solved for an anchor's wrench if `anchor` and there is
    /// one ([`Self::anchored`] tells); `false` when the structure allows none (the QR basis is
    /// used then).
    pub fn choose(&mut self, plan: &Plan, state: &State, anchor: bool) -> bool {
        self.cols.clear();
        self.used.fill(false);
        // The floating-base rows are solved for the wrench of the first active wrench contact
        // (the anchor) when there is one, else for v̇_b (see the module docs).
        let anchor = (0..plan.contacts.len())
            .find(|&ci| state.contacts[ci].active && plan.contacts[ci].d == 6)
            .filter(|_| anchor && self.base == 6);
        self.anchored = anchor.is_some();
        match anchor {
            Some(a) => {
                let o = plan.contacts[a].offset;
                self.cols.extend(o..o + 6);
            }
            None => self.cols.extend(0..self.base),
        }
        for (ci, c) in plan.contacts.iter().enumerate() {
            let mr = c.motion_rows;
            if state.contacts[ci].active {
                // The joints nearest the contact: a leg's six for a sole.
                let chain = &self.chains[ci];
                if chain.len() < mr {
                    return false;
                }
                self.cols.extend_from_slice(&chain[chain.len() - mr..]);
            } else if c.d == mr {
                // `w_c = 0`: the forces themselves.
                self.cols.extend(c.offset..c.offset + c.d);
            } else {
                return false;
            }
        }
        for &col in &self.cols {
            if std::mem::replace(&mut self.used[col], true) {
                return false;
            }
        }
        self.cols.len() == plan.rows.eq
    }
}

/// LU with partial pivoting of a small square matrix (`E_S`) after scaling its rows to unit
/// max-norm, with a 1-norm condition estimate. Column-major in one flat buffer (no per-entry
/// bounds checks of a matrix type in the `O(n³)` loops); sized once.
pub(crate) struct SmallLu {
    n: usize,
    /// The matrix (see [`Self::set_col`]), overwritten by `L` (unit, below) and `U`.
    a: Vec<f64>,
    /// Row `i` of the factors is row `perm[i]` of the matrix.
    perm: Vec<usize>,
    /// Row scales `1 / max_j |A_ij|`.
    scale: Vec<f64>,
    /// `‖Â‖₁` of the scaled matrix.
    norm: f64,
    /// Scratch.
    w: Vec<f64>,
    w2: Vec<f64>,
}

impl SmallLu {
    /// Storage for `n × n`.
    pub fn new(n: usize) -> SmallLu {
        SmallLu {
            n,
            a: vec![0.0; n * n],
            perm: vec![0; n],
            scale: vec![0.0; n],
            norm: 0.0,
            w: vec![0.0; n],
            w2: vec![0.0; n],
        }
    }

    /// Sets column `j` of the matrix to be factored.
    pub fn set_col(&mut self, j: usize, src: &[f64]) {
        let n = self.n;
        self.a[j * n..(j + 1) * n].copy_from_slice(src);
    }

    /// Factors the matrix set by [`Self::set_col`]; `false` when a row is zero or a pivot
    /// vanishes.
    pub fn factor(&mut self) -> bool {
        let n = self.n;
        let a = &mut self.a;
        self.scale.fill(0.0);
        for c in a.chunks_exact(n) {
            for (s, v) in self.scale.iter_mut().zip(c) {
                *s = s.max(v.abs());
            }
        }
        for s in &mut self.scale {
            if *s == 0.0 || !s.is_finite() {
                return false;
            }
            *s = 1.0 / *s;
        }
        self.norm = 0.0;
        for c in a.chunks_exact_mut(n) {
            let mut s1 = 0.0;
            for (v, s) in c.iter_mut().zip(&self.scale) {
                *v *= s;
                s1 += v.abs();
            }
            self.norm = self.norm.max(s1);
        }
        for (i, p) in self.perm.iter_mut().enumerate() {
            *p = i;
        }
        for k in 0..n {
            let ck = &a[k * n..(k + 1) * n];
            let (mut p, mut best) = (k, 0.0);
            for (i, v) in ck.iter().enumerate().skip(k) {
                if v.abs() > best {
                    (p, best) = (i, v.abs());
                }
            }
            if best < 1e-14 {
                return false;
            }
            if p != k {
                self.perm.swap(p, k);
                for c in a.chunks_exact_mut(n) {
                    c.swap(p, k);
                }
            }
            let (left, right) = a.split_at_mut((k + 1) * n);
            let ck = &mut left[k * n..];
            let inv = 1.0 / ck[k];
            for v in &mut ck[k + 1..] {
                *v *= inv;
            }
            let lk = &ck[k + 1..];
            for c in right.chunks_exact_mut(n) {
                let ukj = c[k];
                if ukj != 0.0 {
                    for (v, l) in c[k + 1..].iter_mut().zip(lk) {
                        *v -= l * ukj;
                    }
                }
            }
        }
        true
    }

    /// `b ← A⁻¹ b` (the unscaled matrix).
    pub fn solve(&mut self, b: &mut [f64]) {
        for (w, &p) in self.w.iter_mut().zip(&self.perm) {
            *w = b[p] * self.scale[p];
        }
        self.solve_scaled();
        b.copy_from_slice(&self.w);
    }

    /// `A⁻¹ e_i` into `out`.
    pub fn solve_unit(&mut self, i: usize, out: &mut [f64]) {
        for (w, &p) in self.w.iter_mut().zip(&self.perm) {
            *w = if p == i { self.scale[i] } else { 0.0 };
        }
        self.solve_scaled();
        out.copy_from_slice(&self.w);
    }

    /// `w ← U⁻¹ L⁻¹ w` (the permuted, scaled right-hand side in `w`).
    fn solve_scaled(&mut self) {
        let n = self.n;
        let w = &mut self.w;
        for (j, c) in self.a.chunks_exact(n).enumerate() {
            let wj = w[j];
            if wj != 0.0 {
                for (v, l) in w[j + 1..].iter_mut().zip(&c[j + 1..]) {
                    *v -= l * wj;
                }
            }
        }
        for (j, c) in self.a.chunks_exact(n).enumerate().rev() {
            w[j] /= c[j];
            let wj = w[j];
            for (v, u) in w[..j].iter_mut().zip(&c[..j]) {
                *v -= u * wj;
            }
        }
    }

    /// Estimate of the 1-norm condition number of the row-equilibrated matrix `Â = P D A = L U`
    /// (Hager's estimator, one refinement step: a lower bound, tight in practice).
    pub fn condition(&mut self) -> f64 {
        let n = self.n;
        // y = Â⁻¹ (1/n), ξ = sign(y), t = Â⁻ᵀ ξ; a better vector e_j where |t_j| is largest.
        self.w.fill(1.0 / n as f64);
        self.solve_scaled();
        let est1: f64 = self.w.iter().map(|v| v.abs()).sum();
        for (s, w) in self.w2.iter_mut().zip(&self.w) {
            *s = if *w >= 0.0 { 1.0 } else { -1.0 };
        }
        self.solve_scaled_t();
        let (mut j, mut best) = (0, 0.0);
        for (i, v) in self.w2.iter().enumerate() {
            if v.abs() > best {
                (j, best) = (i, v.abs());
            }
        }
        self.w.fill(0.0);
        self.w[j] = 1.0;
        self.solve_scaled();
        let est2: f64 = self.w.iter().map(|v| v.abs()).sum();
        self.norm * est1.max(est2)
    }

    /// `w2 ← L⁻ᵀ U⁻ᵀ w2`.
    fn solve_scaled_t(&mut self) {
        let n = self.n;
        let w = &mut self.w2;
        for (j, c) in self.a.chunks_exact(n).enumerate() {
            let s: f64 = c[..j].iter().zip(&w[..j]).map(|(u, v)| u * v).sum();
            w[j] = (w[j] - s) / c[j];
        }
        for (j, c) in self.a.chunks_exact(n).enumerate().rev() {
            let s: f64 = c[j + 1..].iter().zip(&w[j + 1..]).map(|(l, v)| l * v).sum();
            w[j] -= s;
        }
    }
}

/// A `6 × 6` LU with partial pivoting after row equilibration, with a 1-norm condition
/// estimate: [`SmallLu`] at a size fixed at compile time, so that its loops unroll (a sole's
/// block and the base's Schur complement in [`BlockLu`]).
#[derive(Clone, Copy, Default)]
struct Lu6 {
    /// Columns of `L` (unit, below) and `U`.
    a: [[f64; 6]; 6],
    /// Row `i` of the factors is row `perm[i]` of the matrix.
    perm: [usize; 6],
    /// Row scales `1 / max_j |A_ij|`.
    scale: [f64; 6],
    /// `‖Â‖₁` of the scaled matrix.
    norm: f64,
}

impl Lu6 {
    /// Factors the matrix of columns `a`; `false` when a row is zero or a pivot vanishes.
    fn factor(&mut self, mut a: [[f64; 6]; 6]) -> bool {
        let mut s = [0.0_f64; 6];
        for c in &a {
            for i in 0..6 {
                s[i] = s[i].max(c[i].abs());
            }
        }
        for v in &mut s {
            if *v == 0.0 || !v.is_finite() {
                return false;
            }
            *v = 1.0 / *v;
        }
        self.norm = 0.0;
        for c in &mut a {
            let mut s1 = 0.0;
            for i in 0..6 {
                c[i] *= s[i];
                s1 += c[i].abs();
            }
            self.norm = self.norm.max(s1);
        }
        self.scale = s;
        self.perm = [0, 1, 2, 3, 4, 5];
        for k in 0..6 {
            let (mut p, mut best) = (k, 0.0);
            for i in k..6 {
                if a[k][i].abs() > best {
                    (p, best) = (i, a[k][i].abs());
                }
            }
            if best < 1e-14 {
                return false;
            }
            if p != k {
                self.perm.swap(p, k);
                for c in &mut a {
                    c.swap(p, k);
                }
            }
            let inv = 1.0 / a[k][k];
            for i in k + 1..6 {
                a[k][i] *= inv;
            }
            let lk = a[k];
            for c in &mut a[k + 1..] {
                let u = c[k];
                for i in k + 1..6 {
                    c[i] -= lk[i] * u;
                }
            }
        }
        self.a = a;
        true
    }

    /// `w ← U⁻¹ L⁻¹ w`.
    fn solve_scaled(&self, w: &mut [f64; 6]) {
        let a = &self.a;
        for j in 0..6 {
            for i in j + 1..6 {
                w[i] -= a[j][i] * w[j];
            }
        }
        for j in (0..6).rev() {
            w[j] /= a[j][j];
            for i in 0..j {
                w[i] -= a[j][i] * w[j];
            }
        }
    }

    /// `w ← L⁻ᵀ U⁻ᵀ w`.
    fn solve_scaled_t(&self, w: &mut [f64; 6]) {
        let a = &self.a;
        for j in 0..6 {
            let mut s = w[j];
            for i in 0..j {
                s -= a[j][i] * w[i];
            }
            w[j] = s / a[j][j];
        }
        for j in (0..6).rev() {
            for i in j + 1..6 {
                w[j] -= a[j][i] * w[i];
            }
        }
    }

    /// `b ← A⁻¹ b` (the unscaled matrix; `b` of length 6).
    fn solve(&self, b: &mut [f64]) {
        let mut w = [0.0; 6];
        for i in 0..6 {
            let p = self.perm[i];
            w[i] = b[p] * self.scale[p];
        }
        self.solve_scaled(&mut w);
        b[..6].copy_from_slice(&w);
    }

    /// The estimate of [`SmallLu::condition`].
    fn condition(&self) -> f64 {
        let mut w = [1.0 / 6.0; 6];
        self.solve_scaled(&mut w);
        let est1: f64 = w.iter().map(|v| v.abs()).sum();
        let mut t = w.map(|v| if v >= 0.0 { 1.0 } else { -1.0 });
        self.solve_scaled_t(&mut t);
        let (mut j, mut best) = (0, 0.0);
        for (i, v) in t.iter().enumerate() {
            if v.abs() > best {
                (j, best) = (i, v.abs());
            }
        }
        let mut e = [0.0; 6];
        e[j] = 1.0;
        self.solve_scaled(&mut e);
        let est2: f64 = e.iter().map(|v| v.abs()).sum();
        self.norm * est1.max(est2)
    }
}

/// The columns of `A⁻¹` from its LU.
fn unit_inverse(lu: &Lu6) -> [[f64; 6]; 6] {
    let mut inv = [[0.0; 6]; 6];
    for (j, c) in inv.iter_mut().enumerate() {
        c[j] = 1.0;
        lu.solve(c);
    }
    inv
}

/// `E_S` factored by its block structure (docs/method.md eq. (5.6)): with the floating-base rows
/// and pivots first and then one diagonal block per contact,
///
/// ```text
/// E_S = [E_bb E_b1 … E_bk; E_1b E_11 0 …; …; E_kb 0 … E_kk]
/// ```
///
/// (a foot's rows touch the base and its own leg only; a released contact's rows `w_c = 0` its
/// own forces only). Each `E_ii` gets a `6 × 6` LU, the base the LU of the Schur complement
/// `S = E_bb − Σ E_bi E_ii⁻¹ E_ib` (`6 × 6`): a solve is one `6 × 6` solve per block and one for
/// the base, instead of the `m × m` LU's `O(m²)` (`m = 18` for two feet, `O(m³)` to factor).
/// Only for `6`-row contacts (soles) and a free-flyer base (or none).
pub(crate) struct BlockLu {
    /// Order `m` of `E_S` and the size `nb` of the base block (0 or 6).
    m: usize,
    nb: usize,
    /// One LU per contact block (rows `nb + 6i..nb + 6i + 6`).
    lu: Vec<Lu6>,
    /// The base's Schur complement, factored.
    schur: Lu6,
    /// `E_S` as set (column-major `m × m`).
    es: Vec<f64>,
    /// Per contact block, `W_i = E_ii⁻¹ E_ib` (its columns), and whether it is zero (`E_ib = 0`:
    /// the floating-base rows solved for a contact's wrench, which its own rows do not touch).
    w: Vec<[[f64; 6]; 6]>,
    w_zero: Vec<bool>,
    /// The columns of `E_ii⁻¹` per contact block and of `S⁻¹`: a unit solve is then products
    /// of `6 × 6` blocks ([`Self::solve_unit`]).
    inv: Vec<[[f64; 6]; 6]>,
    sinv: [[f64; 6]; 6],
}

impl BlockLu {
    /// Storage for `nb` base rows followed by contact blocks of the sizes `blocks`; `None`
    /// unless `nb` is 0 or 6 and every block has 6 rows.
    pub fn new(nb: usize, blocks: &[usize]) -> Option<BlockLu> {
        if !(nb == 0 || nb == 6) || blocks.iter().any(|&b| b != 6) {
            return None;
        }
        let m = nb + 6 * blocks.len();
        Some(BlockLu {
            m,
            nb,
            lu: vec![Lu6::default(); blocks.len()],
            schur: Lu6::default(),
            es: vec![0.0; m * m],
            w: vec![[[0.0; 6]; 6]; blocks.len()],
            w_zero: vec![true; blocks.len()],
            inv: vec![[[0.0; 6]; 6]; blocks.len()],
            sinv: [[0.0; 6]; 6],
        })
    }

    /// Sets column `j` of `E_S`.
    pub fn set_col(&mut self, j: usize, src: &[f64]) {
        let m = self.m;
        self.es[j * m..(j + 1) * m].copy_from_slice(src);
    }

    /// Column `j` of `E_S` as set (for the dense fallback).
    pub fn col(&self, j: usize) -> &[f64] {
        &self.es[j * self.m..(j + 1) * self.m]
    }

    /// Rows `r0..r0 + 6` of column `c` of `E_S`.
    #[inline(always)]
    fn get6(&self, c: usize, r0: usize) -> [f64; 6] {
        let o = c * self.m + r0;
        self.es[o..o + 6].try_into().expect("six rows")
    }

    /// Factors `E_S` by blocks; `false` when `E_S` has non-zeros outside the arrow pattern, or a
    /// diagonal block or the Schur complement is singular or its condition estimate exceeds
    /// [`COND_MAX`] (a straight knee makes its leg's block singular while `E_S` may be regular:
    /// the caller then factors `E_S` whole).
    pub fn factor(&mut self) -> bool {
        let (m, nb, k) = (self.m, self.nb, self.lu.len());
        // The arrow pattern: block i's rows vanish on block j's columns (i ≠ j).
        for i in 0..k {
            for j in (0..k).filter(|&j| j != i) {
                for c in nb + 6 * j..nb + 6 * j + 6 {
                    if self.get6(c, nb + 6 * i).iter().any(|&v| v != 0.0) {
                        return false;
                    }
                }
            }
        }
        for i in 0..k {
            let r0 = nb + 6 * i;
            let mut a = [[0.0; 6]; 6];
            for (j, c) in a.iter_mut().enumerate() {
                *c = self.get6(r0 + j, r0);
            }
            let mut lu = Lu6::default();
            if !lu.factor(a) || lu.condition() > COND_MAX {
                return false;
            }
            // W_i = E_ii⁻¹ E_ib, column by column.
            self.w_zero[i] = true;
            for c in 0..nb {
                let mut wc = self.get6(c, r0);
                if wc.iter().any(|&v| v != 0.0) {
                    lu.solve(&mut wc);
                    self.w_zero[i] = false;
                }
                self.w[i][c] = wc;
            }
            self.inv[i] = unit_inverse(&lu);
            self.lu[i] = lu;
        }
        if nb == 0 {
            return true;
        }
        // S = E_bb − Σ_i E_bi W_i.
        let mut s = [[0.0; 6]; 6];
        for (c, sc) in s.iter_mut().enumerate() {
            *sc = self.get6(c, 0);
            for i in 0..k {
                for j in 0..6 {
                    let e = self.get6(nb + 6 * i + j, 0);
                    let wjc = self.w[i][c][j];
                    for r in 0..6 {
                        sc[r] -= e[r] * wjc;
                    }
                }
            }
        }
        debug_assert_eq!(m, nb + 6 * k);
        if !self.schur.factor(s) || self.schur.condition() > COND_MAX {
            return false;
        }
        self.sinv = unit_inverse(&self.schur);
        true
    }

    /// `E_S⁻¹ e_i` into `out` from the blocks' inverses: for a base row `x_b = S⁻¹ e_i`; for row
    /// `j` of contact block `c`, `y = E_cc⁻¹ e_j`, `x_b = −S⁻¹ E_bc y`; then `x_l = δ_lc y −
    /// W_l x_b` per contact block `l`.
    pub fn solve_unit(&self, i: usize, out: &mut [f64]) {
        let nb = self.nb;
        out.fill(0.0);
        let mut xb = [0.0; 6];
        if i < nb {
            xb = self.sinv[i];
        } else {
            let (c, j) = ((i - nb) / 6, (i - nb) % 6);
            let y = self.inv[c][j];
            out[nb + 6 * c..nb + 6 * c + 6].copy_from_slice(&y);
            if nb == 0 {
                return;
            }
            // E_bc y, then −S⁻¹ of it.
            let mut t = [0.0; 6];
            for (jj, &yj) in y.iter().enumerate() {
                let e = self.get6(nb + 6 * c + jj, 0);
                for r in 0..6 {
                    t[r] += e[r] * yj;
                }
            }
            for (k, &tk) in t.iter().enumerate() {
                for r in 0..6 {
                    xb[r] -= self.sinv[k][r] * tk;
                }
            }
        }
        out[..nb].copy_from_slice(&xb[..nb]);
        for (l, w) in self.w.iter().enumerate() {
            if self.w_zero[l] {
                continue;
            }
            let dst = &mut out[nb + 6 * l..nb + 6 * l + 6];
            for (k, wk) in w.iter().enumerate() {
                for r in 0..6 {
                    dst[r] -= wk[r] * xb[k];
                }
            }
        }
    }

    /// `b ← E_S⁻¹ b`: `y_i = E_ii⁻¹ b_i`, `x_b = S⁻¹ (b_b − Σ E_bi y_i)`, `x_i = y_i − W_i x_b`.
    /// Zero blocks of `b` and zero `W_i` are skipped (a unit right-hand side touches one block).
    pub fn solve(&self, b: &mut [f64]) {
        let nb = self.nb;
        let nonzero = |v: &[f64]| v.iter().any(|&x| x != 0.0);
        for (i, lu) in self.lu.iter().enumerate() {
            let bi = &mut b[nb + 6 * i..nb + 6 * i + 6];
            if nonzero(bi) {
                lu.solve(bi);
            }
        }
        if nb == 0 {
            return;
        }
        let (bb, bc) = b.split_at_mut(nb);
        for (j, &y) in bc.iter().enumerate() {
            if y != 0.0 {
                let e = self.get6(nb + j, 0);
                for r in 0..6 {
                    bb[r] -= e[r] * y;
                }
            }
        }
        if !nonzero(bb) {
            return;
        }
        self.schur.solve(bb);
        for (i, w) in self.w.iter().enumerate() {
            if self.w_zero[i] {
                continue;
            }
            let bi = &mut bc[6 * i..6 * i + 6];
            for (c, wc) in w.iter().enumerate() {
                for r in 0..6 {
                    bi[r] -= wc[r] * bb[c];
                }
            }
        }
    }
}

/// `E_S` factored: by its blocks ([`BlockLu`]) when its pattern allows and the blocks are
/// well-conditioned, else whole ([`SmallLu`]).
pub(crate) struct PivotLu {
    block: Option<BlockLu>,
    dense: SmallLu,
    /// Whether the last factorisation is the block one.
    blocked: bool,
}

impl PivotLu {
    /// Storage for `m × m`, with the block structure `nb` base rows then contact blocks of the
    /// sizes `blocks` when known.
    pub fn new(m: usize, blocks: Option<(usize, &[usize])>) -> PivotLu {
        PivotLu {
            block: blocks
                .filter(|(nb, b)| nb + b.iter().sum::<usize>() == m)
                .and_then(|(nb, b)| BlockLu::new(nb, b)),
            dense: SmallLu::new(m),
            blocked: false,
        }
    }

    /// Factors the `m × m` matrix whose column `j` is `col(j)`; `false` when it is singular or
    /// its condition estimate exceeds [`COND_MAX`].
    pub fn factor<'a>(&mut self, m: usize, col: impl Fn(usize) -> &'a [f64]) -> bool {
        self.blocked = match &mut self.block {
            Some(b) => {
                for j in 0..m {
                    b.set_col(j, col(j));
                }
                b.factor()
            }
            None => false,
        };
        if self.blocked {
            return true;
        }
        for j in 0..m {
            match &self.block {
                Some(b) => self.dense.set_col(j, b.col(j)),
                None => self.dense.set_col(j, col(j)),
            }
        }
        self.dense.factor() && self.dense.condition() <= COND_MAX
    }

    /// Whether the last factorisation is the block one.
    #[cfg(test)]
    pub fn blocked(&self) -> bool {
        self.blocked
    }

    /// `b ← E_S⁻¹ b`.
    pub fn solve(&mut self, b: &mut [f64]) {
        match &mut self.block {
            Some(lu) if self.blocked => lu.solve(b),
            _ => self.dense.solve(b),
        }
    }

    /// With the block factorisation of the last [`Self::factor`]: the base rows `nb` and, per
    /// contact block, whether `W_i = 0` — its rows of `E_S⁻¹` are then zero outside its own
    /// six columns (`x_i = E_ii⁻¹ b_i`, eq. (5.6)), exactly (the unit solves skip `W_i`).
    pub fn decoupled(&self) -> Option<(usize, &[bool])> {
        match &self.block {
            Some(b) if self.blocked => Some((b.nb, &b.w_zero)),
            _ => None,
        }
    }

    /// `E_S⁻¹ e_i` into `out`.
    pub fn solve_unit(&mut self, i: usize, out: &mut [f64]) {
        match &mut self.block {
            Some(lu) if self.blocked => lu.solve_unit(i, out),
            _ => self.dense.solve_unit(i, out),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::Mat;

    #[test]
    fn lu_solves_and_estimates_the_condition() {
        let n = 5;
        let a = Mat::from_fn(n, n, |i, j| {
            ((i * 3 + j * 7) % 11) as f64 - 5.0 + 10.0 * f64::from(u8::from(i == j))
        });
        let mut lu = SmallLu::new(n);
        let set = |lu: &mut SmallLu, m: &Mat<f64>| {
            for j in 0..n {
                let c: Vec<f64> = (0..n).map(|i| m[(i, j)]).collect();
                lu.set_col(j, &c);
            }
        };
        set(&mut lu, &a);
        assert!(lu.factor());
        let x0 = [1.0, -2.0, 0.5, 3.0, -1.5];
        let mut b: Vec<f64> = (0..n)
            .map(|i| (0..n).map(|j| a[(i, j)] * x0[j]).sum())
            .collect();
        lu.solve(&mut b);
        for i in 0..n {
            assert!((b[i] - x0[i]).abs() < 1e-12);
        }
        let mut e = vec![0.0; n];
        lu.solve_unit(2, &mut e);
        for i in 0..n {
            let r: f64 = (0..n).map(|j| a[(i, j)] * e[j]).sum();
            assert!((r - f64::from(u8::from(i == 2))).abs() < 1e-12);
        }
        let c = lu.condition();
        assert!((1.0..1e3).contains(&c), "{c}");
        // A nearly singular matrix is flagged.
        let mut s = a.clone();
        for j in 0..n {
            s[(4, j)] = s[(0, j)] + 1e-10 * s[(1, j)];
        }
        set(&mut lu, &s);
        assert!(!lu.factor() || lu.condition() > COND_MAX);
    }
    #[test]
    fn block_lu_solves_the_arrow_pattern_like_the_dense_lu() {
        // 6 base rows and two 6-row contact blocks, the contacts' rows zero on each other's
        // columns.
        let m = 18;
        let a = Mat::from_fn(m, m, |i, j| {
            let (bi, bj) = (i / 6, j / 6);
            if bi > 0 && bj > 0 && bi != bj {
                0.0
            } else {
                ((i * 5 + j * 11) % 13) as f64 - 6.0 + 20.0 * f64::from(u8::from(i == j))
            }
        });
        let cols: Vec<Vec<f64>> = (0..m)
            .map(|j| (0..m).map(|i| a[(i, j)]).collect())
            .collect();
        let mut lu = PivotLu::new(m, Some((6, &[6, 6])));
        assert!(lu.factor(m, |j| &cols[j]));
        assert!(lu.blocked());
        let mut dense = PivotLu::new(m, None);
        assert!(dense.factor(m, |j| &cols[j]));
        assert!(!dense.blocked());
        let b: Vec<f64> = (0..m).map(|i| (i as f64 * 0.7).sin()).collect();
        let (mut x, mut y) = (b.clone(), b.clone());
        lu.solve(&mut x);
        dense.solve(&mut y);
        for i in 0..m {
            let r: f64 = (0..m).map(|j| a[(i, j)] * x[j]).sum();
            assert!((r - b[i]).abs() < 1e-12, "row {i}: {r} vs {}", b[i]);
            assert!((x[i] - y[i]).abs() < 1e-12);
        }
        // A base row and a row of each contact block.
        for u in [3, 9, 15] {
            lu.solve_unit(u, &mut x);
            dense.solve_unit(u, &mut y);
            for i in 0..m {
                assert!((x[i] - y[i]).abs() < 1e-12, "e_{u}: {} vs {}", x[i], y[i]);
            }
        }
        // A non-zero outside the pattern: the dense LU takes over.
        let mut c2 = cols.clone();
        c2[7][13] = 0.5;
        assert!(lu.factor(m, |j| &c2[j]));
        assert!(!lu.blocked());
    }
}
