//! The scaling benchmark's configurations (issue #18 item 3): the task files of
//! `examples/scaling/`, each on one axis — contacts, strict priority levels, joints — and the
//! state it ticks at. Shared by `tests/scaling.rs`, `benches/scaling.rs` and
//! `examples/scaling.rs`.

use wbc_compiler::compile::{compile_cached, UrdfCache};
use wbc_compiler::rest::initial_state;
use wbc_runtime::program::Program;
use wbc_spec::SourceMap;

/// What a configuration varies.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Axis {
    /// Active contacts (TALOS in a deep squat: soles, hands, thigh-on-calf, back and head).
    Contacts,
    /// Strict priority levels (TALOS standing, the same five tasks regrouped).
    Levels,
    /// Joints of the robot model (G1 29, G1 with hands 43, TALOS reduced 32).
    Joints,
}

impl Axis {
    /// Lowercase name, as in the CSV and the plots.
    pub fn name(self) -> &'static str {
        match self {
            Axis::Contacts => "contacts",
            Axis::Levels => "levels",
            Axis::Joints => "joints",
        }
    }

    /// Every axis.
    pub const ALL: [Axis; 3] = [Axis::Contacts, Axis::Levels, Axis::Joints];
}

/// One configuration: `examples/scaling/<file>.toml`, at `x` on its axis.
#[derive(Clone, Copy, Debug)]
pub struct Case {
    /// The axis it belongs to.
    pub axis: Axis,
    /// File stem under `examples/scaling/`.
    pub file: &'static str,
    /// Its value on the axis (contacts, levels or joints); `tests/scaling.rs` checks it against
    /// the compiled program.
    pub x: usize,
}

const fn case(axis: Axis, file: &'static str, x: usize) -> Case {
    Case { axis, file, x }
}

/// Every configuration, axis by axis, in increasing `x`.
pub const CASES: [Case; 11] = [
    case(Axis::Contacts, "talos_contacts_2", 2),
    case(Axis::Contacts, "talos_contacts_4", 4),
    case(Axis::Contacts, "talos_contacts_6", 6),
    case(Axis::Contacts, "talos_contacts_8", 8),
    case(Axis::Levels, "talos_levels_1", 1),
    case(Axis::Levels, "talos_levels_2", 2),
    case(Axis::Levels, "talos_levels_3", 3),
    case(Axis::Levels, "talos_levels_4", 4),
    case(Axis::Joints, "g1_joints_29", 29),
    case(Axis::Joints, "talos_joints_32", 32),
    case(Axis::Joints, "g1_joints_43", 43),
];

/// A configuration compiled, with the state it ticks at.
pub struct Loaded {
    /// The program of the task file.
    pub program: Program,
    /// The compiler's initial state (`wbc_compiler::rest::initial_state`): the posture task's
    /// reference joint angles, the other joints at neutral clamped into their limits, an upright
    /// floating base whose lowest active ground contact touches `z = 0`.
    pub q: Vec<f64>,
    /// Zero velocity.
    pub v: Vec<f64>,
}

impl Case {
    /// Path of the task file.
    pub fn path(&self) -> std::path::PathBuf {
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("examples/scaling")
            .join(format!("{}.toml", self.file))
    }

    /// Compiles the task file (panicking with the rendered diagnostics if it does not) and
    /// computes its initial state.
    pub fn load(&self) -> Loaded {
        let mut sources = SourceMap::new();
        let path = self.path();
        let (spec, _) = wbc_spec::load(&path, &mut sources).unwrap_or_else(|d| {
            panic!("{}:\n{}", path.display(), d.render(&sources));
        });
        let (program, _) = compile_cached(&spec, &mut sources, &mut UrdfCache::new())
            .unwrap_or_else(|d| panic!("{}:\n{}", path.display(), d.render(&sources)));
        let state = initial_state(&spec, &program);
        Loaded {
            program,
            q: state.q,
            v: state.v,
        }
    }
}
