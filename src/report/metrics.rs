//! Linear float images with a coverage mask, and the error figures of one image against another.
//!
//! All figures are in linear space (values 0..1) over the pixels covered in **both** images;
//! pixels covered in only one (the silhouettes of a mesh and of its true surface differ) are
//! counted separately, as the silhouette mismatch.
//!
//! ```
//! use glam::DVec3;
//! use shade::report::{error_figures, LinearImage};
//!
//! let mut reference = LinearImage::new(4, 1, DVec3::ZERO);
//! let mut actual = reference.clone();
//! for x in 0..3 {
//!     reference.set(x, 0, DVec3::splat(0.5));
//!     actual.set(x, 0, DVec3::splat(if x == 0 { 0.6 } else { 0.5 }));
//! }
//! actual.set(3, 0, DVec3::splat(0.5)); // covered in `actual` only
//! let e = error_figures(&reference, &actual);
//! assert_eq!((e.covered, e.silhouette_pixels), (3, 1));
//! assert!((e.max - 0.1).abs() < 1e-12);
//! assert!((e.rmse - (0.01f64 / 3.0).sqrt()).abs() < 1e-12);
//! ```

use glam::DVec3;
use image::RgbaImage;

/// The RMSE of rounding a uniformly distributed value to 8 bits: `1 / (255 √12)` ≈ 0.00113
/// (PSNR ≈ 58.9 dB). An 8-bit render cannot be measured as closer to the reference than about
/// this.
pub const QUANTISATION_RMSE: f64 = 1.0 / (255.0 * 3.464_101_615_137_754_6);

/// A linear RGB image in f64 with a mask of the pixels a surface covers.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearImage {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Linear RGB, row by row from the top.
    pub pixels: Vec<DVec3>,
    /// Whether a surface covers each pixel.
    pub covered: Vec<bool>,
    /// For a reference image: `N·V` at each covered pixel (the cosine between the exact normal
    /// and the direction to the eye; 0 where uncovered), which tells the interior from the
    /// band along the silhouette. `None` for rendered images.
    pub facing: Option<Vec<f64>>,
}

impl LinearImage {
    /// An image of `background` with no pixel covered.
    #[must_use]
    pub fn new(width: u32, height: u32, background: DVec3) -> LinearImage {
        let n = width as usize * height as usize;
        LinearImage {
            width,
            height,
            pixels: vec![background; n],
            covered: vec![false; n],
            facing: None,
        }
    }

    /// Reads an RGBA8 image stored with linear encoding (`value = byte / 255`); a pixel is
    /// covered unless its RGB bytes equal `background` (choose a background the scene cannot
    /// produce on a surface).
    #[must_use]
    pub fn from_linear_rgba8(image: &RgbaImage, background: [u8; 3]) -> LinearImage {
        let (pixels, covered) = image
            .pixels()
            .map(|p| {
                let c = DVec3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2])) / 255.0;
                (c, p.0[..3] != background)
            })
            .unzip();
        LinearImage {
            width: image.width(),
            height: image.height(),
            pixels,
            covered,
            facing: None,
        }
    }

    fn index(&self, x: u32, y: u32) -> usize {
        y as usize * self.width as usize + x as usize
    }

    /// The colour at (`x`, `y`).
    #[must_use]
    pub fn pixel(&self, x: u32, y: u32) -> DVec3 {
        self.pixels[self.index(x, y)]
    }

    /// Whether (`x`, `y`) is covered.
    #[must_use]
    pub fn is_covered(&self, x: u32, y: u32) -> bool {
        self.covered[self.index(x, y)]
    }

    /// Sets (`x`, `y`) to `color` and marks it covered.
    pub fn set(&mut self, x: u32, y: u32, color: DVec3) {
        let i = self.index(x, y);
        self.pixels[i] = color;
        self.covered[i] = true;
    }

    /// The image encoded with the sRGB curve into 8 bits (values clamped to 0..1); pixels not
    /// covered become `background` (linear).
    #[must_use]
    pub fn to_srgb8(&self, background: DVec3) -> RgbaImage {
        let mut out = RgbaImage::new(self.width, self.height);
        for (i, p) in out.pixels_mut().enumerate() {
            let c = if self.covered[i] {
                self.pixels[i]
            } else {
                background
            };
            let [r, g, b] = c.to_array().map(|v| (255.0 * srgb_encode(v) + 0.5) as u8);
            *p = image::Rgba([r, g, b, 255]);
        }
        out
    }
}

/// The sRGB transfer curve of a linear value, clamped to 0..1.
#[must_use]
pub fn srgb_encode(v: f64) -> f64 {
    let v = v.clamp(0.0, 1.0);
    if v <= 0.003_130_8 {
        12.92 * v
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    }
}

/// How far one image is from a reference.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ErrorFigures {
    /// Root mean square error over the channels of the pixels covered in both.
    pub rmse: f64,
    /// The largest channel error.
    pub max: f64,
    /// The 99th percentile (nearest rank) of the per-pixel error (its largest channel).
    pub p99: f64,
    /// `20 log10(1 / rmse)` in dB (infinite for identical images).
    pub psnr: f64,
    /// RMSE over the interior: the pixels covered in both where the reference's `N·V` is at
    /// least `INTERIOR_FACING` (0.5; NaN without [`LinearImage::facing`]).
    pub rmse_interior: f64,
    /// Pixels covered in both images with a channel error over `GROSS_ERROR` (0.1).
    pub gross_pixels: u64,
    /// Pixels covered in both images.
    pub covered: u64,
    /// Pixels covered in one image only.
    pub silhouette_pixels: u64,
    /// `silhouette_pixels` over the pixels covered in either image.
    pub silhouette_fraction: f64,
}

/// Pixels whose exact normal is within 60° of the view direction are "interior": away from the
/// silhouette, where a mesh is seen at a grazing angle and a sag of O(h²) moves the surface point
/// under a pixel by up to O(h).
pub const INTERIOR_FACING: f64 = 0.5;

/// A channel error over this (about 25/255) is gross: far beyond what tessellation does to a
/// pixel of a fine mesh.
pub const GROSS_ERROR: f64 = 0.1;

/// The error figures of `actual` against `reference` (images of the same size).
///
/// # Panics
/// If the sizes differ.
#[must_use]
pub fn error_figures(reference: &LinearImage, actual: &LinearImage) -> ErrorFigures {
    assert_eq!(
        (reference.width, reference.height),
        (actual.width, actual.height),
        "error_figures needs images of the same size"
    );
    let mut sum_sq = 0.0;
    let mut per_pixel = Vec::with_capacity(reference.pixels.len());
    let mut silhouette = 0u64;
    let (mut interior_sq, mut interior) = (0.0, 0u64);
    for i in 0..reference.pixels.len() {
        match (reference.covered[i], actual.covered[i]) {
            (true, true) => {
                let d = (actual.pixels[i] - reference.pixels[i]).abs();
                sum_sq += d.length_squared();
                per_pixel.push(d.max_element());
                if reference
                    .facing
                    .as_ref()
                    .is_some_and(|f| f[i] >= INTERIOR_FACING)
                {
                    interior_sq += d.length_squared();
                    interior += 1;
                }
            }
            (false, false) => {}
            _ => silhouette += 1,
        }
    }
    let covered = per_pixel.len() as u64;
    let rmse = if covered == 0 {
        f64::NAN
    } else {
        (sum_sq / (3.0 * covered as f64)).sqrt()
    };
    per_pixel.sort_by(f64::total_cmp);
    let p99 = nearest_rank(&per_pixel, 0.99);
    let union = covered + silhouette;
    ErrorFigures {
        rmse,
        max: per_pixel.last().copied().unwrap_or(f64::NAN),
        p99,
        psnr: psnr(rmse),
        gross_pixels: per_pixel.iter().filter(|&&e| e > GROSS_ERROR).count() as u64,
        rmse_interior: if interior == 0 {
            f64::NAN
        } else {
            (interior_sq / (3.0 * interior as f64)).sqrt()
        },
        covered,
        silhouette_pixels: silhouette,
        silhouette_fraction: if union == 0 {
            0.0
        } else {
            silhouette as f64 / union as f64
        },
    }
}

/// `20 log10(1 / rmse)` for values in 0..1.
#[must_use]
pub fn psnr(rmse: f64) -> f64 {
    -20.0 * rmse.log10()
}

/// The nearest-rank `p` quantile of sorted values (NaN when empty).
#[must_use]
pub fn nearest_rank(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let n = sorted.len();
    let rank = ((p * n as f64 * (1.0 - 1e-12)).ceil() as usize).clamp(1, n);
    sorted[rank - 1]
}

/// How much of a specular highlight an image shows: the peak of its specular part (`with` minus
/// `without`, the same render with `k_s = 0`) over the peak of the reference's, both over the
/// pixels covered in all four images. 1 is the whole highlight; near 0 it is missing. NaN when the
/// reference has no highlight.
#[must_use]
pub fn highlight_capture(
    reference_with: &LinearImage,
    reference_without: &LinearImage,
    actual_with: &LinearImage,
    actual_without: &LinearImage,
) -> f64 {
    let mut peak_ref = 0.0_f64;
    let mut peak_actual = 0.0_f64;
    for i in 0..reference_with.pixels.len() {
        if !(reference_with.covered[i]
            && reference_without.covered[i]
            && actual_with.covered[i]
            && actual_without.covered[i])
        {
            continue;
        }
        let r = (reference_with.pixels[i] - reference_without.pixels[i]).max_element();
        let a = (actual_with.pixels[i] - actual_without.pixels[i]).max_element();
        peak_ref = peak_ref.max(r);
        peak_actual = peak_actual.max(a);
    }
    if peak_ref <= 1e-9 {
        f64::NAN
    } else {
        peak_actual / peak_ref
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coverage_follows_the_background_bytes() {
        let mut img = RgbaImage::from_pixel(2, 1, image::Rgba([255, 0, 255, 255]));
        img.put_pixel(1, 0, image::Rgba([51, 51, 51, 255]));
        let l = LinearImage::from_linear_rgba8(&img, [255, 0, 255]);
        assert_eq!(l.covered, vec![false, true]);
        assert!((l.pixel(1, 0) - DVec3::splat(0.2)).length() < 1e-12);
    }

    #[test]
    fn quantisation_floor_is_what_rounding_gives() {
        // Values spread evenly over many 8-bit steps, rounded: RMSE ≈ 1 / (255 √12).
        let n = 100_000;
        let mut r = LinearImage::new(n, 1, DVec3::ZERO);
        let mut a = r.clone();
        for x in 0..n {
            let v = f64::from(x) / f64::from(n);
            r.set(x, 0, DVec3::splat(v));
            a.set(x, 0, DVec3::splat((v * 255.0).round() / 255.0));
        }
        let e = error_figures(&r, &a);
        assert!(
            (e.rmse / QUANTISATION_RMSE - 1.0).abs() < 0.01,
            "{}",
            e.rmse
        );
        assert!((e.psnr - 58.9).abs() < 0.1, "{}", e.psnr);
    }

    #[test]
    fn highlight_capture_is_a_ratio_of_peaks() {
        let mut base = LinearImage::new(3, 1, DVec3::ZERO);
        for x in 0..3 {
            base.set(x, 0, DVec3::splat(0.3));
        }
        let mut reference = base.clone();
        reference.set(1, 0, DVec3::splat(0.7));
        let mut actual = base.clone();
        actual.set(2, 0, DVec3::splat(0.4));
        let c = highlight_capture(&reference, &base, &actual, &base);
        assert!((c - 0.25).abs() < 1e-12, "{c}");
        assert!(highlight_capture(&base, &base, &actual, &base).is_nan());
    }
}
