//! Synthetic QPs for tests and benchmarks (deterministic, dependency-free pseudo-randomness).

use super::problem::QpProblem;

/// SplitMix64 pseudo-random generator.
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    /// A generator from a seed.
    pub fn new(seed: u64) -> Self {
        Self(seed ^ 0x9E37_79B9_7F4A_7C15)
    }
    /// Next raw 64-bit value.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in `[0, 1)`.
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
    /// Uniform in `[lo, hi)`.
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }
    /// Standard normal (Box–Muller).
    pub fn normal(&mut self) -> f64 {
        let u1 = self.uniform().max(1e-300);
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

/// A QP together with a known optimal primal-dual pair.
#[derive(Clone, Debug)]
pub struct PlantedQp {
    /// The problem.
    pub qp: QpProblem,
    /// Its unique minimiser.
    pub x: Vec<f64>,
    /// Equality multipliers at `x` (sign convention of [`super::backend`]).
    pub y_eq: Vec<f64>,
    /// Inequality multipliers at `x`.
    pub y_in: Vec<f64>,
    /// Number of active inequality sides.
    pub active: usize,
}

/// A random strictly convex QP with a planted solution: `H = M Mᵀ / n + 0.1 I`, Gaussian `A`,
/// `C`; about `active_fraction` of the inequality rows are active at the solution (strictly
/// complementary), the others have slack in `[0.1, 1]`; about 20 % of the rows are one-sided.
pub fn planted_qp(
    seed: u64,
    n: usize,
    m_eq: usize,
    m_in: usize,
    active_fraction: f64,
) -> PlantedQp {
    let mut rng = Rng::new(seed);
    let mut qp = QpProblem::new(n, m_eq, m_in);
    {
        let mut m = vec![0.0; n * n];
        for v in &mut m {
            *v = rng.normal();
        }
        let mut h = qp.h_mut();
        for i in 0..n {
            for j in 0..n {
                let mut s = 0.0;
                for k in 0..n {
                    s += m[i * n + k] * m[j * n + k];
                }
                h[(i, j)] = s / n as f64 + if i == j { 0.1 } else { 0.0 };
            }
        }
    }
    {
        let mut a = qp.a_mut();
        for i in 0..m_eq {
            for j in 0..n {
                a[(i, j)] = rng.normal();
            }
        }
    }
    {
        let mut c = qp.c_mut();
        for i in 0..m_in {
            for j in 0..n {
                c[(i, j)] = rng.normal();
            }
        }
    }
    let x: Vec<f64> = (0..n).map(|_| rng.normal()).collect();
    let y_eq: Vec<f64> = (0..m_eq).map(|_| rng.normal()).collect();
    let mut y_in = vec![0.0; m_in];
    let mut active = 0;
    for i in 0..m_eq {
        qp.b_mut()[i] = super::problem::row_dot(qp.a(), i, &x);
    }
    for (i, yi) in y_in.iter_mut().enumerate() {
        let v = super::problem::row_dot(qp.c(), i, &x);
        let (mut l, mut u) = (v - rng.range(0.1, 1.0), v + rng.range(0.1, 1.0));
        if rng.uniform() < active_fraction {
            active += 1;
            if rng.uniform() < 0.5 {
                l = v;
                *yi = -rng.range(0.5, 2.0);
            } else {
                u = v;
                *yi = rng.range(0.5, 2.0);
            }
        }
        let one_sided = rng.uniform();
        if one_sided < 0.1 && *yi <= 0.0 {
            u = f64::INFINITY;
        } else if one_sided < 0.2 && *yi >= 0.0 {
            l = f64::NEG_INFINITY;
        }
        qp.l_mut()[i] = l;
        qp.u_mut()[i] = u;
    }
    // g = −(H x + Aᵀ y_eq + Cᵀ y_in) makes (x, y) a KKT point.
    let mut hx = vec![0.0; n];
    qp.h_times(&x, &mut hx);
    for (j, &hxj) in hx.iter().enumerate() {
        let mut s = hxj;
        for (i, &y) in y_eq.iter().enumerate() {
            s += qp.a()[(i, j)] * y;
        }
        for (i, &y) in y_in.iter().enumerate() {
            s += qp.c()[(i, j)] * y;
        }
        qp.g_mut()[j] = -s;
    }
    PlantedQp {
        qp,
        x,
        y_eq,
        y_in,
        active,
    }
}

/// Number of variables of [`wbc_like`] (TSID's TALOS standing size: 38 accelerations + 24
/// corner-force components).
pub const WBC_N: usize = 62;
/// Equalities of [`wbc_like`]: 6 floating-base dynamics rows + 12 contact rows.
pub const WBC_M_EQ: usize = 18;
/// Inequalities of [`wbc_like`]: per foot 16 friction-pyramid rows + 1 normal-force-sum bound.
pub const WBC_M_IN: usize = 34;

/// A whole-body-control-shaped QP with TSID's TALOS standing sizes (62 / 18 / 34): variables
/// `[v̇ (38); f (8 corners × 3)]`, floating-base dynamics and contact-acceleration equalities,
/// μ = 0.3 friction pyramids per corner and `5 ≤ Σ f_z ≤ 1000` N per foot, a least-squares task
/// cost on `v̇` plus posture (1e-3) and force (1e-5) regularisation. `effort` scales the task
/// references (larger → more friction rows active). Feasible by construction.
pub fn wbc_like(seed: u64, effort: f64) -> QpProblem {
    const NV: usize = 38;
    let mut rng = Rng::new(seed);
    let mut qp = QpProblem::new(WBC_N, WBC_M_EQ, WBC_M_IN);
    let mu = 0.3;
    let corners = [[0.1, 0.065], [0.1, -0.065], [-0.1, 0.065], [-0.1, -0.065]];
    // Corner positions relative to the base (two feet ±0.1 m in y, 1 m below).
    let mut pos = [[0.0; 3]; 8];
    for foot in 0..2 {
        let y0 = if foot == 0 { 0.1 } else { -0.1 };
        for (k, c) in corners.iter().enumerate() {
            pos[4 * foot + k] = [c[0], y0 + c[1], -1.0];
        }
    }
    // A "feasible" reference: a small v̇ and forces inside the pyramids.
    let mut x0 = vec![0.0; WBC_N];
    for v in x0.iter_mut().take(NV) {
        *v = 0.1 * rng.normal();
    }
    for k in 0..8 {
        let fz = 90.27 * 9.81 / 8.0 * rng.range(0.7, 1.3);
        x0[NV + 3 * k] = mu * fz * rng.range(-0.5, 0.5);
        x0[NV + 3 * k + 1] = mu * fz * rng.range(-0.5, 0.5);
        x0[NV + 3 * k + 2] = fz;
    }
    {
        let mut a = qp.a_mut();
        // Floating-base rows: M_fb v̇ − Σ_k [I; [p_k]×] f_k = −h_fb.
        for i in 0..6 {
            for j in 0..NV {
                let base = if j < 6 {
                    if i == j {
                        10.0
                    } else {
                        0.0
                    }
                } else {
                    0.0
                };
                a[(i, j)] = base + rng.normal();
            }
        }
        for (k, p) in pos.iter().enumerate() {
            let col = NV + 3 * k;
            for d in 0..3 {
                a[(d, col + d)] = -1.0;
            }
            // Torque rows: −(p × f).
            a[(3, col + 1)] = p[2];
            a[(3, col + 2)] = -p[1];
            a[(4, col)] = -p[2];
            a[(4, col + 2)] = p[0];
            a[(5, col)] = p[1];
            a[(5, col + 1)] = -p[0];
        }
        // Contact rows: J_c v̇ = −J̇ v (two 6D feet), sparse legs.
        for i in 6..18 {
            let foot = (i - 6) / 6;
            for j in 0..NV {
                let in_leg = j < 6 || (6 + 6 * foot..12 + 6 * foot).contains(&j);
                a[(i, j)] = if in_leg { rng.normal() } else { 0.0 };
            }
        }
    }
    for i in 0..WBC_M_EQ {
        qp.b_mut()[i] = super::problem::row_dot(qp.a(), i, &x0);
    }
    {
        let mut c = qp.c_mut();
        let mut row = 0;
        for foot in 0..2 {
            for k in 0..4 {
                let col = NV + 3 * (4 * foot + k);
                for (t, sgn) in [(0, 1.0), (0, -1.0), (1, 1.0), (1, -1.0)] {
                    c[(row, col + t)] = sgn;
                    c[(row, col + 2)] = -mu;
                    row += 1;
                }
            }
            for k in 0..4 {
                c[(row, NV + 3 * (4 * foot + k) + 2)] = 1.0;
            }
            row += 1;
        }
    }
    {
        let (l, u) = qp.bounds_mut();
        for foot in 0..2 {
            for r in 0..16 {
                l[17 * foot + r] = f64::NEG_INFINITY;
                u[17 * foot + r] = 0.0;
            }
            l[17 * foot + 16] = 5.0;
            u[17 * foot + 16] = 1000.0;
        }
    }
    // Cost: Σ tasks ‖J v̇ − a_ref‖² + 1e-3 ‖v̇‖² + 1e-5 ‖f‖².
    let ntask = 24;
    let mut jt = vec![0.0; ntask * NV];
    for v in &mut jt {
        *v = rng.normal();
    }
    let aref: Vec<f64> = (0..ntask).map(|_| effort * rng.normal()).collect();
    {
        let mut h = qp.h_mut();
        for i in 0..NV {
            for j in 0..NV {
                let mut s = 0.0;
                for t in 0..ntask {
                    s += jt[t * NV + i] * jt[t * NV + j];
                }
                h[(i, j)] = s + if i == j { 1e-3 } else { 0.0 };
            }
        }
        for i in NV..WBC_N {
            h[(i, i)] = 1e-5;
        }
    }
    for j in 0..NV {
        let mut s = 0.0;
        for t in 0..ntask {
            s -= jt[t * NV + j] * aref[t];
        }
        qp.g_mut()[j] = s;
    }
    qp
}
