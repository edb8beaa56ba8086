//! What a glTF file has that shade reads but does not draw is named, once per file, and
//! `--strict` (`ImportOptions::strict`) refuses it; `--scene` and `--camera` choose what is drawn
//! and from where, and `--camera auto` frames the whole model.

mod common;

use common::gltf_quads::{border_covered, load, quads_doc, texture_parts, write};
use common::{base64, render, shade, temp_dir};
use glam::DVec3;
use serde_json::{json, Value};
use shade::import::{load_scene_with, CameraChoice, ImportError, ImportOptions};

/// A quad with every part shade reads but does not draw: an occlusion map, a metallic-roughness
/// texture, a skin, an animation and a `KHR_materials_*` extension (and alpha blending and a
/// normal map, which are drawn).
fn dropped_doc() -> Value {
    let material = json!({
        "alphaMode": "BLEND",
        "normalTexture": {"index": 0},
        "occlusionTexture": {"index": 0},
        "pbrMetallicRoughness": {"metallicRoughnessTexture": {"index": 0}},
        "extensions": {"KHR_materials_clearcoat": {"clearcoatFactor": 1.0}}
    });
    let mut more = texture_parts(1, 1, &[[128, 128, 255, 255]]);
    let times: Vec<u8> = [0.0f32, 1.0].iter().flat_map(|f| f.to_le_bytes()).collect();
    let moves: Vec<u8> = [0.0f32, 0.0, 0.0, 0.0, 1.0, 0.0]
        .iter()
        .flat_map(|f| f.to_le_bytes())
        .collect();
    let anim = [times, moves].concat();
    let extra = json!({
        "extensionsUsed": ["KHR_materials_clearcoat"],
        "skins": [{"joints": [1]}],
        "animations": [{"channels": [{"sampler": 0, "target": {"node": 1, "path": "translation"}}],
                        "samplers": [{"input": 4, "output": 5}]}],
    });
    for (k, v) in extra.as_object().unwrap() {
        more[k] = v.clone();
    }
    let mut doc = quads_doc(material, &[json!({})], more);
    doc["accessors"].as_array_mut().unwrap().extend([
        json!({"bufferView": 4, "componentType": 5126, "count": 2, "type": "SCALAR",
               "min": [0.0], "max": [1.0]}),
        json!({"bufferView": 5, "componentType": 5126, "count": 2, "type": "VEC3"}),
    ]);
    doc["bufferViews"].as_array_mut().unwrap().extend([
        json!({"buffer": 1, "byteLength": 8}),
        json!({"buffer": 1, "byteOffset": 8, "byteLength": 24}),
    ]);
    doc["buffers"]
        .as_array_mut()
        .unwrap()
        .push(json!({"byteLength": 32,
        "uri": format!("data:application/octet-stream;base64,{}", base64(&anim))}));
    doc
}

/// Each dropped part, as the warning names it.
const DROPPED: [&str; 5] = [
    "occlusionTexture",
    "metallicRoughnessTexture",
    "skins (1",
    "animations (1",
    "extension KHR_materials_clearcoat",
];

#[test]
fn every_dropped_feature_is_named_once_and_strict_refuses_them() {
    let dir = temp_dir("dropped");
    let path = write(&dir, "dropped.gltf", &dropped_doc());
    // The library: a warning each without `strict`, one error listing all with it.
    load(&path, ImportOptions::default());
    let err = load_scene_with(&path, &ImportOptions::default().strict(true)).unwrap_err();
    let ImportError::Dropped { features, .. } = &err else {
        panic!("not Dropped: {err}")
    };
    assert_eq!(features.len(), DROPPED.len(), "{features:?}");
    for want in DROPPED {
        assert!(err.to_string().contains(want), "{want} not in: {err}");
    }
    // The command line: exit 0 with each named once on stderr; exit 2 under --strict, and no
    // image written.
    let out = &dir.join("out.png");
    let run = |strict: bool| {
        let mut c = shade();
        c.args(["render", "--width", "48", "--height", "32", "-o"])
            .arg(out)
            .arg(&path);
        if strict {
            c.arg("--strict");
        }
        c.output().unwrap()
    };
    let lenient = run(false);
    let stderr = String::from_utf8_lossy(&lenient.stderr);
    assert!(lenient.status.success(), "{stderr}");
    for want in DROPPED {
        assert_eq!(stderr.matches(want).count(), 1, "{want} once in: {stderr}");
        assert!(stderr.contains("dropped.gltf: not drawn:"), "{stderr}");
    }
    std::fs::remove_file(out).unwrap();
    let strict = run(true);
    let stderr = String::from_utf8_lossy(&strict.stderr);
    assert_eq!(strict.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("read but not drawn (strict)") && stderr.contains("occlusionTexture"));
    assert!(!out.exists(), "a refused model writes no image");
    // A file with nothing dropped passes --strict.
    let plain = quads_doc(json!({"doubleSided": true}), &[json!({})], json!({}));
    let plain = write(&dir, "plain.gltf", &plain);
    load_scene_with(&plain, &ImportOptions::default().strict(true)).unwrap();
}

/// Two scenes (a quad at the origin; a quad at x = 3) and two cameras: 0 a close-up that crops
/// the quad, 1 from further back.
fn choices_doc() -> Value {
    let mut doc = quads_doc(
        json!({"doubleSided": true}),
        &[json!({"scale": [2.0, 2.0, 1.0]})],
        json!({}),
    );
    doc["nodes"][0]["translation"] = json!([0.0, 0.0, 1.5]);
    doc["nodes"].as_array_mut().unwrap().extend([
        json!({"camera": 1, "translation": [0.0, 0.0, 9.0]}),
        json!({"mesh": 0, "translation": [3.0, 0.0, 0.0]}),
    ]);
    doc["cameras"]
        .as_array_mut()
        .unwrap()
        .push(json!({"type": "perspective", "perspective": {"yfov": 0.7, "znear": 0.1}}));
    doc["scenes"] = json!([{"nodes": [0, 1, 2]}, {"nodes": [3]}]);
    doc
}

#[test]
fn scene_and_camera_are_chosen_and_auto_frames_the_whole_model() {
    let dir = temp_dir("choices");
    let path = write(&dir, "choices.gltf", &choices_doc());
    let first = load(&path, ImportOptions::default());
    assert_eq!(
        first.camera.eye,
        DVec3::new(0.0, 0.0, 1.5),
        "the first camera"
    );
    assert!(
        border_covered(&render(&first)),
        "the close-up crops the quad"
    );
    let second = load(
        &path,
        ImportOptions::default().camera(CameraChoice::Index(1)),
    );
    assert_eq!(second.camera.eye, DVec3::new(0.0, 0.0, 9.0));
    let auto = load(&path, ImportOptions::default().camera(CameraChoice::Auto));
    assert!(auto.camera.eye != first.camera.eye && auto.camera.eye != second.camera.eye);
    assert!(
        !border_covered(&render(&auto)),
        "auto frames the model whole"
    );
    let other = load(&path, ImportOptions::default().scene(Some(1)));
    assert_eq!(other.objects.len(), 1);
    assert_eq!(
        other.objects[0].transform.translate,
        DVec3::new(3.0, 0.0, 0.0)
    );
    for (options, needle) in [
        (
            ImportOptions::default().scene(Some(2)),
            "scene 2 was asked for; the file has 2 scenes",
        ),
        (
            ImportOptions::default().camera(CameraChoice::Index(5)),
            "camera 5 was asked for; the file has 2 cameras",
        ),
        (
            ImportOptions::default()
                .scene(Some(1))
                .camera(CameraChoice::Index(0)),
            "camera 0 was asked for",
        ),
    ] {
        let e = load_scene_with(&path, &options).unwrap_err().to_string();
        assert!(e.contains("choices.gltf") && e.contains(needle), "{e}");
    }
    // The command line takes the same choices, and names a bad one.
    let out = &dir.join("out.png");
    for args in [
        &["--camera", "auto"][..],
        &["--camera", "1"],
        &["--scene", "1"],
    ] {
        let o = shade()
            .args(["render", "--width", "48", "--height", "32", "-o"])
            .arg(out)
            .arg(&path)
            .args(args)
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    let o = shade()
        .args(["render", "--camera", "left", "-o"])
        .arg(out)
        .arg(&path)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("neither `auto` nor a camera index"),
        "{stderr}"
    );
}

#[test]
fn model_renders_are_multisampled_by_default_and_scene_files_are_not() {
    let dir = temp_dir("samples");
    let model = write(
        &dir,
        "quad.gltf",
        &quads_doc(
            json!({}),
            &[json!({"rotation": [0.0, 0.0, 0.38, 0.92]})],
            json!({}),
        ),
    );
    let scene = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/demo.toml");
    let png = |input: &std::path::Path, samples: Option<&str>| {
        let out = dir.join("out.png");
        let mut c = shade();
        c.args(["render", "--width", "64", "--height", "48", "-o"])
            .arg(&out)
            .arg(input);
        if let Some(n) = samples {
            c.args(["--samples", n]);
        }
        let o = c.output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        image::open(&out).unwrap().to_rgba8()
    };
    // A model: the default is 4 samples (edges blended), 1 on request.
    let (default, four, one) = (
        png(&model, None),
        png(&model, Some("4")),
        png(&model, Some("1")),
    );
    assert_eq!(default, four, "models default to 4 samples");
    assert_ne!(default, one, "4 samples blend the quad's tilted edges");
    // A scene file: the default is 1 sample.
    assert_eq!(
        png(&scene, None),
        png(&scene, Some("1")),
        "scene files default to 1 sample"
    );
    // A scene file has no glTF scenes or cameras to choose: asking is an error, not ignored.
    for args in [
        &["--scene", "1"][..],
        &["--camera", "0"],
        &["--camera", "auto"],
    ] {
        let o = shade()
            .arg("render")
            .arg(&scene)
            .args(args)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains("is not a .gltf or .glb file"), "{stderr}");
    }
    let o = shade()
        .args(["render", "--samples", "3"])
        .arg(&model)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("1 or 4"), "{stderr}");
}
