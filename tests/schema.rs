//! The task files against the JSON Schema with a real TOML tool: every task file of `examples/`
//! (and the tutorial's) carries Taplo's `#:schema` directive and passes `taplo check`, the
//! spec crate's good corpus passes too, and a deliberately wrong file
//! (`tests/schema/wrong_task.toml`) is rejected, by Taplo and by wbc-compile alike, at each of
//! its mistakes.
//!
//! Taplo comes from npm (`@taplo/cli`, installed into `.deps/npm`, or `WBC_NPM_DIR`, by
//! `scripts/setup.sh`); `WBC_TAPLO` names another binary.

use std::path::{Path, PathBuf};
use std::process::Command;

const SCHEMA: &str = "schema/wbc-task.schema.json";

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn taplo() -> PathBuf {
    if let Some(t) = std::env::var_os("WBC_TAPLO") {
        return PathBuf::from(t);
    }
    let npm = std::env::var_os("WBC_NPM_DIR").map_or(root().join(".deps/npm"), |d| root().join(d));
    let local = npm.join("node_modules/.bin/taplo");
    assert!(
        local.exists(),
        "{} is missing: run scripts/setup.sh (it installs @taplo/cli from npm), or set WBC_TAPLO",
        local.display()
    );
    local
}

/// `taplo check` on `files` (relative to the repository); `(success, output)`.
fn taplo_check(extra: &[&str], files: &[PathBuf]) -> (bool, String) {
    let out = Command::new(taplo())
        .current_dir(root())
        .args(["check", "--no-auto-config", "--colors", "never"])
        .args(extra)
        .args(files)
        .env("RUST_LOG", "warn")
        .output()
        .expect("run taplo");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    (out.status.success(), text)
}

fn toml_files(dir: &str) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(root().join(dir))
        .unwrap()
        .map(|e| PathBuf::from(dir).join(e.unwrap().file_name()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    v.sort();
    v
}

/// The task files that carry the directive: every example (with the scaling benchmark's,
/// `examples/scaling/`) and the tutorial's task file.
fn task_files() -> Vec<PathBuf> {
    let mut v = toml_files("examples");
    v.extend(toml_files("examples/scaling"));
    v.push(PathBuf::from("docs/tutorial/romeo_balance.toml"));
    v
}

#[test]
fn every_task_file_names_the_schema_on_its_first_line() {
    let schema = root().join(SCHEMA).canonicalize().unwrap();
    for f in task_files() {
        let text = std::fs::read_to_string(root().join(&f)).unwrap();
        let first = text.lines().next().unwrap_or("");
        let rel = first
            .strip_prefix("#:schema ")
            .unwrap_or_else(|| panic!("{}: first line is not `#:schema …`", f.display()));
        let target = root().join(&f).parent().unwrap().join(rel.trim());
        assert_eq!(
            target.canonicalize().ok().as_ref(),
            Some(&schema),
            "{}: `{first}` does not name {SCHEMA}",
            f.display()
        );
    }
}

#[test]
fn taplo_accepts_every_task_file() {
    let files = task_files();
    let (ok, out) = taplo_check(&[], &files);
    assert!(ok, "taplo rejected a task file:\n{out}");
    println!("taplo check: {} task files valid", files.len());
    // The spec crate's good corpus has no directive: name the schema.
    let url = format!("file://{}", root().join(SCHEMA).display());
    let good = toml_files("spec/tests/good");
    let (ok, out) = taplo_check(&["--schema", &url], &good);
    assert!(ok, "taplo rejected a good spec:\n{out}");
}

/// The mistakes of `wrong_task.toml`: line, what Taplo says there, wbc-compile's code there.
const MISTAKES: &[(usize, &str, &str)] = &[
    (8, "\"yes\" is not of type \"boolean\"", "E003"),
    (11, "\"inverse-dynamics\" is not one of", "E005"),
    (17, "'muu' was unexpected", "E002"),
    (18, "has less than 2 items", "E010"),
    (23, "-10.0 is less than the minimum of 0", "E007"),
];

/// The one-based line a diagnostic points at.
fn line_of(sources: &wbc_spec::SourceMap, d: &wbc_spec::Diagnostic) -> Option<usize> {
    let span = d.span?;
    Some(sources.get(span.file)?.line_col(span.start).0)
}

#[test]
fn a_wrong_task_file_is_rejected_by_taplo_and_wbc_compile() {
    let wrong = PathBuf::from("tests/schema/wrong_task.toml");
    let (ok, out) = taplo_check(&[], std::slice::from_ref(&wrong));
    println!("{out}");
    assert!(!ok, "taplo accepted {}", wrong.display());
    for (line, message, _) in MISTAKES {
        let at = format!("wrong_task.toml:{line}:");
        assert!(
            out.lines()
                .zip(out.lines().skip(1))
                .any(|(a, b)| a.contains(message) && b.contains(&at)),
            "taplo: no `{message}` at {at}\n{out}"
        );
    }
    // The missing `mu` too.
    assert!(out.contains("\"mu\" is a required property"), "{out}");

    let mut sources = wbc_spec::SourceMap::new();
    let diags = wbc_spec::load(root().join(&wrong), &mut sources).unwrap_err();
    println!("{}", diags.render(&sources));
    for (line, _, code) in MISTAKES {
        assert!(
            diags
                .iter()
                .any(|d| d.code == *code && line_of(&sources, d) == Some(*line)),
            "wbc-compile: no {code} at line {line}\n{}",
            diags.render(&sources)
        );
    }
}
