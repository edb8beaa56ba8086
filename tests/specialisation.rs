//! Shaders specialised to each scene: lean variants, the same pictures as the general shader,
//! and pipelines reused while only light parameters change.

mod common;

use std::path::{Path, PathBuf};

use glam::DVec3;
use shade::golden::compare;
use shade::gpu::low_level::{scene_variants, FeatureKey};
use shade::gpu::Program;
use shade::scene::{Attenuation, Light, LightKind};
use shade::{Renderer, RendererOptions, Scene};

fn scenes() -> Vec<(PathBuf, Scene)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes");
    let mut v: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().and_then(|e| e.to_str()) == Some("toml"))
        .map(|p| {
            let mut s = Scene::load(&p).unwrap();
            s.image.width = 256;
            s.image.height = 192;
            (p, s)
        })
        .collect();
    v.sort_by(|a, b| a.0.cmp(&b.0));
    v
}

fn directional_matte() -> Scene {
    shade::scene::parse_scene(
        "[[light]]\nkind = \"directional\"\ndirection = [0, -1, -1]\n[material.matte]\nks = 0\n[[object]]\nmesh = \"sphere\"\nmaterial = \"matte\"\n",
        Path::new("directional.toml"),
    )
    .unwrap()
}

/// The code of a WGSL source, comments removed.
fn code(wgsl: &str) -> String {
    wgsl.lines()
        .map(|l| l.split("//").next().unwrap())
        .collect::<Vec<_>>()
        .join("\n")
}

fn bindings(wgsl: &str) -> usize {
    wgsl.matches("@binding(").count()
}

#[test]
fn a_directional_matte_scene_gets_a_lean_shader() {
    let scene = directional_matte();
    let lean = scene_variants(&scene, &Program::Lit).unwrap();
    let general = scene_variants(&scene, &Program::General).unwrap();
    assert_eq!(lean.len(), 1);
    let (key, wgsl) = &lean[0];
    let wgsl = &code(wgsl);
    assert!(key.specular.is_none(), "{key}");
    for absent in [
        "pow(",
        "spot_factor",
        "attenuation_factor",
        "positional_contribution",
        "LIGHT_SPOT)",
        "counts.y",
        "fs_flat",
        "vs_gouraud",
        "obj.ke",
        "use_alpha",
        "blend_alpha",
        "discard",
        "ke_map",
        "mapped_normal",
    ] {
        assert!(
            !wgsl.contains(absent),
            "`{absent}` is in the lean variant [{key}]:\n{wgsl}"
        );
    }
    // Exactly one directional light: straight-line code, no loop over the light array.
    assert!(
        wgsl.contains("let light = light_at(0u);")
            && wgsl.contains("directional_contribution(light, ")
            && !wgsl.contains("for ("),
        "{wgsl}"
    );
    let full = &code(&general[0].1);
    for present in [
        "pow(",
        "spot_factor",
        "attenuation_factor",
        "positional_contribution",
    ] {
        assert!(
            full.contains(present),
            "`{present}` missing from the general shader"
        );
    }
    assert!(
        wgsl.len() * 10 < full.len() * 6,
        "lean {} vs general {} bytes",
        wgsl.len(),
        full.len()
    );
    // An unlit scene needs no light buffer at all.
    let unlit = shade::scene::parse_scene(
        "[ambient]\nintensity = 0.5\n[[object]]\nmesh = \"cube\"\n",
        Path::new("u.toml"),
    )
    .unwrap();
    let unlit_wgsl = &code(&scene_variants(&unlit, &Program::Lit).unwrap()[0].1);
    assert!(bindings(unlit_wgsl) < bindings(full), "{unlit_wgsl}");
    assert!(!unlit_wgsl.contains("var<storage"));
    // Emission, masks and blending are compiled in only for the materials that have them.
    for (keys, present) in [
        ("ke = 0.5", "obj.ke"),
        ("alpha_mode = \"mask\"", "discard"),
        ("alpha_mode = \"blend\"", "blend_alpha = alpha"),
    ] {
        let text = format!("[[object]]\nmesh = \"cube\"\nmaterial = \"m\"\n[material.m]\n{keys}\n");
        let s = shade::scene::parse_scene(&text, Path::new("m.toml")).unwrap();
        let wgsl = &code(&scene_variants(&s, &Program::Lit).unwrap()[0].1);
        assert!(wgsl.contains(present), "`{present}` missing for {keys}");
    }
}

#[test]
fn specialised_and_general_shaders_render_every_scene_alike() {
    let gpu = common::gpu();
    for (path, scene) in scenes() {
        let _ = gpu;
        let a = common::render_program(&scene, Program::General);
        let b = common::render_program(&scene, Program::Lit);
        let report = compare(&a, &b, &common::SAME_PICTURE);
        assert!(report.passed, "{}: {report}", path.display());
    }
}

fn options() -> RendererOptions {
    RendererOptions::new(wgpu::TextureFormat::Rgba8UnormSrgb, 1)
}

#[test]
fn light_changes_reuse_pipelines_and_a_new_kind_builds_one() {
    let gpu = common::gpu();
    let (device, queue) = (&gpu.device, &gpu.queue);
    let mut renderer = Renderer::new(device, options());
    let mut scene = Scene::demo();
    let mut prepared = renderer.prepare(device, queue, &scene).unwrap();
    let built = renderer.pipeline_count();
    assert!(built >= 3, "one pipeline per mode at least: {built}");

    // Moving and recolouring a light: the same keys, a buffer write.
    if let LightKind::Point { position, .. } = &mut scene.lights[0].kind {
        *position += DVec3::new(1.0, 0.0, 0.0);
    }
    scene.lights[0].color = DVec3::new(1.0, 0.2, 0.2);
    renderer
        .update(device, queue, &mut prepared, &scene, (64, 48))
        .unwrap();
    assert_eq!(
        renderer.pipeline_count(),
        built,
        "a moved light rebuilt pipelines"
    );

    // A second spotlight: the update builds the variants with the spot loop.
    let spot = scene.lights[1];
    scene.lights.push(spot);
    renderer
        .update(device, queue, &mut prepared, &scene, (64, 48))
        .unwrap();
    let looping = renderer.pipeline_count();
    assert!(
        looping > built,
        "several spotlights reused the one-spot variants"
    );
    assert!(prepared
        .keys()
        .iter()
        .any(|k| k.spot == shade::gpu::low_level::LightBucket::UNBOUNDED));
    // More spotlights still: the same kinds and buckets, the same pipelines.
    scene.lights.extend([spot, spot]);
    renderer
        .update(device, queue, &mut prepared, &scene, (64, 48))
        .unwrap();
    assert_eq!(
        renderer.pipeline_count(),
        looping,
        "more lights of a present kind rebuilt pipelines"
    );
    scene
        .lights
        .push(Light::directional(-DVec3::Y).intensity(0.2));
    renderer
        .update(device, queue, &mut prepared, &scene, (64, 48))
        .unwrap();
    assert!(
        renderer.pipeline_count() > looping,
        "a new kind of light reused old pipelines"
    );
}

#[test]
fn feature_changes_are_taken_up_by_update() {
    let gpu = common::gpu();
    let (device, queue) = (&gpu.device, &gpu.queue);
    let mut renderer = Renderer::new(device, options());
    let mut scene = Scene::demo();
    let mut prepared = renderer.prepare(device, queue, &scene).unwrap();
    let before = prepared.keys();
    if let LightKind::Point { attenuation, .. } = &mut scene.lights[0].kind {
        *attenuation = Attenuation {
            constant: 1.0,
            linear: 0.2,
            quadratic: 0.0,
        };
    }
    renderer
        .update(device, queue, &mut prepared, &scene, (64, 48))
        .unwrap();
    assert_ne!(prepared.keys(), before, "attenuation appeared unnoticed");
    assert!(prepared.keys().iter().all(|k| k.attenuation));
}

#[test]
fn keys_name_what_they_keep() {
    let scene = directional_matte();
    let (key, _) = &scene_variants(&scene, &Program::Lit).unwrap()[0];
    let shown = key.to_string();
    assert!(
        shown.contains("directional=one")
            && shown.contains("point=none")
            && shown.contains("specular=none"),
        "{shown}"
    );
    let general = FeatureKey::general(key.kind);
    assert!(general.to_string().contains("general"));
}
