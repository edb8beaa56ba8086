//! The reference sampler, in f64: what a GPU's texture unit returns, by the Vulkan and WebGPU
//! rules.
//!
//! - Texel centres are at `(i + 0.5) / size`. Nearest takes the texel holding `u · size`;
//!   bilinear weighs the four texels around `u · size - 0.5`. Texel indices are wrapped per axis
//!   by the sampler's [`Wrap`](super::Wrap) mode.
//! - sRGB texels are decoded to linear before they are weighed (as `*UnormSrgb` formats are).
//! - The level of detail λ comes from the screen-space footprint ([`lod`]). λ <= 0 magnifies:
//!   level 0 with the magnification filter. Above 0 the minification filter is used, on level 0
//!   without mipmaps, on the nearest level (`round(λ)`) with nearest mipmapping, or between
//!   levels `floor(λ)` and `floor(λ) + 1` weighed by the fraction with linear mipmapping; λ is
//!   clamped to the last level.
//!
//! GPUs approximate some of this (8-bit filter weights, the footprint per 2×2 pixel quad, the
//! norm of the derivatives): tests compare where those approximations stay within their
//! tolerance (docs/testing.md).

use glam::{DVec2, DVec4};

use super::{Filter, Sampler, TextureImage, TextureMap};

/// The level of detail for a footprint: the derivatives of the texture coordinates along screen
/// x and y (uv units per pixel), for a texture of `width × height` texels at level 0:
/// `log2(max(|(du/dx·W, dv/dx·H)|, |(du/dy·W, dv/dy·H)|))`.
#[must_use]
pub fn lod(duv_dx: DVec2, duv_dy: DVec2, width: u32, height: u32) -> f64 {
    let size = DVec2::new(f64::from(width), f64::from(height));
    let rho = (duv_dx * size).length().max((duv_dy * size).length());
    if rho > 0.0 {
        rho.log2()
    } else {
        f64::NEG_INFINITY
    }
}

/// The linear RGBA of `map` at texture coordinates `uv` (its transform applied here) with level
/// of detail `lambda`.
#[must_use]
pub fn sample(map: &TextureMap, uv: DVec2, lambda: f64) -> DVec4 {
    let uv = map.transform.apply(uv);
    let image = &map.image;
    let s = &map.sampler;
    if lambda.is_nan() || lambda <= 0.0 {
        return sample_level(image, s, 0, uv, s.mag);
    }
    let last = (image.levels.len() - 1) as f64;
    match s.mip {
        None => sample_level(image, s, 0, uv, s.min),
        Some(Filter::Nearest) => {
            let level = (lambda + 0.5).ceil() - 1.0;
            sample_level(image, s, level.clamp(0.0, last) as usize, uv, s.min)
        }
        Some(Filter::Linear) => {
            let lambda = lambda.min(last);
            let low = lambda.floor();
            let t = lambda - low;
            let a = sample_level(image, s, low as usize, uv, s.min);
            if t == 0.0 {
                return a;
            }
            let b = sample_level(image, s, (low as usize + 1).min(last as usize), uv, s.min);
            a.lerp(b, t)
        }
    }
}

/// The linear RGBA of level `level` of `image` at `uv`, filtered by `filter` and wrapped as
/// `sampler` says.
#[must_use]
pub fn sample_level(
    image: &TextureImage,
    sampler: &Sampler,
    level: usize,
    uv: DVec2,
    filter: Filter,
) -> DVec4 {
    let l = &image.levels[level.min(image.levels.len() - 1)];
    let texel = |x: i64, y: i64| -> DVec4 {
        let t = l.texel(
            sampler.wrap_u.texel(x, l.width),
            sampler.wrap_v.texel(y, l.height),
        );
        DVec4::new(
            image.color.decode(t[0]),
            image.color.decode(t[1]),
            image.color.decode(t[2]),
            f64::from(t[3]) / 255.0,
        )
    };
    let at = DVec2::new(uv.x * f64::from(l.width), uv.y * f64::from(l.height));
    match filter {
        Filter::Nearest => texel(at.x.floor() as i64, at.y.floor() as i64),
        Filter::Linear => {
            let p = at - 0.5;
            let (x0, y0) = (p.x.floor(), p.y.floor());
            let (a, b) = (p.x - x0, p.y - y0);
            let (x0, y0) = (x0 as i64, y0 as i64);
            let top = texel(x0, y0).lerp(texel(x0 + 1, y0), a);
            let bottom = texel(x0, y0 + 1).lerp(texel(x0 + 1, y0 + 1), a);
            top.lerp(bottom, b)
        }
    }
}
