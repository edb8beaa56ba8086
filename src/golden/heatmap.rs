//! A picture of where two images differ: [`diff_image`], and [`diff_image_with`] under
//! [`Rules`], with a legend below.

use image::{Rgba, RgbaImage};

use super::compare::pixel_delta;
use super::legend::Legend;
use super::rules::{Judge, RowSpans, Rules};
use super::tolerance::Tolerance;

/// How bright the grey-scale backdrop is, as a fraction of the reference's luma.
const DIM: f32 = 0.25;

/// Grey levels of the pixels that differ within the tolerance: from this (delta 1) up to
/// [`WITHIN_TOP`] (delta at the tolerance's `per_channel`).
const WITHIN_BOTTOM: u8 = 112;
/// See [`WITHIN_BOTTOM`].
const WITHIN_TOP: u8 = 208;

/// A heat map of `actual` against `reference` that tells the differences `tolerance` allows
/// from those it does not, with a legend below: [`diff_image_with`] with no masks.
///
/// ```
/// use image::{Rgba, RgbaImage};
/// use shade::golden::{diff_image, Tolerance};
///
/// let reference = RgbaImage::from_pixel(40, 4, Rgba([200, 200, 200, 255]));
/// let mut actual = reference.clone();
/// actual.put_pixel(2, 1, Rgba([201, 200, 200, 255])); // within DEFAULT's 2
/// actual.put_pixel(3, 1, Rgba([240, 200, 200, 255])); // beyond it, the worst: yellow
/// actual.put_pixel(4, 1, Rgba([203, 200, 200, 255])); // just beyond: red
/// let map = diff_image(&reference, &actual, &Tolerance::DEFAULT);
/// assert!(map.height() > 4, "the legend is below the image");
/// assert_eq!(map.get_pixel(0, 0).0, [50, 50, 50, 255]);
/// let within = map.get_pixel(2, 1).0;
/// assert!(within[0] == within[1] && within[1] == within[2] && within[0] >= 112);
/// assert_eq!(map.get_pixel(3, 1).0, [255, 230, 0, 255]);
/// assert_eq!(map.get_pixel(4, 1).0, [160, 0, 0, 255]);
/// ```
pub fn diff_image(reference: &RgbaImage, actual: &RgbaImage, tolerance: &Tolerance) -> RgbaImage {
    diff_image_with(reference, actual, &Rules::new(*tolerance))
}

/// A heat map of `actual` against `reference` under `rules`, with a legend below it.
///
/// The map of the pixels is the top-left `w × h` of the result, `w × h` the larger of the two
/// images' sizes, so pixel positions are the images'. Below it, the **legend**: one row of 16
/// px or more (on a white background; the result is widened, white at the right, when the
/// image is narrower than a block of it), with a swatch for each kind of pixel and the colour
/// ramp between its end values written in digits.
///
/// Four kinds of pixel, told apart by colour alone:
/// - **equal**: the reference as grey-scale dimmed to about 25 % (grey, `r == g == b <= 64`);
///   legend `0`;
/// - **within the tolerance** (0 < delta <= `per_channel`): a lighter grey, 112 for delta 1
///   up to 208 at `per_channel` (`r == g == b`); legend `1-per_channel`;
/// - **beyond it**: a colour, never grey, on a scale that runs from red (`[160, 0, 0]`) just
///   past `per_channel` through orange to yellow (`[255, 230, 0]`) at the worst delta of this
///   pair (blue is always 0, red at least 160), so that the scale's whole range is used; the
///   legend's ramp names both ends (`3` … `21`);
/// - **masked** (under a [`Mask`](super::Mask) without a tolerance of its own): the reference's
///   dimmed grey tinted blue (`b > r == g`, `r <= 32`); legend `mask`, shown when some pixels
///   are masked.
///
/// Pixels under a mask with a tolerance of their own are drawn by its `per_channel`. The delta
/// is the pixel's largest RGBA channel difference; pixels outside one of the images count as
/// 255. The result is opaque.
///
/// ```
/// use image::{Rgba, RgbaImage};
/// use shade::golden::{diff_image_with, Mask, Rules, Tolerance};
///
/// let reference = RgbaImage::from_pixel(64, 8, Rgba([200, 200, 200, 255]));
/// let mut actual = reference.clone();
/// actual.put_pixel(1, 1, Rgba([0, 0, 0, 255]));
/// let rules = Rules::new(Tolerance::DEFAULT).mask(Mask::ignore([0, 0, 4, 4]));
/// let map = diff_image_with(&reference, &actual, &rules);
/// let masked = map.get_pixel(1, 1).0;
/// assert!(masked[2] > masked[0] && masked[0] == masked[1]);
/// ```
pub fn diff_image_with(reference: &RgbaImage, actual: &RgbaImage, rules: &Rules) -> RgbaImage {
    let (rw, rh) = reference.dimensions();
    let (aw, ah) = actual.dimensions();
    let (w, h) = (rw.max(aw), rh.max(ah));
    let pixels = |x: u32, y: u32| {
        let r = (x < rw && y < rh).then(|| reference.get_pixel(x, y).0);
        let a = (x < aw && y < ah).then(|| actual.get_pixel(x, y).0);
        let delta = match (r, a) {
            (Some(r), Some(a)) => pixel_delta(r, a),
            _ => 255,
        };
        (r.or(a).unwrap_or([0; 4]), delta)
    };
    let mut spans = RowSpans::new(rules, w, h);

    // The scale of the pixels beyond their tolerance: just past the smallest per_channel that
    // judges one, up to the worst delta of them.
    let mut scale: Option<(u8, u8)> = None;
    let mut masked = false;
    for y in 0..h {
        spans.for_row(y, |x0, x1, judge| {
            let Judge::Limits { per_channel, .. } = judge else {
                masked = true;
                return;
            };
            for x in x0..x1 {
                let (_, delta) = pixels(x, y);
                if delta > per_channel {
                    let (lo, hi) = scale.unwrap_or((per_channel + 1, delta));
                    scale = Some((lo.min(per_channel + 1), hi.max(delta)));
                }
            }
        });
    }
    let per_channel = rules.tolerance.per_channel;
    let (lo, hi) = scale.unwrap_or((per_channel.saturating_add(1), 255));

    let legend = Legend {
        equal: dimmed_grey([160, 160, 160, 255]),
        within: (per_channel > 0).then(|| {
            let words = if per_channel == 1 {
                "1".to_owned()
            } else {
                format!("1-{per_channel}")
            };
            (
                [within(1, per_channel), within(per_channel, per_channel)],
                words,
            )
        }),
        masked: masked.then(|| masked_grey([160, 160, 160, 255])),
        ramp: (lo, hi, ramp_of(lo, hi)),
    };
    let (out_w, out_h) = legend.size(w, h);
    let mut map = RgbaImage::new(out_w, out_h);
    for y in 0..h {
        spans.for_row(y, |x0, x1, judge| {
            for x in x0..x1 {
                let (r, delta) = pixels(x, y);
                let colour = match judge {
                    Judge::Ignore => masked_grey(r),
                    Judge::Limits { .. } if delta == 0 => dimmed_grey(r),
                    Judge::Limits { per_channel, .. } if delta <= per_channel => {
                        within(delta, per_channel)
                    }
                    Judge::Limits { .. } => beyond(delta, lo, hi),
                };
                map.put_pixel(x, y, colour);
            }
        });
    }
    legend.draw(&mut map, h);
    // Right of a narrow image, above the legend: the legend's background.
    for y in 0..h {
        for x in w..out_w {
            map.put_pixel(x, y, Rgba([255, 255, 255, 255]));
        }
    }
    map
}

/// The pixel's Rec. 709 luma, dimmed (0..=64); alpha is ignored.
fn dimmed_level(p: [u8; 4]) -> u8 {
    let luma = 0.2126 * f32::from(p[0]) + 0.7152 * f32::from(p[1]) + 0.0722 * f32::from(p[2]);
    (luma * DIM).round().clamp(0.0, 255.0) as u8
}

/// The pixel's luma, dimmed, as grey.
fn dimmed_grey(p: [u8; 4]) -> Rgba<u8> {
    let g = dimmed_level(p);
    Rgba([g, g, g, 255])
}

/// A masked pixel: its dimmed luma halved and tinted blue (`b >= 80 > 32 >= r == g`).
fn masked_grey(p: [u8; 4]) -> Rgba<u8> {
    let g = dimmed_level(p) / 2;
    Rgba([g, g, 80 + g, 255])
}

/// A light grey for a delta the tolerance allows (1..=`limit`).
fn within(delta: u8, limit: u8) -> Rgba<u8> {
    let t = if limit <= 1 {
        1.0
    } else {
        f32::from(delta - 1) / f32::from(limit - 1)
    };
    let g = (f32::from(WITHIN_BOTTOM) + t * f32::from(WITHIN_TOP - WITHIN_BOTTOM)).round() as u8;
    Rgba([g, g, g, 255])
}

/// The colour of a delta beyond the tolerance on the scale `lo..=hi` (the top colour where the
/// scale is a single value).
fn beyond(delta: u8, lo: u8, hi: u8) -> Rgba<u8> {
    if hi <= lo {
        return ramp(1.0);
    }
    ramp(f32::from(delta.clamp(lo, hi) - lo) / f32::from(hi - lo))
}

/// The legend's ramp: the whole scale, or its top colour alone where it is a single value.
fn ramp_of(lo: u8, hi: u8) -> fn(f32) -> Rgba<u8> {
    if hi > lo {
        ramp
    } else {
        |_| ramp(1.0)
    }
}

/// Red (`t` = 0) through orange to yellow (`t` = 1): never grey (blue 0, red >= 160).
fn ramp(t: f32) -> Rgba<u8> {
    let t = t.clamp(0.0, 1.0);
    let red = 160.0 + 95.0 * (2.0 * t).min(1.0);
    let green = 230.0 * t;
    Rgba([red.round() as u8, green.round() as u8, 0, 255])
}

#[cfg(test)]
mod tests {
    use super::super::legend::{find_text, ROW_HEIGHT};
    use super::super::rules::{Mask, MaskTolerance};
    use super::super::test_util::pattern;
    use super::*;

    fn is_dimmed_grey(p: [u8; 4]) -> bool {
        p[0] == p[1] && p[1] == p[2] && p[0] <= 64 && p[3] == 255
    }

    fn is_light_grey(p: [u8; 4]) -> bool {
        p[0] == p[1] && p[1] == p[2] && (WITHIN_BOTTOM..=WITHIN_TOP).contains(&p[0])
    }

    fn is_colour(p: [u8; 4]) -> bool {
        p[2] == 0 && p[0] >= 160 && p[0] != p[1]
    }

    fn is_masked(p: [u8; 4]) -> bool {
        p[0] == p[1] && p[2] >= 80 && p[0] <= 32 && p[3] == 255
    }

    const TOP: [u8; 4] = [255, 230, 0, 255];
    const BOTTOM: [u8; 4] = [160, 0, 0, 255];

    #[test]
    fn tells_equal_within_and_beyond_apart() {
        let a = pattern(40, 30);
        let mut b = a.clone();
        let changed = [
            (0, 0, 1u8),
            (39, 29, 255),
            (17, 3, 40),
            (5, 25, 2),
            (6, 25, 3),
        ];
        for &(x, y, by) in &changed {
            let p = b.get_pixel_mut(x, y);
            p.0[1] = p.0[1].wrapping_add(by);
        }
        // An alpha-only change is a difference too.
        b.get_pixel_mut(20, 20).0[3] = 254;
        let tol = Tolerance::DEFAULT; // per_channel 2
        let map = diff_image(&a, &b, &tol);
        assert!(
            map.height() >= 30 + ROW_HEIGHT,
            "legend below: {:?}",
            map.dimensions()
        );
        for y in 0..30 {
            for x in 0..40 {
                let p = map.get_pixel(x, y);
                let delta = pixel_delta(a.get_pixel(x, y).0, b.get_pixel(x, y).0);
                let kind = (
                    is_dimmed_grey(p.0),
                    is_light_grey(p.0),
                    is_colour(p.0),
                    is_masked(p.0),
                );
                let want = match delta {
                    0 => (true, false, false, false),
                    1..=2 => (false, true, false, false),
                    _ => (false, false, true, false),
                };
                assert_eq!(kind, want, "pixel ({x}, {y}) delta {delta} = {:?}", p.0);
                if delta == 0 {
                    assert_eq!(*p, dimmed_grey(a.get_pixel(x, y).0));
                }
            }
        }
    }

    #[test]
    fn shades_grow_with_delta() {
        assert_eq!(within(1, 8).0[0], WITHIN_BOTTOM);
        assert_eq!(within(8, 8).0[0], WITHIN_TOP);
        assert_eq!(within(1, 1).0[0], WITHIN_TOP);
        for d in 1..8u8 {
            assert!(within(d, 8).0[0] < within(d + 1, 8).0[0]);
        }
        let sum = |p: [u8; 4]| p.iter().take(3).map(|&c| u32::from(c)).sum::<u32>();
        for (lo, hi) in [(1u8, 255u8), (3, 21), (9, 10), (255, 255)] {
            assert_eq!(beyond(hi, lo, hi).0, TOP);
            assert!(is_colour(beyond(lo, lo, hi).0));
            for d in lo..hi {
                assert!(
                    sum(beyond(d, lo, hi).0) <= sum(beyond(d + 1, lo, hi).0),
                    "{d}"
                );
                assert!(is_colour(beyond(d, lo, hi).0), "{d} {lo} {hi}");
            }
        }
        assert_eq!(beyond(3, 3, 21).0, BOTTOM);
        assert_eq!(beyond(255, 2, 255).0, TOP);
    }

    #[test]
    fn the_scale_runs_to_the_worst_delta_of_the_pair() {
        let a = RgbaImage::from_pixel(64, 8, Rgba([100, 100, 100, 255]));
        let mut b = a.clone();
        b.put_pixel(1, 1, Rgba([103, 100, 100, 255])); // delta 3, just past per_channel 2
        b.put_pixel(2, 1, Rgba([112, 100, 100, 255])); // delta 12
        b.put_pixel(3, 1, Rgba([121, 100, 100, 255])); // delta 21, the worst
        let map = diff_image(&a, &b, &Tolerance::DEFAULT);
        let (p3, p12, p21) = (
            map.get_pixel(1, 1).0,
            map.get_pixel(2, 1).0,
            map.get_pixel(3, 1).0,
        );
        assert_eq!(p21, TOP, "the worst pixel is the top of the scale");
        assert_eq!(p3, BOTTOM);
        // Visibly apart: far in green (the ramp's main axis), the middle between.
        assert!(p21[1] - p3[1] >= 200, "{p3:?} {p21:?}");
        assert!(p3[1] < p12[1] && p12[1] < p21[1], "{p3:?} {p12:?} {p21:?}");
    }

    #[test]
    fn the_legend_shows_the_scale_ends_and_swatches() {
        let a = RgbaImage::from_pixel(120, 10, Rgba([100, 100, 100, 255]));
        let mut b = a.clone();
        b.put_pixel(1, 1, Rgba([103, 100, 100, 255]));
        b.put_pixel(3, 1, Rgba([121, 100, 100, 255]));
        let map = diff_image(&a, &b, &Tolerance::DEFAULT);
        assert_eq!(
            map.dimensions(),
            (120, 10 + ROW_HEIGHT),
            "one row fits 120 px"
        );
        let legend = image::imageops::crop_imm(&map, 0, 10, 120, ROW_HEIGHT).to_image();
        let at = |t: &str| find_text(&legend, t).unwrap_or_else(|| panic!("`{t}` not drawn"));
        let (x0, _) = at("0");
        let (x12, _) = at("1-2");
        let (x3, _) = at("3");
        let (x21, _) = at("21");
        assert!(x0 < x12 && x12 < x3 && x3 < x21, "{x0} {x12} {x3} {x21}");
        assert!(find_text(&legend, "mask").is_none(), "no masks, no swatch");
        // The ramp between the ends, bottom to top colour.
        let colours: Vec<[u8; 4]> = legend.pixels().map(|p| p.0).collect();
        assert!(colours.contains(&BOTTOM) && colours.contains(&TOP));
        assert!(colours.contains(&dimmed_grey([160, 160, 160, 255]).0));

        // Another worst delta, other digits.
        b.put_pixel(3, 1, Rgba([200, 100, 100, 255]));
        let map = diff_image(&a, &b, &Tolerance::DEFAULT);
        let legend = image::imageops::crop_imm(&map, 0, 10, 120, ROW_HEIGHT).to_image();
        assert!(find_text(&legend, "100").is_some(), "one row still");
        assert!(find_text(&legend, "21").is_none());
    }

    #[test]
    fn masked_pixels_have_their_own_look_and_swatch() {
        let a = pattern(120, 12);
        let mut b = a.clone();
        for x in 0..10 {
            b.get_pixel_mut(x, 2).0[0] ^= 0x80;
        }
        let rules = Rules::new(Tolerance::DEFAULT)
            .mask(Mask::ignore([0, 0, 5, 12]))
            .mask(Mask::judged([5, 0, 5, 12], MaskTolerance::new(255, 255)));
        let map = diff_image_with(&a, &b, &rules);
        for y in 0..12 {
            for x in 0..5 {
                assert!(is_masked(map.get_pixel(x, y).0), "({x}, {y})");
            }
            for x in 5..120 {
                assert!(!is_masked(map.get_pixel(x, y).0), "({x}, {y})");
            }
        }
        // Judged by the mask's 255: within, light grey.
        assert!(is_light_grey(map.get_pixel(7, 2).0));
        let legend = image::imageops::crop_imm(&map, 0, 12, map.width(), map.height() - 12);
        assert!(find_text(&legend.to_image(), "mask").is_some());
        assert!(!is_masked(dimmed_grey([255; 4]).0) && !is_colour(masked_grey([255; 4]).0));
    }

    #[test]
    fn larger_size_and_missing_pixels_are_beyond() {
        let a = pattern(4, 3);
        let b = pattern(3, 5);
        let map = diff_image(&a, &b, &Tolerance::LOOSE);
        assert!(map.width() >= 4 && map.height() >= 5 + ROW_HEIGHT);
        assert!(is_dimmed_grey(map.get_pixel(1, 1).0));
        for (x, y) in [(3, 0), (0, 4), (3, 4)] {
            assert_eq!(map.get_pixel(x, y).0, TOP);
        }
        // A narrow image is widened for its legend, white at the right.
        assert!(map.width() > 4);
        assert_eq!(map.get_pixel(10, 0).0, [255; 4]);
    }
}
