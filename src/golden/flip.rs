//! Perceptual comparison with NVIDIA FLIP (crate feature `flip`): [`flip_score`], and the
//! error map as a picture, [`flip_map`].

use image::RgbaImage;

use super::report::FlipScore;

/// FLIP figures for `actual` against `reference`: mean, the value at `percentile` (a fraction,
/// nearest rank over the per-pixel errors, unweighted) and max.
///
/// Both images are read as sRGB; alpha is ignored. FLIP uses its default viewing conditions
/// ([`nv_flip::DEFAULT_PIXELS_PER_DEGREE`]). Empty images score 0.
///
/// # Panics
///
/// If the sizes differ; [`compare`](super::compare) checks them first.
///
/// ```
/// use image::{Rgba, RgbaImage};
///
/// let a = RgbaImage::from_pixel(16, 16, Rgba([200, 40, 40, 255]));
/// let score = shade::golden::flip_score(&a, &a, 0.99);
/// assert_eq!(score.mean, 0.0);
/// ```
pub fn flip_score(reference: &RgbaImage, actual: &RgbaImage, percentile: f32) -> FlipScore {
    assert_eq!(
        reference.dimensions(),
        actual.dimensions(),
        "flip_score needs images of the same size"
    );
    let (w, h) = reference.dimensions();
    if w == 0 || h == 0 {
        return FlipScore {
            mean: 0.0,
            percentile,
            percentile_value: 0.0,
            max: 0.0,
        };
    }
    let mut values = error_map(reference, actual, w, h).to_vec();
    score_of(&mut values, percentile)
}

/// The FLIP error of the top-left `w` × `h` of both images (within both, not empty).
fn error_map(reference: &RgbaImage, actual: &RgbaImage, w: u32, h: u32) -> nv_flip::FlipImageFloat {
    let to_flip = |img: &RgbaImage| {
        let rgb: Vec<u8> = (0..h)
            .flat_map(|y| (0..w).map(move |x| (x, y)))
            .flat_map(|(x, y)| {
                let p = img.get_pixel(x, y).0;
                [p[0], p[1], p[2]]
            })
            .collect();
        nv_flip::FlipImageRgb8::with_data(w, h, &rgb)
    };
    nv_flip::flip(
        to_flip(reference),
        to_flip(actual),
        nv_flip::DEFAULT_PIXELS_PER_DEGREE,
    )
}

/// The per-pixel FLIP error of `actual` against `reference` as a colour image, through FLIP's
/// magma colour map: black for no error, through purple and orange, to pale yellow at 1.
///
/// As [`flip_score`], the images are read as sRGB and alpha is ignored; the result is opaque and
/// the size of the larger image. It never panics: where the sizes differ, the overlapping
/// top-left area is compared and the pixels outside one of the images get the map's top colour
/// (error 1). Masks do not apply (FLIP sees the whole image).
///
/// ```
/// use image::{Rgba, RgbaImage};
///
/// let a = RgbaImage::from_pixel(16, 16, Rgba([200, 40, 40, 255]));
/// let mut b = a.clone();
/// b.put_pixel(8, 8, Rgba([40, 200, 40, 255]));
/// let map = shade::golden::flip_map(&a, &b);
/// assert_eq!(map.dimensions(), (16, 16));
/// assert_eq!(map.get_pixel(0, 0).0, [0, 0, 4, 255], "magma's zero");
/// assert_ne!(map.get_pixel(8, 8), map.get_pixel(0, 0));
/// ```
pub fn flip_map(reference: &RgbaImage, actual: &RgbaImage) -> RgbaImage {
    let (rw, rh) = reference.dimensions();
    let (aw, ah) = actual.dimensions();
    let (w, h) = (rw.min(aw), rh.min(ah));
    let lut = nv_flip::magma_lut().to_vec();
    let top = [lut[255 * 3], lut[255 * 3 + 1], lut[255 * 3 + 2], 255];
    let mut map = RgbaImage::from_pixel(rw.max(aw), rh.max(ah), image::Rgba(top));
    if w == 0 || h == 0 {
        return map;
    }
    let rgb = error_map(reference, actual, w, h)
        .apply_color_lut(&nv_flip::magma_lut())
        .to_vec();
    for (i, p) in rgb.chunks_exact(3).enumerate() {
        let (x, y) = (i as u32 % w, i as u32 / w);
        map.put_pixel(x, y, image::Rgba([p[0], p[1], p[2], 255]));
    }
    map
}

/// Mean, percentile (nearest rank) and max of per-pixel errors; sorts `values`.
fn score_of(values: &mut [f32], percentile: f32) -> FlipScore {
    if values.is_empty() {
        return FlipScore {
            mean: 0.0,
            percentile,
            percentile_value: 0.0,
            max: 0.0,
        };
    }
    values.sort_by(f32::total_cmp);
    let n = values.len();
    let mean = (values.iter().map(|&v| f64::from(v)).sum::<f64>() / n as f64) as f32;
    let p = if percentile.is_nan() {
        1.0
    } else {
        // Via the shortest decimal form, so that 0.99f32 means 0.99 rather than 0.9900000095.
        let decimal: f64 = percentile
            .to_string()
            .parse()
            .unwrap_or(f64::from(percentile));
        decimal.clamp(0.0, 1.0)
    };
    let rank = ((p * n as f64 * (1.0 - 1e-12)).ceil() as usize).clamp(1, n);
    FlipScore {
        mean,
        percentile,
        percentile_value: values[rank - 1],
        max: values[n - 1],
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::Rgba;

    #[test]
    fn nearest_rank_percentile() {
        let mut v: Vec<f32> = (1..=100).rev().map(|i| i as f32 / 100.0).collect();
        let s = score_of(&mut v, 0.99);
        assert_eq!(s.percentile_value, 0.99);
        assert_eq!(s.max, 1.0);
        assert!((s.mean - 0.505).abs() < 1e-6);
        assert_eq!(score_of(&mut v, 0.0).percentile_value, 0.01);
        assert_eq!(score_of(&mut v, 0.5).percentile_value, 0.5);
        assert_eq!(score_of(&mut v, 0.995).percentile_value, 1.0);
        assert_eq!(score_of(&mut v, 0.001).percentile_value, 0.01);
    }

    #[test]
    fn a_changed_patch_scores_above_zero() {
        let a = RgbaImage::from_pixel(32, 32, Rgba([90, 90, 90, 255]));
        let mut b = a.clone();
        for y in 10..20 {
            for x in 10..20 {
                b.put_pixel(x, y, Rgba([250, 250, 250, 255]));
            }
        }
        let s = flip_score(&a, &b, 0.99);
        assert!(s.mean > 0.0 && s.max > 0.3, "{s:?}");
        assert_eq!(flip_score(&a, &a, 0.99).max, 0.0);
    }

    #[test]
    fn flip_map_is_magma_of_the_error() {
        let lut = nv_flip::magma_lut().to_vec();
        let colour = |i: usize| [lut[3 * i], lut[3 * i + 1], lut[3 * i + 2], 255];
        let a = RgbaImage::from_pixel(32, 32, Rgba([90, 90, 90, 255]));
        let mut b = a.clone();
        for y in 10..20 {
            for x in 10..20 {
                b.put_pixel(x, y, Rgba([250, 250, 250, 255]));
            }
        }
        let same = flip_map(&a, &a);
        assert!(
            same.pixels().all(|p| p.0 == colour(0)),
            "no error: magma's 0"
        );
        let map = flip_map(&a, &b);
        assert_eq!(map.dimensions(), (32, 32));
        assert_eq!(map.get_pixel(0, 0).0, colour(0), "far from the patch");
        let centre = map.get_pixel(15, 15).0;
        assert_ne!(centre, colour(0));
        // Brighter where the error is larger (magma rises in luminance).
        let sum = |p: [u8; 4]| p.iter().take(3).map(|&c| u32::from(c)).sum::<u32>();
        assert!(sum(map.get_pixel(10, 10).0) > sum(colour(0)));
        // Different sizes: the overlap compared, the rest at the top colour, no panic.
        let small = RgbaImage::from_pixel(20, 32, Rgba([90, 90, 90, 255]));
        let map = flip_map(&small, &a);
        assert_eq!(map.dimensions(), (32, 32));
        assert_eq!(map.get_pixel(25, 3).0, colour(255));
        assert_eq!(map.get_pixel(3, 3).0, colour(0));
        assert_eq!(flip_map(&RgbaImage::new(0, 0), &a).dimensions(), (32, 32));
    }
}
