//! Drawing into the caller's textures: a frame recorded into the caller's encoder, with the
//! depth (and, with MSAA, multisampled colour) attachments a pass needs. Nothing here submits
//! work; to read the frame back in the same encoder, [`copy_texture_to_buffer`](super::copy_texture_to_buffer).

use super::attachments::FrameAttachments;
use super::error::RenderError;
use super::prepared::PreparedScene;
use super::renderer::Renderer;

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
