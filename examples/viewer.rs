//! A window showing a scene file, with orbit controls: shade drawing into a winit window's
//! surface on the application's device.
//!
//! ```sh
//! cargo run --release --example viewer -- assets/scenes/demo.toml
//! ```
//!
//! Drag with the left mouse button to orbit around the camera's target, scroll to zoom,
//! `R` to reset the view, `Esc` to quit. The orbit turns about the world's +y axis. Without a
//! display (no `DISPLAY` or `WAYLAND_DISPLAY`) the viewer says so and exits; use
//! `--example embed` or `shade render` there.
//!
//! `--frames N` turns the camera by itself for N frames, then prints the process's resident
//! memory after the first and the last frame and exits: the soak of a long viewing session
//! (docs/performance.md, "Memory over long runs"), e.g. under `xvfb-run`.

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;

use anyhow::{anyhow, Context, Result};
use glam::DVec3;
use shade::gpu::{encode_frame, FrameAttachments};
use shade::{PreparedScene, Renderer, RendererOptions, Scene};
use winit::application::ApplicationHandler;
use winit::dpi::PhysicalPosition;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, EventLoop};
use winit::keyboard::{Key, NamedKey};
use winit::window::{Window, WindowId};

/// Where the camera is, as yaw and pitch (radians) and distance around the target.
#[derive(Debug, Clone, Copy)]
struct Orbit {
    yaw: f64,
    pitch: f64,
    distance: f64,
}

impl Orbit {
    fn of(camera: &shade::scene::Camera) -> Self {
        let d = camera.eye - camera.target;
        let distance = d.length();
        Self {
            yaw: d.x.atan2(d.z),
            pitch: (d.y / distance).clamp(-1.0, 1.0).asin(),
            distance,
        }
    }

    fn eye(&self, target: DVec3) -> DVec3 {
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        target + self.distance * DVec3::new(cp * sy, sp, cp * cy)
    }
}

/// What exists once the window does.
struct Gpu {
    window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    device: wgpu::Device,
    queue: wgpu::Queue,
    config: wgpu::SurfaceConfiguration,
    renderer: Renderer,
    prepared: PreparedScene,
    attachments: FrameAttachments,
}

struct Viewer {
    scene: Scene,
    title: String,
    home: Orbit,
    orbit: Orbit,
    dragging: bool,
    cursor: Option<PhysicalPosition<f64>>,
    gpu: Option<Gpu>,
    error: Option<anyhow::Error>,
    /// `--frames N`: frames left to draw by themselves, and the memory after the first.
    soak: Option<Soak>,
}

struct Soak {
    left: usize,
    frames: usize,
    first_rss_kib: Option<u64>,
}

/// Resident memory of this process in KiB (Linux).
fn rss_kib() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find_map(|l| l.strip_prefix("VmRSS:"))?;
    line.split_whitespace().next()?.parse().ok()
}

impl Viewer {
    fn new(scene: Scene, title: String, frames: Option<usize>) -> Self {
        let home = Orbit::of(&scene.camera);
        Self {
            scene,
            title,
            home,
            orbit: home,
            dragging: false,
            cursor: None,
            gpu: None,
            error: None,
            soak: frames.map(|frames| Soak {
                left: frames,
                frames,
                first_rss_kib: None,
            }),
        }
    }

    /// After a frame of `--frames N`: turns the camera and asks for the next frame, or reports
    /// the memory and quits after the last.
    fn soak_step(&mut self, event_loop: &ActiveEventLoop) {
        let Some(soak) = &mut self.soak else {
            return;
        };
        soak.first_rss_kib = soak.first_rss_kib.or_else(rss_kib);
        soak.left = soak.left.saturating_sub(1);
        if soak.left == 0 {
            let (first, last) = (soak.first_rss_kib, rss_kib());
            println!(
                "viewer: {} frames, resident memory {} KiB after the first, {} KiB after the last",
                soak.frames,
                first.map_or("?".into(), |k| k.to_string()),
                last.map_or("?".into(), |k| k.to_string()),
            );
            event_loop.exit();
            return;
        }
        self.orbit.yaw += 0.02;
        self.changed_view();
    }

    fn start(&mut self, event_loop: &ActiveEventLoop) -> Result<()> {
        let attributes = Window::default_attributes()
            .with_title(format!("shade — {}", self.title))
            .with_inner_size(winit::dpi::PhysicalSize::new(
                self.scene.image.width,
                self.scene.image.height,
            ));
        let window = Arc::new(event_loop.create_window(attributes)?);

        let desc = wgpu::InstanceDescriptor::new_with_display_handle_from_env(Box::new(
            event_loop.owned_display_handle(),
        ));
        let instance = wgpu::Instance::new(desc);
        let surface = instance.create_surface(window.clone())?;
        let adapter = pollster::block_on(wgpu::util::initialize_adapter_from_env_or_default(
            &instance,
            Some(&surface),
        ))
        .context("no GPU adapter can present to this window")?;
        let (device, queue) =
            pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
                label: Some("viewer"),
                required_limits: adapter.limits(),
                ..Default::default()
            }))?;

        let size = window.inner_size();
        let mut config = surface
            .get_default_config(&adapter, size.width.max(1), size.height.max(1))
            .context("the surface is not supported by the adapter")?;
        // shade writes linear values: an sRGB surface encodes them, as image viewers expect.
        let formats = surface.get_capabilities(&adapter).formats;
        if let Some(&srgb) = formats.iter().find(|f| f.has_srgb_suffix()) {
            config.format = srgb;
        }
        surface.configure(&device, &config);

        let msaa = adapter
            .get_texture_format_features(config.format)
            .flags
            .sample_count_supported(4);
        let options = RendererOptions::new(config.format, if msaa { 4 } else { 1 });
        let mut renderer = Renderer::new(&device, options);
        let prepared = renderer.prepare(&device, &queue, &self.scene)?;
        let attachments = FrameAttachments::new(&device, options, (config.width, config.height))?;
        let info = adapter.get_info();
        eprintln!(
            "viewer: {} ({:?}), {:?}, {}× MSAA",
            info.name, info.backend, config.format, options.sample_count
        );
        window.request_redraw();
        self.gpu = Some(Gpu {
            window,
            surface,
            device,
            queue,
            config,
            renderer,
            prepared,
            attachments,
        });
        Ok(())
    }

    fn resize(&mut self, width: u32, height: u32) -> Result<()> {
        let Some(gpu) = &mut self.gpu else {
            return Ok(());
        };
        if width == 0 || height == 0 {
            return Ok(()); // minimised
        }
        gpu.config.width = width;
        gpu.config.height = height;
        gpu.surface.configure(&gpu.device, &gpu.config);
        gpu.attachments.resize(&gpu.device, (width, height))?;
        gpu.window.request_redraw();
        Ok(())
    }

    fn redraw(&mut self) -> Result<()> {
        let Some(gpu) = &mut self.gpu else {
            return Ok(());
        };
        let frame = match gpu.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(f)
            | wgpu::CurrentSurfaceTexture::Suboptimal(f) => f,
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                gpu.surface.configure(&gpu.device, &gpu.config);
                gpu.window.request_redraw();
                return Ok(());
            }
            wgpu::CurrentSurfaceTexture::Timeout
            | wgpu::CurrentSurfaceTexture::Occluded
            | wgpu::CurrentSurfaceTexture::Validation => return Ok(()),
        };
        // The camera is the only thing that changes: a buffer write, nothing re-uploaded (the
        // update builds other shader variants only if the eye enters a closed mesh, whose inside
        // the specialised shaders leave out).
        let mut scene = self.scene.clone();
        scene.camera.eye = self.orbit.eye(scene.camera.target);
        scene.camera.up = DVec3::Y;
        let size = (gpu.config.width, gpu.config.height);
        gpu.renderer
            .update(&gpu.device, &gpu.queue, &mut gpu.prepared, &scene, size)?;
        let view = frame
            .texture
            .create_view(&wgpu::TextureViewDescriptor::default());
        let mut encoder = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("viewer frame"),
            });
        encode_frame(
            &gpu.renderer,
            &gpu.prepared,
            &gpu.attachments,
            &mut encoder,
            &view,
        )?;
        gpu.queue.submit([encoder.finish()]);
        gpu.window.pre_present_notify();
        gpu.queue.present(frame);
        Ok(())
    }

    fn changed_view(&self) {
        if let Some(gpu) = &self.gpu {
            gpu.window.request_redraw();
        }
    }

    fn fail(&mut self, event_loop: &ActiveEventLoop, e: anyhow::Error) {
        self.error = Some(e);
        event_loop.exit();
    }
}

impl ApplicationHandler for Viewer {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.gpu.is_none() {
            if let Err(e) = self.start(event_loop) {
                self.fail(event_loop, e);
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _: WindowId, event: WindowEvent) {
        let result = match event {
            WindowEvent::CloseRequested => {
                event_loop.exit();
                Ok(())
            }
            WindowEvent::Resized(size) => self.resize(size.width, size.height),
            WindowEvent::RedrawRequested => {
                let drawn = self.redraw();
                if drawn.is_ok() {
                    self.soak_step(event_loop);
                }
                drawn
            }
            WindowEvent::MouseInput {
                state,
                button: MouseButton::Left,
                ..
            } => {
                self.dragging = state == ElementState::Pressed;
                Ok(())
            }
            WindowEvent::CursorMoved { position, .. } => {
                if let (true, Some(last)) = (self.dragging, self.cursor) {
                    self.orbit.yaw -= (position.x - last.x) * 0.01;
                    self.orbit.pitch =
                        (self.orbit.pitch + (position.y - last.y) * 0.01).clamp(-1.55, 1.55);
                    self.changed_view();
                }
                self.cursor = Some(position);
                Ok(())
            }
            WindowEvent::MouseWheel { delta, .. } => {
                let steps = match delta {
                    MouseScrollDelta::LineDelta(_, y) => f64::from(y),
                    MouseScrollDelta::PixelDelta(p) => p.y / 40.0,
                };
                let near = self.scene.camera.near * 2.0;
                self.orbit.distance = (self.orbit.distance * 0.9f64.powf(steps)).max(near);
                self.changed_view();
                Ok(())
            }
            WindowEvent::KeyboardInput { event, .. } if event.state == ElementState::Pressed => {
                match event.logical_key {
                    Key::Named(NamedKey::Escape) => event_loop.exit(),
                    Key::Character(c) if c.eq_ignore_ascii_case("r") => {
                        self.orbit = self.home;
                        self.changed_view();
                    }
                    _ => {}
                }
                Ok(())
            }
            _ => Ok(()),
        };
        if let Err(e) = result {
            self.fail(event_loop, e);
        }
    }
}

fn run() -> Result<()> {
    let mut path = None;
    let mut frames = None;
    let mut args = std::env::args_os().skip(1);
    while let Some(arg) = args.next() {
        match arg.to_str() {
            Some("--help" | "-h") => {
                println!("usage: viewer [SCENE.toml] [--frames N]   (default: the built-in demo)");
                return Ok(());
            }
            Some("--frames") => {
                let n = args.next().and_then(|n| n.to_str()?.parse::<usize>().ok());
                frames = Some(
                    n.filter(|&n| n > 0)
                        .context("--frames takes a count over 0")?,
                );
            }
            _ => path = Some(PathBuf::from(arg)),
        }
    }
    let (scene, title) = match &path {
        Some(p) => (Scene::load(p)?, p.display().to_string()),
        None => (Scene::demo(), "built-in demo".to_owned()),
    };
    let event_loop = EventLoop::new().map_err(|e| {
        anyhow!(
            "cannot open a window ({e}); the viewer needs a display (DISPLAY or \
             WAYLAND_DISPLAY). Without one, render frames with `cargo run --release --example \
             embed` or images with `shade render`"
        )
    })?;
    let mut viewer = Viewer::new(scene, title, frames);
    event_loop.run_app(&mut viewer)?;
    viewer.error.map_or(Ok(()), Err)
}

fn main() -> ExitCode {
    // Before any thread or driver exists: a forced llvmpipe width gets a Mesa shader cache of its
    // own (Mesa 22.3 would load code another width compiled, and corrupt memory).
    if let Some(folder) = shade::gpu::llvmpipe_cache_folder() {
        std::env::set_var("MESA_SHADER_CACHE_DIR", folder);
    }
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("viewer: {e:#}");
            ExitCode::FAILURE
        }
    }
}
