//! What a `shade check` run found, as written to `<out>/results.json` and read back by `--merge`.

use std::path::{Component, Path, PathBuf};

use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};
use shade::golden::Tolerance;

/// The file each run writes into its output folder.
pub const RESULTS_FILE: &str = "results.json";

/// How one scene fared.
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
}

impl Status {
    /// Whether the run fails because of this case.
    pub fn is_failure(self) -> bool {
        matches!(self, Status::Fail | Status::Missing | Status::Error)
    }

    /// A word for people.
    pub fn label(self) -> &'static str {
        match self {
            Status::Pass => "passed",
            Status::Fail => "failed",
            Status::Missing => "missing reference",
            Status::Blessed => "blessed",
            Status::Error => "error",
        }
    }
}

/// The comparison's figures (from [`shade::golden::Report`]).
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
    pub fn of(report: &shade::golden::Report) -> Figures {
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
    pub fn summary(&self) -> String {
        format!(
            "max delta {}, {} bad pixels ({:.4} %)",
            self.max_delta,
            self.bad_pixels,
            self.bad_fraction * 100.0
        )
    }
}

/// The images shown for a case, as paths relative to the folder of the results file.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Images {
    pub reference: Option<String>,
    pub actual: Option<String>,
    pub diff: Option<String>,
}

/// One scene's outcome.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Case {
    /// The scene's name (its file stem): its reference is `<refs>/<name>.png`.
    pub name: String,
    /// The scene file as given.
    pub scene: String,
    pub status: Status,
    /// Why it failed (the broken rules), or what was written; empty for a pass.
    pub message: String,
    /// The comparison's figures, where one was made.
    pub figures: Option<Figures>,
    pub images: Images,
    /// Seconds spent rendering and comparing.
    pub seconds: f64,
}

/// A whole run (or a merge of runs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Results {
    /// The adapter that rendered (each shard's, joined, after a merge).
    pub adapter: String,
    pub tolerance: Tolerance,
    /// `Some((k, n))` for one shard of n.
    pub shard: Option<(u32, u32)>,
    /// Cases in name order.
    pub cases: Vec<Case>,
}

impl Results {
    /// Cases of `status`.
    pub fn count(&self, status: Status) -> usize {
        self.cases.iter().filter(|c| c.status == status).count()
    }

    /// Whether any case fails the run.
    pub fn failed(&self) -> bool {
        self.cases.iter().any(|c| c.status.is_failure())
    }

    /// "3 scenes: 1 passed, 1 failed, 1 missing reference".
    pub fn summary(&self) -> String {
        let parts: Vec<String> = [
            Status::Pass,
            Status::Fail,
            Status::Missing,
            Status::Blessed,
            Status::Error,
        ]
        .iter()
        .filter(|s| self.count(**s) > 0)
        .map(|s| format!("{} {}", self.count(*s), s.label()))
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

    /// Writes `dir/results.json`.
    pub fn write(&self, dir: &Path) -> Result<()> {
        let path = dir.join(RESULTS_FILE);
        let json = serde_json::to_vec_pretty(self)?;
        shade::output::write_atomically(&path, &json)
            .with_context(|| format!("cannot write {}", path.display()))
    }

    /// Reads `dir/results.json`, with its image paths made relative to `to` instead of `dir`.
    pub fn read_relative_to(dir: &Path, to: &Path) -> Result<Results> {
        let path = dir.join(RESULTS_FILE);
        let text = std::fs::read_to_string(&path).map_err(|e| {
            crate::exit::BadInput(format!(
                "{}: cannot read the results of a shard ({e}); run `shade check --out {}` there first",
                path.display(),
                dir.display()
            ))
        })?;
        let mut results: Results = serde_json::from_str(&text).map_err(|e| {
            crate::exit::BadInput(format!(
                "{}: not a shade check results file: {e}",
                path.display()
            ))
        })?;
        let prefix = relative_path(to, dir)?;
        for case in &mut results.cases {
            for image in [
                &mut case.images.reference,
                &mut case.images.actual,
                &mut case.images.diff,
            ]
            .into_iter()
            .flatten()
            {
                *image = to_url(&prefix.join(&*image));
            }
        }
        Ok(results)
    }
}

/// `target` as a path relative to the folder `from` (both made absolute first).
pub fn relative_path(from: &Path, target: &Path) -> Result<PathBuf> {
    let absolute = |p: &Path| -> Result<PathBuf> {
        std::fs::create_dir_all(p).with_context(|| format!("cannot create {}", p.display()))?;
        p.canonicalize()
            .with_context(|| format!("cannot resolve {}", p.display()))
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
pub fn to_url(path: &Path) -> String {
    path.components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect::<Vec<_>>()
        .join("/")
}
