//! The closed loop: MuJoCo state → our `(q, v)` → [`Controller::step`] → joint torques →
//! `ctrl` → `mj_step` (as many substeps as fit in the controller period), recording every tick.
//!
//! The loop only sequences its parts: the [`Plant`] (MuJoCo: state, torques, pushes, substeps,
//! sensors), the [`Schedule`] (contact events and force ramps, reference plans, the walker, the
//! handover) and the [`Recorder`] (samples, failures, fall detection; the [`Recording`]).

use std::time::Instant;

use wbc_runtime::controller::Controller;
use wbc_runtime::program::Program;

use crate::plant::Plant;
use crate::recorder::{Recorder, Tick};
use crate::scenario::{Push, Scenario, ScenarioError};
use crate::scene::build_scene_with;
use crate::schedule::Schedule;

pub use crate::plant::FORCE_FLOOR;
pub use crate::recorder::{FootSample, Recording, Sample, TableRecord, ThermalRecord, WalkRecord};

/// Why a run could not start.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The scenario does not fit the program.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The MuJoCo model could not be built.
    #[error(transparent)]
    Load(#[from] crate::load::LoadError),
    /// Our model and MuJoCo's do not match.
    #[error(transparent)]
    Match(#[from] crate::convention::MatchError),
    /// The controller refused the program.
    #[error("controller: {0}")]
    Program(String),
}

/// Runs `scenario` with `program` (built from the scenario or compiled from its spec).
pub fn run(scenario: &Scenario, program: &Program) -> Result<Recording, RunError> {
    run_with_pushes(scenario, program, &scenario.push)
}

/// Same as [`run`] with these pushes instead of the scenario's.
pub fn run_with_pushes(
    scenario: &Scenario,
    program: &Program,
    pushes: &[Push],
) -> Result<Recording, RunError> {
    // Set-up. Its errors come in this order: scenario, MuJoCo model, joint matching,
    // controller, thermal data, references and walk, pushes, handover.
    scenario.check(program)?;
    let robot = scenario.robot()?;
    let scene = build_scene_with(
        &robot.urdf(),
        program,
        &scenario.sim,
        scenario.table.as_ref(),
    )?;
    // Initial state: the robot's standing configuration, at rest.
    let q0 = robot.standing(&program.model);
    let mut plant = Plant::new(&scene, program, &q0, scenario.sim.timestep)?;
    let mut controller = Controller::new(program).map_err(|e| RunError::Program(e.to_string()))?;
    plant.enable_thermal(program)?;
    let mut cmd = controller.command();
    let mut schedule = Schedule::new(scenario, program, &controller, &q0, plant.sole_start())?;
    plant.set_pushes(pushes)?;
    let ticks = (scenario.duration / program.dt).round() as usize;
    let mut recorder = Recorder::new(scenario, program, robot.name(), &plant, &schedule, ticks);
    schedule.prepare_handover()?;

    let (mut q, mut v) = (vec![0.0; program.model.nq()], vec![0.0; program.model.nv()]);
    for index in 0..ticks {
        let t = index as f64 * program.dt;
        // State, then the references and contact states of time t.
        plant.read_state(&mut q, &mut v);
        let mut refs =
            schedule.apply(t, &mut controller, &mut cmd, &q, &v, recorder.last_feet())?;
        // The controller's tick, timed (wall clock and thread CPU).
        let cpu0 = thread_cpu_time();
        let start = Instant::now();
        let result = controller.step(&q, &v, &mut cmd);
        let solve = (start.elapsed().as_secs_f64(), thread_cpu_time() - cpu0);
        schedule.read_back(&controller, &cmd, &mut refs);
        // The torques through one controller period of the plant, then the record.
        plant.apply_torques(cmd.tau());
        plant.step(t)?;
        let tick = Tick {
            index,
            t,
            controller: &controller,
            result: &result,
            tau: cmd.tau(),
            solve,
            refs,
        };
        if recorder.record(tick, &plant) {
            break;
        }
    }
    Ok(recorder.finish(&plant, &schedule))
}

/// CPU time consumed by the calling thread (s); NaN where unavailable.
pub fn thread_cpu_time() -> f64 {
    #[cfg(unix)]
    {
        let mut ts = libc::timespec {
            tv_sec: 0,
            tv_nsec: 0,
        };
        // SAFETY: `ts` is a valid, writable timespec; the clock id is a constant libc defines.
        let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
        if rc == 0 {
            return ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9;
        }
    }
    f64::NAN
}

/// One line describing a program's contacts and solver.
pub fn program_summary(p: &Program) -> String {
    let c = p.contacts.first();
    let model = c.map_or("none".to_string(), |c| match &c.model {
        wbc_runtime::program::ContactModel::WrenchCone { .. } => "wrench_cone".to_string(),
        wbc_runtime::program::ContactModel::FourForces { .. } => "four_forces".to_string(),
        wbc_runtime::program::ContactModel::Point => "point".to_string(),
    });
    let cone = c.map_or("-".to_string(), |c| format!("{:?}", c.cone).to_lowercase());
    let solver = match p.formulation {
        wbc_runtime::program::Formulation::Nullspace => "nullspace (no QP)".to_string(),
        wbc_runtime::program::Formulation::InverseDynamics => {
            format!("{:?} backend", p.solver.backend)
        }
    };
    format!(
        "{model}, {cone} cone, {solver}, {} levels, {} tasks",
        p.levels.len(),
        p.tasks.len()
    )
}
