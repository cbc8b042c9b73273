//! Diagnostics: what went wrong, where, and how to fix it; rendered for humans or as JSON.

use crate::span::{SourceMap, Span};
use serde::Serialize;
use std::fmt::Write as _;

/// How bad a diagnostic is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Severity {
    /// The spec cannot be used.
    Error,
    /// The spec is usable but probably not what was meant.
    Warning,
}

impl Severity {
    /// `"error"` or `"warning"`.
    pub fn as_str(self) -> &'static str {
        match self {
            Severity::Error => "error",
            Severity::Warning => "warning",
        }
    }
}

/// A secondary location attached to a diagnostic (e.g. "first defined here").
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Note {
    /// Where the note points, if anywhere.
    pub span: Option<Span>,
    /// What the note says.
    pub message: String,
}

/// One finding about a spec (or, from the compiler, about a spec against its URDF).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Diagnostic {
    /// Error or warning.
    pub severity: Severity,
    /// Stable code such as `"E012"` (see [`crate::codes`]).
    pub code: String,
    /// One-line description of the problem.
    pub message: String,
    /// The offending source text, if the problem has a location.
    pub span: Option<Span>,
    /// Short text printed next to the caret.
    pub label: Option<String>,
    /// How to fix it.
    pub hint: Option<String>,
    /// Secondary locations.
    pub notes: Vec<Note>,
}

impl Diagnostic {
    /// A diagnostic of `severity` with `code`, location `span` and `message`.
    pub fn new(
        severity: Severity,
        code: impl Into<String>,
        span: impl Into<Option<Span>>,
        message: impl Into<String>,
    ) -> Self {
        Diagnostic {
            severity,
            code: code.into(),
            message: message.into(),
            span: span.into(),
            label: None,
            hint: None,
            notes: Vec::new(),
        }
    }

    /// An error with `code` at `span`.
    pub fn error(
        code: impl Into<String>,
        span: impl Into<Option<Span>>,
        message: impl Into<String>,
    ) -> Self {
        Self::new(Severity::Error, code, span, message)
    }

    /// A warning with `code` at `span`.
    pub fn warning(
        code: impl Into<String>,
        span: impl Into<Option<Span>>,
        message: impl Into<String>,
    ) -> Self {
        Self::new(Severity::Warning, code, span, message)
    }

    /// Sets the text printed next to the caret.
    pub fn with_label(mut self, label: impl Into<String>) -> Self {
        self.label = Some(label.into());
        self
    }

    /// Sets the hint.
    pub fn with_hint(mut self, hint: impl Into<String>) -> Self {
        self.hint = Some(hint.into());
        self
    }

    /// Sets the hint if `hint` is `Some`.
    pub fn with_hint_opt(mut self, hint: Option<String>) -> Self {
        if hint.is_some() {
            self.hint = hint;
        }
        self
    }

    /// Adds a secondary location.
    pub fn with_note(mut self, span: impl Into<Option<Span>>, message: impl Into<String>) -> Self {
        self.notes.push(Note {
            span: span.into(),
            message: message.into(),
        });
        self
    }

    /// True for errors.
    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }

    /// Human-readable rendering: `file:line:col: error[CODE]: message`, the source line with a
    /// caret under the span, then `hint: …` and any notes.
    pub fn render(&self, sources: &SourceMap) -> String {
        let mut out = String::new();
        let head = format!(
            "{}[{}]: {}",
            self.severity.as_str(),
            self.code,
            self.message
        );
        render_located(&mut out, sources, self.span, &head, self.label.as_deref());
        if let Some(hint) = &self.hint {
            let _ = writeln!(out, "  = hint: {hint}");
        }
        for note in &self.notes {
            let head = format!("note: {}", note.message);
            render_located(&mut out, sources, note.span, &head, None);
        }
        out
    }

    /// The JSON object of this diagnostic, with file names and line/column resolved.
    pub fn to_json(&self, sources: &SourceMap) -> serde_json::Value {
        let notes: Vec<_> = self
            .notes
            .iter()
            .map(|n| {
                let mut v = location_json(sources, n.span);
                v.insert("message".into(), n.message.clone().into());
                serde_json::Value::Object(v)
            })
            .collect();
        let mut v = serde_json::Map::new();
        v.insert("severity".into(), self.severity.as_str().into());
        v.insert("code".into(), self.code.clone().into());
        v.insert("message".into(), self.message.clone().into());
        v.extend(location_json(sources, self.span));
        v.insert("label".into(), self.label.clone().into());
        v.insert("hint".into(), self.hint.clone().into());
        v.insert("notes".into(), notes.into());
        serde_json::Value::Object(v)
    }
}

fn location_json(
    sources: &SourceMap,
    span: Option<Span>,
) -> serde_json::Map<String, serde_json::Value> {
    let mut v = serde_json::Map::new();
    let resolved = span.and_then(|s| sources.get(s.file).map(|f| (s, f)));
    match resolved {
        Some((s, f)) => {
            let (line, column) = f.line_col(s.start);
            let (end_line, end_column) = f.line_col(s.end);
            v.insert("file".into(), f.name().into());
            v.insert("line".into(), line.into());
            v.insert("column".into(), column.into());
            v.insert("end_line".into(), end_line.into());
            v.insert("end_column".into(), end_column.into());
            v.insert("byte_start".into(), s.start.into());
            v.insert("byte_end".into(), s.end.into());
        }
        None => {
            for k in [
                "file",
                "line",
                "column",
                "end_line",
                "end_column",
                "byte_start",
                "byte_end",
            ] {
                v.insert(k.into(), serde_json::Value::Null);
            }
        }
    }
    v
}

fn render_located(
    out: &mut String,
    sources: &SourceMap,
    span: Option<Span>,
    head: &str,
    label: Option<&str>,
) {
    let Some((span, file)) = span.and_then(|s| sources.get(s.file).map(|f| (s, f))) else {
        let _ = writeln!(out, "{head}");
        return;
    };
    let start = file.floor_char_boundary(span.start);
    let end = file.floor_char_boundary(span.end).max(start);
    let (line, col) = file.line_col(start);
    let _ = writeln!(out, "{}:{line}:{col}: {head}", file.name());
    let text = file.line_text(line - 1);
    let line_start = file.line_start(line - 1);
    let gutter = line.to_string();
    let pad = " ".repeat(gutter.len());
    let _ = writeln!(out, "{gutter} | {text}");
    // Caret line: copy tabs so the caret lines up with the source as printed.
    let before = &file.text()[line_start..start];
    let mut marker: String = before
        .chars()
        .map(|c| if c == '\t' { '\t' } else { ' ' })
        .collect();
    let line_end = line_start + text.len();
    let on_line = file.text().get(start..end.min(line_end)).unwrap_or("");
    let width = on_line.chars().count().max(1);
    marker.push_str(&"^".repeat(width));
    match label {
        Some(l) => {
            let _ = writeln!(out, "{pad} | {marker} {l}");
        }
        None => {
            let _ = writeln!(out, "{pad} | {marker}");
        }
    }
}

/// An ordered collection of diagnostics from one run.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Diagnostics {
    items: Vec<Diagnostic>,
}

impl Diagnostics {
    /// An empty collection.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a diagnostic.
    pub fn push(&mut self, d: Diagnostic) {
        self.items.push(d);
    }

    /// Appends every diagnostic of `other`.
    pub fn append(&mut self, other: Diagnostics) {
        self.items.extend(other.items);
    }

    /// True if any diagnostic is an error.
    pub fn has_errors(&self) -> bool {
        self.items.iter().any(Diagnostic::is_error)
    }

    /// True if any diagnostic has `code`.
    pub fn has_code(&self, code: &str) -> bool {
        self.items.iter().any(|d| d.code == code)
    }

    /// Number of errors.
    pub fn error_count(&self) -> usize {
        self.items.iter().filter(|d| d.is_error()).count()
    }

    /// Number of warnings.
    pub fn warning_count(&self) -> usize {
        self.items.len() - self.error_count()
    }

    /// Number of diagnostics.
    pub fn len(&self) -> usize {
        self.items.len()
    }

    /// True if there is no diagnostic.
    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    /// Iterates over the diagnostics in order.
    pub fn iter(&self) -> std::slice::Iter<'_, Diagnostic> {
        self.items.iter()
    }

    /// The diagnostics as a slice.
    pub fn as_slice(&self) -> &[Diagnostic] {
        &self.items
    }

    /// The diagnostics as a vector.
    pub fn into_vec(self) -> Vec<Diagnostic> {
        self.items
    }

    /// Sorts by location (file, then byte offset; unlocated first), keeping insertion order
    /// for ties.
    pub fn sort(&mut self) {
        self.items
            .sort_by_key(|d| d.span.map(|s| (s.file, s.start, s.end)));
    }

    /// `"2 errors, 1 warning"`-style summary.
    pub fn summary(&self) -> String {
        let plural = |n: usize, w: &str| format!("{n} {w}{}", if n == 1 { "" } else { "s" });
        format!(
            "{}, {}",
            plural(self.error_count(), "error"),
            plural(self.warning_count(), "warning")
        )
    }

    /// Human-readable rendering of all diagnostics, separated by blank lines.
    pub fn render(&self, sources: &SourceMap) -> String {
        self.items
            .iter()
            .map(|d| d.render(sources))
            .collect::<Vec<_>>()
            .join("\n")
    }

    /// JSON array of all diagnostics (the `--format json` output).
    pub fn to_json(&self, sources: &SourceMap) -> serde_json::Value {
        serde_json::Value::Array(self.items.iter().map(|d| d.to_json(sources)).collect())
    }

    /// Pretty-printed JSON array of all diagnostics.
    pub fn render_json(&self, sources: &SourceMap) -> String {
        serde_json::to_string_pretty(&self.to_json(sources)).unwrap_or_else(|_| "[]".into())
    }
}

impl<'a> IntoIterator for &'a Diagnostics {
    type Item = &'a Diagnostic;
    type IntoIter = std::slice::Iter<'a, Diagnostic>;
    fn into_iter(self) -> Self::IntoIter {
        self.items.iter()
    }
}

impl IntoIterator for Diagnostics {
    type Item = Diagnostic;
    type IntoIter = std::vec::IntoIter<Diagnostic>;
    fn into_iter(self) -> Self::IntoIter {
        self.items.into_iter()
    }
}

impl Extend<Diagnostic> for Diagnostics {
    fn extend<I: IntoIterator<Item = Diagnostic>>(&mut self, iter: I) {
        self.items.extend(iter);
    }
}

impl From<Vec<Diagnostic>> for Diagnostics {
    fn from(items: Vec<Diagnostic>) -> Self {
        Diagnostics { items }
    }
}
