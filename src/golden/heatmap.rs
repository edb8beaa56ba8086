//! A picture of where two images differ: [`diff_image`].

use image::{Rgba, RgbaImage};

use super::compare::pixel_delta;
use super::tolerance::Tolerance;

/// How bright the grey-scale backdrop is, as a fraction of the reference's luma.
const DIM: f32 = 0.25;

/// Grey levels of the pixels that differ within the tolerance: from this (delta 1) up to
/// [`WITHIN_TOP`] (delta at the tolerance's `per_channel`).
const WITHIN_BOTTOM: u8 = 112;
/// See [`WITHIN_BOTTOM`].
const WITHIN_TOP: u8 = 208;

/// A heat map of `actual` against `reference`, the size of the larger of the two, that tells the
/// differences `tolerance` allows from those it does not.
///
/// Three kinds of pixel, told apart by colour alone:
/// - **equal**: the reference as grey-scale dimmed to about 25 % (grey, `r == g == b <= 64`);
/// - **within the tolerance** (0 < delta <= [`Tolerance::per_channel`]): a lighter grey, 112 for
///   delta 1 up to 208 at `per_channel` (`r == g == b`);
/// - **beyond it**: a colour, never grey: red just beyond `per_channel`, through orange to yellow
///   at delta 255 (blue is always 0, red at least 160).
///
/// The delta is the pixel's largest RGBA channel difference; pixels outside one of the images
/// count as 255. The result is opaque.
///
/// ```
/// use image::{Rgba, RgbaImage};
/// use shade::golden::{diff_image, Tolerance};
///
/// let reference = RgbaImage::from_pixel(4, 4, Rgba([200, 200, 200, 255]));
/// let mut actual = reference.clone();
/// actual.put_pixel(2, 1, Rgba([201, 200, 200, 255])); // within DEFAULT's 2
/// actual.put_pixel(3, 1, Rgba([240, 200, 200, 255])); // beyond it
/// let map = diff_image(&reference, &actual, &Tolerance::DEFAULT);
/// assert_eq!(map.get_pixel(0, 0).0, [50, 50, 50, 255]);
/// let within = map.get_pixel(2, 1).0;
/// assert!(within[0] == within[1] && within[1] == within[2] && within[0] >= 112);
/// let beyond = map.get_pixel(3, 1).0;
/// assert!(beyond[0] >= 160 && beyond[2] == 0 && beyond[0] != beyond[1]);
/// ```
pub fn diff_image(reference: &RgbaImage, actual: &RgbaImage, tolerance: &Tolerance) -> RgbaImage {
    let (rw, rh) = reference.dimensions();
    let (aw, ah) = actual.dimensions();
    RgbaImage::from_fn(rw.max(aw), rh.max(ah), |x, y| {
        let r = (x < rw && y < rh).then(|| reference.get_pixel(x, y).0);
        let a = (x < aw && y < ah).then(|| actual.get_pixel(x, y).0);
        let delta = match (r, a) {
            (Some(r), Some(a)) => pixel_delta(r, a),
            _ => 255,
        };
        if delta == 0 {
            // Both exist here (otherwise delta is 255).
            dimmed_grey(r.unwrap_or([0; 4]))
        } else if delta <= tolerance.per_channel {
            within(delta, tolerance.per_channel)
        } else {
            beyond(delta, tolerance.per_channel)
        }
    })
}

/// The pixel's Rec. 709 luma, dimmed; alpha is ignored.
fn dimmed_grey(p: [u8; 4]) -> Rgba<u8> {
    let luma = 0.2126 * f32::from(p[0]) + 0.7152 * f32::from(p[1]) + 0.0722 * f32::from(p[2]);
    let g = (luma * DIM).round().clamp(0.0, 255.0) as u8;
    Rgba([g, g, g, 255])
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

/// Red (just beyond `limit`) through orange to yellow (255): never grey (blue 0, red >= 160).
fn beyond(delta: u8, limit: u8) -> Rgba<u8> {
    let span = f32::from(255 - limit).max(1.0);
    let t = (f32::from(delta - limit) / span).sqrt();
    let red = 160.0 + 95.0 * (4.0 * t).min(1.0);
    let green = 230.0 * t;
    Rgba([red.round() as u8, green.round() as u8, 0, 255])
}

#[cfg(test)]
mod tests {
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
        assert_eq!(map.dimensions(), (40, 30));
        for (x, y, p) in map.enumerate_pixels() {
            let delta = pixel_delta(a.get_pixel(x, y).0, b.get_pixel(x, y).0);
            let kind = (is_dimmed_grey(p.0), is_light_grey(p.0), is_colour(p.0));
            let want = match delta {
                0 => (true, false, false),
                1..=2 => (false, true, false),
                _ => (false, false, true),
            };
            assert_eq!(kind, want, "pixel ({x}, {y}) delta {delta} = {:?}", p.0);
            if delta == 0 {
                assert_eq!(*p, dimmed_grey(a.get_pixel(x, y).0));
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
        for limit in [0u8, 2, 8, 254] {
            assert!(is_colour(beyond(limit + 1, limit).0));
            for d in limit + 1..255 {
                assert!(sum(beyond(d, limit).0) <= sum(beyond(d + 1, limit).0));
                assert!(is_colour(beyond(d, limit).0), "{d} {limit}");
            }
        }
        assert_eq!(beyond(255, 2).0, [255, 230, 0, 255]);
    }

    #[test]
    fn larger_size_and_missing_pixels_are_beyond() {
        let a = pattern(4, 3);
        let b = pattern(3, 5);
        let map = diff_image(&a, &b, &Tolerance::LOOSE);
        assert_eq!(map.dimensions(), (4, 5));
        assert!(is_dimmed_grey(map.get_pixel(1, 1).0));
        for (x, y) in [(3, 0), (0, 4), (3, 4)] {
            assert_eq!(map.get_pixel(x, y).0, [255, 230, 0, 255]);
        }
    }
}
