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
