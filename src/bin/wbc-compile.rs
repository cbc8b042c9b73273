//! `wbc-compile SPEC [-o program.json] [--explain] [--format human|json]`: checks a task spec
//! against its URDF, compiles it and proves it runs (a dry first tick of the controller at the
//! initial posture, [`wbc::check`]). Exit codes: 0 compiled (warnings allowed), 1 errors in the
//! spec, 2 unreadable input, unwritable output or bad usage.

use clap::{Parser, ValueEnum};
use std::path::PathBuf;
use std::process::ExitCode;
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
    spec: PathBuf,
    /// Write the compiled program as JSON to this file.
    #[arg(short, long, value_name = "FILE")]
    output: Option<PathBuf>,
    /// Print the QP layout: blocks, sizes, non-zeros, density, memory, DoF budget.
    #[arg(long)]
    explain: bool,
    /// Diagnostic format.
    #[arg(long, value_enum, default_value_t = Format::Human)]
    format: Format,
}

fn main() -> ExitCode {
    let args = Args::parse();
    let mut sources = SourceMap::new();
    let result = check_file(&args.spec, &mut sources);
    let name = args.spec.display().to_string();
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
            println!("{}", serde_json::to_string_pretty(&doc).unwrap_or_default());
        }
    }
    ExitCode::from(code)
}
