//! How the control tick's cost grows (issue #18 item 3): times every configuration of
//! `examples/scaling/` (`tests/common/scaling.rs`: contacts 2–8, strict levels 1–4, joints 29–43)
//! in one process, interleaved in small blocks so that every configuration sees the same load,
//! and writes per configuration the median and p99 of the tick (wall clock and thread CPU time)
//! and the medians of its split into dynamics / assembly and condensing / solve
//! (`TickInfo`'s hooks) to `DIR/ticks.csv`; then prints the least-squares growth per axis (µs
//! per added contact, level, joint) and draws `DIR/<axis>.svg`. `--plot DIR` adds
//! `DIR/instructions.csv` (callgrind's counts, `scripts/bench_scaling.sh`) to both, and draws
//! `DIR/tsid.svg` from `DIR/tsid.csv` (`scripts/bench_tsid_scaling.sh`) when it is there.
//!
//! ```text
//! cargo run --release --example scaling -- [--out DIR] [--rounds R] [--block B]
//! cargo run --release --example scaling -- --plot DIR     # fits and plots of DIR's CSVs only
//! cargo run --release --example scaling -- --list         # axis,file,x of every configuration
//! cargo run --release --example scaling -- --tsid-cfg DIR # bench/tsid/scaling.cpp's inputs
//! ```
//!
//! `DIR` defaults to `out/scaling`; `R` rounds (default 40) of `B` ticks (default 250) per
//! configuration, after 500 warm-up ticks each; the block order rotates every round. Each
//! configuration ticks at its task file's initial state (the compiler's, see
//! `wbc_compiler::rest::initial_state`) with the CoM reference swaying sideways,
//! `y = 0.04 sin(π t)` m as in `examples/tick_profile.rs`, so the active set moves.
//!
//! With `WBC_SCALING_ONLY=<file stem>` it runs `WBC_TICKS` (default 2000) ticks of that one
//! configuration inside `measured_ticks` and writes nothing: `scripts/bench_scaling.sh` counts
//! their instructions with callgrind (`--toggle-collect` on that function) into
//! `DIR/instructions.csv`, which `--plot` adds to the figures and fits.

#![allow(clippy::needless_range_loop)]

#[path = "../tests/common/mod.rs"]
mod common;

use common::scaling::{Axis, Case, CASES};
use common::SwayingTick;
use plotters::prelude::*;
use std::fmt::Write as _;
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::Instant;
use wbc_sim::run::thread_cpu_time;

/// One configuration, instantiated and ticking.
struct Bench {
    case: Case,
    /// Its controller, under the tick benchmarks' CoM sway.
    tick: SwayingTick,
    /// Per timed tick: wall, thread CPU, dynamics, assembly, solve (s), iterations.
    samples: [Vec<f64>; 6],
}

impl Bench {
    fn new(case: Case) -> Bench {
        let l = case.load();
        let tick =
            SwayingTick::new(&l.program, l.q, l.v).unwrap_or_else(|e| panic!("{}: {e}", case.file));
        Bench {
            case,
            tick,
            samples: Default::default(),
        }
    }

    /// `n` ticks, recorded when `record`.
    fn run(&mut self, n: usize, record: bool) {
        for _ in 0..n {
            self.tick.sway();
            let (c0, t0) = (thread_cpu_time(), Instant::now());
            let info = self.tick.step();
            let wall = t0.elapsed().as_secs_f64();
            let cpu = thread_cpu_time() - c0;
            let info = info
                .unwrap_or_else(|e| panic!("{}: {}", self.case.file, self.tick.ctl.describe(&e)));
            if record {
                for (s, x) in self.samples.iter_mut().zip([
                    wall,
                    cpu,
                    info.dynamics_time,
                    info.assembly_time,
                    info.solve_time,
                    info.iterations as f64,
                ]) {
                    s.push(x);
                }
            }
        }
    }
}

/// The ticks callgrind counts (`WBC_SCALING_ONLY`); never inlined, so that
/// `--toggle-collect=*measured_ticks*` finds it.
#[inline(never)]
fn measured_ticks(b: &mut Bench, n: usize) {
    for _ in 0..n {
        b.tick.sway();
        black_box(b.tick.step().expect("tick").iterations);
    }
}

fn quantile(v: &[f64], p: f64) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    s[((s.len() - 1) as f64 * p).round() as usize]
}

/// Least squares `y = a + b x`: `(a, b)`.
fn fit(x: &[f64], y: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx) * (a - mx)).sum();
    let b = sxy / sxx;
    (my - b * mx, b)
}

const TICK_HEADER: &str = "axis,file,x,nv,variables,ineq_rows,levels,ticks,wall_median_us,wall_p99_us,cpu_median_us,cpu_p99_us,dynamics_us,assembly_us,solve_us,iterations";

fn measure(dir: &Path, rounds: usize, block: usize) {
    let mut benches: Vec<Bench> = CASES.iter().map(|c| Bench::new(*c)).collect();
    for b in &mut benches {
        b.run(500, false);
    }
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    eprintln!(
        "scaling: {} configurations, {rounds} rounds of {block} ticks each, load {}",
        benches.len(),
        load.split_whitespace()
            .take(3)
            .collect::<Vec<_>>()
            .join(" ")
    );
    let k = benches.len();
    for r in 0..rounds {
        for i in 0..k {
            benches[(i + r) % k].run(block, true);
        }
    }
    let mut csv = format!("{TICK_HEADER}\n");
    for b in &benches {
        let s = &b.samples;
        let us = |v: &[f64], p: f64| quantile(v, p) * 1e6;
        let p0 = b.tick.ctl.level_problem(0);
        writeln!(
            csv,
            "{},{},{},{},{},{},{},{},{:.3},{:.3},{:.3},{:.3},{:.3},{:.3},{:.3},{}",
            b.case.axis.name(),
            b.case.file,
            b.case.x,
            b.tick.q.len() - 1,
            b.tick.ctl.n(),
            p0.m_in(),
            b.tick.ctl.program().levels.len(),
            s[0].len(),
            us(&s[0], 0.5),
            us(&s[0], 0.99),
            us(&s[1], 0.5),
            us(&s[1], 0.99),
            us(&s[2], 0.5),
            us(&s[3], 0.5),
            us(&s[4], 0.5),
            quantile(&s[5], 0.5),
        )
        .unwrap();
    }
    std::fs::create_dir_all(dir).unwrap();
    std::fs::write(dir.join("ticks.csv"), &csv).unwrap();
    print!("{csv}");
    eprintln!("wrote {}", dir.join("ticks.csv").display());
}

/// A CSV as rows of named fields.
struct Table {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Table {
    fn read(path: &Path) -> Option<Table> {
        let text = std::fs::read_to_string(path).ok()?;
        let mut lines = text.lines().filter(|l| !l.trim().is_empty());
        let header = lines.next()?.split(',').map(str::to_string).collect();
        let rows = lines
            .map(|l| l.split(',').map(str::to_string).collect())
            .collect();
        Some(Table { header, rows })
    }

    /// `(x, column)` of the rows of `axis`.
    fn series(&self, axis: Axis, column: &str) -> Vec<(f64, f64)> {
        let at = |name: &str| {
            self.header
                .iter()
                .position(|h| h == name)
                .unwrap_or_else(|| panic!("no column {name}"))
        };
        let (a, x, c) = (at("axis"), at("x"), at(column));
        self.rows
            .iter()
            .filter(|r| r[a] == axis.name())
            .map(|r| (r[x].parse().unwrap(), r[c].parse().unwrap()))
            .collect()
    }
}

fn unit(axis: Axis) -> &'static str {
    match axis {
        Axis::Contacts => "contact",
        Axis::Levels => "level",
        Axis::Joints => "joint",
    }
}

/// Prints the least-squares growth of every column of interest, axis by axis.
fn print_fits(ticks: &Table, instr: Option<&Table>) {
    println!("fitted growth (least squares over each axis's configurations, medians):");
    for axis in Axis::ALL {
        let mut line = format!("  per added {:8}", unit(axis));
        for (name, col) in [
            ("wall", "wall_median_us"),
            ("cpu", "cpu_median_us"),
            ("dynamics", "dynamics_us"),
            ("assembly+condensing", "assembly_us"),
            ("solve", "solve_us"),
        ] {
            let s = ticks.series(axis, col);
            let (x, y): (Vec<f64>, Vec<f64>) = s.into_iter().unzip();
            let (_, b) = fit(&x, &y);
            write!(line, " | {name} {b:+.2} µs").unwrap();
        }
        if let Some(t) = instr {
            for (name, col) in [
                ("instructions", "instructions"),
                ("dynamics", "dynamics"),
                ("solve", "solve"),
            ] {
                let (x, y): (Vec<f64>, Vec<f64>) = t.series(axis, col).into_iter().unzip();
                let (_, b) = fit(&x, &y);
                write!(line, " | {name} {:+.1}k instr", b * 1e-3).unwrap();
            }
        }
        println!("{line}");
    }
}

type Res = Result<(), Box<dyn std::error::Error>>;

/// One figure per axis: the tick's times (left) and, with `instr`, its instructions (right).
fn plot(dir: &Path, ticks: &Table, instr: Option<&Table>) -> Res {
    for axis in Axis::ALL {
        let path = dir.join(format!("{}.svg", axis.name()));
        let width = if instr.is_some() { 1200 } else { 650 };
        let root = SVGBackend::new(&path, (width, 460)).into_drawing_area();
        root.fill(&WHITE)?;
        let panels = if instr.is_some() {
            root.split_evenly((1, 2))
        } else {
            vec![root.clone()]
        };
        let time_series = [
            ("tick median (wall)", "wall_median_us", 0),
            ("tick p99 (thread CPU time)", "cpu_p99_us", 3),
            ("dynamics", "dynamics_us", 1),
            ("assembly + condensing", "assembly_us", 2),
            ("solve", "solve_us", 4),
        ];
        let tr: Vec<Vec<(f64, f64)>> = time_series
            .iter()
            .map(|(_, c, _)| ticks.series(axis, c))
            .collect();
        draw_panel(
            &panels[0],
            axis,
            "tick time (µs)",
            &format!("control tick vs {}", axis.name()),
            "µs",
            &time_series
                .iter()
                .zip(&tr)
                .map(|((n, _, c), s)| (*n, s.clone(), *c))
                .collect::<Vec<_>>(),
        )?;
        if let Some(t) = instr {
            let cols = [
                ("instructions per tick", "instructions", 0),
                ("dynamics", "dynamics", 1),
                ("assembly + condensing", "assembly", 2),
                ("solve", "solve", 4),
            ];
            let series: Vec<_> = cols
                .iter()
                .map(|(n, c, k)| {
                    let s = t
                        .series(axis, c)
                        .into_iter()
                        .map(|(x, y)| (x, y * 1e-3))
                        .collect();
                    (*n, s, *k)
                })
                .collect();
            draw_panel(
                &panels[1],
                axis,
                "instructions per tick (thousands, callgrind)",
                "instruction counts",
                "k instructions",
                &series,
            )?;
        }
        root.present()?;
        eprintln!("wrote {}", path.display());
    }
    Ok(())
}

/// A plotted series: its legend, its points and its colour's index in `PALETTE`.
type Series<'a> = (&'a str, Vec<(f64, f64)>, usize);

/// `DIR/tsid.svg` from `DIR/tsid.csv` (`scripts/bench_tsid_scaling.sh`): TSID's tick beside
/// ours on the contacts and joints axes (wall-clock medians), each series' fit in its legend.
fn plot_tsid(dir: &Path, ticks: &Table, tsid: &Table) -> Res {
    let path = dir.join("tsid.svg");
    let root = SVGBackend::new(&path, (1200, 460)).into_drawing_area();
    root.fill(&WHITE)?;
    let panels = root.split_evenly((1, 2));
    let col = |t: &Table, name: &str| t.header.iter().position(|h| h == name).unwrap();
    let (file, contacts, nv, wall) = (
        col(tsid, "file"),
        col(tsid, "contacts"),
        col(tsid, "nv"),
        col(tsid, "wall_median_us"),
    );
    for (k, axis) in [Axis::Contacts, Axis::Joints].into_iter().enumerate() {
        let mut theirs: Vec<(f64, f64)> = tsid
            .rows
            .iter()
            .filter(|r| match axis {
                Axis::Contacts => r[file].starts_with("talos_contacts_"),
                _ => CASES
                    .iter()
                    .any(|c| c.axis == Axis::Joints && c.file == r[file]),
            })
            .map(|r| {
                let x: f64 = match axis {
                    Axis::Contacts => r[contacts].parse().unwrap(),
                    _ => r[nv].parse::<f64>().unwrap() - 6.0,
                };
                (x, r[wall].parse().unwrap())
            })
            .collect();
        theirs.sort_by(|a, b| a.0.total_cmp(&b.0));
        let ours = ticks.series(axis, "wall_median_us");
        let slope = |s: &[(f64, f64)]| {
            let (x, y): (Vec<f64>, Vec<f64>) = s.iter().copied().unzip();
            fit(&x, &y).1
        };
        let per = unit(axis);
        let names = [
            format!(
                "TSID 1.10 ({:+.1} µs per {per}){}",
                slope(&theirs),
                if axis == Axis::Contacts {
                    "; 6 = soles, hands, back, head (no self-contact)"
                } else {
                    ""
                }
            ),
            format!("wbc ({:+.1} µs per {per})", slope(&ours)),
        ];
        draw_panel(
            &panels[k],
            axis,
            "tick median, wall clock (µs)",
            &format!("TSID beside wbc vs {}", axis.name()),
            "µs",
            &[(&names[0], theirs, 4), (&names[1], ours, 0)],
        )?;
    }
    root.present()?;
    eprintln!("wrote {}", path.display());
    Ok(())
}

const PALETTE: [RGBColor; 5] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(214, 39, 40),
];

/// One panel: each series as points joined by lines, with the first series' least-squares
/// line dashed (its slope, in `per` units, in the caption).
fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    axis: Axis,
    y_desc: &str,
    caption: &str,
    per: &str,
    series: &[Series],
) -> Res
where
    DB::ErrorType: 'static,
{
    let xs = series.iter().flat_map(|s| s.1.iter().map(|p| p.0));
    let (x0, x1) = (
        xs.clone().fold(f64::INFINITY, f64::min),
        xs.fold(0.0, f64::max),
    );
    let pad = (x1 - x0) * 0.08;
    let ymax = series
        .iter()
        .flat_map(|s| s.1.iter().map(|p| p.1))
        .fold(0.0, f64::max)
        * 1.3;
    let (x, y): (Vec<f64>, Vec<f64>) = series[0].1.iter().copied().unzip();
    let (a, b) = fit(&x, &y);
    let (f0, f1) = (x[0], x[x.len() - 1]);
    let mut chart = ChartBuilder::on(area)
        .caption(
            format!("{caption}: fit {b:+.2} {per} per {}", unit(axis)),
            ("sans-serif", 16),
        )
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(56)
        .build_cartesian_2d(x0 - pad..x1 + pad, 0.0..ymax)?;
    chart
        .configure_mesh()
        .x_labels(((x1 - x0) as usize + 1).min(16))
        .x_label_formatter(&|x| format!("{x:.0}"))
        .x_desc(format!("{} ({})", axis.name(), axis_note(axis)))
        .y_desc(y_desc)
        .draw()?;
    for (name, s, k) in series {
        let color = PALETTE[*k % PALETTE.len()];
        chart
            .draw_series(LineSeries::new(s.iter().copied(), color.stroke_width(2)))?
            .label(*name)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
            });
        chart.draw_series(s.iter().map(|p| Circle::new(*p, 3, color.filled())))?;
    }
    // The fit of the first series over its own range, dashed by hand (short segments).
    let n = 40;
    let seg: Vec<Vec<(f64, f64)>> = (0..n)
        .step_by(2)
        .map(|i| {
            let (u, w) = (
                f0 + (f1 - f0) * i as f64 / n as f64,
                f0 + (f1 - f0) * (i + 1) as f64 / n as f64,
            );
            vec![(u, a + b * u), (w, a + b * w)]
        })
        .collect();
    for s in seg {
        chart.draw_series(LineSeries::new(s, BLACK.mix(0.5).stroke_width(1)))?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperLeft)
        .draw()?;
    Ok(())
}

fn axis_note(axis: Axis) -> &'static str {
    match axis {
        Axis::Contacts => "TALOS squat: soles, hands, thighs on calves, back and head",
        Axis::Levels => "TALOS standing, the same five tasks",
        Axis::Joints => "G1 29, TALOS reduced 32, G1 with hands 43",
    }
}

/// Writes `DIR/<file>.cfg` for `bench/tsid/scaling.cpp` (`scripts/bench_tsid_scaling.sh`): the
/// URDF, the initial state by joint name, and every contact TSID can pose (not the self-contacts)
/// as its URDF link and the contact frame's placement in that link (rotation row-major, then
/// translation): `contact6d LINK R t HX HY MU FMIN FMAX` or `point LINK R t NX NY NZ MU FMIN FMAX`;
/// then the torso frame of the orientation task. Configurations with more than one level or a
/// task TSID's harness does not pose (the hands' positions) are skipped. `talos_contacts_8` is
/// also written without its self-contacts, as `talos_contacts_8_env` (6 contacts).
fn tsid_cfgs(dir: &Path) {
    use wbc::program::program::{ContactModel, TaskKind};
    std::fs::create_dir_all(dir).unwrap();
    for case in CASES {
        let l = case.load();
        let p = &l.program;
        if p.levels.len() > 1
            || p.tasks
                .iter()
                .any(|t| matches!(t.kind, TaskKind::Position { .. }))
        {
            continue;
        }
        let m = &p.model;
        let text = std::fs::read_to_string(case.path()).unwrap();
        let urdf = text
            .lines()
            .find_map(|l| l.strip_prefix("urdf = \"")?.strip_suffix('"'))
            .expect("a urdf line");
        let urdf = case
            .path()
            .parent()
            .unwrap()
            .join(urdf)
            .canonicalize()
            .unwrap();
        let mut head = format!("urdf {}\nbase", urdf.display());
        for x in &l.q[..7] {
            write!(head, " {x}").unwrap();
        }
        head.push('\n');
        for k in 0..m.nj() {
            writeln!(
                head,
                "joint {} {}",
                m.joint(k).name,
                l.q[m.joint_q_index(k)]
            )
            .unwrap();
        }
        let torso = p
            .tasks
            .iter()
            .find(|t| t.name == "torso")
            .and_then(|t| match t.kind {
                TaskKind::Orientation { frame } => Some(m.frames[frame].name.clone()),
                _ => None,
            })
            .expect("a torso orientation task");
        writeln!(head, "torso {torso}").unwrap();
        let mut lines = Vec::new();
        for c in &p.contacts {
            let f = &m.frames[c.frame];
            let body = &m.bodies[f.body].name;
            let link = &m.frames[m.frame_index(body).unwrap()];
            let x = link.placement.inverse().compose(&f.placement);
            let mut line = String::new();
            let kind = match c.model {
                ContactModel::WrenchCone { .. } => "contact6d",
                ContactModel::Point => "point",
                ContactModel::FourForces { .. } => panic!("{}: four forces", case.file),
            };
            write!(line, "{kind} {body}").unwrap();
            for i in 0..3 {
                for j in 0..3 {
                    write!(line, " {}", x.rot[(i, j)]).unwrap();
                }
            }
            for i in 0..3 {
                write!(line, " {}", x.trans[i]).unwrap();
            }
            match c.model {
                ContactModel::WrenchCone { half_size } => {
                    write!(line, " {} {}", half_size[0], half_size[1]).unwrap()
                }
                _ => {
                    let n = c.normal.unwrap_or(wbc::program::spatial::V3::z());
                    write!(line, " {} {} {}", n.x, n.y, n.z).unwrap()
                }
            }
            writeln!(line, " {} {} {}", c.mu, c.fmin, c.fmax.min(1e9)).unwrap();
            lines.push((c.other_frame.is_some(), line));
        }
        let write = |name: &str| {
            let mut out = head.clone();
            for (_, line) in lines.iter().filter(|(between, _)| !between) {
                out.push_str(line);
            }
            std::fs::write(dir.join(format!("{name}.cfg")), out).unwrap();
            eprintln!("wrote {}", dir.join(format!("{name}.cfg")).display());
        };
        if !lines.iter().any(|(between, _)| *between) {
            write(case.file);
        } else if case.file == "talos_contacts_8" {
            write("talos_contacts_8_env");
        }
    }
}

fn main() {
    if let Ok(only) = std::env::var("WBC_SCALING_ONLY") {
        let case = *CASES
            .iter()
            .find(|c| c.file == only)
            .unwrap_or_else(|| panic!("no configuration {only}"));
        let n: usize = std::env::var("WBC_TICKS")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(2000);
        let mut b = Bench::new(case);
        b.run(20, false);
        measured_ticks(&mut b, n);
        return;
    }
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.iter().any(|a| a == "--list") {
        for c in CASES {
            println!("{},{},{}", c.axis.name(), c.file, c.x);
        }
        return;
    }
    let value = |flag: &str| {
        args.iter().position(|a| a == flag).map(|i| {
            args.get(i + 1)
                .cloned()
                .unwrap_or_else(|| panic!("{flag} needs a value"))
        })
    };
    let parse = |flag: &str, default: usize| value(flag).map_or(default, |s| s.parse().unwrap());
    let dir = PathBuf::from(
        value("--plot")
            .or_else(|| value("--out"))
            .unwrap_or_else(|| "out/scaling".into()),
    );
    if let Some(dir) = value("--tsid-cfg") {
        tsid_cfgs(Path::new(&dir));
        return;
    }
    let plot_only = value("--plot").is_some();
    if !plot_only {
        measure(&dir, parse("--rounds", 40), parse("--block", 250));
    }
    let ticks = Table::read(&dir.join("ticks.csv")).expect("ticks.csv");
    // A measuring run's figures hold its times only: an instructions.csv in DIR is an earlier
    // run's until scripts/bench_scaling.sh rewrites it and calls `--plot`.
    let instr = plot_only
        .then(|| Table::read(&dir.join("instructions.csv")))
        .flatten();
    print_fits(&ticks, instr.as_ref());
    plot(&dir, &ticks, instr.as_ref()).expect("plots");
    if let Some(tsid) = plot_only
        .then(|| Table::read(&dir.join("tsid.csv")))
        .flatten()
    {
        plot_tsid(&dir, &ticks, &tsid).expect("the TSID figure");
    }
}
