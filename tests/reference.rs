//! The f64 reference renderer (`shade::reference`) against the GPU: every pixel of every shipped
//! scene within its derived bound, or matching one of the surfaces at an edge; and the bound
//! shown to be sharp (a planted wrong material or a 2-level shift fails it).

mod common;

use glam::DVec4;
use shade::reference::{self, Coverage, Reference};
use shade::scene::Scene;

/// How a GPU image compares with a reference.
#[derive(Debug, Default)]
struct Outcome {
    failures: usize,
    worst: f64,
    worst_at: (u32, u32),
    /// Typical (median) and largest composite bound over Interior pixels, in levels.
    median_bound: f64,
    max_bound: f64,
    edges: usize,
}

fn within(gpu: DVec4, value: DVec4, bound: DVec4) -> bool {
    (gpu - value).abs().cmple(bound).all()
}

fn compare(image: &image::RgbaImage, r: &Reference, shift: f64) -> Outcome {
    let mut out = Outcome::default();
    let mut bounds = Vec::new();
    for y in 0..r.height {
        for x in 0..r.width {
            let i = (y * r.width + x) as usize;
            let p = image.get_pixel(x, y).0;
            let gpu = DVec4::new(
                f64::from(p[0]),
                f64::from(p[1]),
                f64::from(p[2]),
                f64::from(p[3]),
            ) + DVec4::new(shift, shift, shift, 0.0);
            let (v, b) = (r.composite.value[i], r.composite.bound[i]);
            let mut ok = within(gpu, v, b);
            if r.coverage[i] == Coverage::Edge {
                out.edges += 1;
                ok |= r.composite.alternatives[i]
                    .iter()
                    .any(|(v, b)| within(gpu, *v, *b));
            }
            if r.coverage[i] == Coverage::Interior && r.hits[i].is_some() {
                bounds.push(b.truncate().max_element());
                if b.truncate().max_element() > 20.0 && std::env::var("SHADE_REF_WIDE").is_ok() {
                    eprintln!(
                        "wide bound at ({x},{y}): {b} value {v} gpu {gpu} hit {:?}",
                        r.hits[i]
                    );
                }
            }
            if !ok {
                out.failures += 1;
                let excess = ((gpu - v).abs() - b).max_element();
                if excess > out.worst {
                    out.worst = excess;
                    out.worst_at = (x, y);
                }
            }
        }
    }
    bounds.sort_by(f64::total_cmp);
    out.median_bound = bounds.get(bounds.len() / 2).copied().unwrap_or(0.0);
    out.max_bound = bounds.last().copied().unwrap_or(0.0);
    out
}

fn scene_files() -> Vec<std::path::PathBuf> {
    let mut files: Vec<_> =
        std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/scenes"))
            .unwrap()
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|e| e == "toml"))
            .collect();
    files.sort();
    files
}

/// The scene at a reduced size (the reference is the slow side).
fn reduced(mut scene: Scene, width: u32) -> Scene {
    let aspect = f64::from(scene.image.height) / f64::from(scene.image.width);
    scene.image.width = width;
    scene.image.height = ((f64::from(width) * aspect).round() as u32).max(1);
    scene
}

fn check(name: &str, scene: &Scene) -> Outcome {
    let t = std::time::Instant::now();
    let r = reference::render(scene, &[]).unwrap_or_else(|e| panic!("{name}: {e}"));
    let ms = t.elapsed().as_secs_f64() * 1e3;
    let image = common::render(scene);
    let o = compare(&image, &r, 0.0);
    eprintln!(
        "{name}: {}×{} {ms:.0} ms, {} failures (worst +{:.2} at {:?}), bound median {:.2} max {:.2}, {} edge pixels",
        r.width, r.height, o.failures, o.worst, o.worst_at, o.median_bound, o.max_bound, o.edges
    );
    o
}

#[test]
fn every_shipped_scene_is_within_its_bound() {
    let mut failed = Vec::new();
    for path in scene_files() {
        let width = std::env::var("SHADE_REF_WIDTH").map_or(160, |w| w.parse().unwrap_or(160));
        let scene = reduced(Scene::load(&path).unwrap(), width);
        let name = path.file_stem().unwrap().to_string_lossy().to_string();
        if name.contains("shadows") {
            // Shadow-mapped lights are judged by the fraction of wrongly shadowed pixels.
            continue;
        }
        let o = check(&name, &scene);
        if o.failures > 0 {
            failed.push(format!(
                "{name}: {} (worst +{:.2} at {:?})",
                o.failures, o.worst, o.worst_at
            ));
        }
    }
    assert!(failed.is_empty(), "{failed:#?}");
}

/// Prints the failing pixels of the scene named by `SHADE_REF_SCENE` (a debugging aid).
#[test]
#[ignore = "a debugging aid"]
fn print_failures() {
    let Ok(name) = std::env::var("SHADE_REF_SCENE") else {
        return;
    };
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("assets/scenes/{name}.toml"));
    let mut scene = reduced(Scene::load(&path).unwrap(), 160);
    if std::env::var("SHADE_REF_LINEAR").is_ok() {
        scene.image.encoding = shade::scene::Encoding::Linear;
    }
    let r = reference::render(&scene, &[]).unwrap();
    let image = common::render(&scene);
    let mut shown = 0;
    for y in 0..r.height {
        for x in 0..r.width {
            let i = (y * r.width + x) as usize;
            let p = image.get_pixel(x, y).0;
            let gpu = DVec4::new(
                f64::from(p[0]),
                f64::from(p[1]),
                f64::from(p[2]),
                f64::from(p[3]),
            );
            let (v, b) = (r.composite.value[i], r.composite.bound[i]);
            let alt = r.composite.alternatives[i]
                .iter()
                .any(|(v, b)| within(gpu, *v, *b));
            if !within(gpu, v, b) && !alt && shown < 20 {
                shown += 1;
                eprintln!(
                    "({x},{y}) gpu {gpu} ref {v} bound {b} {:?} hit {:?} alts {:?}",
                    r.coverage[i], r.hits[i], r.composite.alternatives[i]
                );
            }
        }
    }
}

/// Prints the reference and GPU around pixel `SHADE_REF_AT=x,y` of `SHADE_REF_SCENE`.
#[test]
#[ignore = "a debugging aid"]
fn print_around() {
    let (Ok(name), Ok(at)) = (
        std::env::var("SHADE_REF_SCENE"),
        std::env::var("SHADE_REF_AT"),
    ) else {
        return;
    };
    let xy: Vec<u32> = at.split(',').map(|v| v.parse().unwrap()).collect();
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("assets/scenes/{name}.toml"));
    let scene = reduced(Scene::load(&path).unwrap(), 160);
    let r = reference::render(&scene, &[]).unwrap();
    let image = common::render(&scene);
    for y in xy[1] - 1..=xy[1] + 1 {
        for x in xy[0] - 1..=xy[0] + 1 {
            let i = (y * r.width + x) as usize;
            eprintln!(
                "({x},{y}) gpu {:?} ref {:.1} {:?} {:?}",
                image.get_pixel(x, y).0,
                r.composite.value[i].x,
                r.coverage[i],
                r.hits[i].map(|h| (h.object, h.polygon, h.triangle))
            );
        }
    }
}

fn model(path: &str) -> Scene {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(path);
    reduced(
        shade::import::load_scene(&path).unwrap_or_else(|e| panic!("{e}")),
        160,
    )
}

#[test]
fn models_and_variants_are_within_their_bounds() {
    let mut cases: Vec<(String, Scene)> = vec![
        (
            "cornell_box.obj".into(),
            model("tests/data/tinyobjloader/models/cornell_box.obj"),
        ),
        (
            "Suzanne.gltf".into(),
            model("tests/data/khronos-sample-assets/Suzanne/glTF/Suzanne.gltf"),
        ),
        (
            "BoxTextured.gltf".into(),
            model("tests/data/khronos-sample-assets/BoxTextured/glTF/BoxTextured.gltf"),
        ),
    ];
    let demo = |f: &dyn Fn(&mut Scene)| {
        let mut s = reduced(Scene::demo(), 160);
        f(&mut s);
        s
    };
    cases.push((
        "demo, Gouraud, screen interpolation".into(),
        demo(&|s| {
            s.shading.mode = shade::scene::ShadingMode::Gouraud;
            s.shading.interpolation = shade::scene::Interpolation::Screen;
        }),
    ));
    cases.push((
        "demo, flat, linear encoding".into(),
        demo(&|s| {
            s.shading.mode = shade::scene::ShadingMode::Flat;
            s.image.encoding = shade::scene::Encoding::Linear;
        }),
    ));
    cases.push((
        "demo, Reinhard, Blinn-Phong".into(),
        demo(&|s| {
            s.image.tone_map = shade::scene::ToneMap::Reinhard;
            s.shading.specular = shade::scene::SpecularForm::BlinnPhong;
        }),
    ));
    let mut failed = Vec::new();
    for (name, scene) in &cases {
        let o = check(name, scene);
        if o.failures > 0 {
            failed.push(format!(
                "{name}: {} (worst +{:.2} at {:?})",
                o.failures, o.worst, o.worst_at
            ));
        }
    }
    assert!(failed.is_empty(), "{failed:#?}");
}

#[test]
fn a_planted_error_fails_the_comparison() {
    let scene = reduced(Scene::demo(), 160);
    let r = reference::render(&scene, &[]).unwrap();
    let image = common::render(&scene);
    assert_eq!(compare(&image, &r, 0.0).failures, 0);
    // A shift of 2 levels everywhere.
    let shifted = compare(&image, &r, 2.0);
    let surface = r.hits.iter().filter(|h| h.is_some()).count();
    eprintln!(
        "2-level shift: {} of {} pixels fail",
        shifted.failures,
        r.hits.len()
    );
    assert!(shifted.failures > surface / 2, "{}", shifted.failures);
    // A wrong material: k_d 5 % too high on every material.
    let mut wrong = scene.clone();
    for (_, m) in &mut wrong.materials {
        m.kd *= 1.05;
    }
    let rw = reference::render(&wrong, &[]).unwrap();
    let o = compare(&image, &rw, 0.0);
    eprintln!("k_d × 1.05: {} of {} pixels fail", o.failures, r.hits.len());
    assert!(o.failures > surface / 4, "{}", o.failures);
}

#[test]
fn the_terms_add_up_to_the_composite() {
    use shade::lighting::Term;
    let scene = reduced(Scene::demo(), 96);
    let terms = Term::of_scene(&scene);
    let r = reference::render(&scene, &terms).unwrap();
    assert_eq!(r.terms.len(), terms.len() - 1);
    let mut checked = 0;
    for i in 0..r.hits.len() {
        if r.hits[i].is_none() {
            assert!(r
                .terms
                .iter()
                .all(|(_, p)| p.value[i].truncate() == glam::DVec3::ZERO));
            continue;
        }
        let sum: glam::DVec3 = r
            .terms
            .iter()
            .filter(|(t, _)| !matches!(t, Term::Shadow(_)))
            .map(|(_, p)| p.value[i].truncate())
            .sum();
        let c = shade::lighting::tone_map(sum, scene.image.tone_map);
        for k in 0..3 {
            let level = reference::encode_level(c[k], scene.image.encoding);
            assert!(
                (level - r.composite.value[i][k]).abs() < 1e-6,
                "pixel {i}: {level} vs {}",
                r.composite.value[i]
            );
        }
        assert!(r
            .terms
            .iter()
            .all(|(_, p)| p.bound[i].is_finite() && p.bound[i].min_element() >= 0.0));
        checked += 1;
    }
    assert!(checked > 1000, "{checked}");
}

#[test]
fn huge_exponents_pass_and_hostile_input_stays_finite() {
    let max_bound = |n: f64| {
        let mut scene = reduced(Scene::demo(), 96);
        for (_, m) in &mut scene.materials {
            m.ks = glam::DVec3::splat(1.0);
            m.n = n;
        }
        let r = reference::render(&scene, &[shade::lighting::Term::Specular(0)]).unwrap();
        let spec = &r.terms[0].1;
        let worst = (0..r.hits.len())
            .filter(|&i| r.coverage[i] == Coverage::Interior)
            .map(|i| spec.bound[i].truncate().max_element())
            .fold(0.0, f64::max);
        assert!(
            r.composite
                .value
                .iter()
                .chain(&r.composite.bound)
                .all(|v| v.is_finite()),
            "n = {n}"
        );
        (worst, r)
    };
    let (_, r) = max_bound(1e4);
    let image = common::render(&reduced(
        {
            let mut s = Scene::demo();
            for (_, m) in &mut s.materials {
                m.ks = glam::DVec3::splat(1.0);
                m.n = 1e4;
            }
            s
        },
        96,
    ));
    assert_eq!(
        compare(&image, &r, 0.0).failures,
        0,
        "n = 10^4 against the GPU"
    );
    for n in [0.0, 1e30, f64::MAX] {
        let _ = max_bound(n);
    }
    // A degenerate mesh: a zero-area triangle, a polygon with repeated vertices, zero normals; a
    // light on the surface.
    let mesh = shade::mesh::Mesh::new(
        vec![
            glam::Vec3::new(-1.0, 0.0, -1.0),
            glam::Vec3::new(1.0, 0.0, -1.0),
            glam::Vec3::new(1.0, 0.0, 1.0),
            glam::Vec3::new(2.0, 0.0, 2.0),
            glam::Vec3::new(3.0, 0.0, 3.0),
        ],
        [vec![0u32, 1, 2], vec![2, 3, 4], vec![0, 0, 1]],
    );
    let mut scene = reduced(Scene::demo(), 64);
    scene
        .objects
        .push(shade::scene::Object::new(shade::scene::MeshSource::Shared(
            shade::scene::SharedMesh::new(mesh),
        )));
    if let Some(light) = scene.lights.first_mut() {
        light.kind = shade::scene::LightKind::Point {
            position: glam::DVec3::new(0.0, 0.0, 0.0),
            attenuation: shade::scene::Attenuation::default(),
        };
    }
    let r = reference::render(&scene, &shade::lighting::Term::of_scene(&scene)).unwrap();
    assert!(r
        .composite
        .value
        .iter()
        .chain(&r.composite.bound)
        .all(|v| v.is_finite()));
    assert!(r
        .terms
        .iter()
        .all(|(_, p)| p.value.iter().chain(&p.bound).all(|v| v.is_finite())));
}

#[test]
fn shadowed_lights_are_judged_by_their_wrongly_shadowed_fraction() {
    // The GPU's shadow maps against exact shadow rays: report the fraction of pixels off their
    // bound (the judge is `shade report`'s measured limit, applied by verify).
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/demo-shadows.toml");
    let scene = reduced(Scene::load(&path).unwrap(), 160);
    let r = reference::render(
        &scene,
        &[
            shade::lighting::Term::Shadow(0),
            shade::lighting::Term::Shadow(1),
        ],
    )
    .unwrap();
    let image = common::render(&scene);
    let o = compare(&image, &r, 0.0);
    let shadowed = r
        .visible
        .iter()
        .zip(&r.hits)
        .filter(|(v, h)| h.is_some() && **v != 0b11)
        .count();
    eprintln!(
        "demo-shadows: {} of {} pixels off their bound ({:.2} %), {shadowed} pixels shadowed from a light",
        o.failures,
        r.hits.len(),
        100.0 * o.failures as f64 / r.hits.len() as f64
    );
    assert!(shadowed > 500, "{shadowed}");
    // The visibility term is the visible bit.
    for (i, v) in r.visible.iter().enumerate() {
        assert_eq!(
            r.terms[0].1.value[i].x > 0.0,
            r.hits[i].is_some() && *v & 1 == 1,
            "pixel {i}"
        );
    }
    assert!(o.failures < shadowed, "{} {shadowed}", o.failures);
}

/// Prints the reference's speed: ms per megapixel and per 100 k triangles.
#[test]
fn speed() {
    let time = |scene: &Scene| {
        let t = std::time::Instant::now();
        let r = reference::render(scene, &[]).unwrap();
        assert_eq!(r.hits.len() as u32, scene.image.width * scene.image.height);
        t.elapsed().as_secs_f64() * 1e3
    };
    let demo = reduced(Scene::demo(), 320);
    let mp = f64::from(demo.image.width * demo.image.height) / 1e6;
    let ms = time(&demo);
    eprintln!("demo (Phong, 2 lights): {:.0} ms per megapixel", ms / mp);
    // A sphere of ~200 k triangles filling part of a small image: the cost per triangle.
    let mut dense = reduced(Scene::demo(), 64);
    dense.objects.truncate(1);
    dense.objects[0].mesh = shade::scene::MeshSource::Builtin {
        shape: shade::scene::BuiltinMesh::Sphere,
        segments: 320,
    };
    let tris = shade::mesh::Mesh::builtin(shade::scene::BuiltinMesh::Sphere, 320).triangle_count();
    let small = {
        let mut s = dense.clone();
        s.image.width = 1;
        s.image.height = 1;
        s
    };
    let build = time(&small);
    eprintln!(
        "{tris} triangles: {:.0} ms per 100 k triangles (loading, BVH)",
        build / (tris as f64 / 1e5)
    );
}
