//! The checked-in JSON Schema (`schema/wbc-task.schema.json`) is the one the data model and the
//! reference generate today. `UPDATE_SCHEMA=1` rewrites it (as does `wbc-compile --schema`).

use serde_json::Value;
use wbc_spec::model::{Keyword, TaskKind};
use wbc_spec::{keys, schema};

const FILE: &str = "../schema/wbc-task.schema.json";

fn generated() -> Value {
    schema::json_schema().unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn checked_in_schema_is_up_to_date() {
    let text = schema::to_file_text(&generated());
    if std::env::var_os("UPDATE_SCHEMA").is_some_and(|v| v == "1") {
        std::fs::write(FILE, &text).unwrap();
        return;
    }
    let on_disk = std::fs::read_to_string(FILE).unwrap_or_default();
    assert!(
        on_disk == text,
        "{FILE} is stale: regenerate it with `UPDATE_SCHEMA=1 cargo test -p wbc-spec --test schema` \
         or `cargo run -p wbc --bin wbc-compile -- --schema > schema/wbc-task.schema.json`"
    );
}

/// The schema of a dotted key path, through tables and arrays of tables.
fn at<'a>(schema: &'a Value, path: &str) -> Option<&'a Value> {
    let mut s = schema;
    for key in path.split('.') {
        if s["type"] == "array" {
            s = &s["items"];
        }
        s = s.get("properties")?.get(key)?;
    }
    Some(s)
}

#[test]
fn every_key_is_in_the_schema_with_a_description() {
    let s = generated();
    for path in keys::all_paths() {
        let k = at(&s, &path).unwrap_or_else(|| panic!("`{path}` missing from the schema"));
        let d = k["description"].as_str().unwrap_or("");
        assert!(!d.is_empty(), "`{path}` has no description");
    }
    // Tables refuse unknown keys, as the parser does (E002).
    assert_eq!(s["additionalProperties"], false);
    assert_eq!(
        at(&s, "contact").unwrap()["items"]["additionalProperties"],
        false
    );
}

#[test]
fn enums_defaults_units_bounds_and_required_keys() {
    let s = generated();
    let kinds: Vec<&str> = TaskKind::VARIANTS.iter().map(|(n, _)| *n).collect();
    assert_eq!(
        at(&s, "task.kind").unwrap()["enum"],
        serde_json::json!(kinds)
    );
    let dt = at(&s, "controller.dt").unwrap();
    assert_eq!(dt["default"], 0.001);
    assert_eq!(dt["exclusiveMinimum"], 0.0);
    assert!(dt["description"].as_str().unwrap().contains("Unit: s."));
    assert_eq!(
        at(&s, "controller.solver.max_iterations").unwrap()["minimum"],
        1.0
    );
    assert_eq!(at(&s, "contact.fmin").unwrap()["minimum"], 0.0);
    assert_eq!(at(&s, "contact.half_size").unwrap()["maxItems"], 2);
    assert_eq!(s["required"], serde_json::json!(["robot"]));
    let contact_required = &at(&s, "contact").unwrap()["items"]["required"];
    assert_eq!(contact_required, &serde_json::json!(["name", "mu"]));
    let posture = at(&s, "task.reference.posture").unwrap();
    assert_eq!(
        posture["anyOf"][0]["enum"],
        serde_json::json!(["neutral", "initial"])
    );
}

/// Both spellings the schema lists for `reference.posture` are ones the parser takes.
#[test]
fn posture_keywords_parse() {
    for word in wbc_spec::model::Posture::KEYWORDS {
        let src = format!(
            "[robot]\nurdf = \"r.urdf\"\nfloating_base = false\n[[task]]\nname = \"p\"\n\
             kind = \"posture\"\nkp = 1.0\nreference.posture = \"{word}\"\n"
        );
        let mut sources = wbc_spec::SourceMap::new();
        let r = wbc_spec::parse_str(&src, "p.toml", &mut sources);
        assert!(r.is_ok(), "{word}: {}", r.unwrap_err().render(&sources));
    }
}

/// Taplo's directive is a TOML comment: the parser ignores it and locates diagnostics on the
/// lines below it as without it, one line further down.
#[test]
fn the_schema_directive_leaves_diagnostics_in_place() {
    let body = "[robot]\nurdf = 1\n";
    let locate = |src: &str| {
        let mut sources = wbc_spec::SourceMap::new();
        let diags = wbc_spec::parse_str(src, "d.toml", &mut sources).unwrap_err();
        let d = diags.iter().find(|d| d.code == "E003").expect("E003");
        let span = d.span.unwrap();
        sources.get(span.file).unwrap().line_col(span.start)
    };
    let (line, col) = locate(body);
    let with = format!("#:schema ../schema/wbc-task.schema.json\n{body}");
    assert_eq!(locate(&with), (line + 1, col));
    assert_eq!((line, col), (2, 8));
}
