//! The GPU side: a [`Renderer`] on the caller's device drawing into the caller's render pass,
//! [`ImageRenderer`], the one headless frame loop, and one-call conveniences from a scene to an
//! image. Internals that tools and benchmarks need are fenced in [`low_level`].
//!
//! The stack runs one way: the key layer ([`low_level::FeatureKey`], the shader variants) under the
//! pipeline cache, under the prepared scene (buffers and draws), under the [`Renderer`] facade,
//! under the frame paths ([`encode_frame`] for embedders, [`ImageRenderer`] headless).

mod attachments;
mod budget;
mod device;
mod environment;
mod error;
mod float_target;
mod frame;
mod headless;
mod image_renderer;
mod limits;
mod map_uploads;
mod mesh_buffers;
mod mesh_origin;
mod mesh_sources;
mod pipeline_cache;
mod pipeline_store;
mod prepared;
mod readback;
mod renderer;
mod shadow_maps;
pub(crate) mod shadow_views;
mod tangents;
mod terms;
mod texels;
mod tiles;
mod timer;
pub(crate) mod uniforms;
mod variants;

pub use attachments::{FrameAttachments, RendererOptions, DEPTH_FORMAT};
pub use device::HeadlessGpu;
pub use environment::{headless_environment, llvmpipe_cache_folder};
pub use error::RenderError;
pub use float_target::{FloatTarget, Precision};
pub use frame::encode_frame;
pub use headless::{render_custom_image, render_image, render_image_f32};
pub use image_renderer::{BandPixels, ImageRenderer, RowBand};
pub use limits::{check_device, required_limits};
pub use pipeline_store::PipelineStore;
pub use prepared::PreparedScene;
pub use readback::{copy_texture_to_buffer, PendingReadback};
pub use renderer::Renderer;
pub use terms::{render_terms, term_scene, TermRenderer};
pub use texels::{texels_to_rgba8, READBACK_FORMATS};
pub use variants::Program;

/// What shade's own tools, benchmarks and tests use beneath the public API: the key layer and
/// shader variants, the uniform layouts, mesh buffers, offscreen targets and readback helpers.
/// Stable enough to use, but shaped by shade's needs, not an embedder's: prefer the items of
/// [`crate::gpu`].
pub mod low_level {
    /// A renderer of `program` whose shaders are composed from `wgsl` rather than the built-in
    /// files: how the WGSL mutation tests render mutated shaders without a rebuild. A tool's
    /// hook, not an embedder's interface.
    ///
    /// # Errors
    /// As [`Renderer::with_program`](super::Renderer::with_program).
    pub fn renderer_with_wgsl(
        device: &wgpu::Device,
        options: super::RendererOptions,
        program: super::Program,
        wgsl: WgslFiles,
    ) -> Result<super::Renderer, super::RenderError> {
        super::Renderer::with_wgsl(device, options, program, wgsl)
    }

    pub use super::attachments::{format_for, OffscreenTarget};
    pub use super::image_renderer::{KEPT_TARGETS, MAX_IMAGE_BYTES};
    pub use super::mesh_buffers::{
        facet_vertices, is_closed, smooth_vertices, Forms, GpuMesh, MeshInfo,
    };
    pub use super::mesh_origin::{placed, upload_origin};
    pub use super::readback::padded_row_bytes;
    pub use super::tiles::{TilePlan, BAND_BUDGET};
    /// Pod twins of the WGSL structs and vertex layouts (`shaders/lighting.wgsl`, `mesh.wgsl`).
    pub mod uniforms {
        pub use crate::gpu::uniforms::*;
    }
    pub use super::variants::{
        check_user_wgsl, custom_shader_source, mesh_shader_source, preprocess, scene_pipelines,
        scene_variants, user_variant_source, validate_wgsl, variant_source, FeatureKey,
        LightBucket, PipelineKind, TargetWrite, WgslFiles, CUSTOM_WGSL, FLOOR_WGSL, LIGHTING_WGSL,
        MESH_WGSL, USER_SHADE_SIGNATURE, WGSL_FILES,
    };
}
