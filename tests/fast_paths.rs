//! The fast paths give the same pictures as the plain ones: an `ImageRenderer` reused across
//! scenes and sizes, warm frames into a reused image, the benchmark floor, and the one-light
//! shader variants against the general shader.

mod common;

use std::path::Path;

use shade::golden::{compare, Tolerance};
use shade::gpu::{ImageRenderer, Program};
use shade::{Renderer, RendererOptions, Scene};

fn scene(text: &str) -> Scene {
    shade::scene::parse_scene(text, Path::new("fast.toml")).unwrap_or_else(|e| panic!("{e}"))
}

const SPHERE: &str = "[image]\nwidth = 160\nheight = 120\n[camera]\neye = [0, 0, 4]\n\
    [ambient]\nintensity = 0.1\n[material.m]\nks = 0.5\nn = 32\n\
    [[object]]\nmesh = \"sphere\"\nsegments = 32\nmaterial = \"m\"\n";

fn with_lights(lights: &str) -> Scene {
    scene(&format!("{SPHERE}{lights}"))
}

const POINT: &str = "[[light]]\nkind = \"point\"\nposition = [2, 3, 4]\n";

fn fresh(scene: &Scene) -> image::RgbaImage {
    common::render(scene)
}

fn images(options: RendererOptions) -> ImageRenderer {
    let gpu = common::gpu();
    ImageRenderer::new(&gpu.device, &gpu.queue, Renderer::new(&gpu.device, options))
}

#[test]
fn a_reused_image_renderer_matches_fresh_renders_across_scenes_and_sizes() {
    let gpu = common::gpu();
    let a = with_lights(POINT);
    let mut b = scene(&format!(
        "{}[[light]]\nkind = \"directional\"\ndirection = [-1, -1, -1]\n",
        SPHERE.replace("segments = 32", "segments = 12")
    ));
    (b.image.width, b.image.height) = (97, 61);
    let mut images = images(RendererOptions::default());
    let mut pipelines = Vec::new();
    for s in [&a, &b, &a] {
        let reused = images.render(&gpu.device, &gpu.queue, s).unwrap();
        assert_eq!(reused, fresh(s), "a reused renderer drew another picture");
        pipelines.push(images.renderer().pipeline_count());
    }
    assert_eq!(
        pipelines[1], pipelines[2],
        "the first scene's pipeline was rebuilt"
    );
    assert!(
        pipelines[1] > pipelines[0],
        "the second scene needs its own variant"
    );
}

#[test]
fn warm_frames_follow_the_scene_and_reuse_the_image() {
    let gpu = common::gpu();
    let mut s = with_lights(POINT);
    let mut images = images(RendererOptions::default());
    let mut prepared = images.prepare(&gpu.device, &gpu.queue, &s).unwrap();
    let mut image = image::RgbaImage::new(0, 0);
    images
        .render_prepared_into(&gpu.device, &gpu.queue, &mut prepared, &s, &mut image)
        .unwrap();
    assert_eq!(image, fresh(&s));
    let first = image.as_raw().as_ptr();
    // Move the light: a warm frame, the same allocation, the moved light's picture.
    let before = image.clone();
    if let shade::scene::LightKind::Point { position, .. } = &mut s.lights[0].kind {
        position.x = -2.0;
    }
    images
        .render_prepared_into(&gpu.device, &gpu.queue, &mut prepared, &s, &mut image)
        .unwrap();
    assert_eq!(
        image.as_raw().as_ptr(),
        first,
        "the warm frame allocated a new image"
    );
    assert_ne!(image, before, "the moved light changed nothing");
    assert_eq!(image, fresh(&s));
    // A second point light needs the loop variant: the update builds it, and draws it right.
    let pipelines = images.renderer().pipeline_count();
    s.lights.push(s.lights[0]);
    if let shade::scene::LightKind::Point { position, .. } = &mut s.lights[1].kind {
        position.x = 2.0;
    }
    images
        .render_prepared_into(&gpu.device, &gpu.queue, &mut prepared, &s, &mut image)
        .unwrap();
    let both = image.clone();
    assert_eq!(images.renderer().pipeline_count(), pipelines + 1);
    assert_eq!(both, fresh(&s));
    // Another object: prepared again inside the update, drawn right.
    s.objects.push(s.objects[0].clone());
    s.objects[1].transform.translate.x = 1.5;
    images
        .render_prepared_into(&gpu.device, &gpu.queue, &mut prepared, &s, &mut image)
        .unwrap();
    let two = image.clone();
    assert_eq!(two, fresh(&s));
}

#[test]
fn bgra_targets_come_back_as_rgba() {
    let gpu = common::gpu();
    let s = with_lights(POINT);
    let mut images = images(RendererOptions::new(wgpu::TextureFormat::Bgra8UnormSrgb, 1));
    assert_eq!(
        images.render(&gpu.device, &gpu.queue, &s).unwrap(),
        fresh(&s)
    );
}

#[test]
fn the_floor_covers_the_same_pixels_with_one_colour() {
    let gpu = common::gpu();
    // Two overlapping objects, one of them flat (drawn from its faceted buffers): depth testing
    // and culling decide the coverage, as when lit.
    let s = scene(&format!(
        "{SPHERE}[[object]]\nmesh = \"cube\"\nmaterial = \"m\"\nscale = 0.6\ntranslate = [0.9, 0.3, 0.5]\nshading = \"flat\"\n{POINT}"
    ));
    let lit = fresh(&s);
    let mut floor = ImageRenderer::new(
        &gpu.device,
        &gpu.queue,
        Renderer::with_program(&gpu.device, RendererOptions::default(), Program::Floor).unwrap(),
    );
    let flat = floor.render(&gpu.device, &gpu.queue, &s).unwrap();
    let background = lit.get_pixel(0, 0).0;
    // Linear 0.5, sRGB-encoded by the target: 187.5.
    let grey = [188, 188, 188, 255];
    let mut covered = 0;
    for (l, f) in lit.pixels().zip(flat.pixels()) {
        let lit_covered = l.0 != background;
        if lit_covered {
            covered += 1;
            assert!(
                f.0 == grey || f.0 == [187, 187, 187, 255],
                "a covered pixel is not the floor colour: {:?}",
                f.0
            );
        } else {
            assert_eq!(f.0, background, "the floor drew where the scene did not");
        }
    }
    assert!(covered > 2000, "too little coverage to test: {covered}");
}

/// The variants for exactly one light of a kind (no loop) and for several (the loop) draw what
/// the general shader draws.
#[test]
fn one_light_and_several_light_variants_match_the_general_shader() {
    let point = POINT;
    let spot = "[[light]]\nkind = \"spot\"\nposition = [1, 2, 3]\ndirection = [-1, -2, -3]\ncone_deg = 20\ninner_cone_deg = 15\n";
    let directional =
        "[[light]]\nkind = \"directional\"\ndirection = [-1, -1, -2]\nintensity = 0.5\n";
    let cases = [
        point.to_owned(),
        format!("{point}{point}"),
        spot.to_owned(),
        format!(
            "{spot}{}",
            spot.replace("[1, 2, 3]", "[-1, 2, 3]")
                .replace("[-1, -2, -3]", "[1, -2, -3]")
        ),
        directional.to_owned(),
        format!("{directional}{}", directional.replace("-2]", "-1]")),
        format!("{directional}{point}{spot}"),
    ];
    for lights in &cases {
        let s = with_lights(lights);
        let special = fresh(&s);
        let general = common::render_program(&s, Program::General);
        let report = compare(&general, &special, &common::SAME_PICTURE);
        assert!(report.passed, "{lights}: {report}");
        assert_ne!(
            special,
            with_nothing(&s),
            "{lights}: the lights drew nothing"
        );
    }
}

fn with_nothing(s: &Scene) -> image::RgbaImage {
    let mut dark = s.clone();
    dark.lights.clear();
    fresh(&dark)
}

/// Lights past the uniform array (256) are read from the storage array: a scene whose only lit
/// light is the 300th draws what the scene with that light alone draws.
#[test]
fn lights_beyond_the_uniform_array_are_read() {
    let dark = "[[light]]\nkind = \"point\"\nposition = [0, 5, 0]\nintensity = 0\n";
    let alone = fresh(&with_lights(POINT));
    let tolerance = Tolerance::EXACT.per_channel(1).hard_max(1);
    // The last in the uniform array, the first past it (256) and the last of all.
    for lit in [255, 256, 299] {
        let text = format!("{}{POINT}{}", dark.repeat(lit), dark.repeat(299 - lit));
        let many = with_lights(&text);
        assert_eq!(many.lights.len(), 300);
        let keys = shade::gpu::low_level::scene_variants(&many, &Program::Lit).unwrap();
        assert!(keys.iter().all(|(k, _)| k.lights_overflow), "{}", keys[0].0);
        let report = compare(&alone, &fresh(&many), &tolerance);
        assert!(report.passed, "light {lit} of 300: {report}");
    }
}

/// A wavy grid with vertex colours, its triangles in row order or scattered.
fn wavy_grid(n: u32, scattered: bool) -> shade::mesh::Mesh {
    let at = |x: u32, z: u32| z * (n + 1) + x;
    let mut positions = Vec::new();
    let mut colors = Vec::new();
    for z in 0..=n {
        for x in 0..=n {
            let (u, v) = (
                x as f32 / n as f32 * 2.0 - 1.0,
                z as f32 / n as f32 * 2.0 - 1.0,
            );
            positions.push(glam::Vec3::new(
                u,
                0.15 * (3.0 * u).sin() * (3.0 * v).cos(),
                v,
            ));
            colors.push(glam::Vec3::new(0.5 + 0.5 * u, 0.5 + 0.5 * v, 1.0));
        }
    }
    let mut triangles = Vec::new();
    for z in 0..n {
        for x in 0..n {
            triangles.push([at(x, z), at(x, z + 1), at(x + 1, z + 1)]);
            triangles.push([at(x, z), at(x + 1, z + 1), at(x + 1, z)]);
        }
    }
    if scattered {
        let len = triangles.len();
        triangles = (0..len).map(|i| triangles[(i * 7919) % len]).collect();
    }
    let mut mesh = shade::mesh::Mesh::new(positions, triangles);
    mesh.colors = Some(colors);
    mesh
}

/// Meshes whose own order reuses vertices poorly are reordered on upload; the picture (colours
/// and normals included) does not change.
#[test]
fn reordering_a_scattered_mesh_keeps_the_picture() {
    let scattered = wavy_grid(60, true);
    let tris: Vec<[u32; 3]> = scattered.triangles().collect();
    assert!(
        shade::mesh::locality::needs_reordering(&tris),
        "not scattered enough to test"
    );
    let rows = wavy_grid(60, false);
    assert!(!shade::mesh::locality::needs_reordering(
        &rows.triangles().collect::<Vec<_>>()
    ));
    for mode in ["phong", "gouraud"] {
        let render = |mesh: &shade::mesh::Mesh| {
            let mut s = scene(&format!(
                "[image]\nwidth = 160\nheight = 120\n[camera]\neye = [0, 2.5, 1.5]\n\
                 [shading]\nmode = \"{mode}\"\n[ambient]\nintensity = 0.2\n\
                 [material.m]\nks = 0.6\nn = 40\n[[object]]\nmesh = \"plane\"\nmaterial = \"m\"\n{POINT}"
            ));
            s.objects[0].mesh =
                shade::scene::MeshSource::Shared(shade::scene::SharedMesh::new(mesh.clone()));
            fresh(&s)
        };
        let (a, b) = (render(&rows), render(&scattered));
        assert!(a == b, "{mode}: the reordered mesh draws another picture");
    }
}

/// Adding lights to a kind that already has several is a buffer write: the prepared scene draws
/// the new light without being prepared again.
#[test]
fn adding_lights_of_a_kind_with_several_needs_no_new_pipelines() {
    let gpu = common::gpu();
    let dim = POINT.replace("[2, 3, 4]", "[-2, 3, 4]");
    let mut s = with_lights(&format!("{POINT}{dim}"));
    let mut images = images(RendererOptions::default());
    let mut prepared = images.prepare(&gpu.device, &gpu.queue, &s).unwrap();
    let mut image = image::RgbaImage::new(0, 0);
    images
        .render_prepared_into(&gpu.device, &gpu.queue, &mut prepared, &s, &mut image)
        .unwrap();
    let before = image.clone();
    let pipelines = images.renderer().pipeline_count();
    s.lights.push(s.lights[0]);
    if let shade::scene::LightKind::Point { position, .. } = &mut s.lights[2].kind {
        *position = glam::DVec3::new(0.0, -3.0, 3.0);
    }
    images
        .render_prepared_into(&gpu.device, &gpu.queue, &mut prepared, &s, &mut image)
        .unwrap();
    let after = image.clone();
    assert_eq!(images.renderer().pipeline_count(), pipelines);
    assert_ne!(before, after, "the added light changed nothing");
    assert_eq!(after, fresh(&s));
}

/// The geometric-normal fallback is left out only where it can never be taken: a closed mesh
/// seen from outside whose vertex normals agree with its faces.
#[test]
fn the_geometric_normal_fallback_stays_where_it_can_be_needed() {
    let key = |s: &Scene| shade::gpu::low_level::scene_variants(s, &Program::Lit).unwrap()[0].0;
    let outside = with_lights(POINT);
    assert!(!key(&outside).geometric_normal, "{}", key(&outside));
    let mut inside = outside.clone();
    inside.camera.eye = glam::DVec3::new(0.0, 0.0, 0.5);
    assert!(
        key(&inside).geometric_normal,
        "the eye inside sees back faces"
    );
    let mut flipped = outside.clone();
    let mut mesh = shade::mesh::Mesh::builtin(shade::scene::BuiltinMesh::Sphere, 32);
    let mut normals = mesh.smooth_normals(shade::scene::NormalWeighting::Average);
    normals[40] = -normals[40];
    mesh.normals = Some(normals);
    flipped.objects[0].mesh = shade::scene::MeshSource::Shared(shade::scene::SharedMesh::new(mesh));
    assert!(
        key(&flipped).geometric_normal,
        "a flipped vertex normal needs the fallback"
    );
    // And the lean variant draws what the general shader draws (silhouettes included).
    let general = common::render_program(&outside, Program::General);
    let report = compare(&general, &fresh(&outside), &common::SAME_PICTURE);
    assert!(report.passed, "{report}");
}

/// More image sizes than the renderer keeps targets for: each size still renders right after
/// its target was dropped and rebuilt.
#[test]
fn more_sizes_than_kept_targets_render_right() {
    let gpu = common::gpu();
    let mut images = images(RendererOptions::default());
    let sizes: Vec<(u32, u32)> = (0..shade::gpu::low_level::KEPT_TARGETS as u32 + 2)
        .map(|i| (40 + 7 * i, 30 + 5 * i))
        .collect();
    for &(w, h) in sizes.iter().chain(sizes.iter().rev()) {
        let mut s = with_lights(POINT);
        (s.image.width, s.image.height) = (w, h);
        let image = images.render(&gpu.device, &gpu.queue, &s).unwrap();
        assert_eq!(image, fresh(&s), "{w}x{h}");
    }
}
