//! `[plant.actuator]`: what stands between the controller's command and the joint torque MuJoCo
//! applies, evaluated by the plant every MuJoCo substep.
//!
//! ```toml
//! [plant.actuator]
//! kind = "pd_servo"        # "torque" (ideal, the default), "lag", "pd_servo", "position_servo"
//! kp = 300.0               # N m/rad, every joint …
//! kd = 3.0                 # N m s/rad
//! saturation = true        # clamp at the URDF effort ∩ the MJCF actuator's range
//! joint.leg_left_4_joint = { kp = 800.0, kd = 8.0 }   # … but these (by joint name)
//! ```
//!
//! * `torque`: `τ = τ_cmd`, held over the controller period (today's ideal motor).
//! * `lag`: first-order lag `T τ̇ = τ_cmd − τ`, discretised exactly per substep `h`:
//!   `τ ← τ + (1 − e^(−h/T)) (τ_cmd − τ)`, starting at 0.
//! * `pd_servo`: `τ = kp (q_d − q) + kd (q̇_d − q̇) + τ_ff` with the substep's measured `q, q̇`;
//!   `q_d, q̇_d` come from `Controller::servo_targets`, `τ_ff` is the tick's `τ`; the targets
//!   are held over the period (a zero-order hold, as a robot's bus delivers them).
//! * `position_servo`: `τ = kp (q_d − q) + kd (q̇_d − q̇)`, the same targets without the
//!   feed-forward: a servo that takes joint angles only (the position formulation's robots).
//!
//! A `position_servo`'s damping `kd` is MuJoCo's joint damping (added to the model's by
//! `run::prepare_plant`), which MuJoCo integrates implicitly: the explicit law above, evaluated
//! once per substep, diverges on light links once `kd h / I > 2` (a TALOS wrist or gripper at
//! the stiff gains of position-controlled robots, `kd = 30`, `h = 0.5 ms`), while a real
//! servo's inner loop runs far faster than our substep. The plant sends `τ + kd q̇` as `ctrl` so
//! that MuJoCo applies `τ − kd (q̇⁺ − q̇)`: the law above to first order, stable at any gain.
//! `pd_servo` keeps the explicit law: its scenarios run soft gains (`kd` 2–3) and were
//! validated with it (made implicit, the G1 non-twin walk's slip went from 3.3 to 6.9 mm).
//!
//! With `saturation`, the torque (after the lag or the PD law) is clamped to the joint's
//! effort from the URDF intersected with the range of its MuJoCo actuator (`ctrlrange` times
//! gear and gain, `forcerange`, the joint's `actuatorfrcrange`, each where limited). Without it,
//! the plant clamps nothing and lifts those MuJoCo limits of the driven actuators too.

use std::collections::BTreeMap;

use serde::Deserialize;

use crate::scenario::ScenarioError;

/// The actuator model of the plant.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ActuatorKind {
    /// Ideal torque source.
    #[default]
    Torque,
    /// First-order torque lag (`time_constant`).
    Lag,
    /// Joint PD servo around the controller's targets, plus its torque as feed-forward.
    PdServo,
    /// Joint position servo: PD around the controller's targets, no feed-forward (a servo
    /// that takes only angles, as HRP-2's; stiff or soft by its gains).
    PositionServo,
}

impl ActuatorKind {
    /// The joints track targets from `Controller::servo_targets`.
    pub fn is_servo(self) -> bool {
        matches!(self, ActuatorKind::PdServo | ActuatorKind::PositionServo)
    }
}

/// Per-joint gain overrides of `[plant.actuator.joint.<name>]`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointGains {
    /// Position gain (N m/rad, or N/m for a prismatic joint); default the scalar `kp`.
    pub kp: Option<f64>,
    /// Velocity gain (N m s/rad); default the scalar `kd`.
    pub kd: Option<f64>,
}

/// `[plant.actuator]`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ActuatorSpec {
    /// `"torque"` (default), `"lag"`, `"pd_servo"` or `"position_servo"`.
    pub kind: ActuatorKind,
    /// `lag`: time constant `T` (s, > 0); default 0.005.
    pub time_constant: f64,
    /// `pd_servo`: position gain of every joint (N m/rad); default 300.
    pub kp: f64,
    /// `pd_servo`: velocity gain of every joint (N m s/rad); default 3.
    pub kd: f64,
    /// `pd_servo`: gains of single joints, by joint name (`joint.<name> = { kp, kd }`).
    pub joint: BTreeMap<String, JointGains>,
    /// Clamp the torque to the URDF effort ∩ the MuJoCo actuator's range; default true.
    pub saturation: bool,
}

impl Default for ActuatorSpec {
    fn default() -> Self {
        Self {
            kind: ActuatorKind::Torque,
            time_constant: 0.005,
            kp: 300.0,
            kd: 3.0,
            joint: BTreeMap::new(),
            saturation: true,
        }
    }
}

impl ActuatorSpec {
    /// The gains `(kp, kd)` of joint `name`: its override, else the scalars.
    pub fn gains_of(&self, name: &str) -> (f64, f64) {
        let g = self.joint.get(name).copied().unwrap_or_default();
        (g.kp.unwrap_or(self.kp), g.kd.unwrap_or(self.kd))
    }

    /// The joint damping the plant moves into MuJoCo's implicit integration for joint `name`:
    /// its servo `kd` for `position_servo`, 0 otherwise.
    pub fn implicit_damping(&self, name: &str) -> f64 {
        if self.kind != ActuatorKind::PositionServo {
            return 0.0;
        }
        self.gains_of(name).1
    }

    /// The values alone: finite, non-negative gains, a positive time constant.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        let bad = |k: &str, v: f64| {
            ScenarioError::Invalid(format!(
                "[plant.actuator] `{k}` = {v}: must be finite and ≥ 0"
            ))
        };
        if !(self.time_constant.is_finite() && self.time_constant > 0.0) {
            return Err(ScenarioError::Invalid(format!(
                "[plant.actuator] `time_constant` = {}: must be finite and > 0",
                self.time_constant
            )));
        }
        for (k, v) in [("kp", self.kp), ("kd", self.kd)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(bad(k, v));
            }
        }
        for (name, g) in &self.joint {
            for (k, v) in [("kp", g.kp), ("kd", g.kd)] {
                if let Some(v) = v.filter(|v| !(v.is_finite() && *v >= 0.0)) {
                    return Err(bad(&format!("joint.{name}.{k}"), v));
                }
            }
        }
        Ok(())
    }
}

/// The actuators of a run, per joint of the program (our joint order).
#[derive(Clone, Debug)]
pub struct Actuators {
    kind: ActuatorKind,
    /// `lag`: `1 − e^(−h/T)` for the substep `h`.
    alpha: f64,
    kp: Vec<f64>,
    kd: Vec<f64>,
    /// Saturation bounds (−∞, ∞ without saturation).
    lower: Vec<f64>,
    upper: Vec<f64>,
    /// `lag`: the torque state.
    lagged: Vec<f64>,
    /// Servos: the scale of each joint's `kp` the command asks for (`Command::gains`).
    scale: Vec<f64>,
}

impl Actuators {
    /// The actuators of `spec` for the joints `names` (our order) at substep `h` (s), with the
    /// saturation bounds `[lower, upper]` per joint (used only with `saturation`). A gain
    /// override naming no joint is an error.
    pub fn new(
        spec: &ActuatorSpec,
        names: &[String],
        h: f64,
        lower: &[f64],
        upper: &[f64],
    ) -> Result<Self, ScenarioError> {
        spec.validate()?;
        for name in spec.joint.keys() {
            if !names.contains(name) {
                return Err(ScenarioError::Invalid(format!(
                    "[plant.actuator] `joint.{name}`: the program has no joint of that name{}",
                    crate::mjcf::did_you_mean(name, names.iter().map(String::as_str))
                )));
            }
        }
        let n = names.len();
        let (lower, upper) = if spec.saturation {
            (lower.to_vec(), upper.to_vec())
        } else {
            (vec![f64::NEG_INFINITY; n], vec![f64::INFINITY; n])
        };
        Ok(Self {
            kind: spec.kind,
            alpha: 1.0 - (-h / spec.time_constant).exp(),
            kp: names.iter().map(|j| spec.gains_of(j).0).collect(),
            kd: names.iter().map(|j| spec.gains_of(j).1).collect(),
            lower,
            upper,
            lagged: vec![0.0; n],
            scale: vec![1.0; n],
        })
    }

    /// The actuator model.
    pub fn kind(&self) -> ActuatorKind {
        self.kind
    }

    /// Position and velocity gains of joint `k`.
    pub fn gains(&self, k: usize) -> (f64, f64) {
        (self.kp[k], self.kd[k])
    }

    /// Scales the servos' position gains per joint (`Command::gains`: the position
    /// formulation lowers the joints a `[contact.relieve]` self-contact unloads, as Hiraoka et
    /// al. do); `kd` is kept (for `position_servo` it is MuJoCo's joint damping). A slice of
    /// another length than the joints' is ignored (a torque command without gains).
    pub fn set_gain_scales(&mut self, gains: &[f64]) {
        if gains.len() == self.scale.len() {
            self.scale.copy_from_slice(gains);
        }
    }

    /// Saturation bounds of joint `k` (infinite without saturation).
    pub fn bounds(&self, k: usize) -> (f64, f64) {
        (self.lower[k], self.upper[k])
    }

    /// The actuator value of joint `k` for one substep (its `ctrl` times the actuator's scale):
    /// command `tau` (the tick's), servo targets `(q_d, v_d)` and the measured `(q, qd)` of the
    /// joint. That is the torque the joint applies, saturated, plus for a `position_servo`
    /// `kd qd`, which MuJoCo's implicit joint damping takes back ([`Self::implicit_damping`]).
    pub fn torque(&mut self, k: usize, tau: f64, q_d: f64, v_d: f64, q: f64, qd: f64) -> f64 {
        let t = match self.kind {
            ActuatorKind::Torque => tau,
            ActuatorKind::Lag => {
                self.lagged[k] += self.alpha * (tau - self.lagged[k]);
                self.lagged[k]
            }
            ActuatorKind::PdServo => {
                self.scale[k] * self.kp[k] * (q_d - q) + self.kd[k] * (v_d - qd) + tau
            }
            ActuatorKind::PositionServo => {
                self.scale[k] * self.kp[k] * (q_d - q) + self.kd[k] * (v_d - qd)
            }
        };
        t.clamp(self.lower[k], self.upper[k]) + self.implicit_damping(k) * qd
    }

    /// The joint damping of joint `k` that MuJoCo integrates implicitly in place of the servo's
    /// `kd` term (`kd` for `position_servo`, 0 otherwise): [`Actuators::torque`] adds
    /// `kd q̇` to its `ctrl` for it, and the applied torque is `actuator force − kd q̇`.
    pub fn implicit_damping(&self, k: usize) -> f64 {
        if self.kind == ActuatorKind::PositionServo {
            self.kd[k]
        } else {
            0.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(kind: ActuatorKind) -> ActuatorSpec {
        ActuatorSpec {
            kind,
            ..ActuatorSpec::default()
        }
    }

    #[test]
    fn lag_approaches_the_command_with_its_time_constant() {
        let names = vec!["j".to_string()];
        let mut a =
            Actuators::new(&spec(ActuatorKind::Lag), &names, 1e-4, &[-1e3], &[1e3]).unwrap();
        // 50 steps of 0.1 ms = one time constant (5 ms): 1 − 1/e of the step.
        let mut t = 0.0;
        for _ in 0..50 {
            t = a.torque(0, 10.0, 0.0, 0.0, 0.0, 0.0);
        }
        assert!((t - 10.0 * (1.0 - (-1.0f64).exp())).abs() < 1e-9, "{t}");
    }

    #[test]
    fn servo_law_overrides_and_saturation() {
        let names = vec!["a".to_string(), "b".to_string()];
        let mut s = spec(ActuatorKind::PdServo);
        s.joint.insert(
            "b".into(),
            JointGains {
                kp: Some(1000.0),
                kd: None,
            },
        );
        let mut a = Actuators::new(&s, &names, 5e-4, &[-50.0, -50.0], &[50.0, 50.0]).unwrap();
        let t = a.torque(0, 1.0, 0.01, 0.0, 0.0, 1.0);
        assert!((t - (300.0 * 0.01 - 3.0 + 1.0)).abs() < 1e-12);
        assert_eq!(a.gains(1), (1000.0, 3.0));
        assert_eq!(a.torque(1, 0.0, 1.0, 0.0, 0.0, 0.0), 50.0);
        s.joint.insert("c".into(), JointGains::default());
        let e = Actuators::new(&s, &names, 5e-4, &[0.0; 2], &[0.0; 2]).unwrap_err();
        assert!(e.to_string().contains("joint.c"), "{e}");
    }

    #[test]
    fn position_servo_has_no_feed_forward() {
        let names = vec!["j".to_string()];
        let s = spec(ActuatorKind::PositionServo);
        let mut a = Actuators::new(&s, &names, 5e-4, &[-50.0], &[50.0]).unwrap();
        // The command's torque (7 N m) does not reach the joint: only the PD law does, sent
        // with `+ kd q̇` for MuJoCo's implicit joint damping to take back.
        let t = a.torque(0, 7.0, 0.01, 0.5, 0.0, 1.0);
        assert_eq!(a.implicit_damping(0), 3.0);
        assert!(
            (t - 3.0 * 1.0 - (300.0 * 0.01 + 3.0 * (0.5 - 1.0))).abs() < 1e-12,
            "{t}"
        );
        // A PD + feed-forward servo keeps the explicit law.
        let mut pd = Actuators::new(
            &spec(ActuatorKind::PdServo),
            &names,
            5e-4,
            &[-50.0],
            &[50.0],
        )
        .unwrap();
        assert_eq!(pd.implicit_damping(0), 0.0);
        let t = pd.torque(0, 7.0, 0.01, 0.5, 0.0, 1.0);
        assert!(
            (t - (7.0 + 300.0 * 0.01 + 3.0 * (0.5 - 1.0))).abs() < 1e-12,
            "{t}"
        );
        assert!(ActuatorKind::PositionServo.is_servo() && !ActuatorKind::Lag.is_servo());
        // A relieved joint (gain scale 0.1): a tenth of the position term, the damping kept.
        a.set_gain_scales(&[0.1]);
        let t = a.torque(0, 7.0, 0.01, 0.5, 0.0, 1.0);
        assert!(
            (t - 3.0 - (30.0 * 0.01 + 3.0 * (0.5 - 1.0))).abs() < 1e-12,
            "{t}"
        );
    }
}
