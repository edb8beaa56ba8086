//! `shade report --from`: the command reads a run's `report.json` (and `shadows.json` beside it)
//! and redoes the tables, findings, files and plots, with the budget it is given. The rows are
//! written here as a run writes them; the measurements themselves are tested inside the crate
//! (`src/report/tests.rs`, `src/report/shadows_tests.rs`).

use serde_json::{json, Value};

/// A sweep row as `report.json` holds it: the sphere at `segments`, in `mode`.
fn row(mode: &str, segments: u32, rmse: f64) -> Value {
    json!({
        "surface": "sphere", "mode": mode, "specular": "phong", "n": 32.0, "ks": 0.4,
        "lights": "directional", "segments": segments, "triangles": 2 * segments * segments,
        "vertices": segments * segments, "width": 96, "height": 96,
        "rmse": rmse, "max": 4.0 * rmse, "p99": 2.0 * rmse, "psnr": -20.0 * rmse.log10(),
        "rmse_interior": rmse, "flip": null, "covered": 5000, "gross_px": 0,
        "silhouette_px": 10, "silhouette": 0.002, "highlight": 0.9, "gpu_ms": null,
        "frame_ms": 1.0 + f64::from(segments) / 100.0, "first_ms": 20.0
    })
}

/// A shadow row as `shadows.json` holds it.
fn shadow_row(light: &str, resolution: u32, rmse: f64) -> Value {
    json!({
        "light": light, "filter": "hard", "resolution": resolution, "layers": 1,
        "width": 160, "height": 120, "rmse": rmse, "max": 0.5, "p99": 0.01,
        "psnr": -20.0 * rmse.log10(), "wrong": 0.001, "wrong_px": 19, "judged_px": 19_000,
        "floor_psnr": 60.0, "frame_ms": 2.0, "redrawn_ms": 2.5, "pass_ms": 0.5,
        "unshadowed_ms": 1.5, "first_ms": 30.0
    })
}

fn shade(args: &[&str], from: &std::path::Path, out: &std::path::Path) -> String {
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_shade"))
        .args(args)
        .arg("--from")
        .arg(from)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&run.stdout).into_owned();
    assert!(
        run.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&run.stderr)
    );
    stdout
}

#[test]
fn the_command_redoes_tables_files_and_plots_from_a_report() {
    let scratch = tempfile::tempdir().unwrap();
    let dir = scratch.path();
    let rows: Vec<Value> = ["flat", "gouraud", "phong"]
        .iter()
        .enumerate()
        .flat_map(|(i, mode)| {
            [8u32, 16, 32].map(|s| row(mode, s, 0.1 / f64::from(s) / (i as f64 + 1.0)))
        })
        .collect();
    let report = json!({ "adapter": "test adapter", "rows": rows });
    std::fs::write(dir.join("report.json"), report.to_string()).unwrap();

    let out = dir.join("again");
    let stdout = shade(
        &["report", "--budget", "35"],
        &dir.join("report.json"),
        &out,
    );
    assert!(
        stdout.contains("frame_ms") && stdout.contains("gouraud"),
        "no table: {stdout}"
    );
    assert!(
        stdout.contains("PSNR >= 35 dB"),
        "the budget is not applied: {stdout}"
    );
    for file in [
        "report.csv",
        "report.json",
        "findings.md",
        "error-vs-time-sphere.png",
        "error-vs-triangles-sphere.png",
    ] {
        assert!(out.join(file).is_file(), "{file} missing");
        assert!(stdout.contains(&format!("wrote {}", out.join(file).display())));
    }
    // Nothing of the parts the run did not measure.
    assert!(!out.join("shadows.csv").exists() && !out.join("texture.csv").exists());

    // `--no-table` keeps the findings.
    let quiet = shade(&["report", "--no-table"], &dir.join("report.json"), &out);
    assert!(
        !quiet.contains("frame_ms") && quiet.contains("PSNR >= 40 dB"),
        "{quiet}"
    );
}

#[test]
fn the_shadow_rows_beside_a_report_are_redone_too() {
    let scratch = tempfile::tempdir().unwrap();
    let dir = scratch.path();
    let report = json!({ "adapter": "test adapter", "rows": [] });
    std::fs::write(dir.join("report.json"), report.to_string()).unwrap();
    let shadows: Vec<Value> = ["spot", "point", "directional"]
        .iter()
        .flat_map(|l| [256u32, 2048].map(|r| shadow_row(l, r, 4.0 / f64::from(r))))
        .collect();
    std::fs::write(dir.join("shadows.json"), Value::Array(shadows).to_string()).unwrap();
    let out = dir.join("again");
    let stdout = shade(&["report"], &dir.join("report.json"), &out);
    assert!(
        stdout.contains("Shadows, point light") && stdout.contains("redrawn"),
        "{stdout}"
    );
    for file in ["shadows.csv", "shadows.json", "shadows-error-vs-time.png"] {
        assert!(out.join(file).is_file(), "{file} missing");
    }
}
