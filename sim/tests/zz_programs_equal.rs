//! Temporary: the compiled task files equal the code-built programs they replace.
use wbc_compiler::robots::Robot;
use wbc_runtime::program::{Backend, Cone, Program};
use wbc_sim::programs::{self, Behaviour, Feet, Tuning};

fn compiled(name: &str) -> Program {
    let mut s = wbc_spec::SourceMap::new();
    match wbc_compiler::compile_file(format!("../examples/{name}.toml"), &mut s) {
        Ok((p, _)) => p,
        Err(d) => panic!("{}", d.render(&s)),
    }
}

fn close(a: &str, b: &str) -> bool {
    // Compare Debug strings number by number with a relative tolerance (fmax literals).
    let ta: Vec<&str> = a
        .split(|c: char| c == ',' || c == ' ' || c == '[' || c == ']' || c == '(' || c == ')')
        .collect();
    let tb: Vec<&str> = b
        .split(|c: char| c == ',' || c == ' ' || c == '[' || c == ']' || c == '(' || c == ')')
        .collect();
    ta.len() == tb.len()
        && ta.iter().zip(&tb).all(|(x, y)| {
            x == y
                || match (x.parse::<f64>(), y.parse::<f64>()) {
                    (Ok(u), Ok(v)) => (u - v).abs() <= 1e-6 * u.abs().max(v.abs()),
                    _ => false,
                }
        })
}

#[test]
fn compiled_task_files_equal_the_code_built_programs() {
    let cases = [
        (
            Robot::Talos,
            Behaviour::SingleSupport,
            Feet::WrenchCone,
            Cone::Pyramid,
            Backend::Dense,
            "talos_lift_foot",
        ),
        (
            Robot::Talos,
            Behaviour::SingleSupport,
            Feet::WrenchCone,
            Cone::Exact,
            Backend::Clarabel,
            "talos_lift_foot_exact",
        ),
        (
            Robot::Talos,
            Behaviour::SingleSupport,
            Feet::FourForces,
            Cone::Pyramid,
            Backend::Dense,
            "talos_lift_foot_four_forces",
        ),
        (
            Robot::Talos,
            Behaviour::Walk,
            Feet::WrenchCone,
            Cone::Pyramid,
            Backend::Dense,
            "talos_walk",
        ),
        (
            Robot::G1,
            Behaviour::SingleSupport,
            Feet::WrenchCone,
            Cone::Pyramid,
            Backend::Dense,
            "g1_lift_foot",
        ),
        (
            Robot::G1,
            Behaviour::SingleSupport,
            Feet::WrenchCone,
            Cone::Exact,
            Backend::Clarabel,
            "g1_lift_foot_exact",
        ),
        (
            Robot::G1,
            Behaviour::SingleSupport,
            Feet::FourForces,
            Cone::Pyramid,
            Backend::Dense,
            "g1_lift_foot_four_forces",
        ),
        (
            Robot::G1,
            Behaviour::Walk,
            Feet::WrenchCone,
            Cone::Pyramid,
            Backend::Dense,
            "g1_walk",
        ),
    ];
    let mut bad = Vec::new();
    for (robot, b, feet, cone, backend, file) in cases {
        let tuning = Tuning {
            mu: if robot == Robot::G1 { 0.6 } else { 0.3 },
            ..Tuning::default()
        };
        let mut code = programs::program(robot, b, feet, cone, backend, &tuning);
        let mut comp = compiled(file);
        code.layout = comp.layout.clone();
        comp.walking = None;
        let fields: [(&str, String, String); 9] = [
            (
                "model",
                format!("{:?}", code.model),
                format!("{:?}", comp.model),
            ),
            ("dt", format!("{:?}", code.dt), format!("{:?}", comp.dt)),
            (
                "formulation",
                format!("{:?}", code.formulation),
                format!("{:?}", comp.formulation),
            ),
            (
                "solver",
                format!("{:?}", code.solver),
                format!("{:?}", comp.solver),
            ),
            (
                "controlled",
                format!("{:?}", code.controlled),
                format!("{:?}", comp.controlled),
            ),
            (
                "contacts",
                format!("{:?}", code.contacts),
                format!("{:?}", comp.contacts),
            ),
            (
                "tasks",
                format!("{:?}", code.tasks),
                format!("{:?}", comp.tasks),
            ),
            (
                "levels",
                format!("{:?}", code.levels),
                format!("{:?}", comp.levels),
            ),
            (
                "limits",
                format!("{:?}", code.limits),
                format!("{:?}", comp.limits),
            ),
        ];
        for (f, a, c) in fields {
            let ok = close(&a, &c);
            println!("{file}: {f} {}", if ok { "equal" } else { "DIFFERS" });
            if !ok {
                bad.push(format!("{file}.{f}:\n code {a}\n comp {c}"));
            }
        }
    }
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}
