//! What a pass draws into: the renderer's options (colour format and samples), the depth (and,
//! with MSAA, multisampled colour) attachments beside the caller's colour view, and shade's own
//! offscreen target for headless frames.

use super::error::RenderError;
use crate::scene::Encoding;

/// The depth format of every pass (reversed depth: cleared to 0, test `Greater`).
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// The colour format the headless path renders `encoding` into.
#[must_use]
pub fn format_for(encoding: Encoding) -> wgpu::TextureFormat {
    match encoding {
        Encoding::Srgb => wgpu::TextureFormat::Rgba8UnormSrgb,
        Encoding::Linear => wgpu::TextureFormat::Rgba8Unorm,
    }
}

/// What the renderer draws into.
#[non_exhaustive]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct RendererOptions {
    /// Format of the colour target. An `*Srgb` format encodes on write; any other stores linear
    /// values.
    pub color_format: wgpu::TextureFormat,
    /// Samples per pixel of the colour and depth targets (1 or 4).
    pub sample_count: u32,
}

crate::chain::chained!(const RendererOptions {
    /// Sets [`RendererOptions::color_format`].
    color_format: wgpu::TextureFormat,
    /// Sets [`RendererOptions::sample_count`].
    sample_count: u32,
});

impl RendererOptions {
    /// Targets of `color_format` with `sample_count` samples per pixel (1 or 4).
    #[must_use]
    pub const fn new(color_format: wgpu::TextureFormat, sample_count: u32) -> Self {
        Self {
            color_format,
            sample_count,
        }
    }

    /// What the headless path renders `encoding` into: [`format_for`]`(encoding)`,
    /// one sample per pixel.
    #[must_use]
    pub fn for_encoding(encoding: crate::scene::Encoding) -> Self {
        Self {
            color_format: format_for(encoding),
            sample_count: 1,
        }
    }
}

impl Default for RendererOptions {
    fn default() -> Self {
        Self {
            color_format: wgpu::TextureFormat::Rgba8UnormSrgb,
            sample_count: 1,
        }
    }
}

/// The attachments a pass of a [`Renderer`](super::Renderer) needs besides the caller's colour view: a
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
/// let options = RendererOptions::new(wgpu::TextureFormat::Bgra8UnormSrgb, 4);
/// let mut renderer = Renderer::new(device, options);
/// let prepared = renderer.prepare(device, queue, &scene)?; // written for the scene's size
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
///     texture_binding_view_dimension: None,
/// });
/// let view = texture.create_view(&Default::default());
/// let mut encoder = device.create_command_encoder(&Default::default());
/// encode_frame(&renderer, &prepared, &attachments, &mut encoder, &view)?;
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
                    texture_binding_view_dimension: None,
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
    /// Record [`Renderer::render`](super::Renderer::render) (and any draws of your own with the same formats and sample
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
        // A Rgba32Uint target holds f32 bit patterns (FloatTarget::F32Bits, wgpu's GL backend):
        // its clear value is the bit pattern of the colour, not the colour converted to an
        // integer (which made every background 0 and its alpha 1.4e-45).
        let clear = if self.options().color_format == wgpu::TextureFormat::Rgba32Uint {
            let bits = |c: f64| f64::from((c as f32).to_bits());
            wgpu::Color {
                r: bits(clear.r),
                g: bits(clear.g),
                b: bits(clear.b),
                a: bits(clear.a),
            }
        } else {
            clear
        };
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
            texture_binding_view_dimension: None,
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
