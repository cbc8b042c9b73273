//! The ZMP reference of a footstep plan: on the stance foot's ZMP point during single support,
//! moving linearly from the old stance foot to the new one during double support (so it stays in
//! the convex hull of the two soles), from the initial CoM onto the first stance foot at the
//! start, and back between the feet at the end.

use crate::pattern::{Phase, PhaseKind};

/// The ZMP reference at time `t` of a phase list (held before the first and after the last).
pub fn reference(phases: &[Phase], t: f64) -> [f64; 2] {
    let Some(first) = phases.first() else {
        return [0.0; 2];
    };
    let i = phases
        .iter()
        .position(|p| t < p.end)
        .unwrap_or(phases.len() - 1);
    let p = &phases[i];
    let t = t.clamp(first.start, p.end);
    match &p.kind {
        PhaseKind::Single { zmp, .. } => *zmp,
        PhaseKind::Double {
            from,
            to,
            delay,
            transfer,
            ..
        } => {
            let u = if *transfer > 0.0 {
                ((t - p.start - delay) / transfer).clamp(0.0, 1.0)
            } else {
                1.0
            };
            [
                from[0] + (to[0] - from[0]) * u,
                from[1] + (to[1] - from[1]) * u,
            ]
        }
    }
}

/// The reference sampled every `dt` from 0 over `duration` (`⌈duration/dt⌉ + 1` samples).
pub fn sampled(phases: &[Phase], dt: f64, duration: f64) -> Vec<[f64; 2]> {
    let n = (duration / dt).ceil() as usize + 1;
    (0..n).map(|k| reference(phases, k as f64 * dt)).collect()
}
