//! Why a golden check did not pass: [`GoldenError`].

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::report::Report;

/// A golden check that failed or could not be made.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum GoldenError {
    /// The name has characters other than `[A-Za-z0-9_.-]`, or is empty.
    #[error("invalid golden image name {name:?}: {reason}")]
    InvalidName {
        /// The name given.
        name: String,
        /// What is wrong with it.
        reason: String,
    },
    /// There is no reference image yet; the actual image was written for inspection.
    #[error("no reference image for `{name}` at {}\n{hint}", path.display())]
    MissingReference {
        /// The check's name.
        name: String,
        /// Where the reference was looked for.
        path: PathBuf,
        /// Where the actual image was written, and how to create the reference.
        hint: String,
    },
    /// Blessing was asked for while running under CI (`CI` is set).
    #[error(
        "refusing to bless `{name}`: CI is set; references must be blessed locally \
         (unset SHADE_BLESS in CI)"
    )]
    BlessInCi {
        /// The check's name.
        name: String,
    },
    /// The image differs from its reference beyond the tolerance; artefacts were written.
    #[error("{}", mismatch_message(.name, .report, .reference, .actual, .diff, .report_json))]
    Mismatch {
        /// The check's name.
        name: String,
        /// The comparison's figures.
        report: Box<Report>,
        /// The reference compared with (boxed, to keep the error small).
        reference: Box<Path>,
        /// Where the actual image was written.
        actual: PathBuf,
        /// Where the heat map ([`diff_image`](super::diff_image)) was written.
        diff: PathBuf,
        /// Where the JSON report was written.
        report_json: PathBuf,
    },
    /// An accept (or a bless) would overwrite a reference that another adapter rendered.
    #[error(
        "refusing to replace {}: it was rendered by {theirs}, this run by {ours}; a reference \
         belongs to one adapter (pass --force to replace it anyway, or keep this adapter's \
         references in a folder of their own)",
        reference.display()
    )]
    OtherAdapter {
        /// The reference.
        reference: PathBuf,
        /// What its sidecar says rendered it (`unknown` without one).
        theirs: String,
        /// What rendered the image offered in its place.
        ours: String,
    },
    /// A case's rules are malformed (the message names the file, key and range), or given twice.
    #[error("{0}")]
    Rules(String),
    /// Several checks failed ([`Collector`](super::Collector)): each error, in order.
    #[error("{} golden checks failed:\n\n{}", .0.len(), several(.0))]
    Several(Vec<GoldenError>),
    /// Reading or writing a file failed.
    #[error("I/O error on {}: {source}", path.display())]
    Io {
        /// The file or folder concerned.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A reference could not be decoded (or an image encoded) as PNG.
    #[error("cannot decode {}: {message}", path.display())]
    Decode {
        /// The file concerned.
        path: PathBuf,
        /// What the decoder said.
        message: String,
    },
}

impl GoldenError {
    pub(crate) fn io(path: &Path, source: std::io::Error) -> GoldenError {
        GoldenError::Io {
            path: path.to_path_buf(),
            source,
        }
    }
}

fn several(errors: &[GoldenError]) -> String {
    errors
        .iter()
        .enumerate()
        .map(|(i, e)| format!("{}. {e}", i + 1))
        .collect::<Vec<_>>()
        .join("\n\n")
}

fn mismatch_message(
    name: &str,
    report: &Report,
    reference: &Path,
    actual: &Path,
    diff: &Path,
    report_json: &Path,
) -> String {
    // How to bless or accept the new image, where this runs (under CI: download and accept).
    let run_dir = actual.parent().unwrap_or(Path::new("."));
    let fix = super::defaults::fix_hint(name, run_dir, super::BlessPolicy::from_env().ci, false);
    let mut s = format!(
        "golden image `{name}` does not match its reference {}",
        reference.display()
    );
    s.push_str("\nbroken rules:");
    for f in report.failures() {
        let _ = write!(s, "\n  - {f}");
    }
    for line in report.to_string().lines() {
        let _ = write!(s, "\n  {line}");
    }
    let _ = write!(
        s,
        "\nactual: {}\ndiff:   {} (dark grey: equal; light grey: within the tolerance; red to \
         yellow: beyond it, scaled to the worst)\nreport: {}\nif the change is intended: {fix}",
        actual.display(),
        diff.display(),
        report_json.display(),
    );
    s
}
