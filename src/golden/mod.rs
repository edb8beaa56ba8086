//! Golden-image testing: compare renders with reference PNGs, with a tolerance, a heat map
//! of the differences and a JSON report. Usable without the rest of `shade`.
//!
//! - [`compare`]: the pure comparison of two RGBA8 images under a [`Tolerance`], giving a
//!   [`Report`] (figures, [`Report::passed`] and [`Report::failures`]).
//! - [`Rules`]: per-case rules, a [`Tolerance`] with [`Mask`]s (ignored rectangles, or judged
//!   with their own limits) and the backends a case runs on, read from TOML with the feature
//!   `scene-files`; [`compare_with`] and [`diff_image_with`] honour them.
//! - [`diff_image`]: a heat map of where and how much two images differ, equal pixels, pixels
//!   within the tolerance and pixels beyond it each drawn apart.
//! - [`Checker`]: references in a folder (`<reference_dir>/<name>.png`), artefacts
//!   (`<name>.actual.png`, `<name>.diff.png`, `<name>.report.json`) in an output folder (by
//!   default under the target directory: [`default_output_dir`]), blessing through
//!   `SHADE_BLESS` ([`BlessPolicy`]), refused under `CI`, each blessed file named on stderr.
//! - [`assert_golden!`](crate::assert_golden): `Checker::check` that panics with a readable
//!   message on failure and returns the [`Report`] otherwise.
//! - With the crate feature `flip`, [`Tolerance::flip`] adds perceptual (NVIDIA FLIP) limits.
//!
//! To create or update references, run the tests with `SHADE_BLESS=1` (every name) or
//! `SHADE_BLESS=name1,name2`. References are never created silently.
//!
//! ```
//! use image::{Rgba, RgbaImage};
//! use shade::golden::{BlessPolicy, Checker, GoldenError, Tolerance};
//!
//! let dir = tempfile::tempdir().unwrap();
//! let dir = dir.path();
//! let render = RgbaImage::from_pixel(16, 16, Rgba([30, 60, 90, 255]));
//! let checker = Checker::new(dir.join("refs"))
//!     .output(dir.join("out"))
//!     .tolerance(Tolerance::DEFAULT)
//!     .adapter_info("doc example".to_owned())
//!     .bless(BlessPolicy::NEVER);
//!
//! // No reference yet: an error that says how to create one.
//! let err = checker.check("flat", &render).unwrap_err();
//! assert!(matches!(err, GoldenError::MissingReference { .. }));
//! assert!(err.to_string().contains("SHADE_BLESS=flat"));
//!
//! // Bless it (as `SHADE_BLESS=flat` would), then it passes.
//! checker.clone().bless(BlessPolicy::names(["flat"])).check("flat", &render)?;
//! let report = shade::assert_golden!(checker, "flat", render);
//! assert_eq!(report.max_delta, 0);
//!
//! // A large change fails, leaving the actual image, a heat map and a JSON report.
//! let mut changed = render.clone();
//! changed.put_pixel(3, 4, Rgba([255, 60, 90, 255]));
//! match checker.check("flat", &changed) {
//!     Err(GoldenError::Mismatch { report, diff, .. }) => {
//!         assert_eq!(report.bad_bbox, Some([3, 4, 3, 4]));
//!         assert!(diff.exists());
//!     }
//!     other => panic!("expected a mismatch, got {other:?}"),
//! }
//! # Ok::<(), GoldenError>(())
//! ```

mod accept;
mod bless;
mod case;
mod checker;
mod collector;
mod compare;
mod defaults;
mod error;
#[cfg(feature = "flip")]
mod flip;
#[cfg(all(feature = "gpu", feature = "scene-files"))]
mod folder;
mod heatmap;
pub mod html;
pub mod junit;
mod legend;
mod overlap;
mod record;
pub mod references;
mod report;
pub mod results;
mod rules;
#[cfg(feature = "scene-files")]
mod rules_file;
#[cfg(test)]
mod rules_tests;
mod tolerance;
#[cfg(feature = "gpu")]
mod verify;

pub use bless::{BlessPolicy, BlessSelection, BLESS_ENV};
pub use case::{case_of, skipped_case};
pub use checker::{Checker, Outcome};
pub use collector::Collector;
pub use compare::{compare, compare_with};
pub use defaults::default_output_dir;
pub use error::GoldenError;
#[cfg(feature = "flip")]
pub use flip::{flip_map, flip_score};
#[cfg(all(feature = "gpu", feature = "scene-files"))]
pub use folder::{check_folder, FolderCheck, FolderError};
pub use heatmap::{diff_image, diff_image_with};
pub use overlap::{check_overlapped, Drawn, QUEUED_IMAGES};
pub use references::Provenance;
pub use report::{FlipScore, PixelDiff, Report, WORST_PIXELS};
pub use results::{Case, Figures, Images, Results, Status, RESULTS_FILE};
pub use rules::{Mask, MaskTolerance, Rules, RulesError, BACKEND_NAMES};
pub use tolerance::{FlipThresholds, Tolerance};
#[cfg(feature = "gpu")]
pub use verify::VerifyFailure;

/// Checks an image with a [`golden::Checker`](crate::golden::Checker); panics on failure.
///
/// `assert_golden!(checker, name, image)` calls `checker.check(name, &image)`, panics with
/// the [`GoldenError`](crate::golden::GoldenError)'s message (figures, broken rules, artefact
/// paths, how to bless) on `Err`, and evaluates to the [`Report`](crate::golden::Report)
/// otherwise. `checker` and `image` may be values or references.
///
/// ```
/// use image::{Rgba, RgbaImage};
/// use shade::golden::{BlessPolicy, Checker};
///
/// let dir = tempfile::tempdir().unwrap();
/// let dir = dir.path();
/// let checker = Checker::new(dir.join("refs"))
///     .output(dir.join("out"))
///     .bless(BlessPolicy::ALL);
/// let image = RgbaImage::from_pixel(2, 2, Rgba([1, 2, 3, 255]));
/// let report = shade::assert_golden!(&checker, "tiny", &image); // blesses
/// assert!(report.passed);
/// let report = shade::assert_golden!(checker.bless(BlessPolicy::NEVER), "tiny", image);
/// assert!(report.passed);
/// ```
#[macro_export]
macro_rules! assert_golden {
    ($checker:expr, $name:expr, $image:expr $(,)?) => {
        match $crate::golden::Checker::check(&$checker, $name, &$image) {
            ::std::result::Result::Ok(report) => report,
            ::std::result::Result::Err(err) => ::std::panic!("{}", err),
        }
    };
}

/// Verifies a scene against the f64 reference with a [`golden::Checker`](crate::golden::Checker)
/// (no stored image); panics on failure with the sentence that names the wrong term and the
/// artefacts' paths.
///
/// `assert_verified!(checker, gpu, name, scene)` calls `checker.verify(&gpu.device,
/// &gpu.queue, name, &scene)` (`gpu` a [`HeadlessGpu`](crate::HeadlessGpu) or anything with
/// `device` and `queue` fields) and evaluates to the [`Verdict`](crate::verify::Verdict).
///
/// ```no_run
/// let gpu = shade::HeadlessGpu::new().unwrap();
/// let checker = shade::golden::Checker::new("tests/golden");
/// let verdict = shade::assert_verified!(checker, gpu, "demo", shade::Scene::demo());
/// assert!(verdict.passed);
/// ```
#[cfg(feature = "gpu")]
#[macro_export]
macro_rules! assert_verified {
    ($checker:expr, $gpu:expr, $name:expr, $scene:expr $(,)?) => {
        match $crate::golden::Checker::verify(&$checker, &$gpu.device, &$gpu.queue, $name, &$scene)
        {
            ::std::result::Result::Ok(verdict) => verdict,
            ::std::result::Result::Err(err) => ::std::panic!("{}", err),
        }
    };
}

#[cfg(test)]
pub(crate) mod test_util {
    use image::{Rgba, RgbaImage};
    use std::path::PathBuf;

    /// A deterministic, varied test image (channels within 20..220, opaque).
    pub(crate) fn pattern(w: u32, h: u32) -> RgbaImage {
        RgbaImage::from_fn(w, h, |x, y| {
            Rgba([
                (x * 7 % 200 + 20) as u8,
                (y * 11 % 200 + 20) as u8,
                ((x + y) * 3 % 200 + 20) as u8,
                255,
            ])
        })
    }

    /// A fresh, empty folder (its path, and the `tempfile::TempDir` that removes it on drop).
    pub(crate) struct TempDir(pub(crate) PathBuf, #[allow(dead_code)] tempfile::TempDir);

    impl TempDir {
        pub(crate) fn new(tag: &str) -> TempDir {
            let dir = tempfile::Builder::new()
                .prefix(&format!("shade-golden-{tag}-"))
                .tempdir()
                .unwrap();
            TempDir(dir.path().to_path_buf(), dir)
        }
    }
}
