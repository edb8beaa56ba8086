//! Texels as colour formats store them, converted to RGBA8.

use crate::scene::Encoding;

/// The colour formats that [`texels_to_rgba8`] (and so every readback of shade) converts.
pub const READBACK_FORMATS: [wgpu::TextureFormat; 5] = [
    wgpu::TextureFormat::Rgba8Unorm,
    wgpu::TextureFormat::Rgba8UnormSrgb,
    wgpu::TextureFormat::Bgra8Unorm,
    wgpu::TextureFormat::Bgra8UnormSrgb,
    wgpu::TextureFormat::Rgba16Float,
];

/// Converts tightly packed texels of `format` to RGBA8, or `None` for a format outside
/// [`READBACK_FORMATS`] or a length that is not a whole number of texels.
///
/// - `Rgba8Unorm`, `Rgba8UnormSrgb`: returned as stored. The format decides the encoding: an
///   `*Srgb` target holds sRGB-encoded bytes (the GPU encoded them on write), any other linear
///   ones, `byte = round(255 · value)`.
/// - `Bgra8Unorm`, `Bgra8UnormSrgb`: the same, with blue and red swapped back to RGBA.
/// - `Rgba16Float`: linear values, clamped to `[0, 1]` and encoded as `float_encoding` says
///   (sRGB transfer curve or linear), then rounded to bytes; alpha is always linear.
///
/// ```
/// use shade::gpu::texels_to_rgba8;
/// use shade::scene::Encoding;
/// use wgpu::TextureFormat;
///
/// let bgra = [10, 20, 30, 255];
/// assert_eq!(texels_to_rgba8(TextureFormat::Bgra8Unorm, Encoding::Srgb, &bgra), Some(vec![30, 20, 10, 255]));
/// // 0.5 and 1.0 as f16 (0x3800, 0x3C00), little-endian: sRGB(0.5) = 0.7354 → 188.
/// let half = [0x00, 0x38, 0x00, 0x38, 0x00, 0x38, 0x00, 0x3C];
/// assert_eq!(texels_to_rgba8(TextureFormat::Rgba16Float, Encoding::Srgb, &half), Some(vec![188, 188, 188, 255]));
/// assert_eq!(texels_to_rgba8(TextureFormat::Rgba16Float, Encoding::Linear, &half), Some(vec![128, 128, 128, 255]));
/// ```
#[must_use]
pub fn texels_to_rgba8(
    format: wgpu::TextureFormat,
    float_encoding: Encoding,
    texels: &[u8],
) -> Option<Vec<u8>> {
    into_rgba8(format, float_encoding, texels.to_vec())
}

/// [`texels_to_rgba8`] taking the texels by value: RGBA8 comes back as it is (no copy), BGRA8
/// is swizzled in place.
pub(crate) fn into_rgba8(
    format: wgpu::TextureFormat,
    float_encoding: Encoding,
    mut texels: Vec<u8>,
) -> Option<Vec<u8>> {
    use wgpu::TextureFormat as F;
    match format {
        F::Rgba8Unorm | F::Rgba8UnormSrgb if texels.len().is_multiple_of(4) => Some(texels),
        F::Bgra8Unorm | F::Bgra8UnormSrgb if texels.len().is_multiple_of(4) => {
            for p in texels.chunks_exact_mut(4) {
                p.swap(0, 2);
            }
            Some(texels)
        }
        F::Rgba16Float if texels.len().is_multiple_of(8) => Some(
            texels
                .chunks_exact(2)
                .enumerate()
                .map(|(i, h)| {
                    let v = f16_to_f32(u16::from_le_bytes([h[0], h[1]]));
                    let alpha = i % 4 == 3;
                    to_byte(if alpha { v } else { encode(float_encoding, v) })
                })
                .collect(),
        ),
        _ => None,
    }
}

/// `value` (linear, clamped to `[0, 1]`; NaN as 0) under `encoding`.
fn encode(encoding: Encoding, value: f32) -> f32 {
    let v = if value.is_nan() {
        0.0
    } else {
        value.clamp(0.0, 1.0)
    };
    match encoding {
        Encoding::Linear => v,
        Encoding::Srgb if v <= 0.003_130_8 => v * 12.92,
        Encoding::Srgb => 1.055 * v.powf(1.0 / 2.4) - 0.055,
    }
}

/// `round(255 · v)` of `v` clamped to `[0, 1]`.
fn to_byte(v: f32) -> u8 {
    let v = if v.is_nan() { 0.0 } else { v.clamp(0.0, 1.0) };
    (v * 255.0).round() as u8
}

/// IEEE 754 binary16 to f32, exactly (subnormals, infinities and NaN included).
pub(crate) fn f16_to_f32(h: u16) -> f32 {
    half::f16::from_bits(h).to_f32()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn half_floats_decode_exactly() {
        assert_eq!(f16_to_f32(0x0000), 0.0);
        assert_eq!(f16_to_f32(0x3C00), 1.0);
        assert_eq!(f16_to_f32(0xC000), -2.0);
        assert_eq!(f16_to_f32(0x3555), 0.333_251_95);
        assert_eq!(f16_to_f32(0x0001), 2f32.powi(-24));
        assert_eq!(f16_to_f32(0x7BFF), 65504.0);
        assert_eq!(f16_to_f32(0x7C00), f32::INFINITY);
        assert!(f16_to_f32(0x7E00).is_nan());
    }

    #[test]
    fn float_texels_are_clamped_and_encoded_once() {
        // -1, 2, NaN, 0.25 as f16.
        let texels: Vec<u8> = [0xBC00u16, 0x4000, 0x7E00, 0x3400]
            .iter()
            .flat_map(|h| h.to_le_bytes())
            .collect();
        let linear = texels_to_rgba8(wgpu::TextureFormat::Rgba16Float, Encoding::Linear, &texels);
        assert_eq!(linear, Some(vec![0, 255, 0, 64]));
        let srgb = texels_to_rgba8(wgpu::TextureFormat::Rgba16Float, Encoding::Srgb, &texels);
        assert_eq!(srgb, Some(vec![0, 255, 0, 64]), "alpha stays linear");
        // The sRGB curve at a few points: 0.0031308 → 0.04045, 0.214 → 0.5, 1 → 1.
        assert!((encode(Encoding::Srgb, 0.003_130_8) - 0.040_45).abs() < 1e-5);
        assert!((encode(Encoding::Srgb, 0.214_041_14) - 0.5).abs() < 1e-5);
        assert!((encode(Encoding::Srgb, 1.0) - 1.0).abs() < 1e-6);
        assert_eq!(to_byte(encode(Encoding::Srgb, 1.0)), 255);
    }

    #[test]
    fn other_formats_and_ragged_lengths_are_refused() {
        let f = wgpu::TextureFormat::Rgba32Float;
        assert_eq!(texels_to_rgba8(f, Encoding::Srgb, &[0; 16]), None);
        let f = wgpu::TextureFormat::Rgba16Float;
        assert_eq!(texels_to_rgba8(f, Encoding::Srgb, &[0; 12]), None);
        let f = wgpu::TextureFormat::Bgra8Unorm;
        assert_eq!(texels_to_rgba8(f, Encoding::Srgb, &[0; 5]), None);
    }
}
