//! `wbc.run_scenario`: a scenario file run closed loop in MuJoCo by wbc-sim (the same run as
//! `wbc-sim run`), its metrics, criteria and main signals returned to Python.

use std::path::{Path, PathBuf};

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use wbc_sim::outcome::{run_file, Outcome};

/// The outcome of `run_scenario`.
#[pyclass(module = "wbc", frozen)]
pub struct ScenarioResult {
    outcome: Outcome,
    name: String,
    files: Vec<String>,
}

#[pymethods]
impl ScenarioResult {
    /// The scenario's name.
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }

    /// Every pass criterion of the scenario holds.
    #[getter]
    fn passed(&self) -> bool {
        self.outcome.passed()
    }

    /// The robot fell (the run stopped there).
    #[getter]
    fn fell(&self) -> bool {
        self.outcome.metrics.fell
    }

    /// The criteria: `(name, value, bound, passed)`, value and bound formatted with units.
    #[getter]
    fn criteria(&self) -> Vec<(String, String, String, bool)> {
        let c = &self.outcome.checks;
        c.iter()
            .map(|c| (c.name.clone(), c.value.clone(), c.bound.clone(), c.pass))
            .collect()
    }

    /// Summary numbers in SI units (m, N, s, rad; `*_use` are ratios; `solve_*` and `cpu_*`
    /// the controller tick, s): simulated, com_rms, com_max, max_slip, max_foot_tilt,
    /// min_normal, min_cop_margin, max_friction_use, max_torque_use, min_support_margin,
    /// solve_p50, solve_p99, solve_max, cpu_p50, cpu_p99, failures, steps_planned,
    /// steps_landed, max_landing_error, max_landing_yaw (NaN where the run has no such thing).
    #[getter]
    fn metrics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let m = &self.outcome.metrics;
        let d = PyDict::new(py);
        for (k, v) in [
            ("simulated", m.simulated),
            ("com_rms", m.com_rms),
            ("com_max", m.com_max),
            ("max_slip", m.max_slip),
            ("max_foot_tilt", m.max_foot_tilt),
            ("min_normal", m.min_normal),
            ("min_cop_margin", m.min_cop_margin),
            ("max_friction_use", m.max_friction_use),
            ("max_torque_use", m.max_torque_use),
            ("min_support_margin", m.min_support_margin),
            ("solve_p50", m.solve_p50),
            ("solve_p99", m.solve_p99),
            ("solve_max", m.solve_max),
            ("cpu_p50", m.cpu_p50),
            ("cpu_p99", m.cpu_p99),
            ("max_landing_error", m.max_landing_error),
            ("max_landing_yaw", m.max_landing_yaw),
        ] {
            d.set_item(k, v)?;
        }
        for (k, v) in [
            ("failures", m.failures),
            ("steps_planned", m.steps_planned),
            ("steps_landed", m.steps_landed),
        ] {
            d.set_item(k, v)?;
        }
        Ok(d)
    }

    /// `metrics.md`: the metrics and criteria tables as `wbc-sim run` prints them.
    #[getter]
    fn text(&self) -> &str {
        &self.outcome.text
    }

    /// The files written (with `out`), else empty.
    #[getter]
    fn files(&self) -> Vec<String> {
        self.files.clone()
    }

    /// Sample times (s), one per control tick.
    #[getter]
    fn t<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let s = &self.outcome.recording.samples;
        s.iter().map(|s| s.t).collect::<Vec<_>>().into_pyarray(py)
    }

    /// The CoM (n × 3, m, world frame).
    #[getter]
    fn com<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.rows(py, 3, |s, out| out.copy_from_slice(&s.com))
    }

    /// The CoM reference (n × 3, m).
    #[getter]
    fn com_ref<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.rows(py, 3, |s, out| out.copy_from_slice(&s.com_ref))
    }

    /// The joint torques commanded (n × nj, N m, in `joint_names` order).
    #[getter]
    fn tau<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let nj = self.outcome.recording.joints.len();
        self.rows(py, nj, |s, out| out.copy_from_slice(&s.tau))
    }

    /// The joints of `tau`'s columns.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.outcome.recording.joints.clone()
    }

    fn __repr__(&self) -> String {
        let m = &self.outcome.metrics;
        format!(
            "ScenarioResult({:?}, passed={}, fell={}, simulated={:.2} s, com_rms={:.2} mm)",
            self.name,
            if self.outcome.passed() {
                "True"
            } else {
                "False"
            },
            if m.fell { "True" } else { "False" },
            m.simulated,
            1e3 * m.com_rms
        )
    }
}

impl ScenarioResult {
    /// One row of `width` values per sample.
    fn rows<'py>(
        &self,
        py: Python<'py>,
        width: usize,
        fill: impl Fn(&wbc_sim::run::Sample, &mut [f64]),
    ) -> Bound<'py, PyArray2<f64>> {
        let s = &self.outcome.recording.samples;
        let mut a = Array2::<f64>::zeros((s.len(), width));
        for (sample, mut row) in s.iter().zip(a.rows_mut()) {
            fill(
                sample,
                row.as_slice_mut()
                    .expect("a row of a standard-layout array"),
            );
        }
        a.into_pyarray(py)
    }
}

/// Runs the scenario file at `path` closed loop in MuJoCo, as `wbc-sim run` does (its
/// `[short]` variant with `short=True`), and returns its `ScenarioResult`. With `out`, writes
/// the run into `out/<name>/` (samples.csv, plots, metrics.md, report.html). The GIL is
/// released while it runs. Raises `RuntimeError` with the reason when the scenario, its task
/// file or the plant cannot be loaded.
#[pyfunction]
#[pyo3(signature = (path, short = false, out = None))]
pub fn run_scenario(
    py: Python<'_>,
    path: PathBuf,
    short: bool,
    out: Option<PathBuf>,
) -> PyResult<ScenarioResult> {
    let run = py.detach(|| -> Result<_, String> {
        let (scenario, outcome) = run_file(&path, short)?;
        let files = match &out {
            Some(dir) => outcome.write(&path, &scenario, &dir.join(&scenario.name))?,
            None => Vec::new(),
        };
        Ok((scenario.name, outcome, files))
    });
    let (name, outcome, files) = run.map_err(PyRuntimeError::new_err)?;
    Ok(ScenarioResult {
        outcome,
        name,
        files: files.iter().map(|f| display(f)).collect(),
    })
}

fn display(p: &Path) -> String {
    p.display().to_string()
}
