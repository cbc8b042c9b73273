//! Walking in MuJoCo (issue #6): the CI variants of the walking scenarios (4 footsteps forward or
//! in place, the whole 30° turn) on TALOS and G1 must meet every pass criterion of their files,
//! and bad `[walk]` sections must be refused with the key and the reason.

mod common;

use std::path::Path;

use wbc_gait::footsteps::{Pose2, Side};
use wbc_sim::metrics::{self, Metrics};
use wbc_sim::run::{run, Recording};
use wbc_sim::scenario::Scenario;

fn passes(name: &str) -> (Recording, Metrics) {
    let (rec, m) = common::passes(
        name,
        &[
            "no fall",
            "solver failures",
            "max slip",
            "max landing position error",
            "max landing yaw error",
            "min CoP margin in the support polygon",
            "footsteps landed",
        ],
    );
    println!("{}", metrics::landing_table(&rec));
    (rec, m)
}

fn forward(name: &str, length: f64) {
    let (rec, m) = passes(name);
    let w = rec.walk.as_ref().expect("a walk");
    assert_eq!(w.footsteps.len(), 5, "4 steps and the closing one");
    // The CoM travels 4 step lengths and ends between the feet.
    assert!(
        (m.com_travel - 4.0 * length).abs() < 0.02,
        "{name}: CoM travel {:.3} m",
        m.com_travel
    );
    let last = rec.samples.last().unwrap();
    let l = &w.landings;
    let mid = 0.5 * (l[l.len() - 1].actual.x + l[l.len() - 2].actual.x);
    assert!(
        (last.com[0] - mid).abs() < 0.01,
        "{name}: CoM not between the feet at the end"
    );
}

fn turn(name: &str) {
    let (rec, _) = passes(name);
    let w = rec.walk.as_ref().expect("a walk");
    let yaw = |side: Side| {
        w.landings
            .iter()
            .rev()
            .find(|l| l.side == side)
            .map(|l| l.actual.yaw.to_degrees())
            .unwrap()
    };
    for side in [Side::Left, Side::Right] {
        assert!(
            (yaw(side) - 30.0).abs() < 1.0,
            "{name}: {side:?} foot at {}°",
            yaw(side)
        );
    }
}

#[test]
fn talos_walk_4_steps() {
    forward("talos_walk", 0.15);
}

#[test]
fn g1_walk_4_steps() {
    forward("g1_walk", 0.10);
}

/// The walks with every contact's `cone = "exact"` (scenario key `cone`): the dense backend's
/// second-order cones, in the same closed loop and under the same criteria.
#[test]
fn exact_cone_walks_4_steps() {
    for (name, step) in [("talos_walk_exact", 0.15), ("g1_walk_exact", 0.10)] {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../scenarios")
            .join(format!("{name}.toml"));
        let program = Scenario::load(&path).unwrap().build_program().unwrap();
        assert!(program
            .contacts
            .iter()
            .all(|c| c.cone == wbc_runtime::program::Cone::Exact));
        forward(name, step);
    }
}

#[test]
fn talos_walk_in_place() {
    passes("talos_walk_in_place");
}

#[test]
fn g1_walk_in_place() {
    passes("g1_walk_in_place");
}

#[test]
fn talos_turn_30_degrees() {
    turn("talos_turn");
}

#[test]
fn g1_turn_30_degrees() {
    turn("g1_turn");
}

const PROGRAM: &str = r#"
name = "bad_walk"
duration = 8.0
spec = "../examples/talos_walk.toml"
"#;

fn refused(walk: &str, expect: &[&str]) {
    let text = format!("{PROGRAM}{walk}");
    let e = match Scenario::from_str(&text, Path::new(".")) {
        Ok(s) => {
            // Errors that need the robot come when the run starts.
            let p = s.build_program().expect("program");
            match run(&s, &p) {
                Ok(_) => panic!("accepted:\n{walk}"),
                Err(e) => e.to_string(),
            }
        }
        Err(e) => e.to_string(),
    };
    for x in expect {
        assert!(e.contains(x), "error `{e}` does not mention `{x}`");
    }
}

#[test]
fn bad_walk_sections_are_refused_with_the_key() {
    refused("[walk]\nlength = 0.1\n", &["[walk]", "`steps`"]);
    refused("[walk]\nsteps = 0\n", &["`steps`", "at least one"]);
    refused(
        "[walk]\nsteps = 2\n[[walk.footstep]]\nfoot = \"left\"\nx = 0.1\ny = 0.1\n",
        &["`footstep`", "not both"],
    );
    refused(
        "[walk]\nsteps = 2\nfirst = \"middle\"\n",
        &["`first`", "middle"],
    );
    refused(
        "[walk]\nsteps = 2\nsingle_support = 0.0\n",
        &["`single_support`"],
    );
    refused(
        "[walk]\nsteps = 2\nswing_height = -0.1\n",
        &["`swing_height`"],
    );
    refused(
        "[walk]\nsteps = 2\nforce_margin = 0.5\n",
        &["`force_margin`"],
    );
    refused("[walk]\nsteps = 2\npreview_r = 0.0\n", &["preview_r"]);
    refused("[walk]\nsteps = 2\nlength = 3.0\n", &["`length`"]);
    refused(
        "[walk]\nsteps = 2\nstepz = 3\n",
        &["unknown field", "stepz"],
    );
    refused("[walk]\nsteps = 2\nlength = \"far\"\n", &["length"]);
    refused(
        "[walk]
steps = 2
width = 0.01
",
        &["footstep[1]", "overlap"],
    );
    refused(
        "[walk]\n[[walk.footstep]]\nfoot = \"left\"\nx = 0.1\ny = 0.1\n[[walk.footstep]]\nfoot = \"left\"\nx = 0.2\ny = 0.1\n",
        &["footstep[1]", "alternate"],
    );
    refused(
        "[walk]\nsteps = 10\nlength = 0.1\n",
        &["`duration`", "ends before the walk"],
    );
    // A [walk] drives the roles of the task file's [walking] section: a task file without one
    // is refused, naming the section.
    let s = Scenario::from_str(
        &format!(
            "{}[walk]\nsteps = 2\n",
            PROGRAM.replace("talos_walk.toml", "talos_balance.toml")
        ),
        Path::new("."),
    )
    .expect("parses");
    let e = s.build_program().expect_err("no [walking]");
    assert!(e.to_string().contains("[walking]"), "{e}");
}

#[test]
fn explicit_footsteps_are_in_the_initial_walking_frame() {
    let text = format!(
        "{PROGRAM}[walk]\n[[walk.footstep]]\nfoot = \"right\"\nx = 0.1\ny = -0.1\n[[walk.footstep]]\nfoot = \"left\"\nx = 0.2\ny = 0.1\nyaw_deg = 10.0\n"
    );
    let s = Scenario::from_str(&text, Path::new(".")).unwrap();
    let w = s.walk.as_ref().unwrap();
    let start = [Pose2::new(0.5, 1.1, 0.0), Pose2::new(0.5, 0.9, 0.0)];
    let plan = w.plan(start).unwrap();
    assert_eq!(plan.steps.len(), 2);
    assert_eq!(plan.steps[0].side, Side::Right);
    assert!(
        (plan.steps[0].pose.x - 0.6).abs() < 1e-12 && (plan.steps[0].pose.y - 0.9).abs() < 1e-12
    );
    assert!((plan.steps[1].pose.yaw - 10f64.to_radians()).abs() < 1e-12);
}
