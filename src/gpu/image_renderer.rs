//! Many images from one device: a [`Renderer`] whose pipelines, offscreen target and readback
//! buffer are kept from one image to the next, so the thousandth render of a golden suite or a
//! batch costs only its draw and its copy out.

use super::attachments::OffscreenTarget;
use super::device::lost_or;
use super::error::RenderError;
use super::prepared::PreparedScene;
use super::readback::{read_rows_timed, record_copy, RowLayout};
use super::renderer::Renderer;
use super::texels::into_rgba8;
use super::tiles::{place, TilePlan};
use super::timer::GpuTimer;
use super::uniforms::Viewport;
use crate::scene::Scene;

/// Image sizes whose target and readback buffer an [`ImageRenderer`] keeps (the most recently
/// used): a batch of scenes of a few sizes allocates each once.
pub const KEPT_TARGETS: usize = 4;

/// Renders scenes into images one after another on the caller's device.
///
/// The one headless frame loop of shade: the CLI, the batch, `shade report`, `shade bench`, the
/// benchmarks and the tests all render through it.
///
/// Kept between renders: the renderer's pipelines (cached by feature key, so scenes with the same
/// features share them), and an offscreen target with one mappable readback buffer for each of
/// the last [`KEPT_TARGETS`] image sizes. A warm frame ([`ImageRenderer::render_prepared_into`])
/// updates the scene ([`Renderer::update`]: buffer writes, or new pipelines when it needs them),
/// records one pass and one copy, waits, and copies the mapped rows once into the returned image;
/// nothing else is allocated by shade.
///
/// On a device created with `TIMESTAMP_QUERY` (see
/// [`HeadlessGpu::with_timestamps`](super::HeadlessGpu::with_timestamps)) each frame's pass is
/// timed on the GPU: [`ImageRenderer::last_gpu_ms`].
///
/// ```no_run
/// let gpu = shade::HeadlessGpu::new()?;
/// let (device, queue) = (&gpu.device, &gpu.queue);
/// let renderer = shade::Renderer::new(device, shade::RendererOptions::default());
/// let mut images = shade::gpu::ImageRenderer::new(device, queue, renderer);
/// for scene in [shade::Scene::demo(), shade::Scene::demo()] {
///     let image = images.render(device, queue, &scene)?;
///     assert_eq!(image.width(), scene.image.width);
/// }
/// assert_eq!(images.renderer().pipeline_count(), 3); // built for the first scene, reused
///
/// // Warm frames of one scene: uploaded once, then buffer writes and a draw per frame.
/// let mut scene = shade::Scene::demo();
/// let mut prepared = images.prepare(device, queue, &scene)?;
/// let mut frame = image::RgbaImage::new(0, 0); // its allocation is reused
/// for i in 0..3 {
///     scene.camera.eye.x = f64::from(i);
///     images.render_prepared_into(device, queue, &mut prepared, &scene, &mut frame)?;
/// }
/// # Ok::<(), shade::RenderError>(())
/// ```
#[derive(Debug)]
pub struct ImageRenderer {
    renderer: Renderer,
    /// Targets with their readback buffers, the most recently used first.
    targets: Vec<(OffscreenTarget, wgpu::Buffer, RowLayout)>,
    timer: Option<GpuTimer>,
    timing: bool,
    last_gpu_ms: Option<f64>,
    fullscreen: bool,
    /// Tiles at most this many pixels a side; `None`: the device's largest texture.
    tile_side: Option<u32>,
    /// Time spent waiting for submitted frames (on a CPU device: drawing them).
    waited: std::time::Duration,
    /// Time spent copying frames out of mapped memory.
    readback: std::time::Duration,
}

/// Images this large or larger are refused by the in-memory paths ([`ImageRenderer::render`]):
/// draw them with [`ImageRenderer::render_rows`], which holds one row band at a time.
pub const MAX_IMAGE_BYTES: u64 = 4 << 30;

/// Rows of an image drawn by [`ImageRenderer::render_rows`], handed on in order.
#[derive(Debug)]
pub struct RowBand<'a> {
    /// The band's first row in the image.
    pub y: u32,
    /// How many rows it holds.
    pub rows: u32,
    /// Its pixels, tightly packed, row after row of the whole width.
    pub pixels: BandPixels<'a>,
}

/// The pixels of a [`RowBand`]: RGBA8 (from an 8-bit target, encoded as it stores them, or a
/// half-float one encoded as the scene says) or linear RGBA f32 (from a float target).
#[non_exhaustive]
#[derive(Debug)]
pub enum BandPixels<'a> {
    /// Four bytes a pixel.
    Rgba8(&'a [u8]),
    /// Four floats a pixel.
    Rgba32F(&'a [f32]),
}

impl ImageRenderer {
    /// Wraps `renderer` (made on `device`). Nothing is allocated until the first render.
    #[must_use]
    pub fn new(device: &wgpu::Device, queue: &wgpu::Queue, renderer: Renderer) -> Self {
        Self {
            renderer,
            targets: Vec::new(),
            timer: GpuTimer::new(device, queue),
            timing: true,
            last_gpu_ms: None,
            fullscreen: false,
            tile_side: None,
            waited: std::time::Duration::ZERO,
            readback: std::time::Duration::ZERO,
        }
    }

    /// Draws images larger than `side` pixels in either direction in tiles of at most
    /// `side`×`side` (`None`, the default: the device's largest texture). Each tile uses an
    /// off-centre sub-frustum of the same camera, so the tiled image is the untiled one; a lower
    /// side tests tiling on small images, or bounds the memory of each draw.
    pub fn set_tile_size(&mut self, side: Option<u32>) {
        self.tile_side = side.map(|s| s.max(1));
    }

    /// How `scene`'s image is cut into tiles on `device` (`streamed`: row bands within
    /// [`BAND_BUDGET`](super::tiles::BAND_BUDGET)).
    fn plan(&self, device: &wgpu::Device, scene: &Scene, streamed: bool) -> TilePlan {
        let max = device.limits().max_texture_dimension_2d;
        let side = self.tile_side.map_or(max, |s| s.min(max));
        let bpp = self
            .renderer
            .options()
            .color_format
            .block_copy_size(None)
            .unwrap_or(4);
        TilePlan::new((scene.image.width, scene.image.height), side, bpp, streamed)
    }

    /// With `true`, frames draw [`Renderer::render_fullscreen`] (the user's function over the
    /// whole image, for a [`Program::Custom`](super::Program::Custom) renderer) instead of the
    /// scene's meshes.
    pub fn draw_fullscreen(&mut self, on: bool) {
        self.fullscreen = on;
    }

    /// The renderer, with the pipelines built so far.
    #[must_use]
    pub fn renderer(&self) -> &Renderer {
        &self.renderer
    }

    /// Uploads `scene` for [`ImageRenderer::render_prepared_into`] (see [`Renderer::prepare`]).
    ///
    /// # Errors
    /// As [`Renderer::prepare`].
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &Scene,
    ) -> Result<PreparedScene, RenderError> {
        self.renderer.prepare(device, queue, scene)
    }

    /// Prepares `scene` and renders it at its image size: [`ImageRenderer::prepare`] then
    /// [`ImageRenderer::render_prepared_into`]. GPU validation and out-of-memory errors of the
    /// whole render are returned, not left to the device's error handler.
    ///
    /// # Errors
    /// Any [`RenderError`]: a mesh that cannot be loaded, an image over the device limits, a GPU
    /// validation error or a failed readback.
    pub fn render(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &Scene,
    ) -> Result<image::RgbaImage, RenderError> {
        let (texels, format) = self.render_texels(device, queue, scene)?;
        to_image(scene, format, texels)
    }

    /// Renders `scene` as [`ImageRenderer::render`] does into this renderer's float target (its
    /// colour format must be one of [`FloatTarget`](super::FloatTarget)'s), returning the values
    /// as computed.
    ///
    /// # Errors
    /// As [`ImageRenderer::render`]; [`RenderError::Readback`] if the renderer's format is not a
    /// float target.
    pub fn render_f32(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &Scene,
    ) -> Result<image::Rgba32FImage, RenderError> {
        let format = self.renderer.options().color_format;
        let target =
            super::float_target::FloatTarget::of(format).ok_or_else(|| RenderError::Readback {
                message: format!("{format:?} is not a float target"),
            })?;
        let (texels, _) = self.render_texels(device, queue, scene)?;
        let (w, h) = (scene.image.width, scene.image.height);
        image::Rgba32FImage::from_raw(w, h, target.decode(&texels)).ok_or_else(|| {
            RenderError::Readback {
                message: "readback size does not match the image".into(),
            }
        })
    }

    /// Renders `prepared` (prepared by this renderer from `scene`, which may have changed in
    /// any way since: [`Renderer::update`]) at `scene`'s image size into the caller's `image`,
    /// whose allocation is reused (resized to the scene's image size): a warm frame, which with
    /// an 8-bit RGBA target allocates nothing. On error `image` is left empty.
    ///
    /// # Errors
    /// As [`ImageRenderer::render`].
    pub fn render_prepared_into(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        prepared: &mut PreparedScene,
        scene: &Scene,
        image: &mut image::RgbaImage,
    ) -> Result<(), RenderError> {
        let mut texels = std::mem::replace(image, image::RgbaImage::new(0, 0)).into_raw();
        let format = self
            .draw_image(device, queue, prepared, scene, &mut texels)
            .map_err(|e| lost_or(device, queue, "rendering a frame", e))?;
        *image = to_image(scene, format, texels)?;
        Ok(())
    }

    /// Seconds spent so far waiting for submitted frames: the device's drawing and its copy
    /// into the readback buffer (a CPU device such as lavapipe runs them then, llvmpipe
    /// generating a pipeline's code at its first draw).
    #[must_use]
    pub fn wait_seconds(&self) -> f64 {
        self.waited.as_secs_f64()
    }

    /// Seconds spent so far copying frames out of mapped memory into the caller's images.
    #[must_use]
    pub fn readback_seconds(&self) -> f64 {
        self.readback.as_secs_f64()
    }

    /// GPU time of the last frame's render pass in milliseconds, from timestamp queries; `None`
    /// on a device without `TIMESTAMP_QUERY` or before the first frame.
    #[must_use]
    pub fn last_gpu_ms(&self) -> Option<f64> {
        self.last_gpu_ms
    }

    /// Whether frames are timed on the GPU.
    #[must_use]
    pub fn has_gpu_timer(&self) -> bool {
        self.timer.is_some() && self.timing
    }

    /// Turns GPU timing of later frames on (the default, where the device has timestamp
    /// queries) or off. Timing adds a query resolve and a second small readback to every frame;
    /// benchmarks time wall-clock frames with it off.
    pub fn time_on_gpu(&mut self, on: bool) {
        self.timing = on;
        if !on {
            self.last_gpu_ms = None;
        }
    }

    /// Prepares and draws `scene` inside validation and out-of-memory error scopes; returns the
    /// texels as the target stores them, with its format.
    pub(crate) fn render_texels(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &Scene,
    ) -> Result<(Vec<u8>, wgpu::TextureFormat), RenderError> {
        self.render_texels_scoped(device, queue, scene)
            .map_err(|e| lost_or(device, queue, "rendering", e))
    }

    fn render_texels_scoped(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &Scene,
    ) -> Result<(Vec<u8>, wgpu::TextureFormat), RenderError> {
        let memory = device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let mut texels = Vec::new();
        let drawn = self
            .renderer
            .prepare(device, queue, scene)
            .and_then(|mut prepared| {
                self.draw_image(device, queue, &mut prepared, scene, &mut texels)
            });
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(RenderError::Gpu {
                during: "rendering",
                message: e.to_string(),
            });
        }
        if let Some(e) = pollster::block_on(memory.pop()) {
            return Err(RenderError::Gpu {
                during: "rendering (out of GPU memory: try a smaller image or mesh)",
                message: e.to_string(),
            });
        }
        Ok((texels, drawn?))
    }

    /// Makes a target (and readback buffer) of `size` the first of the kept ones, dropping the
    /// least recently used beyond [`KEPT_TARGETS`] first.
    fn new_target(&mut self, device: &wgpu::Device, size: (u32, u32)) -> Result<(), RenderError> {
        let options = self.renderer.options();
        self.targets.truncate(KEPT_TARGETS - 1);
        let target = OffscreenTarget::with_options(device, size.0, size.1, options)?;
        let layout = RowLayout::of(size.0, size.1, options.color_format);
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("shade readback"),
            size: layout.buffer_size(),
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        self.targets.insert(0, (target, buffer, layout));
        Ok(())
    }

    /// Draws `scene`'s whole image into `texels` (as the target stores them): one frame, or
    /// its tiles placed side by side when the image is larger than a tile.
    fn draw_image(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        prepared: &mut PreparedScene,
        scene: &Scene,
        texels: &mut Vec<u8>,
    ) -> Result<wgpu::TextureFormat, RenderError> {
        let plan = self.plan(device, scene, false);
        if plan.is_whole() {
            let whole = Viewport::whole(plan.image);
            return self.draw(device, queue, prepared, scene, whole, texels);
        }
        let format = self.renderer.options().color_format;
        let bpp = format.block_copy_size(None).unwrap_or(4) as usize;
        let bytes = u64::from(plan.image.0) * u64::from(plan.image.1) * bpp as u64;
        if bytes >= MAX_IMAGE_BYTES {
            return Err(RenderError::TooLarge {
                field: "image bytes (render_rows streams larger images)",
                value: bytes,
                limit: MAX_IMAGE_BYTES,
            });
        }
        let mut image = vec![0u8; bytes as usize];
        let row = plan.image.0 as usize * bpp;
        for band in plan.bands() {
            let rows = &mut image[band.0 as usize * row..(band.0 + band.1) as usize * row];
            for tile in plan.tiles_of_band(band) {
                self.draw(device, queue, prepared, scene, tile, texels)?;
                place(rows, plan.image.0, tile, texels, bpp);
            }
        }
        *texels = image;
        Ok(format)
    }

    /// Draws `scene` (prepared by this renderer; it may have changed since) in row bands of at
    /// most [`BAND_BUDGET`](super::tiles::BAND_BUDGET) bytes, tiled as
    /// [`ImageRenderer::set_tile_size`] says, handing each band to `sink` in order: an image of any
    /// size in bounded memory (the CLI streams them into PNG and EXR files this way).
    ///
    /// # Errors
    /// As [`ImageRenderer::render`], and whatever `sink` returns (which stops the drawing).
    pub fn render_rows(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &Scene,
        sink: &mut dyn FnMut(RowBand<'_>) -> Result<(), RenderError>,
    ) -> Result<(), RenderError> {
        let memory = device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let drawn = self.render_rows_unscoped(device, queue, scene, sink);
        let validation = pollster::block_on(scope.pop());
        let oom = pollster::block_on(memory.pop());
        let result = match (validation, oom) {
            (Some(e), _) => Err(RenderError::Gpu {
                during: "rendering",
                message: e.to_string(),
            }),
            (None, Some(e)) => Err(RenderError::Gpu {
                during: "rendering (out of GPU memory: try a smaller tile or mesh)",
                message: e.to_string(),
            }),
            (None, None) => drawn,
        };
        result.map_err(|e| lost_or(device, queue, "rendering", e))
    }

    fn render_rows_unscoped(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &Scene,
        sink: &mut dyn FnMut(RowBand<'_>) -> Result<(), RenderError>,
    ) -> Result<(), RenderError> {
        let mut prepared = self.renderer.prepare(device, queue, scene)?;
        let plan = self.plan(device, scene, true);
        let format = self.renderer.options().color_format;
        let bpp = format.block_copy_size(None).unwrap_or(4) as usize;
        let float = super::float_target::FloatTarget::of(format);
        let mut band_texels = Vec::new();
        let mut texels = Vec::new();
        for band in plan.bands() {
            band_texels.clear();
            band_texels.resize(plan.image.0 as usize * band.1 as usize * bpp, 0);
            for tile in plan.tiles_of_band(band) {
                self.draw(device, queue, &mut prepared, scene, tile, &mut texels)?;
                place(&mut band_texels, plan.image.0, tile, &texels, bpp);
            }
            let (y, rows) = band;
            match float {
                Some(target) => {
                    let floats = target.decode(&band_texels);
                    let pixels = BandPixels::Rgba32F(&floats);
                    sink(RowBand { y, rows, pixels })?;
                }
                None => {
                    let bytes = std::mem::take(&mut band_texels);
                    let rgba =
                        into_rgba8(format, scene.image.encoding, bytes).ok_or_else(|| {
                            RenderError::Readback {
                                message: format!("cannot convert {format:?} texels to RGBA8"),
                            }
                        })?;
                    sink(RowBand {
                        y,
                        rows,
                        pixels: BandPixels::Rgba8(&rgba),
                    })?;
                    band_texels = rgba;
                }
            }
        }
        Ok(())
    }

    /// Updates, records, submits and reads back one frame of the target `viewport` describes
    /// into `texels`.
    fn draw(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        prepared: &mut PreparedScene,
        scene: &Scene,
        viewport: Viewport,
        texels: &mut Vec<u8>,
    ) -> Result<wgpu::TextureFormat, RenderError> {
        let size = viewport.size;
        self.renderer
            .update_viewport(device, queue, prepared, scene, viewport)?;
        let options = self.renderer.options();
        match self
            .targets
            .iter()
            .position(|(t, _, _)| t.fits(options, size))
        {
            Some(0) => {}
            Some(i) => self.targets[..=i].rotate_right(1),
            None => self.new_target(device, size)?,
        }
        let (target, buffer, layout) = &self.targets[0];
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("shade frame"),
        });
        {
            let timer = self.timer.as_ref().filter(|_| self.timing);
            let writes = timer.map(GpuTimer::pass_writes);
            let mut pass = target.begin_timed_pass(&mut encoder, prepared.background(), writes);
            if self.fullscreen {
                self.renderer.render_fullscreen(&mut pass, prepared);
            } else {
                self.renderer.render(&mut pass, prepared);
            }
        }
        let timer = self.timer.as_ref().filter(|_| self.timing);
        if let Some(timer) = timer {
            timer.resolve(&mut encoder);
        }
        record_copy(&mut encoder, &target.color, buffer, *layout);
        let submission = queue.submit([encoder.finish()]);
        let (waited, copied) = read_rows_timed(device, submission, buffer, *layout, texels)?;
        self.waited += waited;
        self.readback += copied;
        self.last_gpu_ms = match timer {
            Some(timer) => Some(timer.read_ms(device)?),
            None => None,
        };
        Ok(options.color_format)
    }
}

fn to_image(
    scene: &Scene,
    format: wgpu::TextureFormat,
    texels: Vec<u8>,
) -> Result<image::RgbaImage, RenderError> {
    let rgba =
        into_rgba8(format, scene.image.encoding, texels).ok_or_else(|| RenderError::Readback {
            message: format!("cannot convert {format:?} texels to RGBA8"),
        })?;
    image::RgbaImage::from_raw(scene.image.width, scene.image.height, rgba).ok_or_else(|| {
        RenderError::Readback {
            message: "readback size does not match the image".into(),
        }
    })
}
