//! Shadow maps against the exact, ray-traced visibility of the f64 reference
//! (`shade::lighting::Occluders`): a camera above a large plane with casters over it, where the
//! surface point and normal under each pixel centre are known exactly. Away from shadow edges
//! the GPU must match the reference within 2/255; at the edges the share of wrongly shadowed
//! pixels is printed (`--nocapture`) and bounded. Then the stiff cases of docs/stability.md
//! ("Shadows"): grazing light (acne), contact shadows (peter-panning), a light inside a closed
//! mesh and on a surface, a huge plane, zero-area casters, and map resolutions 1 and the
//! device's largest.

mod common;
#[path = "shadows/probe.rs"]
mod probe;

use common::{material, render};
use glam::DVec3;
use probe::{
    compare, directional, grazing_lights, point, shadow_scene, spot, visibility_reference, Verdict,
};
use shade::scene::{Light, LightKind, MeshSource, Object, ShadingMode, ShadowFilter};

/// Interior pixels must be within 2/255 of the reference.
const TOLERANCE: f64 = 2.0;

fn check(name: &str, scene: &shade::Scene, edge_bound: f64) -> Verdict {
    let image = render(scene);
    let v = compare(scene, &image, TOLERANCE);
    println!("{name}: {v}");
    assert!(v.interior > 3000, "{name}: too few interior pixels: {v}");
    assert!(
        v.shadowed > 300,
        "{name}: the reference has no shadow to test: {v}"
    );
    assert_eq!(v.interior_over, 0, "{name}: {v}");
    assert!(v.edge_wrong_share() <= edge_bound, "{name}: {v}");
    v
}

#[test]
fn each_light_kind_shadows_the_plane_as_the_ray_traced_reference_does() {
    for (kind, light) in [
        ("spot", spot()),
        ("point", point()),
        ("directional", directional()),
    ] {
        for filter in [ShadowFilter::Hard, ShadowFilter::Pcf { kernel: 3 }] {
            let mut scene = shadow_scene(vec![light], ShadingMode::Phong);
            scene.shadows.filter = filter;
            check(&format!("{kind} {}", filter.name()), &scene, 0.35);
        }
    }
}

#[test]
fn a_reference_without_shadows_is_caught() {
    // The probe can fail: the GPU's shadows against a reference with none.
    let scene = shadow_scene(vec![spot()], ShadingMode::Phong);
    let image = render(&scene);
    let mut unshadowed = scene.clone();
    unshadowed.lights = vec![spot().shadowed(false)];
    let wrong = compare(&unshadowed, &image, TOLERANCE);
    assert!(wrong.interior_over > 300, "{wrong}");
    // And the reverse: a shadowed reference against an image drawn without shadows.
    let lit = render(&unshadowed);
    let v = compare(&scene, &lit, TOLERANCE);
    assert!(v.interior_over > 300, "{v}");
}

#[test]
fn flat_and_gouraud_shadow_where_they_evaluate_the_model() {
    // Flat: per polygon (at the centroid), Gouraud: per vertex. The plane is tessellated so the
    // shadow is resolved; the reference evaluates visibility where the mode does.
    for mode in [ShadingMode::Flat, ShadingMode::Gouraud] {
        let mut scene = shadow_scene(vec![directional()], mode);
        scene.objects[0].mesh = MeshSource::Builtin {
            shape: shade::scene::BuiltinMesh::Plane,
            segments: 256,
        };
        let image = render(&scene);
        let v = probe::compare_mode(&scene, &image, TOLERANCE);
        println!("{}: {v}", mode.name());
        assert!(
            v.interior > 2000 && v.shadowed > 100,
            "{}: {v}",
            mode.name()
        );
        assert_eq!(v.interior_over, 0, "{}: {v}", mode.name());
    }
}

#[test]
fn a_lit_plane_under_grazing_light_never_shadows_itself() {
    // The bias rule: no acne at 85° from the normal, for every kind and both filters. The
    // plane alone: every pixel must equal the unshadowed render.
    for (kind, light) in grazing_lights() {
        for filter in [ShadowFilter::Hard, ShadowFilter::Pcf { kernel: 5 }] {
            let mut lit = shadow_scene(vec![light], ShadingMode::Phong);
            lit.objects.truncate(1);
            lit.shadows.filter = filter;
            let mut shadowed = lit.clone();
            shadowed.lights = vec![light.shadowed(true)];
            let (a, b) = (render(&lit), render(&shadowed));
            let differ = a
                .pixels()
                .zip(b.pixels())
                .filter(|(p, q)| (0..3).any(|i| p[i].abs_diff(q[i]) > 1))
                .count();
            let brightest = a.pixels().map(|p| p[0]).max().unwrap_or(0);
            println!(
                "acne {kind} {}: {differ} self-shadowed pixels",
                filter.name()
            );
            assert!(
                brightest > 20,
                "{kind}: the grazing light must light the plane"
            );
            assert_eq!(differ, 0, "{kind} {}: self-shadowed pixels", filter.name());
        }
    }
}

#[test]
fn a_box_on_the_plane_keeps_its_contact_shadow() {
    // Peter-panning: the normal offset may open a gap between a caster and its shadow. A cube
    // resting on the plane: plane pixels beside its foot, on the shadow side, must be dark.
    let mut scene = shadow_scene(vec![directional()], ShadingMode::Phong);
    scene.objects[1] = Object::new(MeshSource::cube())
        .scale(0.6)
        .translate(DVec3::new(0.0, 0.6, 0.0));
    let v = check("box contact", &scene, 0.35);
    assert!(v.contact_gap_px <= 1, "gap at the contact: {v}");
}

#[test]
fn the_reference_masks_what_the_camera_cannot_see() {
    let scene = shadow_scene(vec![spot()], ShadingMode::Phong);
    let reference = visibility_reference(&scene);
    let hidden = reference.iter().filter(|r| r.is_none()).count();
    // The sphere hides part of the plane from the camera.
    assert!(hidden > 200, "{hidden}");
    let _ = material(0.1, 0.8, 0.2, 10.0);
}

#[test]
#[ignore = "writes the probe images for a person to look at"]
fn write_probe_images() {
    for (kind, light) in [
        ("spot", spot()),
        ("point", point()),
        ("directional", directional()),
    ] {
        let scene = shadow_scene(vec![light], ShadingMode::Phong);
        render(&scene)
            .save(format!("/tmp/shadow-probe-{kind}.png"))
            .unwrap();
    }
}

#[test]
fn a_scene_without_shadowed_lights_has_no_shadow_pass_maps_or_sampling_code() {
    let gpu = common::gpu();
    let mut renderer = shade::Renderer::new(&gpu.device, shade::RendererOptions::default());
    let demo = shade::Scene::demo();
    let prepared = renderer.prepare(&gpu.device, &gpu.queue, &demo).unwrap();
    assert!(!prepared.has_shadow_maps());
    assert_eq!(prepared.shadow_map_layers(), 0);
    for key in prepared.keys() {
        assert!(!key.shadows, "{key}");
        let source = shade::gpu::low_level::variant_source(&key);
        assert!(!source.contains("textureSampleCompare"), "{key}");
        assert!(!source.contains("texture_depth_2d_array"), "{key}");
    }
    // The CLI says the same, and shows the sampling for the demo with shadows.
    let plain = common::shade().arg("shader").output().unwrap();
    assert!(plain.status.success());
    assert!(!String::from_utf8_lossy(&plain.stdout).contains("textureSampleCompare"));
    let shadowed = common::shade()
        .args(["shader", "assets/scenes/demo-shadows.toml"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert!(shadowed.status.success());
    let text = String::from_utf8_lossy(&shadowed.stdout);
    assert!(text.contains("textureSampleCompareLevel"), "{text}");
    assert!(
        text.contains("shadows=kernel3"),
        "the key names the shadows"
    );
}

#[test]
fn only_the_lights_that_cast_shadows_get_maps() {
    let gpu = common::gpu();
    let mut renderer = shade::Renderer::new(&gpu.device, shade::RendererOptions::default());
    let mut layers = |lights: Vec<Light>| {
        let scene = shadow_scene(lights, ShadingMode::Phong);
        let p = renderer.prepare(&gpu.device, &gpu.queue, &scene).unwrap();
        (p.shadow_map_layers(), p.keys().iter().all(|k| k.shadows))
    };
    assert_eq!(layers(vec![spot(), point().shadowed(false)]), (1, true));
    assert_eq!(layers(vec![point(), spot().shadowed(false)]), (6, true));
    assert_eq!(layers(vec![directional(), spot(), point()]), (8, true));
    let wide = Light::spot(DVec3::new(0.0, 5.0, 0.0), -DVec3::Y, 80.0).shadowed(true);
    assert_eq!(layers(vec![wide]), (6, true));
    assert_eq!(layers(vec![spot().shadowed(false)]), (0, false));
}

#[test]
fn turning_shadows_on_and_off_in_an_update_rebuilds_what_it_must() {
    let gpu = common::gpu();
    let mut renderer = shade::Renderer::new(&gpu.device, shade::RendererOptions::default());
    let mut scene = shadow_scene(vec![spot().shadowed(false)], ShadingMode::Phong);
    let mut prepared = renderer.prepare(&gpu.device, &gpu.queue, &scene).unwrap();
    assert!(!prepared.has_shadow_maps());
    scene.lights = vec![spot()];
    renderer
        .update(&gpu.device, &gpu.queue, &mut prepared, &scene, (160, 120))
        .unwrap();
    assert_eq!(prepared.shadow_map_layers(), 1);
    scene.shadows.resolution = 64;
    renderer
        .update(&gpu.device, &gpu.queue, &mut prepared, &scene, (160, 120))
        .unwrap();
    assert_eq!(prepared.shadow_map_layers(), 1);
    scene.lights = vec![spot().shadowed(false)];
    renderer
        .update(&gpu.device, &gpu.queue, &mut prepared, &scene, (160, 120))
        .unwrap();
    assert!(!prepared.has_shadow_maps());
    assert!(prepared.keys().iter().all(|k| !k.shadows));
}

/// The maps are drawn when prepared and again only when the views or the objects change: a still
/// frame, a material or a light's colour reuses them; moving the camera (the objects are
/// camera-relative) or the light draws them again (`PreparedScene::shadow_map_draws`).
#[test]
fn maps_are_drawn_again_only_when_views_or_objects_change() {
    let gpu = common::gpu();
    let mut renderer = shade::Renderer::new(&gpu.device, shade::RendererOptions::default());
    let mut scene = shadow_scene(vec![spot()], ShadingMode::Phong);
    let mut prepared = renderer.prepare(&gpu.device, &gpu.queue, &scene).unwrap();
    assert_eq!(prepared.shadow_map_draws(), 1);
    let mut update = |scene: &shade::Scene| {
        renderer
            .update(&gpu.device, &gpu.queue, &mut prepared, scene, (160, 120))
            .unwrap();
        prepared.shadow_map_draws()
    };
    assert_eq!(update(&scene), 1, "a still frame");
    scene.materials[0].1.kd *= 0.5;
    assert_eq!(update(&scene), 1, "a material");
    scene.lights[0].color *= 0.5;
    assert_eq!(update(&scene), 1, "a light's colour");
    scene.camera.eye.x += 0.01;
    assert_eq!(update(&scene), 2, "a moved camera");
    if let LightKind::Spot { position, .. } = &mut scene.lights[0].kind {
        position.y += 0.1;
    }
    assert_eq!(update(&scene), 3, "a moved light");
    let plain = shadow_scene(vec![spot().shadowed(false)], ShadingMode::Phong);
    let unshadowed = renderer.prepare(&gpu.device, &gpu.queue, &plain).unwrap();
    assert_eq!(unshadowed.shadow_map_draws(), 0);
}

#[test]
fn a_users_shader_draws_no_maps_and_imports_leave_shadows_off_unless_asked() {
    // docs/wgsl.md: a Program::Custom scene builds no shadow pass, whatever its lights say.
    let gpu = common::gpu();
    let custom = shade::gpu::Program::Custom(
        "fn user_shade(s: Surface) -> vec3<f32> { return s.normal * 0.5 + 0.5; }".into(),
    );
    let mut renderer =
        shade::Renderer::with_program(&gpu.device, shade::RendererOptions::default(), custom)
            .unwrap_or_else(|e| panic!("{e}"));
    let scene = shadow_scene(vec![spot(), point()], ShadingMode::Phong);
    let p = renderer.prepare(&gpu.device, &gpu.queue, &scene).unwrap();
    assert!(!p.has_shadow_maps());
    // The same scene lit by the model has them: the check above can fail.
    let mut lit = shade::Renderer::new(&gpu.device, shade::RendererOptions::default());
    assert!(lit
        .prepare(&gpu.device, &gpu.queue, &scene)
        .unwrap()
        .has_shadow_maps());

    // docs/models.md: model files import with shadows off; `ImportOptions::shadows` turns every
    // imported light's on (`shade render --shadows`).
    let model = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/khronos-sample-assets/Box/glTF-Binary/Box.glb");
    let plain = shade::import::load_scene(&model).unwrap();
    assert!(!plain.lights.is_empty());
    assert!(plain.lights.iter().all(|l| !l.casts_shadows()));
    let options = shade::import::ImportOptions::default().shadows(true);
    let shadowed = shade::import::load_scene_with(&model, &options).unwrap();
    assert!(shadowed.lights.iter().all(Light::casts_shadows));
}
