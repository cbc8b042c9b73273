//! The program file (`program.json`): what `wbc-compile -o` writes and any runtime reads, with
//! nothing but this crate. Bounds that are infinite are written as `"inf"` / `"-inf"`
//! ([`crate::bound`]); the format version is checked before anything else is read, so an old
//! file gets a clear error instead of a field-by-field mismatch.

use crate::program::{Program, PROGRAM_VERSION};

/// Why a program file could not be written or read.
#[derive(Debug, thiserror::Error)]
pub enum ProgramFileError {
    /// Not JSON, or not a program of this version's shape.
    #[error("program file: {0}")]
    Json(#[from] serde_json::Error),
    /// Written by another version of the compiler.
    #[error(
        "program file: format version {found}, this runtime reads version {expected}; \
         recompile the task file with this version's wbc-compile"
    )]
    Version {
        /// The file's version.
        found: u64,
        /// [`PROGRAM_VERSION`].
        expected: u32,
    },
    /// The file has no `version` field.
    #[error("program file: no `version` field (is this a wbc program?)")]
    NoVersion,
}

/// The program as pretty-printed JSON.
pub fn to_string(program: &Program) -> Result<String, ProgramFileError> {
    Ok(serde_json::to_string_pretty(program)?)
}

/// Reads a program written by [`to_string`], refusing other format versions.
pub fn from_str(text: &str) -> Result<Program, ProgramFileError> {
    #[derive(serde::Deserialize)]
    struct Header {
        version: Option<u64>,
    }
    let header: Header = serde_json::from_str(text)?;
    match header.version {
        None => return Err(ProgramFileError::NoVersion),
        Some(v) if v != u64::from(PROGRAM_VERSION) => {
            return Err(ProgramFileError::Version {
                found: v,
                expected: PROGRAM_VERSION,
            })
        }
        Some(_) => {}
    }
    Ok(serde_json::from_str(text)?)
}

/// Reads a program file from disk ([`from_str`]); I/O errors are reported with the path.
pub fn read(path: &std::path::Path) -> Result<Program, ReadError> {
    let text = std::fs::read_to_string(path).map_err(|error| ReadError::Io {
        path: path.into(),
        error,
    })?;
    from_str(&text).map_err(|error| ReadError::File {
        path: path.into(),
        error,
    })
}

/// [`read`]'s error: the path and what went wrong.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// The file could not be read.
    #[error("{}: {error}", path.display())]
    Io {
        /// The file.
        path: std::path::PathBuf,
        /// What the system said.
        error: std::io::Error,
    },
    /// The file is not a program of this version.
    #[error("{}: {error}", path.display())]
    File {
        /// The file.
        path: std::path::PathBuf,
        /// What is wrong with it.
        error: ProgramFileError,
    },
}
