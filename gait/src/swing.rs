//! Swing-foot trajectories: from lift-off to touch-down in `duration`, horizontally and in yaw
//! along a quintic (minimum-jerk) profile, vertically with a clearance bump `64 u³ (1 − u)³`
//! (peak `height` at mid-swing). Both profiles have zero velocity and acceleration at lift-off
//! and touch-down.

use crate::wrap_angle;

/// A foot placement in 3D with yaw only (the sole stays parallel to the ground).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct FootPose {
    /// Position of the sole frame (m).
    pub pos: [f64; 3],
    /// Yaw (rad).
    pub yaw: f64,
}

/// Position, velocity and acceleration of a foot reference (world axes; angular about z).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct FootMotion {
    /// Sole frame position (m).
    pub pos: [f64; 3],
    /// Yaw (rad).
    pub yaw: f64,
    /// Linear velocity (m/s).
    pub vel: [f64; 3],
    /// Yaw rate (rad/s).
    pub yaw_rate: f64,
    /// Linear acceleration (m/s²).
    pub acc: [f64; 3],
    /// Yaw acceleration (rad/s²).
    pub yaw_acc: f64,
}

/// Quintic smoothstep `s(u) = 10u³ − 15u⁴ + 6u⁵` and its first two derivatives (clamped).
pub fn smoothstep(u: f64) -> (f64, f64, f64) {
    if u <= 0.0 {
        return (0.0, 0.0, 0.0);
    }
    if u >= 1.0 {
        return (1.0, 0.0, 0.0);
    }
    let (u2, u3) = (u * u, u * u * u);
    (
        u3 * (10.0 - 15.0 * u + 6.0 * u2),
        30.0 * u2 * (1.0 - u) * (1.0 - u),
        60.0 * u * (1.0 - u) * (1.0 - 2.0 * u),
    )
}

/// Clearance bump `b(u) = 64 u³ (1 − u)³` (b(½) = 1) and its first two derivatives (0 outside).
pub fn bump(u: f64) -> (f64, f64, f64) {
    if !(0.0..=1.0).contains(&u) {
        return (0.0, 0.0, 0.0);
    }
    let w = 1.0 - u;
    (
        64.0 * u.powi(3) * w.powi(3),
        192.0 * u * u * w * w * (w - u),
        384.0 * u * w * (w * w - 3.0 * u * w + u * u),
    )
}

/// The swing reference at time `t` after lift-off (held at the ends outside `[0, duration]`).
pub fn swing(from: &FootPose, to: &FootPose, height: f64, duration: f64, t: f64) -> FootMotion {
    let u = if duration > 0.0 { t / duration } else { 1.0 };
    let (s, ds, dds) = smoothstep(u);
    let (b, db, ddb) = bump(u);
    let (d1, d2) = (1.0 / duration, 1.0 / (duration * duration));
    let mut m = FootMotion::default();
    for k in 0..3 {
        let delta = to.pos[k] - from.pos[k];
        m.pos[k] = from.pos[k] + delta * s;
        m.vel[k] = delta * ds * d1;
        m.acc[k] = delta * dds * d2;
    }
    m.pos[2] += height * b;
    m.vel[2] += height * db * d1;
    m.acc[2] += height * ddb * d2;
    let dyaw = wrap_angle(to.yaw - from.yaw);
    m.yaw = wrap_angle(from.yaw + dyaw * s);
    m.yaw_rate = dyaw * ds * d1;
    m.yaw_acc = dyaw * dds * d2;
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn boundary_conditions_and_clearance() {
        let from = FootPose {
            pos: [0.0, -0.1, 0.0],
            yaw: 0.0,
        };
        let to = FootPose {
            pos: [0.3, -0.05, 0.0],
            yaw: 0.3,
        };
        let (h, d) = (0.05, 0.6);
        for t in [0.0, d] {
            let m = swing(&from, &to, h, d, t);
            let end = if t == 0.0 { &from } else { &to };
            for k in 0..3 {
                assert!((m.pos[k] - end.pos[k]).abs() < 1e-12, "{t}: {m:?}");
                assert!(
                    m.vel[k].abs() < 1e-12 && m.acc[k].abs() < 1e-12,
                    "{t}: {m:?}"
                );
            }
            assert!((m.yaw - end.yaw).abs() < 1e-12);
            assert!(m.yaw_rate.abs() < 1e-12 && m.yaw_acc.abs() < 1e-12);
        }
        let mid = swing(&from, &to, h, d, d / 2.0);
        assert!((mid.pos[2] - h).abs() < 1e-12);
        assert!((mid.pos[0] - 0.15).abs() < 1e-12);
        // The foot never dips below the ground and peaks at mid-swing.
        for i in 0..=600 {
            let m = swing(&from, &to, h, d, d * i as f64 / 600.0);
            assert!(m.pos[2] >= -1e-15 && m.pos[2] <= h + 1e-12);
        }
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let from = FootPose {
            pos: [0.0, 0.1, 0.0],
            yaw: -0.2,
        };
        let to = FootPose {
            pos: [0.15, 0.12, 0.01],
            yaw: 0.4,
        };
        let (h, d, e) = (0.04, 0.7, 1e-6);
        for i in 1..20 {
            let t = d * i as f64 / 20.0;
            let (a, b, c) = (
                swing(&from, &to, h, d, t - e),
                swing(&from, &to, h, d, t),
                swing(&from, &to, h, d, t + e),
            );
            for k in 0..3 {
                let v = (c.pos[k] - a.pos[k]) / (2.0 * e);
                let acc = (c.vel[k] - a.vel[k]) / (2.0 * e);
                assert!((v - b.vel[k]).abs() < 1e-6, "vel {k} at {t}");
                assert!((acc - b.acc[k]).abs() < 1e-5, "acc {k} at {t}");
            }
            assert!(((c.yaw - a.yaw) / (2.0 * e) - b.yaw_rate).abs() < 1e-6);
            assert!(((c.yaw_rate - a.yaw_rate) / (2.0 * e) - b.yaw_acc).abs() < 1e-5);
        }
    }

    #[test]
    fn yaw_takes_the_short_way() {
        let from = FootPose {
            pos: [0.0; 3],
            yaw: 3.0,
        };
        let to = FootPose {
            pos: [0.0; 3],
            yaw: -3.0,
        };
        let m = swing(&from, &to, 0.05, 1.0, 0.5);
        // 3.0 → −3.0 across ±π: the midpoint is at π, not 0.
        assert!(m.yaw.abs() > 3.1, "{}", m.yaw);
    }
}
