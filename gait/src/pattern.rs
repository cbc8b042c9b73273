//! The walking pattern: phases, ZMP reference, CoM by preview control and swing trajectories,
//! sampled at any time.
//!
//! Timeline: an initial double support (the ZMP moves from the initial CoM onto the first stance
//! foot), then per footstep a single support (the foot swings) followed by a double support (the
//! ZMP moves onto the foot that just landed), the last one being the final double support (the
//! ZMP returns between the feet and the CoM comes to rest).

use crate::footsteps::{FootstepPlan, Pose2, Side};
use crate::preview::{CartState, PreviewController};
use crate::swing::{swing, FootMotion, FootPose};
use crate::{invalid, zmp, GaitError};

/// Phase durations (s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Timing {
    /// First double support: the CoM moves onto the first stance foot.
    pub initial: f64,
    /// Single support: one foot swings.
    pub single: f64,
    /// Double support between two steps (the ZMP moves to the new stance foot).
    pub double: f64,
    /// Last double support: the ZMP returns between the feet (over `double`) and the CoM stops.
    pub last: f64,
}

impl Default for Timing {
    fn default() -> Self {
        Timing {
            initial: 1.0,
            single: 0.6,
            double: 0.2,
            last: 1.5,
        }
    }
}

/// Everything besides the footsteps that shapes the pattern.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PatternParams {
    /// Phase durations.
    pub timing: Timing,
    /// Swing-foot clearance at mid-swing (m).
    pub swing_height: f64,
    /// ZMP point in the sole frame during single support (m): (forward, lateral towards the
    /// inside of the foot).
    pub zmp_offset: [f64; 2],
    /// Preview sampling period (s).
    pub preview_dt: f64,
    /// Preview horizon (s).
    pub preview_horizon: f64,
    /// Weight of the ZMP error.
    pub preview_q: f64,
    /// Weight of the jerk.
    pub preview_r: f64,
    /// Gravity (m/s²).
    pub gravity: f64,
}

impl Default for PatternParams {
    fn default() -> Self {
        PatternParams {
            timing: Timing::default(),
            swing_height: 0.05,
            zmp_offset: [0.0, 0.0],
            preview_dt: 0.005,
            preview_horizon: 1.6,
            preview_q: 1.0,
            preview_r: 1e-6,
            gravity: 9.81,
        }
    }
}

/// What happens during a phase.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PhaseKind {
    /// Both feet on the ground; the ZMP rests at `from` for `delay` seconds, then moves to `to`
    /// over `transfer` seconds.
    Double {
        /// ZMP at the start (m).
        from: [f64; 2],
        /// ZMP at the end of the transfer (m).
        to: [f64; 2],
        /// Wait before the transfer (s).
        delay: f64,
        /// Transfer duration (s).
        transfer: f64,
        /// The foot that swings next (it unloads during this phase), if any.
        leaving: Option<Side>,
        /// The foot that just landed (it loads during this phase), if any.
        arriving: Option<Side>,
    },
    /// One foot swings.
    Single {
        /// The supporting foot.
        stance: Side,
        /// Index of the footstep in the plan.
        step: usize,
        /// Swing start (the foot's previous placement).
        from: FootPose,
        /// Swing end (the footstep).
        to: FootPose,
        /// ZMP reference (m).
        zmp: [f64; 2],
    },
}

/// A time interval of the walk.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Phase {
    /// Start (s).
    pub start: f64,
    /// End (s).
    pub end: f64,
    /// What happens.
    pub kind: PhaseKind,
}

/// One foot's reference at a time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FootRef {
    /// Sole frame motion.
    pub motion: FootMotion,
    /// Planned to be on the ground.
    pub support: bool,
    /// While swinging: the footstep index, time since lift-off and the swing duration.
    pub swing: Option<(usize, f64, f64)>,
}

/// The pattern at one time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WalkSample {
    /// CoM position (m).
    pub com: [f64; 3],
    /// CoM velocity (m/s).
    pub com_vel: [f64; 3],
    /// CoM acceleration (m/s²).
    pub com_acc: [f64; 3],
    /// ZMP reference (m).
    pub zmp_ref: [f64; 2],
    /// ZMP of the CoM trajectory on the cart-table model (m).
    pub zmp: [f64; 2],
    /// Feet `[left, right]`.
    pub feet: [FootRef; 2],
    /// Index of the current phase.
    pub phase: usize,
}

/// A complete walking pattern.
#[derive(Clone, Debug)]
pub struct WalkPattern {
    /// The footsteps.
    pub plan: FootstepPlan,
    /// Parameters.
    pub params: PatternParams,
    /// Phases in time order, from 0 to [`WalkPattern::duration`].
    pub phases: Vec<Phase>,
    /// Height of the ground plane the soles stand on (m).
    pub ground: f64,
    /// CoM height (constant, m).
    pub com_height: f64,
    /// The preview controller.
    pub preview: PreviewController,
    /// CoM `(x, y)` cart states and jerks per preview sample.
    traj: Vec<([CartState; 2], [f64; 2])>,
}

fn zmp_point(pose: &Pose2, side: Side, offset: [f64; 2]) -> [f64; 2] {
    let p = pose.then(offset[0], -side.sign() * offset[1], 0.0);
    [p.x, p.y]
}

fn foot_pose(p: &Pose2, ground: f64) -> FootPose {
    FootPose {
        pos: [p.x, p.y, ground],
        yaw: p.yaw,
    }
}

impl WalkPattern {
    /// Builds the pattern of `plan` for a robot whose CoM starts at rest at `com0` (its height
    /// above `ground` is the pendulum height).
    pub fn new(
        plan: FootstepPlan,
        params: PatternParams,
        com0: [f64; 3],
        ground: f64,
    ) -> Result<WalkPattern, GaitError> {
        plan.check()?;
        let t = &params.timing;
        let dur = |key: &str, x: f64, min: f64| {
            if x.is_finite() && x >= min && x <= 60.0 {
                Ok(())
            } else {
                Err(invalid(key, format!("{x} s must be in [{min}, 60] s")))
            }
        };
        dur("initial_double_support", t.initial, 0.0)?;
        dur("single_support", t.single, 0.1)?;
        dur("double_support", t.double, 0.0)?;
        dur("final_double_support", t.last, t.double)?;
        if !params.swing_height.is_finite()
            || params.swing_height < 0.0
            || params.swing_height > 0.5
        {
            return Err(invalid(
                "swing_height",
                format!("{} m must be in [0, 0.5] m", params.swing_height),
            ));
        }
        if !params
            .zmp_offset
            .iter()
            .all(|x| x.is_finite() && x.abs() < 0.2)
        {
            return Err(invalid(
                "zmp_offset",
                "each component must be within ±0.2 m",
            ));
        }
        if !com0.iter().all(|x| x.is_finite()) || !ground.is_finite() {
            return Err(invalid(
                "com",
                "the initial CoM and the ground must be finite",
            ));
        }
        let com_height = com0[2] - ground;
        let preview = PreviewController::new(
            params.preview_dt,
            com_height,
            params.gravity,
            params.preview_q,
            params.preview_r,
            params.preview_horizon,
        )?;

        // Phases.
        let mut phases = Vec::with_capacity(2 * plan.steps.len() + 1);
        let mut feet = plan.start;
        let mut now = 0.0;
        let first = plan.steps[0].side;
        let stance0 = first.other();
        let mut zmp_now = [com0[0], com0[1]];
        let z1 = zmp_point(&feet[stance0.index()], stance0, params.zmp_offset);
        phases.push(Phase {
            start: now,
            end: now + t.initial,
            kind: PhaseKind::Double {
                from: zmp_now,
                to: z1,
                delay: 0.5 * t.initial,
                transfer: 0.5 * t.initial,
                leaving: Some(first),
                arriving: None,
            },
        });
        now += t.initial;
        zmp_now = z1;
        for (i, s) in plan.steps.iter().enumerate() {
            let stance = s.side.other();
            phases.push(Phase {
                start: now,
                end: now + t.single,
                kind: PhaseKind::Single {
                    stance,
                    step: i,
                    from: foot_pose(&feet[s.side.index()], ground),
                    to: foot_pose(&s.pose, ground),
                    zmp: zmp_now,
                },
            });
            now += t.single;
            feet[s.side.index()] = s.pose;
            let last = i + 1 == plan.steps.len();
            let (to, d, transfer, leaving) = if last {
                let (l, r) = (feet[0], feet[1]);
                (
                    [0.5 * (l.x + r.x), 0.5 * (l.y + r.y)],
                    t.last,
                    t.double,
                    None,
                )
            } else {
                (
                    zmp_point(&s.pose, s.side, params.zmp_offset),
                    t.double,
                    t.double,
                    Some(plan.steps[i + 1].side),
                )
            };
            phases.push(Phase {
                start: now,
                end: now + d,
                kind: PhaseKind::Double {
                    from: zmp_now,
                    to,
                    delay: 0.0,
                    transfer,
                    leaving,
                    arriving: Some(s.side),
                },
            });
            now += d;
            zmp_now = to;
        }

        // CoM by preview control, x and y.
        let duration = now;
        let r = zmp::sampled(&phases, params.preview_dt, duration);
        let rx: Vec<f64> = r.iter().map(|p| p[0]).collect();
        let ry: Vec<f64> = r.iter().map(|p| p[1]).collect();
        let tx = preview.simulate(&rx, [com0[0], 0.0, 0.0]);
        let ty = preview.simulate(&ry, [com0[1], 0.0, 0.0]);
        let traj = tx
            .iter()
            .zip(&ty)
            .map(|(a, b)| ([a.0, b.0], [a.1, b.1]))
            .collect();
        Ok(WalkPattern {
            plan,
            params,
            phases,
            ground,
            com_height,
            preview,
            traj,
        })
    }

    /// Total duration (s).
    pub fn duration(&self) -> f64 {
        self.phases.last().map_or(0.0, |p| p.end)
    }

    /// Index of the phase at time `t` (clamped).
    pub fn phase_at(&self, t: f64) -> usize {
        self.phases
            .iter()
            .position(|p| t < p.end)
            .unwrap_or(self.phases.len() - 1)
    }

    /// Touch-down time of footstep `i` (end of its single support).
    pub fn touchdown(&self, i: usize) -> Option<f64> {
        self.phases.iter().find_map(|p| match p.kind {
            PhaseKind::Single { step, .. } if step == i => Some(p.end),
            _ => None,
        })
    }

    /// Placements `[left, right]` on the ground at time `t`: the last landed footstep of each
    /// foot (the swing foot's previous one while it swings).
    pub fn placements(&self, t: f64) -> [Pose2; 2] {
        let mut feet = self.plan.start;
        for (i, s) in self.plan.steps.iter().enumerate() {
            match self.touchdown(i) {
                Some(td) if td <= t => feet[s.side.index()] = s.pose,
                _ => break,
            }
        }
        feet
    }

    /// The pattern at time `t` (held at its end values outside `[0, duration]`).
    pub fn sample(&self, t: f64) -> WalkSample {
        let dt = self.preview.dt;
        let tc = t.clamp(0.0, self.duration());
        let k = ((tc / dt).floor() as usize).min(self.traj.len() - 1);
        let tau = (tc - k as f64 * dt).max(0.0);
        let (states, jerk) = self.traj[k];
        let mut com = [0.0, 0.0, self.ground + self.com_height];
        let mut com_vel = [0.0; 3];
        let mut com_acc = [0.0; 3];
        let mut zmp = [0.0; 2];
        let h = self.com_height / self.params.gravity;
        for a in 0..2 {
            let [p, v, acc] = states[a];
            let u = jerk[a];
            com[a] = p + v * tau + acc * tau * tau / 2.0 + u * tau.powi(3) / 6.0;
            com_vel[a] = v + acc * tau + u * tau * tau / 2.0;
            com_acc[a] = acc + u * tau;
            zmp[a] = com[a] - h * com_acc[a];
        }
        let phase = self.phase_at(tc);
        let placed = self.placements(tc);
        let still = |p: &Pose2| FootRef {
            motion: FootMotion {
                pos: [p.x, p.y, self.ground],
                yaw: p.yaw,
                ..FootMotion::default()
            },
            support: true,
            swing: None,
        };
        let mut feet = [still(&placed[0]), still(&placed[1])];
        let ph = &self.phases[phase];
        if let PhaseKind::Single {
            stance,
            step,
            from,
            to,
            ..
        } = ph.kind
        {
            let d = ph.end - ph.start;
            let e = tc - ph.start;
            let s = stance.other();
            feet[s.index()] = FootRef {
                motion: swing(&from, &to, self.params.swing_height, d, e),
                support: false,
                swing: Some((step, e, d)),
            };
        }
        WalkSample {
            com,
            com_vel,
            com_acc,
            zmp_ref: zmp::reference(&self.phases, tc),
            zmp,
            feet,
            phase,
        }
    }

    /// Corners of the planned support polygon at time `t` (convex hull of the supporting
    /// soles), for a sole rectangle `±half` centred at `center` in the sole frame.
    pub fn support_polygon(&self, t: f64, center: [f64; 2], half: [f64; 2]) -> Vec<[f64; 2]> {
        let s = self.sample(t);
        let placed = self.placements(t.clamp(0.0, self.duration()));
        let mut pts = Vec::with_capacity(8);
        for side in [Side::Left, Side::Right] {
            if s.feet[side.index()].support {
                pts.extend(crate::polygon::sole_corners(
                    &placed[side.index()],
                    center,
                    half,
                ));
            }
        }
        crate::polygon::convex_hull(&pts)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::footsteps::StepParams;
    use crate::polygon::margin;

    fn talos_walk(params: StepParams) -> WalkPattern {
        let start = [Pose2::new(0.0, 0.085, 0.0), Pose2::new(0.0, -0.085, 0.0)];
        let plan = FootstepPlan::regular(start, &params).unwrap();
        let p = PatternParams {
            timing: Timing {
                initial: 1.0,
                single: 0.6,
                double: 0.2,
                last: 1.5,
            },
            ..Default::default()
        };
        WalkPattern::new(plan, p, [0.0, 0.0, 0.87], 0.0).unwrap()
    }

    fn forward() -> WalkPattern {
        talos_walk(StepParams {
            steps: 10,
            length: 0.15,
            ..Default::default()
        })
    }

    #[test]
    fn zmp_of_the_com_tracks_the_reference() {
        let w = forward();
        let n = (w.duration() / 0.001) as usize;
        let (mut sum, mut max, mut max_walking) = (0.0f64, 0.0f64, 0.0f64);
        for k in 0..=n {
            let t = k as f64 * 0.001;
            let s = w.sample(t);
            let e = ((s.zmp[0] - s.zmp_ref[0]).powi(2) + (s.zmp[1] - s.zmp_ref[1]).powi(2)).sqrt();
            sum += e * e;
            max = max.max(e);
            if t > w.params.timing.initial {
                max_walking = max_walking.max(e);
            }
        }
        let rms = (sum / (n + 1) as f64).sqrt();
        assert!(rms < 0.003, "ZMP tracking RMS {rms}");
        // The largest error is the start from rest (the preview would have moved earlier).
        assert!(max < 0.02, "ZMP tracking max {max}");
        assert!(
            max_walking < 0.01,
            "ZMP tracking max while stepping {max_walking}"
        );
        // The walk ends at rest between the final feet.
        let end = w.sample(w.duration());
        let feet = w.plan.end();
        assert!(
            (end.com[0] - 0.5 * (feet[0].x + feet[1].x)).abs() < 2e-3,
            "{end:?}"
        );
        assert!(
            end.com_vel[0].abs() < 5e-3 && end.com_vel[1].abs() < 5e-3,
            "{end:?}"
        );
        assert!((end.com[0] - 1.5).abs() < 2e-3);
    }

    #[test]
    fn zmp_stays_inside_the_support_polygon() {
        for w in [
            forward(),
            talos_walk(StepParams {
                steps: 4,
                length: 0.0,
                yaw: 30f64.to_radians(),
                ..Default::default()
            }),
        ] {
            let n = (w.duration() / 0.002) as usize;
            let mut worst_ref = f64::INFINITY;
            let mut worst = f64::INFINITY;
            for k in 0..=n {
                let t = k as f64 * 0.002;
                let s = w.sample(t);
                let poly = w.support_polygon(t, [0.0, 0.0], [0.1, 0.065]);
                worst_ref = worst_ref.min(margin(&poly, s.zmp_ref));
                worst = worst.min(margin(&poly, s.zmp));
            }
            // The reference keeps ≥ 5 cm from the edges (it sits on the sole centres); the
            // cart-table ZMP of the planned CoM stays inside with ≥ 3 cm to spare.
            assert!(worst_ref > 0.05 - 1e-9, "reference margin {worst_ref}");
            assert!(worst > 0.03, "cart-table ZMP margin {worst}");
        }
    }

    #[test]
    fn com_is_smooth_and_consistent() {
        let w = forward();
        let e = 1e-5;
        for k in 1..200 {
            let t = w.duration() * k as f64 / 200.0;
            let (a, b, c) = (w.sample(t - e), w.sample(t), w.sample(t + e));
            for i in 0..2 {
                assert!(((c.com[i] - a.com[i]) / (2.0 * e) - b.com_vel[i]).abs() < 1e-6);
                assert!(((c.com_vel[i] - a.com_vel[i]) / (2.0 * e) - b.com_acc[i]).abs() < 1e-3);
            }
        }
    }

    #[test]
    fn swing_feet_leave_and_land_where_planned() {
        let w = forward();
        for (i, s) in w.plan.steps.iter().enumerate() {
            let td = w.touchdown(i).unwrap();
            let lo = td - w.params.timing.single;
            let f = |t: f64| w.sample(t).feet[s.side.index()];
            let before = f(lo - 1e-9);
            let mid = f(lo + 0.5 * w.params.timing.single);
            let after = f(td + 1e-9);
            assert!(before.support && !mid.support && after.support);
            assert!((mid.motion.pos[2] - w.params.swing_height).abs() < 1e-9);
            assert!((after.motion.pos[0] - s.pose.x).abs() < 1e-12);
            assert!((after.motion.pos[1] - s.pose.y).abs() < 1e-12);
            // Lift-off and touch-down at rest.
            let end = f(td - 1e-9).motion;
            let start = f(lo + 1e-9).motion;
            for m in [end, start] {
                assert!(m.vel.iter().all(|v| v.abs() < 1e-6), "{m:?}");
                assert!(m.acc.iter().all(|a| a.abs() < 1e-3), "{m:?}");
            }
            // The stance foot does not move.
            let other = w.sample(lo + 0.3).feet[s.side.other().index()];
            assert!(other.support && other.motion.vel == [0.0; 3]);
        }
    }

    #[test]
    fn bad_timing_names_the_key() {
        let start = [Pose2::new(0.0, 0.085, 0.0), Pose2::new(0.0, -0.085, 0.0)];
        let plan = FootstepPlan::regular(start, &StepParams::default()).unwrap();
        let mut p = PatternParams::default();
        p.timing.single = 0.0;
        let e = WalkPattern::new(plan.clone(), p, [0.0, 0.0, 0.87], 0.0).unwrap_err();
        assert!(e.to_string().contains("single_support"), "{e}");
        let p = PatternParams {
            swing_height: -0.1,
            ..Default::default()
        };
        let e = WalkPattern::new(plan, p, [0.0, 0.0, 0.87], 0.0).unwrap_err();
        assert!(e.to_string().contains("swing_height"), "{e}");
    }
}
