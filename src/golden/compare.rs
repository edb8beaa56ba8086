//! The pure comparison of two images: [`compare`], and [`compare_with`] under [`Rules`].

use image::RgbaImage;

use super::report::{PixelDiff, Report, WORST_PIXELS};
use super::rules::{Judge, RowSpans, Rules};
use super::tolerance::Tolerance;

/// The largest absolute difference over the four RGBA channels.
pub(crate) fn pixel_delta(a: [u8; 4], b: [u8; 4]) -> u8 {
    a.iter()
        .zip(b.iter())
        .map(|(x, y)| x.abs_diff(*y))
        .max()
        .unwrap_or(0)
}

/// Compares `actual` with `reference` under `tol`; never panics, whatever the sizes.
///
/// Differently sized images fail ([`Report::size_mismatch`]); their pixel figures cover the
/// overlapping top-left area. FLIP figures are computed only when `tol.flip` is set, the
/// sizes agree and the crate feature `flip` is on; with the feature off, `tol.flip` set makes
/// the report fail and say why. This is [`compare_with`] with no masks.
///
/// ```
/// use image::{Rgba, RgbaImage};
/// use shade::golden::{compare, Tolerance};
///
/// let reference = RgbaImage::from_pixel(8, 8, Rgba([128, 128, 128, 255]));
/// let mut actual = reference.clone();
/// actual.put_pixel(3, 3, Rgba([129, 128, 128, 255]));
/// assert!(!compare(&reference, &actual, &Tolerance::EXACT).passed);
/// assert!(compare(&reference, &actual, &Tolerance::DEFAULT).passed);
/// ```
pub fn compare(reference: &RgbaImage, actual: &RgbaImage, tol: &Tolerance) -> Report {
    compare_with(reference, actual, &Rules::new(*tol))
}

/// Compares `actual` with `reference` under `rules`: as [`compare`] under
/// [`Rules::tolerance`], but the pixels under a [`Mask`](super::Mask) without a tolerance of its
/// own are skipped (counted in [`Report::masked_pixels`]), and those under a mask with one are
/// judged by its `per_channel` and `hard_max`. Where masks overlap, the last one decides; the
/// part of a mask outside the image is clipped off.
///
/// The bad-pixel fraction stays relative to the whole compared area, masked pixels included.
/// FLIP, when the tolerance asks for it, scores the whole image: it ignores masks.
/// [`Rules::backends`] is not read here (it says where a case runs, not how it is judged).
///
/// ```
/// use image::{Rgba, RgbaImage};
/// use shade::golden::{compare_with, Mask, Rules, Tolerance};
///
/// let reference = RgbaImage::from_pixel(8, 8, Rgba([128, 128, 128, 255]));
/// let mut actual = reference.clone();
/// actual.put_pixel(6, 1, Rgba([255, 0, 0, 255])); // a clock that always differs
/// let rules = Rules::new(Tolerance::DEFAULT);
/// assert!(!compare_with(&reference, &actual, &rules).passed);
/// let report = compare_with(&reference, &actual, &rules.mask(Mask::ignore([4, 0, 4, 2])));
/// assert!(report.passed);
/// assert_eq!(report.masked_pixels, 8);
/// ```
pub fn compare_with(reference: &RgbaImage, actual: &RgbaImage, rules: &Rules) -> Report {
    let tol = &rules.tolerance;
    let (rw, rh) = reference.dimensions();
    let (aw, ah) = actual.dimensions();
    let size_mismatch = ((rw, rh) != (aw, ah)).then_some(((rw, rh), (aw, ah)));
    let (width, height) = (rw.min(aw), rh.min(ah));

    let mut max_delta = 0u8;
    let mut bad_pixels = 0u64;
    let mut hard_max_breaches = 0u64;
    let mut masked_pixels = 0u64;
    let mut bbox: Option<[u32; 4]> = None;
    let mut worst: Vec<PixelDiff> = Vec::with_capacity(WORST_PIXELS + 1);
    let mut spans = RowSpans::new(rules, width, height);

    for y in 0..height {
        spans.for_row(y, |x0, x1, judge| {
            let Judge::Limits {
                per_channel,
                hard_max,
            } = judge
            else {
                masked_pixels += u64::from(x1 - x0);
                return;
            };
            let (r_row, a_row) = (row(reference, y, x0, x1), row(actual, y, x0, x1));
            // Most spans of a passing golden test are identical: one comparison of the bytes
            // skips them (the 204-scene suite's compares: 0.24 s of CPU → 0.03 s).
            if r_row == a_row {
                return;
            }
            let pairs = r_row.chunks_exact(4).zip(a_row.chunks_exact(4));
            for (x, (r, a)) in (x0..x1).zip(pairs) {
                let (r, a) = (pixel(r), pixel(a));
                let delta = pixel_delta(r, a);
                if delta == 0 {
                    continue;
                }
                max_delta = max_delta.max(delta);
                if delta > hard_max {
                    hard_max_breaches += 1;
                }
                if delta > per_channel {
                    bad_pixels += 1;
                    bbox = Some(match bbox {
                        None => [x, y, x, y],
                        Some([bx0, by0, bx1, by1]) => {
                            [bx0.min(x), by0.min(y), bx1.max(x), by1.max(y)]
                        }
                    });
                }
                // Keep the WORST_PIXELS largest deltas; strict comparison keeps scan order on
                // ties.
                if worst.len() < WORST_PIXELS || delta > worst[worst.len() - 1].delta {
                    let at = worst.partition_point(|p| p.delta >= delta);
                    worst.insert(
                        at,
                        PixelDiff {
                            x,
                            y,
                            reference: r,
                            actual: a,
                            delta,
                        },
                    );
                    worst.truncate(WORST_PIXELS);
                }
            }
        });
    }

    let total = u64::from(width) * u64::from(height);
    let bad_fraction = if total == 0 {
        0.0
    } else {
        bad_pixels as f64 / total as f64
    };

    let flip = match (tol.flip, size_mismatch) {
        #[cfg(feature = "flip")]
        (Some(th), None) => Some(super::flip::flip_score(reference, actual, th.percentile)),
        _ => None,
    };

    let mut report = Report {
        width,
        height,
        size_mismatch,
        max_delta,
        bad_pixels,
        bad_fraction,
        hard_max_breaches,
        masked_pixels,
        bad_bbox: bbox,
        worst,
        flip,
        tolerance: *tol,
        passed: false,
    };
    report.judge();
    report
}

/// The bytes of pixels `x0..x1` of row `y` (inside `image`).
fn row(image: &RgbaImage, y: u32, x0: u32, x1: u32) -> &[u8] {
    let start = (y as usize * image.width() as usize + x0 as usize) * 4;
    &image.as_raw()[start..start + (x1 - x0) as usize * 4]
}

fn pixel(bytes: &[u8]) -> [u8; 4] {
    [bytes[0], bytes[1], bytes[2], bytes[3]]
}

#[cfg(test)]
mod tests {
    use super::super::test_util::pattern;
    use super::super::tolerance::FlipThresholds;
    use super::*;
    use image::Rgba;

    fn bump(img: &mut RgbaImage, x: u32, y: u32, channel: usize, by: i16) {
        let p = img.get_pixel_mut(x, y);
        p.0[channel] = (p.0[channel] as i16 + by) as u8;
    }

    #[test]
    fn identical_images_pass_exact() {
        let a = pattern(32, 16);
        let r = compare(&a, &a.clone(), &Tolerance::EXACT);
        assert!(r.passed, "{:?}", r.failures());
        assert_eq!((r.width, r.height), (32, 16));
        assert_eq!(r.max_delta, 0);
        assert_eq!(r.bad_pixels, 0);
        assert!(r.bad_bbox.is_none() && r.worst.is_empty() && r.size_mismatch.is_none());
        assert!(r.failures().is_empty());
    }

    #[test]
    fn a_difference_anywhere_in_a_row_is_found_past_the_equal_rows() {
        // Equal spans are skipped by one comparison of their bytes: a single changed pixel at
        // any place of any row, and under a mask with limits of its own, is still counted.
        let a = pattern(13, 5);
        for (x, y) in [(0, 0), (12, 0), (6, 2), (0, 4), (12, 4)] {
            let mut b = a.clone();
            bump(&mut b, x, y, 2, 9);
            let r = compare(&a, &b, &Tolerance::EXACT);
            assert_eq!((r.bad_pixels, r.max_delta), (1, 9), "at ({x}, {y})");
            assert_eq!(r.bad_bbox, Some([x, y, x, y]));
            let masked = Rules::new(Tolerance::EXACT).mask(super::super::Mask::judged(
                [x.saturating_sub(1), y, 3, 1],
                super::super::MaskTolerance {
                    per_channel: 8,
                    hard_max: 255,
                },
            ));
            assert_eq!(
                compare_with(&a, &b, &masked).bad_pixels,
                1,
                "masked at ({x}, {y})"
            );
        }
    }

    #[test]
    fn one_level_fails_exact_passes_default() {
        let a = pattern(32, 32);
        let mut b = a.clone();
        bump(&mut b, 5, 6, 1, 1);
        let exact = compare(&a, &b, &Tolerance::EXACT);
        assert!(!exact.passed);
        assert_eq!(exact.max_delta, 1);
        assert_eq!(exact.bad_pixels, 1);
        assert!(!exact.failures().is_empty());
        let default = compare(&a, &b, &Tolerance::DEFAULT);
        assert!(default.passed, "{:?}", default.failures());
        assert_eq!(default.bad_pixels, 0);
        assert_eq!(default.worst.len(), 1, "sub-threshold diffs still listed");
    }

    #[test]
    fn alpha_counts() {
        let a = pattern(4, 4);
        let mut b = a.clone();
        bump(&mut b, 0, 0, 3, -3);
        assert_eq!(compare(&a, &b, &Tolerance::DEFAULT).max_delta, 3);
    }

    #[test]
    fn forty_levels_on_one_pixel_fails_default_via_hard_max() {
        let a = pattern(100, 100);
        let mut b = a.clone();
        bump(&mut b, 50, 60, 2, 40);
        let r = compare(&a, &b, &Tolerance::DEFAULT);
        assert!(!r.passed);
        assert_eq!(r.max_delta, 40);
        // 1 of 10 000 pixels is within max_bad_fraction 0.1 %: only hard_max breaks.
        let f = r.failures();
        assert_eq!(f.len(), 1, "{f:?}");
        assert!(f[0].contains("hard_max"), "{f:?}");
    }

    #[test]
    fn many_small_diffs_fail_default_via_fraction() {
        let a = pattern(100, 100);
        let mut b = a.clone();
        // 20 of 10 000 pixels = 0.2 %, each off by 5.
        for i in 0..20 {
            bump(&mut b, i * 3 + 10, i * 2 + 5, 0, -5);
        }
        let r = compare(&a, &b, &Tolerance::DEFAULT);
        assert!(!r.passed);
        assert_eq!(r.bad_pixels, 20);
        assert!((r.bad_fraction - 0.002).abs() < 1e-12);
        let f = r.failures();
        assert_eq!(f.len(), 1, "{f:?}");
        assert!(f[0].contains("fraction"), "{f:?}");
        // Half as many is within the limit.
        let mut c = a.clone();
        for i in 0..10 {
            bump(&mut c, i, 0, 0, 5);
        }
        assert!(compare(&a, &c, &Tolerance::DEFAULT).passed);
    }

    #[test]
    fn size_mismatch_fails_without_panic() {
        let a = pattern(10, 8);
        let b = pattern(8, 10);
        let r = compare(&a, &b, &Tolerance::LOOSE);
        assert!(!r.passed);
        assert_eq!(r.size_mismatch, Some(((10, 8), (8, 10))));
        assert_eq!((r.width, r.height), (8, 8));
        // The overlap is compared row by row, each image's rows at its own width: the pattern
        // is a function of (x, y), so every overlapping pixel agrees.
        assert_eq!((r.bad_pixels, r.max_delta), (0, 0));
        assert!(r.failures()[0].contains("size mismatch"));
        let empty = RgbaImage::new(0, 0);
        let r = compare(&empty, &a, &Tolerance::LOOSE);
        assert!(!r.passed);
        assert_eq!(r.bad_fraction, 0.0);
        assert!(compare(&empty, &empty, &Tolerance::EXACT).passed);
    }

    #[test]
    fn bounding_box_and_worst_pixels() {
        let a = pattern(64, 48);
        let mut b = a.clone();
        bump(&mut b, 10, 20, 0, 3);
        bump(&mut b, 40, 5, 1, 9);
        bump(&mut b, 30, 33, 2, -60);
        bump(&mut b, 2, 2, 0, 1); // under per_channel: in `worst`, not in the box
        let r = compare(&a, &b, &Tolerance::DEFAULT);
        assert_eq!(r.bad_pixels, 3);
        assert_eq!(r.bad_bbox, Some([10, 5, 40, 33]));
        let order: Vec<_> = r.worst.iter().map(|p| (p.x, p.y, p.delta)).collect();
        assert_eq!(
            order,
            vec![(30, 33, 60), (40, 5, 9), (10, 20, 3), (2, 2, 1)]
        );
        let w = r.worst[0];
        assert_eq!(w.reference, a.get_pixel(30, 33).0);
        assert_eq!(w.actual, b.get_pixel(30, 33).0);
        assert_eq!(r.max_delta, 60);
    }

    #[test]
    fn worst_keeps_the_eight_largest() {
        let a = RgbaImage::from_pixel(20, 1, Rgba([0, 0, 0, 255]));
        let b = RgbaImage::from_fn(20, 1, |x, _| Rgba([x as u8 * 10, 0, 0, 255]));
        let r = compare(&a, &b, &Tolerance::EXACT);
        let xs: Vec<u32> = r.worst.iter().map(|p| p.x).collect();
        assert_eq!(xs, vec![19, 18, 17, 16, 15, 14, 13, 12]);
        assert_eq!(r.bad_pixels, 19);
    }

    #[cfg(not(feature = "flip"))]
    #[test]
    fn flip_requested_without_feature_fails() {
        let a = pattern(8, 8);
        let tol = Tolerance::LOOSE.with_flip(FlipThresholds::DEFAULT);
        let r = compare(&a, &a, &tol);
        assert!(!r.passed);
        assert!(r.flip.is_none());
        let f = r.failures();
        assert_eq!(f.len(), 1);
        assert!(f[0].contains("`flip` feature"), "{f:?}");
    }

    #[cfg(feature = "flip")]
    #[test]
    fn flip_scores_identical_and_different_images() {
        let a = pattern(32, 32);
        let tol = Tolerance::LOOSE.with_flip(FlipThresholds::DEFAULT);
        let same = compare(&a, &a, &tol);
        assert!(same.passed, "{:?}", same.failures());
        let s = same.flip.expect("flip computed");
        assert_eq!(s.mean, 0.0);
        let inverted = RgbaImage::from_fn(32, 32, |x, y| {
            let p = a.get_pixel(x, y).0;
            Rgba([255 - p[0], 255 - p[1], 255 - p[2], 255])
        });
        let diff = compare(&a, &inverted, &tol);
        let d = diff.flip.expect("flip computed");
        assert!(d.mean > 0.1, "{d:?}");
        assert!(!diff.passed);
        assert!(diff.failures().iter().any(|f| f.contains("FLIP mean")));
    }
}
