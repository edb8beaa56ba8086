//! Drawing into the caller's textures: the depth (and, with MSAA, multisampled colour)
//! attachments a pass needs, a frame recorded into the caller's encoder, and readback helpers.
//!
//! Nothing here submits work unless its name says so ([`render_to_image`], [`read_texture`]).

use super::attachments::FrameAttachments;
use super::error::RenderError;
use super::prepared::PreparedScene;
use super::readback::copy_texture_to_buffer;
use super::renderer::Renderer;
use crate::scene::Encoding;

/// Records one frame of `prepared` into the caller's `encoder`: a pass that clears `view` to
/// the scene's background, draws the scene and (with MSAA) resolves into `view`. Nothing is
/// submitted. Call [`Renderer::update`] first whenever the scene or the target size changed.
///
/// `attachments` must have been made with `renderer.options()` and `view`'s size; `view` must
/// be single-sample, of the renderer's colour format (otherwise wgpu reports a validation
/// error, as for any pass).
///
/// # Errors
/// [`RenderError::WrongSize`] if `prepared` was last written for another size than the
/// attachments' (its projection would be stretched): update it for this target first.
pub fn encode_frame(
    renderer: &Renderer,
    prepared: &PreparedScene,
    attachments: &FrameAttachments,
    encoder: &mut wgpu::CommandEncoder,
    view: &wgpu::TextureView,
) -> Result<(), RenderError> {
    if prepared.size() != attachments.size() {
        return Err(RenderError::WrongSize {
            prepared: prepared.size(),
            target: attachments.size(),
        });
    }
    let mut pass = attachments.begin_pass(encoder, view, prepared.background());
    renderer.render(&mut pass, prepared);
    Ok(())
}

/// The convenience path, which does submit: records [`encode_frame`] into `texture` (the
/// caller's, with `RENDER_ATTACHMENT | COPY_SRC`) and a copy of it, submits both on `queue`,
/// waits and returns the frame as RGBA8 ([`PendingReadback::wait_image`](super::PendingReadback::wait_image):
/// BGRA swizzled, `Rgba16Float` encoded as `float_encoding` says, 8-bit formats as stored).
///
/// # Errors
/// [`RenderError::Gpu`] for a validation error (e.g. a texture of another format or size than
/// the attachments), [`RenderError::Readback`] for a texture that cannot be read back,
/// [`RenderError::WrongSize`] as [`encode_frame`].
pub fn render_to_image(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    renderer: &Renderer,
    prepared: &PreparedScene,
    attachments: &FrameAttachments,
    texture: &wgpu::Texture,
    float_encoding: Encoding,
) -> Result<image::RgbaImage, RenderError> {
    let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
    let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
        label: Some("shade frame"),
    });
    encode_frame(renderer, prepared, attachments, &mut encoder, &view)?;
    let pending = copy_texture_to_buffer(device, &mut encoder, texture)?;
    queue.submit([encoder.finish()]);
    if let Some(e) = pollster::block_on(scope.pop()) {
        return Err(RenderError::Gpu {
            during: "rendering a frame",
            message: e.to_string(),
        });
    }
    pending.wait_image(device, float_encoding)
}

/// Copies the caller's `texture` (single-sample, `COPY_SRC`) into CPU memory: submits the copy
/// on `queue`, waits, and converts as [`render_to_image`] does.
///
/// # Errors
/// As [`render_to_image`].
pub fn read_texture(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    texture: &wgpu::Texture,
    float_encoding: Encoding,
) -> Result<image::RgbaImage, RenderError> {
    let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
        label: Some("shade readback"),
    });
    let pending = copy_texture_to_buffer(device, &mut encoder, texture)?;
    queue.submit([encoder.finish()]);
    pending.wait_image(device, float_encoding)
}
