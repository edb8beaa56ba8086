//! `shade verify` is sound on the model files of `tests/data`: each one that loads (every
//! `.gltf`, `.glb` and `.obj` not listed in `tests/data/expected-failures.txt`), at its import
//! size, passes against the f64 reference on this machine's GPU, or is a known failure below
//! (which must still fail, so the list stays true).
//!
//! By default the test verifies every model that has ever failed verify (the sliver triangles,
//! seams and folds of `docs/verify.md`) and a deterministic spread of the rest: every
//! [`STRIDE`]th file in sorted order. `SHADE_VERIFY_MODELS=all` verifies every file (about
//! 100; several minutes on lavapipe); `SHADE_VERIFY_MODELS=TEXT` those whose path contains
//! TEXT. A failure names the file and gives the verdict's sentence.

mod common;

use std::path::PathBuf;

use common::model_files;
use std::time::Instant;

use shade::verify::{verify, VerifyOptions};

/// Every `STRIDE`th verifiable file (sorted by path) joins the default set.
const STRIDE: usize = 8;

/// Models verify has failed on (paths relative to `tests/data`): always in the default set.
const EVER_FAILED: &[&str] = &[
    // A sliver 0.0005 px tall extrapolated to the pixel centre: its depth falls behind the
    // far side of the head, which shows through (coverage.rs, `edge_owners`).
    "three-d/examples/assets/suzanne.obj",
    // A tiny folded triangle in front, 0.0006 px from the centre, seen by no neighbour ray.
    "common-3d-test-models/stanford-bunny.obj",
    // A seam (positions shared, vertex indices not) 0.0004 px from an interior pixel's centre;
    // and a silhouette fold that leaves the centre to the background.
    "common-3d-test-models/teapot.obj",
    // A joined neighbour owning the centre with its own texture derivatives (another LOD).
    "khronos-sample-assets/CesiumMilkTruck/glTF/CesiumMilkTruck.gltf",
    "khronos-sample-assets/LightsPunctualLamp/glTF/LightsPunctualLamp.gltf",
    // On GL: a background pixel 0.0004 px from a pole triangle of 10^-5 px², whose f32 plane
    // extrapolates to no particular value (coverage.rs, `min_height`).
    "khronos-sample-assets/MetalRoughSpheresNoTextures/glTF-Binary/MetalRoughSpheresNoTextures.glb",
    "khronos-sample-assets/Box With Spaces/glTF/Box With Spaces.gltf",
    "tinyobjloader/models/issue-295-trianguation-failure.obj",
];

/// Models verify still fails on, with the reason (`docs/verify.md`, "Models, and what made them
/// pass"): none now. Each listed must still fail: remove it here when it passes.
const KNOWN_FAILURES: &[(&str, &str)] = &[];

fn data() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data")
}

/// The paths (relative to `tests/data`) that must fail to load.
fn expected_load_failures() -> Vec<String> {
    let text = std::fs::read_to_string(data().join("expected-failures.txt")).unwrap();
    text.lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with('#'))
        .map(|l| l.split('\t').next().unwrap_or(l).to_string())
        .collect()
}

/// Every model file that loads, relative to `tests/data`, sorted.
fn verifiable() -> Vec<String> {
    let skip = expected_load_failures();
    let mut files = Vec::new();
    model_files(&data(), &mut files);
    files
        .iter()
        .map(|f| f.strip_prefix(data()).unwrap().display().to_string())
        .filter(|rel| !skip.contains(rel))
        .collect()
}

/// The files this run verifies: `SHADE_VERIFY_MODELS` as the module says.
fn selected(all: &[String]) -> Vec<String> {
    match std::env::var("SHADE_VERIFY_MODELS").ok().as_deref() {
        Some("all") => all.to_vec(),
        Some(text) if !text.is_empty() => {
            all.iter().filter(|f| f.contains(text)).cloned().collect()
        }
        _ => all
            .iter()
            .enumerate()
            .filter(|(i, f)| i % STRIDE == 0 || EVER_FAILED.contains(&f.as_str()))
            .map(|(_, f)| f.clone())
            .collect(),
    }
}

#[test]
fn the_lists_name_verifiable_files() {
    let all = verifiable();
    assert!(all.len() > 80, "only {} verifiable model files", all.len());
    for f in EVER_FAILED
        .iter()
        .chain(KNOWN_FAILURES.iter().map(|(f, _)| f))
    {
        assert!(
            all.iter().any(|a| a == f),
            "{f} is not a verifiable model file of tests/data"
        );
    }
}

#[test]
fn verify_passes_on_the_models() {
    let all = verifiable();
    let files = selected(&all);
    let gpu = common::gpu();
    let mut problems = Vec::new();
    let start = Instant::now();
    for rel in &files {
        let t = Instant::now();
        let scene = shade::import::load_scene(&data().join(rel))
            .unwrap_or_else(|e| panic!("{rel}: cannot load: {e}"));
        let verdict = verify(&gpu.device, &gpu.queue, &scene, &VerifyOptions::default())
            .unwrap_or_else(|e| panic!("{rel}: cannot verify: {e}"));
        eprintln!(
            "{rel}: {} ({:.1} s)",
            if verdict.passed { "passed" } else { "FAILED" },
            t.elapsed().as_secs_f64()
        );
        let known = KNOWN_FAILURES.iter().find(|(f, _)| f == rel);
        match (verdict.passed, known) {
            (false, None) => problems.push(format!("{rel}: {}", verdict.sentence)),
            (true, Some(_)) => problems.push(format!(
                "{rel}: now passes; remove it from KNOWN_FAILURES (and docs/verify.md)"
            )),
            (false, Some((_, why))) => eprintln!("  known failure ({why}): {}", verdict.sentence),
            (true, None) => {}
        }
    }
    eprintln!(
        "{} of {} model files verified in {:.0} s",
        files.len(),
        all.len(),
        start.elapsed().as_secs_f64()
    );
    assert!(
        problems.is_empty(),
        "verify is not sound on {} model file(s):\n{}",
        problems.len(),
        problems.join("\n")
    );
}
