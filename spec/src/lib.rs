//! wbc-spec: the task-spec language of wbc — the TOML data model, source spans, diagnostics and
//! every check that needs no URDF.
//!
//! ```
//! let src = r#"
//! stack = "com / posture"
//! [robot]
//! urdf = "talos.urdf"
//! [[contact]]
//! name = "left"
//! frame = "left_sole_link"
//! mu = 0.3
//! half_size = [0.1, 0.065]
//! [[task]]
//! name = "com"
//! kind = "com"
//! kp = 100.0
//! [[task]]
//! name = "posture"
//! kind = "posture"
//! kp = 10.0
//! "#;
//! let mut sources = wbc_spec::SourceMap::new();
//! let (spec, warnings) = wbc_spec::parse_str(src, "balance.toml", &mut sources).unwrap();
//! assert!(warnings.is_empty());
//! assert_eq!(spec.levels.len(), 2);
//! ```
//!
//! The keys are documented in `REFERENCE.md`; [`keys::TABLES`] lists them for tools, and
//! [`schema::json_schema`] turns both into the JSON Schema editors use.

#![warn(missing_docs)]

pub mod codes;
pub mod diagnostic;
pub mod glob;
pub mod keys;
pub mod model;
mod parse;
pub mod schema;
pub mod span;
pub mod suggest;

pub use diagnostic::{Diagnostic, Diagnostics, Note, Severity};
pub use glob::{glob_match, Glob};
pub use model::*;
pub use parse::stack;
pub use span::{FileId, SourceFile, SourceMap, Span, Spanned};
pub use suggest::{did_you_mean, edit_distance};

use std::path::Path;

/// A parsed spec with its warnings, or every diagnostic (errors and warnings) on failure.
pub type LoadResult = Result<(Spec, Diagnostics), Diagnostics>;

/// Reads and checks the spec at `path`, adding the file to `sources` under the path as given.
///
/// On an unreadable file the error holds one [`codes::IO`] diagnostic without a span.
pub fn load(path: impl AsRef<Path>, sources: &mut SourceMap) -> LoadResult {
    let path = path.as_ref();
    match std::fs::read_to_string(path) {
        Ok(text) => parse_path(text, path, sources),
        Err(e) => {
            let mut d = Diagnostics::new();
            d.push(
                Diagnostic::error(
                    codes::IO,
                    None,
                    format!("cannot read spec file `{}`: {e}", path.display()),
                )
                .with_hint("check the path and the file's permissions"),
            );
            Err(d)
        }
    }
}

/// Checks the spec text `source`, shown in diagnostics as `file_name`; `robot.urdf` is
/// resolved relative to `file_name`'s directory.
pub fn parse_str(source: &str, file_name: &str, sources: &mut SourceMap) -> LoadResult {
    parse_path(source.to_string(), Path::new(file_name), sources)
}

fn parse_path(text: String, path: &Path, sources: &mut SourceMap) -> LoadResult {
    let file = sources.add(path.display().to_string(), text);
    let src = sources.get(file).map(SourceFile::text).unwrap_or("");
    match parse::parse_document(src, file, path) {
        (Some(spec), warnings) => Ok((spec, warnings)),
        (None, diags) => Err(diags),
    }
}
