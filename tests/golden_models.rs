//! Golden images of imported models (`shade::import::load_scene`), each as the importer frames
//! and lights it, at 256 × 192: references in `tests/golden/models/`, failures written to
//! `tests/output/models/` (git-ignored). Create or update the references with
//! `SHADE_BLESS=1 cargo test --release --test golden_models` (or `SHADE_BLESS=name1,name2`).

mod common;

use std::path::PathBuf;

use shade::golden::{Checker, Tolerance};
use shade::import::{load_scene_with, ImportOptions};
use shade::scene::ShadingMode;
use shade::Scene;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn checker() -> Checker {
    Checker::new(root().join("tests/golden/models"))
        .output(root().join("tests/output/models"))
        .tolerance(Tolerance::DEFAULT)
        .adapter_info(common::gpu().describe())
}

fn model(rel: &str) -> Scene {
    let options = ImportOptions::default().width(Some(256)).height(Some(192));
    load_scene_with(&root().join("tests/data").join(rel), &options)
        .unwrap_or_else(|e| panic!("{e}"))
}

fn in_mode(mut scene: Scene, mode: ShadingMode) -> Scene {
    scene.shading.mode = mode;
    scene
}

fn check(name: &str, scene: &Scene) {
    shade::assert_golden!(checker(), name, common::render(scene));
}

#[test]
fn khronos_sample_models() {
    for (name, rel) in [
        ("box", "khronos-sample-assets/Box/glTF-Binary/Box.glb"),
        ("box-interleaved", "khronos-sample-assets/BoxInterleaved/glTF-Binary/BoxInterleaved.glb"),
        ("box-vertex-colors", "khronos-sample-assets/BoxVertexColors/glTF-Binary/BoxVertexColors.glb"),
        ("simple-meshes", "khronos-sample-assets/SimpleMeshes/glTF-Embedded/SimpleMeshes.gltf"),
        ("negative-scale", "khronos-sample-assets/NegativeScaleTest/glTF-Binary/NegativeScaleTest.glb"),
        ("orientation", "khronos-sample-assets/OrientationTest/glTF-Binary/OrientationTest.glb"),
        ("sparse-accessor", "khronos-sample-assets/SimpleSparseAccessor/glTF-Embedded/SimpleSparseAccessor.gltf"),
        ("primitive-modes", "khronos-sample-assets/MeshPrimitiveModes/glTF-Embedded/MeshPrimitiveModes.gltf"),
        ("metal-rough-spheres", "khronos-sample-assets/MetalRoughSpheresNoTextures/glTF-Binary/MetalRoughSpheresNoTextures.glb"),
    ] {
        check(name, &model(rel));
    }
}

#[test]
fn models_with_their_own_lights() {
    check(
        "lights-punctual-lamp",
        &model("khronos-sample-assets/LightsPunctualLamp/glTF/LightsPunctualLamp.gltf"),
    );
    check("bevy-cubes", &model("bevy/assets/models/cubes/Cubes.glb"));
}

#[test]
fn teapot_and_bunny_in_every_shading_mode() {
    for (name, rel) in [
        ("teapot", "common-3d-test-models/teapot.obj"),
        ("bunny", "common-3d-test-models/stanford-bunny.obj"),
    ] {
        let scene = model(rel);
        for mode in ShadingMode::ALL {
            check(
                &format!("{name}-{}", mode.name()),
                &in_mode(scene.clone(), mode),
            );
        }
    }
}

#[test]
fn obj_with_mtl_materials() {
    check("suzanne-mtl", &model("three-d/examples/assets/suzanne.obj"));
    check("cube-mtl", &model("tinyobjloader/models/cube.obj"));
}

#[test]
fn textured_models() {
    for (name, rel) in [
        (
            "box-textured",
            "khronos-sample-assets/BoxTextured/glTF/BoxTextured.gltf",
        ),
        (
            "cesium-milk-truck",
            "khronos-sample-assets/CesiumMilkTruck/glTF/CesiumMilkTruck.gltf",
        ),
        ("cube-textured", "khronos-sample-assets/Cube/glTF/Cube.gltf"),
        (
            "suzanne-textured",
            "khronos-sample-assets/Suzanne/glTF/Suzanne.gltf",
        ),
        (
            "texture-transform",
            "khronos-sample-assets/TextureTransformTest/glTF/TextureTransformTest.gltf",
        ),
        (
            "multi-uv",
            "khronos-sample-assets/MultiUVTest/glTF/MultiUVTest.gltf",
        ),
        (
            "crate-obj",
            "PyWavefront/examples/data/box/box-T2F_N3F_V3F.obj",
        ),
    ] {
        check(name, &model(rel));
    }
}

/// Khronos' test models of the material features, checked by eye once against their published
/// screenshots (docs/models.md) and by golden since: TextureSettingsTest's "single-sided" row
/// shows a green check only where the face turned away is culled; TextureLinearInterpolationTest's
/// spheres glow green (emissive textures) under labels drawn through alpha masks.
#[test]
fn material_feature_models() {
    for (name, rel) in [
        (
            "texture-settings",
            "khronos-sample-assets/TextureSettingsTest/glTF-Binary/TextureSettingsTest.glb",
        ),
        (
            "texture-linear-interpolation",
            "khronos-sample-assets/TextureLinearInterpolationTest/glTF-Binary/TextureLinearInterpolationTest.glb",
        ),
    ] {
        check(name, &model(rel));
    }
}
