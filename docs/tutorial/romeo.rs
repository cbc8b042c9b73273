//! docs/tutorial.md, step 7: Romeo's balancing controller in a Rust program. It checks the task
//! file as `wbc-compile` does, runs one tick of the controller at the standing posture, then
//! the closed loop in MuJoCo (the scenario `wbc-sim run` runs) and prints its metrics.
//!
//! `cargo run --release --example tutorial_romeo [-- --short]` (from the repository root).

use std::error::Error;
use wbc::check::check_file;
use wbc::compiler::robots::Robot;
use wbc::runtime::controller::Controller;
use wbc::spec::SourceMap;
use wbc_sim::{metrics, run::run as closed_loop, scenario::Scenario};

fn main() -> Result<(), Box<dyn Error>> {
    run(std::env::args().any(|a| a == "--short"))
}

/// The whole program; `short` runs the scenario's `[short]` variant (as CI does).
pub fn run(short: bool) -> Result<(), Box<dyn Error>> {
    // 1. Check and compile the task file (the spec, the URDF, a dry first tick).
    let mut sources = SourceMap::new();
    let (program, warnings) = check_file("docs/tutorial/romeo_balance.toml", &mut sources)
        .map_err(|d| d.render(&sources))?;
    print!("{}", warnings.render(&sources));

    // 2. One tick at the standing posture: the feet carry the weight.
    let mut controller = Controller::new(&program)?;
    let mut cmd = controller.command();
    let q = Robot::Romeo.standing(&program.model);
    let v = vec![0.0; program.model.nv()];
    controller
        .step(&q, &v, &mut cmd)
        .map_err(|e| controller.describe(&e))?;
    let mut fz = 0.0;
    for foot in ["left_foot", "right_foot"] {
        let handle = controller.contact(foot).ok_or("no such contact")?;
        fz += controller.contact_wrench(handle, &cmd)[2];
    }
    let weight = program.model.mass() * 9.81;
    println!("first tick: feet carry {fz:.1} N of {weight:.1} N");

    // 3. The closed loop in MuJoCo, and its balancing metrics against the scenario's criteria.
    let mut scenario = Scenario::load("docs/tutorial/romeo_stand_sway.toml")?;
    if short {
        scenario = scenario.shortened();
    }
    let recording = closed_loop(&scenario, &program)?;
    let m = metrics::compute(&recording);
    println!("{}", metrics::table(&recording, &m));
    let failed: Vec<_> = metrics::check(&m, &scenario.criteria)
        .into_iter()
        .filter(|c| !c.pass)
        .map(|c| format!("{} = {} (bound {})", c.name, c.value, c.bound))
        .collect();
    if !failed.is_empty() {
        return Err(format!("criteria failed: {failed:?}").into());
    }
    println!("every criterion holds over {:.1} s", m.simulated);
    Ok(())
}
