//! The stability matrix: stiff and extreme cases, one named row each, rendered to every float
//! target the device renders into (`Rgba32Float` on Vulkan, the f32 bit patterns in `Rgba32Uint`
//! on GL, and `Rgba16Float` on both). Every pixel must be finite and in range, and where the
//! geometry makes the value computable it must match the f64 reference within the row's stated
//! bound, widened by what the target keeps ([`FloatTarget::precision`]: nothing for the 32-bit
//! ones, 2⁻¹¹ relative and values clamped to 65504 for half floats). `docs/stability.md` lists the
//! rows with the rule that protects each and the measured worst error (run with `--nocapture` to
//! print them).

mod common;

use common::{material, plane_hit, plane_scene, point};
use glam::DVec3;
use shade::gpu::FloatTarget;
use shade::lighting::{shade as shade_f64, tone_map};
use shade::scene::{
    Ambient, BuiltinMesh, Light, LightKind, Material, MeshSource, Object, Scene, ShadingMode,
    SharedMesh, SpecularForm, ToneMap, Transform,
};

/// A row's bound: |gpu − ref| <= rel · |ref| + abs, per channel.
#[derive(Clone, Copy)]
struct Bound {
    rel: f64,
    abs: f64,
}

/// Ordinary cases: tighter than 1e-3 relative.
const ORDINARY: Bound = Bound {
    rel: 1e-4,
    abs: 2e-6,
};

/// The float targets the device renders into: every row runs on each.
fn targets() -> &'static [FloatTarget] {
    static TARGETS: std::sync::OnceLock<Vec<FloatTarget>> = std::sync::OnceLock::new();
    TARGETS.get_or_init(|| {
        let targets = FloatTarget::supported(&common::gpu().device);
        // Every device renders f32 exactly, into one target or the other.
        assert!(
            targets.contains(&FloatTarget::Rgba32Float) || targets.contains(&FloatTarget::F32Bits),
            "{targets:?}"
        );
        targets
    })
}

fn render_f32(scene: &Scene, target: FloatTarget) -> image::Rgba32FImage {
    let gpu = common::gpu();
    let renderer = shade::Renderer::new(&gpu.device, target.options());
    shade::gpu::ImageRenderer::new(&gpu.device, &gpu.queue, renderer)
        .render_f32(&gpu.device, &gpu.queue, scene)
        .unwrap_or_else(|e| panic!("{}: {e}", target.name()))
}

/// `bound` widened by what `target` keeps of a value.
fn on_target(bound: Bound, target: FloatTarget) -> Bound {
    let p = target.precision();
    Bound {
        rel: bound.rel + p.rel,
        abs: bound.abs + p.abs,
    }
}

/// Every value finite; with a clamping or Reinhard tone map also within [0, 1].
fn assert_finite_and_in_range(name: &str, image: &image::Rgba32FImage, map: ToneMap) {
    for (x, y, p) in image.enumerate_pixels() {
        for c in &p.0[..3] {
            assert!(c.is_finite(), "{name}: pixel {x},{y} is {c}");
            assert!(*c >= 0.0, "{name}: pixel {x},{y} is negative: {c}");
            if map != ToneMap::None {
                assert!(*c <= 1.0, "{name}: pixel {x},{y} exceeds 1: {c}");
            }
        }
    }
}

/// The f64 reference of a plane-probe scene (normal +y at every pixel), tone mapped.
fn plane_reference(scene: &Scene) -> Vec<DVec3> {
    let (w, h) = (scene.image.width, scene.image.height);
    let m = scene.materials[0].1;
    (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .map(|(x, y)| {
            let p = plane_hit(scene, x, y);
            let c = shade_f64(
                &shade::lighting::Model {
                    ambient: &scene.ambient,
                    lights: &scene.lights,
                    material: &m,
                    form: scene.shading.specular,
                },
                p,
                DVec3::Y,
                scene.camera.eye,
            );
            tone_map(c, scene.image.tone_map)
        })
        .collect()
}

/// Worst error relative to the bound (<= 1 passes) over pixels away from discontinuities of the
/// reference, skipping `skip` pixels (singular points).
fn worst(
    image: &image::Rgba32FImage,
    reference: &[DVec3],
    bound: Bound,
    skip: &[(u32, u32)],
) -> (f64, f64, (u32, u32)) {
    let (w, h) = image.dimensions();
    let at = |x: u32, y: u32| reference[(y * w + x) as usize];
    let (mut worst_ratio, mut worst_abs, mut where_) = (0.0_f64, 0.0_f64, (0, 0));
    for y in 1..h - 1 {
        for x in 1..w - 1 {
            if skip
                .iter()
                .any(|&(sx, sy)| sx.abs_diff(x) <= 1 && sy.abs_diff(y) <= 1)
            {
                continue;
            }
            let r = at(x, y);
            let scale = r.abs().max_element().max(1e-30);
            let jump = [(0i32, 1i32), (1, 0), (0, -1), (-1, 0)]
                .iter()
                .map(|(dx, dy)| {
                    (at((x as i32 + dx) as u32, (y as i32 + dy) as u32) - r)
                        .abs()
                        .max_element()
                })
                .fold(0.0, f64::max);
            if jump > 0.05 * scale.max(1e-3) && jump > 1e-4 {
                continue; // an edge of the reference (hard spot cone): either side is right
            }
            let g = image.get_pixel(x, y).0;
            for i in 0..3 {
                let err = (f64::from(g[i]) - r[i]).abs();
                let ratio = err / (bound.rel * r[i].abs() + bound.abs);
                if ratio > worst_ratio {
                    (worst_ratio, worst_abs, where_) = (ratio, err, (x, y));
                }
            }
        }
    }
    (worst_ratio, worst_abs, where_)
}

/// Renders a plane-probe row, checks range and the reference, prints the measured worst error.
fn plane_row(name: &str, scene: &Scene, bound: Bound, skip: &[(u32, u32)]) {
    let reference = plane_reference(scene);
    for &target in targets() {
        let image = render_f32(scene, target);
        let name = format!("{name} [{}]", target.name());
        assert_finite_and_in_range(&name, &image, scene.image.tone_map);
        // A target stores at most its largest value: the reference saturates with it.
        let max = target.precision().max;
        let reference: Vec<DVec3> = reference.iter().map(|r| r.min(DVec3::splat(max))).collect();
        let bound = on_target(bound, target);
        let (ratio, abs, at) = worst(&image, &reference, bound, skip);
        println!(
            "row {name:54} worst |err| {abs:.3e} ({:.0} % of bound) at {at:?}",
            ratio * 100.0
        );
        assert!(
            ratio <= 1.0,
            "{name}: error {abs:e} exceeds the bound (rel {}, abs {}) at {at:?}",
            bound.rel,
            bound.abs
        );
    }
}

fn probe(lights: Vec<Light>, m: Material) -> Scene {
    let mut s = plane_scene(lights, m, SpecularForm::Phong, ShadingMode::Phong);
    s.image.width = 64;
    s.image.height = 48;
    s.ambient = Ambient {
        color: DVec3::ONE,
        intensity: 0.05,
    };
    s
}

fn near_light() -> Light {
    point(DVec3::new(0.4, 1.2, -0.3), DVec3::ONE, [1.0, 0.0, 0.0])
}

#[test]
fn ordinary_point_light() {
    plane_row(
        "ordinary",
        &probe(vec![near_light()], material(0.4, 0.6, 0.3, 10.0)),
        ORDINARY,
        &[],
    );
}

#[test]
fn exponent_zero_is_constant_ks() {
    plane_row(
        "n = 0",
        &probe(vec![near_light()], material(0.4, 0.3, 0.3, 0.0)),
        ORDINARY,
        &[],
    );
}

#[test]
fn huge_exponents_stay_finite_and_close() {
    // pow amplifies the f32 error of its base n-fold: documented looser bounds.
    for (n, bound) in [
        (
            1e3,
            Bound {
                rel: 2e-2,
                abs: 1e-5,
            },
        ),
        (
            1e4,
            Bound {
                rel: 2e-1,
                abs: 1e-4,
            },
        ),
        (
            1e6,
            Bound {
                rel: 1.0,
                abs: 2e-2,
            },
        ),
    ] {
        let mut s = probe(
            vec![point(
                DVec3::new(0.0, 1.5, 0.0),
                DVec3::ONE,
                [1.0, 0.0, 0.0],
            )],
            material(0.2, 0.5, 0.5, n),
        );
        s.shading.specular = SpecularForm::BlinnPhong;
        plane_row(&format!("n = {n:e} (Blinn-Phong)"), &s, bound, &[]);
        s.shading.specular = SpecularForm::Phong;
        plane_row(&format!("n = {n:e} (Phong)"), &s, bound, &[]);
    }
}

#[test]
fn light_in_the_surface_plane_adds_nothing() {
    // L·N = 0 at every pixel: only ambient remains.
    plane_row(
        "light in the plane",
        &probe(
            vec![point(
                DVec3::new(0.3, 0.0, 0.2),
                DVec3::ONE,
                [1.0, 0.0, 0.0],
            )],
            material(0.4, 0.6, 0.3, 10.0),
        ),
        ORDINARY,
        &[],
    );
}

#[test]
fn light_at_distance_zero_from_a_pixel() {
    let mut s = probe(vec![], material(0.4, 0.6, 0.3, 10.0));
    let hit = plane_hit(&s, 32, 24);
    s.lights = vec![point(hit, DVec3::ONE, [1.0, 0.0, 0.0])];
    // That pixel's point is singular (the reference says 0, f32 sees a light 1e-7 away): range
    // checked, value not compared.
    plane_row("light at distance 0", &s, ORDINARY, &[(32, 24)]);
}

#[test]
fn zero_and_tiny_attenuation_constants() {
    for (name, att) in [
        ("attenuation (0,0,0)", [0.0, 0.0, 0.0]),
        ("attenuation (0,0,1)", [0.0, 0.0, 1.0]),
        ("attenuation (1e-9,0,1e9)", [1e-9, 0.0, 1e9]),
    ] {
        plane_row(
            name,
            &probe(
                vec![point(DVec3::new(0.2, 0.8, 0.1), DVec3::ONE, att)],
                material(0.4, 0.6, 0.3, 10.0),
            ),
            ORDINARY,
            &[],
        );
    }
}

fn spot(cone: f64, inner: f64) -> Light {
    Light::spot(DVec3::new(0.0, 2.0, 0.0), DVec3::new(0.1, -1.0, 0.0), cone)
        .inner_cone(inner)
        .color(DVec3::new(0.1, 1.0, 0.4))
}

#[test]
fn spot_cones_hard_soft_full_and_empty() {
    let m = material(0.4, 0.6, 0.3, 10.0);
    plane_row(
        "spot inner == outer (hard)",
        &probe(vec![spot(30.0, 30.0)], m),
        ORDINARY,
        &[],
    );
    plane_row(
        "spot soft edge",
        &probe(vec![spot(30.0, 20.0)], m),
        ORDINARY,
        &[],
    );
    plane_row(
        "spot 180° (a point light)",
        &probe(vec![spot(180.0, 180.0)], m),
        ORDINARY,
        &[],
    );
    plane_row(
        "spot 0° (nothing)",
        &probe(vec![spot(0.0, 0.0)], m),
        ORDINARY,
        &[],
    );
    // 180° is exactly the point light; 0° exactly nothing.
    for &target in targets() {
        let full = render_f32(&probe(vec![spot(180.0, 180.0)], m), target);
        let as_point = render_f32(
            &probe(
                vec![point(
                    DVec3::new(0.0, 2.0, 0.0),
                    DVec3::new(0.1, 1.0, 0.4),
                    [1.0, 0.0, 0.0],
                )],
                m,
            ),
            target,
        );
        assert_eq!(full, as_point, "{}", target.name());
        assert_eq!(
            render_f32(&probe(vec![spot(0.0, 0.0)], m), target),
            render_f32(&probe(vec![], m), target),
            "{}",
            target.name()
        );
    }
}

#[test]
fn hdr_intensities_with_each_tone_map() {
    for intensity in [1e3, 1e6] {
        for map in [ToneMap::Clamp, ToneMap::Reinhard, ToneMap::None] {
            let mut light = near_light();
            light.intensity = intensity;
            let mut s = probe(vec![light], material(0.4, 0.6, 0.3, 10.0));
            s.image.tone_map = map;
            plane_row(
                &format!("intensity {intensity:e}, {}", map.name()),
                &s,
                ORDINARY,
                &[],
            );
        }
    }
}

#[test]
fn tiny_intensities() {
    let mut light = near_light();
    light.intensity = 1e-6;
    let mut s = probe(vec![light], material(0.4, 0.6, 0.3, 10.0));
    s.ambient = Ambient::NONE;
    s.image.tone_map = ToneMap::None;
    plane_row(
        "intensity 1e-6",
        &s,
        Bound {
            rel: 1e-4,
            abs: 1e-12,
        },
        &[],
    );
}

#[test]
fn grazing_light() {
    // A directional light with L·N = 1e-7.
    let a = 1e-7_f64.asin();
    let light = Light::directional(-DVec3::new(a.cos(), a.sin(), 0.0));
    let mut s = probe(vec![light], material(0.0, 1.0, 1.0, 10.0));
    s.ambient = Ambient::NONE;
    s.image.tone_map = ToneMap::None;
    plane_row(
        "grazing light (L·N = 1e-7)",
        &s,
        Bound {
            rel: 1e-3,
            abs: 1e-9,
        },
        &[],
    );
}

#[test]
fn two_hundred_fifty_six_lights() {
    let lights: Vec<Light> = (0..256)
        .map(|i| {
            let a = f64::from(i) * 0.37;
            let p = DVec3::new(2.0 * a.cos(), 0.5 + f64::from(i % 7) * 0.3, 2.0 * a.sin());
            let c = DVec3::new(f64::from(i % 3) / 2.0, f64::from(i % 5) / 4.0, 1.0) / 64.0;
            match i % 3 {
                0 => point(p, c, [1.0, 0.2, 0.1]),
                1 => Light::spot(p, -p, 40.0).inner_cone(30.0).color(c),
                _ => Light::directional(DVec3::new(a.sin(), -1.0, a.cos())).color(c),
            }
        })
        .collect();
    plane_row(
        "256 lights",
        &probe(lights, material(0.4, 0.6, 0.3, 10.0)),
        Bound {
            rel: 2e-4,
            abs: 1e-5,
        },
        &[],
    );
}

/// A mesh plane (2×2 in XZ, y = 0) with the given supplied normals, scaled to cover the probe.
fn plane_with_normals(normal: glam::Vec3) -> Object {
    let mut mesh = shade::mesh::Mesh::builtin(BuiltinMesh::Plane, 4);
    mesh.normals = Some(vec![normal; mesh.positions.len()]);
    Object {
        mesh: MeshSource::Shared(SharedMesh::new(mesh)),
        material: 0,
        transform: Transform {
            scale: DVec3::splat(50.0),
            ..Transform::default()
        },
        shading: None,
    }
}

#[test]
fn zero_and_flipped_normals_fall_back_to_the_geometric_normal() {
    for (name, n) in [
        ("zero normals", glam::Vec3::ZERO),
        ("flipped normals", glam::Vec3::NEG_Y),
    ] {
        let mut s = probe(vec![near_light()], material(0.4, 0.6, 0.3, 10.0));
        s.objects = vec![plane_with_normals(n)];
        plane_row(
            name,
            &s,
            Bound {
                rel: 1e-3,
                abs: 1e-5,
            },
            &[],
        );
    }
}

#[test]
fn singular_scale_keeps_the_plane_normal() {
    let mut s = probe(vec![near_light()], material(0.4, 0.6, 0.3, 10.0));
    s.objects[0].transform.scale = DVec3::new(50.0, 0.0, 50.0);
    plane_row("scale (50, 0, 50)", &s, ORDINARY, &[]);
    s.objects[0].transform.scale = DVec3::new(50.0, 1e-9, 50.0);
    plane_row("scale (50, 1e-9, 50)", &s, ORDINARY, &[]);
}

fn sphere(radius: f64, at: DVec3) -> Object {
    Object {
        mesh: MeshSource::Builtin {
            shape: BuiltinMesh::Sphere,
            segments: 32,
        },
        material: 0,
        transform: Transform {
            translate: at,
            scale: DVec3::splat(radius),
            ..Transform::default()
        },
        shading: None,
    }
}

fn sphere_scene() -> Scene {
    let mut s = Scene::default();
    s.image.width = 64;
    s.image.height = 48;
    s.ambient = Ambient {
        color: DVec3::ONE,
        intensity: 0.1,
    };
    s.materials[0].1 = material(0.5, 0.6, 0.4, 30.0);
    s.lights = vec![point(
        DVec3::new(2.0, 3.0, 4.0),
        DVec3::ONE,
        [1.0, 0.0, 0.0],
    )];
    s.objects = vec![sphere(1.0, DVec3::ZERO)];
    s
}

#[test]
fn light_inside_a_closed_mesh_only_ambient_outside() {
    let mut s = sphere_scene();
    s.lights = vec![point(DVec3::ZERO, DVec3::ONE, [1.0, 0.0, 0.0])];
    for (mode, &target) in ShadingMode::ALL
        .into_iter()
        .flat_map(|m| targets().iter().map(move |t| (m, t)))
    {
        s.shading.mode = mode;
        let image = render_f32(&s, target);
        assert_finite_and_in_range("light inside a mesh", &image, ToneMap::Clamp);
        // Outside faces turn away from the light: ambient (0.05) or background (0) only.
        let max = image.pixels().map(|p| p.0[0]).fold(0.0, f32::max);
        let bound = on_target(
            Bound {
                rel: 0.0,
                abs: 1e-6,
            },
            target,
        );
        assert!(
            f64::from((max - 0.05).abs()) <= bound.rel * 0.05 + bound.abs,
            "{mode:?} [{}]: {max}",
            target.name()
        );
    }
}

#[test]
fn camera_inside_a_mesh_sees_its_lit_inside() {
    let mut s = sphere_scene();
    s.objects = vec![sphere(10.0, DVec3::ZERO)];
    s.camera.eye = DVec3::new(0.0, 0.0, 2.0);
    s.lights = vec![point(
        DVec3::new(0.0, 1.0, 1.0),
        DVec3::ONE,
        [1.0, 0.0, 0.0],
    )];
    for (mode, &target) in ShadingMode::ALL
        .into_iter()
        .flat_map(|m| targets().iter().map(move |t| (m, t)))
    {
        s.shading.mode = mode;
        let image = render_f32(&s, target);
        assert_finite_and_in_range("camera inside a mesh", &image, ToneMap::Clamp);
        let lit = image.pixels().filter(|p| p.0[0] > 0.1).count();
        assert!(
            lit > image.len() / 8,
            "{mode:?}: the inside is dark ({lit})"
        );
    }
}

#[test]
fn view_parallel_to_the_surface_at_silhouettes() {
    let mut s = sphere_scene();
    s.materials[0].1 = material(0.5, 0.6, 1.0, 1e6);
    for mode in ShadingMode::ALL {
        for form in SpecularForm::ALL {
            s.shading.mode = mode;
            s.shading.specular = form;
            for &target in targets() {
                let image = render_f32(&s, target);
                assert_finite_and_in_range("V ⟂ N at the silhouette", &image, ToneMap::Clamp);
            }
        }
    }
}

#[test]
fn degenerate_and_sliver_triangles() {
    use glam::Vec3;
    let positions = vec![
        Vec3::new(-1.0, -1.0, 0.0),
        Vec3::new(1.0, -1.0, 0.0),
        Vec3::new(0.0, 1.0, 0.0),
        Vec3::new(0.0, 1.0, 0.0),        // duplicate of 2
        Vec3::new(2.0, 1.0 + 1e-7, 0.0), // makes a sliver with 2 and 1
        Vec3::new(f32::MIN_POSITIVE, 0.0, 0.0),
    ];
    let mesh = shade::mesh::Mesh::new(
        positions,
        [[0u32, 1, 2], [2, 3, 2], [1, 4, 2], [5, 5, 5], [0, 0, 1]],
    );
    let mut s = sphere_scene();
    s.objects = vec![Object {
        mesh: MeshSource::Shared(SharedMesh::new(mesh)),
        ..sphere(1.0, DVec3::ZERO)
    }];
    for (mode, &target) in ShadingMode::ALL
        .into_iter()
        .flat_map(|m| targets().iter().map(move |t| (m, t)))
    {
        s.shading.mode = mode;
        let image = render_f32(&s, target);
        assert_finite_and_in_range("degenerate triangles", &image, ToneMap::Clamp);
        assert!(
            image.pixels().any(|p| p.0[0] > 0.1),
            "{mode:?}: nothing drawn"
        );
    }
}

/// An RGBA8 render, for golden comparisons of scenes that must look alike.
fn render8(scene: &Scene) -> image::RgbaImage {
    common::render(scene)
}

fn assert_looks_like(name: &str, a: &Scene, b: &Scene) {
    let report =
        shade::golden::compare(&render8(a), &render8(b), &shade::golden::Tolerance::DEFAULT);
    println!(
        "row {name:40} max delta {} ({} pixels over)",
        report.max_delta, report.bad_pixels
    );
    assert!(report.passed, "{name}: {report}");
}

fn translated(mut s: Scene, by: DVec3) -> Scene {
    s.camera.eye += by;
    s.camera.target += by;
    for o in &mut s.objects {
        o.transform.translate += by;
    }
    for l in &mut s.lights {
        if let LightKind::Point { position, .. } | LightKind::Spot { position, .. } = &mut l.kind {
            *position += by;
        }
    }
    s
}

fn scaled(mut s: Scene, k: f64) -> Scene {
    s.camera.eye *= k;
    s.camera.target *= k;
    s.camera.near *= k;
    s.camera.far *= k;
    for o in &mut s.objects {
        o.transform.translate *= k;
        o.transform.scale *= k;
    }
    for l in &mut s.lights {
        if let LightKind::Point { position, .. } | LightKind::Spot { position, .. } = &mut l.kind {
            *position *= k;
        }
    }
    s
}

fn demo_small() -> Scene {
    let mut s = Scene::demo();
    s.image.width = 160;
    s.image.height = 120;
    s
}

#[test]
fn scenes_translated_by_1e6_and_1e7_look_like_the_plain_one() {
    for by in [1e6, 1e7] {
        let plain = demo_small();
        assert_looks_like(
            &format!("translated by {by:e}"),
            &plain,
            &translated(plain.clone(), DVec3::new(by, -by, by)),
        );
    }
}

#[test]
fn near_far_ratio_of_1e7_does_not_z_fight() {
    let plain = demo_small();
    let mut wide = plain.clone();
    wide.camera.near = 1e-4;
    wide.camera.far = 1e3;
    assert_looks_like("near/far = 1e7", &plain, &wide);
}

#[test]
fn scenes_scaled_to_1e_minus_6_and_1e6_look_like_the_plain_one() {
    // Without attenuation the picture does not depend on the scene's scale.
    for k in [1e-6, 1e6] {
        let plain = demo_small();
        assert_looks_like(
            &format!("scaled by {k:e}"),
            &plain,
            &scaled(plain.clone(), k),
        );
    }
}

/// The background comes back as the scene's colour on every float target: a Rgba32Uint
/// target (f32 bit patterns, GL's float target) is cleared with the colour's bits, not the
/// colour converted to an integer.
#[test]
fn the_background_is_the_scenes_on_every_float_target() {
    let mut scene = probe(vec![near_light()], common::material(0.1, 0.5, 0.0, 1.0));
    scene.image.background = DVec3::new(0.02, 0.25, 0.5);
    // A small plane in the middle: the corners are background.
    scene.objects[0].transform.scale = DVec3::splat(0.1);
    for &target in targets() {
        let image = render_f32(&scene, target);
        let corner = image.get_pixel(0, 0).0;
        let want = [0.02, 0.25, 0.5, 1.0];
        for (c, w) in corner.iter().zip(want) {
            assert!(
                (f64::from(*c) - w).abs() <= w * 1e-3,
                "{}: background {corner:?}, want {want:?}",
                target.name()
            );
        }
    }
}
