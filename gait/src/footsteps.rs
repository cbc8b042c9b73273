//! Footstep plans: where each foot lands, in order, on the ground plane.

use crate::{invalid, wrap_angle, GaitError};

/// A placement on the ground plane: position (m) and yaw (rad) of a sole frame.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Pose2 {
    /// x (m).
    pub x: f64,
    /// y (m).
    pub y: f64,
    /// Yaw about the vertical (rad).
    pub yaw: f64,
}

impl Pose2 {
    /// A placement from its coordinates.
    pub fn new(x: f64, y: f64, yaw: f64) -> Pose2 {
        Pose2 { x, y, yaw }
    }

    /// `self ∘ (dx, dy, dyaw)`: a displacement expressed in this placement's frame.
    pub fn then(&self, dx: f64, dy: f64, dyaw: f64) -> Pose2 {
        let (s, c) = self.yaw.sin_cos();
        Pose2::new(
            self.x + c * dx - s * dy,
            self.y + s * dx + c * dy,
            wrap_angle(self.yaw + dyaw),
        )
    }
}

/// A foot.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Side {
    /// Left foot.
    Left,
    /// Right foot.
    Right,
}

impl Side {
    /// The other foot.
    pub fn other(self) -> Side {
        match self {
            Side::Left => Side::Right,
            Side::Right => Side::Left,
        }
    }

    /// 0 for the left foot, 1 for the right (index into `[left, right]` arrays).
    pub fn index(self) -> usize {
        match self {
            Side::Left => 0,
            Side::Right => 1,
        }
    }

    /// +1 for the left foot, −1 for the right (lateral sign).
    pub fn sign(self) -> f64 {
        match self {
            Side::Left => 1.0,
            Side::Right => -1.0,
        }
    }

    /// `left` or `right`.
    pub fn name(self) -> &'static str {
        match self {
            Side::Left => "left",
            Side::Right => "right",
        }
    }
}

/// One footstep: which foot moves and where it lands.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Footstep {
    /// The foot that swings.
    pub side: Side,
    /// Its landing placement.
    pub pose: Pose2,
}

/// A regular walk: `steps` footsteps, each landing `length` ahead of the previous one along the
/// walking direction, the heading turning by `yaw / steps` per step, then (with `close`) one
/// closing step that puts the trailing foot beside the leading one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepParams {
    /// Number of footsteps (the closing step not included).
    pub steps: usize,
    /// Advance of each footstep over the previous one, along the heading (m); 0 walks in place.
    pub length: f64,
    /// Lateral distance between the feet (m); `None` keeps the initial one.
    pub width: Option<f64>,
    /// Total heading change over the footsteps (rad, positive turns left).
    pub yaw: f64,
    /// The first foot to swing; `None`: the left foot when turning left, else the right.
    pub first: Option<Side>,
    /// Add the closing step.
    pub close: bool,
}

impl Default for StepParams {
    fn default() -> Self {
        StepParams {
            steps: 4,
            length: 0.1,
            width: None,
            yaw: 0.0,
            first: None,
            close: true,
        }
    }
}

/// Initial feet and the ordered footsteps.
#[derive(Clone, Debug, PartialEq)]
pub struct FootstepPlan {
    /// Initial placements `[left, right]`.
    pub start: [Pose2; 2],
    /// Footsteps in order; consecutive steps alternate feet.
    pub steps: Vec<Footstep>,
}

impl FootstepPlan {
    /// A regular plan from the initial feet (see [`StepParams`]).
    pub fn regular(start: [Pose2; 2], p: &StepParams) -> Result<FootstepPlan, GaitError> {
        if p.steps == 0 {
            return Err(invalid("steps", "at least one step"));
        }
        if p.steps > 1000 {
            return Err(invalid("steps", format!("{} steps is not a walk", p.steps)));
        }
        if !p.length.is_finite() || p.length.abs() > 1.0 {
            return Err(invalid(
                "length",
                format!(
                    "{} m: a step advance must be finite and within ±1 m",
                    p.length
                ),
            ));
        }
        if !p.yaw.is_finite() || p.yaw.abs() > 2.0 * std::f64::consts::PI {
            return Err(invalid(
                "yaw",
                format!("{} rad must be finite and within ±2π", p.yaw),
            ));
        }
        let [l, r] = start;
        let initial_width = ((l.x - r.x).powi(2) + (l.y - r.y).powi(2)).sqrt();
        let width = p.width.unwrap_or(initial_width);
        if !width.is_finite() || width <= 0.0 || width > 1.0 {
            return Err(invalid(
                "width",
                format!("{width} m: the lateral foot distance must be in (0, 1] m"),
            ));
        }
        // The walking frame: between the feet, heading the mean yaw of the feet.
        let heading = l.yaw + 0.5 * wrap_angle(r.yaw - l.yaw);
        let mut center = Pose2::new(0.5 * (l.x + r.x), 0.5 * (l.y + r.y), heading);
        let first = p
            .first
            .unwrap_or(if p.yaw > 0.0 { Side::Left } else { Side::Right });
        let dyaw = p.yaw / p.steps as f64;
        let mut steps = Vec::with_capacity(p.steps + 1);
        let mut side = first;
        for _ in 0..p.steps {
            center = center.then(0.0, 0.0, dyaw);
            center = center.then(p.length, 0.0, 0.0);
            steps.push(Footstep {
                side,
                pose: center.then(0.0, side.sign() * 0.5 * width, 0.0),
            });
            side = side.other();
        }
        if p.close {
            steps.push(Footstep {
                side,
                pose: center.then(0.0, side.sign() * 0.5 * width, 0.0),
            });
        }
        let plan = FootstepPlan { start, steps };
        plan.check()?;
        Ok(plan)
    }

    /// Checks that footsteps alternate feet, are finite, and that no step is longer than 1 m or
    /// turns the foot by more than 90°.
    pub fn check(&self) -> Result<(), GaitError> {
        if self.steps.is_empty() {
            return Err(invalid("footstep", "the plan has no footstep"));
        }
        let mut feet = self.start;
        for (i, s) in self.steps.iter().enumerate() {
            let key = format!("footstep[{i}]");
            if !(s.pose.x.is_finite() && s.pose.y.is_finite() && s.pose.yaw.is_finite()) {
                return Err(invalid(&key, "non-finite placement"));
            }
            if i > 0 && self.steps[i - 1].side == s.side {
                return Err(invalid(
                    &key,
                    format!(
                        "the {} foot steps twice in a row (footsteps must alternate feet)",
                        s.side.name()
                    ),
                ));
            }
            let from = feet[s.side.index()];
            let d = ((s.pose.x - from.x).powi(2) + (s.pose.y - from.y).powi(2)).sqrt();
            if d > 1.0 {
                return Err(invalid(
                    &key,
                    format!(
                        "the {} foot moves {d:.2} m in one step (> 1 m)",
                        s.side.name()
                    ),
                ));
            }
            if wrap_angle(s.pose.yaw - from.yaw).abs() > std::f64::consts::FRAC_PI_2 {
                return Err(invalid(&key, "the foot turns by more than 90° in one step"));
            }
            let other = feet[s.side.other().index()];
            let gap = ((s.pose.x - other.x).powi(2) + (s.pose.y - other.y).powi(2)).sqrt();
            if gap < 0.05 {
                return Err(invalid(
                    &key,
                    format!(
                        "the {} foot lands {:.3} m from the other foot (feet would overlap)",
                        s.side.name(),
                        gap
                    ),
                ));
            }
            feet[s.side.index()] = s.pose;
        }
        Ok(())
    }

    /// Placements `[left, right]` after the last footstep.
    pub fn end(&self) -> [Pose2; 2] {
        let mut feet = self.start;
        for s in &self.steps {
            feet[s.side.index()] = s.pose;
        }
        feet
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn start() -> [Pose2; 2] {
        [Pose2::new(0.0, 0.1, 0.0), Pose2::new(0.0, -0.1, 0.0)]
    }

    #[test]
    fn forward_plan_alternates_and_closes() {
        let p = FootstepPlan::regular(
            start(),
            &StepParams {
                steps: 10,
                length: 0.15,
                ..Default::default()
            },
        )
        .unwrap();
        assert_eq!(p.steps.len(), 11);
        assert_eq!(p.steps[0].side, Side::Right);
        for (k, s) in p.steps.iter().enumerate().take(10) {
            assert!((s.pose.x - 0.15 * (k + 1) as f64).abs() < 1e-12);
            assert!((s.pose.y - s.side.sign() * 0.1).abs() < 1e-12);
        }
        let end = p.end();
        assert!((end[0].x - 1.5).abs() < 1e-12 && (end[1].x - 1.5).abs() < 1e-12);
    }

    #[test]
    fn turn_plan_reaches_the_yaw() {
        let yaw = 30f64.to_radians();
        let p = FootstepPlan::regular(
            start(),
            &StepParams {
                steps: 4,
                length: 0.0,
                yaw,
                ..Default::default()
            },
        )
        .unwrap();
        assert_eq!(
            p.steps[0].side,
            Side::Left,
            "turning left opens with the left foot"
        );
        for (k, s) in p.steps.iter().enumerate().take(4) {
            assert!((s.pose.yaw - yaw * (k + 1) as f64 / 4.0).abs() < 1e-12);
        }
        let end = p.end();
        assert!((end[0].yaw - yaw).abs() < 1e-12 && (end[1].yaw - yaw).abs() < 1e-12);
        // In place: the feet turn about the initial midpoint, 0.2 m apart.
        let d = ((end[0].x - end[1].x).powi(2) + (end[0].y - end[1].y).powi(2)).sqrt();
        assert!((d - 0.2).abs() < 1e-12);
        assert!((0.5 * (end[0].x + end[1].x)).abs() < 1e-12);
        // The left foot is to the left of the heading.
        let lateral = -(end[0].x - end[1].x) * yaw.sin() + (end[0].y - end[1].y) * yaw.cos();
        assert!((lateral - 0.2).abs() < 1e-12);
    }

    #[test]
    fn bad_plans_are_rejected_with_the_key() {
        let e = FootstepPlan::regular(
            start(),
            &StepParams {
                steps: 0,
                ..Default::default()
            },
        )
        .unwrap_err();
        assert!(e.to_string().contains("`steps`"), "{e}");
        let e = FootstepPlan::regular(
            start(),
            &StepParams {
                width: Some(-0.1),
                ..Default::default()
            },
        )
        .unwrap_err();
        assert!(e.to_string().contains("`width`"), "{e}");
        let twice = FootstepPlan {
            start: start(),
            steps: vec![
                Footstep {
                    side: Side::Left,
                    pose: Pose2::new(0.1, 0.1, 0.0),
                },
                Footstep {
                    side: Side::Left,
                    pose: Pose2::new(0.2, 0.1, 0.0),
                },
            ],
        };
        let e = twice.check().unwrap_err();
        assert!(e.to_string().contains("footstep[1]"), "{e}");
    }
}
