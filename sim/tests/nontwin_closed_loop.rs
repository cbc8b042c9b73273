//! Issue #13 in CI: the short variants of `scenarios/nontwin/` on TALOS and G1, each against every
//! pass criterion of its file. On the non-twin MJCF plants with PD servos: stand-sway (CoP margin
//! and foot tilt in double support), the walk (4 steps) and pushes in every direction of the push
//! scenario; on plants with model errors: the CoM sag after 2 s with every link 10 % heavier and
//! with a 5 kg payload, and standing and walking with no joint damping or friction. The
//! controllers are `examples/*_{balance,walk}_robust.toml`.

mod common;

use common::passes;
use wbc_sim::push::survives;

macro_rules! nontwin_tests {
    ($($test:ident => $file:literal),* $(,)?) => {
        $(
            #[test]
            fn $test() {
                passes(concat!("nontwin/", $file), &[]);
            }
        )*
    };
}

nontwin_tests! {
    talos_stand_sway => "talos_stand_sway",
    talos_stand_sway_lag => "talos_stand_sway_lag",
    talos_walk => "talos_walk",
    talos_heavier => "talos_heavier",
    talos_payload => "talos_payload",
    talos_ideal_joints => "talos_ideal_joints",
    talos_walk_ideal_joints => "talos_walk_ideal_joints",
    g1_stand_sway => "g1_stand_sway",
    g1_stand_sway_lag => "g1_stand_sway_lag",
    g1_walk => "g1_walk",
    g1_heavier => "g1_heavier",
    g1_payload => "g1_payload",
    g1_ideal_joints => "g1_ideal_joints",
    g1_walk_ideal_joints => "g1_walk_ideal_joints",
}

/// A push of `force` N in every direction of the push scenario of `robot`, each survived. The
/// forces are about 3/4 of the smallest largest push survived over the directions, measured with
/// the full search (`wbc-sim run scenarios/nontwin/*_push.toml`, 2026-12-21: TALOS 258 / 357 /
/// 217 N forward / backward / sideways, G1 135 / 170 / 182 N).
fn survives_pushes(robot: &str, force: f64) {
    let s = common::scenario(&format!("nontwin/{robot}_push"));
    let p = s.build_program().expect("program");
    let directions = &s.push_search.as_ref().expect("[push_search]").directions;
    assert_eq!(directions.len(), 3);
    for (name, dir) in directions {
        let ok = survives(&s, &p, *dir, force).expect("closed loop");
        assert!(ok, "{robot}: fell after a {force} N push {name}");
    }
}

#[test]
fn talos_survives_160_n_pushes() {
    survives_pushes("talos", 160.0);
}

#[test]
fn g1_survives_100_n_pushes() {
    survives_pushes("g1", 100.0);
}
