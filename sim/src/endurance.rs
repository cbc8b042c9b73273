//! How long a posture can be held before a motor overheats (docs/method.md §6, the paper's second
//! experiment): from the simulator's own thermal copy ([`crate::run::ThermalRecord`], integrated
//! every MuJoCo step from the applied actuator forces), the first time a motor core reaches its
//! `t_max`; if none does within the run, the closed-form prediction
//! [`MotorThermal::time_to_t_max`] from the final `[T1, T2]` with the RMS torque of the run's
//! last [`HOLD_WINDOW`] seconds held.
//!
//! [`MotorThermal::time_to_t_max`]: wbc_runtime::thermal::MotorThermal::time_to_t_max

use crate::run::Recording;

/// The window (s) over which the held torque of the prediction is the RMS of the commanded
/// torques (clamped to the effort limit, as MuJoCo does); at most half the run.
pub const HOLD_WINDOW: f64 = 10.0;

/// One motor's temperatures over a run.
#[derive(Clone, Debug)]
pub struct JointHeat {
    /// Joint name.
    pub joint: String,
    /// Core temperature at the end (°C).
    pub t1: f64,
    /// Housing temperature at the end (°C).
    pub t2: f64,
    /// Highest core temperature (°C).
    pub t1_max: f64,
    /// The motor's maximum core temperature (°C).
    pub t_max: f64,
    /// Maximum continuous torque (N m).
    pub tau_mct: f64,
    /// RMS torque over the hold window (N m).
    pub tau_rms: f64,
    /// Time (s, from the end of the run) until `t_max` with `tau_rms` held, closed form; `+∞`
    /// if it never gets there, 0 if already there.
    pub remaining: f64,
}

/// The thermal summary of a run.
#[derive(Clone, Debug)]
pub struct ThermalSummary {
    /// First recorded time a core reached its `t_max` (s) and the joint.
    pub reached: Option<(f64, String)>,
    /// Without `reached`: the earliest predicted time (s, scenario time = run end + remaining)
    /// and the joint; `+∞` if no motor ever gets there.
    pub predicted: Option<(f64, String)>,
    /// Per motor, hottest first (smallest margin `t_max − T1` at the end).
    pub joints: Vec<JointHeat>,
    /// End of the run (s).
    pub end: f64,
    /// Window of the held torque (s).
    pub window: f64,
}

impl ThermalSummary {
    /// The time to `t_max`: reached, else predicted (s; `+∞` if never).
    pub fn time_to_t_max(&self) -> f64 {
        self.reached
            .as_ref()
            .or(self.predicted.as_ref())
            .map_or(f64::INFINITY, |x| x.0)
    }

    /// The motor that gets there first.
    pub fn joint(&self) -> &str {
        self.reached
            .as_ref()
            .or(self.predicted.as_ref())
            .map_or("-", |x| x.1.as_str())
    }

    /// `"reached at 42.1 s (leg_left_4_joint)"` or `"predicted 512 s (…)"`.
    pub fn describe(&self) -> String {
        match (&self.reached, &self.predicted) {
            (Some((t, j)), _) => format!("reached at {t:.1} s ({j})"),
            (None, Some((t, j))) if t.is_finite() => {
                format!("not reached in {:.1} s; predicted {t:.1} s ({j})", self.end)
            }
            _ => format!(
                "not reached in {:.1} s; never (every motor below τmct)",
                self.end
            ),
        }
    }

    /// Final core temperatures of the joints whose name contains `pattern`, in joint order of
    /// the summary (hottest first).
    pub fn finals(&self, pattern: &str) -> Vec<(&str, f64)> {
        self.joints
            .iter()
            .filter(|j| j.joint.contains(pattern))
            .map(|j| (j.joint.as_str(), j.t1))
            .collect()
    }
}

/// The thermal summary of a recording (`None` without thermal data or samples).
pub fn summary(rec: &Recording) -> Option<ThermalSummary> {
    let th = rec.thermal.as_ref()?;
    let last = rec.samples.last()?;
    let end = last.t + rec.dt;
    let mut reached = None;
    'ticks: for s in &rec.samples {
        for (i, &t1) in s.core_temp.iter().enumerate() {
            if t1 >= th.t_max[i] {
                reached = Some((s.t, rec.joints[th.joints[i]].clone()));
                break 'ticks;
            }
        }
    }
    let window = HOLD_WINDOW.min(0.5 * end);
    let held: Vec<_> = rec
        .samples
        .iter()
        .filter(|s| s.t >= end - window - 1e-9)
        .collect();
    let mut joints: Vec<JointHeat> = th
        .joints
        .iter()
        .enumerate()
        .map(|(i, &k)| {
            let lim = rec.torque_limit[k];
            let ms = held
                .iter()
                .map(|s| s.tau[k].clamp(-lim, lim).powi(2))
                .sum::<f64>()
                / held.len().max(1) as f64;
            let tau_rms = ms.sqrt();
            let state = th
                .final_state
                .get(i)
                .copied()
                .unwrap_or([last.core_temp[i], last.core_temp[i]]);
            let t1_max = rec
                .samples
                .iter()
                .map(|s| s.core_temp[i])
                .fold(f64::NEG_INFINITY, f64::max);
            JointHeat {
                joint: rec.joints[k].clone(),
                t1: state[0],
                t2: state[1],
                t1_max,
                t_max: th.t_max[i],
                tau_mct: th.tau_mct[i],
                tau_rms,
                remaining: th.motors[i].time_to_t_max(state, tau_rms),
            }
        })
        .collect();
    joints.sort_by(|a, b| (a.t_max - a.t1).total_cmp(&(b.t_max - b.t1)));
    let predicted = if reached.is_none() {
        joints
            .iter()
            .min_by(|a, b| a.remaining.total_cmp(&b.remaining))
            .map(|j| (end + j.remaining, j.joint.clone()))
    } else {
        None
    };
    Some(ThermalSummary {
        reached,
        predicted,
        joints,
        end,
        window,
    })
}

/// Side-by-side thermal table (markdown) of several runs: time to `t_max` (reached or
/// predicted), which motor, final knee and hip-pitch core temperatures.
pub fn comparison(runs: &[(String, &ThermalSummary)]) -> String {
    let mut s = String::from(
        "| run | time to t_max | motor | T1 knees L / R | T1 hip pitch L / R | hottest at end |\n|---|---|---|---|---|---|\n",
    );
    let temp = |t: &ThermalSummary, j: &str| {
        t.joints
            .iter()
            .find(|x| x.joint == j)
            .map_or("–".to_string(), |x| format!("{:.1}", x.t1))
    };
    for (name, t) in runs {
        let hot = t
            .joints
            .first()
            .map_or("–".to_string(), |j| format!("{} {:.1} °C", j.joint, j.t1));
        s.push_str(&format!(
            "| {name} | {} | {} | {} / {} °C | {} / {} °C | {hot} |\n",
            match (&t.reached, &t.predicted) {
                (Some((x, _)), _) => format!("{x:.1} s (reached)"),
                (None, Some((x, _))) if x.is_finite() => format!("{x:.1} s (predicted)"),
                _ => "never".into(),
            },
            t.joint(),
            temp(t, "leg_left_4_joint"),
            temp(t, "leg_right_4_joint"),
            temp(t, "leg_left_3_joint"),
            temp(t, "leg_right_3_joint"),
        ));
    }
    s
}

/// Per-motor thermal table (markdown) of one run, hottest first.
pub fn table(t: &ThermalSummary) -> String {
    let mut s = format!(
        "time to t_max: {}\n\n| joint | T1 end | T1 max | T2 end | t_max | τ RMS (last {:.0} s) | τmct | time to t_max from the end |\n|---|---|---|---|---|---|---|---|\n",
        t.describe(),
        t.window
    );
    for j in &t.joints {
        s.push_str(&format!(
            "| {} | {:.1} °C | {:.1} °C | {:.1} °C | {:.0} °C | {:.1} N m | {:.1} N m | {} |\n",
            j.joint,
            j.t1,
            j.t1_max,
            j.t2,
            j.t_max,
            j.tau_rms,
            j.tau_mct,
            if j.remaining.is_finite() {
                format!("{:.1} s", j.remaining)
            } else {
                "never".into()
            }
        ));
    }
    s
}
