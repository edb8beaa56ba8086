//! What a frame costs: first-draw time, warm wall time per frame (render and readback) and GPU
//! time per frame from timestamp queries where the adapter has them.
//!
//! [`Bench`] times on the caller's [`HeadlessGpu`]; GPU times need one made by
//! [`HeadlessGpu::with_timestamps`].

use std::time::Instant;

use super::ReportError;
use crate::gpu::timer::GpuTimer;
use crate::gpu::{copy_to_buffer, OffscreenTarget};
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
    timer: Option<GpuTimer>,
    adapter: String,
}

/// A scene uploaded once and drawn many times: a renderer, its buffers and a target.
#[derive(Debug)]
pub struct Prepared {
    renderer: Renderer,
    scene: PreparedScene,
    target: OffscreenTarget,
    /// Milliseconds from nothing to the first image read back: pipelines, mesh generation and
    /// upload, buffer writes, one frame and its readback.
    pub first_ms: f64,
    /// Triangles drawn per frame.
    pub triangles: u64,
}

/// One measured frame configuration.
#[derive(Debug, Clone)]
pub struct Measured {
    /// The last frame, as read back.
    pub image: image::RgbaImage,
    /// Best GPU time of the render pass over the timed frames (timestamp queries), if the
    /// device has them.
    pub gpu_ms: Option<f64>,
    /// Best wall time of one warm frame over the timed frames: submit, render, copy and
    /// readback.
    pub frame_ms: f64,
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
            timer: GpuTimer::new(&gpu.device, &gpu.queue),
            device: gpu.device.clone(),
            queue: gpu.queue.clone(),
            adapter: format!("{} ({:?}, {})", info.name, info.backend, info.driver_info),
        })
    }

    /// Whether GPU times come from timestamp queries.
    #[must_use]
    pub fn has_timestamps(&self) -> bool {
        self.timer.is_some()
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
    pub fn prepare(&self, scene: &Scene) -> Result<Prepared, ReportError> {
        let start = Instant::now();
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let options = RendererOptions::for_encoding(scene.image.encoding);
        let mut renderer = Renderer::new(&self.device, options);
        let (w, h) = (scene.image.width, scene.image.height);
        let target = OffscreenTarget::new(&self.device, w, h, options.color_format)?;
        let prepared = renderer.prepare(&self.device, scene)?;
        prepared.update(&self.queue, scene, (w, h))?;
        let mut p = Prepared {
            triangles: prepared.triangle_count(),
            renderer,
            scene: prepared,
            target,
            first_ms: 0.0,
        };
        self.frame(&p)?;
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(ReportError::Render(RenderError::Gpu {
                during: "preparing a report scene",
                message: e.to_string(),
            }));
        }
        p.first_ms = start.elapsed().as_secs_f64() * 1e3;
        Ok(p)
    }

    /// Writes `scene`'s camera, lights and materials into `prepared` (the scene it was prepared
    /// from, those changed), draws one untimed frame, then `frames` timed ones (at most 2 when
    /// the untimed frame took over [`LONG_FRAME_MS`]). Times are the best of the timed frames:
    /// the machine may be busy with other work, which only ever adds time.
    ///
    /// # Errors
    /// Any [`RenderError`], as [`ReportError::Render`].
    pub fn measure(
        &self,
        prepared: &Prepared,
        scene: &Scene,
        frames: u32,
    ) -> Result<Measured, ReportError> {
        let size = (prepared.target.width, prepared.target.height);
        prepared.scene.update(&self.queue, scene, size)?;
        let (mut image, first, _) = self.frame(prepared)?;
        let frames = if first > LONG_FRAME_MS {
            frames.min(2)
        } else {
            frames
        };
        let mut walls = Vec::new();
        let mut gpus = Vec::new();
        for _ in 0..frames.max(1) {
            let (img, wall, gpu) = self.frame(prepared)?;
            image = img;
            walls.push(wall);
            gpus.extend(gpu);
        }
        Ok(Measured {
            image,
            gpu_ms: (!gpus.is_empty()).then(|| best(&gpus)),
            frame_ms: best(&walls),
        })
    }

    /// One frame: render, copy, read back. Returns the image, the wall time and the GPU time in
    /// milliseconds.
    fn frame(&self, p: &Prepared) -> Result<(image::RgbaImage, f64, Option<f64>), ReportError> {
        let start = Instant::now();
        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("shade report frame"),
            });
        {
            let writes = self.timer.as_ref().map(GpuTimer::pass_writes);
            let mut pass = p
                .target
                .begin_timed_pass(&mut encoder, p.scene.background, writes);
            p.renderer.render(&mut pass, &p.scene);
        }
        if let Some(t) = &self.timer {
            t.resolve(&mut encoder);
        }
        let pending = copy_to_buffer(&self.device, &mut encoder, &p.target);
        self.queue.submit([encoder.finish()]);
        let bytes = pending.wait(&self.device)?;
        let wall = start.elapsed().as_secs_f64() * 1e3;
        let gpu = match &self.timer {
            Some(t) => Some(t.read_ms(&self.device)?),
            None => None,
        };
        let (w, h) = (p.target.width, p.target.height);
        let image = image::RgbaImage::from_raw(w, h, bytes).ok_or_else(|| {
            ReportError::Render(RenderError::Readback {
                message: "readback size does not match the image".into(),
            })
        })?;
        Ok((image, wall, gpu))
    }
}

/// The smallest value; infinite when empty.
fn best(values: &[f64]) -> f64 {
    values.iter().copied().fold(f64::INFINITY, f64::min)
}
