//! The scaling benchmark's task files (`examples/scaling/`, `tests/common/scaling.rs`): each
//! passes the full check `wbc-compile` runs with no diagnostic at all, has the number of
//! contacts, levels or joints its axis says, and one tick of the controller succeeds at its
//! initial state (the one `benches/scaling.rs` and `examples/scaling.rs` time), with a finite
//! command within the torque limits.

#[path = "common/mod.rs"]
mod common;

use common::scaling::{Axis, CASES};
use wbc_runtime::controller::Controller;

#[test]
fn every_scaling_task_file_compiles_and_ticks() {
    let files: Vec<_> = std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/scaling"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    assert_eq!(
        files.len(),
        CASES.len(),
        "a task file of examples/scaling/ is not a case"
    );
    for case in CASES {
        let path = case.path();
        let first = std::fs::read_to_string(&path).unwrap();
        assert_eq!(
            first.lines().next(),
            Some("#:schema ../../schema/wbc-task.schema.json"),
            "{}",
            case.file
        );
        let mut sources = wbc_spec::SourceMap::new();
        match wbc::check::check_file(&path, &mut sources) {
            Ok((_, d)) => assert!(d.is_empty(), "{}: {}", case.file, d.render(&sources)),
            Err(d) => panic!("{}: {}", case.file, d.render(&sources)),
        }
        let l = case.load();
        let p = &l.program;
        let x = match case.axis {
            Axis::Contacts => p.contacts.iter().filter(|c| c.active).count(),
            Axis::Levels => p.levels.len(),
            Axis::Joints => p.model.nj(),
        };
        assert_eq!(x, case.x, "{}: {} on its axis", case.file, x);
        let mut c = Controller::new(p).unwrap();
        let mut cmd = c.command();
        let info = c
            .step(&l.q, &l.v, &mut cmd)
            .unwrap_or_else(|e| panic!("{}: {}", case.file, c.describe(&e)));
        assert_eq!(info.levels, p.levels.len(), "{}", case.file);
        assert!(!cmd.is_safe(), "{}", case.file);
        let (lo, hi) = (&p.limits.torque_lower, &p.limits.torque_upper);
        for (k, t) in cmd.tau().iter().enumerate() {
            assert!(
                t.is_finite() && *t >= lo[k] - 1e-6 && *t <= hi[k] + 1e-6,
                "{}: τ[{k}] = {t}",
                case.file
            );
        }
    }
}
