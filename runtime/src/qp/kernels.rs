//! Small dense kernels over column-major faer storage, dispatched at run time to AVX2 + FMA
//! code where the CPU has it (the crate is built for baseline x86-64, so plain loops would run
//! as SSE2 without FMA).
//!
//! Why not faer's own routines at these sizes (n ≈ 60): its Cholesky and multi-right-hand-side
//! triangular solves hand blocks above 16³ to a gemm that allocates a 4 MiB per-thread packing
//! buffer on first use (so a solve on a fresh thread would allocate), and its per-call dispatch
//! dominates at this size (a 62 × 62 triangular solve of one vector took ~2.5 µs, against
//! ~0.2 µs here). Every kernel here is allocation-free.
//!
//! # Two implementations, one decision per process
//!
//! Every kernel has an AVX2 + FMA implementation (module `avx`, x86-64 only) and a portable one
//! (module `portable`, plain scalar code that the compiler may vectorise; the only one on ARM and
//! other targets). The choice is made once, on the first kernel call of the process (or the first
//! [`kernel_path`] call), and cached in a static, so a kernel call costs one relaxed load:
//!
//! * the AVX2 path when the CPU has AVX2 and FMA (`is_x86_feature_detected!`), unless
//! * the environment variable `WBC_KERNELS` is exactly `portable`: then the portable path, on
//!   any CPU, without a rebuild (to run the code an ARM robot computer runs on an x86 machine,
//!   or to compare the two). Any other value, and an unset variable, select the default;
//!   unknown values are ignored silently. Changing the variable after the first kernel call has
//!   no effect on the running process.
//!
//! Reading the variable allocates once (the first kernel call of the process, normally during the
//! first control tick, before any allocation-free steady state). [`kernel_path`] reports the
//! choice. A kernel whose AVX2 implementation needs unit row strides also falls back to the
//! portable one, per call, for other views.
//!
//! Both implementations compute the same quantity; they differ only in rounding (summation
//! order, fused or separate multiply-add, blocking). The unit tests in `kernels_tests.rs` call
//! both directly (whatever the variable says) and check each against a plain reference.

use faer::{MatMut, MatRef};
use std::sync::atomic::{AtomicU8, Ordering};

/// Multiply-add flavour: fused where the CPU has FMA, plain otherwise.
trait Arith {
    fn madd(a: f64, b: f64, c: f64) -> f64;
}

/// Fused multiply-add (only used inside `avx2,fma` functions).
#[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
struct Fma;
impl Arith for Fma {
    #[inline(always)]
    fn madd(a: f64, b: f64, c: f64) -> f64 {
        a.mul_add(b, c)
    }
}

/// Separate multiply and add (portable).
struct Plain;
impl Arith for Plain {
    #[inline(always)]
    fn madd(a: f64, b: f64, c: f64) -> f64 {
        a * b + c
    }
}

/// The environment variable that selects the kernels (`portable` forces the portable path).
const KERNELS_ENV: &str = "WBC_KERNELS";

/// [`PATH`] before the first decision.
const UNDECIDED: u8 = 0;
/// [`PATH`]: the AVX2 + FMA kernels.
const AVX2: u8 = 1;
/// [`PATH`]: the portable kernels.
const PORTABLE: u8 = 2;

/// The cached choice of implementation (one of the three constants above).
static PATH: AtomicU8 = AtomicU8::new(UNDECIDED);

/// Whether the CPU runs the AVX2 + FMA kernels.
#[inline]
fn cpu_has_avx2_fma() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Whether a value of `WBC_KERNELS` forces the portable kernels (only `portable` does).
fn forces_portable(value: Option<&std::ffi::OsStr>) -> bool {
    value.is_some_and(|v| v == "portable")
}

/// The first call: detects the CPU, reads `WBC_KERNELS` (only when AVX2 + FMA are there to be
/// refused) and caches the choice. Concurrent first calls decide the same and store the same.
#[cold]
#[inline(never)]
fn decide() -> bool {
    let avx2 = cpu_has_avx2_fma() && !forces_portable(std::env::var_os(KERNELS_ENV).as_deref());
    PATH.store(if avx2 { AVX2 } else { PORTABLE }, Ordering::Relaxed);
    avx2
}

/// Whether the kernels run their AVX2 + FMA implementation: one relaxed load after the first
/// call (which decides, see the module docs).
#[inline(always)]
fn use_avx2() -> bool {
    match PATH.load(Ordering::Relaxed) {
        AVX2 => true,
        PORTABLE => false,
        _ => decide(),
    }
}

/// Which implementation the runtime's dense linear-algebra kernels (the QP backend's
/// factorizations, the condensed levels' products) run in this process: `"avx2+fma"` on an
/// x86-64 CPU with AVX2 and FMA, `"portable"` otherwise or when the environment variable
/// `WBC_KERNELS` is `portable` (any other value is ignored). Decided once per process, on the
/// first kernel call or the first call of this function, whichever comes first; later changes
/// of the variable have no effect.
pub fn kernel_path() -> &'static str {
    if use_avx2() {
        "avx2+fma"
    } else {
        "portable"
    }
}

/// Column `j` of a column-major view as a slice.
#[inline(always)]
fn col(m: MatRef<'_, f64>, j: usize) -> &[f64] {
    m.col(j)
        .try_as_col_major()
        .expect("column-major storage")
        .as_slice()
}

/// Column `j` of a column-major mutable view as a slice.
#[inline(always)]
fn col_mut(m: MatMut<'_, f64>, j: usize) -> &mut [f64] {
    m.col_mut(j)
        .try_as_col_major_mut()
        .expect("column-major storage")
        .as_slice_mut()
}

#[inline(always)]
fn dot_imp<A: Arith>(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = [0.0f64; 8];
    let (ca, ra) = a.split_at(n - n % 8);
    let (cb, rb) = b.split_at(n - n % 8);
    for (x, y) in ca.chunks_exact(8).zip(cb.chunks_exact(8)) {
        for k in 0..8 {
            acc[k] = A::madd(x[k], y[k], acc[k]);
        }
    }
    let mut s = ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7]));
    for (x, y) in ra.iter().zip(rb) {
        s = A::madd(*x, *y, s);
    }
    s
}

/// `aᵀ b` over the common length.
#[inline]
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    #[cfg(target_arch = "x86_64")]
    if use_avx2() {
        // SAFETY: the CPU supports AVX2 and FMA (checked by `use_avx2`).
        return unsafe { avx::dot(a, b) };
    }
    portable::dot(a, b)
}

#[inline(always)]
fn axpy_imp<A: Arith>(alpha: f64, x: &[f64], y: &mut [f64]) {
    for (yi, &xi) in y.iter_mut().zip(x) {
        *yi = A::madd(alpha, xi, *yi);
    }
}

/// `y += alpha · x` over the common length.
#[inline]
pub(crate) fn axpy(alpha: f64, x: &[f64], y: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    if use_avx2() {
        // SAFETY: the CPU supports AVX2 and FMA (checked by `use_avx2`).
        return unsafe { avx::axpy(alpha, x, y) };
    }
    portable::axpy(alpha, x, y)
}

#[inline(always)]
fn gemv_n_imp<A: Arith>(y: &mut [f64], m: MatRef<'_, f64>, x: &[f64], alpha: f64) {
    let rows = y.len();
    let q = m.ncols();
    let mut j = 0;
    while j + 4 <= q {
        let (a0, a1, a2, a3) = (
            &col(m, j)[..rows],
            &col(m, j + 1)[..rows],
            &col(m, j + 2)[..rows],
            &col(m, j + 3)[..rows],
        );
        let (c0, c1, c2, c3) = (
            alpha * x[j],
            alpha * x[j + 1],
            alpha * x[j + 2],
            alpha * x[j + 3],
        );
        for i in 0..rows {
            let t = A::madd(c3, a3[i], A::madd(c2, a2[i], y[i]));
            y[i] = A::madd(c1, a1[i], A::madd(c0, a0[i], t));
        }
        j += 4;
    }
    while j < q {
        axpy_imp::<A>(alpha * x[j], &col(m, j)[..rows], y);
        j += 1;
    }
}

/// `y += alpha · M x` for a column-major `M` (`y.len()` rows, `x.len() = M.ncols()`).
#[inline]
pub(crate) fn gemv_n(y: &mut [f64], m: MatRef<'_, f64>, x: &[f64], alpha: f64) {
    #[cfg(target_arch = "x86_64")]
    if use_avx2() {
        // SAFETY: the CPU supports AVX2 and FMA (checked by `use_avx2`).
        return unsafe { avx::gemv_n(y, m, x, alpha) };
    }
    portable::gemv_n(y, m, x, alpha)
}

#[inline(always)]
fn gemv_t_imp<A: Arith>(y: &mut [f64], m: MatRef<'_, f64>, x: &[f64], alpha: f64, add: bool) {
    for (j, yj) in y.iter_mut().enumerate() {
        let d = alpha * dot_imp::<A>(col(m, j), x);
        *yj = if add { *yj + d } else { d };
    }
}

/// `y = alpha · Mᵀ x` (`add`: `y += …`) for a column-major `M` (`y.len()` columns used).
#[inline]
pub(crate) fn gemv_t(y: &mut [f64], m: MatRef<'_, f64>, x: &[f64], alpha: f64, add: bool) {
    #[cfg(target_arch = "x86_64")]
    if use_avx2() {
        // SAFETY: the CPU supports AVX2 and FMA (checked by `use_avx2`).
        return unsafe { avx::gemv_t(y, m, x, alpha, add) };
    }
    portable::gemv_t(y, m, x, alpha, add)
}

#[inline(always)]
fn rot_imp<A: Arith>(c: f64, s: f64, x: &mut [f64], y: &mut [f64]) {
    for (xi, yi) in x.iter_mut().zip(y.iter_mut()) {
        let (a, b) = (*xi, *yi);
        *xi = A::madd(c, a, s * b);
        *yi = A::madd(c, b, -(s * a));
    }
}

/// Plane rotation `(x, y) ← (c x + s y, −s x + c y)`.
#[inline]
pub(crate) fn rot(c: f64, s: f64, x: &mut [f64], y: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    if use_avx2() {
        // SAFETY: the CPU supports AVX2 and FMA (checked by `use_avx2`).
        return unsafe { avx::rot(c, s, x, y) };
    }
    portable::rot(c, s, x, y)
}

#[inline(always)]
fn trsv_lower_imp<A: Arith>(l: MatRef<'_, f64>, x: &mut [f64]) {
    let n = x.len();
    for k in 0..n {
        let ck = col(l, k);
        let xk = x[k] / ck[k];
        x[k] = xk;
        axpy_imp::<A>(-xk, &ck[k + 1..n], &mut x[k + 1..]);
    }
}

/// `x ← L⁻¹ x` for the lower triangle of a column-major `L` (`n = x.len()`).
#[inline]
pub(crate) fn trsv_lower(l: MatRef<'_, f64>, x: &mut [f64]) {
    assert!(
        l.nrows() >= x.len() && l.ncols() >= x.len(),
        "trsv dimensions"
    );
    #[cfg(target_arch = "x86_64")]
    if use_avx2() && l.row_stride() == 1 {
        // SAFETY: the CPU supports AVX2 and FMA (checked by `use_avx2`); dimensions checked.
        return unsafe { avx::trsv_lower(l, x) };
    }
    portable::trsv_lower(l, x)
}

#[inline(always)]
fn trsv_lower_t_imp<A: Arith>(l: MatRef<'_, f64>, x: &mut [f64]) {
    let n = x.len();
    for k in (0..n).rev() {
        let ck = col(l, k);
        let s = x[k] - dot_imp::<A>(&ck[k + 1..n], &x[k + 1..]);
        x[k] = s / ck[k];
    }
}

/// `x ← L⁻ᵀ x` for the lower triangle of a column-major `L` (`n = x.len()`).
#[inline]
pub(crate) fn trsv_lower_t(l: MatRef<'_, f64>, x: &mut [f64]) {
    assert!(
        l.nrows() >= x.len() && l.ncols() >= x.len(),
        "trsv dimensions"
    );
    #[cfg(target_arch = "x86_64")]
    if use_avx2() && l.row_stride() == 1 {
        // SAFETY: the CPU supports AVX2 and FMA (checked by `use_avx2`); dimensions checked.
        return unsafe { avx::trsv_lower_t(l, x) };
    }
    portable::trsv_lower_t(l, x)
}

#[inline(always)]
fn bordered_cholesky_imp<A: Arith>(
    mut t: MatMut<'_, f64>,
    n: usize,
    reg: f64,
    lrow: &mut [f64],
) -> Result<(), usize> {
    let rows = t.nrows();
    for j in 0..n {
        let diag = t[(j, j)] + reg;
        t[(j, j)] = diag;
        for (k, lk) in lrow.iter_mut().enumerate().take(j) {
            *lk = t[(j, k)];
        }
        let (left, mut right) = t.as_mut().split_at_col_mut(j);
        let dst = right
            .as_mut()
            .col_mut(0)
            .try_as_col_major_mut()
            .expect("column-major storage")
            .as_slice_mut();
        gemv_n_imp::<A>(
            &mut dst[j..rows],
            left.as_ref().subrows(j, rows - j),
            &lrow[..j],
            -1.0,
        );
        let d = dst[j];
        // Also rejects NaN and pivots lost to cancellation.
        if d.is_nan() || d <= 1e-14 * diag.abs() {
            return Err(j);
        }
        let s = d.sqrt();
        dst[j] = s;
        let inv = 1.0 / s;
        for v in &mut dst[j + 1..rows] {
            *v *= inv;
        }
    }
    Ok(())
}

/// Left-looking Cholesky of the top `n × n` block of the tall column-major `T` (adding `reg`
/// to its diagonal), carried through the rows below: on success the top block's lower triangle
/// is `L` and the rows below hold `B L⁻ᵀ` (the strict upper triangle of the top block is
/// scratch). `Err(j)`: pivot `j` is not positive. `lrow` needs `4 n` entries.
#[inline]
pub(crate) fn bordered_cholesky(
    t: MatMut<'_, f64>,
    n: usize,
    reg: f64,
    lrow: &mut [f64],
) -> Result<(), usize> {
    #[cfg(target_arch = "x86_64")]
    if use_avx2() {
        // SAFETY: the CPU supports AVX2 and FMA (checked by `use_avx2`).
        return unsafe { avx::bordered_cholesky(t, n, reg, lrow) };
    }
    portable::bordered_cholesky(t, n, reg, lrow)
}

/// Reductions written with AVX2/FMA intrinsics (the auto-vectoriser keeps them 2-wide).
#[inline(always)]
fn householder_qr_imp<A: Arith>(
    mut a: MatMut<'_, f64>,
    tau: &mut [f64],
    tol: f64,
) -> Result<(), usize> {
    let m = a.ncols();
    for i in 0..m {
        let (alpha, tail2) = {
            let c = col(a.as_ref(), i);
            (c[i], dot_imp::<A>(&c[i + 1..], &c[i + 1..]))
        };
        let norm = (alpha * alpha + tail2).sqrt();
        // Also rejects NaN.
        if norm.is_nan() || norm <= tol {
            return Err(i);
        }
        let beta = if alpha > 0.0 { -norm } else { norm };
        let t = (beta - alpha) / beta;
        tau[i] = t;
        let inv = 1.0 / (alpha - beta);
        let (left, mut right) = a.as_mut().split_at_col_mut(i + 1);
        let ci = left
            .col_mut(i)
            .try_as_col_major_mut()
            .expect("column-major storage")
            .as_slice_mut();
        ci[i] = beta;
        for x in &mut ci[i + 1..] {
            *x *= inv;
        }
        let vi = &ci[i + 1..];
        for j in 0..m - i - 1 {
            let cj = right
                .as_mut()
                .col_mut(j)
                .try_as_col_major_mut()
                .expect("column-major storage")
                .as_slice_mut();
            let w = t * (cj[i] + dot_imp::<A>(vi, &cj[i + 1..]));
            cj[i] -= w;
            axpy_imp::<A>(-w, vi, &mut cj[i + 1..]);
        }
    }
    Ok(())
}

/// Householder QR in place (LAPACK layout): `R` in the upper triangle, the vectors `v_i`
/// (implicit unit head) below, `H_i = I − τ_i v_i v_iᵀ`. Fails with the first column whose
/// remaining norm is at most `tol` (dependent on the columns before it) or NaN.
#[inline]
pub(crate) fn householder_qr(a: MatMut<'_, f64>, tau: &mut [f64], tol: f64) -> Result<(), usize> {
    #[cfg(target_arch = "x86_64")]
    if use_avx2() && a.row_stride() == 1 {
        // SAFETY: the CPU supports AVX2 and FMA (checked by `use_avx2`).
        return unsafe { avx::householder_qr(a, tau, tol) };
    }
    portable::householder_qr(a, tau, tol)
}

#[inline(always)]
fn wy_triangle_imp<A: Arith>(
    v: MatRef<'_, f64>,
    tau: &[f64],
    mut t: MatMut<'_, f64>,
    y: &mut [f64],
) {
    let m = v.ncols();
    for i in 0..m {
        let vi = col(v, i);
        // y = V[:, ..i]ᵀ v_i (v_i is zero above row i).
        for k in 0..i {
            y[k] = dot_imp::<A>(&col(v, k)[i..], &vi[i..]);
        }
        // T[..i, i] = −τ_i T[..i, ..i] y, by columns of the triangle (contiguous).
        let (left, right) = t.as_mut().split_at_col_mut(i);
        let ti = right
            .col_mut(0)
            .try_as_col_major_mut()
            .expect("column-major storage")
            .as_slice_mut();
        ti[..i].fill(0.0);
        for (k, &yk) in y.iter().enumerate().take(i) {
            axpy_imp::<A>(-tau[i] * yk, &col(left.as_ref(), k)[..=k], &mut ti[..=k]);
        }
        ti[i] = tau[i];
    }
}

/// The upper-triangular `T` of the compact WY form `H_0 ⋯ H_{m−1} = I − V T Vᵀ` (forward,
/// columnwise: `T[..i, i] = −τ_i T[..i, ..i] V[:, ..i]ᵀ v_i`), `V` with explicit unit
/// diagonal and zeros above; `y` is scratch of length `m`.
#[inline]
pub(crate) fn wy_triangle(v: MatRef<'_, f64>, tau: &[f64], t: MatMut<'_, f64>, y: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    if use_avx2() && v.row_stride() == 1 && t.row_stride() == 1 {
        // SAFETY: the CPU supports AVX2 and FMA (checked by `use_avx2`).
        return unsafe { avx::wy_triangle(v, tau, t, y) };
    }
    portable::wy_triangle(v, tau, t, y)
}

/// `C += alpha · A B` for `A` (`m × k`), `B` (`k × n`), `C` (`m × n`); `A` and `C` column-major
/// (unit row stride), `B` any strides (a transposed view is free).
///
/// Ours rather than faer's matmul: at these sizes faer hands the product to AVX-512
/// micro-kernels whose frequency and state transitions, interleaved with the rest of a control
/// tick, cost ten times their arithmetic (measured: ~50 µs instead of ~3 µs for `Z = Q [0; I]`).
#[allow(dead_code)]
pub(crate) fn gemm(c: MatMut<'_, f64>, a: MatRef<'_, f64>, b: MatRef<'_, f64>, alpha: f64) {
    gemm_dispatch(c, a, b, alpha, false, false)
}

/// [`gemm`] overwriting: `C = alpha · A B`.
pub(crate) fn gemm_over(c: MatMut<'_, f64>, a: MatRef<'_, f64>, b: MatRef<'_, f64>, alpha: f64) {
    gemm_dispatch(c, a, b, alpha, false, true)
}

/// [`gemm`] for a symmetric result (`B = Aᵀ` in value): only tiles touching the lower triangle of
/// the square `C` are computed; the strict upper triangle is left partly stale.
pub(crate) fn gemm_lower(c: MatMut<'_, f64>, a: MatRef<'_, f64>, b: MatRef<'_, f64>, alpha: f64) {
    assert!(c.nrows() == c.ncols(), "gemm_lower needs a square result");
    gemm_dispatch(c, a, b, alpha, true, false)
}

fn gemm_dispatch(
    c: MatMut<'_, f64>,
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    alpha: f64,
    lower: bool,
    over: bool,
) {
    assert!(
        a.nrows() == c.nrows() && b.nrows() == a.ncols() && b.ncols() == c.ncols(),
        "gemm dimensions"
    );
    #[cfg(target_arch = "x86_64")]
    if use_avx2() && a.row_stride() == 1 && c.row_stride() == 1 {
        // SAFETY: the CPU supports AVX2 and FMA (checked by `use_avx2`); dimensions checked.
        return unsafe { avx::gemm(c, a, b, alpha, lower, over) };
    }
    portable::gemm(c, a, b, alpha, lower, over)
}

/// `dst = srcᵀ` (`dst` is `src.ncols() × src.nrows()`).
pub(crate) fn transpose(src: MatRef<'_, f64>, dst: MatMut<'_, f64>) {
    assert!(
        dst.nrows() == src.ncols() && dst.ncols() == src.nrows(),
        "transpose dimensions"
    );
    #[cfg(target_arch = "x86_64")]
    if use_avx2() && src.row_stride() == 1 && dst.row_stride() == 1 {
        // SAFETY: the CPU supports AVX2 (checked by `use_avx2`); dimensions checked.
        return unsafe { avx::transpose(src, dst) };
    }
    portable::transpose(src, dst)
}

/// `dst = src` for column-major views of the same shape (column slices, no per-entry checks).
pub(crate) fn copy(src: MatRef<'_, f64>, mut dst: MatMut<'_, f64>) {
    assert!(
        dst.nrows() == src.nrows() && dst.ncols() == src.ncols(),
        "copy dimensions"
    );
    if src.row_stride() != 1 && src.col_stride() == 1 && dst.row_stride() == 1 {
        // The transpose of a column-major matrix (rows contiguous).
        transpose(src.transpose(), dst);
        return;
    }
    if src.row_stride() != 1 || dst.row_stride() != 1 {
        dst.copy_from(src);
        return;
    }
    let (m, lds, ldd) = (
        src.nrows(),
        src.col_stride() as usize,
        dst.col_stride() as usize,
    );
    let (ps, pd) = (src.as_ptr(), dst.as_mut().as_ptr_mut());
    for j in 0..src.ncols() {
        // SAFETY: column j of each view holds m contiguous entries; the views do not overlap
        // (one is borrowed mutably).
        unsafe { std::ptr::copy_nonoverlapping(ps.add(j * lds), pd.add(j * ldd), m) };
    }
}

/// Scratch of [`sparse_rows_times`]: the row lists of a sparse `rows × cols` matrix.
#[derive(Clone, Debug)]
pub(crate) struct SparseRows {
    cnt: Vec<usize>,
    off: Vec<usize>,
    val: Vec<f64>,
    /// Offset of each listed entry in `A`.
    aoff: Vec<usize>,
    /// Non-zero pattern of `A` the lists were built for: one 4-bit mask per column and group
    /// of four rows.
    bits: Vec<u8>,
    /// `(rows, cols, lda, ldb)` of the last call, if the lists are valid.
    key: Option<(usize, usize, usize, usize)>,
}

impl SparseRows {
    /// Storage for a `rows × cols` left operand.
    pub(crate) fn new(rows: usize, cols: usize) -> SparseRows {
        SparseRows {
            cnt: vec![0; rows],
            off: vec![0; rows * cols],
            val: vec![0.0; rows * cols],
            aoff: vec![0; rows * cols],
            bits: vec![0; rows.div_ceil(4) * cols],
            key: None,
        }
    }
}

/// `ct = (A B)ᵀ` given `bt = Bᵀ`: column `i` of `ct` is `Σ_k A[i, k] bt[:, k]`, the exact zeros
/// of `A` skipped (a sparse `A` costs its non-zeros); `sp` sized for `A`.
pub(crate) fn sparse_rows_times(
    ct: MatMut<'_, f64>,
    a: MatRef<'_, f64>,
    bt: MatRef<'_, f64>,
    sp: &mut SparseRows,
) {
    assert!(
        bt.ncols() == a.ncols() && ct.nrows() == bt.nrows() && ct.ncols() == a.nrows(),
        "sparse_rows_times dimensions"
    );
    #[cfg(target_arch = "x86_64")]
    if use_avx2()
        && a.row_stride() == 1
        && bt.row_stride() == 1
        && ct.row_stride() == 1
        && sp.cnt.len() >= a.nrows()
        && sp.off.len() >= a.nrows() * a.ncols()
        && sp.val.len() >= a.nrows() * a.ncols()
        && sp.bits.len() >= a.nrows().div_ceil(4) * a.ncols()
    {
        // SAFETY: the CPU supports AVX2 and FMA (checked by `use_avx2`); dimensions checked.
        return unsafe { avx::sparse_rows_times(ct, a, bt, sp) };
    }
    portable::sparse_rows_times(ct, a, bt)
}

/// The first column of `M` holding a non-finite entry (NaN or ±∞), if any.
pub(crate) fn first_non_finite_col(m: MatRef<'_, f64>) -> Option<usize> {
    #[cfg(target_arch = "x86_64")]
    if use_avx2() && m.row_stride() == 1 {
        // SAFETY: the CPU supports AVX2 and FMA (checked by `use_avx2`).
        return unsafe { avx::first_non_finite_col(m) };
    }
    portable::first_non_finite_col(m)
}

/// `out[i] += Σ_j M[i, j]²` (squared row norms, accumulated).
pub(crate) fn add_row_squares(m: MatRef<'_, f64>, out: &mut [f64]) {
    assert!(out.len() >= m.nrows(), "add_row_squares length");
    #[cfg(target_arch = "x86_64")]
    if use_avx2() && m.row_stride() == 1 {
        // SAFETY: the CPU supports AVX2 and FMA (checked by `use_avx2`); length checked.
        return unsafe { avx::add_row_squares(m, out) };
    }
    portable::add_row_squares(m, out)
}

/// The portable implementations (plain scalar code; on x86-64 without AVX2 + FMA, with
/// `WBC_KERNELS=portable`, for views the AVX2 code does not take, and on every other target).
/// Same contracts as the dispatching kernels above, and the same results up to rounding: the
/// same exact-zero skipping (`sparse_rows_times` only), the same pivot and rank tests.
///
/// Where the AVX2 code is blocked and this is not — the Cholesky (4-column panels there, one
/// column at a time here), the Householder QR and the WY triangle (four columns per pass
/// there) — the loops here are still contiguous slices with independent lanes that the compiler
/// vectorises. Measured on x86-64 (SSE2, no FMA) at the controller's sizes (n ≈ 60, all in
/// L1) they run within about 2–2.5× of the AVX2 code, what the vector width and the fused
/// multiply-add account for, and a 4-column-panel portable Cholesky (tried) was no faster than
/// this one: they stay in the simpler form. `gemm` does follow the AVX2 code where it mattered:
/// column slices, four columns of `A` per pass, the lower-triangle skip of `gemm_lower`.
mod portable {
    use super::{axpy_imp, col, col_mut, rot_imp};
    use super::{
        bordered_cholesky_imp, dot_imp, gemv_n_imp, gemv_t_imp, householder_qr_imp, trsv_lower_imp,
        trsv_lower_t_imp, wy_triangle_imp, Plain,
    };
    use faer::{MatMut, MatRef};

    /// See [`super::dot`].
    pub(super) fn dot(a: &[f64], b: &[f64]) -> f64 {
        dot_imp::<Plain>(a, b)
    }

    /// See [`super::axpy`].
    pub(super) fn axpy(alpha: f64, x: &[f64], y: &mut [f64]) {
        axpy_imp::<Plain>(alpha, x, y)
    }

    /// See [`super::gemv_n`].
    pub(super) fn gemv_n(y: &mut [f64], m: MatRef<'_, f64>, x: &[f64], alpha: f64) {
        gemv_n_imp::<Plain>(y, m, x, alpha)
    }

    /// See [`super::gemv_t`].
    pub(super) fn gemv_t(y: &mut [f64], m: MatRef<'_, f64>, x: &[f64], alpha: f64, add: bool) {
        gemv_t_imp::<Plain>(y, m, x, alpha, add)
    }

    /// See [`super::rot`].
    pub(super) fn rot(c: f64, s: f64, x: &mut [f64], y: &mut [f64]) {
        rot_imp::<Plain>(c, s, x, y)
    }

    /// See [`super::trsv_lower`].
    pub(super) fn trsv_lower(l: MatRef<'_, f64>, x: &mut [f64]) {
        trsv_lower_imp::<Plain>(l, x)
    }

    /// See [`super::trsv_lower_t`].
    pub(super) fn trsv_lower_t(l: MatRef<'_, f64>, x: &mut [f64]) {
        trsv_lower_t_imp::<Plain>(l, x)
    }

    /// See [`super::bordered_cholesky`].
    pub(super) fn bordered_cholesky(
        t: MatMut<'_, f64>,
        n: usize,
        reg: f64,
        lrow: &mut [f64],
    ) -> Result<(), usize> {
        bordered_cholesky_imp::<Plain>(t, n, reg, lrow)
    }

    /// See [`super::householder_qr`].
    pub(super) fn householder_qr(
        a: MatMut<'_, f64>,
        tau: &mut [f64],
        tol: f64,
    ) -> Result<(), usize> {
        householder_qr_imp::<Plain>(a, tau, tol)
    }

    /// See [`super::wy_triangle`].
    pub(super) fn wy_triangle(v: MatRef<'_, f64>, tau: &[f64], t: MatMut<'_, f64>, y: &mut [f64]) {
        wy_triangle_imp::<Plain>(v, tau, t, y)
    }

    /// See [`super::gemm`] (`lower`, `over`: as `gemm_lower`, `gemm_over`). Column-major `A`
    /// and `C`: each column of `C` gathers four columns of `A` per pass (contiguous, vectorised
    /// by the compiler), `lower` skipping the rows above the diagonal; other strides: entry by
    /// entry. Like the AVX2 tiles, it never skips a zero of `B` (0 · ∞ and 0 · NaN give NaN on
    /// both paths).
    pub(super) fn gemm(
        mut c: MatMut<'_, f64>,
        a: MatRef<'_, f64>,
        b: MatRef<'_, f64>,
        alpha: f64,
        lower: bool,
        over: bool,
    ) {
        let (m, k, n) = (a.nrows(), a.ncols(), b.ncols());
        let first = |j: usize| if lower { j.min(m) } else { 0 };
        if a.row_stride() != 1 || c.row_stride() != 1 {
            for j in 0..n {
                for i in first(j)..m {
                    let mut s = 0.0;
                    for l in 0..k {
                        s += a[(i, l)] * b[(l, j)];
                    }
                    c[(i, j)] = if over {
                        alpha * s
                    } else {
                        c[(i, j)] + alpha * s
                    };
                }
            }
            return;
        }
        for j in 0..n {
            let i0 = first(j);
            let cj = &mut col_mut(c.as_mut(), j)[i0..m];
            if over {
                cj.fill(0.0);
            }
            let mut l = 0;
            while l + 4 <= k {
                let s = [
                    alpha * b[(l, j)],
                    alpha * b[(l + 1, j)],
                    alpha * b[(l + 2, j)],
                    alpha * b[(l + 3, j)],
                ];
                let (a0, a1, a2, a3) = (
                    &col(a, l)[i0..m],
                    &col(a, l + 1)[i0..m],
                    &col(a, l + 2)[i0..m],
                    &col(a, l + 3)[i0..m],
                );
                let cols = a0.iter().zip(a1).zip(a2).zip(a3);
                for (ci, (((x0, x1), x2), x3)) in cj.iter_mut().zip(cols) {
                    *ci = s[3] * x3 + (s[2] * x2 + (s[1] * x1 + (s[0] * x0 + *ci)));
                }
                l += 4;
            }
            while l < k {
                axpy_imp::<Plain>(alpha * b[(l, j)], &col(a, l)[i0..m], cj);
                l += 1;
            }
        }
    }

    /// See [`super::transpose`].
    pub(super) fn transpose(src: MatRef<'_, f64>, mut dst: MatMut<'_, f64>) {
        for j in 0..src.ncols() {
            for i in 0..src.nrows() {
                dst[(j, i)] = src[(i, j)];
            }
        }
    }

    /// See [`super::sparse_rows_times`] (no row lists: the zeros of a row of `A` are skipped
    /// as they come). Column-major `ct` and `bt`: one contiguous update per non-zero.
    pub(super) fn sparse_rows_times(
        mut ct: MatMut<'_, f64>,
        a: MatRef<'_, f64>,
        bt: MatRef<'_, f64>,
    ) {
        let unit = ct.row_stride() == 1 && bt.row_stride() == 1;
        for i in 0..a.nrows() {
            if unit {
                let ci = col_mut(ct.as_mut(), i);
                ci.fill(0.0);
                for l in 0..a.ncols() {
                    let s = a[(i, l)];
                    if s != 0.0 || s.is_nan() {
                        axpy_imp::<Plain>(s, col(bt, l), ci);
                    }
                }
            } else {
                for r in 0..bt.nrows() {
                    ct[(r, i)] = 0.0;
                }
                for l in 0..a.ncols() {
                    let s = a[(i, l)];
                    if s != 0.0 || s.is_nan() {
                        for r in 0..bt.nrows() {
                            ct[(r, i)] += s * bt[(r, l)];
                        }
                    }
                }
            }
        }
    }

    /// See [`super::first_non_finite_col`].
    pub(super) fn first_non_finite_col(m: MatRef<'_, f64>) -> Option<usize> {
        if m.row_stride() == 1 {
            // x · 0 is 0 for finite x, NaN for ±∞ and NaN (as in the AVX2 scan): no branch per
            // entry, so the loop vectorises.
            let fin = |c: &[f64]| c.iter().fold(0.0, |acc, &x| acc + x * 0.0) == 0.0;
            return (0..m.ncols()).find(|&j| !fin(col(m, j)));
        }
        (0..m.ncols()).find(|&j| (0..m.nrows()).any(|i| !m[(i, j)].is_finite()))
    }

    /// See [`super::add_row_squares`].
    pub(super) fn add_row_squares(m: MatRef<'_, f64>, out: &mut [f64]) {
        let out = &mut out[..m.nrows()];
        for j in 0..m.ncols() {
            if m.row_stride() == 1 {
                for (o, &x) in out.iter_mut().zip(col(m, j)) {
                    *o += x * x;
                }
            } else {
                for (i, o) in out.iter_mut().enumerate() {
                    *o += m[(i, j)] * m[(i, j)];
                }
            }
        }
    }
}

#[cfg(target_arch = "x86_64")]
mod avx {
    use super::col;
    use core::arch::x86_64::*;
    use faer::MatRef;

    /// See [`super::axpy`]. Safety: AVX2 and FMA available.
    #[target_feature(enable = "avx2,fma")]
    pub(super) unsafe fn axpy(alpha: f64, x: &[f64], y: &mut [f64]) {
        super::axpy_imp::<super::Fma>(alpha, x, y)
    }

    /// See [`super::gemv_n`]. Safety: AVX2 and FMA available.
    #[target_feature(enable = "avx2,fma")]
    pub(super) unsafe fn gemv_n(y: &mut [f64], m: MatRef<'_, f64>, x: &[f64], alpha: f64) {
        super::gemv_n_imp::<super::Fma>(y, m, x, alpha)
    }

    /// See [`super::rot`]. Safety: AVX2 and FMA available.
    #[target_feature(enable = "avx2,fma")]
    pub(super) unsafe fn rot(c: f64, s: f64, x: &mut [f64], y: &mut [f64]) {
        super::rot_imp::<super::Fma>(c, s, x, y)
    }

    #[inline(always)]
    unsafe fn hsum(v: __m256d) -> f64 {
        let lo = _mm256_castpd256_pd128(v);
        let hi = _mm256_extractf128_pd::<1>(v);
        let s = _mm_add_pd(lo, hi);
        _mm_cvtsd_f64(_mm_add_sd(s, _mm_unpackhi_pd(s, s)))
    }

    /// `aᵀ b`. Safety: AVX2 and FMA available.
    #[target_feature(enable = "avx2,fma")]
    pub(super) unsafe fn dot(a: &[f64], b: &[f64]) -> f64 {
        let n = a.len().min(b.len());
        let (pa, pb) = (a.as_ptr(), b.as_ptr());
        let mut acc = [_mm256_setzero_pd(); 4];
        let mut i = 0;
        // SAFETY (all loads): i + width ≤ n ≤ both lengths.
        while i + 16 <= n {
            for (k, s) in acc.iter_mut().enumerate() {
                let (x, y) = unsafe {
                    (
                        _mm256_loadu_pd(pa.add(i + 4 * k)),
                        _mm256_loadu_pd(pb.add(i + 4 * k)),
                    )
                };
                *s = _mm256_fmadd_pd(x, y, *s);
            }
            i += 16;
        }
        while i + 4 <= n {
            let (x, y) = unsafe { (_mm256_loadu_pd(pa.add(i)), _mm256_loadu_pd(pb.add(i))) };
            acc[0] = _mm256_fmadd_pd(x, y, acc[0]);
            i += 4;
        }
        let v = _mm256_add_pd(_mm256_add_pd(acc[0], acc[1]), _mm256_add_pd(acc[2], acc[3]));
        let mut s = unsafe { hsum(v) };
        while i < n {
            s = a[i].mul_add(b[i], s);
            i += 1;
        }
        s
    }

    /// `y = alpha Mᵀ x` (or `+=`), four columns per pass over `x`. Safety: AVX2 and FMA.
    #[target_feature(enable = "avx2,fma")]
    pub(super) unsafe fn gemv_t(
        y: &mut [f64],
        m: MatRef<'_, f64>,
        x: &[f64],
        alpha: f64,
        add: bool,
    ) {
        let q = y.len();
        let mut j = 0;
        while j + 4 <= q {
            let cols = [col(m, j), col(m, j + 1), col(m, j + 2), col(m, j + 3)];
            let n = x.len().min(cols.iter().map(|c| c.len()).min().unwrap_or(0));
            let mut acc = [_mm256_setzero_pd(); 4];
            let px = x.as_ptr();
            let mut i = 0;
            while i + 4 <= n {
                // SAFETY: i + 4 ≤ n ≤ every length.
                let xv = unsafe { _mm256_loadu_pd(px.add(i)) };
                for (s, c) in acc.iter_mut().zip(&cols) {
                    let cv = unsafe { _mm256_loadu_pd(c.as_ptr().add(i)) };
                    *s = _mm256_fmadd_pd(cv, xv, *s);
                }
                i += 4;
            }
            for (k, c) in cols.iter().enumerate() {
                let mut s = unsafe { hsum(acc[k]) };
                for r in i..n {
                    s = c[r].mul_add(x[r], s);
                }
                let d = alpha * s;
                y[j + k] = if add { y[j + k] + d } else { d };
            }
            j += 4;
        }
        while j < q {
            let d = alpha * unsafe { dot(col(m, j), x) };
            y[j] = if add { y[j] + d } else { d };
            j += 1;
        }
    }

    /// Blocked (4-column panels) version of `bordered_cholesky_imp`: each panel is updated from
    /// the columns before it by one [`gemm`] call (its right operand a transposed view of the
    /// panel's rows of `L`), then factored in place. Safety: AVX2 and FMA.
    #[target_feature(enable = "avx2,fma")]
    pub(super) unsafe fn bordered_cholesky(
        mut t: faer::MatMut<'_, f64>,
        n: usize,
        reg: f64,
        _w: &mut [f64],
    ) -> Result<(), usize> {
        let rows = t.nrows();
        assert!(t.row_stride() == 1 && t.ncols() >= n && rows >= n);
        let ld = t.col_stride() as usize;
        let mut j0 = 0;
        while j0 < n {
            let b = (n - j0).min(4);
            let p = t.as_mut().as_ptr_mut();
            let mut diag = [0.0; 4];
            for (c, d) in diag.iter_mut().enumerate().take(b) {
                // SAFETY: (j0 + c, j0 + c) is inside the n × n block.
                unsafe {
                    let e = p.add((j0 + c) * ld + j0 + c);
                    *d = *e + reg;
                    *e = *d;
                }
            }
            // Left-looking update of the whole panel from the columns before it.
            if j0 > 0 {
                let (left, right) = t.as_mut().split_at_col_mut(j0);
                let left = left.as_ref();
                let a = left.subrows(j0, rows - j0);
                let lt = left.subrows(j0, b).transpose();
                let c = right.subrows_mut(j0, rows - j0).subcols_mut(0, b);
                unsafe { gemm(c, a, lt, -1.0, false, false) };
            }
            // Unblocked factorization inside the panel.
            let p = t.as_mut().as_ptr_mut();
            for (c, &diag_c) in diag.iter().enumerate().take(b) {
                let j = j0 + c;
                let len = rows - j;
                // SAFETY: columns j0..j0+b < n have `rows` entries; rows j.. are in range.
                unsafe {
                    let dst = p.add(j * ld + j);
                    for c2 in 0..c {
                        let src = p.add((j0 + c2) * ld + j);
                        axpys::<1>([-*src], src, [dst], len);
                    }
                    let d = *dst;
                    // Also rejects NaN and pivots lost to cancellation.
                    if d.is_nan() || d <= 1e-14 * diag_c.abs() {
                        return Err(j);
                    }
                    let s = d.sqrt();
                    *dst = s;
                    let inv = 1.0 / s;
                    for r in 1..len {
                        *dst.add(r) *= inv;
                    }
                }
            }
            j0 += b;
        }
        Ok(())
    }

    /// Lane masks: `MASKS[4 - r..8 - r]` enables the first `r` lanes.
    static MASKS: [i64; 8] = [-1, -1, -1, -1, 0, 0, 0, 0];

    /// Mask of the first `r ≤ 4` lanes.
    #[inline(always)]
    unsafe fn lanes(r: usize) -> __m256i {
        // SAFETY: 4 − r + 4 ≤ 8 for r ≤ 4 (r = 0 gives the empty mask).
        unsafe { _mm256_loadu_si256(MASKS.as_ptr().add(4 - r.min(4)) as *const __m256i) }
    }

    /// The four horizontal sums `[Σ a, Σ b, Σ c, Σ d]` in one vector.
    #[inline(always)]
    unsafe fn hsum4(a: __m256d, b: __m256d, c: __m256d, d: __m256d) -> __m256d {
        let ab = _mm256_hadd_pd(a, b); // a01 b01 a23 b23
        let cd = _mm256_hadd_pd(c, d); // c01 d01 c23 d23
        let lo = _mm256_permute2f128_pd::<0x20>(ab, cd); // a01 b01 c01 d01
        let hi = _mm256_permute2f128_pd::<0x31>(ab, cd); // a23 b23 c23 d23
        _mm256_add_pd(lo, hi)
    }

    /// One `MV·4 × NR` tile of `C (=|+=) alpha · A B`: `r ≤ 4·MV` rows (`FULL`: exactly
    /// `4·MV`), `A` at its first row (column stride `lda`), `B` at its first column (strides
    /// `rsb`, `csb`), `C` at the tile corner (column stride `ldc`).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    unsafe fn tile<const NR: usize, const MV: usize, const FULL: bool, const UB: bool>(
        r: usize,
        k: usize,
        pa: *const f64,
        lda: usize,
        pb: *const f64,
        rsb: isize,
        csb: isize,
        pc: *mut f64,
        ldc: usize,
        av: __m256d,
        over: bool,
    ) {
        let masks: [__m256i; 2] = if FULL {
            [_mm256_set1_epi64x(-1); 2]
        } else {
            unsafe { [lanes(r), lanes(r.saturating_sub(4))] }
        };
        let mut acc = [[_mm256_setzero_pd(); MV]; NR];
        for kk in 0..k {
            // SAFETY (all pointer arithmetic): the caller passes pointers to a tile inside the
            // views; masked lanes are never touched (wrapping offsets are not dereferenced).
            unsafe {
                let ak = pa.wrapping_add(kk * lda);
                let mut a = [_mm256_setzero_pd(); MV];
                for (v, av) in a.iter_mut().enumerate() {
                    *av = if FULL {
                        _mm256_loadu_pd(ak.add(4 * v))
                    } else {
                        _mm256_maskload_pd(ak.wrapping_add(4 * v), masks[v])
                    };
                }
                let bk = pb.wrapping_offset(kk as isize * rsb);
                for (jj, accj) in acc.iter_mut().enumerate() {
                    // Unit column stride (a transposed view): constant offsets.
                    let bj = if UB {
                        bk.wrapping_add(jj)
                    } else {
                        bk.wrapping_offset(jj as isize * csb)
                    };
                    let bv = _mm256_broadcast_sd(&*bj);
                    for v in 0..MV {
                        accj[v] = _mm256_fmadd_pd(a[v], bv, accj[v]);
                    }
                }
            }
        }
        for (jj, accj) in acc.iter().enumerate() {
            for (v, &s) in accj.iter().enumerate() {
                // SAFETY: as above; the tile lies inside C.
                unsafe {
                    let cp = pc.wrapping_add(jj * ldc + 4 * v);
                    if FULL {
                        let out = if over {
                            _mm256_mul_pd(av, s)
                        } else {
                            _mm256_fmadd_pd(av, s, _mm256_loadu_pd(cp))
                        };
                        _mm256_storeu_pd(cp, out);
                    } else {
                        let out = if over {
                            _mm256_mul_pd(av, s)
                        } else {
                            _mm256_fmadd_pd(av, s, _mm256_maskload_pd(cp, masks[v]))
                        };
                        _mm256_maskstore_pd(cp, masks[v], out);
                    }
                }
            }
        }
    }

    /// The tiles of one panel of `NR` columns of `C`, rows from `i0`.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    unsafe fn panel<const NR: usize, const UB: bool>(
        m: usize,
        i0: usize,
        k: usize,
        pa: *const f64,
        lda: usize,
        pb: *const f64,
        rsb: isize,
        csb: isize,
        pc: *mut f64,
        ldc: usize,
        av: __m256d,
        over: bool,
    ) {
        let mut i = i0;
        // SAFETY: every tile lies inside the views (rows i..i+r < m).
        unsafe {
            while i + 8 <= m {
                tile::<NR, 2, true, UB>(
                    8,
                    k,
                    pa.add(i),
                    lda,
                    pb,
                    rsb,
                    csb,
                    pc.add(i),
                    ldc,
                    av,
                    over,
                );
                i += 8;
            }
            let r = m - i;
            if r > 4 {
                tile::<NR, 2, false, UB>(
                    r,
                    k,
                    pa.add(i),
                    lda,
                    pb,
                    rsb,
                    csb,
                    pc.add(i),
                    ldc,
                    av,
                    over,
                );
            } else if r == 4 {
                tile::<NR, 1, true, UB>(
                    4,
                    k,
                    pa.add(i),
                    lda,
                    pb,
                    rsb,
                    csb,
                    pc.add(i),
                    ldc,
                    av,
                    over,
                );
            } else if r > 0 {
                tile::<NR, 1, false, UB>(
                    r,
                    k,
                    pa.add(i),
                    lda,
                    pb,
                    rsb,
                    csb,
                    pc.add(i),
                    ldc,
                    av,
                    over,
                );
            }
        }
    }

    /// Register-blocked `C (=|+=) alpha · A B` (8 × 6 tiles); `A`, `C` with unit row stride,
    /// `B` with any strides (a transposed view costs nothing). `lower`: only the tiles touching
    /// the lower triangle of the square `C`. Safety: AVX2 and FMA; dimensions agree (checked by
    /// the caller).
    #[target_feature(enable = "avx2,fma")]
    pub(super) unsafe fn gemm(
        mut c: faer::MatMut<'_, f64>,
        a: MatRef<'_, f64>,
        b: MatRef<'_, f64>,
        alpha: f64,
        lower: bool,
        over: bool,
    ) {
        let (m, k, n) = (a.nrows(), a.ncols(), b.ncols());
        if m == 0 || n == 0 {
            return;
        }
        if k == 0 {
            if over {
                for j in 0..n {
                    for i in 0..m {
                        c[(i, j)] = 0.0;
                    }
                }
            }
            return;
        }
        assert!(a.row_stride() == 1 && c.row_stride() == 1);
        let (lda, ldc) = (a.col_stride() as usize, c.col_stride() as usize);
        let (rsb, csb) = (b.row_stride(), b.col_stride());
        let (pa, pb, pc) = (a.as_ptr(), b.as_ptr(), c.as_mut().as_ptr_mut());
        let av = _mm256_set1_pd(alpha);
        let mut j = 0;
        while j < n {
            let nr = (n - j).min(6);
            // Lower only: skip the tiles strictly above the diagonal (i + 8 ≤ j).
            let i0 = if lower { (j / 8) * 8 } else { 0 };
            let pbj = pb.wrapping_offset(j as isize * csb);
            let pcj = pc.wrapping_add(j * ldc);
            // SAFETY: columns j..j+nr ≤ n of B and C; rows handled by `panel`.
            unsafe {
                match (nr, csb == 1) {
                    (6, true) => {
                        panel::<6, true>(m, i0, k, pa, lda, pbj, rsb, csb, pcj, ldc, av, over)
                    }
                    (6, false) => {
                        panel::<6, false>(m, i0, k, pa, lda, pbj, rsb, csb, pcj, ldc, av, over)
                    }
                    (5, _) => {
                        panel::<5, false>(m, i0, k, pa, lda, pbj, rsb, csb, pcj, ldc, av, over)
                    }
                    (4, true) => {
                        panel::<4, true>(m, i0, k, pa, lda, pbj, rsb, csb, pcj, ldc, av, over)
                    }
                    (4, false) => {
                        panel::<4, false>(m, i0, k, pa, lda, pbj, rsb, csb, pcj, ldc, av, over)
                    }
                    (3, _) => {
                        panel::<3, false>(m, i0, k, pa, lda, pbj, rsb, csb, pcj, ldc, av, over)
                    }
                    (2, _) => {
                        panel::<2, false>(m, i0, k, pa, lda, pbj, rsb, csb, pcj, ldc, av, over)
                    }
                    _ => panel::<1, false>(m, i0, k, pa, lda, pbj, rsb, csb, pcj, ldc, av, over),
                }
            }
            j += nr;
        }
    }

    /// `dst = srcᵀ` (both unit row stride), 4 × 4 blocks through registers. Safety: AVX2;
    /// `dst` is `src.ncols() × src.nrows()`.
    #[target_feature(enable = "avx2,fma")]
    pub(super) unsafe fn transpose(src: MatRef<'_, f64>, mut dst: faer::MatMut<'_, f64>) {
        let (m, n) = (src.nrows(), src.ncols());
        assert!(src.row_stride() == 1 && dst.row_stride() == 1);
        assert!(dst.nrows() == n && dst.ncols() == m);
        let (lds, ldd) = (src.col_stride() as usize, dst.col_stride() as usize);
        let (ps, pd) = (src.as_ptr(), dst.as_mut().as_ptr_mut());
        let mut j = 0;
        // SAFETY (all accesses): i + 4 ≤ m and j + 4 ≤ n in the blocks, i < m and j < n in the
        // edges; dst (j, i) is inside the n × m destination.
        while j + 4 <= n {
            let mut i = 0;
            while i + 4 <= m {
                unsafe {
                    let s = ps.add(j * lds + i);
                    let c0 = _mm256_loadu_pd(s);
                    let c1 = _mm256_loadu_pd(s.add(lds));
                    let c2 = _mm256_loadu_pd(s.add(2 * lds));
                    let c3 = _mm256_loadu_pd(s.add(3 * lds));
                    let t0 = _mm256_unpacklo_pd(c0, c1); // c0[0] c1[0] c0[2] c1[2]
                    let t1 = _mm256_unpackhi_pd(c0, c1); // c0[1] c1[1] c0[3] c1[3]
                    let t2 = _mm256_unpacklo_pd(c2, c3);
                    let t3 = _mm256_unpackhi_pd(c2, c3);
                    let d = pd.add(i * ldd + j);
                    _mm256_storeu_pd(d, _mm256_permute2f128_pd::<0x20>(t0, t2));
                    _mm256_storeu_pd(d.add(ldd), _mm256_permute2f128_pd::<0x20>(t1, t3));
                    _mm256_storeu_pd(d.add(2 * ldd), _mm256_permute2f128_pd::<0x31>(t0, t2));
                    _mm256_storeu_pd(d.add(3 * ldd), _mm256_permute2f128_pd::<0x31>(t1, t3));
                }
                i += 4;
            }
            for i in i..m {
                for jj in j..j + 4 {
                    unsafe { *pd.add(i * ldd + jj) = *ps.add(jj * lds + i) };
                }
            }
            j += 4;
        }
        for j in j..n {
            for i in 0..m {
                unsafe { *pd.add(i * ldd + j) = *ps.add(j * lds + i) };
            }
        }
    }

    /// `Σ a[r] b[r]` over `len` entries behind raw pointers. Safety: AVX2 and FMA; both valid
    /// for `len` reads.
    #[inline(always)]
    unsafe fn dot_raw(a: *const f64, b: *const f64, len: usize) -> f64 {
        let mut acc = [_mm256_setzero_pd(); 2];
        let mut r = 0;
        // SAFETY: r + width ≤ len; the masked tail reads only lanes below len.
        unsafe {
            while r + 8 <= len {
                acc[0] =
                    _mm256_fmadd_pd(_mm256_loadu_pd(a.add(r)), _mm256_loadu_pd(b.add(r)), acc[0]);
                acc[1] = _mm256_fmadd_pd(
                    _mm256_loadu_pd(a.add(r + 4)),
                    _mm256_loadu_pd(b.add(r + 4)),
                    acc[1],
                );
                r += 8;
            }
            while r < len {
                let mk = lanes(len - r);
                acc[0] = _mm256_fmadd_pd(
                    _mm256_maskload_pd(a.add(r), mk),
                    _mm256_maskload_pd(b.add(r), mk),
                    acc[0],
                );
                r += 4;
            }
            hsum(_mm256_add_pd(acc[0], acc[1]))
        }
    }

    /// `out[c] = Σ_r v[r] x_c[r]` for `NC` columns `x_c`, `len` rows, one pass over `v`.
    #[inline(always)]
    unsafe fn dots<const NC: usize>(v: *const f64, x: [*const f64; NC], len: usize) -> [f64; NC] {
        let mut acc = [_mm256_setzero_pd(); NC];
        let mut r = 0;
        // SAFETY: r + 4 ≤ len, or masked lanes below len.
        unsafe {
            while r + 4 <= len {
                let vv = _mm256_loadu_pd(v.add(r));
                for c in 0..NC {
                    acc[c] = _mm256_fmadd_pd(vv, _mm256_loadu_pd(x[c].add(r)), acc[c]);
                }
                r += 4;
            }
            if r < len {
                let mk = lanes(len - r);
                let vv = _mm256_maskload_pd(v.add(r), mk);
                for c in 0..NC {
                    acc[c] = _mm256_fmadd_pd(vv, _mm256_maskload_pd(x[c].add(r), mk), acc[c]);
                }
            }
            let mut out = [0.0; NC];
            if NC == 4 {
                let s = hsum4(acc[0], acc[1 % NC], acc[2 % NC], acc[3 % NC]);
                _mm256_storeu_pd(out.as_mut_ptr(), s);
            } else {
                for c in 0..NC {
                    out[c] = hsum(acc[c]);
                }
            }
            out
        }
    }

    /// `x_c[r] += w[c] v[r]` for `NC` columns, `len` rows, one pass over `v`.
    #[inline(always)]
    unsafe fn axpys<const NC: usize>(w: [f64; NC], v: *const f64, x: [*mut f64; NC], len: usize) {
        let wv: [__m256d; NC] = core::array::from_fn(|c| _mm256_set1_pd(w[c]));
        let mut r = 0;
        // SAFETY: r + 4 ≤ len, or masked lanes below len.
        unsafe {
            while r + 4 <= len {
                let vv = _mm256_loadu_pd(v.add(r));
                for c in 0..NC {
                    let p = x[c].add(r);
                    _mm256_storeu_pd(p, _mm256_fmadd_pd(wv[c], vv, _mm256_loadu_pd(p)));
                }
                r += 4;
            }
            if r < len {
                let mk = lanes(len - r);
                let vv = _mm256_maskload_pd(v.add(r), mk);
                for c in 0..NC {
                    let p = x[c].add(r);
                    let out = _mm256_fmadd_pd(wv[c], vv, _mm256_maskload_pd(p, mk));
                    _mm256_maskstore_pd(p, mk, out);
                }
            }
        }
    }

    /// Applies `H = I − τ [1; v][1; v]ᵀ` (rows `i..`, `v` below row `i`) to `NC` columns.
    #[inline(always)]
    unsafe fn reflect<const NC: usize>(
        t: f64,
        v: *const f64,
        len: usize,
        i: usize,
        cols: [*mut f64; NC],
    ) {
        // SAFETY: every column has rows i..i+1+len; v has len entries.
        unsafe {
            let tails: [*const f64; NC] =
                core::array::from_fn(|c| cols[c].add(i + 1) as *const f64);
            let d = dots::<NC>(v, tails, len);
            let mut w = [0.0; NC];
            for c in 0..NC {
                let head = cols[c].add(i);
                w[c] = t * (*head + d[c]);
                *head -= w[c];
                w[c] = -w[c];
            }
            let tails: [*mut f64; NC] = core::array::from_fn(|c| cols[c].add(i + 1));
            axpys::<NC>(w, v, tails, len);
        }
    }

    /// Householder QR in place (see `super::householder_qr`), the reflector applied to four
    /// trailing columns per pass. Safety: AVX2 and FMA.
    #[target_feature(enable = "avx2,fma")]
    pub(super) unsafe fn householder_qr(
        mut a: faer::MatMut<'_, f64>,
        tau: &mut [f64],
        tol: f64,
    ) -> Result<(), usize> {
        let (n, m) = (a.nrows(), a.ncols());
        assert!(a.row_stride() == 1 && m <= n && tau.len() >= m);
        let lda = a.col_stride() as usize;
        let p = a.as_mut().as_ptr_mut();
        for i in 0..m {
            // SAFETY: column i has n rows; i < m ≤ n.
            unsafe {
                let ci = p.add(i * lda);
                let len = n - i - 1;
                let alpha = *ci.add(i);
                let tail2 = dot_raw(ci.add(i + 1), ci.add(i + 1), len);
                let norm = (alpha * alpha + tail2).sqrt();
                // Also rejects NaN.
                if norm.is_nan() || norm <= tol {
                    return Err(i);
                }
                let beta = if alpha > 0.0 { -norm } else { norm };
                let t = (beta - alpha) / beta;
                tau[i] = t;
                let inv = 1.0 / (alpha - beta);
                *ci.add(i) = beta;
                for r in 0..len {
                    *ci.add(i + 1 + r) *= inv;
                }
                let v = ci.add(i + 1) as *const f64;
                let mut j = i + 1;
                while j + 4 <= m {
                    let cols = core::array::from_fn(|c| p.add((j + c) * lda));
                    reflect::<4>(t, v, len, i, cols);
                    j += 4;
                }
                match m - j {
                    3 => reflect::<3>(t, v, len, i, core::array::from_fn(|c| p.add((j + c) * lda))),
                    2 => reflect::<2>(t, v, len, i, core::array::from_fn(|c| p.add((j + c) * lda))),
                    1 => reflect::<1>(t, v, len, i, [p.add(j * lda)]),
                    _ => {}
                }
            }
        }
        Ok(())
    }

    /// The WY triangle (see `super::wy_triangle`), the products `V[:, ..i]ᵀ v_i` four columns
    /// per pass. Safety: AVX2 and FMA.
    #[target_feature(enable = "avx2,fma")]
    pub(super) unsafe fn wy_triangle(
        v: MatRef<'_, f64>,
        tau: &[f64],
        mut t: faer::MatMut<'_, f64>,
        y: &mut [f64],
    ) {
        let (n, m) = (v.nrows(), v.ncols());
        assert!(v.row_stride() == 1 && t.row_stride() == 1);
        assert!(t.nrows() >= m && t.ncols() >= m && y.len() >= m && tau.len() >= m);
        let (ldv, ldt) = (v.col_stride() as usize, t.col_stride() as usize);
        let pv = v.as_ptr();
        let pt = t.as_mut().as_ptr_mut();
        for i in 0..m {
            // SAFETY: columns of V have n rows (from row i: n − i); T is at least m × m.
            unsafe {
                let vi = pv.add(i * ldv + i);
                let len = n - i;
                let mut k = 0;
                while k + 4 <= i {
                    let cols = core::array::from_fn(|c| pv.add((k + c) * ldv + i));
                    let d = dots::<4>(vi, cols, len);
                    y[k..k + 4].copy_from_slice(&d);
                    k += 4;
                }
                while k < i {
                    y[k] = dot_raw(pv.add(k * ldv + i), vi, len);
                    k += 1;
                }
                // T[..i, i] = −τ_i T[..i, ..i] y, by columns of the triangle.
                let ti = pt.add(i * ldt);
                for r in 0..i {
                    *ti.add(r) = 0.0;
                }
                for (k, &yk) in y.iter().enumerate().take(i) {
                    axpys::<1>([-tau[i] * yk], pt.add(k * ldt), [ti], k + 1);
                }
                *ti.add(i) = tau[i];
            }
        }
    }

    /// `ct[:, i] = Σ_k A[i, k] bt[:, k]` (`(A B)ᵀ` with `bt = Bᵀ`) over the non-zeros of `A`
    /// (NaN counts as non-zero), gathered column by column into `sp`. Safety: AVX2 and FMA;
    /// `ct` is `bt.nrows() × A.nrows()`, `bt` has `A.ncols()` columns, all with unit row stride,
    /// `sp` sized for `A`.
    #[target_feature(enable = "avx2,fma")]
    pub(super) unsafe fn sparse_rows_times(
        mut ct: faer::MatMut<'_, f64>,
        a: MatRef<'_, f64>,
        bt: MatRef<'_, f64>,
        sp: &mut super::SparseRows,
    ) {
        let (rows, k) = (a.nrows(), a.ncols());
        let len = bt.nrows();
        assert!(a.row_stride() == 1 && bt.row_stride() == 1 && ct.row_stride() == 1);
        assert!(bt.ncols() == k && ct.nrows() == len && ct.ncols() == rows);
        let groups = rows.div_ceil(4);
        assert!(sp.cnt.len() >= rows && sp.off.len() >= rows * k && sp.val.len() >= rows * k);
        assert!(sp.aoff.len() >= rows * k && sp.bits.len() >= groups * k);
        let (lda, ldb, ldc) = (
            a.col_stride() as usize,
            bt.col_stride() as usize,
            ct.col_stride() as usize,
        );
        let (pa, pb, pc) = (a.as_ptr(), bt.as_ptr(), ct.as_mut().as_ptr_mut());
        let zero = _mm256_setzero_pd();
        // The pattern of A (exact zeros; NaN counts as non-zero), compared with the one the
        // row lists were built for: a robot's T keeps its structure from tick to tick, so the
        // lists are usually only refreshed with the new values.
        let key = Some((rows, k, lda, ldb));
        let mut same = sp.key == key;
        let full = rows / 4;
        // SAFETY: a lane mask (no memory access).
        let tail = unsafe { lanes(rows % 4) };
        for kk in 0..k {
            let (ck, bk) = (
                pa.wrapping_add(kk * lda),
                &mut sp.bits[kk * groups..(kk + 1) * groups],
            );
            for (g, slot) in bk.iter_mut().enumerate() {
                // SAFETY: rows 4g..4g+4 ≤ rows for g < full; the tail group is masked.
                let b = unsafe {
                    let nz = if g < full {
                        _mm256_cmp_pd::<_CMP_NEQ_UQ>(_mm256_loadu_pd(ck.add(4 * g)), zero)
                    } else {
                        let x = _mm256_maskload_pd(ck.add(4 * g), tail);
                        _mm256_and_pd(
                            _mm256_cmp_pd::<_CMP_NEQ_UQ>(x, zero),
                            _mm256_castsi256_pd(tail),
                        )
                    };
                    _mm256_movemask_pd(nz) as u8
                };
                same &= *slot == b;
                *slot = b;
            }
        }
        let cnt = &mut sp.cnt[..rows];
        let (off, val, aoff) = (
            sp.off.as_mut_ptr(),
            sp.val.as_mut_ptr(),
            sp.aoff.as_mut_ptr(),
        );
        if same {
            for (i, &nnz) in cnt.iter().enumerate() {
                for e in i * k..i * k + nnz {
                    // SAFETY: the listed offsets are entries of A (same shape and strides).
                    unsafe { *val.add(e) = *pa.add(*aoff.add(e)) };
                }
            }
        } else {
            // Row lists: for row i, entries i·k .. i·k + cnt[i] of `off` (offset of bt's
            // column), `val` (the entry of A) and `aoff` (its offset in A).
            cnt.fill(0);
            for kk in 0..k {
                for g in 0..groups {
                    let mut bits = sp.bits[kk * groups + g] as u32;
                    while bits != 0 {
                        let r = 4 * g + bits.trailing_zeros() as usize;
                        bits &= bits - 1;
                        let slot = r * k + cnt[r];
                        // SAFETY: r < rows and cnt[r] < k, so slot < rows · k.
                        unsafe {
                            *off.add(slot) = kk * ldb;
                            *aoff.add(slot) = kk * lda + r;
                            *val.add(slot) = *pa.add(kk * lda + r);
                        }
                        cnt[r] += 1;
                    }
                }
            }
            sp.key = key;
        }
        for (i, &nnz) in cnt.iter().enumerate() {
            // SAFETY: the lists hold columns of bt (offsets kk·ldb, kk < k); r + lane < len.
            unsafe {
                let out = pc.add(i * ldc);
                let (oi, vi) = (off.add(i * k) as *const usize, val.add(i * k) as *const f64);
                let mut r = 0;
                while r < len {
                    let w = (len - r).min(32);
                    let (nv, masked) = (w.div_ceil(4), w % 4 != 0);
                    let b = pb.add(r);
                    let o = out.add(r);
                    let t = lanes(w % 4);
                    match (nv, masked) {
                        (8, false) => rows_acc::<8, false>(nnz, oi, vi, b, o, t),
                        (8, true) => rows_acc::<8, true>(nnz, oi, vi, b, o, t),
                        (7, false) => rows_acc::<7, false>(nnz, oi, vi, b, o, t),
                        (7, true) => rows_acc::<7, true>(nnz, oi, vi, b, o, t),
                        (6, false) => rows_acc::<6, false>(nnz, oi, vi, b, o, t),
                        (6, true) => rows_acc::<6, true>(nnz, oi, vi, b, o, t),
                        (5, false) => rows_acc::<5, false>(nnz, oi, vi, b, o, t),
                        (5, true) => rows_acc::<5, true>(nnz, oi, vi, b, o, t),
                        (4, false) => rows_acc::<4, false>(nnz, oi, vi, b, o, t),
                        (4, true) => rows_acc::<4, true>(nnz, oi, vi, b, o, t),
                        (3, false) => rows_acc::<3, false>(nnz, oi, vi, b, o, t),
                        (3, true) => rows_acc::<3, true>(nnz, oi, vi, b, o, t),
                        (2, false) => rows_acc::<2, false>(nnz, oi, vi, b, o, t),
                        (2, true) => rows_acc::<2, true>(nnz, oi, vi, b, o, t),
                        (1, false) => rows_acc::<1, false>(nnz, oi, vi, b, o, t),
                        _ => rows_acc::<1, true>(nnz, oi, vi, b, o, t),
                    }
                    r += 32;
                }
            }
        }
    }

    /// `out[..4·NV] = Σ_e val[e] b[off[e] ..]` over `nnz` list entries, the last vector masked
    /// by `tail` when `MASKED`. Safety: every `b + off[e]` and `out` hold the `4·NV` (masked)
    /// entries.
    #[inline(always)]
    unsafe fn rows_acc<const NV: usize, const MASKED: bool>(
        nnz: usize,
        off: *const usize,
        val: *const f64,
        b: *const f64,
        out: *mut f64,
        tail: __m256i,
    ) {
        let mut acc = [_mm256_setzero_pd(); NV];
        // SAFETY: see the function contract.
        unsafe {
            for e in 0..nnz {
                let s = _mm256_broadcast_sd(&*val.add(e));
                let be = b.add(*off.add(e));
                for (v, accv) in acc.iter_mut().enumerate() {
                    let x = if MASKED && v == NV - 1 {
                        _mm256_maskload_pd(be.add(4 * v), tail)
                    } else {
                        _mm256_loadu_pd(be.add(4 * v))
                    };
                    *accv = _mm256_fmadd_pd(s, x, *accv);
                }
            }
            for (v, &accv) in acc.iter().enumerate() {
                if MASKED && v == NV - 1 {
                    _mm256_maskstore_pd(out.add(4 * v), tail, accv);
                } else {
                    _mm256_storeu_pd(out.add(4 * v), accv);
                }
            }
        }
    }

    /// `out[i] += Σ_j M[i, j]²`. Safety: AVX2 and FMA; `out` has `M.nrows()` entries.
    #[target_feature(enable = "avx2,fma")]
    pub(super) unsafe fn add_row_squares(m: MatRef<'_, f64>, out: &mut [f64]) {
        let (rows, cols) = (m.nrows(), m.ncols());
        assert!(m.row_stride() == 1 && out.len() >= rows);
        let ld = m.col_stride() as usize;
        let (pm, po) = (m.as_ptr(), out.as_mut_ptr());
        // Blocks of 16 rows accumulated in registers across all columns.
        let mut r = 0;
        while r < rows {
            let w = (rows - r).min(16);
            let mk: [__m256i; 4] =
                core::array::from_fn(|v| unsafe { lanes(w.saturating_sub(4 * v)) });
            // SAFETY: masked lanes stay below `rows`; j < cols.
            unsafe {
                let mut acc: [__m256d; 4] =
                    core::array::from_fn(|v| _mm256_maskload_pd(po.wrapping_add(r + 4 * v), mk[v]));
                for j in 0..cols {
                    let c = pm.add(j * ld + r);
                    for v in 0..4 {
                        let x = _mm256_maskload_pd(c.wrapping_add(4 * v), mk[v]);
                        acc[v] = _mm256_fmadd_pd(x, x, acc[v]);
                    }
                }
                for v in 0..4 {
                    _mm256_maskstore_pd(po.wrapping_add(r + 4 * v), mk[v], acc[v]);
                }
            }
            r += 16;
        }
    }

    /// `x ← L⁻¹ x` (column-oriented forward substitution). Safety: AVX2 and FMA; `L` has at
    /// least `x.len()` rows and columns, unit row stride.
    #[target_feature(enable = "avx2,fma")]
    pub(super) unsafe fn trsv_lower(l: MatRef<'_, f64>, x: &mut [f64]) {
        let n = x.len();
        let (ld, pl, px) = (l.col_stride() as usize, l.as_ptr(), x.as_mut_ptr());
        for k in 0..n {
            // SAFETY: column k has rows k..n; x has n entries.
            unsafe {
                let ck = pl.add(k * ld + k);
                let xk = *px.add(k) / *ck;
                *px.add(k) = xk;
                axpys::<1>([-xk], ck.add(1), [px.add(k + 1)], n - k - 1);
            }
        }
    }

    /// `x ← L⁻ᵀ x` (dot-oriented back substitution). Safety: as [`trsv_lower`].
    #[target_feature(enable = "avx2,fma")]
    pub(super) unsafe fn trsv_lower_t(l: MatRef<'_, f64>, x: &mut [f64]) {
        let n = x.len();
        let (ld, pl, px) = (l.col_stride() as usize, l.as_ptr(), x.as_mut_ptr());
        for k in (0..n).rev() {
            // SAFETY: column k has rows k..n; x has n entries.
            unsafe {
                let ck = pl.add(k * ld + k);
                let s = *px.add(k) - dot_raw(ck.add(1), px.add(k + 1), n - k - 1);
                *px.add(k) = s / *ck;
            }
        }
    }

    /// The first column of `M` holding a non-finite entry. Safety: AVX2.
    #[target_feature(enable = "avx2,fma")]
    pub(super) unsafe fn first_non_finite_col(m: MatRef<'_, f64>) -> Option<usize> {
        let (rows, cols) = (m.nrows(), m.ncols());
        if rows == 0 {
            return None;
        }
        assert!(m.row_stride() == 1);
        let ld = m.col_stride() as usize;
        let pm = m.as_ptr();
        let zero = _mm256_setzero_pd();
        let tail = unsafe { lanes(rows % 4) };
        for j in 0..cols {
            // SAFETY: column j holds `rows` entries; the tail is masked.
            unsafe {
                let c = pm.add(j * ld);
                // x · 0 is NaN exactly for ±∞ and NaN; summing keeps the NaN.
                let mut acc = [zero; 4];
                let mut r = 0;
                while r + 16 <= rows {
                    for (v, a) in acc.iter_mut().enumerate() {
                        *a = _mm256_fmadd_pd(_mm256_loadu_pd(c.add(r + 4 * v)), zero, *a);
                    }
                    r += 16;
                }
                let mut acc =
                    _mm256_add_pd(_mm256_add_pd(acc[0], acc[1]), _mm256_add_pd(acc[2], acc[3]));
                while r + 4 <= rows {
                    acc = _mm256_fmadd_pd(_mm256_loadu_pd(c.add(r)), zero, acc);
                    r += 4;
                }
                if r < rows {
                    acc = _mm256_fmadd_pd(_mm256_maskload_pd(c.add(r), tail), zero, acc);
                }
                if hsum(acc) != 0.0 {
                    return Some(j);
                }
            }
        }
        None
    }
}

#[cfg(test)]
#[path = "kernels_tests.rs"]
mod props;

#[cfg(test)]
mod tests {
    use super::*;
    use faer::Mat;

    #[test]
    fn gemm_matches_the_naive_product_on_every_edge_shape() {
        for (m, k, n) in [
            (1, 1, 1),
            (7, 3, 5),
            (8, 4, 4),
            (50, 18, 32),
            (17, 9, 6),
            (3, 0, 2),
        ] {
            let a = Mat::from_fn(m, k, |i, j| ((i * 31 + j * 7) % 13) as f64 - 6.0);
            let b = Mat::from_fn(k, n, |i, j| ((i * 5 + j * 11) % 9) as f64 * 0.5 - 2.0);
            let mut c = Mat::from_fn(m, n, |i, j| (i + j) as f64);
            let want = Mat::from_fn(m, n, |i, j| {
                (i + j) as f64 - 1.5 * (0..k).map(|l| a[(i, l)] * b[(l, j)]).sum::<f64>()
            });
            gemm(c.as_mut(), a.as_ref(), b.as_ref(), -1.5);
            assert!((&c - &want).norm_max() < 1e-12, "{m}x{k}x{n}");
            // Views with a column stride larger than their row count.
            let mut big = Mat::<f64>::zeros(m + 3, n);
            gemm(big.as_mut().subrows_mut(1, m), a.as_ref(), b.as_ref(), 1.0);
            let want = &a * &b;
            assert!((big.as_ref().subrows(1, m) - &want).norm_max() < 1e-12);
        }
        // The lower triangle of a Gram product.
        for (p, k) in [(32, 38), (13, 5), (4, 9)] {
            let a = Mat::from_fn(p, k, |i, j| ((i * 3 + j * 17) % 11) as f64 - 5.0);
            let at = a.transpose().to_owned();
            let mut c = Mat::<f64>::zeros(p, p);
            gemm_lower(c.as_mut(), a.as_ref(), at.as_ref(), 2.0);
            let want = &a * &at * faer::Scale(2.0);
            for j in 0..p {
                for i in j..p {
                    assert!(
                        (c[(i, j)] - want[(i, j)]).abs() < 1e-12,
                        "{p}x{k} ({i}, {j})"
                    );
                }
            }
        }
    }

    #[test]
    fn transposed_views_sparse_rows_and_row_squares_match_naive() {
        // gemm with a transposed (unit column stride) right operand, overwriting.
        for (m, k, n) in [(13, 7, 9), (32, 18, 32), (5, 3, 1), (50, 18, 6)] {
            let a = Mat::from_fn(m, k, |i, j| ((i * 7 + j * 3) % 11) as f64 - 5.0);
            let bt = Mat::from_fn(n, k, |i, j| ((i * 5 + j * 13) % 7) as f64 * 0.5 - 1.5);
            let mut c = Mat::from_fn(m, n, |i, j| (i * j) as f64);
            gemm_over(c.as_mut(), a.as_ref(), bt.as_ref().transpose(), 2.0);
            let want = &a * bt.transpose() * faer::Scale(2.0);
            assert!((&c - &want).norm_max() < 1e-12, "{m}x{k}x{n}");
            let mut t = Mat::<f64>::zeros(n, m);
            transpose(c.as_ref(), t.as_mut());
            assert!((t.transpose() - &c).norm_max() == 0.0);
        }
        // Sparse rows: the pattern changes between calls (lists rebuilt), then only values.
        let (r, k, len) = (11, 9, 37);
        let bt = Mat::from_fn(len, k, |i, j| ((i * 3 + j * 7) % 13) as f64 - 6.0);
        let mut sp = SparseRows::new(r, k);
        for round in 0..4 {
            let a = Mat::from_fn(r, k, |i, j| {
                let keep = (i + j + round / 2) % 3 != 0;
                if keep {
                    (i as f64 - j as f64) * 0.25 + round as f64
                } else {
                    0.0
                }
            });
            let mut ct = Mat::<f64>::zeros(len, r);
            sparse_rows_times(ct.as_mut(), a.as_ref(), bt.as_ref(), &mut sp);
            let want = (&a * bt.transpose()).transpose().to_owned();
            assert!((&ct - &want).norm_max() < 1e-12, "round {round}");
        }
        let m = Mat::from_fn(21, 5, |i, j| (i as f64 - 2.0 * j as f64) * 0.5);
        let mut out = vec![1.0; 21];
        add_row_squares(m.as_ref(), &mut out);
        for (i, &o) in out.iter().enumerate() {
            let e = 1.0 + (0..5).map(|j| m[(i, j)] * m[(i, j)]).sum::<f64>();
            assert!((o - e).abs() < 1e-12);
        }
    }

    #[test]
    fn kernels_match_naive() {
        let n = 13;
        let m = Mat::<f64>::from_fn(n, 6, |i, j| ((i * 31 + j * 17) % 11) as f64 - 5.0);
        let x: Vec<f64> = (0..6).map(|j| j as f64 * 0.5 - 1.0).collect();
        let mut y = vec![1.0; n];
        gemv_n(&mut y, m.as_ref(), &x, 2.0);
        for i in 0..n {
            let e: f64 = 1.0 + 2.0 * (0..6).map(|j| m[(i, j)] * x[j]).sum::<f64>();
            assert!((y[i] - e).abs() < 1e-12);
        }
        let mut z = vec![0.0; 6];
        gemv_t(&mut z, m.as_ref(), &y, 1.0, false);
        for j in 0..6 {
            let e: f64 = (0..n).map(|i| m[(i, j)] * y[i]).sum();
            assert!((z[j] - e).abs() < 1e-9);
        }
        let bad = Mat::<f64>::from_fn(7, 5, |i, j| match (i, j) {
            (6, 3) => f64::NAN,
            (2, 4) => f64::INFINITY,
            _ => 1.0,
        });
        assert_eq!(first_non_finite_col(bad.as_ref()), Some(3));
        assert_eq!(first_non_finite_col(m.as_ref()), None);
        // Bordered Cholesky: T = [H; B] with H = MᵀM + I (M 30 × 23), B with 11 rows.
        let k = 23;
        let big = Mat::<f64>::from_fn(30, k, |i, j| (((i * 37 + j * 11) % 17) as f64 - 8.0) / 8.0);
        let mut t = Mat::<f64>::zeros(k + 11, k);
        for i in 0..k {
            for j in 0..k {
                t[(i, j)] = (0..30).map(|r| big[(r, i)] * big[(r, j)]).sum::<f64>();
            }
            for r in 0..11 {
                t[(k + r, i)] = ((r * 5 + i) % 7) as f64 - 3.0;
            }
        }
        let h = t.clone();
        let mut lrow = vec![0.0; 4 * k];
        bordered_cholesky(t.as_mut(), k, 1.0, &mut lrow).unwrap();
        for i in 0..k {
            for j in 0..=i {
                let s: f64 = (0..=j).map(|p| t[(i, p)] * t[(j, p)]).sum();
                let e = h[(i, j)] + if i == j { 1.0 } else { 0.0 };
                assert!((s - e).abs() < 1e-9 * (1.0 + e.abs()));
            }
        }
        // Row k holds b L⁻ᵀ: (b L⁻ᵀ) Lᵀ = b.
        for r in k..k + 11 {
            for j in 0..k {
                let s: f64 = (0..=j).map(|p| t[(r, p)] * t[(j, p)]).sum();
                assert!((s - h[(r, j)]).abs() < 1e-9);
            }
        }
        let mut v: Vec<f64> = (0..k).map(|i| i as f64 + 1.0).collect();
        let v0 = v.clone();
        trsv_lower(t.as_ref().subrows(0, k), &mut v);
        trsv_lower_t(t.as_ref().subrows(0, k), &mut v);
        // Now v = (H + I)⁻¹ v0.
        for i in 0..k {
            let s: f64 = (0..k)
                .map(|j| (h[(i, j)] + if i == j { 1.0 } else { 0.0 }) * v[j])
                .sum();
            assert!((s - v0[i]).abs() < 1e-9);
        }
    }
}
