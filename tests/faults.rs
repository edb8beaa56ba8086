//! What the machine does to a render, and what hostile files try: a device lost in the middle of
//! a batch is recreated and the batch finishes with the same images; a destroyed device is a
//! typed error; built-in meshes over the budget are refused before anything is built; and with a
//! root, no file outside it is read, whatever path, `..` or symbolic link leads there.

mod common;

use std::path::{Path, PathBuf};

use shade::gpu::ImageRenderer;
use shade::{RenderError, Renderer, RendererOptions, Scene};

fn scenes_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes")
}

#[test]
fn a_batch_whose_device_is_lost_recreates_it_and_writes_every_image() {
    let dir = common::temp_dir("lost");
    let (clean, lost) = (dir.join("clean"), dir.join("lost"));
    let out = common::shade()
        .args(["render"])
        .arg(scenes_dir())
        .arg("-o")
        .arg(&clean)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = common::shade()
        .env("SHADE_TEST_LOSE_DEVICE_AFTER", "3")
        .args(["render"])
        .arg(scenes_dir())
        .arg("-o")
        .arg(&lost)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    // The scene the device was lost on (the fourth, in name order) is named.
    let mut scenes: Vec<_> = std::fs::read_dir(scenes_dir())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".toml"))
        .collect();
    scenes.sort();
    assert!(
        stderr.contains(&format!("{}: the GPU device was lost", scenes[3])),
        "{stderr}"
    );
    let mut names: Vec<_> = std::fs::read_dir(&clean)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    names.sort();
    assert_eq!(names.len(), scenes.len());
    for name in names {
        let a = std::fs::read(clean.join(&name)).unwrap();
        let b = std::fs::read(lost.join(&name)).unwrap_or_default();
        assert!(a == b, "{name:?} differs after the device was recreated");
    }
}

#[test]
fn a_destroyed_device_is_a_typed_error_and_a_new_one_goes_on() {
    let gpu = common::new_gpu();
    let mut scene = Scene::demo();
    (scene.image.width, scene.image.height) = (64, 48);
    let options = RendererOptions::default();
    let mut images =
        ImageRenderer::new(&gpu.device, &gpu.queue, Renderer::new(&gpu.device, options));
    images.render(&gpu.device, &gpu.queue, &scene).unwrap();
    gpu.device.destroy();
    let err = images.render(&gpu.device, &gpu.queue, &scene).unwrap_err();
    assert!(matches!(err, RenderError::DeviceLost { .. }), "{err}");
    // The caller makes a new device and renderer and goes on.
    let gpu = common::new_gpu();
    let mut images =
        ImageRenderer::new(&gpu.device, &gpu.queue, Renderer::new(&gpu.device, options));
    assert_eq!(
        images.render(&gpu.device, &gpu.queue, &scene).unwrap(),
        common::render(&scene)
    );
}

#[test]
fn built_in_meshes_over_the_budget_are_refused_before_anything_is_built() {
    // 20 spheres of 4095 segments: 335 M triangles, which once ran 43 s and lost the device.
    let mut text = String::from("[image]\nwidth = 64\nheight = 48\n");
    for _ in 0..20 {
        text.push_str("[[object]]\nmesh = \"sphere\"\nsegments = 4095\n");
    }
    let dir = common::temp_dir("budget");
    let path = dir.join("huge.toml");
    std::fs::write(&path, text).unwrap();
    let start = std::time::Instant::now();
    let out = common::shade()
        .arg("render")
        .arg(&path)
        .arg("-o")
        .arg(dir.join("huge.png"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("max_triangles") && stderr.contains("sphere with 4095 segments"),
        "{stderr}"
    );
    assert!(start.elapsed().as_secs() < 20, "it built something first");
    assert!(!dir.join("huge.png").exists());
    // Raised limits let it through (the budget is the scene's own).
    let mut scene = Scene::load(&path).unwrap();
    scene.objects.truncate(1);
    scene.limits.max_triangles = 10;
    let gpu = common::gpu();
    let err = shade::render_image(&gpu.device, &gpu.queue, &scene).unwrap_err();
    assert!(matches!(err, RenderError::OverBudget { .. }), "{err}");
}

/// A folder holding a root with a scene, an OBJ, a glTF and their files, and secrets beside it.
struct Jail {
    _dir: common::Scratch,
    root: PathBuf,
    outside: PathBuf,
}

fn jail() -> Jail {
    let dir = common::temp_dir("jail");
    let root = dir.join("root");
    let outside = dir.join("outside");
    std::fs::create_dir_all(root.join("models")).unwrap();
    std::fs::create_dir_all(&outside).unwrap();
    let obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    std::fs::write(outside.join("secret.obj"), obj).unwrap();
    std::fs::write(outside.join("secret.mtl"), "newmtl m\nKd 1 0 0\n").unwrap();
    std::fs::write(root.join("models/ok.obj"), obj).unwrap();
    // A glTF buffer: one triangle.
    let mut buffer = Vec::new();
    for v in [0f32, 0., 0., 1., 0., 0., 0., 1., 0.] {
        buffer.extend_from_slice(&v.to_le_bytes());
    }
    std::fs::write(outside.join("secret.bin"), &buffer).unwrap();
    std::fs::write(root.join("models/ok.bin"), &buffer).unwrap();
    Jail {
        root,
        outside,
        _dir: dir,
    }
}

fn gltf(buffer_uri: &str) -> String {
    format!(
        r#"{{"asset":{{"version":"2.0"}},"buffers":[{{"uri":"{buffer_uri}","byteLength":36}}],
"bufferViews":[{{"buffer":0,"byteLength":36}}],
"accessors":[{{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}}],
"meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}}}}]}}],"nodes":[{{"mesh":0}}],"scenes":[{{"nodes":[0]}}],"scene":0}}"#
    )
}

/// `shade render FILE --root ROOT`: its exit code and stderr.
fn render_in(root: &Path, file: &Path) -> (Option<i32>, String) {
    let out = common::shade()
        .arg("render")
        .arg(file)
        .arg("--root")
        .arg(root)
        .arg("-o")
        .arg(root.join("out.png"))
        .args(["--width", "32", "--height", "24"])
        .output()
        .unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn with_a_root_no_file_outside_it_is_read() {
    let j = jail();
    let escapes: Vec<(&str, String, String)> = vec![
        (
            "scene mesh through ..",
            "scene.toml".into(),
            "[[object]]\nmesh = \"../outside/secret.obj\"\n".into(),
        ),
        (
            "scene mesh, absolute",
            "scene.toml".into(),
            format!(
                "[[object]]\nmesh = \"{}\"\n",
                j.outside.join("secret.obj").display()
            ),
        ),
        (
            "glTF buffer through ..",
            "models/escape.gltf".into(),
            gltf("../../outside/secret.bin"),
        ),
        (
            "OBJ mtllib through ..",
            "models/escape.obj".into(),
            "mtllib ../../outside/secret.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl m\nf 1 2 3\n"
                .into(),
        ),
    ];
    for (what, name, text) in &escapes {
        let file = j.root.join(name);
        std::fs::write(&file, text).unwrap();
        let (code, stderr) = render_in(&j.root, &file);
        assert_eq!(code, Some(2), "{what}: {stderr}");
        assert!(
            stderr.contains("outside the root") && stderr.contains("secret"),
            "{what}: {stderr}"
        );
        assert!(!j.root.join("out.png").exists(), "{what}");
    }
    // A symbolic link inside the root that leads out.
    #[cfg(unix)]
    {
        std::os::unix::fs::symlink(j.outside.join("secret.obj"), j.root.join("models/link.obj"))
            .unwrap();
        let scene = j.root.join("linked.toml");
        std::fs::write(&scene, "[[object]]\nmesh = \"models/link.obj\"\n").unwrap();
        let (code, stderr) = render_in(&j.root, &scene);
        assert_eq!(code, Some(2), "{stderr}");
        assert!(
            stderr.contains("resolves to") && stderr.contains("outside the root"),
            "{stderr}"
        );
    }
    // The scene file itself outside the root.
    let (code, stderr) = render_in(&j.root, &j.outside.join("secret.obj"));
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("outside the root"), "{stderr}");
    // Files inside the root are read as ever.
    let ok = j.root.join("ok.toml");
    std::fs::write(&ok, "[[object]]\nmesh = \"models/ok.obj\"\n").unwrap();
    let (code, stderr) = render_in(&j.root, &ok);
    assert_eq!(code, Some(0), "{stderr}");
    std::fs::write(j.root.join("models/ok.gltf"), gltf("ok.bin")).unwrap();
    let (code, stderr) = render_in(&j.root, &j.root.join("models/ok.gltf"));
    assert_eq!(code, Some(0), "{stderr}");
}

#[test]
fn without_a_root_files_are_read_where_they_are_named() {
    let j = jail();
    let file = j.root.join("models/escape.gltf");
    std::fs::write(&file, gltf("../../outside/secret.bin")).unwrap();
    let scene = shade::import::load_scene(&file).unwrap();
    assert_eq!(scene.objects.len(), 1);
    // And the library's root does what the CLI's does.
    let options = shade::import::ImportOptions::default().root(Some(j.root.clone()));
    let err = shade::import::load_scene_with(&file, &options).unwrap_err();
    assert!(
        matches!(err, shade::import::ImportError::OutsideRoot { .. }),
        "{err}"
    );
}
