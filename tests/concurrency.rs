//! One renderer used from several threads, and many renders at once, give the serial images.
//! Frames go through shade's own frame paths: `ImageRenderer` headless, and on the caller's
//! device the embedder's recipe (`encode_frame` and `copy_texture_to_buffer`, tests/common).

mod common;

use std::sync::RwLock;

use shade::gpu::FrameAttachments;
use shade::{Renderer, RendererOptions, Scene};

fn scenes() -> Vec<Scene> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes");
    let mut paths: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    paths.sort();
    paths
        .iter()
        .map(|p| {
            let mut s = Scene::load(p).unwrap();
            s.image.width = 128;
            s.image.height = 96;
            s
        })
        .collect()
}

#[test]
fn parallel_headless_renders_equal_serial_ones() {
    let scenes = scenes();
    let serial: Vec<_> = scenes.iter().map(common::render).collect();
    let parallel: Vec<_> = std::thread::scope(|s| {
        let handles: Vec<_> = scenes
            .iter()
            .map(|scene| s.spawn(move || common::render(scene)))
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (i, (a, b)) in serial.iter().zip(&parallel).enumerate() {
        assert!(a == b, "scene {i} differs when rendered in parallel");
    }
}

/// One frame of `prepared` drawn with the shared `renderer` into a texture of this thread's.
fn draw(renderer: &Renderer, prepared: &shade::PreparedScene, scene: &Scene) -> image::RgbaImage {
    let gpu = common::gpu();
    let size = (scene.image.width, scene.image.height);
    let options = renderer.options();
    let texture = common::app_texture(&gpu.device, options.color_format, size);
    let attachments = FrameAttachments::new(&gpu.device, options, size).unwrap();
    common::frame_to_image(
        &gpu.device,
        &gpu.queue,
        (renderer, prepared),
        &attachments,
        &texture,
        scene.image.encoding,
    )
    .unwrap()
}

#[test]
fn one_renderer_shared_by_threads_draws_like_a_serial_one() {
    fn assert_send_sync<T: Send + Sync>() {}
    assert_send_sync::<Renderer>();
    assert_send_sync::<shade::PreparedScene>();
    let gpu = common::gpu();
    let options = RendererOptions::new(wgpu::TextureFormat::Rgba8UnormSrgb, 1);
    let scenes = scenes();
    let serial: Vec<_> = scenes.iter().map(common::render).collect();
    let renderer = RwLock::new(Renderer::new(&gpu.device, options));
    let images: Vec<_> = std::thread::scope(|s| {
        let handles: Vec<_> = scenes
            .iter()
            .map(|scene| {
                let renderer = &renderer;
                s.spawn(move || {
                    // Preparing builds pipelines: exclusive; drawing: shared.
                    let prepared = renderer
                        .write()
                        .unwrap()
                        .prepare(&gpu.device, &gpu.queue, scene)
                        .unwrap();
                    let r = renderer.read().unwrap();
                    (0..3)
                        .map(|_| draw(&r, &prepared, scene))
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (i, frames) in images.iter().enumerate() {
        for f in frames {
            assert!(
                *f == serial[i],
                "scene {i}: a shared renderer drew a different image"
            );
        }
    }
}
