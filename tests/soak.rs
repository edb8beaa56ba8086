//! Long runs hold steady: hundreds of frames of one prepared scene, scenes prepared and dropped
//! again and again, and the paths no shipped scene reaches (a user's shader, a float target,
//! MSAA, re-preparing after a feature change) must not grow the process.
//!
//! The count is the process's resident memory (`VmRSS`, Linux), read after warm-up frames and
//! again at the end. It catches what happens inside the driver, where wgpu's own counters cannot
//! see: lavapipe 22.3 compiled a vertex shader again on every draw whose branches a uniform
//! decided, and never freed it (0.75 MB a frame for the demo scene in flat mode, about 225 MB
//! over the 300 frames below). Where the backend has an allocator report (Vulkan), its total of
//! allocated GPU memory must not grow either.
//!
//! The tests hold one lock, so no other test of this binary allocates while one measures.

mod common;

use std::sync::Mutex;

use shade::gpu::{FrameAttachments, ImageRenderer};
use shade::scene::ShadingMode;
use shade::{Renderer, RendererOptions, Scene};

static SERIAL: Mutex<()> = Mutex::new(());

/// Frames before the first reading: pipelines built, caches filled, allocator settled.
const WARM_UP: usize = 40;
/// Frames (or prepare/drop cycles) between the two readings.
const SOAKED: usize = 300;
/// Growth allowed over [`SOAKED`] frames: 4 MiB, about 14 KB a frame. The leak this was written
/// for grew these runs by 48 KB to 1.3 MB a frame (14 to 372 MiB); without it the largest growth
/// measured was 127 KiB (423 bytes a frame).
const ALLOWED_GROWTH: u64 = 4 << 20;

/// Resident memory of this process in bytes.
fn rss() -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").expect("/proc/self/status");
    let kb: u64 = status
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.split_whitespace().next())
        .and_then(|v| v.parse().ok())
        .expect("VmRSS in /proc/self/status");
    kb * 1024
}

/// GPU memory the device's allocator holds, where the backend reports it.
fn gpu_allocated(device: &wgpu::Device) -> Option<u64> {
    device
        .generate_allocator_report()
        .map(|r| r.total_allocated_bytes)
}

/// Runs `frame` [`WARM_UP`] times, reads the counts, runs it [`SOAKED`] times more and fails if
/// either count grew beyond what is allowed.
fn holds_steady(what: &str, mut frame: impl FnMut(usize)) {
    let device = &common::gpu().device;
    for i in 0..WARM_UP {
        frame(i);
    }
    let (rss0, gpu0) = (rss(), gpu_allocated(device));
    for i in WARM_UP..WARM_UP + SOAKED {
        frame(i);
    }
    let (rss1, gpu1) = (rss(), gpu_allocated(device));
    let grew = rss1.saturating_sub(rss0);
    eprintln!(
        "{what}: RSS {} → {} MiB over {SOAKED} frames ({} bytes a frame); GPU allocated {gpu0:?} → {gpu1:?}",
        rss0 >> 20,
        rss1 >> 20,
        grew / SOAKED as u64
    );
    assert!(
        grew <= ALLOWED_GROWTH,
        "{what}: resident memory grew by {} KiB over {SOAKED} frames ({} bytes a frame)",
        grew >> 10,
        grew / SOAKED as u64
    );
    if let (Some(a), Some(b)) = (gpu0, gpu1) {
        // Buffers freed and made again may land elsewhere in the allocator's blocks: a few
        // hundred bytes of difference between two readings are layout, not growth.
        assert!(
            b <= a + (64 << 10),
            "{what}: GPU allocations grew from {a} to {b} bytes"
        );
    }
}

/// The demo scene at a small size with every object in `mode`.
fn demo_in(mode: ShadingMode) -> Scene {
    let mut scene = Scene::demo();
    scene.image.width = 96;
    scene.image.height = 64;
    scene.shading.mode = mode;
    for o in &mut scene.objects {
        o.shading = None;
    }
    scene
}

fn lock() -> std::sync::MutexGuard<'static, ()> {
    SERIAL
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

#[test]
fn warm_frames_hold_steady_in_every_mode() {
    let _serial = lock();
    let gpu = common::gpu();
    for mode in ShadingMode::ALL {
        let mut scene = demo_in(mode);
        let renderer = Renderer::new(&gpu.device, RendererOptions::default());
        let mut images = ImageRenderer::new(&gpu.device, &gpu.queue, renderer);
        images.time_on_gpu(false);
        let mut prepared = images.prepare(&gpu.device, &gpu.queue, &scene).unwrap();
        let mut image = image::RgbaImage::new(0, 0);
        let eye = scene.camera.eye;
        holds_steady(
            &format!("ImageRenderer warm frames, {}", mode.name()),
            |i| {
                // The camera moves, as in a viewer: uniforms change every frame.
                scene.camera.eye = eye + glam::DVec3::X * (i as f64 * 0.01).sin();
                images
                    .render_prepared_into(
                        &gpu.device,
                        &gpu.queue,
                        &mut prepared,
                        &scene,
                        &mut image,
                    )
                    .unwrap();
            },
        );
    }
}

#[test]
fn frames_on_the_callers_device_hold_steady() {
    let _serial = lock();
    let gpu = common::gpu();
    for (mode, samples) in [
        (ShadingMode::Flat, 1),
        (ShadingMode::Gouraud, 4),
        (ShadingMode::Phong, 4),
    ] {
        let scene = demo_in(mode);
        let options = RendererOptions::new(wgpu::TextureFormat::Bgra8UnormSrgb, samples);
        let mut renderer = Renderer::new(&gpu.device, options);
        let mut prepared = renderer.prepare(&gpu.device, &gpu.queue, &scene).unwrap();
        let size = (scene.image.width, scene.image.height);
        let attachments = FrameAttachments::new(&gpu.device, options, size).unwrap();
        let texture = common::app_texture(&gpu.device, options.color_format, size);
        holds_steady(
            &format!("caller's device, {} with {samples}x MSAA", mode.name()),
            |_| {
                renderer
                    .update(&gpu.device, &gpu.queue, &mut prepared, &scene, size)
                    .unwrap();
                common::frame_to_image(
                    &gpu.device,
                    &gpu.queue,
                    (&renderer, &prepared),
                    &attachments,
                    &texture,
                    shade::scene::Encoding::Srgb,
                )
                .unwrap();
            },
        );
    }
}

#[test]
fn preparing_and_dropping_holds_steady() {
    let _serial = lock();
    let gpu = common::gpu();
    let scenes: Vec<Scene> = ShadingMode::ALL.into_iter().map(demo_in).collect();
    let renderer = Renderer::new(&gpu.device, RendererOptions::default());
    let mut images = ImageRenderer::new(&gpu.device, &gpu.queue, renderer);
    holds_steady("prepare, render and drop", |i| {
        images
            .render(&gpu.device, &gpu.queue, &scenes[i % scenes.len()])
            .unwrap();
    });
}

#[test]
fn a_users_shader_holds_steady() {
    let _serial = lock();
    let gpu = common::gpu();
    // A user's shader that loops over the lights and branches on frame uniforms, as users write.
    let wgsl = "fn user_shade(s: Surface) -> vec3<f32> {
        var c = vec3<f32>(0.1);
        let counts = light_counts();
        for (var i = 0u; i < counts.x + counts.y + counts.z; i = i + 1u) {
            c = c + 0.2 * light_at(i).radiance * max(dot(s.normal, s.view), 0.0);
        }
        return c;
    }";
    let scene = demo_in(ShadingMode::Phong);
    let program = shade::gpu::Program::Custom(wgsl.into());
    let renderer =
        Renderer::with_program(&gpu.device, RendererOptions::default(), program).unwrap();
    let mut images = ImageRenderer::new(&gpu.device, &gpu.queue, renderer);
    images.time_on_gpu(false);
    let mut prepared = images.prepare(&gpu.device, &gpu.queue, &scene).unwrap();
    let mut frame = image::RgbaImage::new(0, 0);
    holds_steady("custom shader", |_| {
        images
            .render_prepared_into(&gpu.device, &gpu.queue, &mut prepared, &scene, &mut frame)
            .unwrap();
    });
}

#[test]
fn a_float_target_holds_steady() {
    let _serial = lock();
    let gpu = common::gpu();
    let mut scene = demo_in(ShadingMode::Gouraud);
    scene.image.tone_map = shade::scene::ToneMap::None;
    holds_steady("float target (prepare and render)", |_| {
        shade::gpu::render_image_f32(&gpu.device, &gpu.queue, &scene).unwrap();
    });
}

#[test]
fn updates_across_a_feature_change_hold_steady() {
    let _serial = lock();
    let gpu = common::gpu();
    // Two scenes whose features differ (a light of a new kind): every frame the update builds
    // or finds the other pipelines, as a viewer does when the user adds a light.
    let plain = demo_in(ShadingMode::Flat);
    let mut more = plain.clone();
    more.lights.push(
        shade::scene::Light::directional(glam::DVec3::new(0.0, -1.0, -1.0))
            .color(glam::DVec3::ONE)
            .intensity(0.3),
    );
    // And a third with another object: prepared again inside the update.
    let mut other = plain.clone();
    other.objects.pop();
    let renderer = Renderer::new(&gpu.device, RendererOptions::default());
    let mut images = ImageRenderer::new(&gpu.device, &gpu.queue, renderer);
    images.time_on_gpu(false);
    let mut prepared = images.prepare(&gpu.device, &gpu.queue, &plain).unwrap();
    let mut frame = image::RgbaImage::new(0, 0);
    holds_steady("updates across feature changes", |i| {
        let scene = [&plain, &more, &other][i % 3];
        images
            .render_prepared_into(&gpu.device, &gpu.queue, &mut prepared, scene, &mut frame)
            .unwrap();
    });
}

#[test]
fn shadowed_frames_hold_steady() {
    // The shadow pass runs every frame here: the light moves, so the maps are drawn again. And
    // scenes with shadows prepared and dropped: maps, views and bind groups are freed.
    let _serial = lock();
    let gpu = common::gpu();
    for mode in ShadingMode::ALL {
        let mut scene = demo_in(mode);
        scene.lights = scene.lights.iter().map(|l| l.shadowed(true)).collect();
        scene.shadows.resolution = 256;
        let renderer = Renderer::new(&gpu.device, RendererOptions::default());
        let mut images = ImageRenderer::new(&gpu.device, &gpu.queue, renderer);
        images.time_on_gpu(false);
        let mut prepared = images.prepare(&gpu.device, &gpu.queue, &scene).unwrap();
        assert!(prepared.has_shadow_maps());
        let mut image = image::RgbaImage::new(0, 0);
        let lights = scene.lights.clone();
        holds_steady(&format!("shadowed frames, {}", mode.name()), |i| {
            let dx = glam::DVec3::X * (i as f64 * 0.05).sin();
            scene.lights = lights
                .iter()
                .map(|l| {
                    let mut m = *l;
                    if let shade::scene::LightKind::Point { position, .. } = &mut m.kind {
                        *position += dx;
                    }
                    m
                })
                .collect();
            images
                .render_prepared_into(&gpu.device, &gpu.queue, &mut prepared, &scene, &mut image)
                .unwrap();
        });
        // dx = sin(0.05 i) repeats only at i = 0: the maps were drawn on (almost) every frame.
        let draws = prepared.shadow_map_draws();
        assert!(draws > 250, "{}: maps drawn {draws} times", mode.name());
    }
    let mut shadowed = demo_in(ShadingMode::Phong);
    shadowed.lights = shadowed.lights.iter().map(|l| l.shadowed(true)).collect();
    shadowed.shadows.resolution = 256;
    let renderer = Renderer::new(&gpu.device, RendererOptions::default());
    let mut images = ImageRenderer::new(&gpu.device, &gpu.queue, renderer);
    holds_steady("shadowed scenes prepared and dropped", |_| {
        images.render(&gpu.device, &gpu.queue, &shadowed).unwrap();
    });
}

#[test]
fn blended_masked_emissive_and_normal_mapped_frames_hold_steady() {
    // The demo's objects blended, masked, glowing and normal-mapped, the camera moving: the
    // blended objects are sorted again every frame (into a list kept between frames).
    use shade::texture::{ColorSpace, TextureImage, TextureMap};
    let _serial = lock();
    let gpu = common::gpu();
    let mut scene = demo_in(ShadingMode::Phong);
    let texels = vec![
        [128, 128, 255, 255],
        [200, 128, 230, 90],
        [128, 200, 230, 255],
        [60, 128, 230, 30],
    ];
    let image = std::sync::Arc::new(TextureImage::new(2, 2, texels, ColorSpace::Linear));
    let t = scene.add_texture(TextureMap::new(image, "bumps"));
    let base = shade::scene::Material::of_color(glam::DVec3::new(0.7, 0.5, 0.3));
    let looks = [
        base.opacity(0.5).alpha_blend(),
        base.kd_map(t).alpha_mask(0.5),
        base.emission(glam::DVec3::splat(0.2)),
        base.normal_map(t, 1.0),
        base.opacity(0.3).alpha_blend().normal_map(t, 0.5),
    ];
    for (i, o) in scene.objects.iter_mut().enumerate() {
        o.material = scene.materials.len();
        scene
            .materials
            .push((format!("look{i}"), looks[i % looks.len()]));
    }
    let renderer = Renderer::new(&gpu.device, RendererOptions::default());
    let mut images = ImageRenderer::new(&gpu.device, &gpu.queue, renderer);
    images.time_on_gpu(false);
    let mut prepared = images.prepare(&gpu.device, &gpu.queue, &scene).unwrap();
    let mut frame = image::RgbaImage::new(0, 0);
    let eye = scene.camera.eye;
    holds_steady("blended, masked, emissive and normal-mapped frames", |i| {
        scene.camera.eye = eye + glam::DVec3::X * (i as f64 * 0.05).sin() * 3.0;
        images
            .render_prepared_into(&gpu.device, &gpu.queue, &mut prepared, &scene, &mut frame)
            .unwrap();
    });
}

#[test]
fn verifying_scene_after_scene_holds_steady() {
    // `shade verify` over a suite: one set of renderers, a new scene each time (the camera
    // moves), the reference and every term image made for each, as `--all-terms` does.
    use shade::verify::{verify_with, SceneImages, VerifyOptions};
    let _serial = lock();
    let gpu = common::gpu();
    let mut scene = demo_in(ShadingMode::Phong);
    scene.image.width = 48;
    scene.image.height = 32;
    let options = VerifyOptions {
        all_terms: true,
        ..VerifyOptions::default()
    };
    let mut images = SceneImages::new(&gpu.device, &gpu.queue, options.program.clone()).unwrap();
    let eye = scene.camera.eye;
    holds_steady("verify with every term, scene after scene", |i| {
        scene.camera.eye = eye + glam::DVec3::X * (i as f64 * 0.1).sin() * 0.5;
        let v = verify_with(&scene, &options, &mut images).unwrap();
        assert!(v.verdict.passed, "{}", v.verdict.sentence);
        assert!(v.verdict.terms.len() >= 3, "every term compared");
    });
}
