//! `wbc.CompileError`: the compiler's diagnostics as a Python exception, every error with its
//! file, line, column, code, message and hint.

use pyo3::prelude::*;
use pyo3::types::PyList;
use wbc::spec::{Diagnostics, SourceMap};

pyo3::create_exception!(
    wbc,
    CompileError,
    pyo3::exceptions::PyValueError,
    "A task file that does not compile: `str(e)` is the rendered report, `e.diagnostics` the \
     list of `Diagnostic`s (errors and warnings)."
);

/// One finding of the compiler.
#[pyclass(module = "wbc", frozen, get_all)]
struct Diagnostic {
    /// `"error"` or `"warning"`.
    severity: String,
    /// Stable code, e.g. `"E101"`.
    code: String,
    /// One-line description.
    message: String,
    /// File of the location (`None` without a location).
    file: Option<String>,
    /// One-based line.
    line: Option<usize>,
    /// One-based column (characters).
    col: Option<usize>,
    /// Text printed next to the caret.
    label: Option<String>,
    /// How to fix it.
    hint: Option<String>,
}

#[pymethods]
impl Diagnostic {
    fn __repr__(&self) -> String {
        let at = match (&self.file, self.line, self.col) {
            (Some(f), Some(l), Some(c)) => format!("{f}:{l}:{c}: "),
            _ => String::new(),
        };
        let hint = self
            .hint
            .as_deref()
            .map(|h| format!(" (hint: {h})"))
            .unwrap_or_default();
        format!(
            "{at}{}[{}]: {}{hint}",
            self.severity, self.code, self.message
        )
    }
}

/// The `CompileError` of `d`.
pub fn compile_error(py: Python<'_>, d: &Diagnostics, sources: &SourceMap) -> PyErr {
    let err = CompileError::new_err(d.render(sources));
    let items: Vec<Diagnostic> = d
        .iter()
        .map(|x| {
            let loc = x.span.and_then(|s| {
                let f = sources.get(s.file)?;
                let (line, col) = f.line_col(s.range().start);
                Some((f.name().to_string(), line, col))
            });
            Diagnostic {
                severity: x.severity.as_str().to_string(),
                code: x.code.clone(),
                message: x.message.clone(),
                file: loc.as_ref().map(|l| l.0.clone()),
                line: loc.as_ref().map(|l| l.1),
                col: loc.as_ref().map(|l| l.2),
                label: x.label.clone(),
                hint: x.hint.clone(),
            }
        })
        .collect();
    let list = items
        .into_iter()
        .map(|i| Py::new(py, i))
        .collect::<PyResult<Vec<_>>>()
        .and_then(|v| PyList::new(py, v));
    match list {
        Ok(l) => match err.value(py).setattr("diagnostics", l) {
            Ok(()) => err,
            Err(e) => e,
        },
        Err(e) => e,
    }
}

/// Adds `CompileError` and `Diagnostic` to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("CompileError", m.py().get_type::<CompileError>())?;
    m.add_class::<Diagnostic>()
}
