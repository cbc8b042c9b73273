//! `wbc-sim`: closed-loop validation of wbc controllers in MuJoCo.
//!
//! ```text
//! wbc-sim run <scenario.toml>... [--out DIR] [--short] [--save-xml] [--video [--video-size WxH]
//!             [--video-fps N] [--video-camera track|fixed] [--video-view AZ,EL,DIST]
//!             [--no-overlays] [--loops webp,gif] [--loop-width PX] [--loop-fps N]] [--viewer]
//! wbc-sim report <run folder>... [--out FILE]
//! wbc-sim write-plant <talos|g1> <spec.toml> <out.xml>
//! wbc-sim export-qp <scenario.toml> --from SECONDS [--ticks N] [--out FILE]
//! ```
//!
//! Each scenario prints its metrics table and pass criteria and writes `samples.csv`,
//! `metrics.md`, SVG plots, copies of its scenario and task files and the self-contained page
//! `report.html` into `DIR/<scenario name>/` (default `out/sim`); `--video` adds `video.mp4`
//! (and the loops asked for), shown on the page; `--viewer` (feature `viewer`) opens MuJoCo's
//! interactive viewer instead. `report` puts several run folders side by side on one page. A scenario with a
//! `[push_search]` runs a bisection of the push force per direction instead and prints the largest
//! impulse survived. With several scenarios a side-by-side table follows. The exit code is 1 when
//! a pass criterion fails, 2 on a usage or setup error. `export-qp` runs a scenario in closed loop
//! and writes the level QPs of a window of ticks with the controller's solutions as JSON
//! (`wbc_sim::qp_export`, for `bench/solvers/`).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use wbc_sim::endurance;
use wbc_sim::joint_load;
use wbc_sim::metrics::{self, Metrics};
use wbc_sim::nontwin;
use wbc_sim::outcome::{self, Outcome};
use wbc_sim::page;
use wbc_sim::push::{search_all, PushResult};
use wbc_sim::qp_export;
use wbc_sim::robustness;
use wbc_sim::run::{run, run_observed};
use wbc_sim::scenario::{self, Scenario};
use wbc_sim::video::encode::Loop;
use wbc_sim::video::{self, CameraMode, VideoOptions, VideoRecorder};

#[derive(Parser)]
#[command(
    name = "wbc-sim",
    about = "Closed-loop validation of wbc controllers in MuJoCo"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Runs scenarios: metrics table, CSV, plots; non-zero exit when a criterion fails.
    Run {
        /// Scenario files (TOML).
        #[arg(required = true)]
        scenarios: Vec<PathBuf>,
        /// Output folder (one sub-folder per scenario).
        #[arg(long, default_value = "out/sim")]
        out: PathBuf,
        /// Shortened run (≈ 3 s simulated, the scenario's `[short]`), for CI.
        #[arg(long)]
        short: bool,
        /// Also write the MuJoCo model as MJCF (`model.xml`).
        #[arg(long)]
        save_xml: bool,
        #[command(flatten)]
        video: VideoArgs,
        /// Open MuJoCo's interactive viewer and run in real time (needs a display and the
        /// `viewer` feature: `cargo run -p wbc-sim --features viewer ...`).
        #[arg(long)]
        viewer: bool,
        /// Viewer: start at this fraction of real time (slow motion below 1).
        #[arg(long, default_value_t = 1.0)]
        viewer_speed: f64,
        /// Run on the plant and sensors that `robust --monte-carlo` draws from this seed (the
        /// realistic level), with every output of a run: a failed seed of a batch, replayed.
        /// The run folder is `<scenario name>_seed<SEED>`.
        #[arg(long)]
        draw: Option<u64>,
    },
    /// One page with several runs side by side (their folders, as `run` wrote them): videos,
    /// every metric in one table, pass criteria, plots, scenario and task files.
    Report {
        /// Run folders (`DIR/<scenario name>` of `wbc-sim run`).
        #[arg(required = true)]
        runs: Vec<PathBuf>,
        /// The page to write.
        #[arg(long, default_value = "out/report.html")]
        out: PathBuf,
    },
    /// Robustness studies of scenarios (docs/robustness.md): the largest level of each factor
    /// alone survived (bisection), and a Monte-Carlo batch over plants drawn at the realistic
    /// level, in parallel; writes `robustness.md` to the output folder.
    Robust {
        /// Scenario files (TOML).
        #[arg(required = true)]
        scenarios: Vec<PathBuf>,
        /// Factors to bisect (`mass_error`, `com_offset`, `delay`, `gyro_noise`, `accel_noise`,
        /// `encoder_bits`, `friction`, `push_impulse`); `all` for every one; none: no bisection.
        #[arg(long, value_delimiter = ',')]
        bisect: Vec<String>,
        /// Runs of the Monte-Carlo batch (0: none).
        #[arg(long, default_value_t = 0)]
        monte_carlo: usize,
        /// The batch's first seed (its plants are drawn from seeds `first..first + N`): a batch
        /// on other seeds than a file was tuned on validates it.
        #[arg(long, default_value_t = 0)]
        first_seed: u64,
        /// Threads (default: the machine's cores).
        #[arg(long)]
        jobs: Option<usize>,
        /// The scenarios' `[short]` variants.
        #[arg(long)]
        short: bool,
        /// Output folder.
        #[arg(long, default_value = "out/robust")]
        out: PathBuf,
    },
    /// Runs a scenario in closed loop and writes the QPs the controller solved in a window of
    /// consecutive ticks (every priority level, condensed as the dense backend solves them),
    /// with its solutions and iterations, as JSON (format: `wbc_sim::qp_export`).
    ExportQp {
        /// Scenario file (TOML); its task file must use the dense backend.
        scenario: PathBuf,
        /// Start of the window (simulated seconds).
        #[arg(long)]
        from: f64,
        /// Ticks in the window.
        #[arg(long, default_value_t = 200)]
        ticks: usize,
        /// The JSON file to write.
        #[arg(long, default_value = "out/qp/export.json")]
        out: PathBuf,
    },
    /// Writes a non-twin MJCF plant of a task file's robot (the files of `examples/plants/`;
    /// their differences are listed at the top of each).
    WritePlant {
        /// Which differences: `talos` or `g1`; `talos-twin`, `g1-twin`: none (a check of the
        /// writer); `talos-full-soles`, `g1-full-soles`: all but the smaller soles (a diagnostic).
        robot: String,
        /// The task file whose robot (and sole rectangles) the plant is built from.
        spec: PathBuf,
        /// The MJCF file to write.
        out: PathBuf,
    },
}

/// `--video` and its settings.
#[derive(clap::Args)]
struct VideoArgs {
    /// Render the run offscreen (MuJoCo's renderer, EGL; software rendering through Mesa
    /// without a GPU) into `video.mp4` (H.264, ffmpeg), with the overlays.
    #[arg(long)]
    video: bool,
    /// Frame size.
    #[arg(long, default_value = "960x540", value_parser = parse_size)]
    video_size: (u32, u32),
    /// Frames per second (the video plays in real time).
    #[arg(long, default_value_t = 30.0)]
    video_fps: f64,
    /// `track`: the camera follows the robot; `fixed`: it stays aimed at the start.
    #[arg(long, default_value = "track")]
    video_camera: String,
    /// Camera azimuth and elevation (deg) and distance (in CoM heights).
    #[arg(long, default_value = "150,-15,3.5", value_parser = parse_view)]
    video_view: (f64, f64, f64),
    /// Opacity of the robot (1: opaque; below, the CoM and the force arrows inside the legs
    /// show through).
    #[arg(long, default_value_t = 0.7)]
    robot_alpha: f32,
    /// No overlays (forces, CoM, ZMP, support polygon, footsteps, text).
    #[arg(long)]
    no_overlays: bool,
    /// Loops made from the MP4 (`webp`, `gif`), for READMEs.
    #[arg(long, value_delimiter = ',')]
    loops: Vec<String>,
    /// Width of the loops (pixels).
    #[arg(long, default_value_t = 480)]
    loop_width: u32,
    /// Frame rate of the loops.
    #[arg(long, default_value_t = 15.0)]
    loop_fps: f64,
}

fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("`{s}`: WIDTHxHEIGHT, e.g. 960x540"))?;
    let n = |v: &str| {
        v.trim()
            .parse::<u32>()
            .map_err(|_| format!("`{s}`: WIDTHxHEIGHT in pixels, e.g. 960x540"))
    };
    Ok((n(w)?, n(h)?))
}

fn parse_view(s: &str) -> Result<(f64, f64, f64), String> {
    let v: Vec<f64> = s
        .split(',')
        .map(|x| x.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| format!("`{s}`: AZIMUTH,ELEVATION,DISTANCE, e.g. 150,-15,3.2"))?;
    match v[..] {
        [a, e, d] if d > 0.0 => Ok((a, e, d)),
        _ => Err(format!(
            "`{s}`: AZIMUTH,ELEVATION (deg),DISTANCE (CoM heights, > 0)"
        )),
    }
}

impl VideoArgs {
    /// The recorder's options for a run folder; `None` without `--video`.
    fn options(&self, dir: &Path) -> Result<Option<VideoOptions>, String> {
        if !self.video {
            return Ok(None);
        }
        let camera = match self.video_camera.as_str() {
            "track" => CameraMode::Track,
            "fixed" => CameraMode::Fixed,
            other => return Err(format!("--video-camera `{other}`: `track` or `fixed`")),
        };
        let loops = self
            .loops
            .iter()
            .map(|l| match l.as_str() {
                "webp" => Ok((Loop::Webp, self.loop_width, self.loop_fps)),
                "gif" => Ok((Loop::Gif, self.loop_width, self.loop_fps)),
                other => Err(format!("--loops `{other}`: `webp` or `gif`")),
            })
            .collect::<Result<_, _>>()?;
        let (azimuth, elevation, distance) = self.video_view;
        Ok(Some(VideoOptions {
            width: self.video_size.0,
            height: self.video_size.1,
            fps: self.video_fps,
            camera,
            azimuth,
            elevation,
            distance,
            overlays: !self.no_overlays,
            mp4: Some(video::video_path(dir)),
            loops,
            keep_frames: false,
            robot_alpha: self.robot_alpha,
        }))
    }
}

/// How a run is watched.
struct Watch<'a> {
    video: &'a VideoArgs,
    viewer: Option<f64>,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Run {
            scenarios,
            out,
            short,
            save_xml,
            video,
            viewer,
            viewer_speed,
            draw,
        } => {
            if viewer && video.video {
                eprintln!("error: --viewer and --video: one at a time");
                return ExitCode::from(2);
            }
            let watch = Watch {
                video: &video,
                viewer: viewer.then_some(viewer_speed),
            };
            run_all(&scenarios, &out, short, save_xml, draw, &watch)
        }
        Command::Report { runs, out } => match page::write_comparison(&runs, &out) {
            Ok(()) => {
                println!("wrote {}", out.display());
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::from(2)
            }
        },
        Command::WritePlant { robot, spec, out } => write_plant(&robot, &spec, &out),
        Command::ExportQp {
            scenario,
            from,
            ticks,
            out,
        } => export_qp(&scenario, from, ticks, &out),
        Command::Robust {
            scenarios,
            bisect,
            monte_carlo,
            first_seed,
            jobs,
            short,
            out,
        } => robust(
            &scenarios,
            &bisect,
            (first_seed, monte_carlo),
            jobs,
            short,
            &out,
        ),
    }
}

fn robust(
    paths: &[PathBuf],
    bisect: &[String],
    (first_seed, n): (u64, usize),
    jobs: Option<usize>,
    short: bool,
    out: &Path,
) -> ExitCode {
    let factors: Vec<robustness::Factor> = if bisect.iter().any(|b| b == "all") {
        robustness::Factor::ALL.to_vec()
    } else {
        let mut v = Vec::new();
        for b in bisect {
            match robustness::Factor::parse(b) {
                Some(f) => v.push(f),
                None => {
                    let names: Vec<&str> =
                        robustness::Factor::ALL.iter().map(|f| f.name()).collect();
                    eprintln!(
                        "error: --bisect `{b}`: one of {}, or `all`",
                        names.join(", ")
                    );
                    return ExitCode::from(2);
                }
            }
        }
        v
    };
    let jobs = jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let level = robustness::RealisticLevel::default();
    let mut page = String::from("# Robustness\n\n");
    for path in paths {
        let (scenario, program) = match load_with_program(path, short) {
            Ok(l) => l,
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::from(2);
            }
        };
        if !factors.is_empty() {
            let start = std::time::Instant::now();
            // One thread per factor, at most `jobs` at a time.
            let mut rows = Vec::new();
            for chunk in factors.chunks(jobs) {
                let results: Vec<_> = std::thread::scope(|scope| {
                    let handles: Vec<_> = chunk
                        .iter()
                        .map(|&f| {
                            let (s, p) = (&scenario, &program);
                            scope.spawn(move || robustness::bisect(s, p, f))
                        })
                        .collect();
                    handles.into_iter().map(|h| h.join()).collect()
                });
                for r in results {
                    match r {
                        Ok(Ok(t)) => {
                            eprintln!(
                                "{}: {} tolerated {}",
                                scenario.name,
                                t.factor.name(),
                                t.factor.format(t.tolerated)
                            );
                            rows.push(t)
                        }
                        Ok(Err(e)) => {
                            eprintln!("error: {}: {e}", scenario.name);
                            return ExitCode::from(2);
                        }
                        Err(_) => {
                            eprintln!("error: {}: a bisection thread panicked", scenario.name);
                            return ExitCode::from(2);
                        }
                    }
                }
            }
            let table = robustness::tolerance_table(&scenario.name, &rows);
            println!("{table}");
            page.push_str(&table);
            page.push_str(&format!(
                "\n{} runs, {:.1} s wall on {jobs} thread(s).\n\n",
                rows.iter().map(|r| r.trials).sum::<usize>(),
                start.elapsed().as_secs_f64()
            ));
        }
        if n > 0 {
            let batch = robustness::monte_carlo(&scenario, &program, &level, (first_seed, n), jobs);
            let summary = robustness::batch_summary(&scenario.name, &level, &batch);
            println!("{summary}");
            page.push_str(&summary);
            page.push('\n');
        }
    }
    if let Err(e) =
        std::fs::create_dir_all(out).and_then(|_| std::fs::write(out.join("robustness.md"), &page))
    {
        eprintln!("error: {}: {e}", out.display());
        return ExitCode::from(2);
    }
    println!("wrote {}", out.join("robustness.md").display());
    ExitCode::SUCCESS
}

fn export_qp(path: &Path, from: f64, ticks: usize, out: &Path) -> ExitCode {
    let (scenario, program) = match load_with_program(path, false) {
        Ok(l) => l,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    if !(from >= 0.0 && from < scenario.duration) {
        eprintln!(
            "error: --from {from}: within the scenario's duration (0 to {} s)",
            scenario.duration
        );
        return ExitCode::from(2);
    }
    let from_tick = (from / program.dt).round() as usize;
    let start = std::time::Instant::now();
    let export = match qp_export::export(&scenario, &program, from_tick, ticks) {
        Ok(e) => e,
        Err(e) => {
            eprintln!("error: {}: {e}", scenario.name);
            return ExitCode::from(2);
        }
    };
    if let Err(e) = qp_export::write(&export, out) {
        eprintln!("error: writing {}: {e}", out.display());
        return ExitCode::from(2);
    }
    let worst = export.qps.iter().fold(0.0f64, |m, q| m.max(q.replay_diff));
    println!(
        "wrote {}: {} QPs ({} ticks from t = {:.3} s, {} levels, {} failed ticks; replay vs controller max |Δx| = {worst:e}) in {:.1} s",
        out.display(),
        export.qps.len(),
        export.ticks,
        from_tick as f64 * program.dt,
        export.levels,
        export.failed_ticks,
        start.elapsed().as_secs_f64()
    );
    ExitCode::SUCCESS
}

/// The scenario of `path` (its `[short]` variant with `short`) and its compiled program; the
/// error as `wbc-sim` prints it.
fn load_with_program(
    path: &Path,
    short: bool,
) -> Result<(Scenario, wbc_runtime::program::Program), String> {
    let s = Scenario::load(path).map_err(|e| e.to_string())?;
    let s = if short { s.shortened() } else { s };
    let p = s
        .build_program()
        .map_err(|e| format!("{}: {e}", path.display()))?;
    Ok((s, p))
}

fn write_plant(robot: &str, spec: &Path, out: &Path) -> ExitCode {
    let d = match robot {
        "talos" => nontwin::Differences::talos(),
        "g1" => nontwin::Differences::g1(),
        "talos-twin" => nontwin::Differences::talos().twin(),
        "g1-twin" => nontwin::Differences::g1().twin(),
        "talos-full-soles" => nontwin::Differences::talos().full_soles(),
        "g1-full-soles" => nontwin::Differences::g1().full_soles(),
        other => {
            eprintln!("error: robot `{other}`: `talos` or `g1`");
            return ExitCode::from(2);
        }
    };
    let program = match scenario::compile_spec(spec) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let source = spec.to_string_lossy().replace('\\', "/");
    let text = nontwin::write_plant(&program, &d, &source);
    match std::fs::write(out, text) {
        Ok(()) => {
            println!("wrote {}", out.display());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: writing {}: {e}", out.display());
            ExitCode::from(2)
        }
    }
}

/// Runs `scenario`, watched as `watch` asks; prints what the video cost.
fn run_watched(
    scenario: &mut Scenario,
    program: &wbc_runtime::program::Program,
    dir: &Path,
    watch: &Watch,
) -> Result<wbc_sim::run::Recording, String> {
    let pushes = scenario.push.clone();
    if let Some(options) = watch.video.options(dir)? {
        scenario.sim.visual = true;
        let mut recorder = VideoRecorder::new(options)?;
        let rec = run_observed(scenario, program, &pushes, Some(&mut recorder))
            .map_err(|e| e.to_string())?;
        let r = recorder.report();
        let o = watch.video;
        println!(
            "video: {} frames {}x{} at {} fps, render {:.1} ms/frame (scene {:.1}, read-back {:.1}; {}), ffmpeg pipe {:.1} ms/frame",
            r.frames,
            o.video_size.0,
            o.video_size.1,
            o.video_fps,
            r.ms_per_frame(),
            1e3 * r.update / r.frames.max(1) as f64,
            1e3 * r.readback / r.frames.max(1) as f64,
            r.device,
            1e3 * r.encode / r.frames.max(1) as f64
        );
        for f in &r.files {
            let kb = std::fs::metadata(f).map_or(0, |m| m.len()) / 1024;
            println!("wrote {} ({kb} KiB)", f.display());
        }
        return Ok(rec);
    }
    if let Some(speed) = watch.viewer {
        scenario.sim.visual = true;
        return view(scenario, program, &pushes, speed);
    }
    run(scenario, program).map_err(|e| e.to_string())
}

#[cfg(feature = "viewer")]
fn view(
    scenario: &Scenario,
    program: &wbc_runtime::program::Program,
    pushes: &[wbc_sim::scenario::Push],
    speed: f64,
) -> Result<wbc_sim::run::Recording, String> {
    let mut viewer = wbc_sim::viewer::LiveViewer::new(speed)?;
    run_observed(scenario, program, pushes, Some(&mut viewer)).map_err(|e| e.to_string())
}

#[cfg(not(feature = "viewer"))]
fn view(
    _: &Scenario,
    _: &wbc_runtime::program::Program,
    _: &[wbc_sim::scenario::Push],
    _: f64,
) -> Result<wbc_sim::run::Recording, String> {
    Err(
        "--viewer: this wbc-sim was built without the `viewer` feature; build it with \
         `cargo run --release -p wbc-sim --features viewer -- run SCENARIO --viewer` \
         (or render offscreen with --video)"
            .into(),
    )
}

fn run_all(
    paths: &[PathBuf],
    out: &Path,
    short: bool,
    save_xml: bool,
    draw: Option<u64>,
    watch: &Watch,
) -> ExitCode {
    let mut all_pass = true;
    let mut rows: Vec<(String, Metrics)> = Vec::new();
    let mut loads: Vec<(String, joint_load::JointLoad)> = Vec::new();
    for path in paths {
        let (mut scenario, program) = match load_with_program(path, short) {
            Ok(l) => l,
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::from(2);
            }
        };
        if let Some(seed) = draw {
            // A drawn plant and sensors; the task file, and so the program, stay.
            scenario = robustness::RealisticLevel::default().draw(&scenario, &program, seed);
            scenario.name = format!("{}_seed{seed}", scenario.name);
        }
        let dir = out.join(&scenario.name);
        if save_xml {
            if let Err(e) = std::fs::create_dir_all(&dir) {
                eprintln!("error: {}: {e}", dir.display());
                return ExitCode::from(2);
            }
            scenario.sim.save_xml = Some(dir.join("model.xml"));
        }
        println!(
            "\n## {} — {}\n\nscenario {}{}; program {}\n",
            scenario.name,
            scenario.description,
            path.display(),
            if short { " (--short)" } else { "" },
            scenario.program_source()
        );
        if scenario.push_search.is_some() {
            match search_all(&scenario, &program) {
                Ok(results) => {
                    print!("{}", push_table(&scenario, &results));
                    let _ = std::fs::create_dir_all(&dir);
                    let _ = std::fs::write(dir.join("metrics.md"), push_table(&scenario, &results));
                }
                Err(e) => {
                    eprintln!("error: {e}");
                    return ExitCode::from(2);
                }
            }
            continue;
        }
        // A stale video of an earlier run must not end up on this run's page.
        let _ = std::fs::remove_file(video::video_path(&dir));
        let rec = match run_watched(&mut scenario, &program, &dir, watch) {
            Ok(r) => r,
            Err(e) => {
                eprintln!("error: {}: {e}", path.display());
                return ExitCode::from(2);
            }
        };
        let outcome = Outcome::of(rec, &scenario, &program);
        let (rec, m) = (&outcome.recording, &outcome.metrics);
        print!("{}", metrics::table(rec, m));
        for n in &rec.plant_notes {
            println!("plant {n}");
        }
        for n in &rec.sole_notes {
            println!("sole {n}");
        }
        for (t, f) in rec.failures.iter().take(3) {
            println!("failure at {t:.3} s: {f}");
        }
        if rec.failures.len() > 3 {
            // The rest by cause (the message less its amount), with the first time of each.
            let mut causes: Vec<(&str, usize, f64)> = Vec::new();
            for (t, f) in &rec.failures {
                let cause = f.split(" by ").next().unwrap_or(f);
                match causes.iter_mut().find(|c| c.0 == cause) {
                    Some(c) => c.1 += 1,
                    None => causes.push((cause, 1, *t)),
                }
            }
            causes.sort_by_key(|c| std::cmp::Reverse(c.1));
            println!(
                "failures by cause (of the first {} kept):",
                rec.failures.len()
            );
            for (cause, count, t) in causes.iter().take(8) {
                println!("  {count} × {cause} (first at {t:.3} s)");
            }
        }
        let landings = metrics::landing_table(rec);
        if !landings.is_empty() {
            print!("\n{landings}");
        }
        let heat = m.thermal.as_ref().map(endurance::table).unwrap_or_default();
        if !heat.is_empty() {
            print!("\n{heat}");
        }
        if let Some(l) = &outcome.joint_load {
            print!("{}", joint_load::table(l));
            loads.push((scenario.name.clone(), l.clone()));
        }
        all_pass &= outcome.passed();
        println!("\n{}", outcome::criteria_table(&outcome.checks).trim_end());
        match outcome.write(path, &scenario, &dir) {
            Ok(files) => println!(
                "\nwrote {} files to {}\nwrote {}",
                files.len() - 1,
                dir.display(),
                dir.join(page::PAGE).display()
            ),
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::from(2);
            }
        }
        let after = rec.handover.as_ref().map(|(t, summary)| {
            let ma = metrics::compute_after(rec, *t);
            println!(
                "\nafter the handover at {t:.3} s to {summary}:\n\n{}",
                metrics::table(rec, &ma)
            );
            (format!("{} after {t:.1} s ({summary})", scenario.name), ma)
        });
        rows.push((format!("{} ({})", scenario.name, rec.program), m.clone()));
        rows.extend(after);
    }
    if rows.len() > 1 {
        println!("\n## side by side\n\n{}", metrics::comparison(&rows));
        println!(
            "\n## contacts and motors: planned vs measured\n\n{}",
            metrics::constraint_comparison(&rows)
        );
        if rows.iter().any(|r| r.1.table.is_some()) {
            println!(
                "\n## hands on the table\n\n{}",
                metrics::table_comparison(&rows)
            );
        }
        let heats: Vec<(String, &endurance::ThermalSummary)> = rows
            .iter()
            .filter_map(|(n, m)| m.thermal.as_ref().map(|t| (n.clone(), t)))
            .collect();
        if !heats.is_empty() {
            println!(
                "\n## motor temperatures (simulator thermal model)\n\n{}",
                endurance::comparison(&heats)
            );
        }
    }
    if loads.len() > 1 {
        println!(
            "\n## joint load side by side\n\n{}",
            joint_load::comparison(&loads)
        );
    }
    if all_pass {
        ExitCode::SUCCESS
    } else {
        println!("\nsome pass criteria FAILED");
        ExitCode::from(1)
    }
}

fn push_table(s: &Scenario, results: &[PushResult]) -> String {
    let ps = s.push_search.as_ref().expect("push search");
    let mut t = format!(
        "push on `{}` for {} s at t = {} s; survived = no fall until {} s\n\n| direction | max force survived | max impulse survived | smallest force that fell | trials |\n|---|---|---|---|---|\n",
        ps.body.as_deref().unwrap_or("root"),
        ps.duration,
        ps.start,
        s.duration
    );
    for r in results {
        t.push_str(&format!(
            "| {} | {:.0} N | {:.1} N s | {} | {} |\n",
            r.direction,
            r.max_force,
            r.max_force * ps.duration,
            r.fail_force
                .map_or("none up to the search bound".into(), |f| format!(
                    "{f:.0} N"
                )),
            r.trials
        ));
    }
    t
}
