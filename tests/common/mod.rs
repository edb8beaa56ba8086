//! Shared helpers of the integration tests: one headless device per test binary, and images
//! of the f64 reference for scenes whose visible surface is known analytically.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

pub mod gltf_quads;
mod reference;

// Each test binary uses some of the helpers, some none of these.
#[allow(unused_imports)]
pub use reference::*;

use glam::DVec3;
use shade::scene::{BuiltinMesh, ShadingMode};
use shade::scene::{Encoding, Light, Material, MeshSource, Object, Scene, SpecularForm, Transform};
use shade::HeadlessGpu;

/// The device of this test binary (tests run in parallel and share it).
pub fn gpu() -> &'static HeadlessGpu {
    static GPU: OnceLock<HeadlessGpu> = OnceLock::new();
    GPU.get_or_init(|| {
        let gpu = new_gpu();
        eprintln!("adapter: {}", gpu.describe());
        gpu
    })
}

/// A device of its own (a test that destroys one), in [`shader_cache_environment`].
pub fn new_gpu() -> HeadlessGpu {
    shader_cache_environment();
    HeadlessGpu::new().unwrap_or_else(|e| panic!("{e}"))
}

/// Gives this process Mesa's shader cache folder for the llvmpipe width in force, as `shade`
/// gives itself (`shade::gpu::headless_environment`), once and before its first GPU instance:
/// Mesa 22.3 keys that cache without the width, and a test binary at
/// `LP_NATIVE_VECTOR_WIDTH=128` that loaded vertex code a default-width run had cached aborted
/// (`malloc(): invalid next size`; tests/narrow_cache.rs). Every device of a test binary comes
/// from [`gpu`] or [`new_gpu`], which call this first, so no driver thread reads the
/// environment while it is written. `NODEVICE_SELECT` is left to each `shade` process: set
/// here, the children would inherit it and tests of `shade`'s own set-up would prove nothing.
pub fn shader_cache_environment() {
    static SET: std::sync::Once = std::sync::Once::new();
    SET.call_once(|| {
        for (name, value) in shade::gpu::headless_environment() {
            if name.starts_with("MESA_SHADER_CACHE") {
                std::env::set_var(name, value);
            }
        }
    });
}

/// Renders `scene` headless.
pub fn render(scene: &Scene) -> image::RgbaImage {
    let gpu = gpu();
    shade::render_image(&gpu.device, &gpu.queue, scene).unwrap_or_else(|e| panic!("{e}"))
}

/// Renders `scene` headless with `program`, into the target its encoding asks for.
pub fn render_program(scene: &Scene, program: shade::gpu::Program) -> image::RgbaImage {
    render_wgsl(scene, program, shade::gpu::low_level::WgslFiles::default())
}

/// [`render_program`] with shaders composed from `wgsl` (planted bugs: [`planted`]).
pub fn render_wgsl(
    scene: &Scene,
    program: shade::gpu::Program,
    wgsl: shade::gpu::low_level::WgslFiles,
) -> image::RgbaImage {
    let gpu = gpu();
    let options = shade::RendererOptions::for_encoding(scene.image.encoding);
    let renderer = shade::gpu::low_level::renderer_with_wgsl(&gpu.device, options, program, wgsl)
        .unwrap_or_else(|e| panic!("{e}"));
    shade::gpu::ImageRenderer::new(&gpu.device, &gpu.queue, renderer)
        .render(&gpu.device, &gpu.queue, scene)
        .unwrap_or_else(|e| panic!("{e}"))
}

/// Shade's WGSL files with `from` replaced by `to` in `file`, where it must occur exactly once
/// (a planted bug, as `shaders/mutations.txt` plants them).
pub fn planted(file: &str, from: &str, to: &str) -> shade::gpu::low_level::WgslFiles {
    let text = wgsl_file(file);
    assert_eq!(text.matches(from).count(), 1, "`{from}` once in {file}");
    shade::gpu::low_level::WgslFiles::default()
        .replace(file, text.replacen(from, to, 1))
        .unwrap()
}

/// Renders `scene` headless into a target of `options` (8-bit, BGRA, half float; MSAA), read
/// back as RGBA8.
pub fn render_with(scene: &Scene, options: shade::RendererOptions) -> image::RgbaImage {
    let gpu = gpu();
    let renderer = shade::Renderer::new(&gpu.device, options);
    shade::gpu::ImageRenderer::new(&gpu.device, &gpu.queue, renderer)
        .render(&gpu.device, &gpu.queue, scene)
        .unwrap_or_else(|e| panic!("{e}"))
}

/// Half-size of the probe plane.
pub const PLANE_HALF: f64 = 50.0;

/// A camera 4 units above a 100×100 plane at y = 0 (normal +y), looking straight down, with the
/// given lights and material, linear encoding. Every pixel sees the plane.
pub fn plane_scene(
    lights: Vec<Light>,
    material: Material,
    form: SpecularForm,
    mode: ShadingMode,
) -> Scene {
    let mut scene = Scene::default();
    scene.image.width = 96;
    scene.image.height = 72;
    scene.image.encoding = Encoding::Linear;
    scene.camera.eye = DVec3::new(0.0, 4.0, 0.0);
    scene.camera.target = DVec3::ZERO;
    scene.camera.up = DVec3::new(0.0, 0.0, -1.0);
    scene.camera.fov_y_deg = 70.0;
    scene.shading.specular = form;
    scene.shading.mode = mode;
    scene.lights = lights;
    scene.materials = vec![("probe".into(), material)];
    scene.objects = vec![Object {
        mesh: MeshSource::Builtin {
            shape: BuiltinMesh::Plane,
            segments: 1,
        },
        material: 0,
        transform: Transform {
            scale: DVec3::splat(PLANE_HALF),
            ..Transform::default()
        },
        shading: None,
    }];
    scene
}

/// Where the ray through pixel (x, y) meets the plane y = 0.
pub fn plane_hit(scene: &Scene, x: u32, y: u32) -> DVec3 {
    let (o, d) = scene
        .camera
        .pixel_ray(x, y, scene.image.width, scene.image.height);
    let t = -o.y / d.y;
    o + d * t
}

/// The f64 reference of a [`plane_scene`] shaded per pixel, clamped, in linear 0..1.
pub fn plane_reference(scene: &Scene) -> Vec<DVec3> {
    let (w, h) = (scene.image.width, scene.image.height);
    let m = &scene.materials[0].1;
    (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .map(|(x, y)| {
            let p = plane_hit(scene, x, y);
            shade::lighting::shade_clamped(
                &shade::lighting::Model {
                    ambient: &scene.ambient,
                    lights: &scene.lights,
                    material: m,
                    form: scene.shading.specular,
                },
                p,
                DVec3::Y,
                scene.camera.eye,
            )
        })
        .collect()
}

/// Summary of a comparison with a reference.
#[derive(Debug)]
pub struct Comparison {
    /// Pixels compared.
    pub compared: usize,
    /// Largest channel difference in 1/255 steps.
    pub max_delta: f64,
    /// Where it is.
    pub worst: (u32, u32),
    /// Pixels over the tolerance.
    pub over: usize,
}

/// Compares an image with linear reference values on "interior" pixels: those whose 3×3
/// neighbourhood in the reference has no jump (hard spot edges are excluded: at a discontinuity
/// f32 and f64 may fall on different sides).
pub fn compare_linear(image: &image::RgbaImage, reference: &[DVec3], tolerance: f64) -> Comparison {
    compare_linear_where(image, reference, tolerance, |_, _| true)
}

/// [`compare_linear`] over the interior pixels that `keep(x, y)` also keeps.
pub fn compare_linear_where(
    image: &image::RgbaImage,
    reference: &[DVec3],
    tolerance: f64,
    keep: impl Fn(u32, u32) -> bool,
) -> Comparison {
    let (w, h) = image.dimensions();
    let at = |x: u32, y: u32| reference[(y * w + x) as usize];
    let mut c = Comparison {
        compared: 0,
        max_delta: 0.0,
        worst: (0, 0),
        over: 0,
    };
    for y in 1..h - 1 {
        for x in 1..w - 1 {
            let r = at(x, y);
            let jump = (-1..=1)
                .flat_map(|dy| (-1..=1).map(move |dx| (dx, dy)))
                .map(|(dx, dy)| {
                    (at((x as i32 + dx) as u32, (y as i32 + dy) as u32) - r)
                        .abs()
                        .max_element()
                })
                .fold(0.0, f64::max);
            if jump > 0.1 || !keep(x, y) {
                continue;
            }
            c.compared += 1;
            let p = image.get_pixel(x, y);
            let delta = (0..3)
                .map(|i| (f64::from(p[i]) - r[i] * 255.0).abs())
                .fold(0.0, f64::max);
            if delta > c.max_delta {
                c.max_delta = delta;
                c.worst = (x, y);
            }
            if delta > tolerance {
                c.over += 1;
            }
        }
    }
    c
}

/// A white point light.
pub fn point(position: DVec3, color: DVec3, attenuation: [f64; 3]) -> Light {
    Light::point(position)
        .color(color)
        .attenuated_by(shade::scene::Attenuation {
            constant: attenuation[0],
            linear: attenuation[1],
            quadratic: attenuation[2],
        })
}

/// A grey material.
pub fn material(ka: f64, kd: f64, ks: f64, n: f64) -> Material {
    Material {
        ka: DVec3::splat(ka),
        kd: DVec3::splat(kd),
        ks: DVec3::splat(ks),
        n,
        ..shade::scene::Material::default()
    }
}

/// The `shade` binary, to run as a user would.
pub fn shade() -> std::process::Command {
    std::process::Command::new(env!("CARGO_BIN_EXE_shade"))
}

/// Two renders of the same scene by different shader variants (specialised and general): every
/// channel of every pixel within 1/255, the rounding of f32 sums taken in another order. No pixel
/// may differ more, not even at a silhouette: the variants draw the same triangles.
pub const SAME_PICTURE: shade::golden::Tolerance =
    shade::golden::Tolerance::EXACT.per_channel(1).hard_max(1);

/// A fresh, empty scratch folder, removed when dropped (a `tempfile::TempDir` that reads as
/// its path).
pub struct Scratch(tempfile::TempDir);

impl std::ops::Deref for Scratch {
    type Target = std::path::Path;
    fn deref(&self) -> &std::path::Path {
        self.0.path()
    }
}

impl AsRef<std::path::Path> for Scratch {
    fn as_ref(&self) -> &std::path::Path {
        self.0.path()
    }
}

impl AsRef<std::ffi::OsStr> for Scratch {
    fn as_ref(&self) -> &std::ffi::OsStr {
        self.0.path().as_os_str()
    }
}

/// A fresh, empty scratch folder named after `name`.
pub fn temp_dir(name: &str) -> Scratch {
    Scratch(
        tempfile::Builder::new()
            .prefix(&format!("shade-test-{name}-"))
            .tempdir()
            .unwrap(),
    )
}

/// Standard base64 with padding (for glTF data URIs written by tests).
pub fn base64(data: &[u8]) -> String {
    const T: &[u8] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::new();
    for c in data.chunks(3) {
        let n = (u32::from(c[0]) << 16)
            | (u32::from(*c.get(1).unwrap_or(&0)) << 8)
            | u32::from(*c.get(2).unwrap_or(&0));
        for i in 0..4 {
            if i <= c.len() {
                s.push(T[(n >> (18 - 6 * i) & 63) as usize] as char);
            } else {
                s.push('=');
            }
        }
    }
    s
}

/// One planted shader bug of a mutation list (`shaders/mutations*.txt`):
/// `FILE | TEXT (exactly once in FILE) | MUTATED TEXT | WHAT IT BREAKS [| equivalent: WHY]`.
pub struct Mutation {
    pub line: usize,
    pub file: String,
    pub from: String,
    pub to: String,
    pub what: String,
    pub equivalent: Option<String>,
}

/// The mutations of the list `text` (named `list` in messages).
pub fn parse_mutations(text: &str, list: &str) -> Vec<Mutation> {
    text.lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'))
        .map(|(i, l)| {
            let parts: Vec<&str> = l.split(" | ").map(str::trim).collect();
            assert!(
                parts.len() == 4 || parts.len() == 5,
                "{list}:{}: FILE | TEXT | MUTATED | WHAT [| equivalent: WHY]",
                i + 1
            );
            Mutation {
                line: i + 1,
                file: parts[0].to_owned(),
                from: parts[1].to_owned(),
                to: parts[2].to_owned(),
                what: parts[3].to_owned(),
                equivalent: parts.get(4).map(|e| {
                    e.strip_prefix("equivalent:")
                        .expect("`equivalent: WHY`")
                        .trim()
                        .to_owned()
                }),
            }
        })
        .collect()
}

/// The built-in text of the WGSL file `name`.
pub fn wgsl_file(name: &str) -> &'static str {
    shade::gpu::low_level::WGSL_FILES
        .iter()
        .find(|(n, _)| *n == name)
        .unwrap_or_else(|| panic!("no WGSL file {name}"))
        .1
}

/// A single-sample texture an application would render into and read back:
/// `RENDER_ATTACHMENT | COPY_SRC`, `format`, `size`.
pub fn app_texture(
    device: &wgpu::Device,
    format: wgpu::TextureFormat,
    (width, height): (u32, u32),
) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some("application target"),
        size: wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
        texture_binding_view_dimension: None,
    })
}

/// One frame of `prepared` into the caller's `texture`, as an embedder records it (the caller's
/// pass: `encode_frame`, then `copy_texture_to_buffer` in the same encoder), submitted and read
/// back; a validation error of the frame is an `Err`.
pub fn frame_to_image(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    frame: (&shade::Renderer, &shade::PreparedScene),
    attachments: &shade::gpu::FrameAttachments,
    texture: &wgpu::Texture,
    encoding: Encoding,
) -> Result<image::RgbaImage, String> {
    let (renderer, prepared) = frame;
    let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
    let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor::default());
    shade::gpu::encode_frame(renderer, prepared, attachments, &mut encoder, &view)
        .map_err(|e| e.to_string())?;
    let pending = shade::gpu::copy_texture_to_buffer(device, &mut encoder, texture)
        .map_err(|e| e.to_string())?;
    queue.submit([encoder.finish()]);
    if let Some(e) = pollster::block_on(scope.pop()) {
        return Err(e.to_string());
    }
    pending
        .wait_image(device, encoding)
        .map_err(|e| e.to_string())
}

/// A small copy (80×60) of the shipped scene `name`, written as `dir/<as_name>.toml`, with its
/// first light's position moved by `nudge` along x.
pub fn small_scene(
    dir: &std::path::Path,
    name: &str,
    as_name: &str,
    nudge: f64,
) -> std::path::PathBuf {
    let text = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("assets/scenes/{name}.toml")),
    )
    .unwrap();
    let mut moved = false;
    let lines: Vec<String> = text
        .lines()
        .map(|l| {
            if l.starts_with("width =") {
                "width = 80".to_owned()
            } else if l.starts_with("height =") {
                "height = 60".to_owned()
            } else if let (false, Some(rest)) = (moved, l.strip_prefix("position = [")) {
                moved = true;
                let (x, rest) = rest.split_once(',').unwrap();
                let x: f64 = x.trim().parse().unwrap();
                format!("position = [{}, {rest}", x + nudge)
            } else {
                l.to_owned()
            }
        })
        .collect();
    assert!(moved, "{name} has no positioned light");
    std::fs::create_dir_all(dir).unwrap();
    let path = dir.join(format!("{as_name}.toml"));
    std::fs::write(&path, lines.join("\n")).unwrap();
    path
}

/// A child's standard output and error, as one text (for assertion messages).
pub fn output_text(out: &std::process::Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    )
}

/// The DOM of `page` (its URL ending in `fragment`, which may be empty) after headless Chromium
/// has loaded it and run its script; `None` where no browser is installed and
/// `SHADE_SKIP_BROWSER` is set.
pub fn browser_dom(page: &std::path::Path, fragment: &str) -> Option<String> {
    let browser = ["chromium-headless-shell", "chromium", "chromium-browser"]
        .into_iter()
        .find(|b| {
            std::process::Command::new(b)
                .arg("--version")
                .output()
                .is_ok_and(|o| o.status.success())
        });
    let Some(browser) = browser else {
        assert!(
            std::env::var_os("SHADE_SKIP_BROWSER").is_some(),
            "the HTML report is checked in a real browser: install Chromium \
             (`apt-get install chromium-headless-shell`), or set SHADE_SKIP_BROWSER=1 to skip"
        );
        eprintln!("SHADE_SKIP_BROWSER is set: the report is not loaded in a browser");
        return None;
    };
    let url = format!(
        "file://{}{fragment}",
        page.canonicalize().unwrap().display()
    );
    let out = std::process::Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--virtual-time-budget=10000",
            "--dump-dom",
        ])
        .arg(&url)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", output_text(&out));
    Some(String::from_utf8(out.stdout).unwrap())
}

/// Every .gltf, .glb and .obj under `dir`, sorted (as tests/models.rs and tests/verify_models.rs
/// walk tests/data).
pub fn model_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            model_files(&p, out);
        } else if matches!(
            p.extension().and_then(|e| e.to_str()),
            Some("gltf" | "glb" | "obj")
        ) {
            out.push(p);
        }
    }
}
