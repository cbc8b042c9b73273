//! Helpers of the tests and benches on the real robots: programs compiled from the task files in
//! `examples/`, standing states, CoM references, a plant.
#![allow(dead_code)]
#![allow(clippy::needless_range_loop)]

pub mod alloc;
pub mod dl;
pub mod scaling;

use wbc_compiler::robots::Robot;
use wbc_runtime::controller::{Position, Target};
use wbc_runtime::model::Model;
use wbc_runtime::program::Program;

/// The program compiled from `examples/<name>.toml`; panics with the rendered diagnostics when
/// the task file does not compile.
pub fn compile_example(name: &str) -> Program {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(format!("{name}.toml"));
    let mut sources = wbc_spec::SourceMap::new();
    match wbc_compiler::compile_file(&path, &mut sources) {
        Ok((program, _warnings)) => program,
        Err(diagnostics) => panic!(
            "examples/{name}.toml does not compile:\n{}",
            diagnostics.render(&sources)
        ),
    }
}

/// A controller for `program` at `robot`'s standing state `(q, v = 0)` after one tick, the CoM
/// reference that tick captured then moved by `shift` (no feedforward); returns it with its
/// command and the state. Panics with the controller's description if the tick fails.
pub fn standing_com_shifted(
    program: &Program,
    robot: Robot,
    shift: [f64; 3],
) -> (
    wbc_runtime::controller::Controller,
    wbc_runtime::controller::Command,
    Vec<f64>,
    Vec<f64>,
) {
    let q = robot.standing(&program.model);
    let v = vec![0.0; program.model.nv()];
    let mut c = wbc_runtime::controller::Controller::new(program).unwrap();
    let mut cmd = c.command();
    c.step(&q, &v, &mut cmd)
        .unwrap_or_else(|e| panic!("{}", c.describe(&e)));
    let com = c.task("com").expect("a `com` task");
    let r = c.reference(com).position().expect("a 3D reference");
    let moved = [r[0] + shift[0], r[1] + shift[1], r[2] + shift[2]];
    c.set_reference(com, Target::Position(Position(moved)), &[0.0; 3], &[0.0; 3])
        .unwrap();
    (c, cmd, q, v)
}

/// TALOS's half-sitting with the legs in the deep squat of `examples/talos_squat_pads.toml`
/// (hip pitch −1.12, knee 2.3, ankle pitch −1.18 rad).
pub fn talos_squat(model: &Model) -> Vec<f64> {
    let mut q = Robot::Talos.standing(model);
    for (j, x) in [("3", -1.12), ("4", 2.3), ("5", -1.18)] {
        for side in ["left", "right"] {
            let k = model.joint_index(&format!("leg_{side}_{j}_joint")).unwrap();
            q[model.joint_q_index(k)] = x;
        }
    }
    q
}

/// Sets a sideways CoM sway `y = amp · sin(π t)` (0.5 Hz) around `c0`, with its velocity and
/// acceleration as feedforward.
pub fn sway_com(
    c: &mut wbc_runtime::controller::Controller,
    com: wbc_runtime::controller::TaskHandle,
    c0: [f64; 3],
    amp: f64,
    t: f64,
) {
    let w = std::f64::consts::PI;
    let (s, co) = (w * t).sin_cos();
    c.set_reference(
        com,
        Target::Position(Position([c0[0], c0[1] + amp * s, c0[2]])),
        &[0.0, amp * w * co, 0.0],
        &[0.0, -amp * w * w * s, 0.0],
    )
    .unwrap();
}

/// The controller's own model as the plant: `v += v̇ dt` (unless the command is the safe one),
/// `q ← q ⊕ v dt`; `qn` is scratch.
pub fn euler_plant(
    model: &Model,
    cmd: &wbc_runtime::controller::Command,
    dt: f64,
    q: &mut [f64],
    v: &mut [f64],
    qn: &mut [f64],
) {
    if !cmd.is_safe() {
        for (vi, ai) in v.iter_mut().zip(cmd.vdot()) {
            *vi += ai * dt;
        }
    }
    wbc_runtime::configuration::integrate(model, q, v, dt, qn);
    q.copy_from_slice(qn);
}

/// The program of `examples/<name>.toml` with its `controller.formulation` line replaced by
/// `formulation` (the file's other lines unchanged): the twins of one task file.
pub fn compile_example_as(name: &str, formulation: &str) -> Program {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(format!("{name}.toml"));
    let text = std::fs::read_to_string(&path).unwrap();
    let mut found = false;
    let text: String = text
        .lines()
        .map(|l| {
            if l.trim_start().starts_with("formulation") {
                found = true;
                format!("formulation = \"{formulation}\"")
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    assert!(found, "examples/{name}.toml has no `formulation` line");
    let mut sources = wbc_spec::SourceMap::new();
    let mut cache = wbc_compiler::compile::UrdfCache::new();
    match wbc_compiler::compile::compile_source(
        &text,
        path.to_str().unwrap(),
        &mut sources,
        &mut cache,
    ) {
        Ok((program, _)) => program,
        Err(d) => panic!("{name} as {formulation}:\n{}", d.render(&sources)),
    }
}

/// One task file run both ways, for timing the position formulation beside the torque one
/// (`benches/tick.rs`, `examples/position_tick.rs`).
pub struct FormulationTwins {
    /// The standing configuration and zero velocity.
    pub q: Vec<f64>,
    pub v: Vec<f64>,
    /// `examples/<robot>_balance_position.toml` compiled with `formulation = "inverse_dynamics"`,
    /// after one tick, and its command.
    pub torque: wbc_runtime::controller::Controller,
    pub torque_cmd: wbc_runtime::controller::Command,
    /// The same file as written (`formulation = "position"`), measuring the torque solution's
    /// wrenches and torques, after one tick, and its command.
    pub position: wbc_runtime::controller::Controller,
    pub position_cmd: wbc_runtime::controller::Command,
}

impl FormulationTwins {
    /// The twins of `robot` standing.
    pub fn new(robot: Robot) -> Self {
        use wbc_runtime::controller::Controller;
        let file = format!("{}_balance_position", robot.name());
        let tp = compile_example_as(&file, "inverse_dynamics");
        let q = robot.standing(&tp.model);
        let v = vec![0.0; tp.model.nv()];
        let mut torque = Controller::new(&tp).unwrap();
        let mut torque_cmd = torque.command();
        torque.step(&q, &v, &mut torque_cmd).unwrap();
        let pp = compile_example(&file);
        let mut position = Controller::new(&pp).unwrap();
        let mut position_cmd = position.command();
        for c in &pp.contacts {
            let w = torque.contact_wrench(torque.contact(&c.name).unwrap(), &torque_cmd);
            position
                .set_measured_wrench(position.contact(&c.name).unwrap(), &w[..c.motion_dim()])
                .unwrap();
        }
        position.set_measured_torques(torque_cmd.tau()).unwrap();
        position.step(&q, &v, &mut position_cmd).unwrap();
        FormulationTwins {
            q,
            v,
            torque,
            torque_cmd,
            position,
            position_cmd,
        }
    }

    /// One position tick with the robot measured at its commanded configuration (stiff servos
    /// tracking; a measured state held apart from `q^c` would wind the CoM feedback of eq. 21
    /// up over a long run); `qm` is scratch of `nq` entries.
    pub fn position_tick(&mut self, qm: &mut [f64]) -> usize {
        qm.copy_from_slice(self.position.position_report().unwrap().configuration);
        self.position
            .step(qm, &self.v, &mut self.position_cmd)
            .unwrap()
            .iterations
    }

    /// One torque tick at the standing state.
    pub fn torque_tick(&mut self) -> usize {
        self.torque
            .step(&self.q, &self.v, &mut self.torque_cmd)
            .unwrap()
            .iterations
    }
}

/// A controller ticking at a fixed state while its CoM reference sways sideways,
/// `y = 0.04 sin(π k / 1000)` at tick `k`: the load of the tick benchmarks
/// (`examples/tick_profile.rs`, `examples/tick_vs_tsid.rs`, `examples/scaling.rs`).
pub struct SwayingTick {
    pub ctl: wbc_runtime::controller::Controller,
    pub cmd: wbc_runtime::controller::Command,
    pub q: Vec<f64>,
    pub v: Vec<f64>,
    com: wbc_runtime::controller::TaskHandle,
    c0: [f64; 3],
    /// Ticks swayed so far (the sway's clock).
    ticks: usize,
}

impl SwayingTick {
    /// `program` at `(q, v)` after one tick, which captures the reference of its `com` task;
    /// the controller's description of the error if that tick fails.
    pub fn new(program: &Program, q: Vec<f64>, v: Vec<f64>) -> Result<SwayingTick, String> {
        use wbc_runtime::controller::Controller;
        let mut ctl = Controller::new(program).map_err(|e| e.to_string())?;
        let mut cmd = ctl.command();
        ctl.step(&q, &v, &mut cmd).map_err(|e| ctl.describe(&e))?;
        let com = ctl.task("com").ok_or("no `com` task")?;
        let p = ctl.reference(com).position().ok_or("a 3D CoM reference")?;
        Ok(SwayingTick {
            ctl,
            cmd,
            q,
            v,
            com,
            c0: p,
            ticks: 0,
        })
    }

    /// `examples/<robot>_tick.toml` standing.
    pub fn standing(robot: Robot) -> SwayingTick {
        let p = compile_example(&format!("{}_tick", robot.name()));
        let q = robot.standing(&p.model);
        let v = vec![0.0; p.model.nv()];
        SwayingTick::new(&p, q, v).unwrap_or_else(|e| panic!("{}: {e}", robot.name()))
    }

    /// Moves the CoM reference to the next tick's sway (outside what a benchmark times).
    pub fn sway(&mut self) {
        let y = 0.04 * (self.ticks as f64 * 1e-3 * std::f64::consts::PI).sin();
        self.ticks += 1;
        let [x, y0, z] = self.c0;
        self.ctl
            .set_reference(
                self.com,
                Target::Position(Position([x, y0 + y, z])),
                &[0.0; 3],
                &[0.0; 3],
            )
            .expect("a CoM reference");
    }

    /// One tick at the fixed state.
    pub fn step(
        &mut self,
    ) -> Result<wbc_runtime::controller::TickInfo, wbc_runtime::controller::StepError> {
        self.ctl.step(&self.q, &self.v, &mut self.cmd)
    }
}
