//! The relative pose task closed loop (docs/method.md §2.1): TALOS holds its right gripper at a
//! fixed pose in its left gripper's frame while the torso turns and pitches
//! (`scenarios/talos_bimanual_hold.toml`, shortened); the relative pose error stays within the
//! scenario's bounds (max position and orientation error), with every other criterion.

mod common;

use common::passes;

#[test]
fn talos_bimanual_hold() {
    let (_, m) = passes(
        "talos_bimanual_hold",
        &[
            "relative pose max position error",
            "relative pose max orientation error",
        ],
    );
    println!(
        "relative pose error: position RMS {:.3} mm, max {:.3} mm; orientation RMS {:.4}°, max {:.4}°",
        m.relative_position_rms * 1e3,
        m.relative_position_max * 1e3,
        m.relative_orientation_rms.to_degrees(),
        m.relative_orientation_max.to_degrees()
    );
    assert!(m.relative_position_max.is_finite() && m.relative_orientation_max.is_finite());
}
