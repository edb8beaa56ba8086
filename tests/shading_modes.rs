//! The three shading modes, hidden-surface removal and two-sided lighting, checked against the
//! f64 reference and against each other.

mod common;

use common::*;
use glam::{DVec3, Vec3Swizzles};
use shade::lighting::shade_clamped;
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

fn oracle(s: &Scene, p: DVec3, n: DVec3) -> DVec3 {
    shade_clamped(
        &shade::lighting::Model {
            ambient: &s.ambient,
            lights: &s.lights,
            material: &s.materials[0].1,
            form: s.shading.specular,
        },
        p,
        n,
        s.camera.eye,
    )
}

fn byte_delta(pixel: &image::Rgba<u8>, want: DVec3) -> f64 {
    (0..3)
        .map(|i| (f64::from(pixel[i]) - want[i] * 255.0).abs())
        .fold(0.0, f64::max)
}

#[test]
fn flat_evaluates_the_model_once_per_polygon_at_its_centroid() {
    for segments in [1, 2] {
        let s = small_plane(ShadingMode::Flat, segments);
        let image = render(&s);
        let mesh = Mesh::builtin(BuiltinMesh::Plane, segments);
        let centroids: Vec<DVec3> = mesh
            .polygons()
            .map(|p| shade::mesh::polygon_centroid(&mesh.positions, p) * 4.0)
            .collect();
        let mut distinct = std::collections::BTreeSet::new();
        for (x, y, px) in image.enumerate_pixels() {
            let hit = plane_hit(&s, x, y);
            // The polygon under the pixel: the quad whose centroid is nearest (a regular grid).
            let c = centroids
                .iter()
                .min_by(|a, b| {
                    (hit - **a)
                        .xz()
                        .length()
                        .total_cmp(&(hit - **b).xz().length())
                })
                .unwrap();
            let half = 4.0 / f64::from(segments);
            let inside = ((hit - *c).x.abs() < half - 0.1) && ((hit - *c).z.abs() < half - 0.1);
            if inside {
                let want = oracle(&s, *c, DVec3::Y);
                assert!(
                    byte_delta(px, want) <= 2.0,
                    "segments {segments} pixel {x},{y}: {px:?} vs {want}"
                );
            }
            distinct.insert(px.0);
        }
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
    let mesh = Mesh::builtin(BuiltinMesh::Plane, 1);
    let corners: Vec<DVec3> = mesh.positions.iter().map(|p| p.as_dvec3() * 4.0).collect();
    let colours: Vec<DVec3> = corners.iter().map(|p| oracle(&s, *p, DVec3::Y)).collect();
    let mut compared = 0;
    for (x, y, px) in image.enumerate_pixels() {
        let hit = plane_hit(&s, x, y).xz();
        for [a, b, c] in mesh.triangles() {
            let (pa, pb, pc) = (
                corners[a as usize].xz(),
                corners[b as usize].xz(),
                corners[c as usize].xz(),
            );
            let area = (pb - pa).perp_dot(pc - pa);
            let wa = (pb - hit).perp_dot(pc - hit) / area;
            let wb = (pc - hit).perp_dot(pa - hit) / area;
            let wc = 1.0 - wa - wb;
            // Away from the shared diagonal, where either triangle may own the pixel.
            if wa > 0.01 && wb > 0.01 && wc > 0.01 {
                let want =
                    colours[a as usize] * wa + colours[b as usize] * wb + colours[c as usize] * wc;
                assert!(
                    byte_delta(px, want) <= 2.0,
                    "pixel {x},{y}: {px:?} vs {want}"
                );
                compared += 1;
            }
        }
    }
    assert!(compared > 5000, "{compared}");
    // Per-pixel evaluation gives a different picture (the highlight inside the quad).
    let phong = render(&small_plane(ShadingMode::Phong, 1));
    let differing = phong
        .pixels()
        .zip(image.pixels())
        .filter(|(a, b)| {
            byte_delta(
                a,
                DVec3::from_array([0, 1, 2].map(|i| f64::from(b[i]) / 255.0)),
            ) > 8.0
        })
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
    // The centre pixel shows the nearer, green sphere.
    let c = a.get_pixel(60, 45);
    assert_eq!((c[0], c[1]), (0, 204), "{c:?}");
    assert!(
        a.pixels().any(|p| p[0] == 204),
        "the red sphere is hidden completely"
    );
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
    for mode in ShadingMode::ALL {
        s.shading.mode = mode;
        let image = render(&s);
        let centre = image.get_pixel(48, 36);
        // Ambient alone would give 0.03 · 255 ≈ 8.
        assert!(centre[0] > 40, "{mode:?}: underside not lit: {centre:?}");
    }
    // A light above does not shine through: only ambient (0.1 · 0.3) remains.
    s.lights = vec![point(
        DVec3::new(0.5, 1.5, 0.2),
        DVec3::ONE,
        [1.0, 0.0, 0.0],
    )];
    for mode in ShadingMode::ALL {
        s.shading.mode = mode;
        let image = render(&s);
        for p in image.pixels() {
            assert!(byte_delta(p, DVec3::splat(0.03)) <= 2.0, "{mode:?}: {p:?}");
        }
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
    s.objects[0].transform.scale = DVec3::new(-1.0, 1.0, 1.0);
    let mirrored = render(&s);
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
            render(&s)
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
    // A quad facing the camera whose four vertices are orange, k_a = 0.5, k_d = 0.6: ambient
    // only, I = I_a · k_a · colour; under a light straight down and no ambient,
    // I = I_p · k_d · colour (L·N = 1).
    let orange = DVec3::new(1.0, 0.5, 0.0);
    let mut mesh = Mesh::builtin(BuiltinMesh::Plane, 1);
    mesh.colors = Some(vec![orange.as_vec3(); mesh.positions.len()]);
    let mut s = plane_scene(
        vec![],
        material(0.5, 0.6, 0.0, 1.0),
        SpecularForm::Phong,
        ShadingMode::Phong,
    );
    s.objects[0].mesh = MeshSource::Shared(shade::scene::SharedMesh::new(mesh));
    let ambient = Ambient {
        color: DVec3::ONE,
        intensity: 1.0,
    };
    let light = Light::directional(-DVec3::Y);
    for (what, ambient, lights, k) in [
        ("ambient: k_a", ambient, vec![], 0.5),
        ("a light: k_d", Ambient::default(), vec![light], 0.6),
    ] {
        s.ambient = ambient;
        s.lights = lights;
        let want = (orange * k * 255.0).to_array();
        for mode in ShadingMode::ALL {
            s.shading.mode = mode;
            let image = render(&s);
            let c = image.get_pixel(48, 36);
            let delta = (0..3)
                .map(|i| (f64::from(c[i]) - want[i]).abs())
                .fold(0.0, f64::max);
            assert!(delta <= 1.0, "{what}, {mode:?}: {c:?}, want {want:?}");
        }
    }
}
