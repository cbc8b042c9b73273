//! REFERENCE.md documents every key, allowed value and diagnostic code of the data model.

use wbc_spec::model::*;
use wbc_spec::{codes, keys};

fn reference() -> String {
    std::fs::read_to_string("REFERENCE.md").expect("spec/REFERENCE.md")
}

/// Each key has a row in a table: a line starting with "| `path` |".
#[test]
fn every_key_has_a_row() {
    let doc = reference();
    let missing: Vec<String> = keys::all_paths()
        .into_iter()
        .filter(|p| !doc.lines().any(|l| l.starts_with(&format!("| `{p}` |"))))
        .collect();
    assert!(
        missing.is_empty(),
        "keys missing from REFERENCE.md: {missing:?}"
    );
}

/// Each row has the six columns: key, type, unit, default, example, meaning.
#[test]
fn key_rows_have_all_columns() {
    let doc = reference();
    for p in keys::all_paths() {
        let row = doc
            .lines()
            .find(|l| l.starts_with(&format!("| `{p}` |")))
            .unwrap();
        // Count unescaped column separators.
        let cells = row.replace("\\|", "").matches('|').count() - 1;
        assert_eq!(cells, 6, "row of `{p}` has {cells} columns: {row}");
    }
}

/// No row documents a key the data model does not have.
#[test]
fn no_stale_rows() {
    let doc = reference();
    let paths = keys::all_paths();
    for l in doc.lines() {
        let Some(rest) = l.strip_prefix("| `") else {
            continue;
        };
        let key = rest.split('`').next().unwrap();
        let is_code = key.len() == 4
            && (key.starts_with('E') || key.starts_with('W'))
            && key[1..].chars().all(|c| c.is_ascii_digit());
        assert!(
            is_code || paths.iter().any(|p| p == key),
            "REFERENCE.md documents unknown key `{key}`"
        );
    }
}

fn variants<K: Keyword>() -> Vec<&'static str> {
    K::VARIANTS.iter().map(|(n, _)| *n).collect()
}

#[test]
fn every_allowed_value_is_documented() {
    let doc = reference();
    let all = [
        variants::<Formulation>(),
        variants::<Backend>(),
        variants::<ContactModel>(),
        variants::<Cone>(),
        variants::<TaskKind>(),
    ]
    .concat();
    for v in all {
        assert!(
            doc.contains(&format!("`\"{v}\"`")),
            "value \"{v}\" not in REFERENCE.md"
        );
    }
    for v in variants::<LoadTerm>() {
        assert!(
            doc.contains(&format!("`{v}`")),
            "load term {v} not in REFERENCE.md"
        );
    }
}

#[test]
fn every_code_is_documented_and_unique() {
    let doc = reference();
    for (i, c) in codes::ALL.iter().enumerate() {
        assert!(
            doc.lines().any(|l| l.starts_with(&format!("| `{c}` |"))),
            "code {c} not in REFERENCE.md"
        );
        assert!(!codes::ALL[..i].contains(c), "code {c} used twice");
    }
}
