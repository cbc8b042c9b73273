//! Files of a run: `samples.csv` (one row per tick), `metrics.md` and SVG plots (plotters, SVG
//! backend only): `com.svg` (CoM vs reference), `cop.svg` (measured CoP inside the soles, top
//! view), `forces.svg` (normal forces), `torques.svg` (joint torques against their limits),
//! `tilt.svg` (each sole's tilt from level), `solve_time.svg` (histogram); walks add `walk.svg` (footprints planned and landed, ZMP
//! reference, measured CoP, CoM planned and measured, on the ground plane) and `gait.svg` (foot
//! heights and normal forces with their bounds through the contact switches); programs with
//! thermal data add `temperatures.svg` (motor core temperatures against `t_max`).

use std::error::Error;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use nalgebra::Vector3;
use plotters::prelude::*;

use crate::metrics::Metrics;
use crate::run::{Recording, Sample};

type Res<T> = Result<T, Box<dyn Error>>;
/// A plot writer.
type PlotFn = fn(&Recording, &Metrics, &Path) -> Res<()>;

/// Writes every file of a run into `dir` (created); returns the files written.
pub fn write_all(rec: &Recording, metrics: &Metrics, table: &str, dir: &Path) -> Res<Vec<PathBuf>> {
    std::fs::create_dir_all(dir)?;
    let mut files = Vec::new();
    let csv = dir.join("samples.csv");
    write_csv(rec, &csv)?;
    files.push(csv);
    let md = dir.join("metrics.md");
    std::fs::write(&md, table)?;
    files.push(md);
    let plots: [(&str, PlotFn); 6] = [
        ("com.svg", plot_com),
        ("cop.svg", plot_cop),
        ("forces.svg", plot_forces),
        ("tilt.svg", plot_tilt),
        ("torques.svg", plot_torques),
        ("solve_time.svg", plot_solve_time),
    ];
    for (name, f) in plots {
        let p = dir.join(name);
        f(rec, metrics, &p)?;
        files.push(p);
    }
    if rec.thermal.is_some() {
        let p = dir.join("temperatures.svg");
        plot_temperatures(rec, metrics, &p)?;
        files.push(p);
    }
    if rec.samples.iter().any(|s| s.estimate_error[0].is_finite()) {
        let p = dir.join("estimate.svg");
        plot_estimate(rec, metrics, &p)?;
        files.push(p);
    }
    if rec.walk.is_some() {
        let walk: [(&str, PlotFn); 2] = [("walk.svg", plot_walk), ("gait.svg", plot_gait)];
        for (name, f) in walk {
            let p = dir.join(name);
            f(rec, metrics, &p)?;
            files.push(p);
        }
    }
    Ok(files)
}

/// One row per recorded tick: time, CoM and reference, per contact the planned wrench and the
/// measured force, CoP, margin, friction use, slip and contact point (sole frame origin; a table
/// contact's pad point), joint torques, core temperatures, solve time, flags.
pub fn write_csv(rec: &Recording, path: &Path) -> Res<()> {
    let mut w = BufWriter::new(File::create(path)?);
    let mut head: Vec<String> = [
        "t",
        "com_x",
        "com_y",
        "com_z",
        "com_ref_x",
        "com_ref_y",
        "com_ref_z",
        "com_cmd_x",
        "com_cmd_y",
        "com_cmd_z",
        "base_x",
        "base_y",
        "base_z",
        "base_roll",
        "base_pitch",
        "base_cmd_x",
        "base_cmd_y",
        "base_cmd_z",
        "base_cmd_roll",
        "base_cmd_pitch",
        "servo_error",
        "servo_error_joint",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    for f in &rec.feet {
        for c in [
            "active",
            "plan_fx",
            "plan_fy",
            "plan_fz",
            "plan_tx",
            "plan_ty",
            "plan_tz",
            "meas_fx",
            "meas_fy",
            "meas_fz",
            "normal",
            "cop_x",
            "cop_y",
            "cop_margin",
            "friction_use",
            "slip",
            "touching",
            "x",
            "y",
            "z",
            "tilt",
        ] {
            head.push(format!("{f}_{c}"));
        }
    }
    for j in &rec.joints {
        head.push(format!("tau_{j}"));
    }
    let thermal: &[usize] = rec.thermal.as_ref().map_or(&[], |t| &t.joints);
    for &k in thermal {
        head.push(format!("temp_{}", rec.joints[k]));
    }
    for c in [
        "solve_us",
        "solve_cpu_us",
        "iterations",
        "failed",
        "base_height",
        "non_foot_contact",
        "swing_error",
        "table_contact",
        "est_orientation_error",
        "est_velocity_error",
        "est_position_error",
    ] {
        head.push(c.to_string());
    }
    writeln!(w, "{}", head.join(","))?;
    let mut row: Vec<String> = Vec::with_capacity(head.len());
    for s in &rec.samples {
        row.clear();
        row.push(format!("{:.4}", s.t));
        row.extend(
            s.com
                .iter()
                .chain(&s.com_ref)
                .chain(&s.com_cmd)
                .chain(&s.base)
                .chain(&s.base_cmd)
                .chain([&s.servo_error.0])
                .map(|x| format!("{x:.6}")),
        );
        row.push(
            rec.joints
                .get(s.servo_error.1)
                .filter(|_| s.servo_error.0.is_finite())
                .cloned()
                .unwrap_or_default(),
        );
        for f in &s.feet {
            row.push((f.active as u8).to_string());
            row.extend(
                f.planned
                    .iter()
                    .chain(&f.measured)
                    .map(|x| format!("{x:.3}")),
            );
            row.push(format!("{:.3}", f.normal));
            row.extend(f.cop.iter().map(|x| format!("{x:.5}")));
            row.push(format!("{:.5}", f.cop_margin));
            row.push(format!("{:.4}", f.friction_use));
            row.push(format!("{:.6}", f.slip));
            row.push((f.touching as u8).to_string());
            row.extend(f.sole.iter().map(|x| format!("{x:.5}")));
            row.push(format!("{:.4}", f.tilt));
        }
        row.extend(s.tau.iter().map(|x| format!("{x:.3}")));
        row.extend(s.core_temp.iter().map(|x| format!("{x:.4}")));
        row.push(format!("{:.1}", s.solve * 1e6));
        row.push(format!("{:.1}", s.solve_cpu * 1e6));
        row.push(s.iterations.to_string());
        row.push((s.failed as u8).to_string());
        row.push(format!("{:.5}", s.base_height));
        row.push((s.non_foot_contact as u8).to_string());
        row.push(format!("{:.6}", s.swing_error));
        row.push((s.table_contact as u8).to_string());
        row.extend(s.estimate_error.iter().map(|x| format!("{x:.6}")));
        writeln!(w, "{}", row.join(","))?;
    }
    w.flush()?;
    Ok(())
}

const COLORS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

fn range(values: impl Iterator<Item = f64>, pad: f64) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|x| x.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        });
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let span = (hi - lo).max(1e-6);
    (lo - pad * span, hi + pad * span)
}

/// Draws a chart's series legend in the report's style (translucent white box, black border).
fn legend<'a, DB, CT>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
) -> Res<()>
where
    DB: DrawingBackend + 'a,
    DB::ErrorType: 'static,
    CT: CoordTranslate,
{
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(position)
        .draw()?;
    Ok(())
}

fn title(rec: &Recording, what: &str) -> String {
    format!("{} ({}): {what}", rec.scenario, rec.robot)
}

/// CoM x, y, z against their references.
pub fn plot_com(rec: &Recording, _: &Metrics, path: &Path) -> Res<()> {
    let root = SVGBackend::new(path, (900, 720)).into_drawing_area();
    root.fill(&WHITE)?;
    let (top, rest) = root.split_vertically(30);
    top.titled(
        &title(rec, "CoM (thin blue) vs reference (thick orange)"),
        ("sans-serif", 18),
    )?;
    let panels = rest.split_evenly((3, 1));
    let t1 = rec.samples.last().map_or(1.0, |s| s.t);
    for (k, area) in panels.iter().enumerate() {
        let (lo, hi) = range(
            rec.samples.iter().flat_map(|s| [s.com[k], s.com_ref[k]]),
            0.1,
        );
        let mut chart = ChartBuilder::on(area)
            .margin(8)
            .x_label_area_size(28)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..t1, lo..hi)?;
        chart
            .configure_mesh()
            .x_desc("t (s)")
            .y_desc(["CoM x (m)", "CoM y (m)", "CoM z (m)"][k])
            .draw()?;
        chart.draw_series(LineSeries::new(
            rec.samples.iter().map(|s| (s.t, s.com_ref[k])),
            COLORS[1].stroke_width(2),
        ))?;
        chart.draw_series(LineSeries::new(
            rec.samples.iter().map(|s| (s.t, s.com[k])),
            COLORS[0].stroke_width(1),
        ))?;
    }
    root.present()?;
    Ok(())
}

/// The estimator against the true state over the run (`[sensors]` with `estimator = true`):
/// base orientation error (deg), base velocity error (world, m/s), base position error (m).
pub fn plot_estimate(rec: &Recording, _: &Metrics, path: &Path) -> Res<()> {
    let root = SVGBackend::new(path, (900, 720)).into_drawing_area();
    root.fill(&WHITE)?;
    let (top, rest) = root.split_vertically(30);
    top.titled(
        &title(rec, "state estimate against the true state"),
        ("sans-serif", 18),
    )?;
    let panels = rest.split_evenly((3, 1));
    let t1 = rec.samples.last().map_or(1.0, |s| s.t);
    let scale = [180.0 / std::f64::consts::PI, 1.0, 1.0];
    let names = [
        "orientation error (deg)",
        "velocity error (m/s)",
        "position error (m)",
    ];
    for (k, area) in panels.iter().enumerate() {
        let value = |s: &Sample| s.estimate_error[k] * scale[k];
        let (_, hi) = range(
            rec.samples
                .iter()
                .map(value)
                .filter(|x| x.is_finite())
                .chain([0.0]),
            0.1,
        );
        let mut chart = ChartBuilder::on(area)
            .margin(8)
            .x_label_area_size(28)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..t1, 0.0..hi.max(1e-9))?;
        chart
            .configure_mesh()
            .x_desc("t (s)")
            .y_desc(names[k])
            .draw()?;
        chart.draw_series(LineSeries::new(
            rec.samples
                .iter()
                .filter(|s| s.estimate_error[k].is_finite())
                .map(|s| (s.t, value(s))),
            COLORS[0].stroke_width(1),
        ))?;
    }
    root.present()?;
    Ok(())
}

/// Top view: the soles at start, the measured CoP of each foot, the CoM ground track.
pub fn plot_cop(rec: &Recording, m: &Metrics, path: &Path) -> Res<()> {
    let world_polys: Vec<Vec<(f64, f64)>> = rec
        .polygons
        .iter()
        .zip(&rec.sole_start)
        .map(|(poly, (r, o))| {
            poly.iter()
                .map(|p| {
                    let w = r * Vector3::new(p[0], p[1], 0.0) + o;
                    (w.x, w.y)
                })
                .collect()
        })
        .collect();
    let (x0, x1) = range(
        world_polys
            .iter()
            .flatten()
            .map(|p| p.0)
            .chain(rec.samples.iter().map(|s| s.com[0])),
        0.15,
    );
    let (y0, y1) = range(
        world_polys
            .iter()
            .flatten()
            .map(|p| p.1)
            .chain(rec.samples.iter().map(|s| s.com[1])),
        0.15,
    );
    // Equal axes: world y across, world x up.
    let width = 900u32;
    let height = (((x1 - x0) / (y1 - y0)) * (width - 80) as f64 + 80.0).clamp(300.0, 1400.0) as u32;
    let root = SVGBackend::new(path, (width, height)).into_drawing_area();
    root.fill(&WHITE)?;
    let caption = format!(
        "{} — min CoP margin {:.1} mm",
        title(rec, "measured CoP in the soles (top view)"),
        m.min_cop_margin * 1e3
    );
    let mut chart = ChartBuilder::on(&root)
        .caption(caption, ("sans-serif", 16))
        .margin(10)
        .x_label_area_size(30)
        .y_label_area_size(60)
        // y to the left (as seen from above, x forward points up).
        .build_cartesian_2d(y1..y0, x0..x1)?;
    chart
        .configure_mesh()
        .x_desc("world y (m)")
        .y_desc("world x (m)")
        .draw()?;
    for (f, poly) in world_polys.iter().enumerate() {
        let mut closed: Vec<(f64, f64)> = poly.iter().map(|p| (p.1, p.0)).collect();
        closed.push(closed[0]);
        chart
            .draw_series(LineSeries::new(closed, COLORS[f % 8].stroke_width(2)))?
            .label(format!("{} sole", rec.feet[f]))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], COLORS[f % 8].stroke_width(2))
            });
    }
    let step = (rec.samples.len() / 2000).max(1);
    for f in 0..rec.feet.len() {
        chart
            .draw_series(
                rec.samples
                    .iter()
                    .step_by(step)
                    .filter(|s| s.feet[f].cop_world[0].is_finite())
                    .map(|s| {
                        Circle::new(
                            (s.feet[f].cop_world[1], s.feet[f].cop_world[0]),
                            1,
                            COLORS[f % 8].filled(),
                        )
                    }),
            )?
            .label(format!("{} CoP", rec.feet[f]))
            .legend(move |(x, y)| Circle::new((x + 10, y), 3, COLORS[f % 8].filled()));
    }
    chart
        .draw_series(LineSeries::new(
            rec.samples.iter().map(|s| (s.com[1], s.com[0])),
            BLACK.stroke_width(1),
        ))?
        .label("CoM ground track")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK));
    legend(&mut chart, SeriesLabelPosition::UpperMiddle)?;
    root.present()?;
    Ok(())
}

/// Measured and planned normal forces per foot.
pub fn plot_forces(rec: &Recording, _: &Metrics, path: &Path) -> Res<()> {
    let root = SVGBackend::new(path, (900, 450)).into_drawing_area();
    root.fill(&WHITE)?;
    let t1 = rec.samples.last().map_or(1.0, |s| s.t);
    let (_, hi) = range(
        rec.samples
            .iter()
            .flat_map(|s| s.feet.iter().flat_map(|f| [f.normal, f.planned[2]])),
        0.05,
    );
    let mut chart = ChartBuilder::on(&root)
        .caption(
            title(rec, "normal forces: MuJoCo (thin) and controller (thick)"),
            ("sans-serif", 16),
        )
        .margin(10)
        .x_label_area_size(30)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..t1, 0.0..hi.max(rec.weight * 1.1))?;
    chart
        .configure_mesh()
        .x_desc("t (s)")
        .y_desc("normal force (N)")
        .draw()?;
    for f in 0..rec.feet.len() {
        let c = COLORS[f % 8];
        chart
            .draw_series(LineSeries::new(
                rec.samples.iter().map(|s| (s.t, s.feet[f].planned[2])),
                c.mix(0.5).stroke_width(3),
            ))?
            .label(format!("{} planned", rec.feet[f]))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(3)));
        chart
            .draw_series(LineSeries::new(
                rec.samples.iter().map(|s| (s.t, s.feet[f].normal)),
                c.stroke_width(1),
            ))?
            .label(format!("{} measured", rec.feet[f]))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c));
    }
    chart
        .draw_series(LineSeries::new(
            [(0.0, rec.weight), (t1, rec.weight)],
            BLACK.mix(0.4),
        ))?
        .label("weight")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.mix(0.4)));
    legend(&mut chart, SeriesLabelPosition::MiddleRight)?;
    root.present()?;
    Ok(())
}

/// The tilt of each sole (the angle between its normal and world z, deg) over time: how far a
/// sole turned to meet ground that is not level ([`crate::terrain`]), or rolled over an edge.
/// Table and self-contacts are left out.
pub fn plot_tilt(rec: &Recording, _: &Metrics, path: &Path) -> Res<()> {
    let root = SVGBackend::new(path, (900, 450)).into_drawing_area();
    root.fill(&WHITE)?;
    let t1 = rec.samples.last().map_or(1.0, |s| s.t);
    let on_table = |f: usize| rec.table.as_ref().is_some_and(|tb| tb.contacts[f]);
    let soles: Vec<usize> = (0..rec.feet.len())
        .filter(|&f| !on_table(f))
        .filter(|&f| rec.samples.iter().any(|s| s.feet[f].tilt > 0.0))
        .collect();
    let deg = |s: &Sample, f: usize| s.feet[f].tilt.to_degrees();
    let (_, hi) = range(
        rec.samples
            .iter()
            .flat_map(|s| soles.iter().map(move |&f| deg(s, f))),
        0.05,
    );
    let mut chart = ChartBuilder::on(&root)
        .caption(title(rec, "sole tilt from level"), ("sans-serif", 16))
        .margin(10)
        .x_label_area_size(30)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..t1, 0.0..hi.clamp(1.0, 90.0))?;
    chart
        .configure_mesh()
        .x_desc("t (s)")
        .y_desc("tilt (deg)")
        .draw()?;
    for &f in &soles {
        let c = COLORS[f % 8];
        chart
            .draw_series(LineSeries::new(
                rec.samples.iter().map(|s| (s.t, deg(s, f))),
                c.stroke_width(2),
            ))?
            .label(rec.feet[f].clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
    }
    legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
    root.present()?;
    Ok(())
}

/// `τ / τ_max` of the joints that come closest to their limits, with the ±1 limits.
pub fn plot_torques(rec: &Recording, m: &Metrics, path: &Path) -> Res<()> {
    let root = SVGBackend::new(path, (900, 500)).into_drawing_area();
    root.fill(&WHITE)?;
    let t1 = rec.samples.last().map_or(1.0, |s| s.t);
    let nj = rec.joints.len();
    let mut uses: Vec<(usize, f64)> = (0..nj)
        .map(|j| {
            let u = rec
                .samples
                .iter()
                .map(|s| s.tau[j].abs() / rec.torque_limit[j])
                .fold(0.0, f64::max);
            (j, u)
        })
        .collect();
    uses.sort_by(|a, b| b.1.total_cmp(&a.1));
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!(
                "{} — max {:.0} %",
                title(rec, "joint torques / limits (8 most loaded joints)"),
                100.0 * m.max_torque_use
            ),
            ("sans-serif", 16),
        )
        .margin(10)
        .x_label_area_size(30)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..t1, -1.1..1.1)?;
    chart
        .configure_mesh()
        .x_desc("t (s)")
        .y_desc("τ / τmax")
        .draw()?;
    for lim in [-1.0, 1.0] {
        chart.draw_series(LineSeries::new(
            [(0.0, lim), (t1, lim)],
            RED.stroke_width(2),
        ))?;
    }
    for (i, &(j, _)) in uses.iter().take(8).enumerate() {
        let c = COLORS[i % 8];
        chart
            .draw_series(LineSeries::new(
                rec.samples
                    .iter()
                    .map(|s| (s.t, s.tau[j] / rec.torque_limit[j])),
                c.stroke_width(1),
            ))?
            .label(rec.joints[j].clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c));
    }
    legend(&mut chart, SeriesLabelPosition::LowerRight)?;
    root.present()?;
    Ok(())
}

/// Core temperatures of the motors that come closest to their `t_max` (the simulator's own
/// thermal model, from the applied torques), with each one's `t_max`.
pub fn plot_temperatures(rec: &Recording, _: &Metrics, path: &Path) -> Res<()> {
    let Some(th) = &rec.thermal else {
        return Ok(());
    };
    let root = SVGBackend::new(path, (900, 500)).into_drawing_area();
    root.fill(&WHITE)?;
    let t1 = rec.samples.last().map_or(1.0, |s| s.t).max(rec.dt);
    let n = th.joints.len();
    // Closest approach to t_max per recorded joint.
    let mut near: Vec<(usize, f64)> = (0..n)
        .map(|i| {
            let hottest = rec
                .samples
                .iter()
                .filter_map(|s| s.core_temp.get(i).copied())
                .fold(f64::NEG_INFINITY, f64::max);
            (i, th.t_max[i] - hottest)
        })
        .collect();
    near.sort_by(|a, b| a.1.total_cmp(&b.1));
    let shown: Vec<usize> = near.iter().take(8).map(|x| x.0).collect();
    let values = shown
        .iter()
        .flat_map(|&i| {
            rec.samples
                .iter()
                .filter_map(move |s| s.core_temp.get(i).copied())
        })
        .chain(shown.iter().map(|&i| th.t_max[i]));
    let (lo, hi) = range(values, 0.05);
    let mut chart = ChartBuilder::on(&root)
        .caption(
            title(rec, "motor core temperatures (simulator model, 8 hottest)"),
            ("sans-serif", 16),
        )
        .margin(10)
        .x_label_area_size(30)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..t1, lo..hi)?;
    chart
        .configure_mesh()
        .x_desc("t (s)")
        .y_desc("T1 (°C)")
        .draw()?;
    for (c, &i) in shown.iter().enumerate() {
        let color = COLORS[c % 8];
        chart
            .draw_series(LineSeries::new(
                rec.samples
                    .iter()
                    .filter_map(|s| s.core_temp.get(i).map(|&x| (s.t, x))),
                color.stroke_width(1),
            ))?
            .label(rec.joints[th.joints[i]].clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color));
        chart.draw_series(LineSeries::new(
            [(0.0, th.t_max[i]), (t1, th.t_max[i])],
            color.mix(0.5).stroke_width(1),
        ))?;
    }
    legend(&mut chart, SeriesLabelPosition::LowerRight)?;
    root.present()?;
    Ok(())
}

/// Histogram of the controller's time per tick.
pub fn plot_solve_time(rec: &Recording, m: &Metrics, path: &Path) -> Res<()> {
    let root = SVGBackend::new(path, (900, 450)).into_drawing_area();
    root.fill(&WHITE)?;
    let us: Vec<f64> = rec.samples.iter().map(|s| s.solve * 1e6).collect();
    // Up to the 99.9th percentile; the rest goes into the last bin.
    let mut sorted = us.clone();
    sorted.sort_by(f64::total_cmp);
    let top = sorted
        .get(((sorted.len().max(1) - 1) as f64 * 0.999) as usize)
        .copied()
        .unwrap_or(1.0)
        .max(1.0);
    let bins = 60usize;
    let width = top / bins as f64;
    let mut counts = vec![0usize; bins];
    for &x in &us {
        counts[((x / width) as usize).min(bins - 1)] += 1;
    }
    let cmax = counts.iter().copied().max().unwrap_or(1) as f64;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!(
                "{} — p50 {:.0} µs, p99 {:.0} µs, max {:.0} µs",
                title(rec, "controller time per tick"),
                m.solve_p50 * 1e6,
                m.solve_p99 * 1e6,
                m.solve_max * 1e6
            ),
            ("sans-serif", 16),
        )
        .margin(10)
        .x_label_area_size(30)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..top, 0.0..cmax * 1.05)?;
    chart
        .configure_mesh()
        .x_desc("Controller::step time (µs)")
        .y_desc("ticks")
        .draw()?;
    chart.draw_series(counts.iter().enumerate().map(|(i, &c)| {
        Rectangle::new(
            [(i as f64 * width, 0.0), ((i + 1) as f64 * width, c as f64)],
            COLORS[0].filled(),
        )
    }))?;
    root.present()?;
    Ok(())
}

/// A sole polygon (sole frame) placed at `pose` on the ground: world `(x, y)` points, closed.
fn placed(poly: &[[f64; 2]], pose: &wbc_gait::footsteps::Pose2) -> Vec<(f64, f64)> {
    let (sn, cs) = pose.yaw.sin_cos();
    let mut out: Vec<(f64, f64)> = poly
        .iter()
        .map(|p| {
            (
                pose.x + cs * p[0] - sn * p[1],
                pose.y + sn * p[0] + cs * p[1],
            )
        })
        .collect();
    if let Some(&first) = out.first() {
        out.push(first);
    }
    out
}

/// Top view of a walk: planned footprints (grey), landed soles (outlined), the ZMP reference,
/// the measured CoP of both feet together, the planned and measured CoM.
pub fn plot_walk(rec: &Recording, m: &Metrics, path: &Path) -> Res<()> {
    let Some(w) = &rec.walk else {
        return Ok(());
    };
    let side_poly = |side: wbc_gait::footsteps::Side| &rec.polygons[side.index()];
    let mut planned: Vec<Vec<(f64, f64)>> = Vec::new();
    for (k, p) in w.start_feet.iter().enumerate() {
        planned.push(placed(&rec.polygons[k], p));
    }
    for f in &w.footsteps {
        planned.push(placed(side_poly(f.side), &f.pose));
    }
    let landed: Vec<(usize, Vec<(f64, f64)>)> = w
        .landings
        .iter()
        .map(|l| (l.side.index(), placed(side_poly(l.side), &l.actual)))
        .collect();
    let pts = || planned.iter().flatten().copied();
    let (x0, x1) = range(pts().map(|p| p.0), 0.08);
    let (y0, y1) = range(pts().map(|p| p.1), 0.15);
    // Equal axes: world x across, world y up; room above the footprints for the legend.
    let width = 1000u32;
    let (lm, bm) = (70u32, 45u32);
    let px_per_m = (width - lm - 20) as f64 / (x1 - x0);
    let y1 = y1 + 150.0 / px_per_m;
    let height =
        ((((y1 - y0) / (x1 - x0)) * (width - lm - 20) as f64) as u32 + bm + 40).clamp(260, 1200);
    let root = SVGBackend::new(path, (width, height)).into_drawing_area();
    root.fill(&WHITE)?;
    let caption = format!(
        "{} — landing error ≤ {:.1} mm / {:.2}°, CoP margin in the support polygon ≥ {:.1} mm",
        title(rec, "walk"),
        m.max_landing_error * 1e3,
        m.max_landing_yaw.to_degrees(),
        m.min_support_margin * 1e3
    );
    let mut chart = ChartBuilder::on(&root)
        .caption(caption, ("sans-serif", 15))
        .margin(10)
        .x_label_area_size(bm)
        .y_label_area_size(lm)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .x_desc("world x (m)")
        .y_desc("world y (m)")
        .draw()?;
    let grey = RGBColor(200, 200, 200);
    for (i, p) in planned.iter().enumerate() {
        let series = chart.draw_series(std::iter::once(Polygon::new(p.clone(), grey.mix(0.5))))?;
        if i == 0 {
            series
                .label("planned footprints")
                .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 20, y + 5)], grey.filled()));
        }
    }
    for (i, (k, p)) in landed.iter().enumerate() {
        let c = COLORS[*k % 8];
        let series = chart.draw_series(LineSeries::new(p.clone(), c.stroke_width(1)))?;
        if i < 2 {
            series
                .label(format!("{} sole as landed", rec.feet[*k]))
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c));
        }
    }
    let step = (rec.samples.len() / 3000).max(1);
    chart
        .draw_series(
            rec.samples
                .iter()
                .step_by(step)
                .filter(|s| s.cop_total[0].is_finite() && s.t >= rec.settle)
                .map(|s| Circle::new((s.cop_total[0], s.cop_total[1]), 1, COLORS[2].filled())),
        )?
        .label("measured CoP (both feet)")
        .legend(|(x, y)| Circle::new((x + 10, y), 3, COLORS[2].filled()));
    chart
        .draw_series(LineSeries::new(
            rec.samples
                .iter()
                .step_by(step)
                .filter_map(|s| s.walk.map(|w| (w.zmp_ref[0], w.zmp_ref[1]))),
            BLACK.stroke_width(2),
        ))?
        .label("ZMP reference")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(2)));
    chart
        .draw_series(LineSeries::new(
            rec.samples
                .iter()
                .step_by(step)
                .filter_map(|s| s.walk.map(|w| (w.com[0], w.com[1]))),
            COLORS[1].stroke_width(3),
        ))?
        .label("CoM planned (preview control)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], COLORS[1].stroke_width(3)));
    chart
        .draw_series(LineSeries::new(
            rec.samples
                .iter()
                .step_by(step)
                .map(|s| (s.com[0], s.com[1])),
            COLORS[4].stroke_width(1),
        ))?
        .label("CoM measured")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], COLORS[4]));
    legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
    root.present()?;
    Ok(())
}

type Chart<'a, 'b> = ChartContext<
    'a,
    SVGBackend<'b>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// A time chart with the single supports shaded in the swinging foot's colour.
fn gait_chart<'a, 'b>(
    area: &'a DrawingArea<SVGBackend<'b>, plotters::coord::Shift>,
    t1: f64,
    lo: f64,
    hi: f64,
    y: &str,
    swings: &[(f64, f64, wbc_gait::footsteps::Side)],
) -> Res<Chart<'a, 'b>> {
    let mut chart = ChartBuilder::on(area)
        .margin(8)
        .x_label_area_size(30)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..t1, lo..hi)?;
    chart.configure_mesh().x_desc("t (s)").y_desc(y).draw()?;
    chart.draw_series(swings.iter().map(|(a, b, side)| {
        Rectangle::new(
            [(*a, lo), (*b, hi)],
            COLORS[side.index()].mix(0.08).filled(),
        )
    }))?;
    Ok(chart)
}

/// Foot heights (measured and referenced) and normal forces (measured, planned and the
/// walker's upper bound) against time, single supports shaded.
pub fn plot_gait(rec: &Recording, _: &Metrics, path: &Path) -> Res<()> {
    let Some(w) = &rec.walk else {
        return Ok(());
    };
    let root = SVGBackend::new(path, (1000, 760)).into_drawing_area();
    root.fill(&WHITE)?;
    let (top, rest) = root.split_vertically(30);
    top.titled(
        &title(
            rec,
            "feet: height (thin measured, thick reference) and normal force (thin measured, thick planned, dashed bound); single supports shaded",
        ),
        ("sans-serif", 14),
    )?;
    let (upper, lower) = rest.split_vertically(330);
    let t1 = rec.samples.last().map_or(1.0, |s| s.t);
    // One point per 5 ms is plenty for these curves (and keeps the SVG small).
    let step = ((0.005 / rec.dt).round() as usize).max(1);
    let ground = w.landings.first().map_or(0.0, |_| {
        rec.sole_start.iter().map(|s| s.1.z).sum::<f64>() / 2.0
    });
    let (_, hmax) = range(
        rec.samples
            .iter()
            .flat_map(|s| s.feet.iter().map(move |f| f.sole[2] - ground)),
        0.1,
    );
    let mut h = gait_chart(
        &upper,
        t1,
        -0.005,
        hmax.max(0.01),
        "sole height (m)",
        &w.swings,
    )?;
    for f in 0..rec.feet.len().min(2) {
        let c = COLORS[f % 8];
        h.draw_series(LineSeries::new(
            rec.samples
                .iter()
                .step_by(step)
                .filter_map(|s| s.walk.map(|w| (s.t, w.foot_ref[f][2] - ground))),
            c.mix(0.5).stroke_width(3),
        ))?
        .label(format!("{} reference", rec.feet[f]))
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(3)));
        h.draw_series(LineSeries::new(
            rec.samples
                .iter()
                .map(|s| (s.t, s.feet[f].sole[2] - ground)),
            c.stroke_width(1),
        ))?
        .label(format!("{} measured", rec.feet[f]))
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c));
    }
    legend(&mut h, SeriesLabelPosition::UpperRight)?;
    let fmax = rec.weight * 1.6;
    let mut fc = gait_chart(&lower, t1, 0.0, fmax, "normal force (N)", &w.swings)?;
    for f in 0..rec.feet.len().min(2) {
        let c = COLORS[f % 8];
        fc.draw_series(LineSeries::new(
            rec.samples
                .iter()
                .step_by(step)
                .map(|s| (s.t, s.feet[f].planned[2])),
            c.mix(0.5).stroke_width(3),
        ))?
        .label(format!("{} planned", rec.feet[f]))
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(3)));
        fc.draw_series(LineSeries::new(
            rec.samples
                .iter()
                .step_by(step)
                .map(|s| (s.t, s.feet[f].normal)),
            c.stroke_width(1),
        ))?
        .label(format!("{} measured", rec.feet[f]))
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c));
        fc.draw_series(DashedLineSeries::new(
            rec.samples
                .iter()
                .step_by(step)
                .filter_map(|s| s.walk.map(|w| (s.t, w.fmax[f].min(fmax)))),
            4,
            4,
            c.stroke_width(1),
        ))?;
    }
    fc.draw_series(LineSeries::new(
        [(0.0, rec.weight), (t1, rec.weight)],
        BLACK.mix(0.4),
    ))?
    .label("weight")
    .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.mix(0.4)));
    legend(&mut fc, SeriesLabelPosition::UpperRight)?;
    root.present()?;
    Ok(())
}
