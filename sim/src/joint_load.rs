//! Joint-load metrics of a hold (issue #7, scenario 2; docs/method.md §6): the torques MuJoCo applied
//! over the last seconds of a run, their load ratio `|τ_i| / τmct,i` with the program's motor
//! data, and the force the self-collision pads carried.

use serde::Deserialize;

use crate::run::Recording;

/// `[joint_load]` of a scenario.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointLoadSpec {
    /// Length of the window at the end of the run (s).
    pub window: f64,
    /// Joints whose mean applied |τ| is reported (e.g. the knees).
    pub report: Vec<String>,
    /// Name prefix of the joints the maximum load ratio is taken over (e.g. `"leg_"`).
    pub over: String,
}

/// The numbers of one run.
#[derive(Clone, Debug, Default)]
pub struct JointLoad {
    /// Window (scenario time, s).
    pub from: f64,
    /// End of the window (s).
    pub to: f64,
    /// Mean applied |τ| of each reported joint over the window (N m).
    pub torque: Vec<(String, f64)>,
    /// Largest window-mean load ratio `mean|τ_i| / τmct,i` over the `over` joints, and its joint.
    pub max_ratio: (f64, String),
    /// Largest instantaneous load ratio in the window.
    pub peak_ratio: f64,
    /// Per self-contact: name, mean measured normal force of its pads and mean planned normal
    /// force over the window (N).
    pub pads: Vec<(String, f64, f64)>,
    /// The run fell.
    pub fell: bool,
}

/// Computes the joint-load numbers of `rec` (NaN ratios without motor data).
pub fn compute(rec: &Recording, spec: &JointLoadSpec, normals: &[Option<[f64; 3]>]) -> JointLoad {
    let to = rec.samples.last().map_or(0.0, |s| s.t);
    let from = to - spec.window;
    let window: Vec<_> = rec.samples.iter().filter(|s| s.t >= from - 1e-9).collect();
    let n = window.len().max(1) as f64;
    let mean_abs = |j: usize| window.iter().map(|s| s.applied[j].abs()).sum::<f64>() / n;
    let torque = spec
        .report
        .iter()
        .map(|name| {
            let v = rec
                .joints
                .iter()
                .position(|j| j == name)
                .map_or(f64::NAN, mean_abs);
            (name.clone(), v)
        })
        .collect();
    let mut max_ratio = (f64::NAN, String::new());
    let mut peak_ratio = f64::NAN;
    if let Some(th) = &rec.thermal {
        for (&j, &mct) in th.joints.iter().zip(&th.tau_mct) {
            if !rec.joints[j].starts_with(&spec.over) {
                continue;
            }
            let r = mean_abs(j) / mct;
            if max_ratio.0.is_nan() || r > max_ratio.0 {
                max_ratio = (r, rec.joints[j].clone());
            }
            for s in &window {
                let p = s.applied[j].abs() / mct;
                if peak_ratio.is_nan() || p > peak_ratio {
                    peak_ratio = p;
                }
            }
        }
    }
    let pads = (0..rec.feet.len())
        .filter(|&k| rec.self_contacts.get(k) == Some(&true))
        .map(|k| {
            let measured = window.iter().map(|s| s.feet[k].normal).sum::<f64>() / n;
            let nrm = normals.get(k).copied().flatten().unwrap_or([0.0, 0.0, 1.0]);
            let planned = window
                .iter()
                .map(|s| (0..3).map(|r| s.feet[k].planned[r] * nrm[r]).sum::<f64>())
                .sum::<f64>()
                / n;
            // Rounding noise of a released contact is 0 N, not "-0 N".
            let tidy = |x: f64| if x.abs() < 1e-6 { 0.0 } else { x };
            (rec.feet[k].clone(), tidy(measured), tidy(planned))
        })
        .collect();
    JointLoad {
        from,
        to,
        torque,
        max_ratio,
        peak_ratio,
        pads,
        fell: rec.fall.is_some(),
    }
}

/// Markdown table of one run.
pub fn table(l: &JointLoad) -> String {
    let mut s = format!(
        "\n### joint load, last {:.1} s ({:.2} → {:.2} s, applied torques)\n\n| quantity | value |\n|---|---|\n",
        l.to - l.from,
        l.from,
        l.to
    );
    for (j, t) in &l.torque {
        s.push_str(&format!("| mean |τ| {j} | {t:.1} N m |\n"));
    }
    s.push_str(&format!(
        "| max load ratio mean|τ|/τmct | {:.2} ({}) |\n| peak load ratio | {:.2} |\n",
        l.max_ratio.0, l.max_ratio.1, l.peak_ratio
    ));
    for (name, m, p) in &l.pads {
        s.push_str(&format!(
            "| pad force {name} measured / planned | {m:.0} N / {p:.0} N |\n"
        ));
    }
    s.push_str(&format!(
        "| fell | {} |\n",
        if l.fell { "yes" } else { "no" }
    ));
    s
}

/// Side-by-side table of several runs, with the reduction of each reported torque and of the
/// maximum load ratio relative to the first run.
pub fn comparison(runs: &[(String, JointLoad)]) -> String {
    let Some((_, base)) = runs.first() else {
        return String::new();
    };
    let mut s = String::from("| run |");
    for (j, _) in &base.torque {
        s.push_str(&format!(" mean |τ| {j} |"));
    }
    s.push_str(" max load ratio | reduction vs first (torques; ratio) | pads measured / planned | fell |\n|---|");
    for _ in &base.torque {
        s.push_str("---|");
    }
    s.push_str("---|---|---|---|\n");
    let pct = |a: f64, b: f64| 100.0 * (a - b) / a;
    for (name, l) in runs {
        s.push_str(&format!("| {name} |"));
        for (_, t) in &l.torque {
            s.push_str(&format!(" {t:.1} N m |"));
        }
        let red: Vec<String> = l
            .torque
            .iter()
            .zip(&base.torque)
            .map(|((_, t), (_, b))| format!("{:.0} %", pct(*b, *t)))
            .collect();
        let pads: Vec<String> = l
            .pads
            .iter()
            .map(|(_, m, p)| format!("{m:.0} / {p:.0} N"))
            .collect();
        s.push_str(&format!(
            " {:.2} | {}; {:.0} % | {} | {} |\n",
            l.max_ratio.0,
            red.join(", "),
            pct(base.max_ratio.0, l.max_ratio.0),
            if pads.is_empty() {
                "–".into()
            } else {
                pads.join(", ")
            },
            if l.fell { "yes" } else { "no" }
        ));
    }
    s
}
