//! docs/tutorial.md as written: its code blocks are the files under `docs/tutorial/` (a block
//! whose info string names a file, e.g. ```` ```toml romeo_balance.toml ````, is a piece of
//! it; the pieces of one file, in order and one blank line apart, are the whole file), the task
//! file passes `wbc-compile`, the mistake the tutorial shows gives the diagnostic it prints, and
//! the tutorial's Rust program runs its scenario (short) with every criterion holding.

use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;

#[path = "../docs/tutorial/romeo.rs"]
#[allow(dead_code)] // its `main` is the example's entry point
mod tutorial_program;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The fenced blocks of the tutorial: `(info string, content)`.
fn blocks() -> Vec<(String, String)> {
    let doc = std::fs::read_to_string(root().join("docs/tutorial.md")).unwrap();
    let mut out = Vec::new();
    let mut open: Option<(String, String)> = None;
    for line in doc.lines() {
        match (&mut open, line.strip_prefix("```")) {
            (None, Some(info)) => open = Some((info.trim().to_string(), String::new())),
            (Some(_), Some("")) => out.push(open.take().unwrap()),
            (Some((_, text)), _) => {
                text.push_str(line);
                text.push('\n');
            }
            (None, None) => {}
        }
    }
    assert!(open.is_none(), "docs/tutorial.md: an unclosed code block");
    out
}

/// The pieces of each file the tutorial writes, by file name.
fn files() -> BTreeMap<String, Vec<String>> {
    let mut files: BTreeMap<String, Vec<String>> = BTreeMap::new();
    for (info, text) in blocks() {
        if let Some(name) = info.split_whitespace().nth(1) {
            files.entry(name.to_string()).or_default().push(text);
        }
    }
    files
}

#[test]
fn the_tutorial_blocks_are_the_files() {
    let files = files();
    for name in [
        "romeo_balance.toml",
        "romeo_stand_sway.toml",
        "romeo.rs",
        "romeo.py",
    ] {
        let pieces = files
            .get(name)
            .unwrap_or_else(|| panic!("docs/tutorial.md writes no `{name}`"));
        let on_disk = std::fs::read_to_string(root().join("docs/tutorial").join(name)).unwrap();
        assert_eq!(
            pieces.join("\n"),
            on_disk,
            "docs/tutorial.md's blocks of `{name}` differ from docs/tutorial/{name}"
        );
    }
}

/// `wbc-compile SPEC ARGS…`: exit code, stdout, stderr.
fn wbc_compile(spec: &Path, args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_wbc-compile"))
        .current_dir(root())
        .arg(spec)
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// The content of the tutorial's block with this info string.
fn block(info: &str) -> String {
    blocks()
        .into_iter()
        .find(|(i, _)| i == info)
        .unwrap_or_else(|| panic!("docs/tutorial.md has no `{info}` block"))
        .1
}

#[test]
fn the_task_file_compiles_and_the_shown_mistake_is_reported_as_shown() {
    let spec = Path::new("docs/tutorial/romeo_balance.toml");
    let (code, out, err) = wbc_compile(spec, &["--explain"]);
    assert_eq!(code, 0, "{err}");
    assert!(err.is_empty(), "warnings: {err}");
    // The excerpt of `--explain` the tutorial shows: each of its lines is one of the output's.
    for line in block("text explain").lines() {
        assert!(
            out.lines().any(|l| l == line),
            "not in --explain: `{line}`\n{out}"
        );
    }

    // The tutorial's typo, `l_sol`, and the diagnostic it shows (a `text wbc-compile` block).
    let text = std::fs::read_to_string(root().join(spec)).unwrap();
    let typo = std::env::temp_dir().join(format!("wbc-tutorial-typo-{}.toml", std::process::id()));
    // The copy sits elsewhere: its URDF path must still resolve.
    let deps = root().join(".deps");
    let text = text
        .replacen("frame = \"l_sole\"", "frame = \"l_sol\"", 1)
        .replace("\"../../.deps", &format!("\"{}", deps.display()));
    std::fs::write(&typo, text).unwrap();
    let (code, _, err) = wbc_compile(&typo, &[]);
    assert_eq!(code, 1, "{err}");
    let shown = block("text wbc-compile");
    let _ = std::fs::remove_file(&typo);
    let err = err.replace(
        &typo.display().to_string(),
        "docs/tutorial/romeo_balance.toml",
    );
    assert_eq!(err, shown, "the tutorial shows another diagnostic");
}

#[test]
fn the_tutorial_program_balances_romeo() {
    // Its relative paths are from the repository root: the tests' working directory too.
    tutorial_program::run(true).unwrap_or_else(|e| panic!("{e}"));
}
