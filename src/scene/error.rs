//! Scene errors that name the file, the place and what was expected.

use std::path::{Path, PathBuf};

/// A scene that cannot be loaded.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}{}: {message}", file.display(), location(*line_col, field))]
pub struct SceneError {
    /// The scene file.
    pub file: PathBuf,
    /// 1-based line and column, where known.
    pub line_col: Option<(usize, usize)>,
    /// Dotted field path (`wing.strips`), where known.
    pub field: Option<String>,
    /// What is wrong and what was expected.
    pub message: String,
}

fn location(line_col: Option<(usize, usize)>, field: &Option<String>) -> String {
    let mut s = String::new();
    if let Some((l, c)) = line_col {
        s.push_str(&format!(":{l}:{c}"));
    }
    if let Some(f) = field {
        s.push_str(&format!(": field `{f}`"));
    }
    s
}

pub use crate::toml_place::{line_col, locate, split_index};

/// Builder for errors about one scene file.
#[derive(Debug, Clone)]
pub struct ErrorContext<'a> {
    /// The file.
    pub file: &'a Path,
    /// Its text.
    pub src: &'a str,
}

impl ErrorContext<'_> {
    /// An error at a field, located in the source when possible.
    pub fn field(&self, field: &str, message: impl Into<String>) -> SceneError {
        SceneError {
            file: self.file.to_path_buf(),
            line_col: locate(self.src, field),
            field: Some(field.to_string()),
            message: message.into(),
        }
    }
}
