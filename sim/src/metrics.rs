//! Metrics of a [`Recording`] and the pass criteria of a scenario.

use crate::endurance::{self, ThermalSummary};
use crate::run::{Recording, FORCE_FLOOR};
use crate::scenario::Criteria;
use crate::scene::polygon_margin;
use crate::table::{table_metrics, TableMetrics};

/// Summary numbers of one run.
#[derive(Clone, Debug, Default)]
pub struct Metrics {
    /// Simulated time reached (s).
    pub simulated: f64,
    /// CoM tracking error RMS (3D norm, m).
    pub com_rms: f64,
    /// CoM tracking error max (m).
    pub com_max: f64,
    /// Swing-foot position error RMS after its last waypoint (m); NaN without one.
    pub swing_rms: f64,
    /// Swing-foot position error max after its last waypoint (m); NaN without one.
    pub swing_max: f64,
    /// Relative pose task (the program's first): position error RMS and max (m), orientation
    /// error RMS and max (rad), from the settling time on; NaN without one.
    pub relative_position_rms: f64,
    /// Max position error (m).
    pub relative_position_max: f64,
    /// Orientation error RMS (rad).
    pub relative_orientation_rms: f64,
    /// Max orientation error (rad).
    pub relative_orientation_max: f64,
    /// Largest horizontal slip of an active, touching sole (m).
    pub max_slip: f64,
    /// Smallest measured normal force of an active contact (N).
    pub min_normal: f64,
    /// Smallest planned normal force of an active contact (N).
    pub min_planned_normal: f64,
    /// Smallest margin of the measured CoP to its sole edge (m).
    pub min_cop_margin: f64,
    /// Largest measured friction use `|f_t| / (μ f_n)`.
    pub max_friction_use: f64,
    /// Smallest margin of the planned CoP (controller wrench, `(−n_y, n_x)/f_z`) to the sole edge
    /// (m), over ticks whose planned normal force exceeds [`FORCE_FLOOR`].
    pub min_planned_cop_margin: f64,
    /// Largest planned friction use `‖f_t‖ / (μ f_n)` over the same ticks.
    pub max_planned_friction_use: f64,
    /// Largest `|τ| / τ_max` over joints and ticks.
    pub max_torque_use: f64,
    /// Joint of the largest torque use.
    pub max_torque_joint: String,
    /// Solve time percentiles (s).
    pub solve_p50: f64,
    /// 99th percentile (s).
    pub solve_p99: f64,
    /// Maximum (s).
    pub solve_max: f64,
    /// Thread CPU time percentiles of the tick (s): p50, p99, max.
    pub cpu_p50: f64,
    /// 99th percentile (s).
    pub cpu_p99: f64,
    /// Maximum (s).
    pub cpu_max: f64,
    /// Failed ticks.
    pub failures: usize,
    /// Fell.
    pub fell: bool,
    /// Fall time and reason.
    pub fall: Option<(f64, String)>,
    /// Smallest margin of the measured total CoP inside the support polygon (m); NaN without.
    pub min_support_margin: f64,
    /// Largest CoM sag from [`SAG_AFTER`] on: the measured CoM height below its reference (m,
    /// > 0 sagging); NaN for a shorter run.
    pub com_sag: f64,
    /// Largest tilt of a floor foot (its sole normal from the vertical, rad) over the ticks in
    /// which every floor contact is active and touching (double support), after settling; NaN
    /// without such ticks.
    pub max_foot_tilt: f64,
    /// Walks: footsteps planned and landed; 0 / 0 without a walk.
    pub steps_planned: usize,
    /// Footsteps landed.
    pub steps_landed: usize,
    /// Walks: largest landing position error (m); NaN without a walk.
    pub max_landing_error: f64,
    /// Walks: largest landing yaw error (rad); NaN without a walk.
    pub max_landing_yaw: f64,
    /// Walks: landings activated by the timeout (no measured touch).
    pub landing_timeouts: usize,
    /// Walks: distance travelled by the CoM from start to end, horizontal (m).
    pub com_travel: f64,
    /// `[sensors]` with an estimator: largest base orientation error (rad), base velocity
    /// error RMS (m/s) and base position error at the end (m); NaN without an estimator.
    pub estimate_orientation_max: f64,
    /// Base velocity error RMS (m/s).
    pub estimate_velocity_rms: f64,
    /// Base position error at the last sample (m).
    pub estimate_position_end: f64,
    /// `[table]` contacts (hands): slip, normal force, friction use, intrusions; the sole
    /// metrics above leave them out.
    pub table: Option<TableMetrics>,
    /// Thermal data: time to `t_max` and final temperatures.
    pub thermal: Option<ThermalSummary>,
}

/// Time from which the CoM sag is measured (s): the transient of a model error is over.
pub const SAG_AFTER: f64 = 2.0;

fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let i = ((sorted.len() - 1) as f64 * p).round() as usize;
    sorted[i]
}

/// [`compute`] over the ticks from `t0` on (a handover's post-switch window): the samples before
/// `t0` are dropped and the settling time becomes `t0` (force, CoP and friction metrics start
/// there too); `simulated` stays the run's end time, the fall the run's.
pub fn compute_after(rec: &Recording, t0: f64) -> Metrics {
    let mut r = rec.clone();
    r.samples.retain(|x| x.t >= t0 - 1e-9);
    r.settle = r.settle.max(t0);
    r.swing_settled = r.swing_settled.map(|t| t.max(t0));
    compute(&r)
}

/// Computes the metrics of a recording.
pub fn compute(rec: &Recording) -> Metrics {
    let s = &rec.samples;
    let mut m = Metrics {
        simulated: s.last().map_or(0.0, |x| x.t + rec.dt),
        min_normal: f64::INFINITY,
        min_planned_normal: f64::INFINITY,
        min_cop_margin: f64::INFINITY,
        estimate_orientation_max: f64::NAN,
        estimate_velocity_rms: f64::NAN,
        estimate_position_end: f64::NAN,
        min_planned_cop_margin: f64::INFINITY,
        swing_rms: f64::NAN,
        swing_max: f64::NAN,
        min_support_margin: f64::NAN,
        max_landing_error: f64::NAN,
        max_landing_yaw: f64::NAN,
        com_sag: f64::NAN,
        max_foot_tilt: f64::NAN,
        ..Metrics::default()
    };
    let mut sum = 0.0;
    let mut sw_sum = 0.0;
    let mut sw_n = 0usize;
    for x in s {
        let e = (0..3)
            .map(|k| (x.com[k] - x.com_ref[k]).powi(2))
            .sum::<f64>()
            .sqrt();
        sum += e * e;
        m.com_max = m.com_max.max(e);
        if x.t >= SAG_AFTER {
            m.com_sag = nan_max(m.com_sag, x.com_ref[2] - x.com[2]);
        }
        let floor_feet = x.feet.iter().enumerate().filter(|(k, _)| {
            rec.self_contacts.get(*k) != Some(&true)
                && !rec.table.as_ref().is_some_and(|tb| tb.contacts[*k])
        });
        let mut double = x.t >= rec.settle;
        let mut tilt = f64::NAN;
        for (_, f) in floor_feet {
            double &= f.active && f.touching;
            tilt = nan_max(tilt, f.tilt);
        }
        if double {
            m.max_foot_tilt = nan_max(m.max_foot_tilt, tilt);
        }
        if let Some(ts) = rec.swing_settled {
            if x.t >= ts && x.swing_error.is_finite() {
                sw_sum += x.swing_error * x.swing_error;
                sw_n += 1;
                m.swing_max = if m.swing_max.is_nan() {
                    x.swing_error
                } else {
                    m.swing_max.max(x.swing_error)
                };
            }
        }
        for (k, f) in x.feet.iter().enumerate() {
            let on_table = rec.table.as_ref().is_some_and(|tb| tb.contacts[k]);
            // Self-contacts are not soles: see `joint_load` for their pads.
            let self_contact = rec.self_contacts.get(k) == Some(&true);
            if !f.active || x.t < rec.settle || on_table || self_contact {
                continue;
            }
            m.min_normal = m.min_normal.min(f.normal);
            m.min_planned_normal = m.min_planned_normal.min(f.planned[2]);
            let w = &f.planned;
            if w[2] > FORCE_FLOOR {
                let cop = [-w[4] / w[2], w[3] / w[2]];
                m.min_planned_cop_margin = m
                    .min_planned_cop_margin
                    .min(polygon_margin(&rec.polygons[k], cop));
                let fu = (w[0] * w[0] + w[1] * w[1]).sqrt() / (rec.mu[k] * w[2]);
                m.max_planned_friction_use = m.max_planned_friction_use.max(fu);
            }
            if f.touching {
                m.max_slip = m.max_slip.max(f.slip);
            }
            if f.cop_margin.is_finite() {
                m.min_cop_margin = m.min_cop_margin.min(f.cop_margin);
            }
            if f.friction_use.is_finite() {
                m.max_friction_use = m.max_friction_use.max(f.friction_use);
            }
        }
        if x.t >= rec.settle && x.support_margin.is_finite() {
            m.min_support_margin = m.min_support_margin.min(x.support_margin);
            if m.min_support_margin.is_nan() {
                m.min_support_margin = x.support_margin;
            }
        }
        for (j, t) in x.tau.iter().enumerate() {
            let u = t.abs() / rec.torque_limit[j];
            if u > m.max_torque_use {
                m.max_torque_use = u;
                m.max_torque_joint = rec.joints[j].clone();
            }
        }
    }
    if !s.is_empty() {
        m.com_rms = (sum / s.len() as f64).sqrt();
    }
    if sw_n > 0 {
        m.swing_rms = (sw_sum / sw_n as f64).sqrt();
    }
    let rel: Vec<[f64; 2]> = s
        .iter()
        .filter(|x| x.t >= rec.settle && x.relative_pose_error[0].is_finite())
        .map(|x| x.relative_pose_error)
        .collect();
    let (mut rp, mut ro) = (f64::NAN, f64::NAN);
    if !rel.is_empty() {
        let ms =
            |k: usize| (rel.iter().map(|e| e[k] * e[k]).sum::<f64>() / rel.len() as f64).sqrt();
        let mx = |k: usize| rel.iter().map(|e| e[k]).fold(0.0, f64::max);
        (rp, ro) = (ms(0), ms(1));
        m.relative_position_max = mx(0);
        m.relative_orientation_max = mx(1);
    } else {
        m.relative_position_max = f64::NAN;
        m.relative_orientation_max = f64::NAN;
    }
    m.relative_position_rms = rp;
    m.relative_orientation_rms = ro;
    let mut times: Vec<f64> = s.iter().map(|x| x.solve).collect();
    times.sort_by(f64::total_cmp);
    m.solve_p50 = percentile(&times, 0.5);
    m.solve_p99 = percentile(&times, 0.99);
    m.solve_max = times.last().copied().unwrap_or(f64::NAN);
    let mut cpu: Vec<f64> = s.iter().map(|x| x.solve_cpu).collect();
    cpu.sort_by(f64::total_cmp);
    m.cpu_p50 = percentile(&cpu, 0.5);
    m.cpu_p99 = percentile(&cpu, 0.99);
    m.cpu_max = cpu.last().copied().unwrap_or(f64::NAN);
    m.failures = s.iter().filter(|x| x.failed).count();
    m.fell = rec.fall.is_some();
    let est: Vec<&[f64; 3]> = s
        .iter()
        .map(|x| &x.estimate_error)
        .filter(|e| e.iter().all(|v| v.is_finite()))
        .collect();
    if let Some(last) = est.last() {
        m.estimate_orientation_max = est.iter().map(|e| e[0]).fold(0.0, f64::max);
        m.estimate_velocity_rms =
            (est.iter().map(|e| e[1] * e[1]).sum::<f64>() / est.len() as f64).sqrt();
        m.estimate_position_end = last[2];
    }
    m.fall = rec.fall.clone();
    m.table = table_metrics(rec);
    m.thermal = endurance::summary(rec);
    if let Some(w) = &rec.walk {
        m.steps_planned = w.footsteps.len();
        m.steps_landed = w.landings.len();
        m.landing_timeouts = w.landings.iter().filter(|l| l.timeout).count();
        for l in &w.landings {
            m.max_landing_error = m.max_landing_error.max(l.position_error);
            if m.max_landing_error.is_nan() {
                m.max_landing_error = l.position_error;
            }
            m.max_landing_yaw = m.max_landing_yaw.max(l.yaw_error.abs());
            if m.max_landing_yaw.is_nan() {
                m.max_landing_yaw = l.yaw_error.abs();
            }
        }
        if let (Some(a), Some(b)) = (s.first(), s.last()) {
            m.com_travel = ((b.com[0] - a.com[0]).powi(2) + (b.com[1] - a.com[1]).powi(2)).sqrt();
        }
    }
    m
}

/// The larger of two values, NaN only when both are.
fn nan_max(a: f64, b: f64) -> f64 {
    if a.is_nan() {
        b
    } else {
        a.max(b)
    }
}

/// Per-footstep landing table (markdown): planned and measured placement, errors, timing.
pub fn landing_table(rec: &Recording) -> String {
    let Some(w) = &rec.walk else {
        return String::new();
    };
    let mut s = String::from(
        "| step | foot | planned x, y (m), yaw (°) | landed x, y (m), yaw (°) | position error | yaw error | touch-down planned / actual (s) |\n|---|---|---|---|---|---|---|\n",
    );
    for l in &w.landings {
        s.push_str(&format!(
            "| {} | {} | {:.3}, {:.3}, {:.1} | {:.3}, {:.3}, {:.1} | {:.1} mm | {:.2}° | {:.3} / {:.3}{} |\n",
            l.step + 1,
            l.side.name(),
            l.planned.x,
            l.planned.y,
            l.planned.yaw.to_degrees(),
            l.actual.x,
            l.actual.y,
            l.actual.yaw.to_degrees(),
            l.position_error * 1e3,
            l.yaw_error.to_degrees(),
            l.planned_t,
            l.t,
            if l.timeout { " (timeout)" } else { "" }
        ));
    }
    s
}

/// One criterion checked.
#[derive(Clone, Debug)]
pub struct Check {
    /// What was checked.
    pub name: String,
    /// Measured value, formatted.
    pub value: String,
    /// Bound, formatted.
    pub bound: String,
    /// Passed.
    pub pass: bool,
}

/// Checks the criteria against the metrics; a run cut short by a fall fails every criterion
/// that needs the whole run.
pub fn check(m: &Metrics, c: &Criteria) -> Vec<Check> {
    let mut out = Vec::new();
    let mm = |x: f64| format!("{:.2} mm", x * 1e3);
    let mut le = |name: &str, v: f64, b: Option<f64>, f: &dyn Fn(f64) -> String| {
        if let Some(b) = b {
            out.push(Check {
                name: name.into(),
                value: f(v),
                bound: format!("≤ {}", f(b)),
                pass: v <= b,
            });
        }
    };
    le("CoM RMS error", m.com_rms, c.com_rms, &mm);
    le("CoM max error", m.com_max, c.com_max, &mm);
    le("max slip", m.max_slip, c.slip, &mm);
    le("CoM sag after 2 s", m.com_sag, c.com_sag, &mm);
    le(
        "max foot tilt in double support",
        m.max_foot_tilt.to_degrees(),
        c.foot_tilt_deg,
        &|x| format!("{x:.3}°"),
    );
    le("swing foot RMS error", m.swing_rms, c.swing_rms, &mm);
    le(
        "relative pose max position error",
        m.relative_position_max,
        c.relative_position_max,
        &mm,
    );
    le(
        "relative pose max orientation error",
        m.relative_orientation_max.to_degrees(),
        c.relative_orientation_max_deg,
        &|x| format!("{x:.3}°"),
    );
    le(
        "solver failures",
        m.failures as f64,
        c.max_solver_failures.map(|x| x as f64),
        &|x| format!("{x:.0}"),
    );
    if let Some(b) = c.min_normal_force {
        out.push(Check {
            name: "min normal force".into(),
            value: format!("{:.1} N", m.min_normal),
            bound: format!("> {b:.1} N"),
            pass: m.min_normal > b,
        });
    }
    if let Some(b) = c.cop_margin {
        out.push(Check {
            name: "min CoP margin".into(),
            value: mm(m.min_cop_margin),
            bound: format!("≥ {}", mm(b)),
            pass: m.min_cop_margin >= b,
        });
    }
    if let Some(b) = c.landing_position {
        out.push(Check {
            name: "max landing position error".into(),
            value: mm(m.max_landing_error),
            bound: format!("≤ {}", mm(b)),
            pass: m.max_landing_error <= b,
        });
    }
    if let Some(b) = c.landing_yaw_deg {
        out.push(Check {
            name: "max landing yaw error".into(),
            value: format!("{:.2}°", m.max_landing_yaw.to_degrees()),
            bound: format!("≤ {b:.2}°"),
            pass: m.max_landing_yaw.to_degrees() <= b,
        });
    }
    if let Some(b) = c.support_cop_margin {
        out.push(Check {
            name: "min CoP margin in the support polygon".into(),
            value: mm(m.min_support_margin),
            bound: format!("≥ {}", mm(b)),
            pass: m.min_support_margin >= b,
        });
    }
    if c.all_steps_landed == Some(true) {
        out.push(Check {
            name: "footsteps landed".into(),
            value: format!(
                "{} of {} ({} by timeout)",
                m.steps_landed, m.steps_planned, m.landing_timeouts
            ),
            bound: "all, none by timeout".into(),
            pass: m.steps_planned > 0
                && m.steps_landed == m.steps_planned
                && m.landing_timeouts == 0,
        });
    }
    if let Some(t) = &m.table {
        if let Some(b) = c.table_slip {
            out.push(Check {
                name: "max hand slip on the table".into(),
                value: mm(t.max_slip),
                bound: format!("≤ {}", mm(b)),
                pass: t.max_slip <= b,
            });
        }
        if let Some(b) = c.table_friction_use {
            out.push(Check {
                name: "max hand friction use (pressed)".into(),
                value: format!("{:.3}", t.max_friction_use),
                bound: format!("< {b:.3}"),
                pass: t.max_friction_use < b && t.pressed_ticks > 0,
            });
        }
        if let Some(b) = c.table_min_normal_force {
            out.push(Check {
                name: "min hand normal force (pressed)".into(),
                value: format!("{:.1} N", t.min_normal),
                bound: format!("> {b:.1} N"),
                pass: t.min_normal > b && t.pressed_ticks > 0,
            });
        }
        if c.no_table_contact == Some(true) {
            out.push(Check {
                name: "no robot geom but the pads on the table".into(),
                value: match t.intrusion {
                    Some(x) => format!("a robot geom touched the table at {x:.3} s"),
                    None => "none".into(),
                },
                bound: "none".into(),
                pass: t.intrusion.is_none(),
            });
        }
    } else if c.table_slip.is_some()
        || c.table_friction_use.is_some()
        || c.table_min_normal_force.is_some()
        || c.no_table_contact.is_some()
    {
        out.push(Check {
            name: "table criteria".into(),
            value: "the scenario has no [table]".into(),
            bound: "a [table]".into(),
            pass: false,
        });
    }
    if c.no_fall == Some(true) {
        out.push(Check {
            name: "no fall".into(),
            value: match &m.fall {
                Some((t, r)) => format!("fell at {t:.3} s: {r}"),
                None => "stood".into(),
            },
            bound: "no fall".into(),
            pass: !m.fell,
        });
    }
    out
}

/// The metrics table (markdown), one row per metric.
pub fn table(rec: &Recording, m: &Metrics) -> String {
    let mm = |x: f64| {
        if x.is_finite() {
            format!("{:.2} mm", x * 1e3)
        } else {
            "–".into()
        }
    };
    // Without a relative pose task the values are NaN: shown as "–", like the other absent ones.
    let deg = |x: f64| {
        if x.is_finite() {
            format!("{:.3}°", x.to_degrees())
        } else {
            "–".into()
        }
    };
    let us = |x: f64| format!("{:.0} µs", x * 1e6);
    let rows: Vec<(&str, String)> = vec![
        ("scenario", rec.scenario.clone()),
        ("robot", rec.robot.clone()),
        ("program", rec.program.clone()),
        (
            "simulated",
            format!(
                "{:.2} s ({} ticks, {} MuJoCo substeps each)",
                m.simulated,
                rec.samples.len(),
                rec.substeps
            ),
        ),
        (
            "CoM error RMS / max",
            format!("{} / {}", mm(m.com_rms), mm(m.com_max)),
        ),
        (
            "swing foot error RMS / max (held)",
            format!("{} / {}", mm(m.swing_rms), mm(m.swing_max)),
        ),
        (
            "relative pose error RMS / max: position, orientation",
            format!(
                "{} / {}, {} / {}",
                mm(m.relative_position_rms),
                mm(m.relative_position_max),
                deg(m.relative_orientation_rms),
                deg(m.relative_orientation_max)
            ),
        ),
        ("max foot slip", mm(m.max_slip)),
        (
            "estimate: max orientation error / velocity error RMS / position error at the end",
            format!(
                "{} / {} / {}",
                deg(m.estimate_orientation_max),
                if m.estimate_velocity_rms.is_finite() {
                    format!("{:.1} mm/s", m.estimate_velocity_rms * 1e3)
                } else {
                    "–".to_string()
                },
                mm(m.estimate_position_end)
            ),
        ),
        (
            "CoM sag after 2 s / max foot tilt in double support",
            format!("{} / {}", mm(m.com_sag), deg(m.max_foot_tilt)),
        ),
        (
            "min CoP margin in the support polygon",
            mm(m.min_support_margin),
        ),
        (
            "min normal force measured / planned",
            format!("{:.1} N / {:.1} N", m.min_normal, m.min_planned_normal),
        ),
        (
            "min CoP margin to the sole edge measured / planned",
            format!(
                "{} / {}",
                mm(m.min_cop_margin),
                mm(m.min_planned_cop_margin)
            ),
        ),
        (
            "max friction use ‖f_t‖/(μ f_n) measured / planned",
            format!(
                "{:.3} / {:.3} (μ = {})",
                m.max_friction_use,
                m.max_planned_friction_use,
                rec.mu.first().copied().unwrap_or(f64::NAN)
            ),
        ),
        (
            "max torque-limit use",
            format!("{:.1} % ({})", 100.0 * m.max_torque_use, m.max_torque_joint),
        ),
        (
            "solve time p50 / p99 / max",
            format!(
                "{} / {} / {}",
                us(m.solve_p50),
                us(m.solve_p99),
                us(m.solve_max)
            ),
        ),
        (
            "  thread CPU time p50 / p99 / max",
            format!("{} / {} / {}", us(m.cpu_p50), us(m.cpu_p99), us(m.cpu_max)),
        ),
        ("solver failures", format!("{}", m.failures)),
        (
            "footsteps landed / planned",
            if m.steps_planned > 0 {
                format!(
                    "{} / {} ({} by timeout)",
                    m.steps_landed, m.steps_planned, m.landing_timeouts
                )
            } else {
                "–".into()
            },
        ),
        (
            "max landing error position / yaw",
            if m.steps_planned > 0 {
                format!(
                    "{} / {:.2}°",
                    mm(m.max_landing_error),
                    m.max_landing_yaw.to_degrees()
                )
            } else {
                "–".into()
            },
        ),
        (
            "CoM travel",
            if m.steps_planned > 0 {
                format!("{:.3} m", m.com_travel)
            } else {
                "–".into()
            },
        ),
        (
            "fell",
            match &m.fall {
                Some((t, r)) => format!("yes, at {t:.3} s ({r})"),
                None => "no".into(),
            },
        ),
    ];
    let mut rows = rows;
    if let Some(t) = &m.table {
        rows.push((
            "hand on table: max slip / min, mean, max f_n / max friction use",
            format!(
                "{} / {:.1}, {:.1}, {:.1} N / {:.3} ({} pressed ticks)",
                mm(t.max_slip),
                t.min_normal,
                t.mean_normal,
                t.max_normal,
                t.max_friction_use,
                t.pressed_ticks
            ),
        ));
        rows.push((
            "robot geoms on the table (other than pads)",
            match rec.table.as_ref().and_then(|r| r.first_intrusion.as_ref()) {
                Some((x, body)) => format!("yes, first at {x:.3} s ({body})"),
                None => "none".into(),
            },
        ));
    }
    if let Some(t) = &m.thermal {
        rows.push(("time to t_max (simulator thermal model)", t.describe()));
    }
    let mut s = String::from("| metric | value |\n|---|---|\n");
    for (k, v) in rows {
        s.push_str(&format!("| {k} | {v} |\n"));
    }
    s
}

/// Side-by-side table of several runs (tracking, CoP margin, solve time, …).
pub fn comparison(runs: &[(String, Metrics)]) -> String {
    let mut s = String::from("| run | CoM RMS | CoM max | CoM sag | swing RMS | landing max | min CoP margin | max slip | max tilt (DS) | min f_n | solve p50 | solve p99 | CPU p50 | CPU p99 | failures | fell |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    let mm = |x: f64| {
        if x.is_finite() {
            format!("{:.2} mm", x * 1e3)
        } else {
            "–".into()
        }
    };
    for (name, m) in runs {
        s.push_str(&format!(
            "| {name} | {} | {} | {} | {} | {} | {} | {} | {} | {:.0} N | {:.0} µs | {:.0} µs | {:.0} µs | {:.0} µs | {} | {} |\n",
            mm(m.com_rms),
            mm(m.com_max),
            mm(m.com_sag),
            mm(m.swing_rms),
            mm(m.max_landing_error),
            mm(m.min_cop_margin),
            mm(m.max_slip),
            if m.max_foot_tilt.is_finite() {
                format!("{:.3}°", m.max_foot_tilt.to_degrees())
            } else {
                "–".into()
            },
            m.min_normal,
            m.solve_p50 * 1e6,
            m.solve_p99 * 1e6,
            m.cpu_p50 * 1e6,
            m.cpu_p99 * 1e6,
            m.failures,
            if m.fell { "yes" } else { "no" }
        ));
    }
    s
}

/// Side-by-side table of the `[table]` contacts of several runs (runs without a table left out):
/// hand slip, normal force, friction use, intrusions, fall.
pub fn table_comparison(runs: &[(String, Metrics)]) -> String {
    let mut s = String::from("| run | simulated | max hand slip | min / mean hand f_n (pressed) | max hand friction use | other geoms on the table | fell |\n|---|---|---|---|---|---|---|\n");
    for (name, m) in runs {
        let Some(t) = &m.table else { continue };
        s.push_str(&format!(
            "| {name} | {:.2} s | {:.2} mm | {:.1} / {:.1} N | {:.3} | {} | {} |\n",
            m.simulated,
            t.max_slip * 1e3,
            t.min_normal,
            t.mean_normal,
            t.max_friction_use,
            t.intrusion
                .map_or("none".into(), |x| format!("at {x:.2} s")),
            match &m.fall {
                Some((t, _)) => format!("yes, {t:.2} s"),
                None => "no".into(),
            }
        ));
    }
    s
}

/// Side-by-side table of what the contacts and motors were asked for and got: planned and
/// measured normal force, CoP margin and friction use, torque-limit use (e.g. QP vs nullspace).
pub fn constraint_comparison(runs: &[(String, Metrics)]) -> String {
    let mut s = String::from("| run | simulated | CoM RMS | min f_n planned / measured | min CoP margin planned / measured | max friction use planned / measured | max torque use | fell |\n|---|---|---|---|---|---|---|---|\n");
    let mm = |x: f64| {
        if x.is_finite() {
            format!("{:.1} mm", x * 1e3)
        } else {
            "–".into()
        }
    };
    for (name, m) in runs {
        s.push_str(&format!(
            "| {name} | {:.2} s | {} | {:.0} N / {:.0} N | {} / {} | {:.2} / {:.2} | {:.0} % ({}) | {} |\n",
            m.simulated,
            mm(m.com_rms),
            m.min_planned_normal,
            m.min_normal,
            mm(m.min_planned_cop_margin),
            mm(m.min_cop_margin),
            m.max_planned_friction_use,
            m.max_friction_use,
            100.0 * m.max_torque_use,
            m.max_torque_joint,
            match &m.fall {
                Some((t, _)) => format!("yes, {t:.2} s"),
                None => "no".into(),
            }
        ));
    }
    s
}
