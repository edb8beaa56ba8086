//! The `shade` binary, as a user runs it.

mod common;

use std::path::PathBuf;

use common::{shade, temp_dir};

#[test]
fn render_without_a_scene_writes_the_demo() {
    let dir = temp_dir("demo");
    let out = shade().current_dir(&dir).args(["render"]).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let img = image::open(dir.join("render.png")).unwrap().to_rgba8();
    assert_eq!(img.dimensions(), (640, 480));
    // Not blank: many distinct colours.
    let distinct: std::collections::HashSet<_> = img.pixels().map(|p| p.0).collect();
    assert!(distinct.len() > 500, "{}", distinct.len());
}

#[test]
fn overrides_change_size_and_mode() {
    let dir = temp_dir("overrides");
    let scene = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/light-point.toml");
    let run = |mode: &str, name: &str| {
        let out = shade()
            .arg("render")
            .arg(&scene)
            .args([
                "--width",
                "64",
                "--height",
                "48",
                "--mode",
                mode,
                "--specular",
                "blinn-phong",
                "-o",
            ])
            .arg(dir.join(name))
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        image::open(dir.join(name)).unwrap().to_rgba8()
    };
    let flat = run("flat", "flat.png");
    let phong = run("phong", "phong.png");
    assert_eq!(flat.dimensions(), (64, 48));
    assert_ne!(flat, phong);
}

#[test]
fn a_bad_scene_fails_clearly_and_keeps_the_old_output() {
    let dir = temp_dir("bad");
    let scene = dir.join("bad.toml");
    std::fs::write(&scene, "[material.m]\nkd = 1.5\n").unwrap();
    let output = dir.join("out.png");
    std::fs::write(&output, b"previous contents").unwrap();
    let out = shade()
        .arg("render")
        .arg(&scene)
        .arg("-o")
        .arg(&output)
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("bad.toml:2:6") && err.contains("material.m.kd") && err.contains("0..1"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(std::fs::read(&output).unwrap(), b"previous contents");
}

#[test]
fn output_equal_to_the_scene_is_refused() {
    let dir = temp_dir("same");
    let scene = dir.join("s.toml");
    std::fs::write(&scene, "[[object]]\nmesh = \"cube\"\n").unwrap();
    let out = shade()
        .arg("render")
        .arg(&scene)
        .arg("-o")
        .arg(&scene)
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert_eq!(
        std::fs::read_to_string(&scene).unwrap(),
        "[[object]]\nmesh = \"cube\"\n"
    );
}

#[test]
fn info_names_the_adapter() {
    let out = shade().arg("info").output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(!String::from_utf8_lossy(&out.stdout).trim().is_empty());
}

/// Every file in `tests/bad/` (listed in `tests/bad/expected.txt` with its exit code and a
/// fragment of its message) fails with that code and message, without a panic, leaving an
/// existing output untouched.
#[test]
fn the_bad_input_table() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/bad");
    let table = std::fs::read_to_string(dir.join("expected.txt")).unwrap();
    let out_dir = temp_dir("table");
    let output = out_dir.join("out.png");
    let mut rows = 0;
    for line in table
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
    {
        let cols: Vec<&str> = line.split(" | ").collect();
        let (file, code, fragment) = (cols[0], cols[1].parse::<i32>().unwrap(), cols[2]);
        std::fs::write(&output, b"previous").unwrap();
        let out = shade()
            .arg("render")
            .arg(dir.join(file))
            .arg("-o")
            .arg(&output)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(code), "{file}: {err}");
        assert!(err.contains(fragment), "{file}: `{fragment}` not in: {err}");
        assert!(
            err.contains("error: ") && !err.contains("panicked"),
            "{file}: {err}"
        );
        assert_eq!(
            std::fs::read(&output).unwrap(),
            b"previous",
            "{file}: the output was touched"
        );
        rows += 1;
    }
    assert!(rows >= 20, "{rows}");
    // Every file in the folder is in the table (models are referenced by their scenes).
    for entry in std::fs::read_dir(&dir).unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().to_string();
        if name.ends_with(".toml") {
            assert!(
                table.contains(&format!("{name} |")),
                "{name} is not in expected.txt"
            );
        }
    }
}

#[test]
fn exit_codes_distinguish_io_failures_and_usage_errors() {
    let out = shade()
        .args(["render", "-o", "/nonexistent-dir/x.png"])
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(4),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = shade()
        .args(["render", "/nonexistent-scene.toml"])
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(4),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = shade().args(["render", "--width", "x"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let out = shade().args(["render", "-o", "x.jpg"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let help = shade().arg("--help").output().unwrap();
    assert!(String::from_utf8_lossy(&help.stdout).contains("Exit codes: 0 success; 2 bad input"));
}

#[test]
fn models_exr_and_shader_listing() {
    let dir = temp_dir("formats");
    let model = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/khronos-sample-assets/Box/glTF-Binary/Box.glb");
    let png = dir.join("box.png");
    let out = shade()
        .arg("render")
        .arg(&model)
        .args(["--width", "64", "--height", "48", "-o"])
        .arg(&png)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let img = image::open(&png).unwrap().to_rgba8();
    assert_eq!(img.dimensions(), (64, 48));
    assert!(img.pixels().any(|p| p[0] > 100), "the box is not drawn");
    let exr = dir.join("demo.exr");
    let out = shade()
        .args([
            "render",
            "--width",
            "32",
            "--height",
            "24",
            "--tone-map",
            "none",
            "-o",
        ])
        .arg(&exr)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let hdr = image::open(&exr).unwrap().to_rgba32f();
    assert!(hdr.pixels().all(|p| p.0.iter().all(|c| c.is_finite())));
    let out = shade()
        .arg("shader")
        .arg(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/light-directional.toml"))
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success());
    assert!(
        text.contains("// ==== pipeline 1 of") && text.contains("directional=one point=none"),
        "{text}"
    );
    assert!(!text.contains("fn positional_contribution"));
    let general = shade().args(["shader", "--general"]).output().unwrap();
    assert!(String::from_utf8_lossy(&general.stdout).contains("fn positional_contribution"));
    // The pipeline each object got: the demo's objects, each named with its shading mode, point
    // at pipelines whose keys have that mode.
    let demo = shade().arg("shader").output().unwrap();
    let text = String::from_utf8_lossy(&demo.stdout);
    let objects: Vec<(String, usize)> = text
        .lines()
        .filter_map(|l| l.strip_prefix("//   object "))
        .map(|l| {
            let (_, rest) = l.split_once(" (").unwrap();
            let (mode, k) = rest.split_once("): pipeline ").unwrap();
            (mode.to_lowercase(), k.parse().unwrap())
        })
        .collect();
    assert!(objects.len() >= 4, "{text}");
    let modes: std::collections::HashSet<_> = objects.iter().map(|(m, _)| m.clone()).collect();
    assert_eq!(
        modes.len(),
        3,
        "flat, gouraud and phong objects: {objects:?}"
    );
    for (mode, k) in &objects {
        let header = format!("// ==== pipeline {k} of ");
        let line = text.lines().find(|l| l.starts_with(&header)).unwrap();
        assert!(
            line.contains(&format!(": {mode} ")),
            "{mode} object on {line}"
        );
    }
}
