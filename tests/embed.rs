//! Embedding: shade drawing on a device, encoder and texture the caller created; MSAA; every
//! supported colour format; scenes changed between frames with buffer writes only; and the
//! `embed` example's frames against the headless path.

mod common;

#[allow(dead_code)]
#[path = "../examples/embed.rs"]
mod embed_example;

use std::path::Path;
use std::sync::OnceLock;

use glam::DVec3;
use image::RgbaImage;
use shade::golden::{compare, Report, Tolerance};
use shade::gpu::{FrameAttachments, READBACK_FORMATS};
use shade::scene::{Ambient, Encoding, LightKind, ShadingMode, SpecularForm};
use shade::{PreparedScene, Renderer, RendererOptions, Scene};
use wgpu::TextureFormat;

/// Everything an application keeps across frames and threads can cross threads.
#[allow(dead_code)]
fn assert_send_sync<T: Send + Sync>() {}
const _: fn() = || {
    assert_send_sync::<Renderer>();
    assert_send_sync::<PreparedScene>();
    assert_send_sync::<FrameAttachments>();
    assert_send_sync::<shade::gpu::low_level::OffscreenTarget>();
    assert_send_sync::<shade::gpu::PendingReadback>();
};

/// The application's device: created by the example's code (an instance, adapter and device
/// of its own), not by `HeadlessGpu`.
fn app() -> &'static (wgpu::Adapter, wgpu::Device, wgpu::Queue) {
    static APP: OnceLock<(wgpu::Adapter, wgpu::Device, wgpu::Queue)> = OnceLock::new();
    APP.get_or_init(|| {
        let app = embed_example::create_device().unwrap_or_else(|e| panic!("{e:#}"));
        let name = app.0.get_info().name;
        if let Ok(expected) = std::env::var("SHADE_EXPECT_ADAPTER") {
            assert!(
                name.to_lowercase().contains(&expected.to_lowercase()),
                "the application's adapter `{name}` does not match SHADE_EXPECT_ADAPTER=`{expected}`"
            );
        }
        app
    })
}

/// The demo scene, small.
fn demo(width: u32, height: u32) -> Scene {
    let mut scene = Scene::demo();
    (scene.image.width, scene.image.height) = (width, height);
    scene
}

fn options(color_format: TextureFormat, sample_count: u32) -> RendererOptions {
    RendererOptions::new(color_format, sample_count)
}

/// `scene` drawn on the application's device into an application texture of `options`.
fn render_app(scene: &Scene, options: RendererOptions) -> RgbaImage {
    let (_, device, queue) = app();
    let size = (scene.image.width, scene.image.height);
    let texture = common::app_texture(device, options.color_format, size);
    let mut renderer = Renderer::new(device, options);
    let prepared = renderer.prepare(device, queue, scene).unwrap();
    let attachments = FrameAttachments::new(device, options, size).unwrap();
    common::frame_to_image(
        device,
        queue,
        (&renderer, &prepared),
        &attachments,
        &texture,
        scene.image.encoding,
    )
    .unwrap_or_else(|e| panic!("{:?}: {e}", options.color_format))
}

/// `scene` through the headless path (its own `HeadlessGpu`) with `options`.
fn render_headless(scene: &Scene, options: RendererOptions) -> RgbaImage {
    common::render_with(scene, options)
}

fn must_pass(what: &str, report: &Report) {
    assert!(
        report.passed,
        "{what}: {:?}\nworst: {:?}",
        report.failures(),
        report.worst
    );
}

/// Pixels whose 3×3 neighbourhood in `image` stays within `jump` of them (every channel):
/// away from silhouettes and polygon edges, where multisampling changes nothing.
fn interior(image: &RgbaImage, jump: u8) -> Vec<bool> {
    let (w, h) = image.dimensions();
    let mut mask = vec![false; (w * h) as usize];
    for y in 1..h - 1 {
        for x in 1..w - 1 {
            let p = image.get_pixel(x, y).0;
            mask[(y * w + x) as usize] = (y - 1..=y + 1).all(|ny| {
                (x - 1..=x + 1).all(|nx| {
                    let q = image.get_pixel(nx, ny).0;
                    (0..4).all(|c| p[c].abs_diff(q[c]) <= jump)
                })
            });
        }
    }
    mask
}

/// `actual` compared with `reference` on the pixels of `mask` only (the others are taken
/// from the reference).
fn compare_masked(
    reference: &RgbaImage,
    actual: &RgbaImage,
    mask: &[bool],
    tol: &Tolerance,
) -> Report {
    let mut masked = reference.clone();
    for (i, (m, a)) in masked.pixels_mut().zip(actual.pixels()).enumerate() {
        if mask[i] {
            *m = *a;
        }
    }
    compare(reference, &masked, tol)
}

/// The demo's point light turned `degrees` about the vertical axis.
fn point_light_turned(scene: &Scene, degrees: f64) -> Scene {
    let mut scene = scene.clone();
    let Some(LightKind::Point { position, .. }) = scene
        .lights
        .iter_mut()
        .map(|l| &mut l.kind)
        .find(|k| matches!(k, LightKind::Point { .. }))
    else {
        panic!("the scene has no point light");
    };
    *position = glam::DMat3::from_rotation_y(degrees.to_radians()) * *position;
    scene
}

/// Interior pixels: a jump of at most this many levels to any neighbour.
const INTERIOR_JUMP: u8 = 6;

#[test]
fn bgra8_target_with_4x_msaa_on_the_callers_device_matches_the_headless_render() {
    let scene = demo(320, 240);
    let app = render_app(&scene, options(TextureFormat::Bgra8UnormSrgb, 4));

    // The headless path with the same sample count: the whole image agrees.
    let headless_msaa = render_headless(&scene, options(TextureFormat::Rgba8UnormSrgb, 4));
    must_pass(
        "4× app vs 4× headless",
        &compare(&headless_msaa, &app, &Tolerance::DEFAULT),
    );

    // The plain headless render (one sample): the same away from edges...
    let headless = common::render(&scene);
    let mask = interior(&headless, INTERIOR_JUMP);
    let interior_fraction = mask.iter().filter(|&&m| m).count() as f64 / mask.len() as f64;
    assert!(
        interior_fraction > 0.8,
        "only {:.1} % of pixels are interior",
        interior_fraction * 100.0
    );
    must_pass(
        "4× app vs 1× headless, interior pixels",
        &compare_masked(&headless, &app, &mask, &Tolerance::DEFAULT),
    );
    // ...and the edges really were multisampled: they differ from the one-sample render, and
    // only there.
    let edges = compare(&headless, &app, &Tolerance::EXACT);
    assert!(
        edges.bad_pixels > 100,
        "MSAA changed only {} pixels",
        edges.bad_pixels
    );
    assert!(
        !compare(&headless, &app, &Tolerance::DEFAULT).passed,
        "MSAA edges should not pass as one-sample edges"
    );

    // A wrong render (the point light turned by 5°) is caught by both comparisons.
    let wrong = render_app(
        &point_light_turned(&scene, 5.0),
        options(TextureFormat::Bgra8UnormSrgb, 4),
    );
    let report = compare(&headless_msaa, &wrong, &Tolerance::DEFAULT);
    assert!(!report.passed, "light turned 5° passed: {report:?}");
    let report = compare_masked(&headless, &wrong, &mask, &Tolerance::DEFAULT);
    assert!(
        !report.passed,
        "light turned 5° passed on interior pixels: {report:?}"
    );
}

/// A plane filling the view under ambient light only: every pixel is exactly
/// `I_a k_a = (0.2, 0.05, 0.6)`, so its bytes are known in each encoding.
fn ambient_plane(encoding: Encoding) -> Scene {
    let mut scene = common::plane_scene(
        Vec::new(),
        common::material(1.0, 0.8, 0.2, 10.0),
        SpecularForm::Phong,
        ShadingMode::Phong,
    );
    scene.ambient = Ambient {
        color: DVec3::new(1.0, 0.25, 3.0),
        intensity: 0.2,
    };
    scene.image.encoding = encoding;
    scene
}

fn encoded_byte(encoding: Encoding, v: f64) -> u8 {
    let e = match encoding {
        Encoding::Linear => v,
        Encoding::Srgb if v <= 0.003_130_8 => 12.92 * v,
        Encoding::Srgb => 1.055 * v.powf(1.0 / 2.4) - 0.055,
        other => panic!("an encoding this test does not know: {other:?}"),
    };
    (e * 255.0).round() as u8
}

/// The encoding a readback of `format` has when the scene asks for `encoding`: 8-bit formats
/// as stored, `Rgba16Float` as asked.
fn stored_encoding(format: TextureFormat, encoding: Encoding) -> Encoding {
    match format {
        TextureFormat::Rgba16Float => encoding,
        f if f.has_srgb_suffix() => Encoding::Srgb,
        _ => Encoding::Linear,
    }
}

#[test]
fn every_colour_format_reads_back_the_same_image_encoded_once() {
    // Known bytes: sRGB applied exactly once (not zero times, not twice), channels in order.
    for encoding in [Encoding::Srgb, Encoding::Linear] {
        let scene = ambient_plane(encoding);
        let expected: Vec<u8> = [0.2, 0.05, 0.6]
            .iter()
            .map(|&v| encoded_byte(encoding, v))
            .chain([255])
            .collect();
        for format in READBACK_FORMATS
            .into_iter()
            .filter(|&f| stored_encoding(f, encoding) == encoding)
        {
            for samples in [1, 4] {
                let image = render_app(&scene, options(format, samples));
                let centre = image.get_pixel(image.width() / 2, image.height() / 2).0;
                let close = centre
                    .iter()
                    .zip(&expected)
                    .all(|(a, e)| a.abs_diff(*e) <= 1);
                assert!(
                    close,
                    "{format:?} ×{samples}, {encoding:?}: {centre:?}, expected {expected:?}"
                );
            }
        }
    }

    // The coloured demo: each format, through the caller's path and the headless one, equals
    // the one-sample RGBA8 render of the encoding it stores.
    let srgb = demo(200, 150);
    let mut linear = srgb.clone();
    linear.image.encoding = Encoding::Linear;
    let reference_srgb = common::render(&srgb);
    let reference_linear = common::render(&linear);
    assert!(
        !compare(&reference_srgb, &reference_linear, &Tolerance::DEFAULT).passed,
        "sRGB and linear renders must differ for this test to mean anything"
    );
    let mut red_blue = reference_srgb.clone();
    for p in red_blue.pixels_mut() {
        p.0.swap(0, 2);
    }
    assert!(
        !compare(&reference_srgb, &red_blue, &Tolerance::DEFAULT).passed,
        "red and blue must differ for this test to catch a missing swizzle"
    );
    for format in READBACK_FORMATS {
        for (scene, reference) in [(&srgb, &reference_srgb), (&linear, &reference_linear)] {
            if stored_encoding(format, scene.image.encoding) != scene.image.encoding {
                continue;
            }
            let what = format!("{format:?} {:?}", scene.image.encoding);
            must_pass(
                &format!("{what}, caller's device"),
                &compare(
                    reference,
                    &render_app(scene, options(format, 1)),
                    &Tolerance::DEFAULT,
                ),
            );
            must_pass(
                &format!("{what}, headless"),
                &compare(
                    reference,
                    &render_headless(scene, options(format, 1)),
                    &Tolerance::DEFAULT,
                ),
            );
        }
    }
}

#[test]
fn a_light_moved_between_frames_changes_the_image_without_preparing_again() {
    let (_, device, queue) = app();
    let scene = demo(240, 180);
    let size = (scene.image.width, scene.image.height);
    let opts = options(TextureFormat::Rgba8UnormSrgb, 4);
    let texture = common::app_texture(device, opts.color_format, size);
    let attachments = FrameAttachments::new(device, opts, size).unwrap();
    let mut renderer = Renderer::new(device, opts);
    // Prepared once; every later change is `update`.
    let mut prepared = renderer.prepare(device, queue, &scene).unwrap();
    let mut frame = |s: &Scene| {
        renderer
            .update(device, queue, &mut prepared, s, size)
            .unwrap();
        common::frame_to_image(
            device,
            queue,
            (&renderer, &prepared),
            &attachments,
            &texture,
            Encoding::Srgb,
        )
        .unwrap()
    };

    let moved = point_light_turned(&scene, 30.0);
    let mut recoloured = moved.clone();
    if let Some(light) = recoloured.lights.first_mut() {
        light.color = DVec3::new(1.0, 0.4, 0.1);
    }
    let first = frame(&scene);
    let after_move = frame(&moved);
    let after_colour = frame(&recoloured);
    let back = frame(&scene);

    let report = compare(&first, &after_move, &Tolerance::DEFAULT);
    assert!(
        !report.passed,
        "moving the light changed nothing: {report:?}"
    );
    let report = compare(&after_move, &after_colour, &Tolerance::DEFAULT);
    assert!(
        !report.passed,
        "recolouring the light changed nothing: {report:?}"
    );
    for (what, s, image) in [
        ("first frame", &scene, &first),
        ("light moved", &moved, &after_move),
        ("light recoloured", &recoloured, &after_colour),
    ] {
        must_pass(
            what,
            &compare(&render_headless(s, opts), image, &Tolerance::DEFAULT),
        );
    }
    must_pass(
        "back to the first scene",
        &compare(&first, &back, &Tolerance::EXACT),
    );
}

#[test]
fn the_embed_example_writes_frames_that_move_and_match_the_headless_path() {
    let frames = 6;
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("embed-frames");
    let _ = std::fs::remove_dir_all(&dir);
    let paths = embed_example::run(&dir, frames).unwrap_or_else(|e| panic!("{e:#}"));
    assert_eq!(paths.len(), frames);
    let images: Vec<RgbaImage> = paths
        .iter()
        .map(|p| {
            assert_eq!(
                p.file_name().unwrap().to_str().unwrap(),
                format!(
                    "frame-{:03}.png",
                    paths.iter().position(|q| q == p).unwrap()
                )
            );
            image::open(p)
                .unwrap_or_else(|e| panic!("{}: {e}", p.display()))
                .to_rgba8()
        })
        .collect();

    let base = embed_example::base_scene();
    for (i, image) in images.iter().enumerate() {
        assert_eq!(image.dimensions(), embed_example::SIZE);
        let scene = embed_example::frame_scene(&base, i, frames);
        // The same frame through the headless path (shade's own device, an RGBA target).
        let headless = render_headless(
            &scene,
            options(
                TextureFormat::Rgba8UnormSrgb,
                embed_example::OPTIONS.sample_count,
            ),
        );
        must_pass(
            &format!("frame {i} vs headless"),
            &compare(&headless, image, &Tolerance::DEFAULT),
        );
        // The light is part of what matches: the same camera with frame 0's light does not.
        if i > 0 {
            let mut unlit = scene.clone();
            unlit.lights = base.lights.clone();
            let report = compare(
                &render_headless(&unlit, embed_example::OPTIONS),
                image,
                &Tolerance::DEFAULT,
            );
            assert!(
                !report.passed,
                "frame {i} also matches the unmoved light: {report:?}"
            );
        }
    }
    for (i, pair) in images.windows(2).enumerate() {
        let report = compare(&pair[0], &pair[1], &Tolerance::DEFAULT);
        assert!(
            !report.passed,
            "frames {i} and {} are the same: {report:?}",
            i + 1
        );
    }
}
