//! Helpers of the tests and benches on the real robots: programs compiled from the task files in
//! `examples/`, standing states, CoM references, a plant.
#![allow(dead_code)]
#![allow(clippy::needless_range_loop)]

pub mod alloc;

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
