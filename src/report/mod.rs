//! Error against cost: how far flat, Gouraud and Phong shading are from the exact image, and
//! what each costs, measured on this machine (`shade report`; docs/report.md).
//!
//! - [`Measurement`]: the whole report — the modes' sweep ([`SweepSpec`]), texture filtering and
//!   shadow maps ([`ShadowSpec`]) — measured on a [`Bench`], read back, printed and written.
//! - [`reference_image`]: the exact reference, a CPU f64 renderer of the analytic sphere,
//!   torus, square and cube that the built-in meshes approximate, with the same camera, lights
//!   and equation ([`crate::lighting`]); [`error_figures`] compares an image with it.
//! - [`run_sweep`]: one sweep alone, into [`Row`]s.
//!
//! Inside (private): `sweep` (the scenes swept), `metrics` (RMSE, percentiles, PSNR over the
//! pixels covered in both images), `timing`, `analysis` (Pareto fronts, convergence slopes, the
//! cheapest setting meeting a PSNR budget), `tables` and `plots` (the files), `filtering`
//! (texture filters against a 16× supersampled reference) and `shadows` with `shadow_plots`.
//!
//! ```no_run
//! use shade::report::{Bench, Measurement, ShadowSpec, SweepSpec, PSNR_BUDGET};
//!
//! let gpu = shade::HeadlessGpu::with_timestamps()?;
//! let bench = Bench::new(&gpu)?;
//! let report = Measurement::measure(&SweepSpec::quick(), &ShadowSpec::quick(), &bench, &mut |_| {})?;
//! print!("{}", report.text(PSNR_BUDGET, false));
//! report.write(std::path::Path::new("report"), PSNR_BUDGET)?;
//! # Ok::<(), shade::report::ReportError>(())
//! ```

mod analysis;
mod analytic;
mod blending;
mod filtering;
mod measurement;
mod metrics;
mod plots;
mod runner;
mod shadow_plots;
mod shadows;
mod sweep;
mod tables;
mod timing;

pub use analysis::{least_squares, PSNR_BUDGET};
pub use analytic::reference_image;
pub use blending::BlendRow;
pub use filtering::TextureRow;
pub use measurement::{Measurement, Step, TEXTURE_SIZE};
pub use metrics::{error_figures, ErrorFigures, LinearImage};
pub use runner::{run_sweep, Progress, Row};
pub use shadows::{ShadowRow, ShadowSpec};
pub use sweep::SweepSpec;
pub use timing::{shadow_pass_pair, Bench};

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

#[cfg(test)]
mod shadows_tests;
#[cfg(test)]
mod tests;
