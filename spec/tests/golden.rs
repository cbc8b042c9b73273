//! The bad-spec corpus: every `tests/bad/NAME.toml` must fail with exactly the diagnostics of
//! `tests/bad/NAME.expected` (rendered for humans). Set `UPDATE_GOLDEN=1` to rewrite them.
//!
//! Each spec's second line, `# expect: E0xx, W0xx`, lists codes that must appear, so that a
//! rewritten golden file cannot silently lose the diagnostic the spec is about.

use std::fs;
use std::path::{Path, PathBuf};
use wbc_spec::{load, SourceMap};

fn corpus() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = fs::read_dir("tests/bad")
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    v.sort();
    v
}

fn expected_codes(text: &str) -> Vec<String> {
    text.lines()
        .find_map(|l| l.strip_prefix("# expect:"))
        .map(|s| s.split(',').map(|c| c.trim().to_string()).collect())
        .unwrap_or_default()
}

fn render(path: &Path) -> (String, Vec<String>, bool) {
    let mut sources = SourceMap::new();
    match load(path, &mut sources) {
        Ok((_, warnings)) => (
            warnings.render(&sources),
            warnings.iter().map(|d| d.code.clone()).collect(),
            false,
        ),
        Err(d) => (
            d.render(&sources),
            d.iter().map(|d| d.code.clone()).collect(),
            true,
        ),
    }
}

#[test]
fn bad_specs_match_golden_diagnostics() {
    let update = std::env::var_os("UPDATE_GOLDEN").is_some_and(|v| v == "1");
    let specs = corpus();
    assert!(specs.len() >= 30, "only {} bad specs", specs.len());
    let mut failures = Vec::new();
    for path in &specs {
        let text = fs::read_to_string(path).unwrap();
        let (out, codes, failed) = render(path);
        let name = path.display();
        if !failed {
            failures.push(format!("{name}: loaded without error"));
        }
        let want = expected_codes(&text);
        if want.is_empty() {
            failures.push(format!("{name}: no `# expect:` line"));
        }
        for c in &want {
            if !codes.contains(c) {
                failures.push(format!("{name}: expected code {c}, got {codes:?}"));
            }
        }
        let golden = path.with_extension("expected");
        if update {
            fs::write(&golden, &out).unwrap();
            continue;
        }
        match fs::read_to_string(&golden) {
            Ok(g) if g == out => {}
            Ok(g) => failures.push(format!(
                "{name}: diagnostics differ from {}\n--- expected\n{g}\n--- actual\n{out}",
                golden.display()
            )),
            Err(_) => failures.push(format!("{name}: missing {}", golden.display())),
        }
    }
    // No orphaned golden files.
    for e in fs::read_dir("tests/bad").unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "expected") && !p.with_extension("toml").exists() {
            failures.push(format!("{}: no matching .toml", p.display()));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

#[test]
fn json_output_for_every_bad_spec() {
    for path in corpus() {
        let mut sources = SourceMap::new();
        let diags = load(&path, &mut sources).unwrap_err();
        let json: serde_json::Value = serde_json::from_str(&diags.render_json(&sources)).unwrap();
        let arr = json.as_array().unwrap();
        assert_eq!(arr.len(), diags.len());
        for (j, d) in arr.iter().zip(diags.iter()) {
            assert_eq!(j["code"], d.code.as_str());
            assert_eq!(j["message"], d.message.as_str());
            if d.span.is_some() {
                assert_eq!(j["file"], path.display().to_string());
                assert!(j["line"].as_u64().unwrap() >= 1);
            }
        }
    }
}
