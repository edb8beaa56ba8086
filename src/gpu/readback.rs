//! Copies out of colour textures into mappable buffers, and their rows into CPU memory.

use std::time::{Duration, Instant};

use super::error::RenderError;
use super::texels::{into_rgba8, READBACK_FORMATS};
use crate::scene::Encoding;

/// Rows of a texture-to-buffer copy are padded to this many bytes.
pub const ROW_ALIGNMENT: u32 = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;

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
    read_rows_timed(device, None, buffer, layout, out).map(|_| ())
}

/// [`read_rows`], waiting for `submission` (or the latest one: `None`) and no later one
/// (another thread's), returning how long it waited for the device (the submitted work, which a
/// CPU device such as lavapipe runs then) and how long the copy out of mapped memory took.
pub(crate) fn read_rows_timed(
    device: &wgpu::Device,
    submission: Option<wgpu::SubmissionIndex>,
    buffer: &wgpu::Buffer,
    layout: RowLayout,
    out: &mut Vec<u8>,
) -> Result<(Duration, Duration), RenderError> {
    let start = Instant::now();
    let slice = buffer.slice(..layout.buffer_size());
    let (tx, rx) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    let readback = |e: &dyn std::fmt::Display| RenderError::Readback {
        message: e.to_string(),
    };
    device
        .poll(wgpu::PollType::Wait {
            submission_index: submission,
            timeout: None,
        })
        .map_err(|e| readback(&e))?;
    rx.recv()
        .map_err(|e| readback(&e))?
        .map_err(|e| readback(&e))?;
    let waited = start.elapsed();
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
    Ok((waited, start.elapsed() - waited))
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

    /// Waits for the copy and returns it as an RGBA8 image, converted by [`texels_to_rgba8`](crate::gpu::texels_to_rgba8):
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
}
