//! The closed loop: MuJoCo state → our `(q, v)` → [`Controller::step`] → joint torques →
//! `ctrl` → `mj_step` (as many substeps as fit in the controller period), recording every tick.
//!
//! The loop only sequences its parts: the [`Plant`] (MuJoCo: state, torques, pushes, substeps,
//! sensors), the [`Schedule`] (contact events and force ramps, reference plans, the walker, the
//! handover) and the [`Recorder`] (samples, failures, fall detection; the [`Recording`]).

use std::time::Instant;

use wbc_runtime::controller::{ContactHandle, Controller};
use wbc_runtime::program::Program;

use crate::actuator::ActuatorKind;
use crate::mjcf::build_mjcf_scene;
use crate::observe::{Flow, Footprint, FrameInfo, Observer};
use crate::plant::Plant;
use crate::recorder::{Recorder, Tick};
use crate::scenario::PlantSpec;
use crate::scenario::{Push, Scenario, ScenarioError};
use crate::scene::{build_scene_with, Scene};
use crate::schedule::Schedule;
use crate::sensors::{CommandQueue, Sensing};
use mujoco_rs::prelude::*;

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
    /// The `[plant] model` file cannot be the plant.
    #[error(transparent)]
    Mjcf(#[from] crate::mjcf::MjcfError),
    /// The controller refused the program.
    #[error("controller: {0}")]
    Program(String),
    /// The `--video` or `--viewer` observer failed.
    #[error("{0}")]
    Observer(String),
}

/// The program's contact names (program order).
fn recorder_names(program: &Program) -> Vec<String> {
    program.contacts.iter().map(|c| c.name.clone()).collect()
}

/// The walk's planned footsteps, each with the contact that lands there (the one whose sole
/// starts nearer the plan's initial placement of that side) and its touch-down time.
fn footprints(schedule: &Schedule, plant: &Plant) -> Vec<Footprint> {
    let Some(w) = schedule.walker() else {
        return Vec::new();
    };
    let plan = &w.pattern.plan;
    let side_contact = |side: wbc_gait::footsteps::Side| {
        let p = plan.start[side.index()];
        let d = |(_, o): &(nalgebra::Matrix3<f64>, nalgebra::Vector3<f64>)| {
            (o.x - p.x).hypot(o.y - p.y)
        };
        (0..plant.sole_start().len())
            .filter(|&f| !plant.scene().feet[f].self_contact)
            .min_by(|&a, &b| d(&plant.sole_start()[a]).total_cmp(&d(&plant.sole_start()[b])))
            .unwrap_or(0)
    };
    let landings = w.pattern.phases.iter().filter_map(|p| match p.kind {
        wbc_gait::pattern::PhaseKind::Single { .. } => Some(p.end + w.start),
        _ => None,
    });
    plan.steps
        .iter()
        .zip(landings)
        .map(|(s, t)| Footprint {
            contact: side_contact(s.side),
            pose: s.pose,
            t,
        })
        .collect()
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
    run_observed(scenario, program, pushes, None)
}

/// Position formulation: each floor or table contact's wrench as a force/torque sensor at its
/// frame read it after the last tick (`wrenches`, per contact: the sole's, the wrist's), and the
/// torques the servos applied. Self-contacts have no sensor: they stay on their commanded wrench.
fn feed_measurements(
    controller: &mut Controller,
    contacts: &[(ContactHandle, usize)],
    wrenches: &[Option<[f64; 6]>],
    plant: &Plant,
) {
    for (&(h, dim), w) in contacts.iter().zip(wrenches) {
        if let Some(w) = w {
            // The lengths are the contacts' own and the values finite: it cannot be refused.
            let _ = controller.set_measured_wrench(h, &w[..dim]);
        }
    }
    // A PD + feed-forward servo's torque is the feed-forward (the last τ^c) plus its PD term:
    // fed back as τ^a, τ^c = τ^a + Δτ^c would integrate the PD term tick after tick. Those
    // servos take the model's quasi-static torque instead (docs/method.md §6.8).
    if plant.actuators().kind() == ActuatorKind::PositionServo {
        let _ = controller.set_measured_torques(&plant.applied_torques());
    }
}

/// Same as [`run_with_pushes`], watched by `observer` ([`crate::observe`]): once at the start,
/// then after every tick that ends one of its frame periods (outside the timed step).
pub fn run_observed(
    scenario: &Scenario,
    program: &Program,
    pushes: &[Push],
    mut observer: Option<&mut dyn Observer>,
) -> Result<Recording, RunError> {
    // Set-up. Its errors come in this order: scenario, MuJoCo model, joint matching,
    // controller, thermal data, references and walk, pushes, handover.
    scenario.check(program)?;
    let robot = scenario.robot()?;
    let mut scene = match scenario.plant_model() {
        Some(file) => build_mjcf_scene(&file, program, &scenario.sim)?,
        None => build_scene_with(
            &robot.urdf(),
            program,
            &scenario.sim,
            scenario.table.as_ref(),
        )?,
    };
    prepare_plant(&mut scene, program, &scenario.plant)?;
    // Initial state: the robot's standing configuration, at rest.
    let q0 = robot.standing(&program.model);
    let mut plant = Plant::new(
        &scene,
        program,
        &q0,
        scenario.sim.timestep,
        &scenario.plant.actuator,
    )?;
    let mut controller = Controller::new(program).map_err(|e| RunError::Program(e.to_string()))?;
    plant.enable_thermal(program)?;
    let mut cmd = controller.command();
    let mut schedule = Schedule::new(scenario, program, &controller, &q0, plant.sole_start())?;
    plant.set_pushes(pushes)?;
    let ticks = (scenario.duration / program.dt).round() as usize;
    let mut recorder = Recorder::new(scenario, program, robot.name(), &plant, &schedule, ticks);
    schedule.prepare_handover()?;

    let model = &program.model;
    let (mut q, mut v) = (vec![0.0; model.nq()], vec![0.0; model.nv()]);
    let (mut q_true, mut v_true) = (q.clone(), v.clone());
    let servo = plant.actuators().kind().is_servo();
    let nj = model.nj();
    let (mut q_d, mut v_d) = (vec![0.0; nj], vec![0.0; nj]);
    let mut sensing = match &scenario.sensors {
        Some(spec) => Some(Sensing::new(spec, program, &q0)?),
        None => None,
    };
    let mut com_data = wbc_runtime::dynamics::Data::new(model);
    let mut queue = CommandQueue::new(scenario.sensors.as_ref().map_or(0, |s| s.delay));
    // Frames every `period` of simulated time, at the first tick ending at or after each.
    let mut next_frame = 0.0;
    let names = recorder_names(program);
    // The position formulation closes damping control (docs/method.md §6.8) on the soles'
    // force/torque sensors and the servos' torques.
    let measured_wrenches = program.formulation == wbc_runtime::program::Formulation::Position;
    // Per contact (program order, as the sensor wrenches): its handle and wrench dimension.
    let contacts: Vec<(ContactHandle, usize)> = program
        .contacts
        .iter()
        .map_while(|c| Some((controller.contact(&c.name)?, c.motion_dim())))
        .collect();
    if let Some(o) = observer.as_deref_mut() {
        let steps = footprints(&schedule, &plant);
        o.start(&mut plant, &steps).map_err(RunError::Observer)?;
    }
    for index in 0..ticks {
        let t = index as f64 * program.dt;
        // State (true, or estimated from the sensors), then the references and contact states
        // of time t.
        plant.read_state(&mut q_true, &mut v_true);
        let estimate_error = match &mut sensing {
            Some(s) => s.state(
                &plant,
                recorder.last_normal_forces(),
                &q_true,
                &v_true,
                &mut q,
                &mut v,
            ),
            None => {
                q.copy_from_slice(&q_true);
                v.copy_from_slice(&v_true);
                [f64::NAN; 3]
            }
        };
        // The true CoM, from the program's model at the true state: the controller's own runs
        // on an estimate, or on the position formulation's commanded configuration.
        let c = wbc_runtime::dynamics::center_of_mass(model, &mut com_data, &q_true);
        let true_com = [c.x, c.y, c.z];
        let mut refs =
            schedule.apply(t, &mut controller, &mut cmd, &q, &v, recorder.last_feet())?;
        // None before the plant's first step (its contacts are not computed yet).
        if let Some(w) = recorder.last_wrenches().filter(|_| measured_wrenches) {
            feed_measurements(&mut controller, &contacts, w, &plant);
        }
        // The controller's tick, timed (wall clock and thread CPU).
        let cpu0 = thread_cpu_time();
        let start = Instant::now();
        let result = controller.step(&q, &v, &mut cmd);
        let solve = (start.elapsed().as_secs_f64(), thread_cpu_time() - cpu0);
        schedule.read_back(&controller, &cmd, &mut refs);
        // The torques through one controller period of the plant, then the record.
        if servo
            && controller
                .servo_targets(&q, &v, &cmd, &mut q_d, &mut v_d)
                .is_err()
        {
            // Cannot happen with the loop's own buffers; hold the joints if it does.
            q_d.copy_from_slice(&q[model.nq() - nj..]);
            v_d.fill(0.0);
        }
        // The command of `delay` ticks ago acts (this one with no delay).
        let [tau, q_d_now, v_d_now, gains] = queue.push(cmd.tau(), &q_d, &v_d, cmd.gains());
        if servo {
            plant.apply_command(tau, q_d_now, v_d_now, gains);
        } else {
            plant.apply_torques(tau);
        }
        plant.step(t)?;
        let t_end = t + program.dt;
        let frame = match observer.as_deref_mut() {
            Some(o) if t_end + 1e-9 >= next_frame => {
                next_frame +=
                    o.period() * ((t_end + 1e-9 - next_frame) / o.period()).ceil().max(1.0);
                Some((true_com, refs.com_ref, refs.active.clone(), refs.walk))
            }
            _ => None,
        };
        let failed = result.is_err();
        // What the position formulation commands: the CoM and base of `q^c`.
        let (com_cmd, base_cmd, servo_error) = match controller.position_report() {
            Some(r) if model.base_nq() == 7 => {
                let qc = r.configuration;
                let c = wbc_runtime::dynamics::center_of_mass(model, &mut com_data, qc);
                let bq = model.nq() - nj;
                let worst = (0..nj)
                    .map(|j| ((qc[bq + j] - q_true[bq + j]).abs(), j))
                    .fold((0.0, 0), |a, b| if b.0 > a.0 { b } else { a });
                ([c.x, c.y, c.z], base_pose(qc), worst)
            }
            _ => ([f64::NAN; 3], [f64::NAN; 5], (f64::NAN, 0)),
        };
        let base_true = if model.base_nq() == 7 {
            base_pose(&q_true)
        } else {
            [f64::NAN; 5]
        };
        let tick = Tick {
            index,
            t,
            controller: &controller,
            result: &result,
            tau: cmd.tau(),
            solve,
            refs,
            true_com,
            estimate_error,
            com_cmd,
            base: [base_true, base_cmd],
            servo_error,
        };
        let stop = recorder.record(tick, &plant);
        let hook = match observer.as_deref_mut() {
            Some(o) => o.tick(index, &controller).map_err(RunError::Observer)?,
            None => Flow::Continue,
        };
        if let (Some(o), Some((com, com_ref, active, walk))) = (observer.as_deref_mut(), frame) {
            let info = FrameInfo {
                t: t_end,
                com,
                com_ref,
                active: &active,
                names: &names,
                walk: walk.as_ref(),
                failed,
            };
            if o.frame(&info, &mut plant).map_err(RunError::Observer)? == Flow::Stop {
                break;
            }
        }
        if stop || hook == Flow::Stop {
            break;
        }
    }
    if let Some(o) = observer {
        o.finish().map_err(RunError::Observer)?;
    }
    Ok(recorder.finish(&plant, &schedule))
}

/// Applies `[plant.error]` to the scene's compiled model, and without actuator saturation lifts
/// MuJoCo's own limits of the actuators that drive the program's joints (so that nothing clamps).
/// Returns the model-error notes (also kept in [`Scene::notes`]).
pub fn prepare_plant(
    scene: &mut Scene,
    program: &Program,
    plant: &PlantSpec,
) -> Result<Vec<String>, RunError> {
    let model = &program.model;
    let mut ids = Vec::with_capacity(model.nj());
    for k in 0..model.nj() {
        let name = &model.joint(k).name;
        let id = scene
            .model
            .name_to_id(MjtObjBase::mjOBJ_JOINT, name)
            .ok_or_else(|| crate::convention::MatchError::MissingJoint(name.clone()))?;
        ids.push((name.clone(), id));
    }
    let mj = &mut scene.model;
    let joints: Vec<(String, usize)> = ids
        .iter()
        .map(|(n, id)| (n.clone(), mj.jnt_dofadr()[*id] as usize))
        .collect();
    let notes = if plant.error.is_empty() {
        Vec::new()
    } else {
        plant.error.apply(mj, &joints)?
    };
    // A servo's kd as MuJoCo joint damping, integrated implicitly (see `actuator`).
    for (name, dof) in &joints {
        mj.dof_damping_mut()[*dof] += plant.actuator.implicit_damping(name);
    }
    if !plant.actuator.saturation {
        let nu = mj.ffi().nu as usize;
        for a in 0..nu {
            let driven = mj.actuator_trntype()[a] == MjtTrn::mjTRN_JOINT
                && ids
                    .iter()
                    .any(|(_, id)| mj.actuator_trnid()[a][0] as usize == *id);
            if driven {
                mj.actuator_ctrllimited_mut()[a] = false;
                mj.actuator_forcelimited_mut()[a] = false;
            }
        }
        for (_, id) in &ids {
            mj.jnt_actfrclimited_mut()[*id] = false;
        }
    }
    scene.notes.extend(notes.iter().cloned());
    Ok(notes)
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
        wbc_runtime::program::Formulation::Position => {
            format!("position formulation, {:?} backend", p.solver.backend)
        }
    };
    format!(
        "{model}, {cone} cone, {solver}, {} levels, {} tasks",
        p.levels.len(),
        p.tasks.len()
    )
}

/// A free-flyer configuration's base position and the roll and pitch of its base frame
/// (x, y, z, roll, pitch; the quaternion stored `x y z w` at `q[3..7]`).
fn base_pose(q: &[f64]) -> [f64; 5] {
    let r = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
        q[6], q[3], q[4], q[5],
    ));
    let (roll, pitch, _) = r.euler_angles();
    [q[0], q[1], q[2], roll, pitch]
}
