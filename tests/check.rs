//! `shade check` as a CI script runs it: a folder of scenes against a folder of references, exit
//! codes, blessing (and its refusal under CI), artefacts, JUnit XML, the HTML report loaded in a
//! real browser (headless Chromium: every case listed, every image decoded), and shards that
//! cover every scene once and merge into the unsharded report.

mod common;
#[path = "check/workflow.rs"]
mod workflow;

use std::path::Path;
use std::process::Output;

use common::{browser_dom, output_text as text, shade, small_scene, temp_dir};

fn check(args: &[&std::ffi::OsStr], ci: bool) -> Output {
    let mut command = shade();
    command.arg("check").args(args).env_remove("SHADE_BLESS");
    if ci {
        command.env("CI", "true");
    } else {
        command.env_remove("CI");
    }
    command.output().unwrap()
}

fn os<S: AsRef<std::ffi::OsStr> + ?Sized>(s: &S) -> &std::ffi::OsStr {
    s.as_ref()
}

fn results(dir: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(dir.join("results.json")).unwrap()).unwrap()
}

/// `(name, status)` of every case in `dir/results.json`, in order.
fn statuses(dir: &Path) -> Vec<(String, String)> {
    results(dir)["cases"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            (
                c["name"].as_str().unwrap().to_owned(),
                c["status"].as_str().unwrap().to_owned(),
            )
        })
        .collect()
}

/// The number in `attribute="N"` on the page's body.
fn body_count(dom: &str, attribute: &str) -> usize {
    let key = format!("{attribute}=\"");
    let start = dom
        .find(&key)
        .unwrap_or_else(|| panic!("no {attribute} in the DOM"))
        + key.len();
    dom[start..].split('"').next().unwrap().parse().unwrap()
}

#[test]
fn a_folder_is_checked_blessed_and_reported() {
    let dir = temp_dir("check");
    let scenes = dir.join("scenes");
    for name in ["light-point", "light-spot", "phong-vs-blinn"] {
        small_scene(&scenes, name, name, 0.0);
    }
    let (refs, out, junit) = (dir.join("refs"), dir.join("out"), dir.join("junit.xml"));
    let args = [os(&scenes), os("--refs"), os(&refs), os("--out"), os(&out)];

    // No references yet: every scene fails as missing, and nothing is written to refs.
    let run = check(&args, false);
    assert_eq!(run.status.code(), Some(1), "{}", text(&run));
    assert!(
        text(&run).contains("3 missing references"),
        "{}",
        text(&run)
    );
    assert!(!refs.exists());

    // --bless under CI is refused before anything is rendered.
    let bless = [&args[..], &[os("--bless")]].concat();
    let run = check(&bless, true);
    assert_eq!(run.status.code(), Some(2), "{}", text(&run));
    assert!(text(&run).contains("refusing to bless"), "{}", text(&run));
    assert!(!refs.exists());

    // Blessing names each reference it writes.
    let run = check(&bless, false);
    assert_eq!(run.status.code(), Some(0), "{}", text(&run));
    for name in ["light-point", "light-spot", "phong-vs-blinn"] {
        assert!(
            text(&run).contains(&format!("blessed `{name}`: new reference")),
            "{}",
            text(&run)
        );
        assert!(refs.join(format!("{name}.png")).is_file());
    }
    let run = check(&args, false);
    assert_eq!(run.status.code(), Some(0), "{}", text(&run));
    assert!(text(&run).contains("3 scenes: 3 passed"), "{}", text(&run));

    // One scene changed, one reference gone: a failure, a missing reference and a pass.
    small_scene(&scenes, "light-point", "light-point", 0.6);
    std::fs::remove_file(refs.join("phong-vs-blinn.png")).unwrap();
    let with_junit = [&args[..], &[os("--junit"), os(&junit)]].concat();
    let run = check(&with_junit, false);
    assert_eq!(run.status.code(), Some(1), "{}", text(&run));
    assert_eq!(
        statuses(&out),
        [
            ("light-point".to_owned(), "fail".to_owned()),
            ("light-spot".to_owned(), "pass".to_owned()),
            ("phong-vs-blinn".to_owned(), "missing".to_owned()),
        ]
    );
    for file in [
        "light-point.actual.png",
        "light-point.diff.png",
        "light-point.reference.png",
        "light-point.report.json",
        "phong-vs-blinn.actual.png",
        "index.html",
    ] {
        assert!(out.join(file).is_file(), "{file} missing");
    }
    assert!(!out.join("light-spot.actual.png").exists());
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("light-point.report.json")).unwrap())
            .unwrap();
    assert!(
        report["adapter_info"]
            .as_str()
            .unwrap()
            .contains("llvmpipe"),
        "{report}"
    );
    let xml = std::fs::read_to_string(&junit).unwrap();
    assert_eq!(xml.matches("<testcase ").count(), 3, "{xml}");
    assert_eq!(xml.matches("<failure ").count(), 2, "{xml}");
    assert!(xml.contains("tests=\"3\" failures=\"2\""), "{xml}");
    assert!(xml.contains("max channel delta"), "{xml}");

    // The report in a real browser: failures first, every case listed, every image decoded.
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    assert!(
        !html.contains("http://") && !html.contains("https://"),
        "fetches"
    );
    let fail = html.find("data-status=\"fail\"").unwrap();
    let missing = html.find("data-status=\"missing\"").unwrap();
    let passed = html.find("class=\"passed\"").unwrap();
    assert!(fail < missing && missing < passed);
    if let Some(dom) = browser_dom(&out.join("index.html"), "") {
        for name in ["light-point", "light-spot", "phong-vs-blinn"] {
            assert!(dom.contains(&format!("data-name=\"{name}\"")), "{name}");
        }
        let total = body_count(&dom, "data-images-total");
        // The failure: reference, actual, heat map and the slider's two; the missing one: actual.
        assert_eq!(total, 6, "{total} images");
        assert_eq!(body_count(&dom, "data-images-decoded"), total, "{dom}");
        assert!(!dom.contains("data-decoded=\"no\""));
        // The check can fail: an image the page cannot load is counted as not decoded.
        let diff = out.join("light-point.diff.png");
        let kept = std::fs::read(&diff).unwrap();
        std::fs::write(&diff, b"not a png").unwrap();
        let broken = browser_dom(&out.join("index.html"), "").unwrap();
        assert_eq!(body_count(&broken, "data-images-decoded"), total - 1);
        assert!(broken.contains("data-decoded=\"no\""));
        std::fs::write(&diff, kept).unwrap();
    }

    // --force blesses under CI, and says what changed.
    let forced = [&bless[..], &[os("--force")]].concat();
    let run = check(&forced, true);
    assert_eq!(run.status.code(), Some(0), "{}", text(&run));
    assert!(
        text(&run).contains("blessed `light-point`: changed reference"),
        "{}",
        text(&run)
    );
    assert!(text(&run).contains("blessed `phong-vs-blinn`: new reference"));
    assert!(
        !text(&run).contains("blessed `light-spot`"),
        "{}",
        text(&run)
    );
}

#[test]
fn shards_cover_every_scene_once_and_merge_into_the_whole() {
    let dir = temp_dir("shards");
    let scenes = dir.join("scenes");
    let names: Vec<String> = (0..9).map(|i| format!("sphere-{i}")).collect();
    for (i, name) in names.iter().enumerate() {
        small_scene(&scenes, "light-point", name, 0.1 * i as f64);
    }
    let refs = dir.join("refs");
    let base = |out: &Path| {
        vec![
            os(&scenes).to_owned(),
            "--refs".into(),
            refs.clone().into(),
            "--out".into(),
            out.into(),
        ]
    };
    let all = dir.join("all");
    let run = check(
        &[&base(&all)[..], &["--bless".into()]]
            .concat()
            .iter()
            .map(|s| s.as_os_str())
            .collect::<Vec<_>>(),
        false,
    );
    assert_eq!(run.status.code(), Some(0), "{}", text(&run));
    // Two scenes change, so the merged report carries failures with their images.
    small_scene(&scenes, "light-point", "sphere-2", 0.8);
    small_scene(&scenes, "light-point", "sphere-7", -0.8);
    let run = check(
        &base(&all).iter().map(|s| s.as_os_str()).collect::<Vec<_>>(),
        false,
    );
    assert_eq!(run.status.code(), Some(1), "{}", text(&run));
    let whole = statuses(&all);
    assert_eq!(whole.len(), 9);

    let mut covered = Vec::new();
    let mut shard_dirs = Vec::new();
    for k in 1..=3 {
        let out = dir.join(format!("shard-{k}"));
        let shard = format!("{k}/3");
        let args: Vec<std::ffi::OsString> =
            [&base(&out)[..], &["--shard".into(), shard.into()]].concat();
        let run = check(
            &args.iter().map(|s| s.as_os_str()).collect::<Vec<_>>(),
            false,
        );
        assert!(matches!(run.status.code(), Some(0 | 1)), "{}", text(&run));
        covered.extend(statuses(&out));
        shard_dirs.push(out);
    }
    covered.sort();
    assert_eq!(
        covered, whole,
        "the shards together are the whole, each scene once"
    );

    let merged = dir.join("merged");
    let junit = dir.join("merged.xml");
    let mut args = vec![os("--merge")];
    args.extend(shard_dirs.iter().map(os));
    args.extend([os("--out"), os(&merged), os("--junit"), os(&junit)]);
    let run = check(&args, false);
    assert_eq!(run.status.code(), Some(1), "{}", text(&run));
    assert_eq!(statuses(&merged), whole);
    // The same figures as the unsharded run.
    let figures = |dir: &Path| -> Vec<serde_json::Value> {
        results(dir)["cases"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c["figures"].clone())
            .collect()
    };
    assert_eq!(figures(&merged), figures(&all));
    assert_eq!(
        std::fs::read_to_string(&junit)
            .unwrap()
            .matches("<failure ")
            .count(),
        2
    );
    // The merged folder holds its images itself: it can be uploaded alone.
    for case in results(&merged)["cases"].as_array().unwrap() {
        for image in case["images"].as_object().unwrap().values() {
            if let Some(file) = image.as_str() {
                assert!(!file.contains('/') && merged.join(file).is_file(), "{file}");
            }
        }
    }
    if let Some(dom) = browser_dom(&merged.join("index.html"), "") {
        let total = body_count(&dom, "data-images-total");
        assert_eq!(total, 2 * 5, "{total}");
        assert_eq!(body_count(&dom, "data-images-decoded"), total, "{dom}");
    }
    // Overlapping shards are refused.
    let run = check(
        &[
            os("--merge"),
            os(&shard_dirs[0]),
            os(&shard_dirs[0]),
            os("--out"),
            os(&merged),
        ],
        false,
    );
    assert_eq!(run.status.code(), Some(2), "{}", text(&run));
}

#[test]
fn bad_input_exits_2_naming_the_problem() {
    let dir = temp_dir("check-bad");
    let scenes = dir.join("scenes");
    small_scene(&scenes, "light-point", "a", 0.0);
    let refs = dir.join("refs");
    for (args, says) in [
        (
            vec![os(&dir.join("nothing.toml")), os("--refs"), os(&refs)],
            "nothing.toml",
        ),
        (
            vec![
                os(&scenes),
                os("--refs"),
                os(&refs),
                os("--max-bad-fraction"),
                os("2"),
            ],
            "--max-bad-fraction 2: must lie in 0.0..=1.0",
        ),
        (
            vec![
                os(&scenes),
                os("--refs"),
                os(&refs),
                os("--shard"),
                os("4/3"),
            ],
            "K/N",
        ),
        (vec![os(&scenes)], "--refs"),
    ] {
        let run = check(&args, false);
        assert_eq!(run.status.code(), Some(2), "{args:?}: {}", text(&run));
        assert!(text(&run).contains(says), "{args:?}: {}", text(&run));
    }
    // Two scenes of one name in two folders would share a reference.
    small_scene(&dir.join("other"), "light-spot", "a", 0.0);
    let run = check(
        &[os(&scenes), os(&dir.join("other")), os("--refs"), os(&refs)],
        false,
    );
    assert_eq!(run.status.code(), Some(2), "{}", text(&run));
    assert!(
        text(&run).contains("two scenes named `a`"),
        "{}",
        text(&run)
    );
}
