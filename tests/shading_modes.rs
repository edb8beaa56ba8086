//! The three shading modes, hidden-surface removal and two-sided lighting, checked against the
//! f64 reference and against each other.

mod common;

use common::*;
use glam::DVec3;
use shade::mesh::Mesh;
use shade::scene::{
    Ambient, BuiltinMesh, Light, Material, MeshSource, Object, Scene, ShadingMode, SpecularForm,
    Transform,
};

/// A 8×8 plane (so its corners' vertex colours are well lit) under one near point light.
fn small_plane(mode: ShadingMode, segments: u32) -> Scene {
    let mut s = plane_scene(
        vec![point(
            DVec3::new(1.0, 1.5, 0.5),
            DVec3::ONE,
            [1.0, 0.0, 0.05],
        )],
        material(0.3, 0.8, 0.5, 5.0),
        SpecularForm::Phong,
        mode,
    );
    s.ambient = Ambient {
        color: DVec3::ONE,
        intensity: 0.1,
    };
    s.objects[0].mesh = MeshSource::Builtin {
        shape: BuiltinMesh::Plane,
        segments,
    };
    s.objects[0].transform.scale = DVec3::splat(4.0);
    s
}

/// The tolerance (1/255) these tests held pixels to when they had an oracle of their own.
const TOLERANCE: f64 = 2.0;

/// Asserts that `image` of `s` matches the reference ([`Matched`]), with more than `interior`
/// pixels held to [`TOLERANCE`] of its value.
fn assert_reference(what: &str, image: &image::RgbaImage, s: &Scene, interior: usize) {
    assert_matched(what, image, s, TOLERANCE, interior);
}

/// Asserts that `image` of `s` lies within the reference's bound everywhere (a test that held
/// no pixel to a tolerance of its own).
fn assert_within(what: &str, image: &image::RgbaImage, s: &Scene) {
    let f = against(image, &reference_of(s));
    assert!(f.passed(), "{what}: {}", figures(&f));
}

#[test]
fn flat_evaluates_the_model_once_per_polygon_at_its_centroid() {
    for segments in [1, 2] {
        let s = small_plane(ShadingMode::Flat, segments);
        let image = render(&s);
        // The reference evaluates the model once per polygon, at its centroid.
        assert_reference(&format!("segments {segments}"), &image, &s, 5000);
        let distinct: std::collections::BTreeSet<_> = image.pixels().map(|p| p.0).collect();
        assert!(
            distinct.len() <= (segments * segments) as usize + 2,
            "flat has {} colours",
            distinct.len()
        );
    }
}

#[test]
fn gouraud_interpolates_vertex_colours() {
    let s = small_plane(ShadingMode::Gouraud, 1);
    let image = render(&s);
    // The reference interpolates the model's values at the vertices.
    assert_reference("Gouraud", &image, &s, 5000);
    // Per-pixel evaluation gives a different picture (the highlight inside the quad).
    let phong = render(&small_plane(ShadingMode::Phong, 1));
    let differing = phong
        .pixels()
        .zip(image.pixels())
        .filter(|(a, b)| (0..3).any(|i| a[i].abs_diff(b[i]) > 8))
        .count();
    assert!(
        differing > 500,
        "Gouraud and Phong agree almost everywhere: {differing}"
    );
}

fn sphere(at: DVec3, material: usize, mode: Option<ShadingMode>) -> Object {
    Object {
        mesh: MeshSource::Builtin {
            shape: BuiltinMesh::Sphere,
            segments: 24,
        },
        material,
        transform: Transform {
            translate: at,
            ..Transform::default()
        },
        shading: mode,
    }
}

fn two_spheres() -> Scene {
    let mut s = Scene::default();
    s.image.width = 120;
    s.image.height = 90;
    s.image.encoding = shade::scene::Encoding::Linear;
    s.ambient = Ambient {
        color: DVec3::ONE,
        intensity: 1.0,
    };
    let red = Material {
        ka: DVec3::new(0.8, 0.0, 0.0),
        kd: DVec3::ZERO,
        ks: DVec3::ZERO,
        n: 1.0,
        ..shade::scene::Material::default()
    };
    let green = Material {
        ka: DVec3::new(0.0, 0.8, 0.0),
        ..red
    };
    s.materials = vec![("red".into(), red), ("green".into(), green)];
    // The green sphere is nearer the camera (at z = 5) and overlaps the red one on screen.
    s.objects = vec![
        sphere(DVec3::new(0.0, 0.0, -1.0), 0, None),
        sphere(DVec3::new(0.8, 0.0, 1.0), 1, None),
    ];
    s
}

#[test]
fn depth_test_hides_farther_surfaces_in_any_draw_order() {
    let s = two_spheres();
    let a = render(&s);
    let mut swapped = s.clone();
    swapped.objects.reverse();
    let b = render(&swapped);
    assert_eq!(a, b, "draw order changed the image");
    // The reference's depth test: the centre shows the nearer, green sphere, and the red one
    // shows beside it; the image matches it.
    let r = reference_of(&s);
    let centre = r.hits[(45 * s.image.width + 60) as usize].map(|h| h.object);
    assert_eq!(centre, Some(1), "the centre does not show the green sphere");
    assert!(
        r.hits.iter().flatten().any(|h| h.object == 0),
        "the red sphere is hidden completely"
    );
    let f = against(&a, &r);
    assert!(f.passed(), "{}", figures(&f));
}

#[test]
fn back_faces_are_lit_two_sided() {
    // Seen from below with a light below: the underside is lit with normal -y.
    let mut s = small_plane(ShadingMode::Phong, 1);
    s.camera.eye = DVec3::new(0.0, -4.0, 0.0);
    s.lights = vec![point(
        DVec3::new(0.5, -1.5, 0.2),
        DVec3::ONE,
        [1.0, 0.0, 0.0],
    )];
    let centre = (36 * s.image.width + 48) as usize;
    for mode in ShadingMode::ALL {
        s.shading.mode = mode;
        // Ambient alone would give 0.03 · 255 ≈ 8.
        let lit = reference_of(&s).composite.value[centre].x;
        assert!(
            lit > 40.0,
            "{mode:?}: the reference leaves the underside dark: {lit}"
        );
        assert_reference(&format!("{mode:?}, light below"), &render(&s), &s, 5000);
    }
    // A light above does not shine through: the reference is that of no light at all.
    s.lights = vec![point(
        DVec3::new(0.5, 1.5, 0.2),
        DVec3::ONE,
        [1.0, 0.0, 0.0],
    )];
    for mode in ShadingMode::ALL {
        s.shading.mode = mode;
        let dark = Scene {
            lights: vec![],
            ..s.clone()
        };
        assert_eq!(
            reference_of(&s).composite.value,
            reference_of(&dark).composite.value,
            "{mode:?}: the light above reaches the underside in the reference"
        );
        assert_reference(&format!("{mode:?}, light above"), &render(&s), &s, 5000);
    }
}

#[test]
fn mirroring_scale_keeps_normals_outward() {
    let mut s = two_spheres();
    s.materials[0].1 = material(0.1, 0.8, 0.4, 20.0);
    s.ambient = Ambient::NONE;
    s.lights = vec![point(
        DVec3::new(2.0, 3.0, 4.0),
        DVec3::ONE,
        [1.0, 0.0, 0.0],
    )];
    s.objects = vec![sphere(DVec3::ZERO, 0, Some(ShadingMode::Phong))];
    let plain = render(&s);
    assert_within("plain", &plain, &s);
    s.objects[0].transform.scale = DVec3::new(-1.0, 1.0, 1.0);
    let mirrored = render(&s);
    assert_within("mirrored", &mirrored, &s);
    let max = plain
        .pixels()
        .zip(mirrored.pixels())
        .map(|(a, b)| (0..3).map(|i| a[i].abs_diff(b[i])).max().unwrap())
        .max()
        .unwrap();
    assert!(max <= 24, "mirrored sphere differs by {max}");
    // It is lit at all (inward normals would leave the lit side black).
    assert!(mirrored.pixels().filter(|p| p[0] > 100).count() > 500);
}

#[test]
fn modes_differ_on_a_low_poly_sphere() {
    let mut s = two_spheres();
    s.materials[0].1 = material(0.1, 0.8, 0.5, 30.0);
    s.ambient = Ambient::NONE;
    s.lights = vec![point(
        DVec3::new(2.0, 3.0, 4.0),
        DVec3::ONE,
        [1.0, 0.0, 0.0],
    )];
    let images: Vec<_> = ShadingMode::ALL
        .iter()
        .map(|m| {
            s.objects = vec![sphere(DVec3::ZERO, 0, Some(*m))];
            s.objects[0].mesh = MeshSource::Builtin {
                shape: BuiltinMesh::Sphere,
                segments: 10,
            };
            let image = render(&s);
            assert_within(&format!("{m:?}"), &image, &s);
            image
        })
        .collect();
    for i in 0..3 {
        for j in i + 1..3 {
            let differing = images[i]
                .pixels()
                .zip(images[j].pixels())
                .filter(|(a, b)| a != b)
                .count();
            assert!(
                differing > 300,
                "modes {i} and {j} give nearly the same image ({differing})"
            );
        }
    }
    // Flat shading: few distinct colours (one per visible polygon).
    let distinct: std::collections::BTreeSet<_> = images[0].pixels().map(|p| p.0).collect();
    assert!(distinct.len() < 80, "{}", distinct.len());
}

/// Every shipped scene, drawn per pixel (Phong) at 160×120 with its curved meshes finely
/// tessellated, matches the exact ray-cast reference (`shade::report::reference_image`) away from
/// silhouettes (measured: 99th percentile ≤ 0.6/255, worst 2.7/255 on the torus; bounds 1 and
/// 4): a missing object, a wrong material, light or camera shows as pixels far off.
#[test]
fn every_shipped_scene_renders() {
    use shade::report::reference_image;
    use shade::report::LinearImage;
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes");
    let mut count = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().and_then(|e| e.to_str()) != Some("toml") {
            continue;
        }
        let mut scene = Scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
        (scene.image.width, scene.image.height) = (160, 120);
        scene.image.encoding = shade::scene::Encoding::Linear;
        scene.shading.mode = ShadingMode::Phong;
        for o in &mut scene.objects {
            o.shading = None;
            if let MeshSource::Builtin { shape, segments } = &mut o.mesh {
                if *shape != BuiltinMesh::Cube {
                    *segments = (*segments).max(128);
                }
            }
        }
        let reference = reference_image(&scene).unwrap_or_else(|e| panic!("{e}"));
        let background = scene
            .image
            .background
            .to_array()
            .map(|c| (c * 255.0).round() as u8);
        let image = LinearImage::from_linear_rgba8(&render(&scene), background);
        let facing = reference.facing.as_ref().unwrap();
        let (w, h) = (scene.image.width, scene.image.height);
        // With shadows: where some light is blocked (the reference without shadows differs),
        // and pixels within 2 of a change of that are a shadow's edge, left out (the map's
        // texels against the exact edge: tests/shadows.rs bounds those).
        let shadowed = scene.lights.iter().any(|l| l.casts_shadows()).then(|| {
            let mut unshadowed = scene.clone();
            unshadowed.lights = unshadowed
                .lights
                .iter()
                .map(|l| l.shadowed(false))
                .collect();
            let open = reference_image(&unshadowed).unwrap();
            (0..h)
                .flat_map(|y| (0..w).map(move |x| (x, y)))
                .map(|(x, y)| {
                    (reference.pixel(x, y) - open.pixel(x, y))
                        .abs()
                        .max_element()
                        > 1e-9
                })
                .collect::<Vec<bool>>()
        });
        let near_shadow_edge = |x: u32, y: u32| {
            shadowed.as_ref().is_some_and(|s| {
                let here = s[(y * w + x) as usize];
                (x.max(2) - 2..=(x + 2).min(w - 1)).any(|i| {
                    (y.max(2) - 2..=(y + 2).min(h - 1)).any(|j| s[(j * w + i) as usize] != here)
                })
            })
        };
        // Pixels whose whole 3×3 neighbourhood sees a surface turned well towards the eye.
        let interior = |x: u32, y: u32| {
            !near_shadow_edge(x, y)
                && (x.max(1) - 1..=(x + 1).min(w - 1)).all(|i| {
                    (y.max(1) - 1..=(y + 1).min(h - 1)).all(|j| facing[(j * w + i) as usize] > 0.3)
                })
        };
        let mut errors: Vec<f64> = (0..h)
            .flat_map(|y| (0..w).map(move |x| (x, y)))
            .filter(|&(x, y)| interior(x, y))
            .map(|(x, y)| {
                let (a, b) = (image.pixel(x, y), reference.pixel(x, y));
                (a - b.clamp(DVec3::ZERO, DVec3::ONE)).abs().max_element() * 255.0
            })
            .collect();
        errors.sort_by(f64::total_cmp);
        let name = path.file_name().unwrap().to_string_lossy();
        assert!(
            errors.len() > 2000,
            "{name}: only {} interior pixels",
            errors.len()
        );
        let p99 = errors[errors.len() * 99 / 100];
        let worst = errors[errors.len() - 1];
        assert!(
            p99 <= 1.0 && worst <= 4.0,
            "{name}: 99th percentile {p99:.1}/255, worst {worst:.1}/255 from the exact reference"
        );
        count += 1;
    }
    assert!(count >= 8, "only {count} scenes in assets/scenes");
}

#[test]
fn vertex_colours_tint_ka_and_kd_in_every_mode() {
    // A quad facing the camera whose four vertices are orange, k_a = 0.5, k_d = 0.6, lit by
    // ambient only, then by a light straight down and no ambient: the colour tints k_a, then
    // k_d, in every mode.
    let quad = |colour: DVec3| {
        let mut mesh = Mesh::builtin(BuiltinMesh::Plane, 1);
        mesh.colors = Some(vec![colour.as_vec3(); mesh.positions.len()]);
        MeshSource::Shared(shade::scene::SharedMesh::new(mesh))
    };
    let mut s = plane_scene(
        vec![],
        material(0.5, 0.6, 0.0, 1.0),
        SpecularForm::Phong,
        ShadingMode::Phong,
    );
    s.objects[0].mesh = quad(DVec3::new(1.0, 0.5, 0.0));
    let ambient = Ambient {
        color: DVec3::ONE,
        intensity: 1.0,
    };
    let light = Light::directional(-DVec3::Y);
    for (what, ambient, lights) in [
        ("ambient: k_a", ambient, vec![]),
        ("a light: k_d", Ambient::default(), vec![light]),
    ] {
        s.ambient = ambient;
        s.lights = lights;
        for mode in ShadingMode::ALL {
            s.shading.mode = mode;
            // Held to 1/255 at the centre before: to the bound (0.6) now, on every pixel.
            let image = render(&s);
            assert_matched(&format!("{what}, {mode:?}"), &image, &s, 1.0, 5000);
        }
        // The tint is seen: the reference of white vertices is far from the image.
        let mut white = s.clone();
        white.objects[0].mesh = quad(DVec3::ONE);
        let f = against(&render(&s), &reference_of(&white));
        assert!(
            f.over > 6000,
            "{what}: the tint is not seen: {}",
            figures(&f)
        );
    }
}
