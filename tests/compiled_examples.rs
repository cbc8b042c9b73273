//! Spec → compiler → program → runtime: every example spec compiles, instantiates and runs a
//! standing tick on its robot (in double support the contact forces carry the robot's weight).

#![allow(clippy::needless_range_loop)]

use wbc_compiler::compile::compile_file;
use wbc_compiler::robots::Robot;
use wbc_runtime::controller::Controller;
use wbc_spec::SourceMap;

#[test]
fn example_specs_run_a_standing_tick() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    let cases = [
        ("talos_balance.toml", Robot::Talos),
        ("talos_four_forces.toml", Robot::Talos),
        ("talos_exact_cone.toml", Robot::Talos),
        ("talos_single_support.toml", Robot::Talos),
        ("talos_thermal.toml", Robot::Talos),
        ("talos_hand_support.toml", Robot::Talos),
        ("talos_bimanual_hold.toml", Robot::Talos),
        ("g1_balance.toml", Robot::G1),
        ("g1_four_forces.toml", Robot::G1),
        ("g1_single_support.toml", Robot::G1),
    ];
    for (file, robot) in cases {
        let mut sources = SourceMap::new();
        let (program, _warnings) = compile_file(dir.join(file), &mut sources)
            .unwrap_or_else(|d| panic!("{file}:\n{}", d.render(&sources)));
        let mut c = Controller::new(&program).unwrap_or_else(|e| panic!("{file}: {e}"));
        let q = robot.standing(&program.model);
        let v = vec![0.0; program.model.nv()];
        let mut cmd = c.command();
        let info = c
            .step(&q, &v, &mut cmd)
            .unwrap_or_else(|e| panic!("{file}: {}", c.describe(&e)));
        let fz: f64 = program
            .contacts
            .iter()
            .filter(|ct| ct.active)
            .map(|ct| c.contact_wrench(c.contact(&ct.name).unwrap(), &cmd)[2])
            .sum();
        let weight = program.model.mass() * 9.81;
        println!("{file}: {:?} backend, {} levels, {} iterations, Σfz = {fz:.1} N (weight {weight:.1} N)", program.solver.backend, info.levels, info.iterations);
        assert!(cmd.tau().iter().all(|t| t.is_finite()));
        // Single-support specs move the CoM toward the stance foot from the first tick, so the
        // net force differs from the weight there; double support starts at rest.
        if !file.contains("single") {
            assert!(
                (fz - weight).abs() < 0.1 * weight,
                "{file}: Σfz {fz} vs {weight}"
            );
        }
    }
}

/// The lines of `examples/<name>`, trimmed, comments and blank lines left out.
fn lines(name: &str) -> Vec<String> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    std::fs::read_to_string(dir.join(name))
        .unwrap()
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
        .map(String::from)
        .collect()
}

/// Each `examples/NAME_position.toml` that is the position twin of a torque example is that file
/// plus `formulation = "position"` and the position formulation's own tables: the torque runs of
/// NAME.toml are then the position runs' torque twins (scenarios/README.md, Hiraoka et al.'s
/// experiments). Compared line by line, comments and blank lines left out.
#[test]
fn position_twins_only_add_the_position_tables() {
    for name in [
        "talos_squat_pads",
        "g1_squat_pads",
        "talos_table_hold",
        "talos_table_reach",
    ] {
        let (torque, position) = (
            lines(&format!("{name}.toml")),
            lines(&format!("{name}_position.toml")),
        );
        // Walk the position file: every torque line in order, the rest position-only.
        let mut t = torque.iter().peekable();
        let mut in_position_table = false;
        for l in &position {
            if t.peek() == Some(&l) {
                t.next();
                in_position_table = false;
                continue;
            }
            let table_head = matches!(
                l.as_str(),
                "[contact.damping]" | "[contact.relieve]" | "[contact.approach]"
            );
            in_position_table |= table_head;
            assert!(
                table_head || in_position_table || l == "formulation = \"position\"",
                "{name}_position.toml: `{l}` is not in {name}.toml"
            );
        }
        assert!(
            t.peek().is_none(),
            "{name}.toml: `{}` missing from the twin",
            t.next().unwrap()
        );
    }
}

/// `examples/talos_line_contact_no_line_position.toml` is `talos_line_contact_position.toml`
/// without its `[contact.line]` tables, nothing else: the with/without runs of the slope and
/// ledge scenarios (scenarios/position/talos_{wedge,ledge}{,_no_line}.toml) differ only there.
#[test]
fn the_line_contact_twin_only_drops_the_line_tables() {
    let with = lines("talos_line_contact_position.toml");
    let without = lines("talos_line_contact_no_line_position.toml");
    // Drop each `[contact.line]` table (its head and keys up to the next table) from `with`.
    let mut dropped = Vec::new();
    let mut in_line = false;
    let mut tables = 0;
    for l in &with {
        if l.starts_with('[') {
            in_line = l == "[contact.line]";
            tables += usize::from(in_line);
        }
        if !in_line {
            dropped.push(l.clone());
        }
    }
    assert_eq!(tables, 2, "a line table per sole");
    assert_eq!(dropped, without);
}
