//! Checking every image of a test before failing: [`Collector`].

use image::RgbaImage;

use super::checker::Checker;
use super::error::GoldenError;
use super::report::Report;
use super::rules::Rules;

/// A [`Checker`] that keeps going: each [`check`](Self::check) records its failure instead of
/// returning it, and [`finish`](Self::finish) fails once with all of them
/// ([`GoldenError::Several`]), so one broken image does not hide the rest of a test.
///
/// Dropping a collector that holds failures without calling `finish` panics with them (unless
/// the thread is already panicking), so none is lost.
///
/// ```
/// use image::{Rgba, RgbaImage};
/// use shade::golden::{BlessPolicy, Checker, GoldenError};
///
/// let dir = tempfile::tempdir().unwrap();
/// let checker = Checker::new(dir.path().join("refs"))
///     .output(dir.path().join("out"))
///     .bless(BlessPolicy::NEVER);
/// let mut all = checker.collect();
/// for name in ["first", "second"] {
///     all.check(name, &RgbaImage::from_pixel(4, 4, Rgba([9, 9, 9, 255])));
/// }
/// match all.finish() {
///     Err(GoldenError::Several(errors)) => assert_eq!(errors.len(), 2), // both missing
///     other => panic!("{other:?}"),
/// }
/// ```
#[derive(Debug)]
pub struct Collector {
    checker: Checker,
    failures: Vec<GoldenError>,
    reports: Vec<Report>,
}

impl Checker {
    /// A [`Collector`] over this checker.
    #[must_use]
    pub fn collect(&self) -> Collector {
        Collector {
            checker: self.clone(),
            failures: Vec::new(),
            reports: Vec::new(),
        }
    }
}

impl Collector {
    /// Checks `image` as [`Checker::check`] does; the report on a pass, `None` on a failure
    /// (kept for [`finish`](Self::finish)).
    pub fn check(&mut self, name: &str, image: &RgbaImage) -> Option<Report> {
        self.check_with(name, image, None)
    }

    /// [`check`](Self::check) under `rules`, as [`Checker::check_with`].
    pub fn check_with(
        &mut self,
        name: &str,
        image: &RgbaImage,
        rules: Option<&Rules>,
    ) -> Option<Report> {
        match self
            .checker
            .check_with(name, image, rules)
            .map(|o| o.report)
        {
            Ok(report) => {
                self.reports.push(report.clone());
                Some(report)
            }
            Err(e) => {
                self.failures.push(e);
                None
            }
        }
    }

    /// How many checks failed so far.
    #[must_use]
    pub fn failures(&self) -> usize {
        self.failures.len()
    }

    /// The reports of every passing check, or every failure at once: the one error itself when
    /// there is one, [`GoldenError::Several`] when there are more.
    ///
    /// # Errors
    ///
    /// When any check failed.
    pub fn finish(mut self) -> Result<Vec<Report>, GoldenError> {
        let mut failures = std::mem::take(&mut self.failures);
        match failures.len() {
            0 => Ok(std::mem::take(&mut self.reports)),
            1 => Err(failures.remove(0)),
            _ => Err(GoldenError::Several(failures)),
        }
    }

    /// [`finish`](Self::finish), panicking with every failure's message.
    ///
    /// # Panics
    ///
    /// When any check failed (at the caller's line).
    #[track_caller]
    pub fn assert(self) -> Vec<Report> {
        match self.finish() {
            Ok(reports) => reports,
            Err(e) => panic!("{e}"),
        }
    }
}

impl Drop for Collector {
    fn drop(&mut self) {
        if !self.failures.is_empty() && !std::thread::panicking() {
            let failures = std::mem::take(&mut self.failures);
            panic!(
                "a golden Collector was dropped without finish(): {}",
                GoldenError::Several(failures)
            );
        }
    }
}
