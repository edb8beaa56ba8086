//! Checking renders against a folder of reference PNGs: [`Checker`].

use std::path::{Path, PathBuf};

use image::codecs::png::{CompressionType, FilterType, PngEncoder};
use image::{ImageEncoder as _, RgbaImage};
use serde::Serialize;

use super::bless::{BlessPolicy, BLESS_ENV};
use super::compare::compare;
use super::defaults::{bless_hint, default_output_dir};
use super::error::GoldenError;
use super::heatmap::diff_image;
use super::report::Report;
use super::tolerance::Tolerance;

/// Compares images with references stored as `<reference_dir>/<name>.png`.
///
/// - A missing reference is an error ([`GoldenError::MissingReference`]); the actual image
///   goes to `<output_dir>/<name>.actual.png`. References are never created silently.
/// - When the [`BlessPolicy`] selects `name` (by default from `SHADE_BLESS`, see
///   [`BlessPolicy::from_env`]), the reference is written (atomically, as best-compressed
///   lossless PNG) and the comparison with the old reference, if any, is returned. Under CI
///   this is refused ([`GoldenError::BlessInCi`]).
/// - On a mismatch, `<name>.actual.png`, `<name>.diff.png` and `<name>.report.json` are
///   written to `output_dir` ([`GoldenError::Mismatch`]); on a pass, stale ones are removed.
///
/// See the [module docs](super) for an example.
#[derive(Debug, Clone)]
pub struct Checker {
    reference_dir: PathBuf,
    output_dir: PathBuf,
    tolerance: Tolerance,
    adapter_info: Option<String>,
    bless: BlessPolicy,
}

/// What `<name>.report.json` holds.
#[derive(Serialize)]
struct ReportFile<'a> {
    name: &'a str,
    adapter_info: Option<String>,
    reference: String,
    actual: String,
    diff: String,
    tolerance: &'a Tolerance,
    failures: Vec<String>,
    report: &'a Report,
}

impl Checker {
    /// A checker of the references in `reference_dir`, with [`Tolerance::DEFAULT`], the bless
    /// policy of the environment, and artefacts in [`default_output_dir`] (under the target
    /// directory).
    pub fn new(reference_dir: impl Into<PathBuf>) -> Checker {
        Checker {
            reference_dir: reference_dir.into(),
            output_dir: default_output_dir(),
            tolerance: Tolerance::DEFAULT,
            adapter_info: None,
            bless: BlessPolicy::from_env(),
        }
    }

    /// Writes artefacts to `output_dir` instead.
    pub fn output(mut self, output_dir: impl Into<PathBuf>) -> Checker {
        self.output_dir = output_dir.into();
        self
    }

    /// Judges against `tolerance` instead.
    pub fn tolerance(mut self, tolerance: Tolerance) -> Checker {
        self.tolerance = tolerance;
        self
    }

    /// Records `info` (e.g. the GPU adapter's name and driver: `HeadlessGpu::describe`) in
    /// every JSON report. Without it, reports hold `"adapter_info": null`: the checker knows
    /// nothing of devices.
    pub fn adapter_info(mut self, info: impl Into<String>) -> Checker {
        self.adapter_info = Some(info.into());
        self
    }

    /// Uses `policy` instead of the one read from the environment.
    pub fn bless(mut self, policy: BlessPolicy) -> Checker {
        self.bless = policy;
        self
    }

    /// The folder references are read from.
    pub fn reference_dir(&self) -> &Path {
        &self.reference_dir
    }

    /// The folder artefacts are written to.
    pub fn output_dir(&self) -> &Path {
        &self.output_dir
    }

    /// Where the reference for `name` lives (`name` unchecked).
    pub fn reference_path(&self, name: &str) -> PathBuf {
        self.reference_dir.join(format!("{name}.png"))
    }

    fn artefact(&self, name: &str, suffix: &str) -> PathBuf {
        self.output_dir.join(format!("{name}.{suffix}"))
    }

    /// Checks `image` against the reference for `name`; see [`Checker`] for what happens.
    ///
    /// `name` may hold only `[A-Za-z0-9_.-]`, must not be empty and must not start with `.`.
    /// When blessing, the returned report compares with the old reference (with the image
    /// itself when there was none), so its `passed` says whether blessing changed anything.
    pub fn check(&self, name: &str, image: &RgbaImage) -> Result<Report, GoldenError> {
        validate_name(name)?;
        let reference_path = self.reference_path(name);

        if self.bless.applies_to(name) {
            if self.bless.ci {
                return Err(GoldenError::BlessInCi {
                    name: name.to_owned(),
                });
            }
            let old = match load_png(&reference_path) {
                Ok(old) => Some(old),
                Err(GoldenError::Io { source, .. })
                    if source.kind() == std::io::ErrorKind::NotFound =>
                {
                    None
                }
                Err(e) => {
                    log::warn!("golden `{name}`: replacing an unreadable reference: {e}");
                    None
                }
            };
            let report = compare(old.as_ref().unwrap_or(image), image, &self.tolerance);
            write_atomic(
                &reference_path,
                &encode_png(image, CompressionType::Best, &reference_path)?,
            )?;
            let what = match &old {
                None => "new reference",
                Some(_) if report.passed && report.max_delta == 0 => "unchanged reference",
                Some(_) => "changed reference",
            };
            eprintln!("blessed `{name}`: {what} {}", reference_path.display());
            self.remove_artefacts(name, &["actual.png", "diff.png", "report.json"]);
            return Ok(report);
        }

        let reference = match load_png(&reference_path) {
            Ok(r) => r,
            Err(GoldenError::Io { source, .. })
                if source.kind() == std::io::ErrorKind::NotFound =>
            {
                let actual = self.artefact(name, "actual.png");
                write_atomic(&actual, &encode_png(image, CompressionType::Fast, &actual)?)?;
                self.remove_artefacts(name, &["diff.png", "report.json"]);
                let hint = format!(
                    "the rendered image was written to {} for inspection; if it is right, \
                     create the reference: {} ({BLESS_ENV}=1 blesses every image)",
                    actual.display(),
                    bless_hint(name)
                );
                return Err(GoldenError::MissingReference {
                    name: name.to_owned(),
                    path: reference_path,
                    hint,
                });
            }
            Err(e) => return Err(e),
        };

        let report = compare(&reference, image, &self.tolerance);
        if report.passed {
            self.remove_artefacts(name, &["actual.png", "diff.png", "report.json"]);
            return Ok(report);
        }

        let actual = self.artefact(name, "actual.png");
        let diff = self.artefact(name, "diff.png");
        let report_json = self.artefact(name, "report.json");
        write_atomic(&actual, &encode_png(image, CompressionType::Fast, &actual)?)?;
        write_atomic(
            &diff,
            &encode_png(
                &diff_image(&reference, image, &self.tolerance),
                CompressionType::Fast,
                &diff,
            )?,
        )?;
        let file = ReportFile {
            name,
            adapter_info: self.adapter_info.clone(),
            reference: reference_path.display().to_string(),
            actual: actual.display().to_string(),
            diff: diff.display().to_string(),
            tolerance: &self.tolerance,
            failures: report.failures(),
            report: &report,
        };
        let json = serde_json::to_vec_pretty(&file)
            .map_err(|e| GoldenError::io(&report_json, std::io::Error::other(e.to_string())))?;
        write_atomic(&report_json, &json)?;
        Err(GoldenError::Mismatch {
            name: name.to_owned(),
            report: Box::new(report),
            actual,
            diff,
            report_json,
        })
    }

    fn remove_artefacts(&self, name: &str, suffixes: &[&str]) {
        for suffix in suffixes {
            let path = self.artefact(name, suffix);
            match std::fs::remove_file(&path) {
                Ok(()) => log::debug!("removed stale {}", path.display()),
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
                Err(e) => log::warn!("cannot remove stale {}: {e}", path.display()),
            }
        }
    }
}

fn validate_name(name: &str) -> Result<(), GoldenError> {
    let reason = if name.is_empty() {
        Some("it is empty".to_owned())
    } else if name.starts_with('.') {
        Some("it starts with '.'".to_owned())
    } else {
        name.chars()
            .find(|c| !(c.is_ascii_alphanumeric() || matches!(c, '_' | '.' | '-')))
            .map(|c| format!("{c:?} is not one of [A-Za-z0-9_.-]"))
    };
    match reason {
        None => Ok(()),
        Some(reason) => Err(GoldenError::InvalidName {
            name: name.to_owned(),
            reason,
        }),
    }
}

/// Reads a PNG as RGBA8.
fn load_png(path: &Path) -> Result<RgbaImage, GoldenError> {
    let bytes = std::fs::read(path).map_err(|e| GoldenError::io(path, e))?;
    image::load_from_memory_with_format(&bytes, image::ImageFormat::Png)
        .map(|img| img.into_rgba8())
        .map_err(|e| GoldenError::Decode {
            path: path.to_path_buf(),
            message: e.to_string(),
        })
}

/// Encodes losslessly as RGBA8 PNG.
fn encode_png(
    image: &RgbaImage,
    compression: CompressionType,
    path: &Path,
) -> Result<Vec<u8>, GoldenError> {
    let mut out = Vec::new();
    PngEncoder::new_with_quality(&mut out, compression, FilterType::Adaptive)
        .write_image(
            image.as_raw(),
            image.width(),
            image.height(),
            image::ExtendedColorType::Rgba8,
        )
        .map_err(|e| GoldenError::Decode {
            path: path.to_path_buf(),
            message: format!("cannot encode PNG: {e}"),
        })?;
    Ok(out)
}

/// Writes `bytes` to `path` via a temporary file in the same folder and a rename
/// ([`crate::output::write_atomically`]), creating the folder first.
fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), GoldenError> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    std::fs::create_dir_all(dir).map_err(|e| GoldenError::io(dir, e))?;
    crate::output::write_atomically(path, bytes)
        .map_err(|e| GoldenError::io(path, std::io::Error::other(e.to_string())))
}

#[cfg(test)]
#[path = "checker_tests.rs"]
mod tests;
