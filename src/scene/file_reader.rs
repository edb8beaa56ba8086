//! What the scene-file readers share: the file being read (its text, path and root) and errors
//! that point into it. `file.rs` reads a scene with it and `material_file.rs` a material; each
//! adds its own methods, and neither uses the other's.

use std::path::Path;

use super::error::invalid_at;
use super::SceneError;

/// One scene file being read.
pub(super) struct FileReader<'a> {
    /// The file's text.
    pub(super) text: &'a str,
    /// The file's path, for errors and relative paths.
    pub(super) path: &'a Path,
    /// The folder files it names must stay within, if any.
    pub(super) root: Option<&'a Path>,
}

impl FileReader<'_> {
    /// An error at byte range `span` of the file: its line, column and `msg`.
    pub(super) fn err<T>(
        &self,
        span: std::ops::Range<usize>,
        msg: impl Into<String>,
    ) -> Result<T, SceneError> {
        Err(invalid_at(self.path, self.text, span, msg))
    }
}
