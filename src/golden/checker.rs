//! Checking renders against a folder of reference PNGs: [`Checker`].

use std::path::{Path, PathBuf};

use image::codecs::png::{CompressionType, FilterType, PngEncoder};
use image::{ImageEncoder as _, RgbaImage};
use serde::Serialize;

use super::bless::BlessPolicy;
use super::compare::compare_with;
use super::defaults::default_output_dir;
use super::error::GoldenError;
use super::heatmap::diff_image_with;
use super::record::{record, Context, Verdict};
use super::references::{Provenance, References};
use super::report::Report;
use super::rules::Rules;
use super::tolerance::Tolerance;

/// Compares images with references stored as `<reference_dir>/<name>.png`.
///
/// - A run on a known backend ([`backend`](Self::backend)) compares with the variant
///   `<reference_dir>/<name>@<backend>.png` where it exists (`cube@gl.png`), else with the base.
/// - A missing reference is an error ([`GoldenError::MissingReference`]); the actual image
///   goes to `<output_dir>/<name>.actual.png`. References are never created silently.
/// - When the [`BlessPolicy`] selects `name` (by default from `SHADE_BLESS`, see
///   [`BlessPolicy::from_env`]), the reference is written (atomically, as best-compressed
///   lossless PNG) with its sidecar `<reference>.json` ([`Provenance`]), and the comparison with
///   the old reference, if any, is returned. A base reference rendered on another backend is
///   not overwritten: the run's own variant is written instead. Under CI this is refused
///   ([`GoldenError::BlessInCi`]). Each write is named on stderr, past the test harness's
///   capture.
/// - On a mismatch, `<name>.actual.png`, `<name>.diff.png` and `<name>.report.json` are
///   written to `output_dir` ([`GoldenError::Mismatch`]); on a pass, stale ones are removed.
/// - Every check is recorded in `<output_dir>/results.json` (as `shade check` writes it), so
///   `shade check --merge`, `--accept` and `--review` read `cargo test` goldens too; see
///   [`record`](Self::record).
///
/// See the [module docs](super) for an example.
#[derive(Debug, Clone)]
pub struct Checker {
    reference_dir: PathBuf,
    output_dir: PathBuf,
    tolerance: Tolerance,
    pub(crate) adapter_info: Option<String>,
    backend: Option<String>,
    bless: BlessPolicy,
    record: bool,
}

/// What [`Checker::check_detailed`] found.
#[non_exhaustive]
#[derive(Debug, Clone)]
pub struct Outcome {
    /// The comparison (when blessing: with the old reference, or with the image itself; when
    /// skipped: of the image with itself).
    pub report: Report,
    /// The reference written, when the check blessed.
    pub blessed: Option<PathBuf>,
    /// Not compared: the case's rules name other backends than the checker's.
    pub skipped: bool,
}

/// What `<name>.report.json` holds.
#[derive(Serialize)]
struct ReportFile<'a> {
    name: &'a str,
    adapter_info: Option<String>,
    backend: Option<&'a str>,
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
            backend: None,
            bless: BlessPolicy::from_env(),
            record: true,
        }
    }

    /// Writes artefacts to `output_dir` instead.
    #[must_use]
    pub fn output(mut self, output_dir: impl Into<PathBuf>) -> Checker {
        self.output_dir = output_dir.into();
        self
    }

    /// Judges against `tolerance` instead.
    #[must_use]
    pub fn tolerance(mut self, tolerance: Tolerance) -> Checker {
        self.tolerance = tolerance;
        self
    }

    /// Records `info` (e.g. the GPU adapter's name and driver: `HeadlessGpu::describe`) in
    /// every JSON report and reference sidecar. Without it, reports hold
    /// `"adapter_info": null`: the checker knows nothing of devices.
    #[must_use]
    pub fn adapter_info(mut self, info: impl Into<String>) -> Checker {
        self.adapter_info = Some(info.into());
        self
    }

    /// Names the wgpu backend the images come from, in lower case (`HeadlessGpu::backend`:
    /// `vulkan`, `gl`, …): references `<name>@<backend>.png` are then preferred, and blessing
    /// over a base reference from another backend writes that variant.
    #[must_use]
    pub fn backend(mut self, backend: impl Into<String>) -> Checker {
        self.backend = Some(backend.into());
        self
    }

    /// Uses `policy` instead of the one read from the environment.
    #[must_use]
    pub fn bless(mut self, policy: BlessPolicy) -> Checker {
        self.bless = policy;
        self
    }

    /// Whether each check is recorded in `<output_dir>/<name>.case.json` and the folder's
    /// `results.json` (on by default; `shade check` keeps its own).
    #[must_use]
    pub fn record(mut self, record: bool) -> Checker {
        self.record = record;
        self
    }

    /// The folder references are read from.
    pub fn reference_dir(&self) -> &Path {
        &self.reference_dir
    }

    /// Where a case with no reference image (a verified scene) is recorded, or `None` when
    /// this checker records nothing ([`record`](Self::record)).
    #[cfg(feature = "gpu")]
    pub(super) fn recording(&self) -> Option<Context<'_>> {
        self.record.then(|| Context {
            out: &self.output_dir,
            refs: &self.reference_dir,
            adapter: self.adapter_info.as_deref(),
            backend: self.backend.as_deref(),
            tolerance: self.tolerance,
            reference: PathBuf::new(),
            fix: String::new(),
        })
    }

    /// The folder artefacts are written to.
    pub fn output_dir(&self) -> &Path {
        &self.output_dir
    }

    /// The bless policy in force.
    pub fn bless_policy(&self) -> &BlessPolicy {
        &self.bless
    }

    pub(crate) fn references(&self) -> References<'_> {
        References {
            dir: &self.reference_dir,
            backend: self.backend.as_deref(),
        }
    }

    /// The reference `name` is compared with (`name` unchecked): the run's backend variant
    /// `<name>@<backend>.png` where it exists, else `<name>.png`.
    pub fn reference_path(&self, name: &str) -> PathBuf {
        self.references().used(name)
    }

    /// Where blessing or accepting `name` writes; see [`Checker`].
    ///
    /// # Errors
    ///
    /// When the base reference's sidecar cannot be read.
    pub fn bless_path(&self, name: &str) -> Result<PathBuf, GoldenError> {
        self.references().target(name)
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
        self.check_detailed(name, image).map(|o| o.report)
    }

    /// [`check`](Self::check), saying also whether, and where, it blessed.
    ///
    /// # Errors
    ///
    /// As [`check`](Self::check).
    pub fn check_detailed(&self, name: &str, image: &RgbaImage) -> Result<Outcome, GoldenError> {
        self.check_with(name, image, None)
    }

    /// [`check_detailed`](Self::check_detailed) under `rules` (a scene file's `[check]`, read
    /// by [`Rules::from_scene_toml`]) instead of the checker's tolerance. Without them, a
    /// sidecar `<reference_dir>/<name>.check.toml` is read where it exists (crate feature
    /// `scene-files`); a case with both is an error. A case whose rules name other backends
    /// than this checker's is skipped ([`Outcome::skipped`]).
    ///
    /// # Errors
    ///
    /// As [`check`](Self::check), and [`GoldenError::Rules`] for a bad sidecar or one beside
    /// `rules`.
    pub fn check_with(
        &self,
        name: &str,
        image: &RgbaImage,
        rules: Option<&Rules>,
    ) -> Result<Outcome, GoldenError> {
        let start = std::time::Instant::now();
        let outcome = self.check_unrecorded(name, image, rules);
        if self.record && validate_name(name).is_ok() {
            let reference = match &outcome {
                Ok((_, Verdict::Blessed)) => self.bless_path(name).ok(),
                _ => None,
            };
            let context = Context {
                out: &self.output_dir,
                refs: &self.reference_dir,
                adapter: self.adapter_info.as_deref(),
                backend: self.backend.as_deref(),
                tolerance: self.tolerance,
                reference: reference.unwrap_or_else(|| self.reference_path(name)),
                fix: self.fix(name, false),
            };
            record(&context, name, &outcome, start.elapsed().as_secs_f64());
        }
        let (report, verdict) = outcome?;
        let blessed = if verdict == Verdict::Blessed {
            Some(self.bless_path(name)?)
        } else {
            None
        };
        Ok(Outcome {
            report,
            blessed,
            skipped: verdict == Verdict::Skipped,
        })
    }

    /// The rules `name` is checked under: `given` (a scene file's `[check]`), or its sidecar
    /// `<reference_dir>/<name>.check.toml`, or the checker's tolerance.
    ///
    /// # Errors
    ///
    /// [`GoldenError::Rules`] for a bad sidecar, one beside `given`, or rules that name backends
    /// when the checker was not told its own ([`backend`](Self::backend)).
    pub fn rules_for(&self, name: &str, given: Option<&Rules>) -> Result<Rules, GoldenError> {
        let rules = self.rules_of(name, given)?;
        if rules.backends.is_some() && self.backend.is_none() {
            return Err(GoldenError::Rules(format!(
                "`{name}`'s rules name the backends it runs on, but the checker does not know its \
                 own: tell it with `.backend(gpu.backend())`"
            )));
        }
        Ok(rules)
    }

    fn rules_of(&self, name: &str, given: Option<&Rules>) -> Result<Rules, GoldenError> {
        let sidecar = self.reference_dir.join(format!("{name}.check.toml"));
        if !sidecar.is_file() {
            return Ok(given.cloned().unwrap_or_else(|| Rules::new(self.tolerance)));
        }
        if given.is_some() {
            return Err(GoldenError::Rules(format!(
                "`{name}` has rules in its scene file and in {}: keep one",
                sidecar.display()
            )));
        }
        #[cfg(feature = "scene-files")]
        {
            let text =
                std::fs::read_to_string(&sidecar).map_err(|e| GoldenError::io(&sidecar, e))?;
            Rules::from_toml_str_over(&text, &sidecar, self.tolerance)
                .map_err(|e| GoldenError::Rules(e.to_string()))
        }
        #[cfg(not(feature = "scene-files"))]
        Err(GoldenError::Rules(format!(
            "{}: reading a rules sidecar needs shade's crate feature `scene-files`",
            sidecar.display()
        )))
    }

    /// [`check`](Self::check) without the record.
    fn check_unrecorded(
        &self,
        name: &str,
        image: &RgbaImage,
        rules: Option<&Rules>,
    ) -> Result<(Report, Verdict), GoldenError> {
        validate_name(name)?;
        let rules = self.rules_for(name, rules)?;
        if let Some(backend) = &self.backend {
            if !rules.runs_on(backend) {
                let report = compare_with(image, image, &rules);
                return Ok((report, Verdict::Skipped));
            }
        }
        let reference_path = self.reference_path(name);
        let exists = reference_path.is_file();
        if self.bless.applies_to(name) || (!exists && self.bless.writes(name, false, true)) {
            return self.bless_one(name, image, &rules);
        }

        let reference = match load_png(&reference_path) {
            Ok(r) => r,
            Err(GoldenError::Io { source, .. })
                if source.kind() == std::io::ErrorKind::NotFound =>
            {
                let actual = self.artefact(name, "actual.png");
                write_atomic(&actual, &encode_png(image, CompressionType::Fast, &actual)?)?;
                self.remove_artefacts(
                    name,
                    &["diff.png", "report.json", "reference.png", "flip.png"],
                );
                let hint = format!(
                    "the rendered image was written to {} for inspection; if it is right, \
                     create the reference: {}",
                    actual.display(),
                    self.fix(name, true)
                );
                return Err(GoldenError::MissingReference {
                    name: name.to_owned(),
                    path: reference_path,
                    hint,
                });
            }
            Err(e) => return Err(e),
        };

        let report = compare_with(&reference, image, &rules);
        if report.passed {
            self.remove_artefacts(
                name,
                &[
                    "actual.png",
                    "diff.png",
                    "report.json",
                    "reference.png",
                    "flip.png",
                ],
            );
            return Ok((report, Verdict::Compared));
        }
        if self.bless.writes(name, true, true) {
            return self.bless_one(name, image, &rules);
        }

        let actual = self.artefact(name, "actual.png");
        let diff = self.artefact(name, "diff.png");
        let report_json = self.artefact(name, "report.json");
        write_atomic(&actual, &encode_png(image, CompressionType::Fast, &actual)?)?;
        write_atomic(
            &diff,
            &encode_png(
                &diff_image_with(&reference, image, &rules),
                CompressionType::Fast,
                &diff,
            )?,
        )?;
        #[cfg(feature = "flip")]
        {
            let flip = self.artefact(name, "flip.png");
            let map = super::flip::flip_map(&reference, image);
            write_atomic(&flip, &encode_png(&map, CompressionType::Fast, &flip)?)?;
        }
        let file = ReportFile {
            name,
            adapter_info: self.adapter_info.clone(),
            backend: self.backend.as_deref(),
            reference: reference_path.display().to_string(),
            actual: actual.display().to_string(),
            diff: diff.display().to_string(),
            tolerance: &rules.tolerance,
            failures: report.failures(),
            report: &report,
        };
        let json = serde_json::to_vec_pretty(&file)
            .map_err(|e| GoldenError::io(&report_json, std::io::Error::other(e.to_string())))?;
        write_atomic(&report_json, &json)?;
        Err(GoldenError::Mismatch {
            name: name.to_owned(),
            report: Box::new(report),
            reference: reference_path.into_boxed_path(),
            actual,
            diff,
            report_json,
        })
    }

    /// Writes `image` as `name`'s reference (where [`bless_path`](Self::bless_path) says), with
    /// its sidecar, naming it on stderr; the report compares with the old one.
    fn bless_one(
        &self,
        name: &str,
        image: &RgbaImage,
        rules: &Rules,
    ) -> Result<(Report, Verdict), GoldenError> {
        if self.bless.ci {
            // Refused, but the image is kept for `shade check --accept` on a machine that may.
            let actual = self.artefact(name, "actual.png");
            write_atomic(&actual, &encode_png(image, CompressionType::Fast, &actual)?)?;
            return Err(GoldenError::BlessInCi {
                name: name.to_owned(),
            });
        }
        let target = self.bless_path(name)?;
        let base = self.references().base(name);
        if target != base && load_png(&base).is_ok_and(|b| &b == image) {
            // This backend renders what the base holds: no variant of its own is needed.
            tell(&format!(
                "blessed `{name}`: unchanged reference {} (this backend renders it exactly)",
                base.display()
            ));
            self.remove_artefacts(name, &["actual.png", "diff.png", "report.json"]);
            return Ok((compare_with(image, image, rules), Verdict::Compared));
        }
        let old = match load_png(&target) {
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
        let report = compare_with(old.as_ref().unwrap_or(image), image, rules);
        self.write_reference(&target, image, "bless")?;
        let what = match &old {
            None => "new reference",
            Some(_) if report.passed && report.max_delta == 0 => "unchanged reference",
            Some(_) => "changed reference",
        };
        tell(&format!("blessed `{name}`: {what} {}", target.display()));
        self.remove_artefacts(
            name,
            &["actual.png", "diff.png", "report.json", "reference.png"],
        );
        Ok((report, Verdict::Blessed))
    }

    /// Writes `image` to `target` with the sidecar of this checker's adapter and backend.
    pub(crate) fn write_reference(
        &self,
        target: &Path,
        image: &RgbaImage,
        written_by: &str,
    ) -> Result<(), GoldenError> {
        write_atomic(target, &encode_png(image, CompressionType::Best, target)?)?;
        Provenance::new(self.adapter_info.clone(), self.backend.clone(), written_by).write(target)
    }

    /// How to act on `name`'s failure, where this runs: bless (locally), or accept the
    /// actual image of this run (locally, or from CI's uploaded output folder).
    pub(crate) fn fix(&self, name: &str, missing: bool) -> String {
        super::defaults::fix_hint(name, &self.output_dir, self.bless.ci, missing)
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

/// Writes `line` to the process's standard error directly, so that a test harness capturing
/// `eprintln!` still shows it.
fn tell(line: &str) {
    use std::io::Write as _;
    let _ = writeln!(std::io::stderr(), "{line}");
}

pub(crate) fn validate_name(name: &str) -> Result<(), GoldenError> {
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
pub(crate) fn load_png(path: &Path) -> Result<RgbaImage, GoldenError> {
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
