//! The outcome of a comparison: [`Report`], with [`PixelDiff`] and [`FlipScore`].

use std::fmt;

use serde::{Deserialize, Serialize};

use super::tolerance::Tolerance;

/// The most pixels [`Report::worst`] lists.
pub const WORST_PIXELS: usize = 8;

/// One differing pixel, as listed in [`Report::worst`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct PixelDiff {
    /// Column, from the left.
    pub x: u32,
    /// Row, from the top.
    pub y: u32,
    /// The reference's RGBA.
    pub reference: [u8; 4],
    /// The actual image's RGBA.
    pub actual: [u8; 4],
    /// The largest absolute channel difference.
    pub delta: u8,
}

/// FLIP figures over the whole image (per-pixel perceptual error in 0.0..=1.0).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FlipScore {
    /// Mean FLIP error.
    pub mean: f32,
    /// The percentile reported, as a fraction (e.g. `0.99`).
    pub percentile: f32,
    /// The per-pixel error at that percentile (nearest rank, unweighted).
    pub percentile_value: f32,
    /// The largest per-pixel error.
    pub max: f32,
}

/// What [`compare`](super::compare) or [`compare_with`](super::compare_with) found, and whether
/// it is within the [`Tolerance`] (and the [`Mask`](super::Mask)s' limits).
///
/// Pixels under an ignoring mask are left out of every figure but
/// [`masked_pixels`](Self::masked_pixels); the bad-pixel fraction stays relative to the whole
/// compared area, masked pixels included.
///
/// ```
/// use image::{Rgba, RgbaImage};
/// use shade::golden::{compare, Tolerance};
///
/// let reference = RgbaImage::from_pixel(4, 4, Rgba([10, 20, 30, 255]));
/// let mut actual = reference.clone();
/// actual.put_pixel(1, 2, Rgba([10, 25, 30, 255]));
/// let report = compare(&reference, &actual, &Tolerance::DEFAULT);
/// assert_eq!(report.max_delta, 5);
/// assert_eq!(report.bad_bbox, Some([1, 2, 1, 2]));
/// assert!(!report.passed);
/// assert!(report.failures()[0].contains("fraction"));
/// ```
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Report {
    /// Width of the compared area: the images' width, or on a size mismatch the width of
    /// their overlap (the pixel figures then cover only the overlap).
    pub width: u32,
    /// Height of the compared area (see [`width`](Self::width)).
    pub height: u32,
    /// `Some(((reference width, height), (actual width, height)))` when the sizes differ.
    pub size_mismatch: Option<((u32, u32), (u32, u32))>,
    /// The largest channel difference over all pixels (but the ignored ones) and all four RGBA
    /// channels.
    pub max_delta: u8,
    /// How many pixels have a delta above [`Tolerance::per_channel`] (above their mask's
    /// `per_channel`, for pixels under a mask with a tolerance of its own).
    pub bad_pixels: u64,
    /// `bad_pixels` over the compared pixel count, ignored pixels included (0.0 for an empty
    /// image).
    pub bad_fraction: f64,
    /// How many pixels have a delta above the `hard_max` that judges them (the tolerance's, or
    /// their mask's); any fails the comparison.
    #[serde(default)]
    pub hard_max_breaches: u64,
    /// How many pixels were ignored, under masks without a tolerance of their own.
    #[serde(default)]
    pub masked_pixels: u64,
    /// Bounding box `[x0, y0, x1, y1]` (inclusive) of the bad pixels.
    pub bad_bbox: Option<[u32; 4]>,
    /// Up to [`WORST_PIXELS`] differing pixels, largest delta first (ties in scan order).
    pub worst: Vec<PixelDiff>,
    /// FLIP figures, when the tolerance asked for them and the feature `flip` is on.
    pub flip: Option<FlipScore>,
    /// The tolerance judged against.
    pub tolerance: Tolerance,
    /// Whether every rule held; [`failures`](Self::failures) is empty exactly when true.
    pub passed: bool,
}

impl Report {
    /// One sentence per broken rule; empty when the comparison passed.
    pub fn failures(&self) -> Vec<String> {
        let tol = &self.tolerance;
        let mut out = Vec::new();
        if let Some(((rw, rh), (aw, ah))) = self.size_mismatch {
            out.push(format!(
                "size mismatch: reference is {rw}x{rh}, actual is {aw}x{ah}"
            ));
        }
        let n = self.hard_max_breaches;
        let pixels = |n: u64| format!("{n} pixel{}", if n == 1 { "" } else { "s" });
        if n > 0 && self.max_delta > tol.hard_max {
            out.push(format!(
                "max channel delta {} exceeds hard_max {} ({} over the hard_max judging them)",
                self.max_delta,
                tol.hard_max,
                pixels(n)
            ));
        } else if n > 0 {
            out.push(format!(
                "{} under masks exceed their mask's hard_max (max channel delta {})",
                pixels(n),
                self.max_delta
            ));
        }
        if !within(self.bad_fraction, tol.max_bad_fraction) {
            out.push(format!(
                "bad-pixel fraction {:.4} % ({} with delta > {}) exceeds max_bad_fraction {:.4} %",
                self.bad_fraction * 100.0,
                pixels(self.bad_pixels),
                tol.per_channel,
                tol.max_bad_fraction * 100.0
            ));
        }
        if let Some(limit) = tol.max_bad_pixels.filter(|&m| self.bad_pixels > m) {
            out.push(format!(
                "bad-pixel count {} (pixels with delta > {}) exceeds max_bad_pixels {limit}",
                self.bad_pixels, tol.per_channel
            ));
        }
        if let Some(th) = tol.flip {
            match self.flip {
                Some(score) => {
                    if !within(score.mean, th.mean) {
                        out.push(format!(
                            "FLIP mean {:.5} exceeds {:.5}",
                            score.mean, th.mean
                        ));
                    }
                    if !within(score.percentile_value, th.percentile_max) {
                        out.push(format!(
                            "FLIP {} percentile {:.5} exceeds {:.5}",
                            percentile_label(score.percentile),
                            score.percentile_value,
                            th.percentile_max
                        ));
                    }
                }
                None if !cfg!(feature = "flip") => out.push(
                    "FLIP thresholds were requested but shade was built without the `flip` \
                     feature; enable it or remove Tolerance::flip"
                        .to_owned(),
                ),
                None => out.push(
                    "FLIP thresholds were requested but FLIP could not be computed \
                     (the image sizes differ)"
                        .to_owned(),
                ),
            }
        }
        out
    }

    /// The pass rule itself, from the figures and [`Report::tolerance`].
    pub(crate) fn judge(&mut self) {
        self.passed = self.failures().is_empty();
    }
}

/// `value <= limit`, false when either is NaN (so a NaN limit fails).
fn within<T: PartialOrd>(value: T, limit: T) -> bool {
    matches!(
        value.partial_cmp(&limit),
        Some(std::cmp::Ordering::Less | std::cmp::Ordering::Equal)
    )
}

fn percentile_label(p: f32) -> String {
    format!("p{}", (f64::from(p) * 100.0 * 1000.0).round() / 1000.0)
}

impl fmt::Display for Report {
    /// A few lines of figures (no trailing newline).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let tol = &self.tolerance;
        match self.size_mismatch {
            Some(((rw, rh), (aw, ah))) => write!(
                f,
                "size: reference {rw}x{rh}, actual {aw}x{ah} (figures cover the {}x{} overlap)",
                self.width, self.height
            )?,
            None => write!(f, "size: {}x{}", self.width, self.height)?,
        }
        write!(
            f,
            "\nmax channel delta: {} (hard_max {})",
            self.max_delta, tol.hard_max
        )?;
        write!(
            f,
            "\npixels with delta > {}: {} = {:.4} % (max_bad_fraction {:.4} %)",
            tol.per_channel,
            self.bad_pixels,
            self.bad_fraction * 100.0,
            tol.max_bad_fraction * 100.0
        )?;
        if let Some(limit) = tol.max_bad_pixels {
            write!(f, " (max_bad_pixels {limit})")?;
        }
        if self.masked_pixels > 0 {
            write!(f, "\nignored under masks: {} pixels", self.masked_pixels)?;
        }
        if let Some([x0, y0, x1, y1]) = self.bad_bbox {
            write!(
                f,
                "\nbounding box of those pixels: ({x0},{y0})..=({x1},{y1})"
            )?;
        }
        if !self.worst.is_empty() {
            write!(f, "\nworst pixels:")?;
            for p in &self.worst {
                write!(
                    f,
                    "\n  ({}, {}): reference {:?} actual {:?} delta {}",
                    p.x, p.y, p.reference, p.actual, p.delta
                )?;
            }
        }
        if let Some(s) = self.flip {
            write!(
                f,
                "\nFLIP: mean {:.5}, {} {:.5}, max {:.5}",
                s.mean,
                percentile_label(s.percentile),
                s.percentile_value,
                s.max
            )?;
            if let Some(th) = tol.flip {
                write!(
                    f,
                    " (limits: mean {:.5}, {:.5})",
                    th.mean, th.percentile_max
                )?;
            }
        }
        write!(
            f,
            "\nresult: {}",
            if self.passed { "passed" } else { "FAILED" }
        )
    }
}

#[cfg(test)]
mod tests {
    use super::super::tolerance::FlipThresholds;
    use super::*;

    fn blank(tol: Tolerance) -> Report {
        Report {
            width: 10,
            height: 10,
            size_mismatch: None,
            max_delta: 0,
            bad_pixels: 0,
            bad_fraction: 0.0,
            bad_bbox: None,
            hard_max_breaches: 0,
            masked_pixels: 0,
            worst: Vec::new(),
            flip: None,
            tolerance: tol,
            passed: false,
        }
    }

    #[test]
    fn failures_name_each_rule() {
        let mut r = blank(Tolerance::DEFAULT);
        r.judge();
        assert!(r.passed && r.failures().is_empty());

        r.size_mismatch = Some(((10, 10), (11, 10)));
        r.max_delta = 33;
        r.hard_max_breaches = 1;
        r.bad_fraction = 0.5;
        r.bad_pixels = 50;
        r.judge();
        let f = r.failures();
        assert!(!r.passed);
        assert_eq!(f.len(), 3, "{f:?}");
        assert!(f[0].contains("size mismatch") && f[0].contains("11x10"));
        assert!(f[1].contains("hard_max 32"));
        assert!(f[2].contains("max_bad_fraction") && f[2].contains("(50 pixels with"));
        // One pixel is one pixel, as CI's logs read it.
        r.bad_pixels = 1;
        r.judge();
        let f = r.failures();
        assert!(f[2].contains("(1 pixel with delta > 2)"), "{f:?}");
    }

    #[test]
    fn max_bad_pixels_and_mask_hard_max_are_named() {
        let mut r = blank(Tolerance::DEFAULT.max_bad_pixels(3));
        r.bad_pixels = 4;
        r.bad_fraction = 0.0004;
        r.judge();
        let f = r.failures();
        assert_eq!(f.len(), 1, "{f:?}");
        assert!(
            f[0].contains("max_bad_pixels 3") && f[0].contains("count 4"),
            "{f:?}"
        );
        r.bad_pixels = 3;
        r.judge();
        assert!(r.passed, "{:?}", r.failures());

        // A breach of a mask's stricter hard_max, the delta within the tolerance's.
        r.max_delta = 20;
        r.hard_max_breaches = 2;
        r.judge();
        let f = r.failures();
        assert_eq!(f.len(), 1, "{f:?}");
        assert!(f[0].contains("2 pixels under masks"), "{f:?}");
        // A delta over the tolerance's hard_max under a lenient mask breaks no rule.
        r.max_delta = 200;
        r.hard_max_breaches = 0;
        r.judge();
        assert!(r.passed, "{:?}", r.failures());
    }

    #[test]
    fn reads_back_from_json_without_the_new_figures() {
        let mut r = blank(Tolerance::DEFAULT);
        r.masked_pixels = 12;
        let mut json: serde_json::Value = serde_json::to_value(&r).unwrap();
        let back: Report = serde_json::from_value(json.clone()).unwrap();
        assert_eq!(back.masked_pixels, 12);
        let obj = json.as_object_mut().unwrap();
        obj.remove("masked_pixels");
        obj.remove("hard_max_breaches");
        let back: Report = serde_json::from_value(json).unwrap();
        assert_eq!((back.masked_pixels, back.hard_max_breaches), (0, 0));
    }

    #[test]
    fn flip_scores_are_judged() {
        let mut r = blank(Tolerance::EXACT.with_flip(FlipThresholds::DEFAULT));
        r.flip = Some(FlipScore {
            mean: 0.5,
            percentile: 0.99,
            percentile_value: 0.01,
            max: 0.9,
        });
        r.judge();
        let f = r.failures();
        assert_eq!(f.len(), 1, "{f:?}");
        assert!(f[0].contains("FLIP mean"));
        assert!(r.to_string().contains("p99"));
    }

    #[test]
    fn nan_limit_fails() {
        let mut r = blank(Tolerance {
            max_bad_fraction: f64::NAN,
            ..Tolerance::EXACT
        });
        r.judge();
        assert!(!r.passed);
    }

    #[test]
    fn display_lists_figures() {
        let mut r = blank(Tolerance::DEFAULT);
        r.max_delta = 40;
        r.hard_max_breaches = 1;
        r.bad_bbox = Some([1, 2, 3, 4]);
        r.worst.push(PixelDiff {
            x: 1,
            y: 2,
            reference: [0; 4],
            actual: [40, 0, 0, 0],
            delta: 40,
        });
        r.judge();
        let s = r.to_string();
        assert!(s.contains("max channel delta: 40 (hard_max 32)"), "{s}");
        assert!(s.contains("(1,2)..=(3,4)"), "{s}");
        assert!(s.contains("(1, 2): reference"), "{s}");
        assert!(s.ends_with("FAILED"), "{s}");
    }
}
