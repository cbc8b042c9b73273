//! Locations of the real robot models provisioned by `scripts/setup.sh`.
//!
//! The URDFs come from PyPI `example-robot-data==6.0.0`, installed under `.deps/py` of the
//! repository (never committed). `WBC_ROBOTS_DIR` overrides the folder holding `talos_data/` and
//! `g1_description/`.

use std::path::PathBuf;

/// A robot model shipped by example-robot-data.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Robot {
    /// PAL TALOS, reduced model (nv = 38).
    Talos,
    /// Unitree G1, 29 DoF (nv = 35).
    G1,
}

impl Robot {
    /// Both robots, for tests and benchmarks that cover each.
    pub const ALL: [Robot; 2] = [Robot::Talos, Robot::G1];

    /// Short lowercase name (`talos`, `g1`).
    pub fn name(self) -> &'static str {
        match self {
            Robot::Talos => "talos",
            Robot::G1 => "g1",
        }
    }

    /// URDF path relative to the robots folder.
    pub fn urdf_relative(self) -> &'static str {
        match self {
            Robot::Talos => "talos_data/robots/talos_reduced.urdf",
            Robot::G1 => "g1_description/urdf/g1_29dof_rev_1_0.urdf",
        }
    }

    /// Names of the left foot, right foot, left hand and right hand frames.
    pub fn end_effectors(self) -> [&'static str; 4] {
        match self {
            Robot::Talos => [
                "left_sole_link",
                "right_sole_link",
                "gripper_left_base_link",
                "gripper_right_base_link",
            ],
            Robot::G1 => [
                "left_ankle_roll_link",
                "right_ankle_roll_link",
                "left_rubber_hand",
                "right_rubber_hand",
            ],
        }
    }

    /// Absolute URDF path (the file may be missing if setup has not run).
    pub fn urdf(self) -> PathBuf {
        robots_dir().join(self.urdf_relative())
    }
}

/// The example-robot-data `robots/` folder.
pub fn robots_dir() -> PathBuf {
    if let Some(dir) = std::env::var_os("WBC_ROBOTS_DIR") {
        return PathBuf::from(dir);
    }
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../.deps/py/cmeel.prefix/share/example-robot-data/robots")
}
