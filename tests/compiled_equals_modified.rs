//! TEMPORARY (deleted once controller_thermal.rs uses the task files): the thermal variants in
//! `examples/` compile to the program controller_thermal.rs made by editing
//! `examples/talos_thermal.toml`'s compiled program (`layout` not compared: the runtime does not
//! read it, and the edited programs kept the original's).

mod common;

use wbc_runtime::program::{Layout, Program};

fn without_layout(mut p: Program) -> Program {
    p.layout = Layout {
        n: 0,
        variables: vec![],
        constraints: vec![],
        levels: vec![],
    };
    p
}

#[test]
fn thermal_variants_compile_to_the_edited_programs() {
    let base = common::compile_example("talos_thermal");
    let mut edited = base.clone();
    edited.limits.reg_acceleration = 1e-3;
    edited.limits.reg_wrench = 1e-4;
    edited.solver.tolerance = 1e-13;
    let compiled = common::compile_example("talos_thermal_backends");
    assert!(without_layout(compiled) == without_layout(edited));
    println!("talos_thermal_backends.toml: equal to talos_thermal.toml edited");
    let mut edited = base.clone();
    edited.thermal.as_mut().unwrap().minimax = None;
    let compiled = common::compile_example("talos_thermal_weighted");
    assert!(without_layout(compiled) == without_layout(edited));
    println!("talos_thermal_weighted.toml: equal to talos_thermal.toml edited");
}
