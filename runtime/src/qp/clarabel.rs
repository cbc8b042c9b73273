//! Conic QP backend on the `clarabel` interior-point solver (exact second-order cones).
//!
//! The problem is mapped to clarabel's form `min ½xᵀPx + qᵀx, A x + s = b, s ∈ K` with the
//! stacked rows
//!
//! ```text
//! [  A ] x + s = [  b ]   s ∈ {0}          (equalities)
//! [  C ]         [  u ]   s ≥ 0            (rows with finite u)
//! [ −C ]         [ −l ]   s ≥ 0            (rows with finite l)
//! [ −K ]         [  d ]   s ∈ SOC(d_k)     (one block per cone)
//! ```
//!
//! and `P` the upper triangle of `H` (read from its lower triangle). The CSC structure and the
//! clarabel solver are built once; each solve only overwrites values through clarabel's
//! `update_P` / `update_q` / `update_A` / `update_b` (presolve and zero-dropping are disabled so
//! that these updates are always accepted). The structure is rebuilt (allocating) only when the
//! set of finite bounds changes or, with [`ClarabelOptions::sparse_pattern`], when an entry
//! outside the recorded sparsity pattern becomes non-zero; [`ClarabelBackend::rebuilds`] counts
//! these.
//!
//! # Allocation
//!
//! clarabel 0.11 has no warm start and is not allocation-free: each `solve()` call allocates
//! exactly once (its timers insert into a `HashMap`; no setting avoids it). On a steady
//! structure [`QpBackend::solve`] of this backend therefore performs exactly
//! [`ALLOCATIONS_PER_SOLVE`] heap allocation, pinned by `runtime/tests/qp_alloc.rs`.

use super::backend::{check_dims, ConstraintRef, Duals, Numerical, QpBackend, QpError, SolveInfo};
use super::problem::QpProblem;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};

/// Heap allocations made by one steady-state [`ClarabelBackend`] solve (clarabel's timers).
pub const ALLOCATIONS_PER_SOLVE: usize = 1;

/// Settings of the clarabel backend.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClarabelOptions {
    /// Interior-point iteration cap.
    pub max_iter: u32,
    /// Absolute duality-gap tolerance.
    pub tol_gap_abs: f64,
    /// Relative duality-gap tolerance.
    pub tol_gap_rel: f64,
    /// Primal/dual feasibility tolerance.
    pub tol_feas: f64,
    /// Use the non-zero pattern of the problem at construction (rebuilt if it grows) instead of
    /// a dense pattern.
    pub sparse_pattern: bool,
    /// A result violating a constraint by more than this is an error, never a success.
    pub residual_tol: f64,
}

impl Default for ClarabelOptions {
    fn default() -> Self {
        Self {
            max_iter: 200,
            tol_gap_abs: 1e-10,
            tol_gap_rel: 1e-10,
            tol_feas: 1e-10,
            sparse_pattern: true,
            residual_tol: 1e-6,
        }
    }
}

/// Where a stacked clarabel row comes from.
#[derive(Clone, Copy, Debug)]
enum Src {
    Eq(usize),
    Up(usize),
    Lo(usize),
    Cone(usize),
}

/// QP backend on clarabel: supports the second-order cones, allocates once per solve.
pub struct ClarabelBackend {
    n: usize,
    m_eq: usize,
    m_in: usize,
    cone_dims: Vec<usize>,
    opts: ClarabelOptions,
    solver: Option<DefaultSolver<f64>>,
    rows: Vec<Src>,
    l_finite: Vec<bool>,
    u_finite: Vec<bool>,
    p_colptr: Vec<usize>,
    p_rowval: Vec<usize>,
    a_colptr: Vec<usize>,
    a_rowval: Vec<usize>,
    p_vals: Vec<f64>,
    a_vals: Vec<f64>,
    q: Vec<f64>,
    bvec: Vec<f64>,
    rebuilds: usize,
    ax: Vec<f64>,
    cxs: Vec<f64>,
    kx: Vec<f64>,
    duals: Duals,
    conflicts: Vec<ConstraintRef>,
}

impl std::fmt::Debug for ClarabelBackend {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ClarabelBackend")
            .field("n", &self.n)
            .field("rows", &self.rows.len())
            .field("nnz_p", &self.p_rowval.len())
            .field("nnz_a", &self.a_rowval.len())
            .field("rebuilds", &self.rebuilds)
            .finish()
    }
}

fn value(qp: &QpProblem, src: Src, j: usize) -> f64 {
    match src {
        Src::Eq(i) => qp.a()[(i, j)],
        Src::Up(i) => qp.c()[(i, j)],
        Src::Lo(i) => -qp.c()[(i, j)],
        Src::Cone(i) => -qp.cone_k()[(i, j)],
    }
}

fn rhs(qp: &QpProblem, src: Src) -> f64 {
    match src {
        Src::Eq(i) => qp.b()[i],
        Src::Up(i) => qp.u()[i],
        Src::Lo(i) => -qp.l()[i],
        Src::Cone(i) => qp.cone_d()[i],
    }
}

impl ClarabelBackend {
    /// A backend for problems shaped like `qp` (its sizes, cones, finite bounds and, with
    /// `sparse_pattern`, its non-zero pattern).
    pub fn new(qp: &QpProblem, opts: ClarabelOptions) -> Self {
        let mut s = Self {
            n: qp.n(),
            m_eq: qp.m_eq(),
            m_in: qp.m_in(),
            cone_dims: qp.cone_dims().to_vec(),
            opts,
            solver: None,
            rows: Vec::new(),
            l_finite: vec![false; qp.m_in()],
            u_finite: vec![false; qp.m_in()],
            p_colptr: Vec::new(),
            p_rowval: Vec::new(),
            a_colptr: Vec::new(),
            a_rowval: Vec::new(),
            p_vals: Vec::new(),
            a_vals: Vec::new(),
            q: vec![0.0; qp.n()],
            bvec: Vec::new(),
            rebuilds: 0,
            ax: vec![0.0; qp.m_eq()],
            cxs: vec![0.0; qp.m_in()],
            kx: vec![0.0; qp.m_cone()],
            duals: Duals::new(qp.m_eq(), qp.m_in(), qp.m_cone()),
            conflicts: Vec::with_capacity(qp.m_eq() + 2 * qp.m_in() + qp.cone_dims().len() + 2),
        };
        // A failure here (e.g. NaN data) is reported by the first solve, which retries.
        let _ = s.rebuild(qp);
        s.rebuilds = 0;
        s
    }

    /// Number of structure rebuilds since construction (each allocates).
    pub fn rebuilds(&self) -> usize {
        self.rebuilds
    }

    /// Current settings (changes take effect at the next rebuild).
    pub fn options(&self) -> &ClarabelOptions {
        &self.opts
    }

    fn settings(&self) -> DefaultSettings<f64> {
        DefaultSettings {
            verbose: false,
            max_iter: self.opts.max_iter,
            tol_gap_abs: self.opts.tol_gap_abs,
            tol_gap_rel: self.opts.tol_gap_rel,
            tol_feas: self.opts.tol_feas,
            presolve_enable: false,
            input_sparse_dropzeros: false,
            ..DefaultSettings::default()
        }
    }

    /// True when the finite-bound sets or the sparsity pattern no longer match `qp`.
    fn structure_changed(&self, qp: &QpProblem) -> bool {
        if self.solver.is_none() {
            return true;
        }
        for i in 0..self.m_in {
            if qp.l()[i].is_finite() != self.l_finite[i]
                || qp.u()[i].is_finite() != self.u_finite[i]
            {
                return true;
            }
        }
        if self.opts.sparse_pattern {
            // Every non-zero must be inside the recorded pattern.
            let h = qp.h();
            for j in 0..self.n {
                let mut p = self.p_colptr[j];
                for i in 0..=j {
                    if p < self.p_colptr[j + 1] && self.p_rowval[p] == i {
                        p += 1;
                    } else if h[(j, i)] != 0.0 {
                        return true;
                    }
                }
                let mut p = self.a_colptr[j];
                for (r, &src) in self.rows.iter().enumerate() {
                    if p < self.a_colptr[j + 1] && self.a_rowval[p] == r {
                        p += 1;
                    } else if value(qp, src, j) != 0.0 {
                        return true;
                    }
                }
            }
        }
        false
    }

    /// Builds the stacked structure and a fresh clarabel solver for `qp` (allocates).
    fn rebuild(&mut self, qp: &QpProblem) -> Result<(), QpError> {
        self.solver = None;
        self.rebuilds += 1;
        let n = self.n;
        self.rows.clear();
        self.rows.extend((0..self.m_eq).map(Src::Eq));
        for i in 0..self.m_in {
            self.u_finite[i] = qp.u()[i].is_finite();
            self.l_finite[i] = qp.l()[i].is_finite();
        }
        self.rows
            .extend((0..self.m_in).filter(|&i| self.u_finite[i]).map(Src::Up));
        self.rows
            .extend((0..self.m_in).filter(|&i| self.l_finite[i]).map(Src::Lo));
        self.rows.extend((0..qp.m_cone()).map(Src::Cone));
        let n_ineq = self.rows.len() - self.m_eq - qp.m_cone();

        let sparse = self.opts.sparse_pattern;
        let h = qp.h();
        self.p_colptr.clear();
        self.p_rowval.clear();
        self.p_colptr.push(0);
        for j in 0..n {
            for i in 0..=j {
                if !sparse || h[(j, i)] != 0.0 || i == j {
                    self.p_rowval.push(i);
                }
            }
            self.p_colptr.push(self.p_rowval.len());
        }
        self.a_colptr.clear();
        self.a_rowval.clear();
        self.a_colptr.push(0);
        for j in 0..n {
            for (r, &src) in self.rows.iter().enumerate() {
                if !sparse || value(qp, src, j) != 0.0 {
                    self.a_rowval.push(r);
                }
            }
            self.a_colptr.push(self.a_rowval.len());
        }
        self.p_vals = vec![0.0; self.p_rowval.len()];
        self.a_vals = vec![0.0; self.a_rowval.len()];
        self.bvec = vec![0.0; self.rows.len()];
        self.fill(qp);

        let p = CscMatrix::new(
            n,
            n,
            self.p_colptr.clone(),
            self.p_rowval.clone(),
            self.p_vals.clone(),
        );
        let a = CscMatrix::new(
            self.rows.len(),
            n,
            self.a_colptr.clone(),
            self.a_rowval.clone(),
            self.a_vals.clone(),
        );
        let mut cones = Vec::new();
        if self.m_eq > 0 {
            cones.push(SupportedConeT::ZeroConeT(self.m_eq));
        }
        if n_ineq > 0 {
            cones.push(SupportedConeT::NonnegativeConeT(n_ineq));
        }
        for &d in &self.cone_dims {
            cones.push(SupportedConeT::SecondOrderConeT(d));
        }
        let solver = DefaultSolver::new(&p, &self.q, &a, &self.bvec, &cones, self.settings())
            .map_err(|_| QpError::Numerical(Numerical::Solver("clarabel setup failed")))?;
        self.solver = Some(solver);
        Ok(())
    }

    /// Copies the problem values into the CSC value arrays and the vectors.
    fn fill(&mut self, qp: &QpProblem) {
        let h = qp.h();
        for j in 0..self.n {
            for p in self.p_colptr[j]..self.p_colptr[j + 1] {
                self.p_vals[p] = h[(j, self.p_rowval[p])];
            }
            for p in self.a_colptr[j]..self.a_colptr[j + 1] {
                self.a_vals[p] = value(qp, self.rows[self.a_rowval[p]], j);
            }
        }
        self.q.copy_from_slice(qp.g());
        for (b, &src) in self.bvec.iter_mut().zip(&self.rows) {
            *b = rhs(qp, src);
        }
    }
}

/// The public name of a stacked row.
fn constraint_of(cone_dims: &[usize], src: Src) -> ConstraintRef {
    match src {
        Src::Eq(i) => ConstraintRef::Eq(i),
        Src::Up(i) => ConstraintRef::Upper(i),
        Src::Lo(i) => ConstraintRef::Lower(i),
        Src::Cone(r) => {
            let mut start = 0;
            for (k, &d) in cone_dims.iter().enumerate() {
                if r < start + d {
                    return ConstraintRef::Cone(k);
                }
                start += d;
            }
            ConstraintRef::Cone(cone_dims.len())
        }
    }
}

impl QpBackend for ClarabelBackend {
    fn solve(&mut self, qp: &QpProblem, x: &mut [f64]) -> Result<SolveInfo, QpError> {
        check_dims(qp, x, self.n, self.m_eq, self.m_in)?;
        if qp.cone_dims() != self.cone_dims.as_slice() {
            return Err(QpError::DimensionMismatch {
                what: "cone rows",
                expected: self.cone_dims.iter().sum(),
                got: qp.m_cone(),
            });
        }
        self.conflicts.clear();
        qp.check_finite()?;
        for i in 0..self.m_in {
            if qp.l()[i] > qp.u()[i] {
                self.conflicts.push(ConstraintRef::Lower(i));
                self.conflicts.push(ConstraintRef::Upper(i));
                return Err(QpError::Infeasible {
                    constraint: Some(ConstraintRef::Lower(i)),
                });
            }
        }
        if self.structure_changed(qp) {
            self.rebuild(qp)?;
        } else {
            self.fill(qp);
        }
        let Some(solver) = self.solver.as_mut() else {
            return Err(QpError::Numerical(Numerical::Solver(
                "clarabel setup failed",
            )));
        };
        let update = solver
            .update_P(&self.p_vals)
            .and_then(|_| solver.update_q(&self.q))
            .and_then(|_| solver.update_A(&self.a_vals))
            .and_then(|_| solver.update_b(&self.bvec));
        if update.is_err() {
            return Err(QpError::Numerical(Numerical::Solver(
                "clarabel rejected the data update",
            )));
        }
        solver.solve();
        let sol = &solver.solution;
        let iterations = sol.iterations as usize;
        match sol.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => {}
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
                // The certificate z names the rows of the Farkas combination.
                let zmax = sol.z.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                let mut worst = None;
                let mut wv = 0.0;
                for (r, &zr) in sol.z.iter().enumerate() {
                    if zr.abs() > 1e-6 * zmax {
                        let c = constraint_of(&self.cone_dims, self.rows[r]);
                        if !self.conflicts.contains(&c)
                            && self.conflicts.len() < self.conflicts.capacity()
                        {
                            self.conflicts.push(c);
                        }
                        if zr.abs() > wv {
                            wv = zr.abs();
                            worst = Some(c);
                        }
                    }
                }
                return Err(QpError::Infeasible { constraint: worst });
            }
            SolverStatus::MaxIterations => return Err(QpError::IterationLimit { iterations }),
            SolverStatus::DualInfeasible | SolverStatus::AlmostDualInfeasible => {
                return Err(QpError::Numerical(Numerical::Solver(
                    "dual infeasible (unbounded objective)",
                )))
            }
            SolverStatus::MaxTime => {
                return Err(QpError::Numerical(Numerical::Solver("time limit")))
            }
            SolverStatus::NumericalError => {
                return Err(QpError::Numerical(Numerical::Solver("numerical error")))
            }
            SolverStatus::InsufficientProgress => {
                return Err(QpError::Numerical(Numerical::Solver(
                    "insufficient progress",
                )))
            }
            _ => return Err(QpError::Numerical(Numerical::Solver("not solved"))),
        }
        if sol.x.iter().any(|v| !v.is_finite()) {
            return Err(QpError::Numerical(Numerical::NonFiniteIterate));
        }
        let (residual, worst) =
            qp.worst_violation_with(&sol.x, &mut self.ax, &mut self.cxs, &mut self.kx);
        if residual > self.opts.residual_tol {
            return Err(QpError::Numerical(Numerical::ResidualTooLarge {
                residual,
                worst: worst.unwrap_or(ConstraintRef::Eq(0)),
            }));
        }
        self.duals.y_eq.fill(0.0);
        self.duals.y_in.fill(0.0);
        for (r, &src) in self.rows.iter().enumerate() {
            let z = sol.z[r];
            match src {
                Src::Eq(i) => self.duals.y_eq[i] = z,
                Src::Up(i) => self.duals.y_in[i] += z,
                Src::Lo(i) => self.duals.y_in[i] -= z,
                Src::Cone(i) => self.duals.y_cone[i] = z,
            }
        }
        let ymax = self.duals.y_in.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        let active = self
            .duals
            .y_in
            .iter()
            .filter(|v| v.abs() > 1e-6 * ymax)
            .count();
        x.copy_from_slice(&sol.x);
        Ok(SolveInfo {
            iterations,
            active_set_size: active,
            objective: qp.objective(x),
            primal_residual: residual,
            warm_started: false,
            factorization_reused: false,
            redundant_equalities: 0,
        })
    }

    fn duals(&self) -> &Duals {
        &self.duals
    }

    fn conflicts(&self) -> &[ConstraintRef] {
        &self.conflicts
    }
}
