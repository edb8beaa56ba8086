//! `shade render` over many scenes in one process, `--stats`, and `shade bench`, as a user runs
//! them (correctness only: what they write and report, not how fast).

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use common::{shade, temp_dir};

fn scenes_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes")
}

fn run(cmd: &mut Command) -> Output {
    let out = cmd.output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn a_folder_renders_every_scene_as_single_renders_do() {
    let dir = temp_dir("folder");
    let out_dir = dir.join("renders");
    let out = run(shade()
        .arg("render")
        .arg(scenes_dir())
        .arg("-o")
        .arg(&out_dir));
    assert!(String::from_utf8_lossy(&out.stdout).contains("scenes/s"));
    let mut written: Vec<String> = std::fs::read_dir(&out_dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    written.sort();
    let mut expected: Vec<String> = std::fs::read_dir(scenes_dir())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .map(|p| format!("{}.png", p.file_stem().unwrap().to_string_lossy()))
        .collect();
    expected.sort();
    assert_eq!(written, expected);
    // Pipelines, targets and the readback buffer carried over from earlier scenes change nothing.
    for name in ["demo", "multiple-lights", "light-spot"] {
        let single = dir.join(format!("{name}.png"));
        run(shade()
            .arg("render")
            .arg(scenes_dir().join(format!("{name}.toml")))
            .arg("-o")
            .arg(&single));
        let a = image::open(&single).unwrap().to_rgba8();
        let b = image::open(out_dir.join(format!("{name}.png")))
            .unwrap()
            .to_rgba8();
        assert!(
            a == b,
            "{name}: the batch render differs from the single render"
        );
    }
}

#[test]
fn a_bad_scene_stops_the_batch_before_anything_is_written() {
    let dir = temp_dir("bad");
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "[image]\nwidth = -3\n").unwrap();
    let out_dir = dir.join("renders");
    let out = shade()
        .arg("render")
        .arg(scenes_dir().join("demo.toml"))
        .arg(&bad)
        .arg("-o")
        .arg(&out_dir)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("bad.toml"), "{}", stderr(&out));
    assert!(
        !out_dir.exists(),
        "a failed batch created its output folder"
    );
}

#[test]
fn batch_outputs_must_be_a_folder_and_names_must_not_collide() {
    let dir = temp_dir("names");
    let demo = scenes_dir().join("demo.toml");
    let out = shade()
        .arg("render")
        .arg(&demo)
        .arg(scenes_dir().join("light-point.toml"))
        .arg("-o")
        .arg(dir.join("x.png"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("folder"), "{}", stderr(&out));
    let twin = dir.join("other");
    std::fs::create_dir_all(&twin).unwrap();
    std::fs::copy(&demo, twin.join("demo.toml")).unwrap();
    let out = shade()
        .arg("render")
        .arg(&demo)
        .arg(twin.join("demo.toml"))
        .arg("-o")
        .arg(dir.join("renders"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("both"), "{}", stderr(&out));
    assert!(!dir.join("renders").exists());
}

/// The JSON line `--stats` prints.
fn stats_line(out: &Output) -> serde_json::Value {
    stderr(out)
        .lines()
        .find_map(|l| serde_json::from_str::<serde_json::Value>(l).ok())
        .unwrap_or_else(|| panic!("no JSON line in {}", stderr(out)))
}

#[test]
fn stats_say_where_the_time_went() {
    let dir = temp_dir("stats");
    let out = run(shade()
        .arg("render")
        .arg(scenes_dir().join("light-point.toml"))
        .arg("-o")
        .arg(dir.join("a.png"))
        .arg("--stats"));
    let v = stats_line(&out);
    for field in [
        "load_ms",
        "gpu_start_ms",
        "render_ms",
        "encode_ms",
        "write_ms",
        "total_ms",
    ] {
        let ms = v[field]
            .as_f64()
            .unwrap_or_else(|| panic!("{field} missing: {v}"));
        assert!((0.0..60_000.0).contains(&ms), "{field} = {ms}");
    }
    let parts: f64 = [
        "load_ms",
        "gpu_start_ms",
        "render_ms",
        "encode_ms",
        "write_ms",
    ]
    .iter()
    .map(|f| v[*f].as_f64().unwrap())
    .sum();
    assert!((parts - v["total_ms"].as_f64().unwrap()).abs() < 0.1, "{v}");
    if cfg!(target_os = "linux") {
        let peak = v["peak_mb"].as_f64().unwrap();
        assert!((1.0..24_000.0).contains(&peak), "peak {peak} MB");
    }
}

const TINY: &str = "[image]\nwidth = 96\nheight = 64\n[camera]\neye = [0, 0, 4]\n\
    [material.m]\nks = 0.5\nn = 32\n[[object]]\nmesh = \"sphere\"\nsegments = 16\nmaterial = \"m\"\n\
    [[light]]\nkind = \"point\"\nposition = [2, 3, 4]\n";

#[test]
fn bench_reports_every_field_for_every_scene() {
    let dir = temp_dir("bench");
    let (a, b) = (dir.join("tiny.toml"), dir.join("two.toml"));
    std::fs::write(&a, TINY).unwrap();
    std::fs::write(&b, TINY.replace("width = 96", "width = 128")).unwrap();
    let json = dir.join("bench.json");
    let out = run(shade()
        .arg("bench")
        .args([&a, &b])
        .args(["--frames", "3", "--cold-runs", "1", "--json", "--output"])
        .arg(&json));
    let printed: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let written: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(printed, written);
    let scenes = printed["scenes"].as_array().unwrap();
    assert_eq!(scenes.len(), 2);
    for s in scenes {
        for field in [
            "warm_ms",
            "cold_s",
            "floor_ms",
            "encode_ms",
            "peak_mb",
            "floor_ratio",
        ] {
            let v = s[field]
                .as_f64()
                .unwrap_or_else(|| panic!("{field} missing: {s}"));
            assert!(v > 0.0 && v.is_finite(), "{field} = {v}");
        }
        assert!(s["gpu_ms"].is_null() || s["gpu_ms"].as_f64().unwrap() > 0.0);
        assert_eq!(s["height"], 64);
        assert_eq!(s["triangles"], 16 * 16 - 2 * 16);
        assert_eq!(s["spread"]["warm_ms"]["runs"], 3);
    }
    assert_eq!(scenes[0]["scene"], "tiny");
    assert_eq!(scenes[1]["width"], 128);
    let batch = &printed["batch"];
    assert_eq!(batch["scenes"], 2);
    assert!(batch["speedup"].as_f64().unwrap() > 0.0);
}

#[test]
fn bench_scaling_fits_an_exponent_per_sweep() {
    let dir = temp_dir("scaling");
    let a = dir.join("tiny.toml");
    std::fs::write(&a, TINY).unwrap();
    let out = run(shade().arg("bench").arg(&a).args([
        "--frames",
        "3",
        "--cold-runs",
        "0",
        "--scaling",
        "--quick",
        "--json",
    ]));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let sweeps = v["scaling"].as_array().unwrap();
    let names: Vec<&str> = sweeps
        .iter()
        .map(|s| s["sweep"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["pixels", "triangles", "lights"]);
    for s in sweeps {
        let points = s["points"].as_array().unwrap();
        assert_eq!(points.len(), 3);
        assert!(s["exponent"].as_f64().unwrap().is_finite(), "{s}");
    }
    // The pixel sweep really changes the image size, the triangle sweep the mesh.
    let pixels = sweeps[0]["points"].as_array().unwrap();
    assert_eq!(pixels[2]["width"], 1024);
    let triangles = sweeps[1]["points"].as_array().unwrap();
    assert_eq!(triangles[2]["triangles"], 128 * 128 - 2 * 128);
}

#[test]
fn bench_refuses_too_few_frames() {
    let out = shade().args(["bench", "--frames", "1"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("--frames"), "{}", stderr(&out));
}

#[test]
fn bench_verify_times_verify_against_check_per_scene() {
    let dir = temp_dir("bench-verify");
    let a = dir.join("tiny.toml");
    std::fs::write(&a, TINY).unwrap();
    let out = run(shade()
        .args(["bench", "--verify", "--frames", "3", "--json"])
        .arg(&a));
    let printed: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let rows = printed["verify"].as_array().unwrap();
    assert_eq!(rows.len(), 1, "{printed}");
    let row = &rows[0];
    for field in ["verify_ms", "check_ms", "ratio"] {
        let v = row[field]
            .as_f64()
            .unwrap_or_else(|| panic!("{field} missing: {row}"));
        assert!(v > 0.0 && v.is_finite(), "{field} = {v}");
    }
    assert_eq!(row["passed"], true, "{row}");
    assert_eq!(printed["runs"], 3);
}
