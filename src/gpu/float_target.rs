//! Float images on every backend: the colour format a float render goes into, chosen by what the
//! device can render to, and what each keeps of the f32 values the shaders compute.
//!
//! | target | format | used where | keeps |
//! |---|---|---|---|
//! | [`FloatTarget::Rgba32Float`] | `Rgba32Float` | it is renderable (Vulkan, Metal, DX12) | f32 exactly |
//! | [`FloatTarget::F32Bits`] | `Rgba32Uint` holding the f32 bit patterns | `Rgba32Float` is not renderable (wgpu's GL backend) | f32 exactly |
//! | [`FloatTarget::Rgba16Float`] | `Rgba16Float` | neither of the above, or asked for | 11 significant bits (relative error ≤ 2⁻¹⁰, one unit in the last place), subnormals below 2⁻¹⁴ in steps of 2⁻²⁴, at most 65504 (larger values are clamped to it) |
//!
//! [`FloatTarget::best`] picks the first the device renders to; the stability matrix
//! (`tests/stability.rs`) runs on every one the device offers, each with its bound
//! ([`FloatTarget::precision`]).

use super::error::RenderError;

/// A colour target of float images.
#[non_exhaustive]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FloatTarget {
    /// `Rgba32Float`: f32 exactly.
    Rgba32Float,
    /// `Rgba32Uint` written with the f32 bit pattern of each channel (`fs_*_bits` in the
    /// shaders) and read back as f32: exactly f32 where `Rgba32Float` cannot be rendered to.
    F32Bits,
    /// `Rgba16Float`: half precision, values clamped to ±65504.
    Rgba16Float,
}

/// What a float target keeps of an f32 value `v`: the stored value differs from it by at most
/// `rel · |v| + abs`, and values beyond `max` are clamped to it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Precision {
    /// Relative rounding error.
    pub rel: f64,
    /// Absolute error near zero (subnormal step).
    pub abs: f64,
    /// Largest value stored.
    pub max: f64,
}

impl FloatTarget {
    /// Every float target, in the order [`FloatTarget::best`] prefers them.
    pub const ALL: [FloatTarget; 3] = [
        FloatTarget::Rgba32Float,
        FloatTarget::F32Bits,
        FloatTarget::Rgba16Float,
    ];

    /// The texture format.
    #[must_use]
    pub fn format(self) -> wgpu::TextureFormat {
        match self {
            FloatTarget::Rgba32Float => wgpu::TextureFormat::Rgba32Float,
            FloatTarget::F32Bits => wgpu::TextureFormat::Rgba32Uint,
            FloatTarget::Rgba16Float => wgpu::TextureFormat::Rgba16Float,
        }
    }

    /// The float target of `format`, if it is one.
    #[must_use]
    pub fn of(format: wgpu::TextureFormat) -> Option<Self> {
        Self::ALL.into_iter().find(|t| t.format() == format)
    }

    /// Renderer options for this target: its format, one sample.
    #[must_use]
    pub fn options(self) -> super::attachments::RendererOptions {
        super::attachments::RendererOptions {
            color_format: self.format(),
            sample_count: 1,
        }
    }

    /// A short name (`rgba32float`, `f32-bits`, `rgba16float`).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            FloatTarget::Rgba32Float => "rgba32float",
            FloatTarget::F32Bits => "f32-bits",
            FloatTarget::Rgba16Float => "rgba16float",
        }
    }

    /// What the target keeps of the computed values.
    #[must_use]
    pub fn precision(self) -> Precision {
        match self {
            FloatTarget::Rgba32Float | FloatTarget::F32Bits => Precision {
                rel: 0.0,
                abs: 0.0,
                max: f64::from(f32::MAX),
            },
            // 10 stored mantissa bits: one unit in the last place is 2^-10 relative. Round to
            // nearest would keep half of it; lavapipe's conversion rounds toward zero (measured:
            // errors up to 0.99 ulp in tests/stability.rs), so the bound is the whole ulp.
            FloatTarget::Rgba16Float => Precision {
                rel: 2f64.powi(-10),
                abs: 2f64.powi(-24),
                max: 65504.0,
            },
        }
    }

    /// Whether `device` can render into this target (checked by creating a 1×1 one inside a
    /// validation error scope).
    #[must_use]
    pub fn renderable(self, device: &wgpu::Device) -> bool {
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("shade float target probe"),
            size: wgpu::Extent3d {
                width: 1,
                height: 1,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: self.format(),
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
            texture_binding_view_dimension: None,
        });
        drop(texture);
        pollster::block_on(scope.pop()).is_none()
    }

    /// The first of [`FloatTarget::ALL`] that `device` renders into.
    ///
    /// # Errors
    /// [`RenderError::Gpu`] if it renders into none of them.
    pub fn best(device: &wgpu::Device) -> Result<Self, RenderError> {
        Self::ALL
            .into_iter()
            .find(|t| t.renderable(device))
            .ok_or_else(|| RenderError::Gpu {
                during: "choosing a float target",
                message: "the device renders into none of Rgba32Float, Rgba32Uint, Rgba16Float"
                    .into(),
            })
    }

    /// Every float target `device` renders into.
    #[must_use]
    pub fn supported(device: &wgpu::Device) -> Vec<Self> {
        Self::ALL
            .into_iter()
            .filter(|t| t.renderable(device))
            .collect()
    }

    /// The f32 values of `texels` read back from this target (tightly packed RGBA).
    #[must_use]
    pub fn decode(self, texels: &[u8]) -> Vec<f32> {
        match self {
            FloatTarget::Rgba32Float | FloatTarget::F32Bits => texels
                .chunks_exact(4)
                .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
                .collect(),
            FloatTarget::Rgba16Float => texels
                .chunks_exact(2)
                .map(|b| super::texels::f16_to_f32(u16::from_le_bytes([b[0], b[1]])))
                .collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bits_decode_as_the_floats_they_hold() {
        let values = [0.0f32, 1.5, -2.25, 1e-40, f32::MAX, 123_456.79];
        let bytes: Vec<u8> = values
            .iter()
            .flat_map(|v| v.to_bits().to_le_bytes())
            .collect();
        assert_eq!(FloatTarget::F32Bits.decode(&bytes), values);
        assert_eq!(FloatTarget::Rgba32Float.decode(&bytes), values);
    }

    #[test]
    fn half_precision_is_stated_as_it_rounds() {
        let p = FloatTarget::Rgba16Float.precision();
        // 1 + 2^-10 is the next half after 1.
        assert!((p.rel - 2f64.powi(-10)).abs() < 1e-12);
        assert_eq!(p.max, 65504.0);
        let half = [0x3c00u16, 0x7bff];
        let bytes: Vec<u8> = half.iter().flat_map(|h| h.to_le_bytes()).collect();
        assert_eq!(FloatTarget::Rgba16Float.decode(&bytes), [1.0, 65504.0]);
    }
}
