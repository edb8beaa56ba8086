//! Error against cost: how far flat, Gouraud and Phong shading are from the exact image, and
//! what each costs, measured on this machine (`shade report`).
//!
//! - [`analytic`]: the exact reference, a CPU f64 renderer of the analytic sphere, torus and
//!   square that the built-in meshes approximate, with the same camera, lights and equation
//!   ([`crate::lighting`]).
//! - [`sweep`]: the scenes and the sets of them swept ([`SweepSpec::full`],
//!   [`SweepSpec::quick`]); [`run_sweep`] runs one into [`Row`]s.
//! - [`metrics`]: RMSE, max, 99th percentile and PSNR in linear space over the pixels covered in
//!   both images, silhouette mismatch apart, and how much of a highlight is kept.
//! - [`timing`]: first-draw time, warm wall time per frame, GPU time from timestamp queries.
//! - [`analysis`]: Pareto fronts, convergence slopes, the cheapest setting meeting a PSNR
//!   budget, where Gouraud loses the highlight.
//! - [`output`] and [`plots`]: the table, `report.csv`, `report.json`, `findings.md` and the
//!   PNG plots.
//! - [`texture`]: texture filtering (nearest, bilinear, mipmapped) on a receding checker against
//!   a 16× supersampled f64 reference: `texture.csv`, `texture.json`.
//! - [`shadows`]: shadow maps (light kind × resolution × filter) against the exact visibility of
//!   the analytic reference: `shadows.csv`, `shadows.json`, and [`shadow_plots`]'
//!   `shadows-error-vs-time.png`.
//!
//! ```no_run
//! use shade::report::{analysis, output, plots, run_sweep, sweep::SweepSpec, timing::Bench};
//!
//! let gpu = shade::HeadlessGpu::with_timestamps()?;
//! let bench = Bench::new(&gpu)?;
//! let rows = run_sweep(&SweepSpec::quick(), &bench, &mut |_| {})?;
//! let findings = analysis::Findings::new(&rows, analysis::PSNR_BUDGET);
//! let dir = std::path::Path::new("report");
//! output::write_files(dir, &rows, &findings, bench.adapter())?;
//! plots::draw_all(dir, &rows, &findings)?;
//! # Ok::<(), shade::report::ReportError>(())
//! ```

pub mod analysis;
pub mod analytic;
pub mod metrics;
pub mod output;
pub mod plots;
mod runner;
pub mod shadow_plots;
pub mod shadows;
pub mod sweep;
pub mod texture;
pub mod timing;

pub use runner::{run_sweep, Progress, Row};
pub use sweep::SweepSpec;

use crate::RenderError;

/// What can go wrong making a report.
#[non_exhaustive]
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// Rendering on the GPU failed.
    #[error(transparent)]
    Render(#[from] RenderError),
    /// The scene has something the reference renderer cannot draw.
    #[error("not supported by the analytic reference: {message}")]
    Unsupported {
        /// What and where.
        message: String,
    },
    /// The scene is inconsistent.
    #[error("invalid scene: {message}")]
    InvalidScene {
        /// What and where.
        message: String,
    },
    /// An output file could not be written or read.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: std::path::PathBuf,
        /// What failed.
        message: String,
    },
    /// A plot could not be drawn.
    #[error("plot {name}: {message}")]
    Plot {
        /// The plot's file name.
        name: String,
        /// What failed.
        message: String,
    },
}
