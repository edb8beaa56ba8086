//! Imported models are exposed so that they neither clip nor sink into the dark: with shade's
//! default light rig or with their own lights, at most 5 % of the covered pixels of each sample
//! model in `tests/data` clip (reach 255) in any channel, and the mean covered luminance stays
//! within 0.08..0.8 (sRGB-encoded, 0..1). See "Exposure" in `docs/models.md`.
//!
//! `cargo test --test exposure -- --nocapture` prints the table.

mod common;

use std::path::PathBuf;

use shade::import::{load_scene_with, ImportOptions};

/// The sample models of `tests/golden_models.rs`, with and without textures and lights.
const MODELS: &[&str] = &[
    "khronos-sample-assets/Box/glTF-Binary/Box.glb",
    "khronos-sample-assets/BoxInterleaved/glTF-Binary/BoxInterleaved.glb",
    "khronos-sample-assets/BoxVertexColors/glTF-Binary/BoxVertexColors.glb",
    "khronos-sample-assets/SimpleMeshes/glTF-Embedded/SimpleMeshes.gltf",
    "khronos-sample-assets/NegativeScaleTest/glTF-Binary/NegativeScaleTest.glb",
    "khronos-sample-assets/OrientationTest/glTF-Binary/OrientationTest.glb",
    "khronos-sample-assets/SimpleSparseAccessor/glTF-Embedded/SimpleSparseAccessor.gltf",
    "khronos-sample-assets/MeshPrimitiveModes/glTF-Embedded/MeshPrimitiveModes.gltf",
    "khronos-sample-assets/MetalRoughSpheresNoTextures/glTF-Binary/MetalRoughSpheresNoTextures.glb",
    "khronos-sample-assets/LightsPunctualLamp/glTF/LightsPunctualLamp.gltf",
    "khronos-sample-assets/BoxTextured/glTF/BoxTextured.gltf",
    "khronos-sample-assets/CesiumMilkTruck/glTF/CesiumMilkTruck.gltf",
    "khronos-sample-assets/Cube/glTF/Cube.gltf",
    "khronos-sample-assets/Suzanne/glTF/Suzanne.gltf",
    "khronos-sample-assets/TextureTransformTest/glTF/TextureTransformTest.gltf",
    "khronos-sample-assets/MultiUVTest/glTF/MultiUVTest.gltf",
    "bevy/assets/models/cubes/Cubes.glb",
    "common-3d-test-models/teapot.obj",
    "common-3d-test-models/stanford-bunny.obj",
    "three-d/examples/assets/suzanne.obj",
    "tinyobjloader/models/cube.obj",
    "PyWavefront/examples/data/box/box-T2F_N3F_V3F.obj",
];

/// Covered pixels that may reach 255 in some channel.
const MAX_CLIPPED: f64 = 0.05;
/// The mean covered luminance (of the encoded values, 0..1) must lie in this range.
const LUMINANCE: std::ops::RangeInclusive<f64> = 0.08..=0.8;

struct Exposure {
    clipped: f64,
    luminance: f64,
}

/// Clipping and mean luminance of the pixels that differ from the background.
fn exposure(image: &image::RgbaImage, background: [u8; 4]) -> Exposure {
    let (mut covered, mut clipped, mut sum) = (0usize, 0usize, 0.0);
    for p in image.pixels().filter(|p| p.0 != background) {
        covered += 1;
        clipped += usize::from(p.0[..3].contains(&255));
        let [r, g, b] = [p.0[0], p.0[1], p.0[2]].map(|c| f64::from(c) / 255.0);
        sum += 0.2126 * r + 0.7152 * g + 0.0722 * b;
    }
    assert!(covered > 500, "only {covered} covered pixels");
    Exposure {
        clipped: clipped as f64 / covered as f64,
        luminance: sum / covered as f64,
    }
}

#[test]
fn sample_models_neither_clip_nor_sink() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data");
    let options = ImportOptions::default().width(Some(256)).height(Some(192));
    let mut failures = Vec::new();
    println!("{:<40} {:>8} {:>10}", "model", "clipped", "luminance");
    for rel in MODELS {
        let scene = load_scene_with(&root.join(rel), &options).unwrap_or_else(|e| panic!("{e}"));
        let image = common::render(&scene);
        // The corner is background in every framing.
        let e = exposure(&image, image.get_pixel(0, 0).0);
        let name = rel.rsplit('/').next().unwrap_or(rel);
        println!(
            "{name:<40} {:>7.2}% {:>10.3}",
            100.0 * e.clipped,
            e.luminance
        );
        if e.clipped > MAX_CLIPPED || !LUMINANCE.contains(&e.luminance) {
            failures.push(format!(
                "{rel}: {:.2}% clipped, mean luminance {:.3}",
                100.0 * e.clipped,
                e.luminance
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
