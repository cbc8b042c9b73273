//! The structured elimination of the hard equalities (docs/method.md §5, "structured
//! elimination"): which variables the rows `E x = e` are solved for, and the small dense LU that
//! solves them.
//!
//! The floating-base rows (1.2) are solved for the base accelerations `v̇_b`, each active
//! contact's rows `J_c v̇ = −J̇_c v` for as many joint accelerations of its own chain (the joints
//! nearest the contact frame), a released contact's rows `w_c = 0` for its force variables. With
//! those `m` pivot columns `S` and the others `F`, `E x = e` reads `E_S x_S + E_F x_F = e`, so
//! `x_F = z` is free and `x_S = E_S⁻¹ (e − E_F z)`: `Z = Π [−E_S⁻¹ E_F; I]`. A foot's rows touch
//! the base and its leg only, so `E_F` is zero outside the floating-base rows and `Z` is the
//! identity but for `m` rows of rank ≤ 6. When the structure does not allow it (a self-contact,
//! a chain shorter than its rows, two contacts on one chain, a released contact with `G w = 0`
//! rows) or `E_S` is ill-conditioned (a straight knee), the caller keeps the QR basis.

use super::super::Plan;
use crate::controller::state::State;
use crate::program::Program;

/// Condition number (1-norm estimate, rows equilibrated) above which `E_S` is not used: the
/// QR basis is taken instead, so the basis never loses more than about `1e−16 · COND_MAX`.
pub const COND_MAX: f64 = 1e7;

/// The pivot columns of the structured elimination, chosen from the contacts' activity.
pub(crate) struct Pivots {
    /// Per contact, the joint velocity columns its motion rows may be solved for, deepest (nearest
    /// the contact frame) last; empty when the contact cannot pivot on joints.
    chains: Vec<Vec<usize>>,
    /// Base velocity columns (`0..6` with a free-flyer root).
    base: usize,
    /// This tick's pivot columns, one per hard equality row.
    pub cols: Vec<usize>,
    /// Scratch: columns taken.
    used: Vec<bool>,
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
            used: vec![false; plan.n],
        }
    }

    /// Chooses one pivot column per hard equality row, in row order, for the contacts' activity
    /// in `state`; `false` when the structure allows none (the QR basis is used then).
    pub fn choose(&mut self, plan: &Plan, state: &State) -> bool {
        self.cols.clear();
        self.used.fill(false);
        self.cols.extend(0..self.base);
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
}
