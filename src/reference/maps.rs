//! The texture maps at a pixel (maps.wgsl `map_values`), through the reference sampler
//! `crate::texture::sample` with the GPU's LOD rule, and how far a conforming texture unit may
//! lie from it (`docs/verify.md`, rule (d)): the LOD from either derivative a 2×2 quad may give
//! and the norm's allowed approximation, the mip fraction's precision, and the sub-texel
//! precision of the filter weights.

use glam::{DVec2, DVec3, DVec4};

use super::geometry::Surface;
use crate::scene::Scene;
use crate::texture::{lod, sample, TextureMap};

/// Vulkan's minimum `subTexelPrecisionBits` (4): filter weights are exact to 1/16 of a texel.
const SUB_TEXEL: f64 = 1.0 / 16.0;
/// Vulkan's minimum `mipmapPrecisionBits` (4): the LOD's fraction is exact to 1/16.
const MIP_FRACTION: f64 = 1.0 / 16.0;

/// The maps' linear values at a pixel (1 where a factor has none), the k_d map's alpha, and the
/// spread of each over what a conforming texture unit may return.
#[derive(Debug, Clone, Copy)]
pub(crate) struct MapValues {
    pub ka: DVec3,
    pub kd: DVec3,
    pub ks: DVec3,
    pub ke: DVec3,
    pub alpha: f64,
    /// Per map (k_a, k_d, k_s, k_e): the largest deviation (per channel) of the sample.
    pub spread: [DVec3; 4],
    /// The alpha's spread.
    pub alpha_spread: f64,
}

/// The LOD range a conforming GPU may use: the derivative candidates (fine and coarse), the
/// norm between `max(|m_u|, |m_v|)` and `|m_u| + |m_v|` (Vulkan "Scale Factor Operation"), and
/// the fraction's precision. Also the nominal LOD (the reference's `lod`, fine derivatives).
fn lod_range(map: &TextureMap, duv: &[(DVec2, DVec2); 2]) -> (f64, f64, f64) {
    let (w, h) = (map.image.width(), map.image.height());
    let size = DVec2::new(f64::from(w), f64::from(h));
    let m = map.transform.matrix();
    let carry = |d: DVec2| (m * d.extend(0.0)).truncate();
    let nominal = lod(carry(duv[0].0), carry(duv[0].1), w, h);
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for (dx, dy) in duv {
        let (a, b) = (carry(*dx) * size, carry(*dy) * size);
        let low = a.abs().max_element().max(b.abs().max_element());
        let high = (a.x.abs() + a.y.abs()).max(b.x.abs() + b.y.abs());
        lo = lo.min(low.log2());
        hi = hi.max(high.log2());
    }
    (nominal, lo - MIP_FRACTION, hi + MIP_FRACTION)
}

/// How far a GPU's sRGB → linear texel decode may lie from the exact curve for byte `v`: the
/// larger of D3D's 0.5 ULP of the byte's step and llvmpipe's decode (`lp_build_srgb_to_linear`,
/// Mesa `lp_bld_format_srgb.c`: `v / (12.6 · 255)` up to 15, else the cubic
/// `0.0023 + v (0.0030/255 + v (0.6935/255² + v · 0.3012/255³))`) against the exact one.
fn decode_error(v: u8) -> f64 {
    let exact = crate::texture::ColorSpace::Srgb.decode(v);
    let x = f64::from(v);
    let mesa = if x <= 15.0 {
        x / (12.6 * 255.0)
    } else {
        0.0023 + x * (0.0030 / 255.0 + x * (0.6935 / 65025.0 + x * (0.3012 / 16_581_375.0)))
    };
    let step = (crate::texture::ColorSpace::Srgb.decode(v.saturating_add(1)) - exact).abs();
    (mesa - exact).abs().max(0.5 * step)
}

/// The largest texel decode error (per channel; alpha is linear) among the texels a sample
/// at `uv` may read on the levels `lambdas` span: the 4×4 texels around the sample point on
/// each level (the 2×2 the filter reads, and their neighbours the sub-texel moves may reach).
fn texel_decode_error(map: &TextureMap, uv: DVec2, lambdas: &[f64]) -> DVec4 {
    let image = &map.image;
    if image.color != crate::texture::ColorSpace::Srgb {
        return DVec4::ZERO;
    }
    let uv = map.transform.apply(uv);
    let last = image.levels.len() - 1;
    let (mut lo, mut hi) = (last, 0usize);
    for l in lambdas.iter().filter(|l| !l.is_nan()) {
        let level = l.clamp(0.0, last as f64);
        lo = lo.min(level.floor() as usize);
        hi = hi.max((level.ceil() as usize).min(last));
    }
    let mut out = DVec4::ZERO;
    for level in lo.min(hi)..=hi {
        let l = &image.levels[level];
        let at = DVec2::new(uv.x * f64::from(l.width), uv.y * f64::from(l.height)) - 0.5;
        let (x0, y0) = (at.x.floor() as i64, at.y.floor() as i64);
        for dy in -1..=2 {
            for dx in -1..=2 {
                let t = l.texel(
                    map.sampler.wrap_u.texel(x0 + dx, l.width),
                    map.sampler.wrap_v.texel(y0 + dy, l.height),
                );
                out = out.max(DVec4::new(
                    decode_error(t[0]),
                    decode_error(t[1]),
                    decode_error(t[2]),
                    0.0,
                ));
            }
        }
    }
    out
}

/// The sample of `map` at `uv` and its spread.
fn sampled(map: &TextureMap, uv: DVec2, duv: &[(DVec2, DVec2); 2]) -> (DVec4, DVec4) {
    let (nominal, lo, hi) = lod_range(map, duv);
    let value = sample(map, uv, nominal);
    let mut spread = DVec4::ZERO;
    let last = (map.image.levels.len() - 1) as f64;
    let mut lambdas = vec![lo, hi, nominal];
    if lo.is_finite() && hi.is_finite() {
        let mut k = lo.max(-1.0).ceil();
        while k < hi.min(last + 1.0) {
            lambdas.push(k);
            k += 1.0;
        }
    }
    // Sub-texel precision: the sample point may move by 1/16 texel of the finest level used.
    let level = hi.clamp(0.0, last).floor();
    let size = DVec2::new(f64::from(map.image.width()), f64::from(map.image.height()));
    let step = SUB_TEXEL * 2f64.powf(level) / size;
    // The transform scales coordinates: carry the texel step back to the mesh's coordinates.
    let m = map.transform.matrix();
    let inv = glam::DMat2::from_cols(m.x_axis.truncate(), m.y_axis.truncate());
    let back = if inv.determinant().abs() > 1e-300 {
        inv.inverse()
    } else {
        glam::DMat2::IDENTITY
    };
    spread += texel_decode_error(map, uv, &lambdas);
    for lambda in lambdas {
        if lambda.is_nan() {
            continue;
        }
        for d in [
            DVec2::ZERO,
            DVec2::new(step.x, 0.0),
            DVec2::new(-step.x, 0.0),
            DVec2::new(0.0, step.y),
            DVec2::new(0.0, -step.y),
        ] {
            let s = sample(map, uv + back * d, lambda);
            spread = spread.max((s - value).abs());
        }
    }
    (value, spread)
}

/// The maps of surface `s` at texture coordinates `uv` (`None`: the surface has no maps drawn).
pub(crate) fn values(
    scene: &Scene,
    s: &Surface,
    uv: Option<DVec2>,
    duv: &[(DVec2, DVec2); 2],
) -> Option<MapValues> {
    let uv = uv?;
    let maps = s.material.maps;
    if [maps.ka, maps.kd, maps.ks, maps.ke]
        .iter()
        .all(Option::is_none)
    {
        return None;
    }
    let mut out = MapValues {
        ka: DVec3::ONE,
        kd: DVec3::ONE,
        ks: DVec3::ONE,
        ke: DVec3::ONE,
        alpha: 1.0,
        spread: [DVec3::ZERO; 4],
        alpha_spread: 0.0,
    };
    for (k, slot) in [maps.ka, maps.kd, maps.ks, maps.ke].into_iter().enumerate() {
        let Some(map) = slot.and_then(|i| scene.textures.get(i)) else {
            continue;
        };
        let (v, spread) = sampled(map, uv, duv);
        out.spread[k] = spread.truncate();
        match k {
            0 => out.ka = v.truncate(),
            1 => {
                out.kd = v.truncate();
                out.alpha = v.w;
                out.alpha_spread = spread.w;
            }
            2 => out.ks = v.truncate(),
            _ => out.ke = v.truncate(),
        }
    }
    Some(out)
}

/// The normal map of surface `s` at texture coordinates `uv` (`None`: none drawn there): its
/// texel (linear RGB, as `textureSample` returns it before `2 t − 1`) and the spread of each
/// channel over what a conforming texture unit may return, by the same LOD and filter rules
/// as the colour maps.
pub(crate) fn normal_texel(
    scene: &Scene,
    s: &Surface,
    uv: Option<DVec2>,
    duv: &[(DVec2, DVec2); 2],
) -> Option<(DVec3, DVec3)> {
    let map = s.material.maps.normal.and_then(|i| scene.textures.get(i))?;
    let (v, spread) = sampled(map, uv?, duv);
    Some((v.truncate(), spread.truncate()))
}
