//! Model loading and validation errors.
//!
//! Every error names where it came from (`source`: a file path or `<builtin name>`), the element
//! (a link, joint, actuator, finger or field path) and the problem, so that a user can fix the
//! file without reading code.

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// An error in a hand model or model file.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ModelError {
    /// The file could not be read.
    #[error("{source_name}: cannot read file: {message}")]
    Io {
        source_name: String,
        message: String,
    },
    /// The file is not valid TOML/XML, or a field has the wrong type or is missing.
    #[error("{source_name}: {element}: {message}")]
    Syntax {
        source_name: String,
        element: String,
        message: String,
    },
    /// The description is syntactically fine but inconsistent (unknown parent, cycle, NaN,
    /// lower > upper, unknown unit, duplicate name, ...).
    #[error("{source_name}: {element}: {message}")]
    Invalid {
        source_name: String,
        element: String,
        message: String,
    },
    /// The file's format is not recognised (by extension).
    #[error("{source_name}: unknown model format (expected .toml, .urdf, .xml or .mjcf)")]
    UnknownFormat { source_name: String },
}

impl ModelError {
    /// Shorthand for an [`ModelError::Invalid`].
    pub fn invalid(source: &str, element: impl Into<String>, message: impl Into<String>) -> Self {
        ModelError::Invalid {
            source_name: source.to_string(),
            element: element.into(),
            message: message.into(),
        }
    }
    /// Shorthand for a [`ModelError::Syntax`].
    pub fn syntax(source: &str, element: impl Into<String>, message: impl Into<String>) -> Self {
        ModelError::Syntax {
            source_name: source.to_string(),
            element: element.into(),
            message: message.into(),
        }
    }
}

/// A non-fatal problem found while loading a model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelWarning {
    /// The element concerned (e.g. `link 'palm_link' visual mesh`).
    pub element: String,
    /// What is wrong and what was done about it.
    pub message: String,
}

impl std::fmt::Display for ModelWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.element, self.message)
    }
}
