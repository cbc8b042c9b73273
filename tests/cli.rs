//! The `wbc-compile` binary: exit codes 0/1/2, `--format json` is one JSON document, `-o`
//! writes a program that reads back equal to the compiled one, `--explain` shows what each level
//! solves.

use std::process::Command;
use wbc::check::check_file;
use wbc_program::json;
use wbc_spec::SourceMap;

fn run(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_wbc-compile"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn exit_codes() {
    let (code, out, _) = run(&["examples/talos_balance.toml", "--explain"]);
    assert_eq!(code, 0);
    assert!(out.contains("DoF budget") && out.contains("contact:left_foot"));
    assert!(out.contains("n = 50 → 32"), "{out}");
    // Warnings only.
    assert_eq!(run(&["compiler/tests/bad/dof_budget.toml"]).0, 0);
    let (code, _, err) = run(&["compiler/tests/bad/unknown_contact_frame.toml"]);
    assert_eq!(code, 1);
    assert!(err.contains("error[E101]") && err.contains("did you mean `left_sole_link`?"));
    // A spec-level error and an unreadable URDF are spec errors.
    assert_eq!(run(&["spec/tests/bad/mu_not_positive.toml"]).0, 1);
    assert_eq!(run(&["compiler/tests/bad/urdf_missing.toml"]).0, 1);
    // Unreadable spec, usage errors.
    assert_eq!(run(&["no/such/spec.toml"]).0, 2);
    assert_eq!(run(&[]).0, 2);
    assert_eq!(run(&["x.toml", "--format", "yaml"]).0, 2);
    assert_eq!(run(&["x.toml", "--bogus"]).0, 2);
}

#[test]
fn json_format() {
    for (spec, code) in [
        ("compiler/tests/bad/many_errors_one_run.toml", 1),
        ("examples/talos_balance.toml", 0),
        ("no/such/spec.toml", 2),
    ] {
        let (c, out, _) = run(&[spec, "--format", "json", "--explain"]);
        assert_eq!(c, code, "{spec}");
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        assert_eq!(v["exit_code"], code);
        assert_eq!(v["ok"], code == 0);
        let d = v["diagnostics"].as_array().unwrap();
        assert_eq!(
            d.len() as u64,
            v["errors"].as_u64().unwrap() + v["warnings"].as_u64().unwrap()
        );
        if code == 0 {
            assert_eq!(v["layout"]["n"], 50);
        } else {
            assert!(d.iter().any(|d| d["severity"] == "error"));
        }
    }
}

#[test]
fn output_round_trips() {
    let dir = std::env::temp_dir().join(format!("wbc-compile-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("program.json");
    let f = file.to_str().unwrap();
    assert_eq!(run(&["examples/talos_hand_support.toml", "-o", f]).0, 0);
    let text = std::fs::read_to_string(&file).unwrap();
    let read = json::from_str(&text).unwrap();
    let mut sources = SourceMap::new();
    let (p, _) = check_file("examples/talos_hand_support.toml", &mut sources).unwrap();
    assert_eq!(read, p);
    assert_eq!(read.contacts[2].fmax, 200.0);
    assert!(read.contacts[0].fmax.is_infinite());
    // An unwritable output is exit code 2.
    let bad = dir.join("missing/dir/p.json");
    assert_eq!(
        run(&["examples/talos_balance.toml", "-o", bad.to_str().unwrap()]).0,
        2
    );
    std::fs::remove_dir_all(&dir).ok();
}
