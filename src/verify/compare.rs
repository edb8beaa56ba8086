//! The comparison of one GPU image with one plane of the reference: a pixel passes when every
//! colour channel lies within its bound of the reference's value (an [`Coverage::Edge`] pixel:
//! of the value or of any of its alternatives); the figures of the pixels that do not.
//!
//! Figures are in 1/255 units throughout: the composite is compared in 8-bit levels as it is,
//! a term's linear values are scaled by 255 (so `+37/255` reads the same for both).

use glam::DVec4;

use super::verdict::{CoverageName, FailureKind, PlaneFigures, Worst};
use crate::reference::{Coverage, Hit, Plane};

/// What a comparison needs to know of each pixel beside the plane.
#[derive(Debug, Clone, Copy)]
pub struct Pixels<'a> {
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// The reference's hits.
    pub hits: &'a [Option<Hit>],
    /// The reference's coverage.
    pub coverage: &'a [Coverage],
    /// Per pixel: whether the compared factor is textured there (its object's material has a
    /// map on the term's factor).
    pub textured: &'a [bool],
    /// Per pixel: left out of the comparison (a shadow map disagreeing with exact visibility).
    pub excluded: &'a [bool],
}

/// How far `gpu` lies beyond `(value, bound)` in its worst colour channel (≤ 0: within), with
/// that channel's signed delta and bound.
fn excess(gpu: DVec4, value: DVec4, bound: DVec4) -> (f64, f64, f64) {
    let mut worst = (f64::NEG_INFINITY, 0.0, 0.0);
    for c in 0..3 {
        let d = gpu[c] - value[c];
        let b = if bound[c].is_finite() {
            bound[c].max(0.0)
        } else {
            f64::INFINITY
        };
        // A NaN on either side never passes.
        let e = if d.is_nan() {
            f64::INFINITY
        } else {
            d.abs() - b
        };
        if e > worst.0 {
            worst = (e, d, b);
        }
    }
    worst
}

/// How the pixel `i` fares: `(excess, signed delta, bound)` of the candidate that fits best.
fn judge(plane: &Plane, coverage: Coverage, i: usize, gpu: DVec4, scale: f64) -> (f64, f64, f64) {
    let at = |v: DVec4, b: DVec4| {
        let (e, d, b) = excess(gpu * scale, v * scale, b * scale);
        (e, d, b)
    };
    let value = plane.value.get(i).copied().unwrap_or(DVec4::ZERO);
    let bound = plane.bound.get(i).copied().unwrap_or(DVec4::ZERO);
    let mut best = at(value, bound);
    if coverage == Coverage::Edge {
        for (v, b) in plane.alternatives.get(i).into_iter().flatten() {
            let other = at(*v, *b);
            if other.0 < best.0 {
                best = other;
            }
        }
    }
    best
}

/// Compares `gpu` (per pixel, in the plane's units) with `plane`, scaling both by `scale` into
/// 1/255 units, and names the figures `term` (`describe`: the term in words).
#[must_use]
pub fn compare_plane(
    term: &str,
    describe: &str,
    plane: &Plane,
    gpu: &[DVec4],
    pixels: &Pixels<'_>,
    scale: f64,
) -> PlaneFigures {
    let n = (pixels.width as usize) * (pixels.height as usize);
    let mut f = PlaneFigures::new(term, describe);
    f.over_mask = vec![false; n];
    let mut bounds = Vec::with_capacity(n);
    let mut bbox: Option<[u32; 4]> = None;
    let mut worst_excess = f64::NEG_INFINITY;
    for (i, &g) in gpu.iter().enumerate().take(n) {
        if pixels.excluded.get(i).copied().unwrap_or(false) {
            f.excluded += 1;
            continue;
        }
        let coverage = pixels.coverage.get(i).copied().unwrap_or_default();
        let (e, delta, bound) = judge(plane, coverage, i, g, scale);
        f.compared += 1;
        if bound.is_finite() {
            bounds.push(bound);
        }
        if e <= 0.0 {
            continue;
        }
        f.over += 1;
        f.over_mask[i] = true;
        let (x, y) = (
            (i % pixels.width as usize) as u32,
            (i / pixels.width as usize) as u32,
        );
        let hit = pixels.hits.get(i).copied().flatten();
        if coverage != Coverage::Interior || hit.is_none() {
            f.over_on_edges += 1;
        }
        if pixels.textured.get(i).copied().unwrap_or(false) {
            f.over_textured += 1;
        }
        bbox = Some(match bbox {
            None => [x, y, x, y],
            Some([x0, y0, x1, y1]) => [x0.min(x), y0.min(y), x1.max(x), y1.max(y)],
        });
        if e > worst_excess {
            worst_excess = e;
            f.worst = Some(Worst {
                x,
                y,
                delta: if delta.is_finite() { delta } else { f64::MAX },
                bound,
                coverage: CoverageName::of(coverage),
            });
        }
    }
    f.region = bbox;
    bounds.sort_by(f64::total_cmp);
    f.typical_bound = bounds.get(bounds.len() / 2).copied().unwrap_or(0.0);
    f.max_bound = bounds.last().copied().unwrap_or(0.0);
    f.kind = f.classify();
    f
}

impl PlaneFigures {
    /// What kind of failure the figures show, if any: coverage when most failing pixels are on
    /// an edge or footprint (or the reference saw the background there), texture filtering when
    /// most are textured on the term's factor, shading otherwise.
    fn classify(&self) -> Option<FailureKind> {
        if self.over == 0 {
            None
        } else if self.over_on_edges * 2 > self.over {
            Some(FailureKind::Coverage)
        } else if self.over_textured * 2 > self.over {
            Some(FailureKind::TextureFiltering)
        } else {
            Some(FailureKind::Shading)
        }
    }
}

/// An 8-bit RGBA image as levels (0..=255) per pixel.
#[must_use]
pub fn levels(image: &image::RgbaImage) -> Vec<DVec4> {
    image
        .pixels()
        .map(|p| DVec4::from_array(p.0.map(f64::from)))
        .collect()
}

/// A float RGBA image as its values per pixel.
#[must_use]
pub fn linear(image: &image::Rgba32FImage) -> Vec<DVec4> {
    image
        .pixels()
        .map(|p| DVec4::from_array(p.0.map(f64::from)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plane(n: usize, v: f64, b: f64) -> Plane {
        Plane {
            value: vec![DVec4::splat(v); n],
            bound: vec![DVec4::splat(b); n],
            alternatives: vec![Vec::new(); n],
        }
    }

    struct Fixture {
        hits: Vec<Option<Hit>>,
        coverage: Vec<Coverage>,
        textured: Vec<bool>,
        excluded: Vec<bool>,
    }

    impl Fixture {
        fn new(n: usize) -> Fixture {
            let hit = Hit {
                object: 0,
                polygon: 0,
                triangle: 0,
                depth: 1.0,
                front: true,
            };
            Fixture {
                hits: vec![Some(hit); n],
                coverage: vec![Coverage::Interior; n],
                textured: vec![false; n],
                excluded: vec![false; n],
            }
        }
        fn pixels(&self, w: u32, h: u32) -> Pixels<'_> {
            Pixels {
                width: w,
                height: h,
                hits: &self.hits,
                coverage: &self.coverage,
                textured: &self.textured,
                excluded: &self.excluded,
            }
        }
    }

    #[test]
    fn within_the_bound_passes_and_beyond_it_fails_with_the_worst_pixel() {
        let (w, h) = (4, 3);
        let p = plane(12, 100.0, 1.5);
        let fx = Fixture::new(12);
        let mut gpu = vec![DVec4::splat(101.0); 12];
        let f = compare_plane("composite", "composite", &p, &gpu, &fx.pixels(w, h), 1.0);
        assert_eq!((f.compared, f.over, f.kind), (12, 0, None));
        assert_eq!(f.typical_bound, 1.5);
        gpu[5].y = 137.0;
        gpu[6].x = 98.0;
        let f = compare_plane("composite", "composite", &p, &gpu, &fx.pixels(w, h), 1.0);
        assert_eq!(f.over, 2);
        let worst = f.worst.unwrap();
        assert_eq!((worst.x, worst.y, worst.delta), (1, 1, 37.0));
        assert_eq!(f.region, Some([1, 1, 2, 1]));
        assert_eq!(f.kind, Some(FailureKind::Shading));
    }

    #[test]
    fn an_edge_pixel_passes_on_any_alternative_and_others_do_not() {
        let mut p = plane(2, 10.0, 1.0);
        p.alternatives[0] = vec![(DVec4::splat(200.0), DVec4::splat(1.0))];
        p.alternatives[1] = vec![(DVec4::splat(200.0), DVec4::splat(1.0))];
        let mut fx = Fixture::new(2);
        fx.coverage[0] = Coverage::Edge;
        fx.coverage[1] = Coverage::Footprint;
        let gpu = vec![DVec4::splat(200.5); 2];
        let f = compare_plane("composite", "composite", &p, &gpu, &fx.pixels(2, 1), 1.0);
        assert_eq!(f.over, 1, "the footprint pixel has no alternatives");
        assert_eq!(f.kind, Some(FailureKind::Coverage));
    }

    #[test]
    fn terms_scale_to_255ths_and_excluded_pixels_are_not_judged() {
        let p = plane(3, 0.5, 0.002);
        let mut fx = Fixture::new(3);
        fx.excluded[2] = true;
        fx.textured = vec![true; 3];
        let gpu = vec![DVec4::splat(0.6), DVec4::splat(0.5), DVec4::splat(0.0)];
        let f = compare_plane("diffuse_1", "diffuse", &p, &gpu, &fx.pixels(3, 1), 255.0);
        assert_eq!((f.compared, f.over, f.excluded), (2, 1, 1));
        let worst = f.worst.unwrap();
        assert!((worst.delta - 25.5).abs() < 1e-9 && (worst.bound - 0.51).abs() < 1e-9);
        assert_eq!(f.kind, Some(FailureKind::TextureFiltering));
    }

    #[test]
    fn nan_never_passes() {
        let p = plane(1, 0.5, 1.0);
        let fx = Fixture::new(1);
        let gpu = vec![DVec4::new(f64::NAN, 0.5, 0.5, 1.0)];
        let f = compare_plane("ambient", "ambient", &p, &gpu, &fx.pixels(1, 1), 255.0);
        assert_eq!(f.over, 1);
        assert!(f.worst.unwrap().delta.is_finite());
    }
}
