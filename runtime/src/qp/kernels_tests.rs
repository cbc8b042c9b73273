//! Both implementations of every kernel, called directly (not through the dispatcher, so both
//! run in one test run whatever `WBC_KERNELS` says): the AVX2 + FMA one (module `avx`, skipped
//! with a note on stderr when the CPU lacks AVX2 or FMA) and the portable one. Each is checked
//! against a plain reference loop, over random shapes (0, 1, sizes around the 4-lane, 8-row and
//! 8 × 6 tile edges, any size up to 40) and views (a leading dimension above the row count,
//! sub-matrix views at an offset, transposed views where the implementation takes them).
//! Storage outside a view is NaN: a kernel that reads it gives NaN, one that writes it is caught
//! by [`Store::outside_untouched`].
//!
//! # Tolerances
//!
//! Every reference value is a sum of at most `k` products (plus an old value and a scaling).
//! Any evaluation order of such a sum in binary64 — blocked or not, fused multiply-add or not —
//! is within `γ_k Σ|terms|` of the exact value, `γ_k = k u / (1 − k u)`, `u = ε / 2` (Higham,
//! *Accuracy and Stability of Numerical Algorithms*, §3.1). Kernel and reference each carry
//! such an error, so they differ by at most `2 γ_k Σ|terms| ≈ k ε Σ|terms|`: [`close`] allows
//! `2 (k + 2) ε Σ|terms|` (the `+ 2`: scaling by `alpha` and adding to the old value, the factor
//! 2: slack over the first-order bound). The bound is on the sum of absolute terms, not on the
//! result, so cancellation is not reported as an error; it is still 10⁴ times below what a wrong
//! index or a dropped term gives on these O(1) data.
//!
//! The factorizations are checked through their backward errors, which obey bounds of the same
//! form (Higham Thm 10.3 for Cholesky, `|L Lᵀ − A| ≤ γ_{n+1} |L| |Lᵀ|`; Thm 8.5 for triangular
//! solves; Thm 19.4 for Householder QR, columnwise `γ̃_{mn} ‖a_j‖`), and the two paths against
//! each other on inputs built to be well conditioned (condition numbers ≤ 5, see each
//! generator): there the forward error is at most the condition number times the backward
//! error, so the allowance is the backward one times 8 (two results, condition ≤ 5, rounded up).

#[cfg(target_arch = "x86_64")]
use super::avx;
use super::portable;
use super::{cpu_has_avx2_fma, forces_portable, kernel_path, SparseRows};
use faer::{Mat, MatMut, MatRef};
use proptest::prelude::*;
use std::io::Write;

/// Which implementation a test calls.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Path {
    Avx2,
    Portable,
}

/// The implementations this CPU runs: always the portable one, the AVX2 one when the CPU has
/// AVX2 and FMA (otherwise says once, on the real stderr so that it shows in the test output,
/// that the AVX2 half is skipped).
fn paths() -> &'static [Path] {
    static NOTE: std::sync::Once = std::sync::Once::new();
    if cpu_has_avx2_fma() {
        &[Path::Avx2, Path::Portable]
    } else {
        NOTE.call_once(|| {
            let _ = writeln!(
                std::io::stderr(),
                "kernels_tests: no AVX2 + FMA on this CPU: the AVX2 half of every kernel test \
                 is SKIPPED (portable half only)"
            );
        });
        &[Path::Portable]
    }
}

/// `kernel(args)` on path `$p`.
macro_rules! on {
    ($p:expr, $f:ident($($arg:expr),* $(,)?)) => {
        match $p {
            Path::Portable => portable::$f($($arg),*),
            // SAFETY: `paths()` yields `Avx2` only on a CPU with AVX2 and FMA; the callers pass
            // views with unit row strides wherever the AVX2 code requires them.
            #[cfg(target_arch = "x86_64")]
            Path::Avx2 => unsafe { avx::$f($($arg),*) },
            #[cfg(not(target_arch = "x86_64"))]
            Path::Avx2 => unreachable!("no AVX2 path on this target"),
        }
    };
}

/// Deterministic uniform numbers (splitmix64): the data of a case from one proptest seed.
struct Rng(u64);

impl Rng {
    fn bits(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// Uniform in `[−1, 1)`.
    fn uni(&mut self) -> f64 {
        (self.bits() >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
    /// Uniform in `0..n`.
    fn below(&mut self, n: usize) -> usize {
        (self.bits() % n as u64) as usize
    }
}

/// `|got − want| ≤ 2 (k + 2) ε · abs` for a sum of `k` products whose absolute terms sum to
/// `abs` (see the module docs); NaN matches NaN.
fn close(got: f64, want: f64, abs: f64, k: usize) -> bool {
    (got.is_nan() && want.is_nan()) || (got - want).abs() <= 2.0 * (k as f64 + 2.0) * EPS * abs
}

const EPS: f64 = f64::EPSILON;

/// Sizes: the edges of the 4-lane vectors, 8-row and 8 × 6 tiles, 16- and 32-row blocks, and
/// anything up to 40.
fn dim() -> impl Strategy<Value = usize> {
    prop_oneof![
        2 => prop::sample::select(vec![
            0usize, 1, 2, 3, 4, 5, 6, 7, 8, 9, 11, 12, 13, 15, 16, 17, 18, 19, 31, 32, 33,
        ]),
        1 => 0usize..=40,
    ]
}

/// How a matrix view sits in its storage.
#[derive(Clone, Copy, Debug)]
struct Lay {
    /// Offset of the view's first row and column in the storage (a sub-matrix view).
    r0: usize,
    c0: usize,
    /// Storage rows below the view (a leading dimension above the row count).
    pad: usize,
    /// The view is the transpose of a column-major block (unit column stride).
    t: bool,
}

/// Layouts; `t` only where the implementation under test takes transposed views.
fn lay(transposable: bool) -> impl Strategy<Value = Lay> {
    (0..3usize, 0..3usize, 0..4usize, any::<bool>()).prop_map(move |(r0, c0, pad, t)| Lay {
        r0,
        c0,
        pad,
        t: t && transposable,
    })
}

/// A `rows × cols` view with layout `lay` in NaN-filled storage.
struct Store {
    buf: Mat<f64>,
    lay: Lay,
    rows: usize,
    cols: usize,
}

impl Store {
    fn new(rows: usize, cols: usize, lay: Lay, mut f: impl FnMut(usize, usize) -> f64) -> Store {
        let (sr, sc) = if lay.t { (cols, rows) } else { (rows, cols) };
        let mut s = Store {
            buf: Mat::from_fn(lay.r0 + sr + lay.pad, lay.c0 + sc + 1, |_, _| f64::NAN),
            lay,
            rows,
            cols,
        };
        let mut v = s.view_mut();
        for j in 0..cols {
            for i in 0..rows {
                v[(i, j)] = f(i, j);
            }
        }
        s
    }
    fn view(&self) -> MatRef<'_, f64> {
        let Lay { r0, c0, t, .. } = self.lay;
        if t {
            self.buf
                .as_ref()
                .submatrix(r0, c0, self.cols, self.rows)
                .transpose()
        } else {
            self.buf.as_ref().submatrix(r0, c0, self.rows, self.cols)
        }
    }
    fn view_mut(&mut self) -> MatMut<'_, f64> {
        let Lay { r0, c0, t, .. } = self.lay;
        let (rows, cols) = (self.rows, self.cols);
        if t {
            self.buf
                .as_mut()
                .submatrix_mut(r0, c0, cols, rows)
                .transpose_mut()
        } else {
            self.buf.as_mut().submatrix_mut(r0, c0, rows, cols)
        }
    }
    /// The storage outside the view still holds its NaNs.
    fn outside_untouched(&self) -> bool {
        let Lay { r0, c0, t, .. } = self.lay;
        let (sr, sc) = if t {
            (self.cols, self.rows)
        } else {
            (self.rows, self.cols)
        };
        (0..self.buf.ncols()).all(|j| {
            (0..self.buf.nrows()).all(|i| {
                let inside = (r0..r0 + sr).contains(&i) && (c0..c0 + sc).contains(&j);
                inside || self.buf[(i, j)].is_nan()
            })
        })
    }
    fn to_mat(&self) -> Mat<f64> {
        self.view().to_owned()
    }
}

/// `cases` per property, or `PROPTEST_CASES` when set (for a longer run).
fn config(cases: u32) -> ProptestConfig {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(cases);
    ProptestConfig {
        cases,
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

proptest! {
    #![proptest_config(config(256))]

    #[test]
    fn dot_axpy_rot_match_reference(n in dim(), extra in 0..3usize, seed in any::<u64>()) {
        let mut g = Rng(seed);
        let a: Vec<f64> = (0..n).map(|_| g.uni()).collect();
        // `b` longer than `a`: both kernels use the common length.
        let b: Vec<f64> = (0..n + extra).map(|_| g.uni()).collect();
        let alpha = 2.0 * g.uni();
        let th = 4.0 * g.uni();
        let (c, s) = (th.cos(), th.sin());
        for &p in paths() {
            let want: f64 = (0..n).map(|i| a[i] * b[i]).sum();
            let abs: f64 = (0..n).map(|i| (a[i] * b[i]).abs()).sum();
            let got = on!(p, dot(&a, &b));
            prop_assert!(close(got, want, abs, n), "{p:?} dot n={n}: {got} vs {want}");

            let mut y = b.clone();
            on!(p, axpy(alpha, &a, &mut y));
            for i in 0..n + extra {
                let (want, abs) = if i < n {
                    (b[i] + alpha * a[i], b[i].abs() + (alpha * a[i]).abs())
                } else {
                    (b[i], 0.0)
                };
                prop_assert!(close(y[i], want, abs, 1), "{p:?} axpy {i}: {} vs {want}", y[i]);
            }

            let (mut x, mut y) = (a.clone(), b[..n].to_vec());
            on!(p, rot(c, s, &mut x, &mut y));
            for i in 0..n {
                let (ax, ay) = ((c * a[i]).abs() + (s * b[i]).abs(), (c * b[i]).abs() + (s * a[i]).abs());
                prop_assert!(close(x[i], c * a[i] + s * b[i], ax, 2), "{p:?} rot x {i}");
                prop_assert!(close(y[i], c * b[i] - s * a[i], ay, 2), "{p:?} rot y {i}");
            }
        }
    }

    #[test]
    fn gemv_matches_reference(
        rows in dim(),
        q in dim(),
        more in 0..3usize,
        short in 0..3usize,
        add in any::<bool>(),
        l in lay(false),
        seed in any::<u64>(),
    ) {
        let mut g = Rng(seed);
        // `M` may have more rows than `y` (gemv_n uses the first `y.len()`).
        let m = Store::new(rows + more, q, l, |_, _| g.uni());
        let m0 = m.to_mat();
        let alpha = 2.0 * g.uni();
        let x: Vec<f64> = (0..q).map(|_| g.uni()).collect();
        let y0: Vec<f64> = (0..rows).map(|_| g.uni()).collect();
        // gemv_t: `x` shorter than the columns (the common length), `y` may use fewer columns.
        let len = (rows + more).saturating_sub(short);
        let xt: Vec<f64> = (0..len).map(|_| g.uni()).collect();
        let used = q.saturating_sub(short);
        let yt0: Vec<f64> = (0..used).map(|_| g.uni()).collect();
        for &p in paths() {
            let mut y = y0.clone();
            on!(p, gemv_n(&mut y, m.view(), &x, alpha));
            for i in 0..rows {
                let want = y0[i] + alpha * (0..q).map(|j| m0[(i, j)] * x[j]).sum::<f64>();
                let abs = y0[i].abs()
                    + alpha.abs() * (0..q).map(|j| (m0[(i, j)] * x[j]).abs()).sum::<f64>();
                prop_assert!(close(y[i], want, abs, q), "{p:?} gemv_n {rows}x{q} row {i}");
            }

            let mut y = yt0.clone();
            on!(p, gemv_t(&mut y, m.view(), &xt, alpha, add));
            for j in 0..used {
                let old = if add { yt0[j] } else { 0.0 };
                let want = old + alpha * (0..len).map(|i| m0[(i, j)] * xt[i]).sum::<f64>();
                let abs = old.abs()
                    + alpha.abs() * (0..len).map(|i| (m0[(i, j)] * xt[i]).abs()).sum::<f64>();
                prop_assert!(close(y[j], want, abs, len), "{p:?} gemv_t {len}x{used} col {j}");
            }
        }
    }

    #[test]
    fn triangular_solves_match_reference(
        n in dim(),
        more in 0..3usize,
        l in lay(false),
        seed in any::<u64>(),
    ) {
        let mut g = Rng(seed);
        // L = D (I + N): |d_i| ∈ [1, 2], off-diagonal entries ≤ 0.5 / n, so ‖N‖∞ ≤ 0.5,
        // ‖L⁻¹‖∞ ≤ 2 and ‖L‖∞ ≤ 2.5 (condition ≤ 5). The strict upper triangle and the rows
        // below the n × n block are NaN: the solves must not read them.
        let scale = 0.5 / n.max(1) as f64;
        let ls = Store::new(n + more, n, l, |i, j| match i.cmp(&j) {
            std::cmp::Ordering::Less => f64::NAN,
            _ if i >= n => f64::NAN,
            std::cmp::Ordering::Equal => g.uni().signum() * (1.5 + 0.5 * g.uni()),
            std::cmp::Ordering::Greater => scale * g.uni(),
        });
        let lm = ls.to_mat();
        let b: Vec<f64> = (0..n).map(|_| g.uni()).collect();
        // Plain substitutions as the references.
        let mut fwd = b.clone();
        for i in 0..n {
            for j in 0..i {
                fwd[i] -= lm[(i, j)] * fwd[j];
            }
            fwd[i] /= lm[(i, i)];
        }
        let mut bwd = b.clone();
        for i in (0..n).rev() {
            for j in i + 1..n {
                bwd[i] -= lm[(j, i)] * bwd[j];
            }
            bwd[i] /= lm[(i, i)];
        }
        let norm = |x: &[f64]| x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for &p in paths() {
            let mut x = b.clone();
            on!(p, trsv_lower(ls.view(), &mut x));
            for i in 0..n {
                // Residual b − L x̂ against γ_n |L| |x̂| (backward stability).
                let r = b[i] - (0..=i).map(|j| lm[(i, j)] * x[j]).sum::<f64>();
                let abs = b[i].abs() + (0..=i).map(|j| (lm[(i, j)] * x[j]).abs()).sum::<f64>();
                prop_assert!(close(r, 0.0, abs, n), "{p:?} trsv_lower n={n} residual {i}: {r}");
                prop_assert!(
                    (x[i] - fwd[i]).abs() <= 8.0 * (n as f64 + 2.0) * EPS * norm(&fwd),
                    "{p:?} trsv_lower n={n} {i}: {} vs {}", x[i], fwd[i]
                );
            }
            let mut x = b.clone();
            on!(p, trsv_lower_t(ls.view(), &mut x));
            for i in 0..n {
                let r = b[i] - (i..n).map(|j| lm[(j, i)] * x[j]).sum::<f64>();
                let abs = b[i].abs() + (i..n).map(|j| (lm[(j, i)] * x[j]).abs()).sum::<f64>();
                prop_assert!(close(r, 0.0, abs, n), "{p:?} trsv_lower_t n={n} residual {i}: {r}");
                prop_assert!(
                    (x[i] - bwd[i]).abs() <= 8.0 * (n as f64 + 2.0) * EPS * norm(&bwd),
                    "{p:?} trsv_lower_t n={n} {i}: {} vs {}", x[i], bwd[i]
                );
            }
        }
    }

    #[test]
    fn gemm_matches_reference(
        m in dim(),
        k in dim(),
        n in dim(),
        mode in 0..3u8,
        (la, lb, lc) in (lay(true), lay(true), lay(true)),
        seed in any::<u64>(),
    ) {
        // mode 0: C += α A B, 1: C = α A B (C's old entries are NaN: must not be read),
        // 2: the lower triangle of a square C += α A B.
        let (lower, over) = (mode == 2, mode == 1);
        let n = if lower { m } else { n };
        let mut g = Rng(seed);
        let alpha = 2.0 * g.uni();
        for &p in paths() {
            // The AVX2 code takes A and C with unit row stride only (B: any strides).
            let avx = p == Path::Avx2;
            let (la, lc) = if avx {
                (Lay { t: false, ..la }, Lay { t: false, ..lc })
            } else {
                (la, lc)
            };
            let a = Store::new(m, k, la, |_, _| g.uni());
            let b = Store::new(k, n, lb, |_, _| g.uni());
            let mut c = Store::new(m, n, lc, |_, _| if over { f64::NAN } else { g.uni() });
            let (a0, b0, c0) = (a.to_mat(), b.to_mat(), c.to_mat());
            on!(p, gemm(c.view_mut(), a.view(), b.view(), alpha, lower, over));
            prop_assert!(c.outside_untouched(), "{p:?} gemm wrote outside C");
            let got = c.to_mat();
            for j in 0..n {
                for i in if lower { j..m } else { 0..m } {
                    let old = if over { 0.0 } else { c0[(i, j)] };
                    let want = old + alpha * (0..k).map(|l| a0[(i, l)] * b0[(l, j)]).sum::<f64>();
                    let abs = old.abs()
                        + alpha.abs() * (0..k).map(|l| (a0[(i, l)] * b0[(l, j)]).abs()).sum::<f64>();
                    prop_assert!(
                        close(got[(i, j)], want, abs, k),
                        "{p:?} gemm {m}x{k}x{n} mode {mode} {la:?} {lb:?} {lc:?} ({i}, {j}): {} vs {want}",
                        got[(i, j)]
                    );
                }
            }
        }
    }

    #[test]
    fn transpose_and_copy_match_reference(
        m in dim(),
        n in dim(),
        (ls, ld) in (lay(true), lay(true)),
        seed in any::<u64>(),
    ) {
        let mut g = Rng(seed);
        for &p in paths() {
            let (ls, ld) = if p == Path::Avx2 {
                (Lay { t: false, ..ls }, Lay { t: false, ..ld })
            } else {
                (ls, ld)
            };
            let src = Store::new(m, n, ls, |_, _| g.uni());
            let mut dst = Store::new(n, m, ld, |_, _| g.uni());
            on!(p, transpose(src.view(), dst.view_mut()));
            prop_assert!(dst.outside_untouched());
            prop_assert!(dst.to_mat() == src.to_mat().transpose().to_owned(), "{p:?} transpose");
        }
        // `copy` has one implementation (unit row strides: column copies, else faer's).
        let src = Store::new(m, n, ls, |_, _| g.uni());
        let mut dst = Store::new(m, n, ld, |_, _| g.uni());
        super::copy(src.view(), dst.view_mut());
        prop_assert!(dst.outside_untouched());
        prop_assert!(dst.to_mat() == src.to_mat(), "copy");
    }

    #[test]
    fn sparse_rows_times_matches_reference(
        rows in dim(),
        k in dim(),
        len in dim(),
        zeros in prop::sample::select(vec![0.0, 0.5, 0.9, 1.0]),
        nan in any::<bool>(),
        (la, lb, lc) in (lay(true), lay(true), lay(true)),
        seed in any::<u64>(),
    ) {
        let mut g = Rng(seed);
        let b0 = Mat::from_fn(len, k, |_, _| g.uni());
        for &p in paths() {
            let avx = p == Path::Avx2;
            let unit = |l: Lay| if avx { Lay { t: false, ..l } } else { l };
            let bt = Store::new(len, k, unit(lb), |i, j| b0[(i, j)]);
            let mut sp = SparseRows::new(rows, k);
            // Three calls on the same lists: a pattern, new values on the same pattern (the
            // lists are refreshed, not rebuilt), then a new pattern (rebuilt).
            let mut pattern = Rng(seed ^ 0x5eed);
            let mut nz: Vec<bool> = (0..rows * k)
                .map(|_| (pattern.uni() + 1.0) / 2.0 >= zeros)
                .collect();
            for round in 0..3 {
                if round == 2 {
                    nz.iter_mut().for_each(|z| *z = pattern.below(2) == 0);
                }
                let a = Store::new(rows, k, unit(la), |i, j| {
                    if nz[i * k + j] { g.uni() } else if g.below(2) == 0 { 0.0 } else { -0.0 }
                });
                let mut a0 = a.to_mat();
                let a = if nan && rows * k > 0 {
                    // NaN counts as a non-zero: its column of the result is NaN.
                    let (i, j) = (g.below(rows), g.below(k));
                    a0[(i, j)] = f64::NAN;
                    Store::new(rows, k, unit(la), |i, j| a0[(i, j)])
                } else {
                    a
                };
                let mut ct = Store::new(len, rows, unit(lc), |_, _| g.uni());
                match p {
                    Path::Portable => portable::sparse_rows_times(ct.view_mut(), a.view(), bt.view()),
                    // SAFETY: AVX2 and FMA checked by `paths()`; unit row strides; `sp` sized
                    // for A.
                    #[cfg(target_arch = "x86_64")]
                    Path::Avx2 => unsafe {
                        avx::sparse_rows_times(ct.view_mut(), a.view(), bt.view(), &mut sp)
                    },
                    #[cfg(not(target_arch = "x86_64"))]
                    Path::Avx2 => unreachable!(),
                }
                prop_assert!(ct.outside_untouched());
                let got = ct.to_mat();
                for i in 0..rows {
                    for r in 0..len {
                        // Exact zeros of A (±0) are skipped, NaN is not.
                        let terms = (0..k).filter(|&j| a0[(i, j)] != 0.0 || a0[(i, j)].is_nan());
                        let want: f64 = terms.clone().map(|j| a0[(i, j)] * b0[(r, j)]).sum();
                        let abs: f64 = terms.map(|j| (a0[(i, j)] * b0[(r, j)]).abs()).sum();
                        prop_assert!(
                            close(got[(r, i)], want, abs, k),
                            "{p:?} sparse {rows}x{k}x{len} round {round} ({r}, {i}): {} vs {want}",
                            got[(r, i)]
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn non_finite_scan_and_row_squares_match_reference(
        m in dim(),
        n in dim(),
        bad in prop::collection::vec((0..3u8, any::<u32>(), any::<u32>()), 0..3),
        l in lay(true),
        huge in any::<bool>(),
        seed in any::<u64>(),
    ) {
        let mut g = Rng(seed);
        // Finite entries up to 1e300 (x · 0 stays 0 for them), then NaN, +∞ or −∞ placed.
        let big = if huge { 1e300 } else { 1.0 };
        let mut m0 = Mat::from_fn(m, n, |_, _| big * g.uni());
        if m * n > 0 {
            for &(kind, i, j) in &bad {
                m0[(i as usize % m, j as usize % n)] = [f64::NAN, f64::INFINITY, -f64::INFINITY][kind as usize];
            }
        }
        let want = (0..n).find(|&j| (0..m).any(|i| !m0[(i, j)].is_finite()));
        let finite = Mat::from_fn(m, n, |_, _| g.uni());
        let out0: Vec<f64> = (0..m + 2).map(|_| g.uni()).collect();
        for &p in paths() {
            let l = if p == Path::Avx2 { Lay { t: false, ..l } } else { l };
            let s = Store::new(m, n, l, |i, j| m0[(i, j)]);
            prop_assert_eq!(on!(p, first_non_finite_col(s.view())), want, "{:?} {}x{}", p, m, n);
            let s = Store::new(m, n, l, |i, j| finite[(i, j)]);
            let mut out = out0.clone();
            on!(p, add_row_squares(s.view(), &mut out));
            for i in 0..m + 2 {
                let (want, abs) = if i < m {
                    let sq: f64 = (0..n).map(|j| finite[(i, j)] * finite[(i, j)]).sum();
                    (out0[i] + sq, out0[i].abs() + sq)
                } else {
                    (out0[i], 0.0)
                };
                prop_assert!(close(out[i], want, abs, n), "{p:?} add_row_squares {m}x{n} row {i}");
            }
        }
    }
}

/// `H = I + E` (`E` symmetric, entries ≤ 0.4 / n, so eigenvalues in [0.6, 1.4], condition ≤ 2.4)
/// above `b` border rows in [−1, 1); the strict upper triangle is NaN (the kernel treats it as
/// scratch and must not read it).
fn cholesky_input(n: usize, b: usize, l: Lay, g: &mut Rng) -> (Store, Mat<f64>) {
    let scale = 0.4 / n.max(1) as f64;
    let mut h = Mat::from_fn(n + b, n, |_, _| 0.0);
    for j in 0..n {
        h[(j, j)] = 1.0 + scale * g.uni();
        for i in j + 1..n {
            h[(i, j)] = scale * g.uni();
            h[(j, i)] = h[(i, j)];
        }
        for i in n..n + b {
            h[(i, j)] = g.uni();
        }
    }
    let s = Store::new(n + b, n, l, |i, j| if i < j { f64::NAN } else { h[(i, j)] });
    (s, h)
}

/// A well-conditioned `rows × cols` (`rows ≥ cols`): `±1` on the diagonal plus entries
/// ≤ 0.3 / √rows · √3 in magnitude (uniform, standard deviation 0.3 / √rows): the noise has
/// spectral norm ≲ 0.3 (1 + √(cols / rows)) ≤ 0.6, so singular values lie in [0.4, 1.6].
fn well_conditioned(rows: usize, cols: usize, g: &mut Rng) -> Mat<f64> {
    let s = 0.3 * 3f64.sqrt() / (rows.max(1) as f64).sqrt();
    Mat::from_fn(rows, cols, |i, j| {
        let d = if i == j { g.uni().signum() } else { 0.0 };
        d + s * g.uni()
    })
}

proptest! {
    #![proptest_config(config(128))]

    #[test]
    fn bordered_cholesky_reconstructs_and_paths_agree(
        n in dim(),
        b in dim(),
        reg in prop::sample::select(vec![0.0, 1e-3, 1.0]),
        l in lay(false),
        seed in any::<u64>(),
    ) {
        let mut g = Rng(seed);
        let (input, h) = cholesky_input(n, b, l, &mut g);
        let mut results = vec![];
        for &p in paths() {
            let mut t = Store::new(n + b, n, l, |i, j| input.view()[(i, j)]);
            let mut lrow = vec![0.0; 4 * n];
            prop_assert_eq!(on!(p, bordered_cholesky(t.view_mut(), n, reg, &mut lrow)), Ok(()));
            prop_assert!(t.outside_untouched());
            let f = t.to_mat();
            let lf = |i: usize, q: usize| if q <= i || i >= n { f[(i, q)] } else { 0.0 };
            for j in 0..n {
                // L Lᵀ = H + reg I on the lower triangle, and X Lᵀ = B for the border rows X.
                for i in j..n + b {
                    let want = h[(i, j)] + if i == j { reg } else { 0.0 };
                    let got: f64 = (0..=j).map(|q| lf(i, q) * lf(j, q)).sum();
                    let abs: f64 = (0..=j).map(|q| (lf(i, q) * lf(j, q)).abs()).sum();
                    prop_assert!(
                        close(got, want, abs, n),
                        "{p:?} cholesky n={n} b={b} ({i}, {j}): {got} vs {want}"
                    );
                }
            }
            results.push(Mat::from_fn(n + b, n, lf));
        }
        if let [x, y] = &results[..] {
            // Condition ≤ 2.4 (see `cholesky_input`): forward errors ≤ 2.4 × backward, for each.
            let max = x.norm_max().max(1.0);
            prop_assert!(
                (x - y).norm_max() <= 8.0 * (n as f64 + 2.0) * EPS * max,
                "cholesky paths differ by {}", (x - y).norm_max()
            );
        }
    }

    #[test]
    fn bordered_cholesky_reports_the_same_pivot(
        n in 1..=40usize,
        b in 0..5usize,
        at in any::<u32>(),
        nan in any::<bool>(),
        seed in any::<u64>(),
    ) {
        let mut g = Rng(seed);
        let l = Lay { r0: 1, c0: 0, pad: 2, t: false };
        let (input, _) = cholesky_input(n, b, l, &mut g);
        let j = at as usize % n;
        for &p in paths() {
            // The leading j × j block stays positive definite; pivot j is −1 + O(0.4²) or NaN.
            let mut t = Store::new(n + b, n, l, |r, c| {
                if (r, c) == (j, j) { if nan { f64::NAN } else { -1.0 } } else { input.view()[(r, c)] }
            });
            let mut lrow = vec![0.0; 4 * n];
            prop_assert_eq!(on!(p, bordered_cholesky(t.view_mut(), n, 0.0, &mut lrow)), Err(j), "{:?}", p);
        }
    }

    #[test]
    fn householder_qr_reconstructs_and_paths_agree(
        m in dim(),
        extra in dim(),
        l in lay(false),
        seed in any::<u64>(),
    ) {
        let n = m + extra;
        let mut g = Rng(seed);
        let a0 = well_conditioned(n, m, &mut g);
        let mut results = vec![];
        for &p in paths() {
            let mut a = Store::new(n, m, l, |i, j| a0[(i, j)]);
            let mut tau = vec![f64::NAN; m];
            prop_assert_eq!(on!(p, householder_qr(a.view_mut(), &mut tau, 1e-10)), Ok(()));
            prop_assert!(a.outside_untouched());
            let f = a.to_mat();
            // Q R = H_0 (H_1 (⋯ H_{m−1} R)), applied to R column by column.
            let mut qr = Mat::from_fn(n, m, |i, j| if i <= j { f[(i, j)] } else { 0.0 });
            for i in (0..m).rev() {
                for j in 0..m {
                    let w = tau[i] * (qr[(i, j)] + (i + 1..n).map(|r| f[(r, i)] * qr[(r, j)]).sum::<f64>());
                    qr[(i, j)] -= w;
                    for r in i + 1..n {
                        qr[(r, j)] -= w * f[(r, i)];
                    }
                }
            }
            for j in 0..m {
                // Columnwise backward error γ̃_{mn} ‖a_j‖ (Higham Thm 19.4), taken as
                // 2 (m + 2) (n + 2) ε ‖a_j‖₂ for the factorization and the reconstruction.
                let norm = (0..n).map(|i| a0[(i, j)] * a0[(i, j)]).sum::<f64>().sqrt();
                let tol = 2.0 * (m as f64 + 2.0) * (n as f64 + 2.0) * EPS * norm;
                for i in 0..n {
                    prop_assert!(
                        (qr[(i, j)] - a0[(i, j)]).abs() <= tol,
                        "{p:?} qr {n}x{m} ({i}, {j}): {} vs {}", qr[(i, j)], a0[(i, j)]
                    );
                }
            }
            results.push((f, tau));
        }
        if let [(fx, tx), (fy, ty)] = &results[..] {
            // Singular values in [0.4, 1.6] (condition ≤ 4): the factors agree to 8 × the
            // backward error. R, the vectors and τ are all O(1).
            let tol = 8.0 * 2.0 * (m as f64 + 2.0) * (n as f64 + 2.0) * EPS;
            prop_assert!((fx - fy).norm_max() <= tol, "qr paths differ by {}", (fx - fy).norm_max());
            for (x, y) in tx.iter().zip(ty) {
                prop_assert!((x - y).abs() <= tol, "tau {x} vs {y}");
            }
        }
    }

    #[test]
    fn householder_qr_reports_the_same_dependent_column(
        m in 2..=40usize,
        extra in 0..10usize,
        at in any::<u32>(),
        nan in any::<bool>(),
        seed in any::<u64>(),
    ) {
        let n = m + extra;
        let mut g = Rng(seed);
        let mut a0 = well_conditioned(n, m, &mut g);
        // Column c: twice column 0 (remaining norm ~ε after step 0), or a NaN entry.
        let c = 1 + at as usize % (m - 1);
        for i in 0..n {
            a0[(i, c)] = if nan && i == n / 2 { f64::NAN } else { 2.0 * a0[(i, 0)] };
        }
        for &p in paths() {
            let mut a = Store::new(n, m, Lay { r0: 2, c0: 1, pad: 1, t: false }, |i, j| a0[(i, j)]);
            let mut tau = vec![0.0; m];
            prop_assert_eq!(on!(p, householder_qr(a.view_mut(), &mut tau, 1e-10)), Err(c), "{:?}", p);
        }
    }

    #[test]
    fn wy_triangle_matches_the_product_of_reflectors(
        m in dim(),
        extra in dim(),
        (lv, lt) in (lay(false), lay(false)),
        seed in any::<u64>(),
    ) {
        let n = m + extra;
        let mut g = Rng(seed);
        // Reflectors of a well-conditioned matrix: |v| ≤ 1, τ ∈ [1, 2].
        let mut f = well_conditioned(n, m, &mut g);
        let mut tau = vec![0.0; m];
        prop_assert_eq!(portable::householder_qr(f.as_mut(), &mut tau, 1e-10), Ok(()));
        let vm = Mat::from_fn(n, m, |i, j| match i.cmp(&j) {
            std::cmp::Ordering::Less => 0.0,
            std::cmp::Ordering::Equal => 1.0,
            std::cmp::Ordering::Greater => f[(i, j)],
        });
        let v = Store::new(n, m, lv, |i, j| vm[(i, j)]);
        // H_0 ⋯ H_{m−1} applied to I from the right: Q ← Q (I − τ_i v_i v_iᵀ).
        let mut q = Mat::from_fn(n, n, |i, j| if i == j { 1.0 } else { 0.0 });
        for i in 0..m {
            for r in 0..n {
                let w = tau[i] * (0..n).map(|c| q[(r, c)] * vm[(c, i)]).sum::<f64>();
                for c in 0..n {
                    q[(r, c)] -= w * vm[(c, i)];
                }
            }
        }
        let mut results = vec![];
        for &p in paths() {
            // The strict lower triangle of T is never read: NaN.
            let mut t = Store::new(m, m, lt, |_, _| f64::NAN);
            let mut y = vec![f64::NAN; m];
            on!(p, wy_triangle(v.view(), &tau, t.view_mut(), &mut y));
            prop_assert!(t.outside_untouched());
            let tm = t.to_mat();
            let tu = |i: usize, j: usize| if i <= j { tm[(i, j)] } else { 0.0 };
            // I − V T Vᵀ against Q, entrywise: both are m products of sums over ≤ n terms, the
            // absolute scale |V| |T| |V|ᵀ (Q itself is orthogonal: entries ≤ 1).
            let vt = Mat::from_fn(n, m, |r, j| (0..m).map(|i| vm[(r, i)] * tu(i, j)).sum::<f64>());
            let avt = Mat::from_fn(n, m, |r, j| (0..m).map(|i| (vm[(r, i)] * tu(i, j)).abs()).sum::<f64>());
            let tol = 2.0 * (m as f64 + 2.0) * (n as f64 + 2.0) * EPS;
            for r in 0..n {
                for c in 0..n {
                    let got = if r == c { 1.0 } else { 0.0 }
                        - (0..m).map(|j| vt[(r, j)] * vm[(c, j)]).sum::<f64>();
                    let abs = 1.0 + (0..m).map(|j| avt[(r, j)] * vm[(c, j)].abs()).sum::<f64>();
                    prop_assert!(
                        (got - q[(r, c)]).abs() <= tol * abs,
                        "{p:?} wy {n}x{m} ({r}, {c}): {got} vs {}", q[(r, c)]
                    );
                }
            }
            results.push(Mat::from_fn(m, m, tu));
        }
        if let [x, y] = &results[..] {
            // Same recurrence on both paths; T's entries are bounded by those of |V|ᵀ|V| and τ
            // (≤ 2): allow 8 × the reconstruction's allowance relative to max |T|.
            let tol = 8.0 * 2.0 * (m as f64 + 2.0) * (n as f64 + 2.0) * EPS * x.norm_max().max(1.0);
            prop_assert!((x - y).norm_max() <= tol, "wy paths differ by {}", (x - y).norm_max());
        }
    }
}

#[test]
fn only_portable_forces_the_portable_path() {
    use std::ffi::OsStr;
    assert!(forces_portable(Some(OsStr::new("portable"))));
    for other in [
        "",
        "avx2",
        "Portable",
        "PORTABLE",
        " portable",
        "auto",
        "scalar",
    ] {
        assert!(!forces_portable(Some(OsStr::new(other))), "{other:?}");
    }
    assert!(!forces_portable(None));
}

/// The dispatcher's choice, against the CPU and `WBC_KERNELS` of this process; printed on the
/// real stderr so that the test output of every run shows the path (CI runs the controller
/// tests once with `WBC_KERNELS=portable` and this test with them).
#[test]
fn kernel_path_reports_the_dispatch() {
    let env = std::env::var_os("WBC_KERNELS");
    let want = if cpu_has_avx2_fma() && !forces_portable(env.as_deref()) {
        "avx2+fma"
    } else {
        "portable"
    };
    let _ = writeln!(
        std::io::stderr(),
        "kernels: {} (WBC_KERNELS={env:?}, AVX2 + FMA on this CPU: {})",
        kernel_path(),
        cpu_has_avx2_fma()
    );
    assert_eq!(kernel_path(), want);
    assert_eq!(crate::kernel_path(), want);
}
