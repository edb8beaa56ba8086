//! A whole report as one value: [`Measurement`], measured on a [`Bench`] or read back from the
//! files it wrote, printed as text and written as files and plots.

use std::path::{Path, PathBuf};

use super::analysis::Findings;
use super::blending::BlendRow;
use super::filtering::TextureRow;
use super::runner::{run_sweep, Progress, Row};
use super::shadows::{ShadowRow, ShadowSpec};
use super::sweep::SweepSpec;
use super::timing::Bench;
use super::{blending, filtering, plots, shadow_plots, shadows, tables, ReportError};

/// The size texture filtering is measured at: cheap (four frames and a 16× reference), so the
/// same with `--quick`.
pub const TEXTURE_SIZE: (u32, u32) = (256, 192);

/// Everything one report measured: the shading modes' sweep, texture filtering, shadow maps and
/// alpha blending, and the machine they were measured on.
#[derive(Debug, Clone, Default)]
pub struct Measurement {
    /// The sweep's rows (surface × tessellation × mode × specular × lights).
    pub rows: Vec<Row>,
    /// The machine: the adapter and the CPU cores.
    pub adapter: String,
    /// Texture filtering's rows (empty when not measured).
    pub texture: Vec<TextureRow>,
    /// Shadow maps' rows (empty when not measured).
    pub shadows: Vec<ShadowRow>,
    /// Alpha blending's rows (empty when not measured).
    pub blending: Vec<BlendRow>,
}

/// What a measurement tells its caller as it goes.
#[non_exhaustive]
#[derive(Debug)]
pub enum Step {
    /// A part begins: its name and how many rows it will have.
    Part {
        /// "shading modes", "texture filtering" or "shadow maps", with the image size.
        name: String,
        /// Rows to come.
        rows: u64,
    },
    /// A stage within a part (computing references, preparing a mesh).
    Stage(String),
    /// A row of the current part is done: what it measured.
    Row(String),
}

impl Measurement {
    /// Measures `sweep` and `shadow_spec` (and texture filtering at [`TEXTURE_SIZE`]) on
    /// `bench`, telling `step` as it goes.
    ///
    /// # Errors
    /// A [`ReportError`] from the reference renderer or the GPU.
    pub fn measure(
        sweep: &SweepSpec,
        shadow_spec: &ShadowSpec,
        bench: &Bench,
        step: &mut dyn FnMut(Step),
    ) -> Result<Self, ReportError> {
        step(Step::Part {
            name: "shading modes".into(),
            rows: sweep.row_count(),
        });
        let rows = run_sweep(sweep, bench, &mut |p| match p {
            Progress::Stage(s) => step(Step::Stage(s)),
            Progress::Row(r) => step(Step::Row(format!(
                "{} {} {}",
                r.surface, r.mode, r.segments
            ))),
        })?;
        let (width, height) = TEXTURE_SIZE;
        step(Step::Part {
            name: format!("texture filtering at {width}x{height}"),
            rows: filtering::filters().len() as u64,
        });
        let texture = filtering::run(bench, width, height, sweep.warm_frames)?;
        for r in &texture {
            step(Step::Row(r.filter.clone()));
        }
        step(Step::Part {
            name: format!(
                "shadow maps at {}x{}",
                shadow_spec.width, shadow_spec.height
            ),
            rows: shadow_spec.row_count() as u64,
        });
        let shadows = shadows::run(bench, shadow_spec, sweep.warm_frames, &mut |r| {
            step(Step::Row(format!(
                "{} {} {}²",
                r.light, r.filter, r.resolution
            )));
        })?;
        let (width, height) = blending::SIZE;
        step(Step::Part {
            name: format!("alpha blending at {width}x{height}"),
            rows: 2,
        });
        let blending = blending::run(bench, width, height, sweep.warm_frames)?;
        for r in &blending {
            step(Step::Row(r.case.clone()));
        }
        let adapter = format!(
            "{} on {} CPU core(s)",
            bench.adapter(),
            std::thread::available_parallelism().map_or(1, std::num::NonZero::get)
        );
        Ok(Self {
            rows,
            adapter,
            texture,
            shadows,
            blending,
        })
    }

    /// The measurement a run wrote: `report.json`, and `texture.json`, `shadows.json` and
    /// `blending.json` beside
    /// it when they are there (an older run wrote none; an unreadable one is a warning and its
    /// rows are left out).
    ///
    /// # Errors
    /// [`ReportError::Io`] if `report_json` cannot be read or parsed.
    pub fn read(report_json: &Path) -> Result<Self, ReportError> {
        let (rows, adapter) = tables::read_rows(report_json)?;
        Ok(Self {
            rows,
            adapter,
            texture: read_beside(&report_json.with_file_name("texture.json")),
            shadows: read_beside(&report_json.with_file_name("shadows.json")),
            blending: read_beside(&report_json.with_file_name("blending.json")),
        })
    }

    /// The findings against a PSNR budget of `budget_db`, as Markdown, with every row's table
    /// before them when `tables` is set.
    #[must_use]
    pub fn text(&self, budget_db: f64, with_tables: bool) -> String {
        let findings = Findings::new(&self.rows, budget_db);
        let mut out = String::new();
        if with_tables {
            out.push_str(&tables::table(&self.rows));
        }
        out.push('\n');
        out.push_str(&tables::findings_markdown(&findings, &self.adapter));
        out.push('\n');
        if !self.texture.is_empty() {
            if with_tables {
                out.push_str(&format!("\n{}\n", filtering::table(&self.texture)));
            }
            out.push_str(&format!(
                "{}\n",
                filtering::finding(&self.texture, budget_db)
            ));
        }
        if !self.shadows.is_empty() {
            if with_tables {
                out.push_str(&format!("\n{}\n", shadows::table(&self.shadows)));
            }
            out.push_str(&shadows::finding(&self.shadows, budget_db));
        }
        if !self.blending.is_empty() {
            if with_tables {
                out.push_str(&format!("\n{}\n", blending::table(&self.blending)));
            }
            out.push_str(&blending::finding(&self.blending));
        }
        out
    }

    /// Writes every file of the report into `dir` (created if missing): `report.csv`,
    /// `report.json`, `findings.md` and the error plots; `texture.csv` and `texture.json`;
    /// `shadows.csv`, `shadows.json` and `shadows-error-vs-time.png` (each part only when it has
    /// rows). Returns the files written.
    ///
    /// # Errors
    /// [`ReportError::Io`] or [`ReportError::Plot`] naming the file.
    pub fn write(&self, dir: &Path, budget_db: f64) -> Result<Vec<PathBuf>, ReportError> {
        let findings = Findings::new(&self.rows, budget_db);
        tables::write_files(dir, &self.rows, &findings, &self.adapter)?;
        let mut written: Vec<PathBuf> = ["report.csv", "report.json", "findings.md"]
            .iter()
            .map(|f| dir.join(f))
            .collect();
        written.extend(plots::draw_all(dir, &self.rows, &findings)?);
        if !self.texture.is_empty() {
            filtering::write_files(dir, &self.texture)?;
            written.extend(["texture.csv", "texture.json"].iter().map(|f| dir.join(f)));
        }
        if !self.shadows.is_empty() {
            shadows::write_files(dir, &self.shadows)?;
            written.extend(["shadows.csv", "shadows.json"].iter().map(|f| dir.join(f)));
            written.extend(shadow_plots::draw(dir, &self.shadows, budget_db)?);
        }
        if !self.blending.is_empty() {
            blending::write_files(dir, &self.blending)?;
            written.extend(
                ["blending.csv", "blending.json"]
                    .iter()
                    .map(|f| dir.join(f)),
            );
        }
        Ok(written)
    }
}

/// The rows in a file beside `report.json`; none if it is not there.
fn read_beside<T: serde::de::DeserializeOwned>(path: &Path) -> Vec<T> {
    let Ok(text) = std::fs::read_to_string(path) else {
        return Vec::new();
    };
    serde_json::from_str(&text).unwrap_or_else(|e| {
        log::warn!("{}: {e}; its rows are left out", path.display());
        Vec::new()
    })
}
