//! Drawing into the caller's textures: the depth (and, with MSAA, multisampled colour)
//! attachments a pass needs, a frame recorded into the caller's encoder, and readback helpers.
//!
//! Nothing here submits work unless its name says so ([`render_to_image`], [`read_texture`]).

use super::target::{copy_texture_to_buffer, DEPTH_FORMAT};
use super::{PreparedScene, RenderError, Renderer, RendererOptions};
use crate::scene::Encoding;

/// The attachments a pass of a [`Renderer`] needs besides the caller's colour view: a
/// [`DEPTH_FORMAT`] depth texture and, when `sample_count > 1`, a multisampled colour texture
/// that is resolved into the caller's (single-sample) view at the end of the pass.
///
/// Create one per target size with the renderer's options; [`FrameAttachments::resize`] when
/// the target (e.g. a window's surface) changes size.
///
/// ```no_run
/// # let gpu = shade::HeadlessGpu::new()?;
/// # let (device, queue) = (&gpu.device, &gpu.queue);
/// use shade::gpu::{encode_frame, FrameAttachments};
/// use shade::{Renderer, RendererOptions, Scene};
///
/// let scene = Scene::demo();
/// let size = (scene.image.width, scene.image.height);
/// let options = RendererOptions { color_format: wgpu::TextureFormat::Bgra8UnormSrgb, sample_count: 4 };
/// let mut renderer = Renderer::new(device, options);
/// let prepared = renderer.prepare(device, &scene)?;
/// prepared.update(queue, &scene, size)?;
/// let attachments = FrameAttachments::new(device, options, size)?;
///
/// // The application's own texture (a surface texture works the same way).
/// let texture = device.create_texture(&wgpu::TextureDescriptor {
///     label: Some("my target"),
///     size: wgpu::Extent3d { width: size.0, height: size.1, depth_or_array_layers: 1 },
///     mip_level_count: 1,
///     sample_count: 1,
///     dimension: wgpu::TextureDimension::D2,
///     format: options.color_format,
///     usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
///     view_formats: &[],
/// });
/// let view = texture.create_view(&Default::default());
/// let mut encoder = device.create_command_encoder(&Default::default());
/// encode_frame(&renderer, &prepared, &attachments, &mut encoder, &view);
/// queue.submit([encoder.finish()]); // the application submits, when it wants to
/// # Ok::<(), shade::RenderError>(())
/// ```
#[derive(Debug)]
pub struct FrameAttachments {
    options: RendererOptions,
    size: (u32, u32),
    depth_view: wgpu::TextureView,
    msaa_view: Option<wgpu::TextureView>,
}

/// `Err` if a side is 0 or over the device's maximum 2D texture size.
pub(crate) fn check_size(
    device: &wgpu::Device,
    (width, height): (u32, u32),
) -> Result<(), RenderError> {
    let max = device.limits().max_texture_dimension_2d;
    for (field, value) in [("width", width), ("height", height)] {
        if value > max || value == 0 {
            return Err(RenderError::TooLarge {
                field,
                value: u64::from(value),
                limit: u64::from(max),
            });
        }
    }
    Ok(())
}

impl FrameAttachments {
    /// Creates the attachments for a `size.0`×`size.1` target of a renderer made with
    /// `options`. Sample counts 1 and 4 work with every format shade supports (WebGPU
    /// guarantees them); others need the adapter's support for the format.
    ///
    /// # Errors
    /// [`RenderError::TooLarge`] if a side is 0 or exceeds the device's maximum texture size.
    pub fn new(
        device: &wgpu::Device,
        options: RendererOptions,
        size: (u32, u32),
    ) -> Result<Self, RenderError> {
        check_size(device, size)?;
        let extent = wgpu::Extent3d {
            width: size.0,
            height: size.1,
            depth_or_array_layers: 1,
        };
        let texture = |label, format| {
            device
                .create_texture(&wgpu::TextureDescriptor {
                    label: Some(label),
                    size: extent,
                    mip_level_count: 1,
                    sample_count: options.sample_count,
                    dimension: wgpu::TextureDimension::D2,
                    format,
                    usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                    view_formats: &[],
                })
                .create_view(&wgpu::TextureViewDescriptor::default())
        };
        Ok(Self {
            options,
            size,
            depth_view: texture("shade depth", DEPTH_FORMAT),
            msaa_view: (options.sample_count > 1)
                .then(|| texture("shade multisampled colour", options.color_format)),
        })
    }

    /// Recreates the attachments for a new target size; does nothing if the size is unchanged.
    ///
    /// # Errors
    /// As [`FrameAttachments::new`]; on error the attachments are left as they were.
    pub fn resize(&mut self, device: &wgpu::Device, size: (u32, u32)) -> Result<(), RenderError> {
        if size != self.size {
            *self = Self::new(device, self.options, size)?;
        }
        Ok(())
    }

    /// The target size the attachments were made for.
    #[must_use]
    pub fn size(&self) -> (u32, u32) {
        self.size
    }

    /// The options the attachments were made for.
    #[must_use]
    pub fn options(&self) -> RendererOptions {
        self.options
    }

    /// The depth view (with the options' sample count).
    #[must_use]
    pub fn depth_view(&self) -> &wgpu::TextureView {
        &self.depth_view
    }

    /// Begins a render pass into `view` (single-sample, of the options' colour format and
    /// [`size`](Self::size)): colour cleared to `clear`, depth to 0 (reversed depth). When
    /// multisampled, the pass draws into the multisampled texture and resolves into `view`.
    /// Record [`Renderer::render`] (and any draws of your own with the same formats and sample
    /// count) into it.
    pub fn begin_pass<'e>(
        &self,
        encoder: &'e mut wgpu::CommandEncoder,
        view: &wgpu::TextureView,
        clear: wgpu::Color,
    ) -> wgpu::RenderPass<'e> {
        self.begin_timed_pass(encoder, view, clear, None)
    }

    /// [`FrameAttachments::begin_pass`] with timestamp writes around the pass.
    pub(crate) fn begin_timed_pass<'e>(
        &self,
        encoder: &'e mut wgpu::CommandEncoder,
        view: &wgpu::TextureView,
        clear: wgpu::Color,
        timestamp_writes: Option<wgpu::RenderPassTimestampWrites<'_>>,
    ) -> wgpu::RenderPass<'e> {
        let (attachment, resolve_target, store) = match &self.msaa_view {
            // The samples are only needed until they are resolved.
            Some(msaa) => (msaa, Some(view), wgpu::StoreOp::Discard),
            None => (view, None, wgpu::StoreOp::Store),
        };
        encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("shade pass"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: attachment,
                depth_slice: None,
                resolve_target,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(clear),
                    store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &self.depth_view,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(0.0),
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: None,
            }),
            timestamp_writes,
            occlusion_query_set: None,
            multiview_mask: None,
        })
    }
}

/// Records one frame of `prepared` into the caller's `encoder`: a pass that clears `view` to
/// the scene's background, draws the scene and (with MSAA) resolves into `view`. Nothing is
/// submitted. Call [`PreparedScene::update`] first whenever the camera, lights, materials or
/// target size changed.
///
/// `attachments` must have been made with `renderer.options()` and `view`'s size; `view` must
/// be single-sample, of the renderer's colour format (otherwise wgpu reports a validation
/// error, as for any pass).
pub fn encode_frame(
    renderer: &Renderer,
    prepared: &PreparedScene,
    attachments: &FrameAttachments,
    encoder: &mut wgpu::CommandEncoder,
    view: &wgpu::TextureView,
) {
    let mut pass = attachments.begin_pass(encoder, view, prepared.background);
    renderer.render(&mut pass, prepared);
}

/// The convenience path, which does submit: records [`encode_frame`] into `texture` (the
/// caller's, with `RENDER_ATTACHMENT | COPY_SRC`) and a copy of it, submits both on `queue`,
/// waits and returns the frame as RGBA8 ([`PendingReadback::wait_image`](super::PendingReadback::wait_image):
/// BGRA swizzled, `Rgba16Float` encoded as `float_encoding` says, 8-bit formats as stored).
///
/// # Errors
/// [`RenderError::Gpu`] for a validation error (e.g. a texture of another format or size than
/// the attachments), [`RenderError::Readback`] for a texture that cannot be read back.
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
    encode_frame(renderer, prepared, attachments, &mut encoder, &view);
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
