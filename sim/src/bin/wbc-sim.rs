//! `wbc-sim`: closed-loop validation of wbc controllers in MuJoCo.
//!
//! ```text
//! wbc-sim run <scenario.toml>... [--out DIR] [--short] [--save-xml]
//! wbc-sim write-plant <talos|g1> <spec.toml> <out.xml>
//! ```
//!
//! Each scenario prints its metrics table and pass criteria and writes `samples.csv`,
//! `metrics.md` and SVG plots into `DIR/<scenario name>/` (default `out/sim`). A scenario with a
//! `[push_search]` runs a bisection of the push force per direction instead and prints the largest
//! impulse survived. With several scenarios a side-by-side table follows. The exit code is 1 when
//! a pass criterion fails, 2 on a usage or setup error.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use wbc_sim::endurance;
use wbc_sim::joint_load;
use wbc_sim::metrics::{self, Metrics};
use wbc_sim::nontwin;
use wbc_sim::push::{search_all, PushResult};
use wbc_sim::report;
use wbc_sim::robustness;
use wbc_sim::run::run;
use wbc_sim::scenario::{self, Scenario};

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

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Run {
            scenarios,
            out,
            short,
            save_xml,
        } => run_all(&scenarios, &out, short, save_xml),
        Command::WritePlant { robot, spec, out } => write_plant(&robot, &spec, &out),
        Command::Robust {
            scenarios,
            bisect,
            monte_carlo,
            jobs,
            short,
            out,
        } => robust(&scenarios, &bisect, monte_carlo, jobs, short, &out),
    }
}

fn robust(
    paths: &[PathBuf],
    bisect: &[String],
    n: usize,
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
        let scenario = match Scenario::load(path) {
            Ok(s) if short => s.shortened(),
            Ok(s) => s,
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::from(2);
            }
        };
        let program = match scenario.build_program() {
            Ok(p) => p,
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
            let batch = robustness::monte_carlo(&scenario, &program, &level, n, jobs);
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

fn run_all(paths: &[PathBuf], out: &Path, short: bool, save_xml: bool) -> ExitCode {
    let mut all_pass = true;
    let mut rows: Vec<(String, Metrics)> = Vec::new();
    let mut loads: Vec<(String, joint_load::JointLoad)> = Vec::new();
    for path in paths {
        let scenario = match Scenario::load(path) {
            Ok(s) => s,
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::from(2);
            }
        };
        let mut scenario = if short {
            scenario.shortened()
        } else {
            scenario
        };
        let dir = out.join(&scenario.name);
        if save_xml {
            if let Err(e) = std::fs::create_dir_all(&dir) {
                eprintln!("error: {}: {e}", dir.display());
                return ExitCode::from(2);
            }
            scenario.sim.save_xml = Some(dir.join("model.xml"));
        }
        let program = match scenario.build_program() {
            Ok(p) => p,
            Err(e) => {
                eprintln!("error: {}: {e}", path.display());
                return ExitCode::from(2);
            }
        };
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
        let rec = match run(&scenario, &program) {
            Ok(r) => r,
            Err(e) => {
                eprintln!("error: {}: {e}", path.display());
                return ExitCode::from(2);
            }
        };
        let m = metrics::compute(&rec);
        let table = metrics::table(&rec, &m);
        print!("{table}");
        for n in &rec.plant_notes {
            println!("plant {n}");
        }
        for n in &rec.sole_notes {
            println!("sole {n}");
        }
        for (t, f) in rec.failures.iter().take(3) {
            println!("failure at {t:.3} s: {f}");
        }
        let landings = metrics::landing_table(&rec);
        if !landings.is_empty() {
            print!("\n{landings}");
        }
        let heat = m.thermal.as_ref().map(endurance::table).unwrap_or_default();
        if !heat.is_empty() {
            print!("\n{heat}");
        }
        let checks = metrics::check(&m, &scenario.criteria);
        let mut text = table.clone();
        if let Some(spec) = &scenario.joint_load {
            let normals: Vec<Option<[f64; 3]>> = program
                .contacts
                .iter()
                .map(|c| c.normal.map(|n| [n.x, n.y, n.z]))
                .collect();
            let l = joint_load::compute(&rec, spec, &normals);
            let t = joint_load::table(&l);
            print!("{t}");
            text.push_str(&t);
            loads.push((scenario.name.clone(), l));
        }
        if !landings.is_empty() {
            text.push('\n');
            text.push_str(&landings);
        }
        if !heat.is_empty() {
            text.push('\n');
            text.push_str(&heat);
        }
        text.push_str("\n| criterion | value | bound | pass |\n|---|---|---|---|\n");
        for c in &checks {
            text.push_str(&format!(
                "| {} | {} | {} | {} |\n",
                c.name,
                c.value,
                c.bound,
                if c.pass { "yes" } else { "**NO**" }
            ));
            all_pass &= c.pass;
        }
        println!("\n| criterion | value | bound | pass |\n|---|---|---|---|");
        for c in &checks {
            println!(
                "| {} | {} | {} | {} |",
                c.name,
                c.value,
                c.bound,
                if c.pass { "yes" } else { "**NO**" }
            );
        }
        match report::write_all(&rec, &m, &text, &dir) {
            Ok(files) => println!("\nwrote {} files to {}", files.len(), dir.display()),
            Err(e) => {
                eprintln!("error: writing {}: {e}", dir.display());
                return ExitCode::from(2);
            }
        }
        let after = rec.handover.as_ref().map(|(t, summary)| {
            let ma = metrics::compute_after(&rec, *t);
            println!(
                "\nafter the handover at {t:.3} s to {summary}:\n\n{}",
                metrics::table(&rec, &ma)
            );
            (format!("{} after {t:.1} s ({summary})", scenario.name), ma)
        });
        rows.push((format!("{} ({})", scenario.name, rec.program), m));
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
