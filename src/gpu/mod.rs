//! The GPU side: a [`Renderer`] built on the caller's device, and a headless path that renders a
//! [`Scene`](crate::Scene) into an image.

mod budget;
mod device;
mod error;
pub mod features;
mod float_target;
mod frame;
mod headless;
mod image_renderer;
mod mesh_buffers;
mod pipelines;
mod prepared;
pub mod preprocess;
mod renderer;
pub mod shader;
mod target;
pub(crate) mod timer;
pub mod uniforms;

pub use device::HeadlessGpu;
pub use error::RenderError;
pub use float_target::{FloatTarget, Precision};
pub use frame::{encode_frame, read_texture, render_to_image, FrameAttachments};
pub use headless::{
    render_custom_image, render_fullscreen_image, render_image, render_image_f32,
    render_image_f32_with, render_image_with, render_with_renderer,
};
pub use image_renderer::{ImageRenderer, KEPT_TARGETS};
pub use mesh_buffers::{facet_vertices, is_closed, smooth_vertices, GpuMesh, MeshInfo};
pub use pipelines::PipelineKind;
pub use prepared::PreparedScene;
pub use renderer::{Renderer, RendererOptions};
pub use target::{
    copy_texture_to_buffer, copy_to_buffer, padded_row_bytes, texels_to_rgba8, OffscreenTarget,
    PendingReadback, DEPTH_FORMAT, READBACK_FORMATS,
};

use crate::scene::Encoding;

/// The colour format the headless path renders `encoding` into.
#[must_use]
pub fn format_for(encoding: Encoding) -> wgpu::TextureFormat {
    match encoding {
        Encoding::Srgb => wgpu::TextureFormat::Rgba8UnormSrgb,
        Encoding::Linear => wgpu::TextureFormat::Rgba8Unorm,
    }
}

/// Begins a render pass that clears `target` to `background` and its depth to 0 (reversed depth),
/// resolving multisampled targets (same as [`OffscreenTarget::begin_pass`]).
pub fn begin_pass<'e>(
    encoder: &'e mut wgpu::CommandEncoder,
    target: &OffscreenTarget,
    background: wgpu::Color,
) -> wgpu::RenderPass<'e> {
    target.begin_pass(encoder, background)
}
