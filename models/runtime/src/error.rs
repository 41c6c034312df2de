//! The one error type of the crate; every message says what was expected and what came.

use std::fmt;
use std::path::PathBuf;

#[derive(Debug)]
pub enum ModelError {
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    Config(String),
    Hash {
        file: String,
        expected: String,
        found: String,
    },
    Shape {
        what: String,
        expected: Vec<usize>,
        found: Vec<usize>,
    },
    Tract {
        what: String,
        message: String,
    },
}

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ModelError::Io { path, source } => write!(f, "Cannot read {}: {source}", path.display()),
            ModelError::Config(message) => write!(f, "Invalid selection config: {message}"),
            ModelError::Hash { file, expected, found } => {
                write!(f, "Expected sha256 {expected} for {file} but was {found}")
            }
            ModelError::Shape { what, expected, found } => {
                write!(f, "Expected shape {expected:?} for {what} but was {found:?}")
            }
            ModelError::Tract { what, message } => write!(f, "tract failed on {what}: {message}"),
        }
    }
}

impl std::error::Error for ModelError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            ModelError::Io { source, .. } => Some(source),
            _ => None,
        }
    }
}

pub type Result<T> = std::result::Result<T, ModelError>;

pub(crate) fn tract_error(what: &str, err: impl fmt::Debug) -> ModelError {
    ModelError::Tract {
        what: what.to_string(),
        message: format!("{err:?}"),
    }
}
