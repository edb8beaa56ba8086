//! The shadow code catches plausible bugs: every mutation in `shaders/shadow-mutations.txt` is
//! planted into the WGSL (a `WgslFiles` value, as tests/mutations.rs does) and the
//! shadow probes (tests/shadows/probe.rs) are rendered with it; at least one must fail. The
//! mutated files are a value ([`WgslFiles`]) each renderer is made with.

mod common;
#[path = "shadows/probe.rs"]
mod probe;

use probe::{compare, directional, grazing_lights, point, shadow_scene, spot};
use shade::gpu::low_level::WgslFiles;
use shade::scene::{ShadingMode, ShadowFilter};

const TOLERANCE: f64 = 2.0;

const SHADOW_MUTATIONS: &str = include_str!("../shaders/shadow-mutations.txt");

/// Renders `scene` headless with shaders composed from `wgsl`.
fn render(wgsl: &WgslFiles, scene: &shade::Scene) -> image::RgbaImage {
    let gpu = common::gpu();
    let options = shade::RendererOptions::for_encoding(scene.image.encoding);
    let renderer = shade::gpu::low_level::renderer_with_wgsl(
        &gpu.device,
        options,
        shade::gpu::Program::Lit,
        wgsl.clone(),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    shade::gpu::ImageRenderer::new(&gpu.device, &gpu.queue, renderer)
        .render(&gpu.device, &gpu.queue, scene)
        .unwrap_or_else(|e| panic!("{e}"))
}

/// The probes a shadow mutation must fail: the light kinds under the sphere (hard and PCF 3),
/// two shadowed lights, and the grazing planes (no self-shadowing).
fn shadow_probes_fail(wgsl: &WgslFiles) -> Option<String> {
    let mut scenes: Vec<(String, shade::Scene)> = Vec::new();
    for (kind, light) in [
        ("spot", spot()),
        ("point", point()),
        ("directional", directional()),
    ] {
        for filter in [ShadowFilter::Hard, ShadowFilter::Pcf { kernel: 3 }] {
            let mut s = shadow_scene(vec![light], ShadingMode::Phong);
            s.shadows.filter = filter;
            scenes.push((format!("{kind} {}", filter.name()), s));
        }
    }
    let two = shadow_scene(vec![spot(), point().intensity(0.5)], ShadingMode::Phong);
    scenes.push(("spot and point".into(), two));
    // A point light whose shadow falls on its cube's −z face.
    let behind = shade::scene::Light::point(glam::DVec3::new(0.5, 4.0, 3.5)).shadowed(true);
    scenes.push((
        "point, −z face".into(),
        shadow_scene(vec![behind], ShadingMode::Phong),
    ));
    // A small sphere near the corner of the view: its shadow lies near the map's edge.
    for (name, light) in [
        ("directional, map edge", directional()),
        ("spot, map edge", spot()),
    ] {
        let mut s = shadow_scene(vec![light], ShadingMode::Phong);
        s.objects.push(
            shade::scene::Object::new(shade::scene::MeshSource::sphere(24))
                .scale(0.4)
                .translate(glam::DVec3::new(5.0, 0.5, -3.5)),
        );
        scenes.push((name.into(), s));
    }
    for (name, s) in &scenes {
        let v = compare(s, &render(wgsl, s), TOLERANCE);
        if v.interior_over > 0 || v.edge_wrong_share() > 0.35 {
            return Some(format!("{name}: {v}"));
        }
    }
    for (kind, light) in grazing_lights() {
        let mut lit = shadow_scene(vec![light], ShadingMode::Phong);
        lit.objects.truncate(1);
        let mut shadowed = lit.clone();
        shadowed.lights = vec![light.shadowed(true)];
        let (a, b) = (render(wgsl, &lit), render(wgsl, &shadowed));
        if a.pixels()
            .zip(b.pixels())
            .any(|(p, q)| (0..3).any(|i| p[i].abs_diff(q[i]) > 1))
        {
            return Some(format!("grazing {kind}: self-shadowed pixels"));
        }
    }
    None
}

#[test]
fn every_planted_shadow_bug_is_caught() {
    // The same list discipline as tests/mutations.rs: a survivor fails the test, naming it.
    assert_eq!(
        shadow_probes_fail(&WgslFiles::default()),
        None,
        "the real shaders fail the probes"
    );
    let list = common::parse_mutations(SHADOW_MUTATIONS, "shaders/shadow-mutations.txt");
    assert!(list.len() >= 10, "only {} mutations", list.len());
    let mut survivors = Vec::new();
    for m in &list {
        let original = common::wgsl_file(&m.file);
        assert_eq!(
            original.matches(m.from.as_str()).count(),
            1,
            "line {}: `{}`",
            m.line,
            m.from
        );
        let mutated = WgslFiles::default()
            .replace(&m.file, original.replacen(&m.from, &m.to, 1))
            .unwrap_or_else(|e| panic!("line {}: {e}", m.line));
        let caught = shadow_probes_fail(&mutated);
        eprintln!(
            "{:>3}: {:<64} {}",
            m.line,
            m.what,
            caught.as_deref().unwrap_or("(survived)")
        );
        match (&caught, &m.equivalent) {
            (None, None) => survivors.push(format!("line {}: {} survived", m.line, m.what)),
            (Some(by), Some(why)) => survivors.push(format!(
                "line {}: marked equivalent ({why}) but {by}",
                m.line
            )),
            _ => {}
        }
    }
    assert!(survivors.is_empty(), "{}", survivors.join("\n"));
}
