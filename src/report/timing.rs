//! What a frame costs: first-draw time, warm wall time per frame (render and readback) and GPU
//! time per frame from timestamp queries where the adapter has them.
//!
//! [`Bench`] times on the caller's [`HeadlessGpu`]; GPU times need one made by
//! [`HeadlessGpu::with_timestamps`].

use std::time::Instant;

use super::ReportError;
use crate::gpu::ImageRenderer;
use crate::scene::Scene;
use crate::{HeadlessGpu, PreparedScene, RenderError, Renderer, RendererOptions};

/// Frames slower than this (ms) are timed twice only.
pub const LONG_FRAME_MS: f64 = 50.0;

/// A device to time frames on.
#[derive(Debug)]
pub struct Bench {
    /// The device frames are rendered on.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    timestamps: bool,
    adapter: String,
}

/// A scene uploaded once and drawn many times through an [`ImageRenderer`].
#[derive(Debug)]
pub struct Prepared {
    images: ImageRenderer,
    scene: PreparedScene,
    image: image::RgbaImage,
    /// Milliseconds from nothing to the first image read back: pipelines, mesh generation and
    /// upload, buffer writes, one frame and its readback.
    pub first_ms: f64,
    /// Triangles drawn per frame.
    pub triangles: u64,
    /// Shadow-map layers drawn: 1 per spot or directional light, 6 per point light (0 without
    /// shadowed lights; a spare layer some backends need is not counted).
    pub shadow_map_layers: usize,
}

/// One measured frame configuration.
#[derive(Debug, Clone)]
pub struct Measured {
    /// The last frame, as read back.
    pub image: image::RgbaImage,
    /// Best GPU time of the render pass over the timed frames (timestamp queries), if the
    /// device has them.
    pub gpu_ms: Option<f64>,
    /// Best wall time of one warm frame over the timed frames: buffer writes, submit, render,
    /// copy and readback.
    pub frame_ms: f64,
}

/// What drawing the shadow maps again costs ([`Bench::measure_redrawn`]).
#[derive(Debug, Clone, Copy)]
pub struct Redrawn {
    /// Best wall time of a frame that draws its maps again, ms.
    pub frame_ms: f64,
    /// The shadow pass: the median over the pairs of that frame minus the same frame reusing
    /// the maps, ms.
    pub pass_ms: f64,
}

impl Bench {
    /// Times frames on `gpu`'s device, GPU times included when it has timestamp queries
    /// ([`HeadlessGpu::with_timestamps`]).
    ///
    /// # Errors
    /// None at present; the `Result` leaves room for devices that must be configured.
    pub fn new(gpu: &HeadlessGpu) -> Result<Bench, ReportError> {
        let info = gpu.adapter.get_info();
        Ok(Bench {
            timestamps: gpu.has_timestamps(),
            device: gpu.device.clone(),
            queue: gpu.queue.clone(),
            adapter: format!("{} ({:?}, {})", info.name, info.backend, info.driver_info),
        })
    }

    /// Whether GPU times come from timestamp queries.
    #[must_use]
    pub fn has_timestamps(&self) -> bool {
        self.timestamps
    }

    /// The adapter's name, backend and driver.
    #[must_use]
    pub fn adapter(&self) -> &str {
        &self.adapter
    }

    /// Builds a renderer for `scene` (which must use linear encoding), uploads it and draws it
    /// once, timing all of it.
    ///
    /// # Errors
    /// Any [`RenderError`], as [`ReportError::Render`].
    pub(crate) fn prepare(&self, scene: &Scene) -> Result<Prepared, ReportError> {
        let (device, queue) = (&self.device, &self.queue);
        let start = Instant::now();
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let options = RendererOptions::for_encoding(scene.image.encoding);
        let mut images = ImageRenderer::new(device, queue, Renderer::new(device, options));
        let mut prepared = images.prepare(device, queue, scene)?;
        let mut image = image::RgbaImage::new(0, 0);
        images.render_prepared_into(device, queue, &mut prepared, scene, &mut image)?;
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(ReportError::Render(RenderError::Gpu {
                during: "preparing a report scene",
                message: e.to_string(),
            }));
        }
        Ok(Prepared {
            triangles: prepared.triangle_count(),
            shadow_map_layers: prepared.shadow_map_layers(),
            first_ms: start.elapsed().as_secs_f64() * 1e3,
            images,
            scene: prepared,
            image,
        })
    }

    /// Writes `scene`'s camera, lights and materials into `prepared` (the scene it was prepared
    /// from, those changed), draws one untimed frame, then `frames` timed ones (at most 2 when
    /// the untimed frame took over `LONG_FRAME_MS`). Times are the best of the timed frames:
    /// the machine may be busy with other work, which only ever adds time. `None` when `scene`
    /// needs other pipelines or meshes than `prepared` has: their cost belongs to a first frame,
    /// so prepare it afresh ([`Bench::prepare`]).
    ///
    /// # Errors
    /// Any [`RenderError`], as [`ReportError::Render`].
    pub(crate) fn measure(
        &self,
        prepared: &mut Prepared,
        scene: &Scene,
        frames: u32,
    ) -> Result<Option<Measured>, ReportError> {
        if !prepared.draws(scene) {
            return Ok(None);
        }
        let first = self.frame(prepared, scene)?.0;
        let frames = if first > LONG_FRAME_MS {
            frames.min(2)
        } else {
            frames
        };
        let mut walls = Vec::new();
        let mut gpus = Vec::new();
        for _ in 0..frames.max(1) {
            let (wall, gpu) = self.frame(prepared, scene)?;
            walls.push(wall);
            gpus.extend(gpu);
        }
        Ok(Some(Measured {
            image: prepared.image.clone(),
            gpu_ms: (!gpus.is_empty()).then(|| best(&gpus)),
            frame_ms: best(&walls),
        }))
    }

    /// The cost of drawing `scene`'s shadow maps again, on `prepared` (prepared from `scene`):
    /// `frames` pairs of [`shadow_pass_pair`]. `None` as for [`Bench::measure`].
    ///
    /// # Errors
    /// Any [`RenderError`], as [`ReportError::Render`]; [`ReportError::InvalidScene`] if the
    /// maps were not drawn again on a moved frame, or were on a repeated one.
    pub(crate) fn measure_redrawn(
        &self,
        prepared: &mut Prepared,
        scene: &Scene,
        frames: u32,
    ) -> Result<Option<Redrawn>, ReportError> {
        if !prepared.draws(scene) {
            return Ok(None);
        }
        let mut moving = scene.clone();
        let (mut frames_ms, mut passes) = (Vec::new(), Vec::new());
        for i in 0..frames.max(1) {
            let (with_pass, reused) = shadow_pass_pair(
                &mut prepared.images,
                (&self.device, &self.queue),
                &mut prepared.scene,
                (scene, &mut moving),
                i,
                &mut prepared.image,
            )?;
            frames_ms.push(with_pass);
            passes.push(with_pass - reused);
        }
        Ok(Some(Redrawn {
            frame_ms: best(&frames_ms),
            pass_ms: median(&mut passes),
        }))
    }

    /// One frame into `p.image`: the wall time and the GPU time in milliseconds.
    fn frame(&self, p: &mut Prepared, scene: &Scene) -> Result<(f64, Option<f64>), ReportError> {
        let start = Instant::now();
        p.images.render_prepared_into(
            &self.device,
            &self.queue,
            &mut p.scene,
            scene,
            &mut p.image,
        )?;
        Ok((start.elapsed().as_secs_f64() * 1e3, p.images.last_gpu_ms()))
    }
}

impl Prepared {
    /// Whether `scene` is drawn from these buffers and pipelines as they are.
    fn draws(&self, scene: &Scene) -> bool {
        self.images.renderer().draws_as_prepared(&self.scene, scene)
    }
}

/// Pair `i` of a shadow-pass timing (`shade bench`, the report's shadow rows): `moving` (a
/// copy of `scene`) drawn with the eye moved by 1e-5 of its distance from the origin (at least
/// 1e-5) on even `i` and back on odd ones — the camera-relative objects change in f32 either
/// way, so the maps are drawn again — then the same frame once more, reusing them. Returns the
/// wall milliseconds of the two frames.
///
/// # Errors
/// Any [`RenderError`], as [`ReportError::Render`]; [`ReportError::InvalidScene`] unless the
/// first frame drew the maps and the second did not.
pub fn shadow_pass_pair(
    images: &mut ImageRenderer,
    (device, queue): (&wgpu::Device, &wgpu::Queue),
    prepared: &mut PreparedScene,
    (scene, moving): (&Scene, &mut Scene),
    i: u32,
    image: &mut image::RgbaImage,
) -> Result<(f64, f64), ReportError> {
    let step = 1e-5 * scene.camera.eye.length().max(1.0);
    moving.camera.eye.x = scene.camera.eye.x + if i.is_multiple_of(2) { step } else { 0.0 };
    let before = prepared.shadow_map_draws();
    let start = Instant::now();
    images.render_prepared_into(device, queue, prepared, moving, image)?;
    let with_pass = start.elapsed().as_secs_f64() * 1e3;
    let drawn = prepared.shadow_map_draws();
    let start = Instant::now();
    images.render_prepared_into(device, queue, prepared, moving, image)?;
    let reused = start.elapsed().as_secs_f64() * 1e3;
    if drawn != before + 1 || prepared.shadow_map_draws() != drawn {
        return Err(ReportError::InvalidScene {
            message: "the shadow maps were not drawn once a moved frame".into(),
        });
    }
    Ok((with_pass, reused))
}

/// The median (the mean of the middle two of an even count); NaN when empty.
fn median(values: &mut [f64]) -> f64 {
    values.sort_by(f64::total_cmp);
    match values.len() {
        0 => f64::NAN,
        n if n % 2 == 1 => values[n / 2],
        n => 0.5 * (values[n / 2 - 1] + values[n / 2]),
    }
}

/// The smallest value; infinite when empty.
fn best(values: &[f64]) -> f64 {
    values.iter().copied().fold(f64::INFINITY, f64::min)
}
