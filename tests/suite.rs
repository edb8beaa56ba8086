//! A golden suite's throughput machinery, as a CI user meets it: `shade check -j N` (lanes that
//! draw at once must not change a result), `--stats` (where the run's time went), the pipeline
//! cache folder shared by processes that run at once (and a damaged one), and
//! `shade bench --suite`.

mod common;

use std::path::Path;
use std::process::Output;

use common::{output_text as text, shade, small_scene, temp_dir};

fn check(args: &[&dyn AsRef<std::ffi::OsStr>]) -> Output {
    shade()
        .arg("check")
        .args(args.iter().map(|a| a.as_ref()))
        .env_remove("SHADE_BLESS")
        .env_remove("CI")
        .output()
        .unwrap()
}

/// Six small scenes of assets/scenes, with different features (so different pipelines).
fn scenes(dir: &Path) -> std::path::PathBuf {
    let scenes = dir.join("scenes");
    for (i, name) in [
        "light-point",
        "light-spot",
        "phong-vs-blinn",
        "exponent-sweep",
        "cube-ambient",
        "multiple-lights",
    ]
    .iter()
    .enumerate()
    {
        small_scene(&scenes, name, name, 0.01 * i as f64);
    }
    scenes
}

/// Blesses every scene of `scenes` into `refs`.
fn bless(scenes: &Path, refs: &Path, out: &Path) {
    let run = check(&[&scenes, &"--refs", &refs, &"--out", &out, &"--bless=all"]);
    assert_eq!(run.status.code(), Some(0), "{}", text(&run));
}

/// Each case of `out/results.json` without its timing: name, status, message and figures.
fn cases(out: &Path) -> Vec<serde_json::Value> {
    let results: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("results.json")).unwrap()).unwrap();
    results["cases"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            serde_json::json!({
                "name": c["name"], "status": c["status"], "message": c["message"],
                "figures": c["figures"],
            })
        })
        .collect()
}

#[test]
fn lanes_change_no_result_and_no_byte() {
    let dir = temp_dir("suite-lanes");
    let scenes = scenes(&dir);
    let refs = dir.join("refs");
    bless(&scenes, &refs, &dir.join("b"));
    // One reference made wrong where a lit surface is: that case fails, the others pass.
    let wrong = refs.join("light-spot.png");
    let mut image = image::open(&wrong).unwrap().to_rgba8();
    for x in 20..60 {
        image.put_pixel(x, 40, image::Rgba([255, 0, 255, 255]));
    }
    image.save(&wrong).unwrap();
    let mut runs = Vec::new();
    for jobs in ["1", "2", "3"] {
        let out = dir.join(format!("out-{jobs}"));
        let run = check(&[&scenes, &"--refs", &refs, &"--out", &out, &"-j", &jobs]);
        assert_eq!(run.status.code(), Some(1), "-j {jobs}: {}", text(&run));
        let actual = std::fs::read(out.join("light-spot.actual.png")).unwrap();
        runs.push((jobs, cases(&out), actual));
    }
    // In name order: cube-ambient, exponent-sweep, light-point, light-spot, ...
    let statuses: Vec<_> = runs[0].1.iter().map(|c| c["status"].clone()).collect();
    let expected = ["pass", "pass", "pass", "fail", "pass", "pass"].map(serde_json::Value::from);
    assert_eq!(statuses, expected, "{:?}", runs[0].1);
    for (jobs, cases, actual) in &runs[1..] {
        assert_eq!(cases, &runs[0].1, "-j {jobs} judged otherwise than -j 1");
        assert_eq!(actual, &runs[0].2, "-j {jobs} drew other bytes than -j 1");
    }
}

#[test]
fn stats_split_the_run() {
    let dir = temp_dir("suite-stats");
    let scenes = scenes(&dir);
    let refs = dir.join("refs");
    let out = dir.join("out");
    bless(&scenes, &refs, &out);
    let run = check(&[
        &scenes, &"--refs", &refs, &"--out", &out, &"--stats", &"-j", &"2",
    ]);
    assert_eq!(run.status.code(), Some(0), "{}", text(&run));
    let stderr = String::from_utf8_lossy(&run.stderr);
    let line = stderr.lines().rev().find(|l| l.starts_with('{')).unwrap();
    let stats: serde_json::Value = serde_json::from_str(line).unwrap();
    assert_eq!(stats["scenes"], 6);
    assert_eq!(stats["lanes"], 2);
    assert!(stats["pipelines"].as_u64().unwrap() >= 6, "{stats}");
    for part in ["load_s", "prepare_s", "readback_s", "report_s"] {
        assert!(stats[part].as_f64().unwrap() >= 0.0, "{part}: {stats}");
    }
    if !stats["peak_mb"].is_null() {
        assert!(stats["peak_mb"].as_f64().unwrap() > 0.0, "{stats}");
    }
    for part in ["seconds", "compile_s", "draw_s", "compare_s"] {
        assert!(stats[part].as_f64().unwrap() > 0.0, "{part}: {stats}");
    }
}

#[test]
fn a_pipeline_cache_folder_is_shared_by_processes_at_once_and_survives_damage() {
    let dir = temp_dir("suite-store");
    let scenes = scenes(&dir);
    let (refs, store) = (dir.join("refs"), dir.join("pipelines"));
    bless(&scenes, &refs, &dir.join("b"));
    let run = |out: &str| {
        shade()
            .args(["check".as_ref(), scenes.as_os_str(), "--refs".as_ref()])
            .arg(&refs)
            .arg("--out")
            .arg(dir.join(out))
            .arg("--pipeline-cache")
            .arg(&store)
            .env_remove("CI")
            .spawn()
            .unwrap()
    };
    for round in 0..3 {
        let (a, b) = (run("a"), run("b"));
        for child in [a, b] {
            let done = child.wait_with_output().unwrap();
            assert_eq!(done.status.code(), Some(0), "round {round}");
        }
    }
    // (No folder at all where the backend keeps no cache.)
    let files: Vec<_> = std::fs::read_dir(&store)
        .map(|d| d.map(|e| e.unwrap().path()).collect())
        .unwrap_or_default();
    // Vulkan only (GL keeps no cache): one store file, whole, and no temporary file left over.
    let info = shade().arg("info").output().unwrap();
    if String::from_utf8_lossy(&info.stdout).contains("Vulkan") {
        assert_eq!(files.len(), 1, "{files:?}");
        let bytes = std::fs::read(&files[0]).unwrap();
        assert_eq!(&bytes[..8], b"SHADEPC1");
        let len = u64::from_le_bytes(bytes[8..16].try_into().unwrap());
        assert_eq!(len as usize, bytes.len() - 24);
        // Cut short: ignored (the run passes) and written whole again.
        std::fs::write(&files[0], &bytes[..bytes.len() - 5]).unwrap();
        let again = run("c").wait_with_output().unwrap();
        assert_eq!(again.status.code(), Some(0));
        assert_eq!(std::fs::read(&files[0]).unwrap().len(), bytes.len());
    } else {
        assert!(files.is_empty(), "{files:?}");
    }
}

#[test]
fn bench_suite_times_one_process_against_one_per_scene_on_copies() {
    let dir = temp_dir("suite-bench");
    let scenes = scenes(&dir);
    let run = shade()
        .args(["bench", "--suite"])
        .arg(&scenes)
        .args(["--copies", "2", "--cold-runs", "1", "--json"])
        .env_remove("CI")
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(0), "{}", text(&run));
    let report: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    let suite = &report["suite"];
    // Two copies side by side, each scene renamed, each passing its own blessed reference.
    assert_eq!(
        (&suite["scenes"], &suite["copies"]),
        (&12.into(), &2.into())
    );
    assert_eq!(suite["passed"], true, "its own blessed references");
    let (together, apart) = (
        suite["together_s"]["median"].as_f64().unwrap(),
        suite["apart_s"]["median"].as_f64().unwrap(),
    );
    assert!(together > 0.0 && apart > together, "{suite}");
    // One run: the ratio of its pair.
    assert!((suite["speedup"].as_f64().unwrap() - apart / together).abs() < 1e-9);
    assert!(
        suite["split"]["compile_s"].as_f64().unwrap() > 0.0,
        "{suite}"
    );
    let choice = suite["choice"].as_str().unwrap();
    let (s, g) = (
        suite["specialised_s"]["median"].as_f64().unwrap(),
        suite["general_s"]["median"].as_f64().unwrap(),
    );
    assert_eq!(choice, if s <= g { "specialised" } else { "general" });
}

#[test]
fn no_lanes_and_copies_of_model_files_are_refused() {
    let dir = temp_dir("suite-refused");
    let scenes = scenes(&dir);
    let run = check(&[&scenes, &"--refs", &dir.join("refs"), &"-j", &"0"]);
    assert_eq!(run.status.code(), Some(2), "{}", text(&run));
    assert!(text(&run).contains("-j 0"), "{}", text(&run));
    // A model file beside the scenes: copies would rename it under the scene files naming it.
    let models = dir.join("models");
    std::fs::create_dir_all(&models).unwrap();
    std::fs::copy(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/common-3d-test-models/teapot.obj"),
        models.join("teapot.obj"),
    )
    .unwrap();
    let bench = shade()
        .args(["bench", "--suite"])
        .arg(&models)
        .args(["--copies", "2", "--cold-runs", "1"])
        .output()
        .unwrap();
    assert_eq!(bench.status.code(), Some(2), "{}", text(&bench));
    assert!(text(&bench).contains("model file"), "{}", text(&bench));
}
