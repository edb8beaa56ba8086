//! The parts of the per-pixel bound that do not depend on the equation (`docs/verify.md`,
//! "The reference and its bound: derivation"): the 8-bit quantisation (a), the rasteriser's
//! snapping (c), and the encoding that carries a linear error into levels (e).

use glam::{DVec3, DVec4};

use crate::scene::{Encoding, ToneMap};

/// Half a level, and the tenth more that D3D's conversion rules allow a float → 8-bit UNORM or
/// sRGB conversion (0.6 ULP; Vulkan leaves the rounding to the implementation).
pub const QUANTISATION: f64 = 0.6;

/// How far (in pixels) the geometry the GPU draws may lie from the exact one: vertices snapped
/// to the rasteriser's 1/256-pixel grid (at most 1/512 per axis), plus the f32 rounding of the
/// projected vertices and of the interpolation plane equations (at most 1/512 of a pixel for
/// images up to 4096 pixels: 8 ULP of 4096).
pub const SNAP_PX: f64 = 1.0 / 256.0;

/// The relative error of a reciprocal-square-root estimate without a Newton step (x86
/// `rsqrtps`: at most 1.5 × 2^-12, Intel's instruction reference).
const RSQRT_ESTIMATE: f64 = 1.5 / 4096.0;

/// How far an 8-bit target's stored level may lie from the exact encoding of linear `c`: half
/// a level of rounding (round to nearest), and for sRGB the encoder's own error. The bound is
/// the larger of D3D's 0.6 ULP ([`QUANTISATION`]) and that of llvmpipe's encoder
/// (`lp_build_linear_to_srgb`: `a x^0.375 + b x^0.5 + c` from chained `rsqrt` estimates, Mesa
/// `src/gallium/auxiliary/gallivm/lp_bld_format_srgb.c`): its curve's distance from sRGB at
/// `c`, plus each power's estimate error (x^0.5 = x·rsqrt(x): 1 estimate; x^0.375 =
/// rsqrt(rsqrt(x·x^0.5)): 1.75 of them).
#[must_use]
pub fn encoder_tolerance(c: f64, encoding: Encoding) -> f64 {
    let c = if c.is_nan() { 0.0 } else { c.clamp(0.0, 1.0) };
    if encoding == Encoding::Linear || c <= 0.003_130_8 {
        return QUANTISATION;
    }
    let (a, b, k) = (
        0.675 * 1.0622 * 255.0,
        0.325 * 1.0622 * 255.0,
        -0.0620 * 255.0,
    );
    let (p375, p5) = (c.powf(0.375), c.sqrt());
    let curve = a * p375 + b * p5 + k;
    let estimates = a * p375 * 1.75 * RSQRT_ESTIMATE + b * p5 * RSQRT_ESTIMATE;
    QUANTISATION.max(0.5 + (curve - encode_level(c, encoding)).abs() + estimates)
}

/// `c` (linear, clamped to [0, 1]) in 8-bit levels (0..=255, before rounding), encoded as
/// `encoding` says.
#[must_use]
pub fn encode_level(c: f64, encoding: Encoding) -> f64 {
    let c = if c.is_nan() { 0.0 } else { c.clamp(0.0, 1.0) };
    let v = match encoding {
        Encoding::Linear => c,
        _ => {
            if c <= 0.003_130_8 {
                c * 12.92
            } else {
                1.055 * c.powf(1.0 / 2.4) - 0.055
            }
        }
    };
    v * 255.0
}

/// `c` (RGB, tone mapped) encoded, with alpha `a` (0..1), in levels.
pub(crate) fn encode_rgba(c: DVec3, a: f64, encoding: Encoding) -> DVec4 {
    DVec4::new(
        encode_level(c.x, encoding),
        encode_level(c.y, encoding),
        encode_level(c.z, encoding),
        a.clamp(0.0, 1.0) * 255.0,
    )
}

/// How far a linear error `e` (per channel, before the tone map) of value `sum` moves the
/// encoded level: the largest change of the tone map and encoding over `sum ± e` (rule (e):
/// the encoding's own slope, 12.92 near 0 for sRGB, comes in here).
pub(crate) fn through_encoding(
    sum: DVec3,
    e: DVec3,
    tone: ToneMap,
    encoding: Encoding,
    tone_first: bool,
) -> DVec3 {
    let one = |s: f64, e: f64| -> f64 {
        let f = |c: f64| {
            let m = if tone_first {
                crate::lighting::tone_map(DVec3::splat(c), tone).x
            } else {
                c
            };
            encode_level(m, encoding)
        };
        let mid = f(s);
        let (lo, hi) = (f(s - e), f(s + e));
        (lo - mid).abs().max((hi - mid).abs())
    };
    DVec3::new(one(sum.x, e.x), one(sum.y, e.y), one(sum.z, e.z))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn encoding_matches_the_texture_encoder() {
        for i in 0..=1000 {
            let c = f64::from(i) / 1000.0;
            let level = encode_level(c, Encoding::Srgb).round() as u8;
            assert_eq!(level, crate::texture::ColorSpace::Srgb.encode(c), "{c}");
        }
        assert_eq!(encode_level(f64::NAN, Encoding::Srgb), 0.0);
    }

    #[test]
    fn the_srgb_slope_near_zero_widens_an_error() {
        let e = DVec3::splat(1e-4);
        let dark = through_encoding(DVec3::splat(0.001), e, ToneMap::Clamp, Encoding::Srgb, true);
        let bright = through_encoding(DVec3::splat(0.9), e, ToneMap::Clamp, Encoding::Srgb, true);
        assert!(dark.x > 5.0 * bright.x, "{dark} {bright}");
        let lin = through_encoding(DVec3::splat(0.5), e, ToneMap::Clamp, Encoding::Linear, true);
        assert!((lin.x - 255e-4).abs() < 1e-9);
    }
}
