//! Model files as whole scenes (`shade::import::load_scene`): every copied asset in `tests/data`
//! renders or fails with a clean error as `tests/data/expected-failures.txt` says; hostile files
//! (truncated, corrupt, cyclic, overflowing, enormous, deeply nested) fail quickly without a
//! panic (`models/hostile.rs`); and the documented mappings of transforms, normals, materials,
//! lights and cameras (`models/mapping.rs`, see `docs/models.md`).
//!
//! `SHADE_MODELS_REPORT=FILE cargo test --release --test models` writes every asset's outcome
//! to FILE (tab-separated), to help review the expected-failure lists.

mod common;
#[path = "models/hostile.rs"]
mod hostile;
#[path = "models/mapping.rs"]
mod mapping;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use common::{base64, model_files, temp_dir};
use glam::{DVec3, Vec3};
use shade::import::{load_file, load_scene, load_scene_with, ImportError, ImportOptions, Limits};
use shade::scene::{Light, MeshSource, Scene};

fn data() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data")
}

fn asset(rel: &str) -> PathBuf {
    data().join(rel)
}

/// `path<TAB>text` lines of a list in tests/data ('#' starts a comment line).
fn read_list(name: &str) -> BTreeMap<String, String> {
    let text = std::fs::read_to_string(data().join(name)).unwrap();
    let mut out = BTreeMap::new();
    for (n, line) in text.lines().enumerate() {
        if line.trim().is_empty() || line.starts_with('#') {
            continue;
        }
        let (path, text) = line
            .split_once('\t')
            .unwrap_or_else(|| panic!("{name}:{}: expected PATH<TAB>TEXT", n + 1));
        assert!(
            out.insert(path.to_string(), text.trim().to_string())
                .is_none(),
            "{name}:{}: {path} listed twice",
            n + 1
        );
    }
    out
}

/// The glTF-Validator's verdict on a file of its suite: its number of errors.
fn validator_errors(file: &Path) -> Option<u64> {
    let report = std::fs::read_to_string(format!("{}.report.json", file.display())).ok()?;
    let v: serde_json::Value = serde_json::from_str(&report).unwrap();
    v["issues"]["numErrors"].as_u64()
}

fn small() -> ImportOptions {
    ImportOptions::default().width(Some(96)).height(Some(72))
}

/// Whether some polygon of the scene has an area (a model of only degenerate triangles, as some
/// validator files are, renders as an empty image).
fn has_area(scene: &Scene) -> bool {
    scene.objects.iter().any(|o| {
        let MeshSource::Shared(m) = &o.mesh else {
            return true;
        };
        o.transform.scale.abs().min_element() > 0.0
            && m.0
                .polygons()
                .any(|p| shade::mesh::face_normal(&m.0.positions, p).is_some())
    })
}

#[test]
fn every_asset_renders_or_fails_as_listed() {
    let failures = read_list("expected-failures.txt");
    let tolerated = read_list("tolerated-invalid.txt");
    let mut files = Vec::new();
    model_files(&data(), &mut files);
    assert!(files.len() > 300, "only {} model files found", files.len());
    let gpu = common::gpu();
    let mut problems = Vec::new();
    let mut report = String::new();
    let (mut rendered, mut failed) = (0, 0);
    let mut seen = std::collections::BTreeSet::new();
    let start = Instant::now();
    for file in &files {
        let rel = file.strip_prefix(data()).unwrap().display().to_string();
        seen.insert(rel.clone());
        let t = Instant::now();
        let result = load_scene_with(file, &small());
        if t.elapsed() > Duration::from_secs(10) {
            problems.push(format!("{rel}: took {:?}", t.elapsed()));
        }
        let verdict = validator_errors(file);
        match (&result, failures.get(&rel)) {
            (Err(e), Some(fragment)) => {
                failed += 1;
                let message = e.to_string();
                if !message.starts_with(&file.display().to_string()) {
                    problems.push(format!(
                        "{rel}: the error does not start with the path: {message}"
                    ));
                }
                if !message.contains(fragment.as_str()) {
                    problems.push(format!(
                        "{rel}: expected an error with {fragment:?}, got: {message}"
                    ));
                }
                if matches!(e, ImportError::Panicked { .. }) {
                    problems.push(format!("{rel}: a reader panicked: {message}"));
                }
            }
            (Err(e), None) => problems.push(format!("{rel}: unexpected failure: {e}")),
            (Ok(_), Some(fragment)) => problems.push(format!(
                "{rel}: loaded, but expected to fail with {fragment:?}"
            )),
            (Ok(scene), None) => {
                let mut scene = scene.clone();
                scene.image.background = DVec3::splat(0.25);
                match shade::render_image(&gpu.device, &gpu.queue, &scene) {
                    Err(e) => problems.push(format!("{rel}: render failed: {e}")),
                    Ok(image) => {
                        rendered += 1;
                        let bg = image.get_pixel(0, 0).0;
                        let drawn = image.pixels().filter(|p| p.0 != bg).count();
                        if drawn == 0 && has_area(&scene) {
                            problems.push(format!("{rel}: rendered, but nothing is visible"));
                        }
                    }
                }
                match (verdict, tolerated.contains_key(&rel)) {
                    (Some(n), false) if n > 0 => problems.push(format!(
                        "{rel}: the glTF-Validator reports {n} errors but it rendered; list it in \
                         tolerated-invalid.txt with the reason, or refuse it"
                    )),
                    (Some(0) | None, true) => {
                        problems.push(format!("{rel}: listed as tolerated but not invalid"))
                    }
                    _ => {}
                }
            }
        }
        if result.is_err() && tolerated.contains_key(&rel) {
            problems.push(format!("{rel}: listed as tolerated but fails"));
        }
        report += &format!(
            "{rel}\t{}\t{}\n",
            verdict.map_or("-".to_string(), |n| n.to_string()),
            match &result {
                Ok(s) => format!("OK {} objects {} lights", s.objects.len(), s.lights.len()),
                Err(e) => format!("ERR {e}"),
            }
        );
    }
    for rel in failures.keys().chain(tolerated.keys()) {
        if !seen.contains(rel) {
            problems.push(format!("{rel}: listed, but no such model file"));
        }
    }
    if let Ok(out) = std::env::var("SHADE_MODELS_REPORT") {
        std::fs::write(out, report).unwrap();
    }
    eprintln!(
        "{} model files: {rendered} rendered, {failed} failed as expected, in {:?}",
        files.len(),
        start.elapsed()
    );
    assert!(
        problems.is_empty(),
        "{} problems:\n{}",
        problems.len(),
        problems.join("\n")
    );
    assert!(
        rendered >= 80 && failed >= 200,
        "{rendered} rendered, {failed} failed"
    );
}

// ---------------------------------------------------------------------------------------------
// Helpers of the hostile and mapping tests: documents written to a temporary folder.

/// A valid glTF document: one triangle (0,0,0) (1,0,0) (0,1,0) with indices 0 1 2, in one node.
fn triangle() -> serde_json::Value {
    let mut bytes: Vec<u8> = [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]
        .iter()
        .flat_map(|f| f.to_le_bytes())
        .collect();
    bytes.extend([0u16, 1, 2, 0].iter().flat_map(|i| i.to_le_bytes()));
    serde_json::json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
             "min": [0, 0, 0], "max": [1, 1, 0]},
            {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}
        ],
        "bufferViews": [
            {"buffer": 0, "byteLength": 36},
            {"buffer": 0, "byteOffset": 36, "byteLength": 6}
        ],
        "buffers": [{"byteLength": 44,
                     "uri": format!("data:application/octet-stream;base64,{}", base64(&bytes))}]
    })
}

fn write(dir: &Path, name: &str, contents: impl AsRef<[u8]>) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, contents).unwrap();
    p
}

/// Loads `doc` (changed by `edit`) and returns the error, asserting it names the file, contains
/// `fragment`, is not a caught panic and came quickly.
fn refused(dir: &Path, name: &str, doc: &serde_json::Value, fragment: &str) -> ImportError {
    let path = write(dir, name, serde_json::to_vec(doc).unwrap());
    let t = Instant::now();
    let err = load_scene(&path).expect_err(name);
    assert!(
        t.elapsed() < Duration::from_secs(5),
        "{name}: {:?}",
        t.elapsed()
    );
    let message = err.to_string();
    assert!(message.contains(name), "{message}");
    assert!(
        message.contains(fragment),
        "{name}: expected {fragment:?} in: {message}"
    );
    assert!(!matches!(err, ImportError::Panicked { .. }), "{message}");
    err
}
