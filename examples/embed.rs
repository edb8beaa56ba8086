//! shade inside an application that owns its wgpu device: the app creates the instance, adapter,
//! device and a colour texture of its own (BGRA, sRGB, 4× MSAA), prepares a scene once, and for
//! every frame moves the light and the camera with `PreparedScene::update` (buffer writes, no
//! re-upload), records the frame into its own command encoder, submits it, reads the texture back
//! and writes numbered PNG files.
//!
//! ```sh
//! cargo run --release --example embed                      # frames in target/embed-frames/
//! cargo run --release --example embed -- OUT_DIR --frames 24
//! ```
//!
//! `tests/embed.rs` includes this file as a module and checks its frames against the headless path.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use glam::DMat3;
use shade::gpu::{copy_texture_to_buffer, encode_frame, FrameAttachments};
use shade::scene::{Encoding, LightKind};
use shade::{Renderer, RendererOptions, Scene};

/// Frames written when no `--frames` is given.
pub const FRAMES: usize = 12;

/// What the application renders into: a BGRA sRGB texture, 4 samples per pixel.
pub const OPTIONS: RendererOptions = RendererOptions::new(wgpu::TextureFormat::Bgra8UnormSrgb, 4);

/// Frame size in pixels.
pub const SIZE: (u32, u32) = (320, 240);

/// Creates a device the way an application would: an instance for the backends `WGPU_BACKEND`
/// names (default: the primary ones, then GL), the adapter `WGPU_ADAPTER_NAME` names or the
/// default one, and a device with the adapter's limits.
pub fn create_device() -> Result<(wgpu::Adapter, wgpu::Device, wgpu::Queue)> {
    let choices = match wgpu::Backends::from_env() {
        Some(b) => vec![b],
        None => vec![wgpu::Backends::PRIMARY, wgpu::Backends::GL],
    };
    let mut adapter = None;
    for backends in choices {
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
        desc.backends = backends;
        let instance = wgpu::Instance::new(desc);
        let found = pollster::block_on(wgpu::util::initialize_adapter_from_env_or_default(
            &instance, None,
        ));
        if let Ok(a) = found {
            adapter = Some(a);
            break;
        }
    }
    let adapter = adapter.context(
        "no GPU adapter; on Debian/Ubuntu install the software Vulkan driver: \
         apt-get install mesa-vulkan-drivers",
    )?;
    let features = adapter.get_texture_format_features(OPTIONS.color_format);
    if !features.flags.sample_count_supported(OPTIONS.sample_count)
        || !features
            .allowed_usages
            .contains(wgpu::TextureUsages::RENDER_ATTACHMENT)
    {
        bail!(
            "{} cannot render {:?} with {} samples",
            adapter.get_info().name,
            OPTIONS.color_format,
            OPTIONS.sample_count
        );
    }
    let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
        label: Some("embed example"),
        required_limits: adapter.limits(),
        ..Default::default()
    }))
    .context("cannot create a device")?;
    Ok((adapter, device, queue))
}

/// The scene of the animation: the built-in demo at [`SIZE`].
#[must_use]
pub fn base_scene() -> Scene {
    let mut scene = Scene::demo();
    (scene.image.width, scene.image.height) = SIZE;
    scene
}

/// `base` as seen in frame `frame` of `frames`: its first point light swings 100° around the
/// vertical axis, from the left front to the right front, and the camera orbits 40° around its target.
#[must_use]
pub fn frame_scene(base: &Scene, frame: usize, frames: usize) -> Scene {
    let t = frame as f64 / frames.max(1) as f64;
    let mut scene = base.clone();
    if let Some(LightKind::Point { position, .. }) = scene
        .lights
        .iter_mut()
        .map(|l| &mut l.kind)
        .find(|k| matches!(k, LightKind::Point { .. }))
    {
        *position = DMat3::from_rotation_y((100.0 * t).to_radians()) * *position;
    }
    let camera = &mut scene.camera;
    let yaw = (-20.0 + 40.0 * t).to_radians();
    camera.eye = camera.target + DMat3::from_rotation_y(yaw) * (camera.eye - camera.target);
    scene
}

/// Renders `frames` frames of `base` on the application's device into the application's
/// texture, and reads each back as RGBA8.
pub fn render_frames(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    base: &Scene,
    frames: usize,
) -> Result<Vec<image::RgbaImage>> {
    let size = (base.image.width, base.image.height);
    // The application's own render target.
    let texture = device.create_texture(&wgpu::TextureDescriptor {
        label: Some("embed target"),
        size: wgpu::Extent3d {
            width: size.0,
            height: size.1,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: OPTIONS.color_format,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
        texture_binding_view_dimension: None,
    });
    let view = texture.create_view(&wgpu::TextureViewDescriptor::default());

    // Once: pipelines, meshes, buffers, and the depth and multisampled colour attachments.
    let mut renderer = Renderer::new(device, OPTIONS);
    let mut prepared = renderer.prepare(device, queue, base)?;
    let attachments = FrameAttachments::new(device, OPTIONS, size)?;

    let mut images = Vec::with_capacity(frames);
    for frame in 0..frames {
        // Per frame: the moved light and camera are buffer writes.
        let scene = frame_scene(base, frame, frames);
        renderer.update(device, queue, &mut prepared, &scene, size)?;
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("embed frame"),
        });
        encode_frame(&renderer, &prepared, &attachments, &mut encoder, &view)?;
        // The application's own draws could follow here, into the same encoder.
        let readback = copy_texture_to_buffer(device, &mut encoder, &texture)?;
        queue.submit([encoder.finish()]);
        images.push(readback.wait_image(device, Encoding::Srgb)?);
    }
    Ok(images)
}

/// Writes `frames` as `frame-000.png`, `frame-001.png`, … into `dir` (created if missing).
pub fn write_frames(frames: &[image::RgbaImage], dir: &Path) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    frames
        .iter()
        .enumerate()
        .map(|(i, image)| {
            let path = dir.join(format!("frame-{i:03}.png"));
            shade::output::write_png(image, &path)?;
            Ok(path)
        })
        .collect()
}

/// The whole example: device, `frames` frames of [`base_scene`], PNG files in `dir`.
pub fn run(dir: &Path, frames: usize) -> Result<Vec<PathBuf>> {
    let (adapter, device, queue) = create_device()?;
    let info = adapter.get_info();
    eprintln!("adapter: {} ({:?})", info.name, info.backend);
    let images = render_frames(&device, &queue, &base_scene(), frames)?;
    write_frames(&images, dir)
}

fn main() -> std::process::ExitCode {
    // Before any thread or driver exists: what a headless process gives the drivers (a forced
    // llvmpipe width's own shader cache; no device-select layer where it can only print errors).
    for (name, value) in shade::gpu::headless_environment() {
        std::env::set_var(name, value);
    }
    match cli() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("embed: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}

fn cli() -> Result<()> {
    let mut dir = None;
    let mut frames = FRAMES;
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "--frames" => {
                let n = args.next().context("--frames needs a number")?;
                frames = n
                    .parse()
                    .ok()
                    .filter(|&n| n > 0)
                    .with_context(|| format!("--frames {n}: expected a positive number"))?;
            }
            "-h" | "--help" => {
                println!("usage: embed [OUT_DIR] [--frames N]   (default target/embed-frames, {FRAMES} frames)");
                return Ok(());
            }
            a if a.starts_with('-') => bail!("unknown option {a}; try --help"),
            a if dir.is_none() => dir = Some(PathBuf::from(a)),
            a => bail!("unexpected argument {a}; try --help"),
        }
    }
    let dir = dir.unwrap_or_else(|| PathBuf::from("target/embed-frames"));
    let paths = run(&dir, frames)?;
    println!(
        "wrote {} frames of {}x{} to {}",
        paths.len(),
        SIZE.0,
        SIZE.1,
        dir.display()
    );
    Ok(())
}
