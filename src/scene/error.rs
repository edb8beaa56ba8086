//! Errors of the scene readers, each naming the file, the place in it and the key.

use std::ops::Range;
use std::path::PathBuf;

/// What can go wrong reading a scene.
#[non_exhaustive]
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The file could not be read.
    #[error("{}: cannot read the scene file: {source}", path.display())]
    Io {
        /// The scene file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The file is not valid TOML.
    #[error("{}:{line}:{column}: TOML syntax error: {message}", path.display())]
    Syntax {
        /// The scene file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What the TOML parser said.
        message: String,
    },
    /// A key is unknown, missing, of the wrong type, or its value breaks a rule.
    #[error("{}:{line}:{column}: `{key}`: {message}", path.display())]
    Invalid {
        /// The scene file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// Dotted path of the key, e.g. `light[2].cone_deg` or `material.red.ka`.
        key: String,
        /// The rule it breaks, with the allowed range.
        message: String,
    },
    /// A value of a scene (built in code, or changed since it was read) breaks a rule of
    /// [`Scene::validate`](super::Scene::validate).
    #[error("`{key}`: {message}")]
    Value {
        /// Dotted path of the key as a scene file names it, e.g. `light[2].cone_deg`.
        key: String,
        /// The rule it breaks, with the allowed range.
        message: String,
    },
    /// The scene file lies outside the root reads are confined to ([`super::Scene::load_within`]).
    #[error("{}: {outside}", path.display())]
    OutsideRoot {
        /// The scene file.
        path: PathBuf,
        /// Where it resolves, and the root.
        outside: crate::files::Outside,
    },
}

/// Finds 1-based line and column of a byte offset.
pub(crate) fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let column = before[line_start..].chars().count() + 1;
    (line, column)
}

/// The dotted key path at a byte offset: the enclosing table header (with the index of an array of
/// tables) and, when the line holds `key = value`, the key.
pub(crate) fn key_at(text: &str, offset: usize) -> String {
    let offset = offset.min(text.len());
    let line_start = text[..offset].rfind('\n').map_or(0, |i| i + 1);
    let line_end = text[offset..].find('\n').map_or(text.len(), |i| offset + i);
    let line = text[line_start..line_end].trim();
    let mut table = String::new();
    let mut counts: Vec<(String, usize)> = Vec::new();
    let header_region = if line.starts_with('[') {
        &text[..line_end]
    } else {
        &text[..line_start]
    };
    for l in header_region.lines().map(str::trim) {
        if let Some(name) = l.strip_prefix("[[").and_then(|r| r.split("]]").next()) {
            let name = name.trim().to_string();
            let n = match counts.iter_mut().find(|(k, _)| *k == name) {
                Some((_, c)) => {
                    *c += 1;
                    *c
                }
                None => {
                    counts.push((name.clone(), 0));
                    0
                }
            };
            table = format!("{name}[{n}]");
        } else if let Some(name) = l.strip_prefix('[').and_then(|r| r.split(']').next()) {
            table = name.trim().to_string();
        }
    }
    let key = if line.starts_with('[') {
        None
    } else {
        line.split_once('=')
            .map(|(k, _)| k.trim().trim_matches('"').to_string())
    };
    match (table.is_empty(), key) {
        (true, Some(k)) => k,
        (false, Some(k)) => format!("{table}.{k}"),
        (_, None) => table,
    }
}

/// For serde's "unknown field `x`, expected one of `a`, `b`" (or "unknown variant ..."), the
/// message with "; did you mean `y`?" added when one of the expected names is close to `x`.
pub(crate) fn with_suggestion(message: &str) -> String {
    let Some(rest) = message
        .strip_prefix("unknown field `")
        .or_else(|| message.strip_prefix("unknown variant `"))
    else {
        return message.to_string();
    };
    let Some((unknown, expected)) = rest.split_once('`') else {
        return message.to_string();
    };
    let candidates: Vec<&str> = expected.split('`').skip(1).step_by(2).collect();
    #[cfg(not(feature = "scene-files"))]
    let nearest = |_: &str, _: &[&str]| -> Option<&str> { None };
    match nearest(unknown, &candidates) {
        Some(best) => format!("{message}; did you mean `{best}`?"),
        None => message.to_string(),
    }
}

/// The candidate closest to `word`: one that starts with it (or it with the candidate), else the
/// one within an edit distance of max(2, len / 3).
#[cfg(feature = "scene-files")]
fn nearest<'a>(word: &str, candidates: &[&'a str]) -> Option<&'a str> {
    let w = word.to_ascii_lowercase();
    if let Some(c) = candidates
        .iter()
        .find(|c| w.len() >= 2 && (c.starts_with(&w) || w.starts_with(**c)))
    {
        return Some(c);
    }
    let limit = (w.chars().count() / 3).max(2);
    candidates
        .iter()
        .map(|c| (strsim::levenshtein(&w, c), *c))
        .filter(|(d, _)| *d <= limit)
        .min_by_key(|(d, _)| *d)
        .map(|(_, c)| c)
}

/// Builds an [`SceneError::Invalid`] for a span of `text`.
pub(crate) fn invalid_at(
    path: &std::path::Path,
    text: &str,
    span: Range<usize>,
    message: impl Into<String>,
) -> SceneError {
    let (line, column) = line_column(text, span.start);
    SceneError::Invalid {
        path: path.to_path_buf(),
        line,
        column,
        key: key_at(text, span.start),
        message: message.into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_and_column_are_one_based() {
        let t = "a = 1\nbb = 2\n";
        assert_eq!(line_column(t, 0), (1, 1));
        assert_eq!(line_column(t, 6), (2, 1));
        assert_eq!(line_column(t, 11), (2, 6));
    }

    #[cfg(feature = "scene-files")]
    #[test]
    fn unknown_names_get_the_nearest_suggestion() {
        let m = "unknown field `fov`, expected one of `eye`, `target`, `up`, `fov_y_deg`, `near`, `far`";
        assert!(
            with_suggestion(m).ends_with("did you mean `fov_y_deg`?"),
            "{}",
            with_suggestion(m)
        );
        let m = "unknown field `colour`, expected one of `kind`, `position`, `color`, `intensity`";
        assert!(with_suggestion(m).ends_with("did you mean `color`?"));
        let m = "unknown variant `gourad`, expected one of `flat`, `gouraud`, `phong`";
        assert!(with_suggestion(m).ends_with("did you mean `gouraud`?"));
        let m = "unknown field `zzzzzz`, expected one of `eye`, `target`";
        assert_eq!(with_suggestion(m), m);
        // A long word may be a third of its length away: 11 letters, 3 edits.
        let m = "unknown field `innr_con_dg`, expected one of `cone_deg`, `inner_cone_deg`";
        assert!(with_suggestion(m).ends_with("did you mean `inner_cone_deg`?"));
    }

    #[test]
    fn key_path_names_array_index() {
        let t = "[[light]]\nkind = \"point\"\n[[light]]\nkind = \"spot\"\ncone_deg = 400\n";
        let off = t.find("cone_deg").unwrap();
        assert_eq!(key_at(t, off), "light[1].cone_deg");
        assert_eq!(
            key_at(t, t.find("[[light]]\nkind = \"spot\"").unwrap()),
            "light[1]"
        );
        let t = "[material.red]\nka = 2\n";
        assert_eq!(key_at(t, t.find("ka").unwrap()), "material.red.ka");
    }
}
