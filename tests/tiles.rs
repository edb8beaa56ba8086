//! Images drawn in tiles equal the images drawn whole, seams included: in every shading mode, on
//! 8-bit and float targets, for a user's full-image function, and through the CLI's streamed
//! PNG and EXR writers. A lower tile size stands in for images past the device's limit.

mod common;

use shade::golden::{compare, Tolerance};
use shade::gpu::{BandPixels, ImageRenderer, Program};
use shade::scene::ShadingMode;
use shade::{Renderer, RendererOptions, Scene};

/// Within 1/255 on every channel of every pixel.
const WITHIN_ONE: Tolerance = Tolerance::EXACT.per_channel(1).hard_max(1);

fn scene(mode: ShadingMode) -> Scene {
    let mut s = Scene::demo().shading_mode(mode).size(301, 203);
    for o in &mut s.objects {
        o.shading = None;
    }
    s
}

fn images(tile: Option<u32>, options: RendererOptions) -> ImageRenderer {
    let gpu = common::gpu();
    let mut images =
        ImageRenderer::new(&gpu.device, &gpu.queue, Renderer::new(&gpu.device, options));
    images.set_tile_size(tile);
    images
}

#[test]
fn tiled_images_equal_whole_ones_in_every_mode() {
    let gpu = common::gpu();
    let options = RendererOptions::default();
    for mode in ShadingMode::ALL {
        let s = scene(mode);
        let whole = images(None, options)
            .render(&gpu.device, &gpu.queue, &s)
            .unwrap();
        // 64 does not divide 301 × 203: edge tiles are narrower and shorter.
        for tile in [64, 100] {
            let tiled = images(Some(tile), options)
                .render(&gpu.device, &gpu.queue, &s)
                .unwrap();
            let report = compare(&whole, &tiled, &WITHIN_ONE);
            assert!(report.passed, "{mode:?}, tiles of {tile}: {report}");
        }
    }
}

/// The extreme: one-pixel tiles scale clip space up to the image's width, so the f32 rounding
/// of the sub-frustum can move an edge by a hair. A pixel whose centre lies that close to an edge
/// may flip; measured: 2 of 61 103 pixels at 301×203, none with tiles of 64 or more.
#[test]
fn one_pixel_tiles_differ_only_where_an_edge_grazes_a_pixel_centre() {
    let gpu = common::gpu();
    let options = RendererOptions::default();
    let s = scene(ShadingMode::Phong).size(97, 61);
    let whole = images(None, options)
        .render(&gpu.device, &gpu.queue, &s)
        .unwrap();
    let tiled = images(Some(1), options)
        .render(&gpu.device, &gpu.queue, &s)
        .unwrap();
    let edges = WITHIN_ONE.max_bad_fraction(0.0005).hard_max(255);
    let report = compare(&whole, &tiled, &edges);
    assert!(report.passed, "{report}");
}

#[test]
fn tiled_float_images_equal_whole_ones() {
    let gpu = common::gpu();
    let target = shade::gpu::FloatTarget::best(&gpu.device).unwrap();
    let mut s = scene(ShadingMode::Phong);
    s.image.tone_map = shade::scene::ToneMap::None;
    let whole = images(None, target.options())
        .render_f32(&gpu.device, &gpu.queue, &s)
        .unwrap();
    let tiled = images(Some(50), target.options())
        .render_f32(&gpu.device, &gpu.queue, &s)
        .unwrap();
    let worst = whole
        .pixels()
        .zip(tiled.pixels())
        .flat_map(|(a, b)| (0..3).map(move |i| (a.0[i] - b.0[i]).abs()))
        .fold(0.0f32, f32::max);
    assert!(worst < 1e-4, "worst difference {worst}");
}

#[test]
fn a_users_full_image_function_sees_image_coordinates_in_every_tile() {
    let gpu = common::gpu();
    let user = "fn user_shade(s: Surface) -> vec3<f32> { return vec3<f32>(s.uv, 0.5 + 0.5 * s.position.x); }";
    let mut s = Scene::new().size(130, 70);
    s.image.encoding = shade::scene::Encoding::Linear;
    let render = |tile: Option<u32>| {
        let options = RendererOptions::for_encoding(s.image.encoding);
        let renderer =
            Renderer::with_program(&gpu.device, options, Program::Custom(user.into())).unwrap();
        let mut images = ImageRenderer::new(&gpu.device, &gpu.queue, renderer);
        images.draw_fullscreen(true);
        images.set_tile_size(tile);
        images.render(&gpu.device, &gpu.queue, &s).unwrap()
    };
    let report = compare(&render(None), &render(Some(32)), &WITHIN_ONE);
    assert!(report.passed, "{report}");
}

#[test]
fn rows_come_in_order_and_cover_the_image() {
    let gpu = common::gpu();
    let s = scene(ShadingMode::Gouraud);
    let whole = images(None, RendererOptions::default())
        .render(&gpu.device, &gpu.queue, &s)
        .unwrap();
    let mut streamed = images(Some(40), RendererOptions::default());
    let mut next = 0;
    let mut bytes = Vec::new();
    streamed
        .render_rows(&gpu.device, &gpu.queue, &s, &mut |band| {
            assert_eq!(band.y, next, "bands out of order");
            next += band.rows;
            let BandPixels::Rgba8(p) = band.pixels else {
                panic!("an 8-bit target gives bytes");
            };
            assert_eq!(p.len(), (band.rows * s.image.width * 4) as usize);
            bytes.extend_from_slice(p);
            Ok(())
        })
        .unwrap();
    assert_eq!(next, s.image.height);
    let streamed = image::RgbaImage::from_raw(s.image.width, s.image.height, bytes).unwrap();
    assert!(compare(&whole, &streamed, &WITHIN_ONE).passed);
    // A sink's error stops the drawing and comes back.
    let err = images(Some(40), RendererOptions::default())
        .render_rows(&gpu.device, &gpu.queue, &s, &mut |_| {
            Err(shade::RenderError::Readback {
                message: "the sink is full".into(),
            })
        })
        .unwrap_err();
    assert!(err.to_string().contains("the sink is full"), "{err}");
}

#[test]
fn the_cli_streams_tiles_into_png_and_exr_files() {
    let dir = common::temp_dir("tiles");
    let run = |args: &[&str]| {
        let out = common::shade().args(args).output().unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    };
    let size = ["--width", "333", "--height", "222"];
    for ext in ["png", "exr"] {
        let whole = dir.join(format!("whole.{ext}"));
        let tiled = dir.join(format!("tiled.{ext}"));
        run(&[&["render", "-o", whole.to_str().unwrap()][..], &size].concat());
        run(&[
            &["render", "--tile-size", "70", "-o", tiled.to_str().unwrap()][..],
            &size,
        ]
        .concat());
        let (a, b) = (image::open(&whole).unwrap(), image::open(&tiled).unwrap());
        assert_eq!((b.width(), b.height()), (333, 222));
        if ext == "png" {
            let report = compare(&a.to_rgba8(), &b.to_rgba8(), &WITHIN_ONE);
            assert!(report.passed, "{ext}: {report}");
        } else {
            let (a, b) = (a.to_rgba32f(), b.to_rgba32f());
            let worst = a
                .pixels()
                .zip(b.pixels())
                .flat_map(|(p, q)| (0..4).map(move |i| (p.0[i] - q.0[i]).abs()))
                .fold(0.0f32, f32::max);
            assert!(worst < 1e-4, "{ext}: worst difference {worst}");
        }
    }
    let bad = common::shade()
        .args(["render", "--tile-size", "0", "-o"])
        .arg(dir.join("zero.png"))
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
    assert!(!dir.join("zero.png").exists());
}
