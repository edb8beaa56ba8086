//! Offscreen colour and depth targets, readback into CPU memory, and the conversion of the
//! colour formats shade renders into to RGBA8.

use super::frame::{check_size, FrameAttachments};
use super::{RenderError, RendererOptions};
use crate::scene::Encoding;

/// The depth format of every pass (reversed depth: cleared to 0, test `Greater`).
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// Rows of a texture-to-buffer copy are padded to this many bytes.
pub const ROW_ALIGNMENT: u32 = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;

/// The colour formats that [`texels_to_rgba8`] (and so every readback of shade) converts.
pub const READBACK_FORMATS: [wgpu::TextureFormat; 5] = [
    wgpu::TextureFormat::Rgba8Unorm,
    wgpu::TextureFormat::Rgba8UnormSrgb,
    wgpu::TextureFormat::Bgra8Unorm,
    wgpu::TextureFormat::Bgra8UnormSrgb,
    wgpu::TextureFormat::Rgba16Float,
];

/// A single-sample colour texture that can be copied out, with the depth buffer (and, when
/// multisampled, the multisampled colour texture resolved into it) of a pass drawing into it.
#[derive(Debug)]
pub struct OffscreenTarget {
    /// Colour texture (RENDER_ATTACHMENT | COPY_SRC, one sample): the resolve target of a
    /// multisampled pass.
    pub color: wgpu::Texture,
    /// Its view.
    pub color_view: wgpu::TextureView,
    /// Depth texture view, with the target's sample count.
    pub depth_view: wgpu::TextureView,
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    attachments: FrameAttachments,
}

impl OffscreenTarget {
    /// Creates a single-sample `width`×`height` target of `format`.
    ///
    /// # Errors
    /// [`RenderError::TooLarge`] if a side is 0 or exceeds the device's maximum texture size.
    pub fn new(
        device: &wgpu::Device,
        width: u32,
        height: u32,
        format: wgpu::TextureFormat,
    ) -> Result<Self, RenderError> {
        Self::with_options(
            device,
            width,
            height,
            RendererOptions {
                color_format: format,
                sample_count: 1,
            },
        )
    }

    /// Creates a `width`×`height` target for a renderer made with `options`: with
    /// `sample_count > 1`, passes draw into a multisampled colour and depth texture that is
    /// resolved into [`color`](Self::color) at the end of the pass.
    ///
    /// # Errors
    /// As [`OffscreenTarget::new`].
    pub fn with_options(
        device: &wgpu::Device,
        width: u32,
        height: u32,
        options: RendererOptions,
    ) -> Result<Self, RenderError> {
        check_size(device, (width, height))?;
        let attachments = FrameAttachments::new(device, options, (width, height))?;
        let color = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("shade colour target"),
            size: wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: options.color_format,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        Ok(Self {
            color_view: color.create_view(&wgpu::TextureViewDescriptor::default()),
            depth_view: attachments.depth_view().clone(),
            color,
            width,
            height,
            attachments,
        })
    }

    /// Samples per pixel of the pass (the colour texture itself always has one).
    #[must_use]
    pub fn sample_count(&self) -> u32 {
        self.attachments.options().sample_count
    }

    /// Begins a render pass that clears the target to `background` and its depth to 0
    /// (reversed depth), resolving into [`color`](Self::color) when multisampled.
    pub fn begin_pass<'e>(
        &self,
        encoder: &'e mut wgpu::CommandEncoder,
        background: wgpu::Color,
    ) -> wgpu::RenderPass<'e> {
        self.attachments
            .begin_pass(encoder, &self.color_view, background)
    }

    /// [`OffscreenTarget::begin_pass`] with timestamp writes around the pass.
    pub(crate) fn begin_timed_pass<'e>(
        &self,
        encoder: &'e mut wgpu::CommandEncoder,
        background: wgpu::Color,
        timestamp_writes: Option<wgpu::RenderPassTimestampWrites<'_>>,
    ) -> wgpu::RenderPass<'e> {
        self.attachments
            .begin_timed_pass(encoder, &self.color_view, background, timestamp_writes)
    }

    /// Whether this target fits a renderer with `options` at `size`.
    pub(crate) fn fits(&self, options: RendererOptions, size: (u32, u32)) -> bool {
        self.attachments.options() == options && (self.width, self.height) == size
    }
}

/// Bytes per padded row for `width` pixels of `bytes_per_pixel`.
#[must_use]
pub fn padded_row_bytes(width: u32, bytes_per_pixel: u32) -> u32 {
    (width * bytes_per_pixel).div_ceil(ROW_ALIGNMENT) * ROW_ALIGNMENT
}

/// A buffer a colour texture was copied into, waiting to be mapped.
#[derive(Debug)]
pub struct PendingReadback {
    buffer: wgpu::Buffer,
    layout: RowLayout,
    format: wgpu::TextureFormat,
}

/// Records a copy of the whole colour texture of `target` into a new mappable buffer.
#[must_use]
pub fn copy_to_buffer(
    device: &wgpu::Device,
    encoder: &mut wgpu::CommandEncoder,
    target: &OffscreenTarget,
) -> PendingReadback {
    copy_unchecked(device, encoder, &target.color)
}

/// Records a copy of mip level 0 of `texture` (the caller's, created with
/// `TextureUsages::COPY_SRC`) into a new mappable buffer; nothing is submitted. After the
/// caller submits `encoder`, [`PendingReadback::wait_image`] returns the image.
///
/// # Errors
/// [`RenderError::Readback`] if the texture is multisampled, not 2D, lacks `COPY_SRC` or has a
/// format outside [`READBACK_FORMATS`].
pub fn copy_texture_to_buffer(
    device: &wgpu::Device,
    encoder: &mut wgpu::CommandEncoder,
    texture: &wgpu::Texture,
) -> Result<PendingReadback, RenderError> {
    let problem = if !READBACK_FORMATS.contains(&texture.format()) {
        Some(format!(
            "format {:?} is not one of {READBACK_FORMATS:?}",
            texture.format()
        ))
    } else if texture.sample_count() != 1 {
        Some(format!(
            "the texture has {} samples; copy its single-sample resolve target instead",
            texture.sample_count()
        ))
    } else if !texture.usage().contains(wgpu::TextureUsages::COPY_SRC) {
        Some("the texture was not created with TextureUsages::COPY_SRC".to_owned())
    } else if texture.dimension() != wgpu::TextureDimension::D2 {
        Some("the texture is not 2D".to_owned())
    } else {
        None
    };
    match problem {
        Some(message) => Err(RenderError::Readback { message }),
        None => Ok(copy_unchecked(device, encoder, texture)),
    }
}

fn copy_unchecked(
    device: &wgpu::Device,
    encoder: &mut wgpu::CommandEncoder,
    texture: &wgpu::Texture,
) -> PendingReadback {
    let layout = RowLayout::of(texture.width(), texture.height(), texture.format());
    let buffer = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("shade readback"),
        size: layout.buffer_size(),
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    record_copy(encoder, texture, &buffer, layout);
    PendingReadback {
        buffer,
        layout,
        format: texture.format(),
    }
}

/// How a texture's rows lie in a readback buffer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct RowLayout {
    pub width: u32,
    pub height: u32,
    /// Bytes per row in the buffer (a multiple of [`ROW_ALIGNMENT`]).
    pub padded: u32,
    pub bytes_per_pixel: u32,
}

impl RowLayout {
    pub(crate) fn of(width: u32, height: u32, format: wgpu::TextureFormat) -> Self {
        let bytes_per_pixel = format.block_copy_size(None).unwrap_or(4);
        Self {
            width,
            height,
            padded: padded_row_bytes(width, bytes_per_pixel),
            bytes_per_pixel,
        }
    }

    /// Bytes of the buffer the rows are copied into.
    pub(crate) fn buffer_size(self) -> u64 {
        u64::from(self.padded) * u64::from(self.height)
    }

    /// Bytes of one tightly packed row.
    fn row(self) -> usize {
        (self.width * self.bytes_per_pixel) as usize
    }
}

/// Maps `buffer` (a submitted copy laid out as `layout`), waits for it, and replaces `out` with
/// its tightly packed rows: one copy out of the mapping (a single `memcpy` when rows need no
/// padding), then the buffer is unmapped for reuse. `out` keeps its allocation between calls.
pub(crate) fn read_rows(
    device: &wgpu::Device,
    buffer: &wgpu::Buffer,
    layout: RowLayout,
    out: &mut Vec<u8>,
) -> Result<(), RenderError> {
    let slice = buffer.slice(..layout.buffer_size());
    let (tx, rx) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    let readback = |e: &dyn std::fmt::Display| RenderError::Readback {
        message: e.to_string(),
    };
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(|e| readback(&e))?;
    rx.recv()
        .map_err(|e| readback(&e))?
        .map_err(|e| readback(&e))?;
    let row = layout.row();
    out.clear();
    out.reserve(row * layout.height as usize);
    {
        let data = slice.get_mapped_range().map_err(|e| readback(&e))?;
        if row == layout.padded as usize {
            out.extend_from_slice(&data[..row * layout.height as usize]);
        } else {
            for y in 0..layout.height as usize {
                let start = y * layout.padded as usize;
                out.extend_from_slice(&data[start..start + row]);
            }
        }
    }
    buffer.unmap();
    Ok(())
}

/// Records a copy of mip level 0 of `texture` into `buffer`, laid out as `layout`.
pub(crate) fn record_copy(
    encoder: &mut wgpu::CommandEncoder,
    texture: &wgpu::Texture,
    buffer: &wgpu::Buffer,
    layout: RowLayout,
) {
    encoder.copy_texture_to_buffer(
        wgpu::TexelCopyTextureInfo {
            texture,
            mip_level: 0,
            origin: wgpu::Origin3d::ZERO,
            aspect: wgpu::TextureAspect::All,
        },
        wgpu::TexelCopyBufferInfo {
            buffer,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(layout.padded),
                rows_per_image: Some(layout.height),
            },
        },
        wgpu::Extent3d {
            width: layout.width,
            height: layout.height,
            depth_or_array_layers: 1,
        },
    );
}

impl PendingReadback {
    /// Waits for the copy (after the encoder was submitted) and returns the tightly packed rows
    /// of texels, as the texture stores them.
    ///
    /// # Errors
    /// [`RenderError::Readback`] if mapping fails or the device is lost.
    pub fn wait(self, device: &wgpu::Device) -> Result<Vec<u8>, RenderError> {
        let mut out = Vec::new();
        read_rows(device, &self.buffer, self.layout, &mut out)?;
        Ok(out)
    }

    /// Waits for the copy and returns it as an RGBA8 image, converted by [`texels_to_rgba8`]:
    /// 8-bit formats as stored (the format decides the encoding), BGRA swizzled to RGBA,
    /// `Rgba16Float` encoded as `float_encoding` says.
    ///
    /// # Errors
    /// As [`PendingReadback::wait`]; [`RenderError::Readback`] for a format outside
    /// [`READBACK_FORMATS`].
    pub fn wait_image(
        self,
        device: &wgpu::Device,
        float_encoding: Encoding,
    ) -> Result<image::RgbaImage, RenderError> {
        let (width, height, format) = (self.layout.width, self.layout.height, self.format);
        let texels = self.wait(device)?;
        let rgba =
            into_rgba8(format, float_encoding, texels).ok_or_else(|| RenderError::Readback {
                message: format!("cannot convert {format:?} texels to RGBA8"),
            })?;
        image::RgbaImage::from_raw(width, height, rgba).ok_or_else(|| RenderError::Readback {
            message: "readback size does not match the image".into(),
        })
    }

    /// The format of the copied texture.
    #[must_use]
    pub fn format(&self) -> wgpu::TextureFormat {
        self.format
    }
}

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
    let sign = if h & 0x8000 != 0 { -1.0 } else { 1.0 };
    let exponent = i32::from((h >> 10) & 0x1f);
    let mantissa = f32::from(h & 0x3ff);
    match exponent {
        0 => sign * mantissa * 2f32.powi(-24),
        31 if mantissa == 0.0 => sign * f32::INFINITY,
        31 => f32::NAN,
        e => sign * (1.0 + mantissa / 1024.0) * 2f32.powi(e - 15),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_pad_to_256_bytes() {
        assert_eq!(padded_row_bytes(1, 4), 256);
        assert_eq!(padded_row_bytes(64, 4), 256);
        assert_eq!(padded_row_bytes(65, 4), 512);
        assert_eq!(padded_row_bytes(640, 4), 2560);
        assert_eq!(padded_row_bytes(33, 8), 512);
    }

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
