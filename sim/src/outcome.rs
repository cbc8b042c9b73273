//! One scenario's outcome as values: the metrics, the pass criteria and the `metrics.md` text
//! that `wbc-sim run` prints and writes, for the command line and for library callers alike
//! (the Python package's `run_scenario`).

use std::path::{Path, PathBuf};

use wbc_runtime::program::Program;

use crate::joint_load::{self, JointLoad};
use crate::metrics::{self, Check, Metrics};
use crate::page;
use crate::recorder::Recording;
use crate::report;
use crate::run::run;
use crate::scenario::Scenario;

/// A finished run with what is computed from it.
pub struct Outcome {
    /// The run's samples and events.
    pub recording: Recording,
    /// Its summary numbers.
    pub metrics: Metrics,
    /// The scenario's pass criteria against them.
    pub checks: Vec<Check>,
    /// Per-joint load of a hold (`[joint_load]` of the scenario).
    pub joint_load: Option<JointLoad>,
    /// `metrics.md`: the metrics table, the joint load, the landings, the motor temperatures,
    /// then the criteria table.
    pub text: String,
}

impl Outcome {
    /// Computes the metrics, the checks and the text of `recording`, a run of `scenario`
    /// with `program`.
    pub fn of(recording: Recording, scenario: &Scenario, program: &Program) -> Outcome {
        let m = metrics::compute(&recording);
        let mut text = metrics::table(&recording, &m);
        let joint_load = scenario.joint_load.as_ref().map(|spec| {
            let normals: Vec<Option<[f64; 3]>> = program
                .contacts
                .iter()
                .map(|c| c.normal.map(|n| [n.x, n.y, n.z]))
                .collect();
            joint_load::compute(&recording, spec, &normals)
        });
        if let Some(l) = &joint_load {
            text.push_str(&joint_load::table(l));
        }
        let landings = metrics::landing_table(&recording);
        if !landings.is_empty() {
            text.push('\n');
            text.push_str(&landings);
        }
        let heat = m
            .thermal
            .as_ref()
            .map(crate::endurance::table)
            .unwrap_or_default();
        if !heat.is_empty() {
            text.push('\n');
            text.push_str(&heat);
        }
        let checks = metrics::check(&m, &scenario.criteria);
        text.push('\n');
        text.push_str(&criteria_table(&checks));
        Outcome {
            recording,
            metrics: m,
            checks,
            joint_load,
            text,
        }
    }

    /// Every pass criterion holds.
    pub fn passed(&self) -> bool {
        self.checks.iter().all(|c| c.pass)
    }

    /// Writes the run into `dir`: `samples.csv`, the plots, `metrics.md`, copies of the
    /// scenario file (`scenario_path`) and its task file, and `report.html`. Returns the files.
    pub fn write(
        &self,
        scenario_path: &Path,
        scenario: &Scenario,
        dir: &Path,
    ) -> Result<Vec<PathBuf>, String> {
        let mut files = report::write_all(&self.recording, &self.metrics, &self.text, dir)
            .map_err(|e| format!("writing {}: {e}", dir.display()))?;
        let copy = |from: &Path, name: &str| {
            std::fs::copy(from, dir.join(name))
                .map(|_| ())
                .map_err(|e| format!("copying {} into {}: {e}", from.display(), dir.display()))
        };
        copy(scenario_path, page::SCENARIO_COPY)?;
        copy(&scenario.spec_path(), page::TASK_COPY)?;
        files.push(page::write_run_page(dir)?);
        Ok(files)
    }
}

/// The criteria as a Markdown table.
pub fn criteria_table(checks: &[Check]) -> String {
    let mut t = String::from("| criterion | value | bound | pass |\n|---|---|---|---|\n");
    for c in checks {
        t.push_str(&format!(
            "| {} | {} | {} | {} |\n",
            c.name,
            c.value,
            c.bound,
            if c.pass { "yes" } else { "**NO**" }
        ));
    }
    t
}

/// Loads the scenario file at `path` (its `[short]` variant when `short`), compiles its task
/// file and runs it closed loop, unwatched. Push searches are `wbc-sim run`'s only.
pub fn run_file(path: &Path, short: bool) -> Result<(Scenario, Outcome), String> {
    let scenario = Scenario::load(path).map_err(|e| e.to_string())?;
    let scenario = if short {
        scenario.shortened()
    } else {
        scenario
    };
    if scenario.push_search.is_some() {
        return Err(format!(
            "{}: a push search (`[push_search]`) runs many trials; use `wbc-sim run`",
            path.display()
        ));
    }
    let program = scenario
        .build_program()
        .map_err(|e| format!("{}: {e}", path.display()))?;
    let rec = run(&scenario, &program).map_err(|e| format!("{}: {e}", path.display()))?;
    let outcome = Outcome::of(rec, &scenario, &program);
    Ok((scenario, outcome))
}
