//! Push recovery: bisection of the largest horizontal push (fixed duration) survived per
//! direction. A trial survives when the robot has not fallen ([`crate::scenario::FallDetection`])
//! by the end of the scenario.

use wbc_runtime::program::Program;

use crate::run::{run_with_pushes, RunError};
use crate::scenario::{Push, Scenario, ScenarioError};

/// Result of the search in one direction.
#[derive(Clone, Debug)]
pub struct PushResult {
    /// Direction name.
    pub direction: String,
    /// Largest force survived (N).
    pub max_force: f64,
    /// Smallest force that made the robot fall (N), if any was tried.
    pub fail_force: Option<f64>,
    /// Simulations run.
    pub trials: usize,
}

/// Whether the robot survives a push of `force` newtons along `dir`.
pub fn survives(
    scenario: &Scenario,
    program: &Program,
    dir: [f64; 3],
    force: f64,
) -> Result<bool, RunError> {
    let ps = scenario
        .push_search
        .as_ref()
        .ok_or_else(|| ScenarioError::Invalid("no [push_search]".into()))?;
    let n = (dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]).sqrt();
    let push = Push {
        body: ps.body.clone(),
        start: ps.start,
        duration: ps.duration,
        force: [force * dir[0] / n, force * dir[1] / n, force * dir[2] / n],
    };
    let rec = run_with_pushes(scenario, program, &[push])?;
    Ok(rec.fall.is_none())
}

/// Bisection in every direction of the scenario's `[push_search]`.
pub fn search_all(scenario: &Scenario, program: &Program) -> Result<Vec<PushResult>, RunError> {
    let ps = scenario
        .push_search
        .clone()
        .ok_or_else(|| ScenarioError::Invalid("no [push_search]".into()))?;
    let mut out = Vec::new();
    for (name, dir) in &ps.directions {
        let (mut lo, mut hi) = (0.0, ps.max_force);
        let mut trials = 0;
        let mut fail = None;
        if survives(scenario, program, *dir, hi)? {
            lo = hi;
        } else {
            fail = Some(hi);
        }
        trials += 1;
        while fail.is_some() && hi - lo > ps.resolution {
            let mid = 0.5 * (lo + hi);
            trials += 1;
            if survives(scenario, program, *dir, mid)? {
                lo = mid;
            } else {
                hi = mid;
                fail = Some(mid);
            }
        }
        out.push(PushResult {
            direction: name.clone(),
            max_force: lo,
            fail_force: fail,
            trials,
        });
    }
    Ok(out)
}
