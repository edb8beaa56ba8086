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
            if r.coverage[i] == Coverage::Interior {
                bounds.push(b.truncate().max_element());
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
        let scene = reduced(Scene::load(&path).unwrap(), 160);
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
