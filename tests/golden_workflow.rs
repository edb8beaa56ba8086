//! `shade::golden` from `cargo test` as a user's suite runs it: the bless confirmation is seen
//! through the test harness's capture, every check lands in `results.json`, `shade check
//! --merge` makes one HTML and JUnit report of them, `shade check --accept` takes a failing
//! test's actual image, and a collector lists every failure of a test at once.
//!
//! The user's test is `users_suite` below: it does nothing unless `SHADE_USER_SUITE` names a
//! folder, and the tests here run this very binary on it, as `cargo test` would.

mod common;

use common::output_text as said;

use std::path::{Path, PathBuf};
use std::process::Output;

use image::{Rgba, RgbaImage};
use shade::golden::{Checker, Tolerance};

/// A user's image: flat grey, with one pixel of `spot`.
fn image(spot: u8) -> RgbaImage {
    let mut img = RgbaImage::from_pixel(24, 16, Rgba([90, 90, 90, 255]));
    img.put_pixel(5, 5, Rgba([spot, 90, 90, 255]));
    img
}

/// The user's golden test: two images under `$SHADE_USER_SUITE/refs`, artefacts in `.../out`;
/// `SHADE_USER_SPOT` changes the second; `SHADE_USER_COLLECT` checks both before failing.
#[test]
fn users_suite() {
    let Some(dir) = std::env::var_os("SHADE_USER_SUITE").map(PathBuf::from) else {
        return;
    };
    let spot: u8 = std::env::var("SHADE_USER_SPOT").map_or(90, |s| s.parse().unwrap());
    let checker = Checker::new(dir.join("refs"))
        .output(dir.join("out"))
        .tolerance(Tolerance::DEFAULT)
        .adapter_info("the user's laptop")
        .backend("vulkan");
    if std::env::var_os("SHADE_USER_COLLECT").is_some() {
        let mut all = checker.collect();
        all.check("first", &image(spot));
        all.check("second", &image(spot));
        all.assert();
    } else {
        shade::assert_golden!(checker, "first", image(90));
        shade::assert_golden!(checker, "second", image(spot));
    }
}

/// Runs `users_suite` in this test binary (output captured, as `cargo test` does by default).
fn users_suite_run(dir: &Path, vars: &[(&str, &str)]) -> Output {
    let mut command = std::process::Command::new(std::env::current_exe().unwrap());
    command
        .args(["--exact", "users_suite", "--test-threads", "1"])
        .env("SHADE_USER_SUITE", dir)
        .env_remove("SHADE_BLESS")
        .env_remove("SHADE_USER_SPOT")
        .env_remove("SHADE_USER_COLLECT")
        .env_remove("CI");
    for (k, v) in vars {
        command.env(k, v);
    }
    command.output().unwrap()
}

fn results(dir: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(dir.join("out/results.json")).unwrap()).unwrap()
}

#[test]
fn a_cargo_test_suite_is_blessed_reported_merged_and_accepted() {
    let dir = common::temp_dir("user-suite");
    let refs = dir.join("refs");

    // A missing reference fails and says how to create it, in the harness's own output.
    let out = users_suite_run(&dir, &[]);
    assert!(!out.status.success());
    assert!(said(&out).contains("SHADE_BLESS=first"), "{}", said(&out));
    assert!(said(&out).contains("SHADE_BLESS=missing"), "{}", said(&out));

    // Blessing is confirmed even though the harness captures the test's output.
    let out = users_suite_run(&dir, &[("SHADE_BLESS", "missing")]);
    assert!(out.status.success(), "{}", said(&out));
    let stderr = String::from_utf8_lossy(&out.stderr);
    for name in ["first", "second"] {
        assert!(
            stderr.contains(&format!(
                "blessed `{name}`: new reference {}",
                refs.join(format!("{name}.png")).display()
            )),
            "{stderr}"
        );
    }
    assert_eq!(results(&dir)["cases"][0]["status"], "blessed");

    // A change fails, naming the reference, the actual image and both ways to take it.
    let out = users_suite_run(&dir, &[("SHADE_USER_SPOT", "250")]);
    assert!(!out.status.success());
    let text = said(&out);
    for needle in [
        refs.join("second.png").display().to_string(),
        dir.join("out/second.actual.png").display().to_string(),
        "SHADE_BLESS=second".to_owned(),
        format!("shade check --accept {} second", dir.join("out").display()),
    ] {
        assert!(text.contains(&needle), "{needle} in {text}");
    }
    let run = results(&dir);
    assert_eq!(run["cases"][0]["status"], "pass");
    assert_eq!(run["cases"][1]["status"], "fail");
    assert_eq!(run["adapter"], "the user's laptop");

    // `shade check --merge` makes the HTML and JUnit of the cargo-test goldens.
    let merged = dir.join("report");
    let junit = dir.join("junit.xml");
    let out = common::shade()
        .args(["check", "--merge"])
        .arg(dir.join("out"))
        .arg("--out")
        .arg(&merged)
        .arg("--junit")
        .arg(&junit)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1), "{}", said(&out));
    let html = std::fs::read_to_string(merged.join("index.html")).unwrap();
    assert!(html.contains("data-name=\"second\"") && html.contains("data-status=\"fail\""));
    assert!(std::fs::read_to_string(&junit)
        .unwrap()
        .contains("<failure "));

    // `shade check --accept` takes the failing test's actual image as the reference.
    let out = common::shade()
        .args(["check", "--accept"])
        .arg(dir.join("out"))
        .env_remove("CI")
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", said(&out));
    assert!(said(&out).contains("accepted `second`"), "{}", said(&out));
    assert!(users_suite_run(&dir, &[("SHADE_USER_SPOT", "250")])
        .status
        .success());

    // A collector checks both images and fails once, naming both.
    let out = users_suite_run(
        &dir,
        &[("SHADE_USER_SPOT", "20"), ("SHADE_USER_COLLECT", "1")],
    );
    assert!(!out.status.success());
    let text = said(&out);
    assert!(text.contains("2 golden checks failed"), "{text}");
    assert!(
        text.contains("`first`") && text.contains("`second`"),
        "{text}"
    );
}

#[test]
fn the_first_accept_of_a_new_suite_creates_its_folder_of_references() {
    let dir = common::temp_dir("first-accept");
    assert!(
        !users_suite_run(&dir, &[]).status.success(),
        "no references yet"
    );
    let refs = dir.join("refs");
    assert!(!refs.exists());
    // The run recorded an absolute folder that does not exist: named with --refs, it is made.
    // (`assert_golden!` stops at the first missing image: the second comes with the next run.)
    let accept = || {
        common::shade()
            .args(["check", "--accept"])
            .arg(dir.join("out"))
            .arg("--refs")
            .arg(&refs)
            .env_remove("CI")
            .output()
            .unwrap()
    };
    let out = accept();
    assert_eq!(out.status.code(), Some(0), "{}", said(&out));
    assert!(refs.join("first.png").is_file() && refs.join("first.png.json").is_file());
    assert!(
        !users_suite_run(&dir, &[]).status.success(),
        "the second is missing"
    );
    assert_eq!(accept().status.code(), Some(0));
    let out = users_suite_run(&dir, &[]);
    assert!(out.status.success(), "{}", said(&out));
}
