//! Exporting the QPs the controller solves in a closed-loop run (`wbc-sim export-qp`), for
//! comparing QP solvers on them (`bench/solvers/`, `scripts/bench_solvers.sh`).
//!
//! The scenario runs in MuJoCo as `wbc-sim run` runs it; after every tick of a window of
//! consecutive ticks, each priority level's QP ([`Controller::level_problem`]: on the dense
//! backend the *condensed* QP over `z`, the hard equalities eliminated) is recorded with the
//! controller's solution ([`Controller::level_solution`]). The iterations and active-set size
//! come from a replay: one [`DenseBackend`] per level, built with the controller's options,
//! solves every level's QP of every tick from the first on (not only those of the window), so
//! its warm-start state is the controller's and its solution equals the controller's
//! (`replay_diff` in the file: the largest difference, 0 when the replay is exact).
//!
//! # File format (`wbc-qp-export/1`, JSON)
//!
//! ```text
//! {
//!   "format": "wbc-qp-export/1",
//!   "scenario": "talos_walk", "spec": "examples/talos_walk.toml",
//!   "source": "closed loop (wbc-sim, MuJoCo)", "dt": 0.001,
//!   "backend": "dense", "condensed": true, "levels": 2, "max_iterations": 200,
//!   "from_tick": 1700, "ticks": 400, "failed_ticks": 0,
//!   "qps": [
//!     { "tick": 1700, "t": 1.7, "level": 0, "n": 32, "m_eq": 0, "m_in": 98,
//!       "H": [...], "g": [...], "A": [...], "b": [...], "C": [...], "l": [...], "u": [...],
//!       "x": [...], "iterations": 3, "active": 2, "objective": -1.2, "residual": 1e-15,
//!       "replay_diff": 0.0 },
//!     ...
//!   ]
//! }
//! ```
//!
//! The problem of each entry is
//!
//! ```text
//! minimise ½ xᵀ H x + gᵀ x   subject to   A x = b,   l ≤ C x ≤ u
//! ```
//!
//! with `H` (`n × n`, symmetric: both triangles written), `A` (`m_eq × n`) and `C`
//! (`m_in × n`) flattened **row-major**; `null` in `l` stands for `−∞` and in `u` for `+∞`.
//! Entries are in tick order, and within a tick in level order; level `k > 0` has as equalities
//! the rows that keep the optimum of the levels above. `x` is the controller's minimiser,
//! `iterations` the dense backend's active-set changes for it (warm-started from the previous
//! tick's active set of the same level), `active` its number of active inequality sides.

use std::path::Path;

use serde::Serialize;
use wbc_runtime::controller::Controller;
use wbc_runtime::program::{Backend, Formulation, Program};
use wbc_runtime::qp::{DenseBackend, DenseOptions, QpBackend, QpProblem};

use crate::observe::{Flow, Footprint, FrameInfo, Observer};
use crate::plant::Plant;
use crate::run::{run_observed, RunError};
use crate::scenario::Scenario;

/// The format tag written in every file.
pub const FORMAT: &str = "wbc-qp-export/1";

/// One exported QP (see the module docs for the meaning of each field).
#[derive(Clone, Debug, Serialize)]
pub struct ExportedQp {
    /// Tick index in the run.
    pub tick: usize,
    /// Simulated time at the start of the tick (s).
    pub t: f64,
    /// Priority level.
    pub level: usize,
    /// Variables.
    pub n: usize,
    /// Equality rows.
    pub m_eq: usize,
    /// Inequality rows (two-sided).
    pub m_in: usize,
    /// Hessian, row-major, symmetric.
    #[serde(rename = "H")]
    pub h: Vec<f64>,
    /// Linear cost.
    pub g: Vec<f64>,
    /// Equality matrix, row-major.
    #[serde(rename = "A")]
    pub a: Vec<f64>,
    /// Equality right-hand side.
    pub b: Vec<f64>,
    /// Inequality matrix, row-major.
    #[serde(rename = "C")]
    pub c: Vec<f64>,
    /// Lower bounds (`None`: −∞).
    pub l: Vec<Option<f64>>,
    /// Upper bounds (`None`: +∞).
    pub u: Vec<Option<f64>>,
    /// The controller's minimiser.
    pub x: Vec<f64>,
    /// Active-set changes of the warm-started dense backend.
    pub iterations: usize,
    /// Active inequality sides at the solution.
    pub active: usize,
    /// `½ xᵀ H x + gᵀ x` at `x`.
    pub objective: f64,
    /// Largest constraint violation of `x`.
    pub residual: f64,
    /// Largest difference between the replay's minimiser and the controller's.
    pub replay_diff: f64,
}

/// The QPs of one run's window, as written to the file.
#[derive(Clone, Debug, Serialize)]
pub struct Export {
    /// [`FORMAT`].
    pub format: &'static str,
    /// Scenario name.
    pub scenario: String,
    /// The task file, as the scenario names it.
    pub spec: String,
    /// Where the states came from.
    pub source: &'static str,
    /// Control period (s).
    pub dt: f64,
    /// `"dense"` or `"clarabel"`.
    pub backend: &'static str,
    /// The QPs are over the null space of the hard equalities (dense backend).
    pub condensed: bool,
    /// Priority levels (QPs per tick).
    pub levels: usize,
    /// The dense backend's iteration cap (`[controller.solver] max_iterations`).
    pub max_iterations: usize,
    /// First exported tick.
    pub from_tick: usize,
    /// Exported ticks (fewer if the run ended first).
    pub ticks: usize,
    /// Ticks in the window whose controller step failed (their QPs are not exported).
    pub failed_ticks: usize,
    /// The QPs, tick by tick, level by level.
    pub qps: Vec<ExportedQp>,
}

/// Copies a QP with its solution into an [`ExportedQp`].
fn record(qp: &QpProblem, x: &[f64]) -> ExportedQp {
    let (n, me, mi) = (qp.n(), qp.m_eq(), qp.m_in());
    let h = qp.h();
    let mut hh = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..=i {
            hh[i * n + j] = h[(i, j)];
            hh[j * n + i] = h[(i, j)];
        }
    }
    let (a, c) = (qp.a(), qp.c());
    let mut aa = Vec::with_capacity(me * n);
    for i in 0..me {
        aa.extend((0..n).map(|j| a[(i, j)]));
    }
    let mut cc = Vec::with_capacity(mi * n);
    for i in 0..mi {
        cc.extend((0..n).map(|j| c[(i, j)]));
    }
    let finite = |v: &[f64]| v.iter().map(|&x| x.is_finite().then_some(x)).collect();
    ExportedQp {
        tick: 0,
        t: 0.0,
        level: 0,
        n,
        m_eq: me,
        m_in: mi,
        h: hh,
        g: qp.g().to_vec(),
        a: aa,
        b: qp.b().to_vec(),
        c: cc,
        l: finite(qp.l()),
        u: finite(qp.u()),
        x: x.to_vec(),
        iterations: 0,
        active: 0,
        objective: qp.objective(x),
        residual: qp.max_violation(x),
        replay_diff: 0.0,
    }
}

/// The observer that records the window and replays every level's solves.
struct Exporter {
    from: usize,
    ticks: usize,
    dt: f64,
    levels: usize,
    max_iter: usize,
    replay: Vec<Option<DenseBackend>>,
    z: Vec<f64>,
    qps: Vec<ExportedQp>,
    failed: usize,
    exported: usize,
    condensed: bool,
}

impl Observer for Exporter {
    fn period(&self) -> f64 {
        f64::INFINITY
    }
    fn start(&mut self, _plant: &mut Plant, _footprints: &[Footprint]) -> Result<(), String> {
        Ok(())
    }
    fn frame(&mut self, _info: &FrameInfo, _plant: &mut Plant) -> Result<Flow, String> {
        Ok(Flow::Continue)
    }
    fn finish(&mut self) -> Result<(), String> {
        Ok(())
    }
    fn tick(&mut self, index: usize, controller: &Controller) -> Result<Flow, String> {
        let in_window = index >= self.from && index < self.from + self.ticks;
        let (full, solved) = controller.qp_size();
        self.condensed = solved < full;
        let mut failed = false;
        for k in 0..self.levels {
            let qp = controller.level_problem(k);
            let max_iter = self.max_iter;
            let backend = self.replay[k].get_or_insert_with(|| {
                DenseBackend::for_problem(
                    qp,
                    DenseOptions {
                        max_iter,
                        ..DenseOptions::default()
                    },
                )
            });
            self.z.resize(qp.n(), 0.0);
            // A level that failed in the controller fails here too (same warm-start state);
            // the controller then skipped the levels below, which the replay skips as well.
            let Ok(info) = backend.solve(qp, &mut self.z) else {
                failed = true;
                break;
            };
            if in_window {
                let x = controller.level_solution(k);
                let mut e = record(qp, x);
                e.tick = index;
                e.t = index as f64 * self.dt;
                e.level = k;
                e.iterations = info.iterations;
                e.active = info.active_set_size;
                e.replay_diff = self
                    .z
                    .iter()
                    .zip(x)
                    .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
                self.qps.push(e);
            }
        }
        if in_window {
            self.exported += 1;
            if failed {
                // Drop the partial tick: a failed tick's QPs have no controller solution.
                self.failed += 1;
                self.qps.retain(|q| q.tick != index);
            }
        }
        Ok(if index + 1 >= self.from + self.ticks {
            Flow::Stop
        } else {
            Flow::Continue
        })
    }
}

/// Runs `scenario` with `program` in closed loop and records the QPs of ticks
/// `from_tick .. from_tick + ticks` (the run stops after the window).
pub fn export(
    scenario: &Scenario,
    program: &Program,
    from_tick: usize,
    ticks: usize,
) -> Result<Export, RunError> {
    let levels = program.levels.len();
    let mut ex = Exporter {
        from: from_tick,
        ticks,
        dt: program.dt,
        levels,
        max_iter: program.solver.max_iterations as usize,
        replay: (0..levels).map(|_| None).collect(),
        z: Vec::new(),
        qps: Vec::new(),
        failed: 0,
        exported: 0,
        condensed: false,
    };
    if program.formulation == Formulation::Nullspace {
        return Err(RunError::Observer(
            "export-qp: the nullspace formulation solves no QP".into(),
        ));
    }
    if program.solver.backend != Backend::Dense {
        return Err(RunError::Observer(
            "export-qp replays the dense backend: the task file must use backend = \"dense\""
                .into(),
        ));
    }
    run_observed(scenario, program, &scenario.push, Some(&mut ex))?;
    Ok(Export {
        format: FORMAT,
        scenario: scenario.name.clone(),
        spec: scenario.spec.to_string_lossy().replace('\\', "/"),
        source: "closed loop (wbc-sim, MuJoCo)",
        dt: program.dt,
        backend: "dense",
        condensed: ex.condensed,
        levels,
        max_iterations: program.solver.max_iterations as usize,
        from_tick,
        ticks: ex.exported,
        failed_ticks: ex.failed,
        qps: ex.qps,
    })
}

/// Writes `export` as JSON to `path` (creating its folder).
pub fn write(export: &Export, path: &Path) -> std::io::Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)?;
    }
    let text = serde_json::to_string(export).map_err(std::io::Error::other)?;
    std::fs::write(path, text)
}
