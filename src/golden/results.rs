//! What a run of golden checks found, as `<out>/results.json`: written by `shade check` and by a
//! [`Checker`](super::Checker) in Rust tests, read back by `shade check --merge`, `--accept` and
//! `--review`, and turned into the HTML report, JUnit XML and CI annotations.

use std::path::{Component, Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::error::GoldenError;
use super::tolerance::Tolerance;

/// The file each run writes into its output folder.
pub const RESULTS_FILE: &str = "results.json";

/// How one case fared.
#[non_exhaustive]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    /// Within the tolerance of its reference.
    Pass,
    /// Beyond it.
    Fail,
    /// No reference.
    Missing,
    /// A missing or changed reference was written (`--bless`).
    Blessed,
    /// The reference could not be read, or an artefact not written.
    Error,
    /// Not run here: its rules name other backends (`backends = [...]`).
    Skipped,
}

impl Status {
    /// Whether the run fails because of this case.
    #[must_use]
    pub fn is_failure(self) -> bool {
        matches!(self, Status::Fail | Status::Missing | Status::Error)
    }

    /// A word for people.
    #[must_use]
    pub fn label(self) -> &'static str {
        match self {
            Status::Pass => "passed",
            Status::Fail => "failed",
            Status::Missing => "missing reference",
            Status::Blessed => "blessed",
            Status::Error => "error",
            Status::Skipped => "skipped",
        }
    }
}

/// The comparison's figures (from [`Report`](super::Report)).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Figures {
    /// Compared width and height.
    pub size: (u32, u32),
    /// `Some((reference, actual))` sizes when they differ.
    pub size_mismatch: Option<((u32, u32), (u32, u32))>,
    /// Largest channel delta.
    pub max_delta: u8,
    /// Pixels beyond the per-channel delta.
    pub bad_pixels: u64,
    /// Their fraction of the image.
    pub bad_fraction: f64,
    /// Where they are, `[x0, y0, x1, y1]` inclusive.
    pub bad_bbox: Option<[u32; 4]>,
    /// The worst pixel.
    pub worst: Option<(u32, u32)>,
}

impl Figures {
    /// The figures of `report`.
    #[must_use]
    pub fn of(report: &super::Report) -> Figures {
        Figures {
            size: (report.width, report.height),
            size_mismatch: report.size_mismatch,
            max_delta: report.max_delta,
            bad_pixels: report.bad_pixels,
            bad_fraction: report.bad_fraction,
            bad_bbox: report.bad_bbox,
            worst: report.worst.first().map(|p| (p.x, p.y)),
        }
    }

    /// One line of figures.
    #[must_use]
    pub fn summary(&self) -> String {
        format!(
            "max delta {}, {} bad pixel{} ({:.4} %)",
            self.max_delta,
            self.bad_pixels,
            if self.bad_pixels == 1 { "" } else { "s" },
            self.bad_fraction * 100.0
        )
    }
}

/// The images shown for a case, as paths relative to the folder of the results file.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Images {
    /// A copy of the reference compared with.
    pub reference: Option<String>,
    /// The rendered image.
    pub actual: Option<String>,
    /// The heat map ([`diff_image`](super::diff_image)).
    pub diff: Option<String>,
    /// The FLIP error map (crate feature `flip`).
    #[serde(default)]
    pub flip: Option<String>,
}

impl Images {
    /// Each image that is set, mutably.
    pub fn iter_mut(&mut self) -> impl Iterator<Item = &mut String> {
        [
            &mut self.reference,
            &mut self.actual,
            &mut self.diff,
            &mut self.flip,
        ]
        .into_iter()
        .flatten()
    }
}

/// One case's outcome (a scene of `shade check`, or a name given to [`Checker::check`]).
///
/// [`Checker::check`]: super::Checker::check
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Case {
    /// The case's name (a scene's file stem): its reference is `<refs>/<name>.png`, or a
    /// variant `<refs>/<name>@<backend>.png`.
    pub name: String,
    /// The scene file as given (empty for a Rust test's image).
    pub scene: String,
    /// How it fared.
    pub status: Status,
    /// Why it failed (the broken rules), or what was written; empty for a pass.
    pub message: String,
    /// The comparison's figures, where one was made.
    pub figures: Option<Figures>,
    /// Its images, as paths relative to the folder of the results file.
    pub images: Images,
    /// Seconds spent rendering and comparing.
    pub seconds: f64,
    /// The reference file compared with, or the one a bless or accept would write.
    #[serde(default)]
    pub reference: Option<String>,
    /// How to act on a failure: the accept or bless command that fits where it ran.
    #[serde(default)]
    pub fix: Option<String>,
    /// A case verified against the f64 reference (`shade verify`, [`Checker::verify`]) rather
    /// than compared with a stored image: what it left besides its composite's images. Such a
    /// case has no reference to accept.
    ///
    /// [`Checker::verify`]: super::Checker::verify
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub verified: Option<Verified>,
}

/// What a verified case left: its verdict and the images of each guilty term, as paths
/// relative to the folder of the results file.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Verified {
    /// `NAME.verdict.json`: the figures of every term.
    pub verdict: Option<String>,
    /// The images of each term blamed for a failure.
    #[serde(default)]
    pub terms: Vec<TermFiles>,
}

/// The three images of one guilty term of a verified case.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TermFiles {
    /// The term in words ("specular of light 1 (spot)").
    pub name: String,
    /// The GPU's image of the term.
    pub gpu: String,
    /// The reference's.
    pub reference: String,
    /// Their heat map against the term's bound.
    pub heat: String,
}

impl Verified {
    /// Each file named, mutably.
    pub fn files_mut(&mut self) -> impl Iterator<Item = &mut String> {
        self.verdict.iter_mut().chain(
            self.terms
                .iter_mut()
                .flat_map(|t| [&mut t.gpu, &mut t.reference, &mut t.heat]),
        )
    }
}

impl Case {
    /// A passing case named `name` with nothing else known yet.
    #[must_use]
    pub fn new(name: &str) -> Case {
        Case {
            name: name.to_owned(),
            scene: String::new(),
            status: Status::Pass,
            message: String::new(),
            figures: None,
            images: Images::default(),
            seconds: 0.0,
            reference: None,
            fix: None,
            verified: None,
        }
    }

    /// Every file the case names (its images, and a verified case's verdict and term images),
    /// mutably: what a merge copies.
    pub fn files_mut(&mut self) -> impl Iterator<Item = &mut String> {
        self.images
            .iter_mut()
            .chain(self.verified.iter_mut().flat_map(Verified::files_mut))
    }
}

/// A whole run (or a merge of runs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Results {
    /// The adapter that rendered (each shard's, joined, after a merge).
    pub adapter: String,
    /// The wgpu backend that rendered, lower case (`vulkan`, `gl`, …), where known.
    #[serde(default)]
    pub backend: Option<String>,
    /// The folder of references, absolute, where known: where `--accept` writes by default.
    #[serde(default)]
    pub refs: Option<String>,
    /// The run's tolerance (cases may have their own rules).
    pub tolerance: Tolerance,
    /// `Some((k, n))` for one shard of n.
    pub shard: Option<(u32, u32)>,
    /// Cases in name order.
    pub cases: Vec<Case>,
}

impl Results {
    /// Cases of `status`.
    #[must_use]
    pub fn count(&self, status: Status) -> usize {
        self.cases.iter().filter(|c| c.status == status).count()
    }

    /// Whether any case fails the run.
    #[must_use]
    pub fn failed(&self) -> bool {
        self.cases.iter().any(|c| c.status.is_failure())
    }

    /// "3 scenes: 1 passed, 1 failed, 1 missing reference".
    #[must_use]
    pub fn summary(&self) -> String {
        let parts: Vec<String> = [
            Status::Pass,
            Status::Fail,
            Status::Missing,
            Status::Blessed,
            Status::Error,
            Status::Skipped,
        ]
        .iter()
        .filter(|s| self.count(**s) > 0)
        .map(|s| {
            let n = self.count(*s);
            let plural = match s {
                Status::Missing if n > 1 => "missing references",
                Status::Error if n > 1 => "errors",
                _ => s.label(),
            };
            format!("{n} {plural}")
        })
        .collect();
        let n = self.cases.len();
        format!(
            "{n} scene{}: {}",
            if n == 1 { "" } else { "s" },
            if parts.is_empty() {
                "none".to_owned()
            } else {
                parts.join(", ")
            }
        )
    }

    /// Writes `dir/results.json` (atomically).
    ///
    /// # Errors
    ///
    /// When the file cannot be written.
    pub fn write(&self, dir: &Path) -> Result<(), GoldenError> {
        let path = dir.join(RESULTS_FILE);
        let json = serde_json::to_vec_pretty(self)
            .map_err(|e| GoldenError::io(&path, std::io::Error::other(e.to_string())))?;
        std::fs::create_dir_all(dir).map_err(|e| GoldenError::io(dir, e))?;
        crate::output::write_atomically(&path, &json)
            .map_err(|e| GoldenError::io(&path, std::io::Error::other(e.to_string())))
    }

    /// Reads `dir/results.json` as it is.
    ///
    /// # Errors
    ///
    /// [`GoldenError::Io`] when it cannot be read, [`GoldenError::Decode`] when it is not a
    /// results file.
    pub fn read(dir: &Path) -> Result<Results, GoldenError> {
        let path = dir.join(RESULTS_FILE);
        let text = std::fs::read_to_string(&path).map_err(|e| GoldenError::io(&path, e))?;
        serde_json::from_str(&text).map_err(|e| GoldenError::Decode {
            path: path.clone(),
            message: format!("not a shade results file: {e}"),
        })
    }
}

/// `target` as a path relative to the folder `from` (both created if missing, and made absolute
/// first).
///
/// # Errors
///
/// When either cannot be created or resolved.
pub fn relative_path(from: &Path, target: &Path) -> Result<PathBuf, GoldenError> {
    let absolute = |p: &Path| -> Result<PathBuf, GoldenError> {
        std::fs::create_dir_all(p).map_err(|e| GoldenError::io(p, e))?;
        p.canonicalize().map_err(|e| GoldenError::io(p, e))
    };
    let (from, target) = (absolute(from)?, absolute(target)?);
    let from: Vec<Component> = from.components().collect();
    let target: Vec<Component> = target.components().collect();
    let common = from.iter().zip(&target).take_while(|(a, b)| a == b).count();
    let mut out = PathBuf::new();
    for _ in common..from.len() {
        out.push("..");
    }
    for c in &target[common..] {
        out.push(c.as_os_str());
    }
    Ok(out)
}

/// A relative path written with `/`, as a URL in the report wants it.
#[must_use]
pub fn to_url(path: &Path) -> String {
    path.components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect::<Vec<_>>()
        .join("/")
}
