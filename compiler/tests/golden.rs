//! The URDF-level bad-spec corpus: every `tests/bad/NAME.toml` compiles to exactly the
//! diagnostics of `tests/bad/NAME.expected` (rendered for humans). `UPDATE_GOLDEN=1` rewrites
//! them. Line 2 of each spec, `# expect: E1xx, W1xx`, lists codes that must appear; a spec
//! expecting only warnings must compile, any other must fail.

use std::fs;
use std::path::PathBuf;
use wbc_compiler::compile_file;
use wbc_spec::SourceMap;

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

#[test]
fn bad_specs_match_golden_diagnostics() {
    let update = std::env::var_os("UPDATE_GOLDEN").is_some_and(|v| v == "1");
    let specs = corpus();
    assert!(specs.len() >= 20, "only {} bad specs", specs.len());
    let mut failures = Vec::new();
    for path in &specs {
        let text = fs::read_to_string(path).unwrap();
        let mut sources = SourceMap::new();
        let (diags, failed) = match compile_file(path, &mut sources) {
            Ok((_, w)) => (w, false),
            Err(d) => (d, true),
        };
        let out = diags.render(&sources);
        let codes: Vec<&str> = diags.iter().map(|d| d.code.as_str()).collect();
        let name = path.display();
        let want = expected_codes(&text);
        if want.is_empty() {
            failures.push(format!("{name}: no `# expect:` line"));
        }
        let warn_only = want.iter().all(|c| c.starts_with('W'));
        if failed == warn_only {
            failures.push(format!(
                "{name}: failed = {failed}, expected {}",
                !warn_only
            ));
        }
        if !codes
            .iter()
            .any(|c| c.starts_with("E1") || c.starts_with("W1"))
        {
            failures.push(format!(
                "{name}: no URDF-level (E1xx/W1xx) diagnostic: {codes:?}"
            ));
        }
        for c in &want {
            if !codes.contains(&c.as_str()) {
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
        // The JSON form carries the same diagnostics.
        let json: serde_json::Value = serde_json::from_str(&diags.render_json(&sources)).unwrap();
        assert_eq!(json.as_array().unwrap().len(), diags.len());
    }
    for e in fs::read_dir("tests/bad").unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "expected") && !p.with_extension("toml").exists() {
            failures.push(format!("{}: no matching .toml", p.display()));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

#[test]
fn every_compiler_code_is_documented_and_unique() {
    let doc = fs::read_to_string("../spec/REFERENCE.md").unwrap();
    for (i, c) in wbc_compiler::codes::ALL.iter().enumerate() {
        assert!(
            doc.lines().any(|l| l.starts_with(&format!("| `{c}` |"))),
            "code {c} not in spec/REFERENCE.md"
        );
        assert!(!wbc_compiler::codes::ALL[..i].contains(c), "code {c} twice");
    }
}
