//! The exit status of a successful run is 0, on llvmpipe's narrow SIMD path too.
//!
//! llvmpipe picks its vector width from the CPU: 256 bits with AVX, 128 bits on aarch64 and on
//! x86 without AVX; `LP_NATIVE_VECTOR_WIDTH=128` forces the narrow path here. Runs there were
//! reported to end in SIGSEGV or abort (9 of 24 renders on Mesa 22.3.6). The cause: Mesa keys
//! its on-disk shader cache without the width, so a 128-bit process loaded vertex code compiled
//! 8 lanes wide by an earlier run and wrote past its 4-lane buffers
//! (`src/gpu/environment.rs`). The command line now gives each width its own cache, and
//! ends without tearing the driver down (`src/bin/shade/exit.rs`). These tests warm a cache at
//! the default width and then run batches at 128 against it, run the shipped scenes through
//! `shade render` (5 passes of 12, `SHADE_EXIT_RUNS` for more), and three batches and three
//! `shade check`s at width 128. All must exit 0 with every output in place; the probe batches
//! and the checks must draw the default width's bytes.

mod common;

use std::path::{Path, PathBuf};
use std::process::Output;

use common::{shade, temp_dir};

const NARROW: (&str, &str) = ("LP_NATIVE_VECTOR_WIDTH", "128");

/// Probe scenes whose shaders a 128-bit process used to load from a cache warmed at 256 bits
/// and then corrupt its heap with (7 of 8 batches aborted): a textured plane in each mode, the
/// plane flat without a map, a flat sphere.
fn probe_scenes(dir: &Path) {
    image::RgbaImage::from_fn(16, 16, |x, y| {
        image::Rgba([(x * 16) as u8, (y * 16) as u8, 128, 255])
    })
    .save(dir.join("map.png"))
    .unwrap();
    for (name, mesh, mode, map) in [
        ("plane-flat", "plane", "flat", true),
        ("plane-gouraud", "plane", "gouraud", true),
        ("plane-phong", "plane", "phong", true),
        ("plane-flat-bare", "plane", "flat", false),
        ("sphere-flat", "sphere", "flat", false),
    ] {
        let map = if map {
            "kd_map = \"map.png\"\nmap_scale = [30, 30]"
        } else {
            ""
        };
        let text = format!(
            "[image]\nwidth = 96\nheight = 72\nencoding = \"linear\"\n\
             [camera]\neye = [0, 4, 0]\ntarget = [0, 0, 0]\nup = [0, 0, -1]\nfov_y_deg = 70\n\
             [shading]\nmode = \"{mode}\"\n[ambient]\nintensity = 0.3\n\
             [[light]]\nkind = \"directional\"\ndirection = [0, -1, 0]\nintensity = 0.7\n\
             [material.m]\nka = 0.9\nkd = 0.9\nks = 0\n{map}\n\
             [[object]]\nmesh = \"{mesh}\"\nmaterial = \"m\"\nscale = 50\n"
        );
        std::fs::write(dir.join(format!("{name}.toml")), text).unwrap();
    }
}

/// `shade` at width 128 when `narrow`, else at the machine's own width.
fn shade_at(narrow: bool) -> std::process::Command {
    let mut command = shade();
    if narrow {
        command.env(NARROW.0, NARROW.1);
    } else {
        command.env_remove(NARROW.0);
    }
    command
}

/// `shade render SCENES -o OUT` with Mesa's cache in `cache`, at width 128 when `narrow`.
fn batch(scenes: &Path, out: &Path, cache: &Path, narrow: bool) -> Output {
    shade_at(narrow)
        .env("MESA_SHADER_CACHE_DIR", cache)
        .arg("render")
        .arg(scenes)
        .arg("-o")
        .arg(out)
        .output()
        .unwrap()
}

#[test]
fn a_cache_warmed_at_the_default_width_is_not_read_at_128() {
    let dir = temp_dir("exit-status-cache");
    let scenes = dir.join("scenes");
    std::fs::create_dir_all(&scenes).unwrap();
    probe_scenes(&scenes);
    let cache = dir.join("cache");
    let out = batch(&scenes, &dir.join("wide"), &cache, false);
    assert!(
        out.status.success(),
        "default width: {}: {}",
        out.status,
        tail(&out)
    );
    for pass in 0..3 {
        let narrow = dir.join(format!("narrow-{pass}"));
        let out = batch(&scenes, &narrow, &cache, true);
        assert!(
            out.status.success(),
            "width 128, pass {pass}: {}: {}",
            out.status,
            tail(&out)
        );
        for entry in std::fs::read_dir(dir.join("wide")).unwrap() {
            let name = entry.unwrap().file_name();
            let wide = image::open(dir.join("wide").join(&name)).unwrap();
            let other = image::open(narrow.join(&name)).unwrap();
            assert!(wide == other, "{name:?}: width 128 drew other bytes");
        }
    }
    // The narrow runs kept a cache of their own beside the shared one.
    if std::env::var_os("MESA_SHADER_CACHE_DISABLE").is_none() {
        assert!(cache.join("llvmpipe-width-128").is_dir());
    }
}

fn scenes() -> Vec<PathBuf> {
    let mut all: Vec<PathBuf> =
        std::fs::read_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes"))
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "toml"))
            .collect();
    all.sort();
    assert!(all.len() >= 12, "{all:?}");
    all
}

/// What a failed run printed last, for the message.
fn tail(out: &Output) -> String {
    let err = String::from_utf8_lossy(&out.stderr);
    let lines: Vec<&str> = err.lines().collect();
    lines[lines.len().saturating_sub(3)..].join(" | ")
}

#[test]
fn renders_of_the_shipped_scenes_exit_0_at_width_128() {
    let runs: usize = std::env::var("SHADE_EXIT_RUNS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(60);
    let scenes = scenes();
    let dir = temp_dir("exit-status");
    let mut failures = Vec::new();
    for i in 0..runs {
        let scene = &scenes[i % scenes.len()];
        let output = dir.join(format!("{i}.png"));
        let out = shade()
            .env(NARROW.0, NARROW.1)
            .env("MESA_SHADER_CACHE_DIR", dir.join("cache"))
            .arg("render")
            .arg(scene)
            .arg("-o")
            .arg(&output)
            .output()
            .unwrap();
        let written = image::open(&output).is_ok();
        if !out.status.success() || !written {
            failures.push(format!(
                "{}: {} (image written: {written}): {}",
                scene.display(),
                out.status,
                tail(&out)
            ));
        }
        let _ = std::fs::remove_file(&output);
    }
    assert!(
        failures.is_empty(),
        "{} of {runs} renders failed at width 128:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

/// `shade check` of the shipped scenes against `refs`, at width 128 when `narrow`.
fn check(dir: &Path, refs: &Path, out: &str, narrow: bool) -> Output {
    shade_at(narrow)
        .env("MESA_SHADER_CACHE_DIR", dir.join("cache"))
        .env_remove("SHADE_BLESS")
        .env_remove("CI")
        .arg("check")
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes"))
        .arg("--refs")
        .arg(refs)
        .arg("--out")
        .arg(dir.join(out))
        .args(if narrow { &[][..] } else { &["--bless"][..] })
        .output()
        .unwrap()
}

#[test]
fn a_batch_and_a_check_exit_0_at_width_128() {
    let dir = temp_dir("exit-status-long");
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    // References drawn on the default path; the narrow one must match them byte for byte.
    let refs = dir.join("refs");
    let out = check(&dir, &refs, "bless", false);
    assert!(
        out.status.success(),
        "bless: {}: {}",
        out.status,
        tail(&out)
    );
    for pass in 0..3 {
        let out = shade()
            .env(NARROW.0, NARROW.1)
            .arg("render")
            .arg(root.join("assets/scenes"))
            .arg("-o")
            .arg(dir.join(format!("batch-{pass}")))
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "batch {pass}: {}: {}",
            out.status,
            tail(&out)
        );
        let written = std::fs::read_dir(dir.join(format!("batch-{pass}")))
            .unwrap()
            .count();
        assert_eq!(written, scenes().len(), "batch {pass}");

        let out = check(&dir, &refs, &format!("check-{pass}"), true);
        assert!(
            out.status.success(),
            "check {pass}: {}: {}",
            out.status,
            tail(&out)
        );
        assert!(dir.join(format!("check-{pass}/index.html")).is_file());
        let text = std::fs::read_to_string(dir.join(format!("check-{pass}/results.json"))).unwrap();
        let results: serde_json::Value = serde_json::from_str(&text).unwrap();
        let cases = results["cases"].as_array().unwrap();
        assert_eq!(cases.len(), scenes().len(), "check {pass}");
        for case in cases {
            // Byte for byte what the default width drew.
            assert_eq!(case["figures"]["max_delta"], 0, "check {pass}: {case}");
        }
    }
}
