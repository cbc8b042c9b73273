//! A JSON Schema (draft-07) of task files, for TOML editors (Taplo, Even Better TOML) and CI.
//!
//! The schema is generated, not written: the tables and their keys come from [`crate::keys`],
//! the allowed spellings of string settings from the [`Keyword`] enums of [`crate::model`], and
//! each key's type, unit, default, example and meaning from its row of the spec reference
//! (`spec/REFERENCE.md`, embedded at build time; a test already requires a row for every key).
//! The data model's own types (`Spanned<f64>`, [`crate::model::Sole`], …) describe the *checked*
//! spec, not the TOML a user writes, so a derive (schemars) over them would describe the wrong
//! shape; the reference's type column is the TOML shape, in a small fixed vocabulary
//! ([`TYPES`]).
//!
//! Adding a key to the language therefore needs no change here: its row in `REFERENCE.md`
//! gives it a type, and `wbc-compile --schema > schema/wbc-task.schema.json` (or
//! `UPDATE_SCHEMA=1 cargo test -p wbc-spec --test schema`) rewrites the checked-in file. Two
//! things are code: a type phrase outside [`TYPES`] (generation fails, naming the key), and a
//! new string key with a fixed set of values (add its [`Keyword`] enum to `keyword_values`).
//!
//! The schema is an editing aid: it checks shapes, types, allowed values, required keys and
//! signs, and is looser than `wbc-compile` (cross-key rules such as `fmin ≤ fmax`, the stack
//! DSL, names against the URDF stay the compiler's).

use crate::keys;
use crate::model::{Backend, Cone, ContactModel, Formulation, Keyword, Posture, TaskKind};
use serde_json::{json, Map, Value};

/// The spec reference the schema's descriptions are read from (`spec/REFERENCE.md`).
pub const REFERENCE: &str = include_str!("../REFERENCE.md");

/// The JSON Schema dialect of the generated schema (the newest that Taplo supports fully).
pub const DIALECT: &str = "http://json-schema.org/draft-07/schema#";

/// The type phrases of the reference's "type" column the generator understands.
pub const TYPES: &[&str] = &[
    "string",
    "boolean",
    "float",
    "integer",
    "table",
    "array of tables",
    "array of 2 floats",
    "array of 3 floats",
    "array of 4 floats",
    "array of 2 strings",
    "array of `[x, y, z]`",
    "string or array of strings",
    "string or array of booleans",
    "float or array",
    "string or table",
    "table: pattern → float or `[lower, upper]`",
];

/// Why the schema could not be generated: a key of the data model whose reference row is
/// missing or uses a type phrase outside [`TYPES`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SchemaError {
    /// The key, as a dotted path (`contact.mu`).
    pub key: String,
    /// What is wrong with its row.
    pub problem: String,
}

impl std::fmt::Display for SchemaError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "REFERENCE.md, key `{}`: {}", self.key, self.problem)
    }
}

impl std::error::Error for SchemaError {}

/// The schema of task files, from the embedded reference.
pub fn json_schema() -> Result<Value, SchemaError> {
    json_schema_from(REFERENCE)
}

/// The schema of task files with the descriptions of `reference` (the text of a
/// `REFERENCE.md`).
pub fn json_schema_from(reference: &str) -> Result<Value, SchemaError> {
    let rows = Rows::parse(reference);
    let mut root = table_schema("", &rows)?;
    let obj = root.as_object_mut().expect("a table schema is an object");
    let mut head = Map::new();
    head.insert("$schema".into(), DIALECT.into());
    head.insert("title".into(), "wbc task file".into());
    head.insert(
        "description".into(),
        "A wbc whole-body controller task spec (generated from the data model and \
         spec/REFERENCE.md by `wbc-compile --schema`; do not edit)."
            .into(),
    );
    head.append(obj);
    Ok(Value::Object(head))
}

/// The schema as the checked-in file holds it: pretty-printed, keys in generation order, with a
/// final newline.
pub fn to_file_text(schema: &Value) -> String {
    let mut s = serde_json::to_string_pretty(schema).unwrap_or_default();
    s.push('\n');
    s
}

/// A key's row of the reference: its cells after the key.
struct Row {
    ty: String,
    unit: String,
    default: String,
    example: String,
    meaning: String,
}

/// Every key row of the reference, by dotted path.
struct Rows(Vec<(String, Row)>);

impl Rows {
    fn parse(doc: &str) -> Self {
        let mut rows = Vec::new();
        for line in doc.lines() {
            let Some(rest) = line.strip_prefix("| `") else {
                continue;
            };
            let Some((key, _)) = rest.split_once('`') else {
                continue;
            };
            let cells = split_cells(line);
            if cells.len() != 6 {
                continue; // diagnostic-code tables have two columns
            }
            let mut cell = cells.into_iter().skip(1);
            let mut next = || cell.next().unwrap_or_default();
            let row = Row {
                ty: next(),
                unit: next(),
                default: next(),
                example: next(),
                meaning: next(),
            };
            rows.push((key.to_string(), row));
        }
        Rows(rows)
    }

    fn get(&self, path: &str) -> Result<&Row, SchemaError> {
        self.0
            .iter()
            .find(|(k, _)| k == path)
            .map(|(_, r)| r)
            .ok_or_else(|| SchemaError {
                key: path.into(),
                problem:
                    "no row with the six columns key | type | unit | default | example | meaning"
                        .into(),
            })
    }
}

/// The cells of a Markdown table row, `\|` unescaped, trimmed.
fn split_cells(line: &str) -> Vec<String> {
    let mut cells = Vec::new();
    let mut cell = String::new();
    let mut chars = line.trim().trim_start_matches('|').chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '\\' if chars.peek() == Some(&'|') => {
                cell.push('|');
                chars.next();
            }
            '|' => cells.push(std::mem::take(&mut cell).trim().to_string()),
            _ => cell.push(c),
        }
    }
    cells
}

/// The table at `path` (`""` for the top level): its keys, which of them are required, no
/// others.
fn table_schema(path: &str, rows: &Rows) -> Result<Value, SchemaError> {
    let keys = table_keys(path).unwrap_or_default();
    let mut properties = Map::new();
    let mut required = Vec::new();
    for key in keys {
        let full = if path.is_empty() {
            (*key).to_string()
        } else {
            format!("{path}.{key}")
        };
        let row = rows.get(&full)?;
        if row.default == "required" {
            required.push(Value::from(*key));
        }
        properties.insert((*key).to_string(), key_schema(&full, row, rows)?);
    }
    let mut s = Map::new();
    s.insert("type".into(), "object".into());
    s.insert("properties".into(), Value::Object(properties));
    s.insert("additionalProperties".into(), false.into());
    if !required.is_empty() {
        s.insert("required".into(), Value::Array(required));
    }
    Ok(Value::Object(s))
}

fn table_keys(path: &str) -> Option<&'static [&'static str]> {
    keys::TABLES
        .iter()
        .find(|(t, _)| *t == path)
        .map(|(_, k)| *k)
}

/// The allowed spellings of a string key with a fixed set of values.
fn keyword_values(path: &str) -> Option<Vec<&'static str>> {
    fn names<K: Keyword>() -> Vec<&'static str> {
        K::VARIANTS.iter().map(|(n, _)| *n).collect()
    }
    Some(match path {
        "controller.formulation" => names::<Formulation>(),
        "controller.solver.backend" => names::<Backend>(),
        "contact.model" => names::<ContactModel>(),
        "contact.cone" => names::<Cone>(),
        "task.kind" => names::<TaskKind>(),
        "task.reference.posture" => Posture::KEYWORDS.to_vec(),
        _ => return None,
    })
}

/// A number's lower bound as the reference's meaning states it: the first `> c` or `≥ c` with a
/// numeric `c` (`"Control period, > 0."`).
fn lower_bound(meaning: &str) -> Option<(&'static str, f64)> {
    let mut rest = meaning;
    while let Some(i) = rest.find(['>', '≥']) {
        let op = if rest[i..].starts_with('>') {
            "exclusiveMinimum"
        } else {
            "minimum"
        };
        let after = &rest[i + rest[i..].chars().next().map_or(1, char::len_utf8)..];
        let before_ok = rest[..i].ends_with(' ') || i == 0;
        let token: String = after
            .trim_start_matches(' ')
            .chars()
            .take_while(|c| c.is_ascii_digit() || *c == '.')
            .collect();
        if before_ok && after.starts_with(' ') {
            if let Ok(c) = token.parse::<f64>() {
                return Some((op, c));
            }
        }
        rest = after;
    }
    None
}

fn number(bound: Option<(&'static str, f64)>, integer: bool) -> Value {
    let mut s = Map::new();
    s.insert(
        "type".into(),
        if integer { "integer" } else { "number" }.into(),
    );
    if let Some((op, c)) = bound {
        s.insert(op.into(), c.into());
    }
    Value::Object(s)
}

fn array_of(items: Value, len: Option<usize>) -> Value {
    let mut s = json!({ "type": "array", "items": items });
    if let Some(n) = len {
        s["minItems"] = n.into();
        s["maxItems"] = n.into();
    }
    s
}

/// The schema of one key from its reference row.
fn key_schema(path: &str, row: &Row, rows: &Rows) -> Result<Value, SchemaError> {
    let bound = lower_bound(&row.meaning);
    let string = || match keyword_values(path) {
        Some(values) => json!({ "type": "string", "enum": values }),
        None => json!({ "type": "string" }),
    };
    let mut s = match row.ty.as_str() {
        "string" => string(),
        "boolean" => json!({ "type": "boolean" }),
        "float" => number(bound, false),
        "integer" => number(bound, true),
        "table" if table_keys(path).is_some() => table_schema(path, rows)?,
        "table" => json!({ "type": "object" }),
        "array of tables" if table_keys(path).is_some() => {
            array_of(table_schema(path, rows)?, None)
        }
        "array of 2 floats" => array_of(number(bound, false), Some(2)),
        "array of 3 floats" => array_of(number(bound, false), Some(3)),
        "array of 4 floats" => array_of(number(bound, false), Some(4)),
        "array of 2 strings" => array_of(json!({ "type": "string" }), Some(2)),
        "array of `[x, y, z]`" => {
            // A sole polygon: at least three corners.
            let mut s = array_of(array_of(number(None, false), Some(3)), None);
            s["minItems"] = 3.into();
            s
        }
        // One schema with two types rather than an `anyOf`, so that a validator reports the
        // bound or the item that fails, not "matches none of the alternatives" (the number and
        // string keywords apply to numbers and strings only, the array ones to arrays).
        "string or array of strings" => json!({
            "type": ["string", "array"],
            "items": { "type": "string" },
            "minItems": 1,
        }),
        "string or array of booleans" => json!({
            "type": ["string", "array"],
            "pattern": "^[xyzrpy]+$",
            "items": { "type": "boolean" },
            "minItems": 1,
            "maxItems": 6,
        }),
        "float or array" => {
            let mut s = number(bound, false);
            s["type"] = json!(["number", "array"]);
            s["items"] = number(bound, false);
            s["minItems"] = 1.into();
            s
        }
        "string or table" => json!({ "anyOf": [
            string(),
            { "type": "object", "additionalProperties": { "type": "number" } },
        ]}),
        "table: pattern → float or `[lower, upper]`" => json!({
            "type": "object",
            "additionalProperties": {
                "type": ["number", "array"],
                "exclusiveMinimum": 0,
                "items": { "type": "number" },
                "minItems": 2,
                "maxItems": 2,
            },
        }),
        other => {
            return Err(SchemaError {
                key: path.into(),
                problem: format!(
                    "type `{other}` is not one of the schema generator's (spec/src/schema.rs TYPES: {})",
                    TYPES.join(", ")
                ),
            })
        }
    };
    let obj = s.as_object_mut().expect("every key schema is an object");
    let mut head = Map::new();
    head.insert("description".into(), description(row).into());
    if let Some(d) = literal(&row.default) {
        head.insert("default".into(), d);
    }
    if let Some(e) = examples(&row.example) {
        head.insert("examples".into(), e);
    }
    head.append(obj);
    Ok(Value::Object(head))
}

/// The meaning, then unit and default when the row gives them, as plain text (Markdown links
/// reduced to their text: their targets are relative to the repository).
fn description(row: &Row) -> String {
    let mut d = strip_links(&row.meaning);
    if !matches!(row.unit.as_str(), "–" | "-" | "") {
        d.push_str(&format!(" Unit: {}.", row.unit));
    }
    match row.default.as_str() {
        "–" | "-" | "" => {}
        "required" => d.push_str(" Required."),
        other if other.starts_with("required") => d.push_str(&format!(" R{}.", &other[1..])),
        other => d.push_str(&format!(" Default: {other}.")),
    }
    d
}

fn strip_links(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(open) = rest.find('[') {
        let Some(mid) = rest[open..].find("](").map(|m| m + open) else {
            break;
        };
        let Some(close) = rest[mid..].find(')').map(|c| c + mid) else {
            break;
        };
        out.push_str(&rest[..open]);
        out.push_str(&rest[open + 1..mid]);
        rest = &rest[close + 1..];
    }
    out.push_str(rest);
    out
}

/// A cell that is exactly one backticked TOML value, as JSON.
fn literal(cell: &str) -> Option<Value> {
    let inner = cell.strip_prefix('`')?.strip_suffix('`')?;
    if inner.contains('`') {
        return None;
    }
    toml_value(inner)
}

/// Every backticked TOML value of an example cell, if each one parses.
fn examples(cell: &str) -> Option<Value> {
    let parts: Vec<&str> = cell.split('`').skip(1).step_by(2).collect();
    let values: Option<Vec<Value>> = parts.iter().map(|p| toml_value(p)).collect();
    values.filter(|v| !v.is_empty()).map(Value::Array)
}

fn toml_value(text: &str) -> Option<Value> {
    let doc: toml::Table = toml::from_str(&format!("v = {text}")).ok()?;
    serde_json::to_value(doc.get("v")?).ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lower_bounds_from_the_meaning() {
        assert_eq!(
            lower_bound("Control period, > 0."),
            Some(("exclusiveMinimum", 0.0))
        );
        assert_eq!(lower_bound("Iteration limit, ≥ 1."), Some(("minimum", 1.0)));
        assert_eq!(
            lower_bound("> 0 and ≥ `fmin`."),
            Some(("exclusiveMinimum", 0.0))
        );
        assert_eq!(lower_bound("above `t_air` (`E026`)."), None);
        assert_eq!(lower_bound("a bound `b>0`"), None);
    }

    #[test]
    fn links_become_their_text() {
        assert_eq!(
            strip_links("the QP ([method §5](../docs/method.md#5-x)), then"),
            "the QP (method §5), then"
        );
    }

    #[test]
    fn literals_and_examples() {
        assert_eq!(literal("`0.001`"), Some(json!(0.001)));
        assert_eq!(literal("`\"auto\"`"), Some(json!("auto")));
        assert_eq!(literal("`2·√kp` per axis"), None);
        assert_eq!(literal("required"), None);
        assert_eq!(
            examples("`\"xy\"`, `[true, false]`"),
            Some(json!(["xy", [true, false]]))
        );
        assert_eq!(examples("`[robot]`"), None);
    }

    #[test]
    fn an_unknown_type_names_the_key() {
        let doc = REFERENCE.replace(
            "| `controller.dt` | float |",
            "| `controller.dt` | duration |",
        );
        let e = json_schema_from(&doc).unwrap_err();
        assert_eq!(e.key, "controller.dt");
        assert!(e.problem.contains("`duration`"), "{e}");
    }
}
