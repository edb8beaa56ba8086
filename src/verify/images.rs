//! Pictures of a failing term: the GPU's and the reference's image (linear values clamped to
//! 0..=1, as 8-bit), and a heat map of where the GPU lies beyond the bound.

use glam::DVec4;
use image::{Rgba, RgbaImage};

use crate::reference::Plane;

/// A linear image (values per pixel, `width × height`) as 8-bit, clamped to 0..=1 (`scale` 1),
/// or 8-bit levels as they are (`scale` 1/255).
#[must_use]
pub fn term_png(values: &[DVec4], width: u32, height: u32, scale: f64) -> RgbaImage {
    RgbaImage::from_fn(width, height, |x, y| {
        let v = values
            .get((y * width + x) as usize)
            .copied()
            .unwrap_or(DVec4::ZERO);
        let c = |v: f64| {
            if v.is_nan() {
                255
            } else {
                ((v * scale).clamp(0.0, 1.0) * 255.0).round() as u8
            }
        };
        Rgba([c(v.x), c(v.y), c(v.z), 255])
    })
}

/// Where `gpu` lies beyond `plane`'s bound (both in the plane's units, scaled by `scale` into
/// 1/255 units): the reference's luma, dimmed, where within; red to yellow as the excess grows
/// from the bound to 16 times it.
#[must_use]
pub fn heat_map(gpu: &[DVec4], plane: &Plane, width: u32, height: u32, scale: f64) -> RgbaImage {
    RgbaImage::from_fn(width, height, |x, y| {
        let i = (y * width + x) as usize;
        let g = gpu.get(i).copied().unwrap_or(DVec4::ZERO) * scale;
        let v = plane.value.get(i).copied().unwrap_or(DVec4::ZERO) * scale;
        let b = plane.bound.get(i).copied().unwrap_or(DVec4::ZERO) * scale;
        let mut ratio: f64 = 0.0;
        for c in 0..3 {
            let d = (g[c] - v[c]).abs();
            let r = if d.is_nan() {
                f64::INFINITY
            } else {
                (d - b[c]) / b[c].max(1e-3)
            };
            ratio = ratio.max(r);
        }
        let alternatives = plane.alternatives.get(i).into_iter().flatten();
        for (av, ab) in alternatives {
            let mut r: f64 = 0.0;
            for c in 0..3 {
                r = r.max(
                    ((g[c] - av[c] * scale).abs() - ab[c] * scale) / (ab[c] * scale).max(1e-3),
                );
            }
            ratio = ratio.min(r);
        }
        if ratio > 0.0 {
            let t = (ratio / 16.0).clamp(0.0, 1.0);
            Rgba([160 + (95.0 * t) as u8, (230.0 * t) as u8, 0, 255])
        } else {
            let luma = (0.2126 * v.x + 0.7152 * v.y + 0.0722 * v.z) / 255.0;
            let grey = (luma.clamp(0.0, 1.0) * 0.25 * 255.0) as u8;
            Rgba([grey, grey, grey, 255])
        }
    })
}
