//! `wbc-compile SPEC [-o program.json] [--explain] [--format human|json]`: checks a task spec
//! against its URDF, compiles it and proves it runs (a dry first tick of the controller at the
//! initial posture, [`wbc::check`]). Exit codes: 0 compiled (warnings allowed), 1 errors in the
//! spec, 2 unreadable input, unwritable output or bad usage.
//!
//! `wbc-compile --watch SPEC` re-checks the spec whenever its file changes, printing each
//! check's diagnostics (or `SPEC: ok`) on stdout, until interrupted (Ctrl-C: exit code 0).
//! `wbc-compile --schema` prints the JSON Schema of task files (`schema/wbc-task.schema.json`).

use clap::{Parser, ValueEnum};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;
use wbc::check::check_file;
use wbc_compiler::explain::explain;
use wbc_program::json;
use wbc_spec::SourceMap;

/// Diagnostic output format.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum Format {
    /// Rendered diagnostics on stderr.
    Human,
    /// One JSON document on stdout.
    Json,
}

/// Check a wbc task spec against its URDF, compile it into a runtime program and dry-run its
/// first tick.
#[derive(Parser, Debug)]
#[command(name = "wbc-compile", version)]
struct Args {
    /// The task spec (TOML).
    #[arg(required_unless_present = "schema")]
    spec: Option<PathBuf>,
    /// Write the compiled program as JSON to this file.
    #[arg(short, long, value_name = "FILE")]
    output: Option<PathBuf>,
    /// Print the QP layout: blocks, sizes, non-zeros, density, memory, DoF budget.
    #[arg(long)]
    explain: bool,
    /// Diagnostic format.
    #[arg(long, value_enum, default_value_t = Format::Human)]
    format: Format,
    /// Re-check the spec on every change of its file, until interrupted (Ctrl-C). Each check
    /// prints on stdout: the diagnostics then a summary, or `SPEC: ok`; with `--format json`,
    /// one JSON document per line.
    #[arg(long)]
    watch: bool,
    /// How often `--watch` reads the file, in milliseconds.
    #[arg(long, value_name = "MS", default_value_t = 200)]
    poll_ms: u64,
    /// Print the JSON Schema of task files (for TOML editors) and exit.
    #[arg(long, conflicts_with_all = ["spec", "output", "explain", "watch"])]
    schema: bool,
}

/// Set by SIGINT / SIGTERM: `--watch` finishes its poll and exits with code 0.
static STOP: AtomicBool = AtomicBool::new(false);

extern "C" fn request_stop(_signal: libc::c_int) {
    STOP.store(true, Ordering::SeqCst);
}

fn main() -> ExitCode {
    let args = Args::parse();
    if args.schema {
        return match wbc_spec::schema::json_schema() {
            Ok(s) => {
                print!("{}", wbc_spec::schema::to_file_text(&s));
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::from(2)
            }
        };
    }
    let Some(spec) = args.spec.clone() else {
        // clap requires SPEC without --schema.
        return ExitCode::from(2);
    };
    if args.watch {
        return watch(&args, &spec);
    }
    ExitCode::from(check_once(&args, &spec, false))
}

/// `--watch`: a check now, then one each time the file's bytes change (polled: editors that save
/// through a rename or a truncate are seen alike, and no watcher thread or OS API is needed for
/// one small file). A file that cannot be read is reported once per change, like any other
/// result.
fn watch(args: &Args, spec: &Path) -> ExitCode {
    let handler = request_stop as extern "C" fn(libc::c_int) as *const () as libc::sighandler_t;
    // SAFETY: the handler only stores to an atomic, which is async-signal-safe.
    unsafe {
        libc::signal(libc::SIGINT, handler);
        libc::signal(libc::SIGTERM, handler);
    }
    let poll = Duration::from_millis(args.poll_ms.max(10));
    let mut last: Option<Option<Vec<u8>>> = None;
    while !STOP.load(Ordering::SeqCst) {
        let now = std::fs::read(spec).ok();
        if last.as_ref() != Some(&now) {
            check_once(args, spec, true);
            last = Some(now);
        }
        std::thread::sleep(poll);
    }
    ExitCode::SUCCESS
}

/// One check of `spec` with its output; returns the exit code. In watch mode everything goes to
/// stdout (one stream for the reader), JSON on one line, and a clean check says `ok`.
fn check_once(args: &Args, spec: &Path, watching: bool) -> u8 {
    let mut sources = SourceMap::new();
    let result = check_file(spec, &mut sources);
    let name = spec.display().to_string();
    let (program, diags) = match result {
        Ok((p, d)) => (Some(p), d),
        Err(d) => (None, d),
    };
    let unreadable = diags.has_code(wbc_spec::codes::IO);
    let mut code = match (&program, unreadable) {
        (_, true) => 2,
        (None, false) => 1,
        (Some(_), false) => 0,
    };
    let mut write_error = None;
    if let (Some(p), Some(out)) = (&program, &args.output) {
        let written = json::to_string(p)
            .map_err(|e| e.to_string())
            .and_then(|s| std::fs::write(out, s + "\n").map_err(|e| e.to_string()));
        if let Err(e) = written {
            write_error = Some(format!("cannot write `{}`: {e}", out.display()));
            code = 2;
        }
    }
    let explained = match (&program, args.explain) {
        (Some(p), true) => Some(explain(p, &name)),
        _ => None,
    };
    match args.format {
        Format::Human if watching => {
            print!("{}", diags.render(&sources));
            match (&program, diags.is_empty()) {
                (Some(_), true) => println!("{name}: ok"),
                (Some(_), false) => println!("{name}: ok, {}", diags.summary()),
                (None, _) => println!("{name}: {}", diags.summary()),
            }
            if let Some(e) = &write_error {
                println!("error: {e}");
            }
            if let Some(x) = explained {
                print!("{x}");
            }
        }
        Format::Human => {
            if !diags.is_empty() {
                eprint!("{}", diags.render(&sources));
                eprintln!("{name}: {}", diags.summary());
            }
            if let Some(e) = &write_error {
                eprintln!("error: {e}");
            }
            if let Some(x) = explained {
                print!("{x}");
            }
        }
        Format::Json => {
            let mut doc = serde_json::json!({
                "file": name,
                "ok": program.is_some(),
                "exit_code": code,
                "errors": diags.error_count(),
                "warnings": diags.warning_count(),
                "diagnostics": diags.to_json(&sources),
            });
            if let Some(e) = write_error {
                doc["output_error"] = e.into();
            }
            if let Some(x) = explained {
                doc["explain"] = x.into();
                if let Some(p) = &program {
                    doc["layout"] = serde_json::to_value(&p.layout).unwrap_or_default();
                }
            }
            let text = if watching {
                serde_json::to_string(&doc)
            } else {
                serde_json::to_string_pretty(&doc)
            };
            println!("{}", text.unwrap_or_default());
        }
    }
    // A watcher's reader sees each check as it ends, not when the pipe's buffer fills.
    use std::io::Write as _;
    let _ = std::io::stdout().flush();
    code
}
