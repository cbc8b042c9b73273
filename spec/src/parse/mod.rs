//! From TOML text to the typed model: parse with spans and recovery, then walk the tree,
//! collecting every diagnostic instead of stopping at the first.

mod levels;
mod sections;
pub mod stack;

use crate::codes;
use crate::diagnostic::{Diagnostic, Diagnostics};
use crate::glob::Glob;
use crate::keys;
use crate::model::{Keyword, Spec};
use crate::span::{FileId, Span, Spanned};
use crate::suggest::did_you_mean;
use std::path::Path;
use toml::de::{DeArray, DeTable, DeValue};

/// A TOML value with its span, as produced by the parser.
pub(crate) type Val<'i> = toml::Spanned<DeValue<'i>>;

/// Walk state: the file, its text and the diagnostics collected so far.
pub(crate) struct Cx<'s> {
    pub file: FileId,
    pub src: &'s str,
    pub diags: Diagnostics,
    /// TOML syntax errors were found: missing-key reports would mostly be noise.
    pub syntax_errors: bool,
}

impl<'s> Cx<'s> {
    /// A span of this file, clamped to the text and to char boundaries.
    pub fn span(&self, r: std::ops::Range<usize>) -> Span {
        let clamp = |mut o: usize| {
            o = o.min(self.src.len());
            while !self.src.is_char_boundary(o) {
                o -= 1;
            }
            o
        };
        let start = clamp(r.start);
        let end = clamp(r.end).max(start);
        Span::new(self.file, start..end)
    }

    /// The span of a parsed value.
    pub fn vspan(&self, v: &Val<'_>) -> Span {
        self.span(v.span())
    }

    /// The source text at `span`.
    pub fn text(&self, span: Span) -> &'s str {
        self.src.get(span.range()).unwrap_or("")
    }

    /// Records a diagnostic.
    pub fn emit(&mut self, d: Diagnostic) {
        if d.code == codes::MISSING_KEY && self.syntax_errors {
            return;
        }
        self.diags.push(d);
    }

    /// Reports a value of the wrong type.
    pub fn wrong_type(&mut self, v: &Val<'_>, path: &str, expected: &str) {
        let span = self.vspan(v);
        let mut d = Diagnostic::error(
            codes::WRONG_TYPE,
            span,
            format!(
                "`{path}` must be {expected}, found {}",
                type_name(v.get_ref())
            ),
        )
        .with_label(format!("expected {expected}"));
        if let DeValue::String(s) = v.get_ref() {
            if s.trim().parse::<f64>().is_ok() && expected.contains("number") {
                d = d.with_hint(format!("remove the quotes: {}", s.trim()));
            } else if (s == "true" || s == "false") && expected.contains("boolean") {
                d = d.with_hint(format!("remove the quotes: {s}"));
            } else if expected.contains("boolean") {
                d = d.with_hint("write true or false, without quotes");
            }
        }
        self.emit(d);
    }
}

/// The TOML type of a value, with its article.
pub(crate) fn type_name(v: &DeValue<'_>) -> &'static str {
    match v {
        DeValue::String(_) => "a string",
        DeValue::Integer(_) => "an integer",
        DeValue::Float(_) => "a float",
        DeValue::Boolean(_) => "a boolean",
        DeValue::Datetime(_) => "a datetime",
        DeValue::Array(_) => "an array",
        DeValue::Table(_) => "a table",
    }
}

/// How a number is constrained.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(crate) enum Check {
    /// Any finite number.
    Finite,
    /// Finite and `>= 0`.
    NonNeg,
    /// Finite and `> 0`.
    Positive,
}

/// Reads a number (integer or float) without checking it.
pub(crate) fn raw_number(cx: &mut Cx<'_>, v: &Val<'_>, path: &str) -> Option<f64> {
    match v.get_ref() {
        DeValue::Float(f) => {
            let s = f.as_str();
            Some(s.parse::<f64>().unwrap_or_else(|_| {
                if s.contains("nan") {
                    f64::NAN
                } else if s.starts_with('-') {
                    f64::NEG_INFINITY
                } else {
                    f64::INFINITY
                }
            }))
        }
        DeValue::Integer(i) => match i64::from_str_radix(i.as_str(), i.radix()) {
            Ok(n) => Some(n as f64),
            Err(_) => {
                let span = cx.vspan(v);
                cx.emit(Diagnostic::error(
                    codes::OUT_OF_RANGE,
                    span,
                    format!("`{path}`: integer does not fit in 64 bits"),
                ));
                None
            }
        },
        _ => {
            cx.wrong_type(v, path, "a number");
            None
        }
    }
}

/// Checks a number against `check`, reporting at `span`. Returns whether it passed.
pub(crate) fn check_number(cx: &mut Cx<'_>, span: Span, path: &str, x: f64, check: Check) -> bool {
    let shown = cx.text(span).trim().to_string();
    if !x.is_finite() {
        cx.emit(
            Diagnostic::error(
                codes::NOT_FINITE,
                span,
                format!("`{path}` must be a finite number, got `{shown}`"),
            )
            .with_label("not finite"),
        );
        return false;
    }
    match check {
        Check::Finite => true,
        Check::NonNeg if x < 0.0 => {
            cx.emit(
                Diagnostic::error(
                    codes::NEGATIVE,
                    span,
                    format!("`{path}` must be non-negative, got `{shown}`"),
                )
                .with_label("negative")
                .with_hint_opt(sections::hint_for(path)),
            );
            false
        }
        Check::Positive if x <= 0.0 => {
            cx.emit(
                Diagnostic::error(
                    codes::NOT_POSITIVE,
                    span,
                    format!("`{path}` must be positive, got `{shown}`"),
                )
                .with_label("must be > 0")
                .with_hint_opt(sections::hint_for(path)),
            );
            false
        }
        _ => true,
    }
}

/// Reads and checks a number.
pub(crate) fn number(cx: &mut Cx<'_>, v: &Val<'_>, path: &str, check: Check) -> Option<f64> {
    let x = raw_number(cx, v, path)?;
    let span = cx.vspan(v);
    check_number(cx, span, path, x, check).then_some(x)
}

/// Reads an array.
pub(crate) fn array<'a, 'i>(
    cx: &mut Cx<'_>,
    v: &'a Val<'i>,
    path: &str,
) -> Option<&'a DeArray<'i>> {
    match v.get_ref() {
        DeValue::Array(a) => Some(a),
        _ => {
            cx.wrong_type(v, path, "an array");
            None
        }
    }
}

/// Reads an array of exactly `N` checked numbers.
pub(crate) fn numbers<const N: usize>(
    cx: &mut Cx<'_>,
    v: &Val<'_>,
    path: &str,
    check: Check,
) -> Option<[f64; N]> {
    let a = match v.get_ref() {
        DeValue::Array(a) => a,
        _ => {
            cx.wrong_type(v, path, &format!("an array of {N} numbers"));
            return None;
        }
    };
    if a.len() != N {
        let span = cx.vspan(v);
        cx.emit(
            Diagnostic::error(
                codes::BAD_LENGTH,
                span,
                format!("`{path}` must have {N} elements, found {}", a.len()),
            )
            .with_label(format!("expected {N} numbers")),
        );
        return None;
    }
    let mut out = [0.0; N];
    let mut ok = true;
    for (o, e) in out.iter_mut().zip(a.iter()) {
        match number(cx, e, path, check) {
            Some(x) => *o = x,
            None => ok = false,
        }
    }
    ok.then_some(out)
}

/// Reads a string.
pub(crate) fn string(cx: &mut Cx<'_>, v: &Val<'_>, path: &str) -> Option<Spanned<String>> {
    match v.get_ref() {
        DeValue::String(s) => Some(Spanned::new(s.to_string(), cx.vspan(v))),
        _ => {
            cx.wrong_type(v, path, "a string");
            None
        }
    }
}

/// Reads a non-empty name without whitespace (frames, links).
pub(crate) fn frame_name(cx: &mut Cx<'_>, v: &Val<'_>, path: &str) -> Option<Spanned<String>> {
    let s = string(cx, v, path)?;
    if s.value.is_empty() || s.value.chars().any(char::is_whitespace) {
        cx.emit(
            Diagnostic::error(
                codes::BAD_NAME,
                s.span,
                format!("`{path}` must be a non-empty name without spaces"),
            )
            .with_label("invalid name"),
        );
        return None;
    }
    Some(s)
}

/// Checks a joint pattern.
pub(crate) fn glob(cx: &mut Cx<'_>, pattern: &str, span: Span, path: &str) -> Option<Glob> {
    if pattern.is_empty() || pattern.chars().any(char::is_whitespace) {
        cx.emit(
            Diagnostic::error(
                codes::BAD_GLOB,
                span,
                format!("`{path}`: joint pattern `{pattern}` must be non-empty and without spaces"),
            )
            .with_label("invalid pattern")
            .with_hint("patterns use `*` for any run of characters and `?` for one character"),
        );
        return None;
    }
    Some(Glob::new(pattern, span))
}

/// Reads a pattern list: one string or a non-empty array of strings.
pub(crate) fn globs(cx: &mut Cx<'_>, v: &Val<'_>, path: &str) -> Option<Vec<Glob>> {
    let expected = "a string or an array of strings";
    match v.get_ref() {
        DeValue::String(s) => {
            let span = cx.vspan(v);
            glob(cx, s, span, path).map(|g| vec![g])
        }
        DeValue::Array(a) => {
            if a.is_empty() {
                let span = cx.vspan(v);
                cx.emit(
                    Diagnostic::error(codes::BAD_GLOB, span, format!("`{path}` is empty"))
                        .with_label("no joint")
                        .with_hint("list at least one joint name or pattern, e.g. [\"leg_*\"]"),
                );
                return None;
            }
            let mut out = Vec::new();
            let mut ok = true;
            for e in a.iter() {
                match e.get_ref() {
                    DeValue::String(s) => {
                        let span = cx.vspan(e);
                        match glob(cx, s, span, path) {
                            Some(g) => out.push(g),
                            None => ok = false,
                        }
                    }
                    _ => {
                        cx.wrong_type(e, path, "a string");
                        ok = false;
                    }
                }
            }
            ok.then_some(out)
        }
        _ => {
            cx.wrong_type(v, path, expected);
            None
        }
    }
}

/// Where the content of a string value starts in the source, if the source text between the
/// quotes is exactly the value (no escapes), so that offsets inside the value map 1:1.
pub(crate) fn string_content_start(src: &str, span: Span, value: &str) -> Option<usize> {
    let raw = src.get(span.range())?;
    let q = if raw.starts_with("\"\"\"") || raw.starts_with("'''") {
        3
    } else if raw.starts_with('"') || raw.starts_with('\'') {
        1
    } else {
        return None;
    };
    let inner = raw.get(q..raw.len().checked_sub(q)?)?;
    (inner == value).then_some(span.start + q)
}

/// How a table is written in messages (`[robot]`, `[[contact]]`, `the top level`).
pub(crate) fn table_display(path: &str) -> String {
    match path {
        "" => "the top level".to_string(),
        "contact" | "task" | "thermal.motor" | "frame" => format!("[[{path}]]"),
        p => format!("[{p}]"),
    }
}

/// A table of the data model being read: the TOML table, its span and its known keys.
pub(crate) struct Tab<'a, 'i> {
    pub t: &'a DeTable<'i>,
    pub span: Span,
    pub path: &'static str,
    known: &'static [&'static str],
}

impl<'a, 'i> Tab<'a, 'i> {
    /// Wraps `t`, whose keys are checked against `keys::TABLES[path]`.
    pub fn new(t: &'a DeTable<'i>, span: Span, path: &'static str) -> Self {
        let known = keys::TABLES
            .iter()
            .find(|(p, _)| *p == path)
            .map(|(_, k)| *k)
            .unwrap_or(&[]);
        Tab {
            t,
            span,
            path,
            known,
        }
    }

    /// The dotted path of `key` in this table.
    pub fn key_path(&self, key: &str) -> String {
        if self.path.is_empty() {
            key.to_string()
        } else {
            format!("{}.{key}", self.path)
        }
    }

    /// The value of `key`, if present.
    pub fn get(&self, key: &str) -> Option<&'a Val<'i>> {
        debug_assert!(
            self.known.contains(&key),
            "key `{key}` missing from keys::TABLES[{}]",
            self.path
        );
        self.t.get(key)
    }

    /// The span of `key` itself (not its value), if present.
    pub fn key_span(&self, cx: &Cx<'_>, key: &str) -> Option<Span> {
        self.t.get_key_value(key).map(|(k, _)| cx.span(k.span()))
    }

    /// Reports that `key` is missing.
    pub fn missing(&self, cx: &mut Cx<'_>, key: &str, hint: impl Into<String>) {
        let path = self.key_path(key);
        cx.emit(
            Diagnostic::error(
                codes::MISSING_KEY,
                self.span,
                format!("missing key `{path}` in {}", table_display(self.path)),
            )
            .with_label(format!("`{key}` required here"))
            .with_hint(hint),
        );
    }

    /// Reports `key`, if present, as meaningless here (`why` completes "… is not used …").
    pub fn reject(&self, cx: &mut Cx<'_>, key: &str, why: &str) {
        if let Some(span) = self.key_span(cx, key) {
            let path = self.key_path(key);
            cx.emit(
                Diagnostic::error(
                    codes::NOT_APPLICABLE,
                    span,
                    format!("`{path}` is not used {why}"),
                )
                .with_label("not applicable")
                .with_hint(format!("remove `{key}`")),
            );
        }
    }

    /// A required checked number.
    pub fn f64_req(
        &self,
        cx: &mut Cx<'_>,
        key: &str,
        check: Check,
        hint: &str,
    ) -> Option<Spanned<f64>> {
        match self.get(key) {
            None => {
                self.missing(cx, key, hint);
                None
            }
            Some(v) => {
                number(cx, v, &self.key_path(key), check).map(|x| Spanned::new(x, cx.vspan(v)))
            }
        }
    }

    /// An optional checked number.
    pub fn f64_opt(&self, cx: &mut Cx<'_>, key: &str, check: Check) -> Option<Spanned<f64>> {
        let v = self.get(key)?;
        number(cx, v, &self.key_path(key), check).map(|x| Spanned::new(x, cx.vspan(v)))
    }

    /// A checked number with a default (used also when the value is invalid).
    pub fn f64_or(&self, cx: &mut Cx<'_>, key: &str, default: f64, check: Check) -> Spanned<f64> {
        self.f64_opt(cx, key, check)
            .unwrap_or(Spanned::new(default, self.span))
    }

    /// A boolean with a default.
    pub fn bool_or(&self, cx: &mut Cx<'_>, key: &str, default: bool) -> Spanned<bool> {
        match self.get(key) {
            None => Spanned::new(default, self.span),
            Some(v) => match v.get_ref() {
                DeValue::Boolean(b) => Spanned::new(*b, cx.vspan(v)),
                _ => {
                    cx.wrong_type(v, &self.key_path(key), "a boolean");
                    Spanned::new(default, self.span)
                }
            },
        }
    }

    /// An optional string.
    pub fn str_opt(&self, cx: &mut Cx<'_>, key: &str) -> Option<Spanned<String>> {
        let v = self.get(key)?;
        string(cx, v, &self.key_path(key))
    }

    /// An optional integer in `min..=u32::MAX`.
    pub fn u32_opt(&self, cx: &mut Cx<'_>, key: &str, min: u32) -> Option<Spanned<u32>> {
        let v = self.get(key)?;
        let path = self.key_path(key);
        match v.get_ref() {
            DeValue::Integer(i) => {
                let span = cx.vspan(v);
                match i64::from_str_radix(i.as_str(), i.radix()) {
                    Ok(n) if n >= i64::from(min) && n <= i64::from(u32::MAX) => {
                        Some(Spanned::new(n as u32, span))
                    }
                    _ => {
                        let shown = cx.text(span).trim().to_string();
                        cx.emit(
                            Diagnostic::error(
                                codes::OUT_OF_RANGE,
                                span,
                                format!(
                                    "`{path}` must be an integer from {min} to {}, got `{shown}`",
                                    u32::MAX
                                ),
                            )
                            .with_label("out of range"),
                        );
                        None
                    }
                }
            }
            _ => {
                cx.wrong_type(v, &path, "an integer");
                None
            }
        }
    }

    /// A keyword (enumerated string); `None` if absent or invalid.
    pub fn keyword_opt<K: Keyword>(&self, cx: &mut Cx<'_>, key: &str) -> Option<Spanned<K>> {
        let v = self.get(key)?;
        let path = self.key_path(key);
        let s = string(cx, v, &path)?;
        match K::from_keyword(&s.value) {
            Some(k) => Some(Spanned::new(k, s.span)),
            None => {
                let names: Vec<&str> = K::VARIANTS.iter().map(|(n, _)| *n).collect();
                let list = names
                    .iter()
                    .map(|n| format!("\"{n}\""))
                    .collect::<Vec<_>>()
                    .join(", ");
                let hint = match did_you_mean(&s.value, &names) {
                    Some(best) => format!("did you mean \"{best}\"? (allowed: {list})"),
                    None => format!("allowed values: {list}"),
                };
                cx.emit(
                    Diagnostic::error(
                        codes::UNKNOWN_VALUE,
                        s.span,
                        format!("`{path}` cannot be \"{}\"", s.value),
                    )
                    .with_label("unknown value")
                    .with_hint(hint),
                );
                None
            }
        }
    }

    /// A sub-table; `None` if absent or not a table (reported).
    pub fn table(&self, cx: &mut Cx<'_>, key: &str, path: &'static str) -> Option<Tab<'a, 'i>> {
        let v = self.get(key)?;
        match v.get_ref() {
            DeValue::Table(t) => Some(Tab::new(t, cx.vspan(v), path)),
            _ => {
                cx.wrong_type(v, path, "a table");
                None
            }
        }
    }

    /// The tables of an array of tables (`[[key]]`); empty if absent or malformed (reported).
    pub fn tables(&self, cx: &mut Cx<'_>, key: &str, path: &'static str) -> Vec<Tab<'a, 'i>> {
        let Some(v) = self.get(key) else {
            return Vec::new();
        };
        let hint = format!("write each entry as its own [[{path}]] table");
        match v.get_ref() {
            DeValue::Array(a) => {
                let mut out = Vec::new();
                for e in a.iter() {
                    match e.get_ref() {
                        DeValue::Table(t) => out.push(Tab::new(t, cx.vspan(e), path)),
                        _ => {
                            let span = cx.vspan(e);
                            cx.emit(
                                Diagnostic::error(
                                    codes::WRONG_TYPE,
                                    span,
                                    format!(
                                        "each `{path}` entry must be a table, found {}",
                                        type_name(e.get_ref())
                                    ),
                                )
                                .with_label("expected a table")
                                .with_hint(hint.clone()),
                            );
                        }
                    }
                }
                out
            }
            _ => {
                let span = cx.vspan(v);
                cx.emit(
                    Diagnostic::error(
                        codes::WRONG_TYPE,
                        span,
                        format!(
                            "`{path}` must be an array of tables, found {}",
                            type_name(v.get_ref())
                        ),
                    )
                    .with_label("expected [[...]] entries")
                    .with_hint(hint),
                );
                Vec::new()
            }
        }
    }

    /// Reports every key of this table that the data model does not know.
    pub fn finish(&self, cx: &mut Cx<'_>) {
        for (k, _) in self.t.iter() {
            let name: &str = k.get_ref();
            if self.known.contains(&name) {
                continue;
            }
            let span = cx.span(k.span());
            let hint = if let Some(best) = did_you_mean(name, self.known) {
                format!("did you mean `{best}`?")
            } else if let Some((other, _)) = keys::TABLES
                .iter()
                .find(|(p, ks)| *p != self.path && ks.contains(&name))
            {
                format!(
                    "`{name}` is a key of {}, not of {}",
                    table_display(other),
                    table_display(self.path)
                )
            } else {
                format!("known keys here: {}", self.known.join(", "))
            };
            cx.emit(
                Diagnostic::error(
                    codes::UNKNOWN_KEY,
                    span,
                    format!("unknown key `{name}` in {}", table_display(self.path)),
                )
                .with_label("unknown key")
                .with_hint(hint),
            );
        }
    }
}

/// Parses `src` (file `file`, path `path`) into a [`Spec`]; every diagnostic is returned,
/// errors and warnings, sorted by location.
pub(crate) fn parse_document(src: &str, file: FileId, path: &Path) -> (Option<Spec>, Diagnostics) {
    let (doc, errors) = DeTable::parse_recoverable(src);
    let mut cx = Cx {
        file,
        src,
        diags: Diagnostics::new(),
        syntax_errors: !errors.is_empty(),
    };
    for e in &errors {
        let range = e.span().unwrap_or(src.len()..src.len());
        let span = cx.span(range);
        let msg = e.message().trim();
        let mut d = Diagnostic::error(codes::SYNTAX, span, format!("invalid TOML: {msg}"))
            .with_label("here");
        if msg.contains("duplicate key") {
            d = d.with_hint(
                "a key may be given once per table; use [[contact]] / [[task]] for several entries",
            );
        }
        cx.emit(d);
    }
    let top = Tab::new(doc.get_ref(), cx.span(0..0), "");
    let spec = sections::spec(&mut cx, &top, path);
    let mut diags = cx.diags;
    diags.sort();
    if diags.has_errors() {
        (None, diags)
    } else {
        (Some(spec), diags)
    }
}
