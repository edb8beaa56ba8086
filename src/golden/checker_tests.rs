use super::*;
use crate::golden::results::{Results, Status};
use crate::golden::test_util::{pattern, TempDir};
use crate::golden::{GoldenError, Provenance};
use image::Rgba;

fn setup(tag: &str) -> (TempDir, Checker) {
    let tmp = TempDir::new(tag);
    let checker = Checker::new(tmp.0.join("refs"))
        .output(tmp.0.join("out"))
        .bless(BlessPolicy::NEVER)
        .adapter_info("test adapter".to_owned());
    (tmp, checker)
}

fn files_in(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = match std::fs::read_dir(dir) {
        Ok(rd) => rd
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            // The check's record (record.rs), the references' sidecars and the FLIP map (feature
            // `flip`) are tested apart.
            .filter(|n| {
                !n.ends_with(".case.json")
                    && n != "results.json"
                    && !n.ends_with(".png.json")
                    && !n.ends_with(".flip.png")
            })
            .collect(),
        Err(_) => Vec::new(),
    };
    names.sort();
    names
}

fn bless(checker: &Checker, name: &str, image: &RgbaImage) {
    checker
        .clone()
        .bless(BlessPolicy::names([name]))
        .check(name, image)
        .expect("bless");
}

#[test]
fn missing_reference_errors_and_writes_no_reference() {
    let (tmp, checker) = setup("missing");
    let img = pattern(8, 8);
    let err = checker.check("scene-1", &img).unwrap_err();
    match &err {
        GoldenError::MissingReference { name, path, hint } => {
            assert_eq!(name, "scene-1");
            assert_eq!(path, &tmp.0.join("refs").join("scene-1.png"));
            assert!(hint.contains("SHADE_BLESS=scene-1"), "{hint}");
            assert!(hint.contains("SHADE_BLESS=1"), "{hint}");
        }
        other => panic!("unexpected {other:?}"),
    }
    assert!(err.to_string().contains("scene-1.actual.png"), "{err}");
    assert!(files_in(&tmp.0.join("refs")).is_empty());
    assert_eq!(files_in(&tmp.0.join("out")), vec!["scene-1.actual.png"]);
    let written = load_png(&tmp.0.join("out").join("scene-1.actual.png")).unwrap();
    assert_eq!(written, img);
}

#[test]
fn bless_writes_a_reference_that_then_passes() {
    let (tmp, checker) = setup("bless");
    let img = pattern(33, 17);
    let report = checker
        .clone()
        .bless(BlessPolicy::ALL)
        .check("lit_sphere", &img)
        .unwrap();
    assert!(report.passed, "no old reference: compared with itself");
    assert_eq!(files_in(&tmp.0.join("refs")), vec!["lit_sphere.png"]);
    assert_eq!(
        load_png(&checker.reference_path("lit_sphere")).unwrap(),
        img,
        "lossless"
    );
    let report = checker
        .clone()
        .tolerance(Tolerance::EXACT)
        .check("lit_sphere", &img)
        .unwrap();
    assert!(report.passed && report.max_delta == 0);
    assert!(files_in(&tmp.0.join("out")).is_empty());
}

#[test]
fn bless_overwrites_and_reports_against_the_old_reference() {
    let (tmp, checker) = setup("rebless");
    let old = pattern(16, 16);
    bless(&checker, "s", &old);
    let mut new = old.clone();
    new.put_pixel(4, 5, Rgba([0, 0, 0, 255]));
    let report = checker
        .clone()
        .bless(BlessPolicy::names(["other", "s"]))
        .check("s", &new)
        .unwrap();
    assert!(!report.passed);
    assert_eq!(report.bad_bbox, Some([4, 5, 4, 5]));
    assert_eq!(load_png(&checker.reference_path("s")).unwrap(), new);
    assert_eq!(
        files_in(&tmp.0.join("refs")),
        vec!["s.png"],
        "no temp files"
    );
    // A policy naming other images does not bless this one.
    let err = checker
        .clone()
        .bless(BlessPolicy::names(["other"]))
        .check("s", &old)
        .unwrap_err();
    assert!(matches!(err, GoldenError::Mismatch { .. }), "{err:?}");
}

#[test]
fn bless_refused_under_ci() {
    let (tmp, checker) = setup("ci");
    let err = checker
        .clone()
        .bless(BlessPolicy::ALL.in_ci(true))
        .check("x", &pattern(4, 4))
        .unwrap_err();
    assert!(
        matches!(&err, GoldenError::BlessInCi { name } if name == "x"),
        "{err:?}"
    );
    assert!(err.to_string().contains("CI"));
    assert!(files_in(&tmp.0.join("refs")).is_empty());
    // CI without blessing is an ordinary check.
    let err = checker
        .clone()
        .bless(BlessPolicy::NEVER.in_ci(true))
        .check("x", &pattern(4, 4))
        .unwrap_err();
    assert!(matches!(err, GoldenError::MissingReference { .. }));
}

#[test]
fn mismatch_writes_three_artefacts_named_in_the_message() {
    let (tmp, checker) = setup("mismatch");
    let img = pattern(20, 10);
    bless(&checker, "cube", &img);
    let mut changed = img.clone();
    changed.put_pixel(7, 3, Rgba([255, 0, 0, 255]));
    let err = checker.check("cube", &changed).unwrap_err();
    let msg = err.to_string();
    let GoldenError::Mismatch {
        name,
        report,
        reference,
        actual,
        diff,
        report_json,
    } = err
    else {
        panic!("expected Mismatch, got {msg}");
    };
    assert_eq!(name, "cube");
    assert!(!report.passed);
    assert_eq!(&*reference, tmp.0.join("refs").join("cube.png").as_path());
    assert!(msg.contains(&reference.display().to_string()), "{msg}");
    // The hint follows the environment the message is shown in (CI machines set `CI`): both
    // forms are tested in `the_fix_hint_blesses_locally_and_downloads_under_ci`.
    let out = tmp.0.join("out");
    let ci = BlessPolicy::from_env().ci;
    assert!(
        msg.contains(&crate::golden::defaults::fix_hint("cube", &out, ci, false)),
        "{msg}"
    );
    assert!(msg.contains("shade check --accept"), "{msg}");
    assert_eq!(actual, out.join("cube.actual.png"));
    assert_eq!(diff, out.join("cube.diff.png"));
    assert_eq!(report_json, out.join("cube.report.json"));
    for p in [&actual, &diff, &report_json] {
        assert!(p.is_file(), "{}", p.display());
        assert!(msg.contains(&p.display().to_string()), "{msg}");
    }
    assert!(msg.contains("hard_max"), "{msg}");
    assert!(msg.contains("max channel delta"), "{msg}");
    assert_eq!(load_png(&actual).unwrap(), changed);
    let heat = load_png(&diff).unwrap();
    // The 20 × 10 map at the top left, the legend below it (and widened for it).
    assert!(
        heat.width() >= 20 && heat.height() > 10,
        "{:?}",
        heat.dimensions()
    );
    assert_ne!(
        heat.get_pixel(7, 3).0[0],
        heat.get_pixel(7, 3).0[2],
        "hot, not grey"
    );
    assert_eq!(heat.get_pixel(0, 0).0[0], heat.get_pixel(0, 0).0[2], "grey");
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&report_json).unwrap()).unwrap();
    assert_eq!(json["name"], "cube");
    assert_eq!(json["adapter_info"], "test adapter");
    assert_eq!(json["tolerance"]["hard_max"], 32);
    assert_eq!(json["report"]["max_delta"], report.max_delta);
    assert_eq!(json["report"]["passed"], false);
    assert_eq!(json["report"]["worst"][0]["x"], 7);
    assert!(json["failures"][0].as_str().unwrap().contains("hard_max"));
    // The reference was left alone.
    assert_eq!(load_png(&checker.reference_path("cube")).unwrap(), img);
}

#[test]
fn pass_removes_stale_artefacts() {
    let (tmp, checker) = setup("stale");
    let img = pattern(12, 12);
    bless(&checker, "t", &img);
    let mut changed = img.clone();
    changed.put_pixel(0, 0, Rgba([0, 0, 0, 0]));
    checker.check("t", &changed).unwrap_err();
    // An unrelated file must survive.
    std::fs::write(tmp.0.join("out").join("keep.txt"), "x").unwrap();
    assert_eq!(
        files_in(&tmp.0.join("out")),
        vec![
            "keep.txt",
            "t.actual.png",
            "t.diff.png",
            "t.reference.png",
            "t.report.json"
        ]
    );
    assert!(checker.check("t", &img).unwrap().passed);
    assert_eq!(files_in(&tmp.0.join("out")), vec!["keep.txt"]);
}

#[test]
fn invalid_names_are_rejected_and_nothing_written() {
    let (tmp, checker) = setup("names");
    let all = checker.clone().bless(BlessPolicy::ALL);
    for bad in ["", "a/b", "../x", "a b", "x\\y", ".hidden", "é", "a:b"] {
        let err = all.check(bad, &pattern(2, 2)).unwrap_err();
        assert!(
            matches!(&err, GoldenError::InvalidName { name, .. } if name == bad),
            "{bad:?}: {err:?}"
        );
    }
    assert!(!tmp.0.join("refs").exists() && !tmp.0.join("out").exists());
    for good in ["a", "A-b_c.1", "x..y"] {
        all.check(good, &pattern(2, 2)).unwrap();
    }
}

#[test]
fn corrupt_reference_is_a_decode_error() {
    let (tmp, checker) = setup("corrupt");
    std::fs::create_dir_all(tmp.0.join("refs")).unwrap();
    std::fs::write(checker.reference_path("bad"), b"not a png").unwrap();
    let err = checker.check("bad", &pattern(2, 2)).unwrap_err();
    assert!(
        matches!(&err, GoldenError::Decode { path, .. } if path.ends_with("bad.png")),
        "{err:?}"
    );
}

#[test]
fn reference_is_best_compressed_png() {
    let (_tmp, checker) = setup("compress");
    let img = RgbaImage::from_pixel(256, 256, Rgba([9, 99, 199, 255]));
    bless(&checker, "flat", &img);
    let bytes = std::fs::read(checker.reference_path("flat")).unwrap();
    assert_eq!(&bytes[1..4], b"PNG");
    assert!(bytes.len() < 4096, "{} bytes", bytes.len());
}

#[test]
fn size_mismatch_is_a_mismatch() {
    let (_tmp, checker) = setup("size");
    bless(&checker, "s", &pattern(8, 8));
    let err = checker.check("s", &pattern(9, 8)).unwrap_err();
    assert!(err.to_string().contains("size mismatch"), "{err}");
}

#[test]
fn macro_returns_report_on_pass() {
    let (_tmp, checker) = setup("macro-pass");
    let img = pattern(5, 5);
    bless(&checker, "m", &img);
    let report = crate::assert_golden!(checker, "m", img);
    assert!(report.passed);
    let report = crate::assert_golden!(&checker, "m", &img,);
    assert_eq!(report.width, 5);
}

#[test]
#[should_panic(expected = "does not match its reference")]
fn macro_panics_with_the_message() {
    let (_tmp, checker) = setup("macro-fail");
    bless(&checker, "m", &pattern(5, 5));
    let _ = crate::assert_golden!(checker, "m", pattern(5, 6));
}

#[test]
fn every_check_is_recorded_in_results_json() {
    let (tmp, checker) = setup("record");
    let out = tmp.0.join("out");
    let img = pattern(8, 8);
    bless(&checker, "kept", &img);
    checker.check("kept", &img).unwrap();
    checker.check("new", &img).unwrap_err();
    let mut changed = img.clone();
    changed.put_pixel(1, 1, Rgba([255, 0, 0, 255]));
    bless(&checker, "broken", &img);
    checker.check("broken", &changed).unwrap_err();
    let results = Results::read(&out).unwrap();
    let status: Vec<(&str, Status)> = results
        .cases
        .iter()
        .map(|c| (c.name.as_str(), c.status))
        .collect();
    assert_eq!(
        status,
        [
            ("broken", Status::Fail),
            ("kept", Status::Pass),
            ("new", Status::Missing)
        ]
    );
    assert_eq!(results.adapter, "test adapter");
    let broken = &results.cases[0];
    assert_eq!(broken.images.actual.as_deref(), Some("broken.actual.png"));
    assert_eq!(
        broken.images.reference.as_deref(),
        Some("broken.reference.png")
    );
    assert!(out.join("broken.reference.png").is_file());
    assert!(broken.fix.as_deref().unwrap().contains("--accept"));
    assert_eq!(
        results.refs.as_deref(),
        Some(tmp.0.join("refs").canonicalize().unwrap().to_str().unwrap())
    );
    // Recording off: nothing new.
    checker
        .clone()
        .record(false)
        .check("quiet", &img)
        .unwrap_err();
    assert!(Results::read(&out)
        .unwrap()
        .cases
        .iter()
        .all(|c| c.name != "quiet"));
}

#[test]
fn a_backend_prefers_its_variant_and_blesses_beside_another_backends_base() {
    let (tmp, checker) = setup("variants");
    let refs = tmp.0.join("refs");
    let vulkan = checker.clone().backend("vulkan");
    let gl = checker.clone().backend("gl");
    let img = pattern(8, 8);
    bless(&vulkan, "cube", &img);
    assert_eq!(files_in(&refs), ["cube.png"]);
    let side = Provenance::read(&refs.join("cube.png")).unwrap().unwrap();
    assert_eq!(side.backend.as_deref(), Some("vulkan"));
    assert_eq!(side.adapter.as_deref(), Some("test adapter"));
    let mut other = img.clone();
    other.put_pixel(2, 2, Rgba([255, 255, 0, 255]));
    // GL differs; blessing on GL writes its own variant and keeps Vulkan's.
    gl.check("cube", &other).unwrap_err();
    bless(&gl, "cube", &other);
    assert_eq!(files_in(&refs), ["cube.png", "cube@gl.png"]);
    assert_eq!(gl.reference_path("cube"), refs.join("cube@gl.png"));
    assert!(gl.check("cube", &other).unwrap().passed);
    assert!(vulkan.check("cube", &img).unwrap().passed);
    assert!(vulkan.check("cube", &other).is_err());
}

#[test]
fn accept_refuses_another_adapters_reference_unless_forced() {
    let (tmp, checker) = setup("accept");
    let img = pattern(8, 8);
    let laptop = checker.clone().adapter_info("laptop GPU").backend("vulkan");
    let ci = checker.clone().adapter_info("lavapipe").backend("vulkan");
    bless(&laptop, "cube", &img);
    let mut from_ci = img.clone();
    from_ci.put_pixel(0, 0, Rgba([1, 2, 3, 255]));
    let err = ci.accept("cube", &from_ci, false).unwrap_err();
    assert!(matches!(err, GoldenError::OtherAdapter { .. }), "{err}");
    assert!(err.to_string().contains("laptop GPU") && err.to_string().contains("--force"));
    assert_eq!(load_png(&tmp.0.join("refs/cube.png")).unwrap(), img);
    let written = ci.accept("cube", &from_ci, true).unwrap();
    assert_eq!(load_png(&written).unwrap(), from_ci);
    // Now the reference is lavapipe's: accepting again needs no force.
    ci.accept("cube", &img, false).unwrap();
    // A new name is simply written.
    assert_eq!(
        ci.accept("sphere", &img, false).unwrap(),
        tmp.0.join("refs/sphere.png")
    );
}

#[test]
fn bless_missing_writes_only_new_references_and_changed_only_failing_ones() {
    let (tmp, checker) = setup("modes");
    let img = pattern(8, 8);
    bless(&checker, "old", &img);
    let mut changed = img.clone();
    changed.put_pixel(0, 0, Rgba([255, 0, 0, 255]));
    let missing = checker
        .clone()
        .bless(BlessPolicy::from_vars(Some("missing"), None));
    assert!(
        missing.check("old", &changed).is_err(),
        "a failing reference is kept"
    );
    missing.check("new", &img).unwrap();
    assert!(tmp.0.join("refs/new.png").is_file());
    let changed_only = checker
        .clone()
        .bless(BlessPolicy::from_vars(Some("changed"), None));
    let before = std::fs::metadata(tmp.0.join("refs/new.png"))
        .unwrap()
        .modified()
        .unwrap();
    changed_only.check("new", &img).unwrap();
    let after = std::fs::metadata(tmp.0.join("refs/new.png"))
        .unwrap()
        .modified()
        .unwrap();
    assert_eq!(before, after, "a passing reference is not rewritten");
    changed_only.check("old", &changed).unwrap();
    assert_eq!(load_png(&tmp.0.join("refs/old.png")).unwrap(), changed);
    // Under CI, a mode that would write is refused; one that would not is a plain check.
    let ci = checker
        .clone()
        .bless(BlessPolicy::from_vars(Some("missing"), Some("1")));
    assert!(matches!(
        ci.check("newer", &img),
        Err(GoldenError::BlessInCi { .. })
    ));
    ci.check("old", &changed).unwrap();
}

#[test]
fn a_collector_reports_every_failure_at_once() {
    let (_tmp, checker) = setup("collect");
    let img = pattern(8, 8);
    bless(&checker, "a", &img);
    let mut all = checker.collect();
    assert!(all.check("a", &img).is_some());
    assert!(all.check("b", &img).is_none());
    assert!(all.check("c", &img).is_none());
    assert_eq!(all.failures(), 2);
    let err = all.finish().unwrap_err();
    let text = err.to_string();
    assert!(text.starts_with("2 golden checks failed"), "{text}");
    assert!(text.contains("`b`") && text.contains("`c`"), "{text}");
    let dropped = std::panic::catch_unwind(|| {
        let mut all = checker.collect();
        all.check("d", &img);
    });
    assert!(dropped.is_err(), "dropping unfinished failures panics");
}

#[test]
fn under_ci_a_failure_says_to_download_and_accept_not_to_bless() {
    let (_tmp, checker) = setup("ci-hint");
    let ci = checker.clone().bless(BlessPolicy::NEVER.in_ci(true));
    let err = ci.check("fresh", &pattern(4, 4)).unwrap_err().to_string();
    assert!(err.contains("download this run's folder"), "{err}");
    assert!(
        err.contains("shade check --accept <downloaded folder> fresh"),
        "{err}"
    );
    assert!(!err.contains("SHADE_BLESS=fresh"), "{err}");
    let local = checker
        .check("fresh", &pattern(4, 4))
        .unwrap_err()
        .to_string();
    assert!(local.contains("SHADE_BLESS=fresh"), "{local}");
}

#[cfg(feature = "flip")]
#[test]
fn with_flip_a_mismatch_leaves_the_flip_error_map_beside_the_heat_map() {
    let (tmp, checker) = setup("flip-map");
    let img = pattern(16, 16);
    bless(&checker, "f", &img);
    let mut changed = img.clone();
    changed.put_pixel(4, 4, Rgba([255, 255, 255, 255]));
    checker.check("f", &changed).unwrap_err();
    let map = load_png(&tmp.0.join("out/f.flip.png")).unwrap();
    assert_eq!(map.dimensions(), (16, 16));
    let results = Results::read(&tmp.0.join("out")).unwrap();
    assert_eq!(results.cases[0].images.flip.as_deref(), Some("f.flip.png"));
    assert!(checker.check("f", &img).is_ok());
    assert!(!tmp.0.join("out/f.flip.png").exists(), "removed on a pass");
}

#[test]
fn checks_on_many_threads_all_land_in_results_json() {
    let (tmp, checker) = setup("threads");
    std::thread::scope(|s| {
        for t in 0..8 {
            let checker = checker.clone();
            s.spawn(move || {
                for i in 0..6 {
                    let _ = checker.check(&format!("t{t}-{i}"), &pattern(4, 4));
                }
            });
        }
    });
    let results = Results::read(&tmp.0.join("out")).unwrap();
    assert_eq!(results.cases.len(), 48);
    assert!(results.cases.iter().all(|c| c.status == Status::Missing));
}

#[cfg(feature = "scene-files")]
#[test]
fn a_rules_sidecar_sets_the_tolerance_and_the_backends_of_its_case() {
    let (tmp, checker) = setup("sidecar");
    let img = pattern(8, 8);
    bless(&checker, "c", &img);
    let mut changed = img.clone();
    changed.put_pixel(0, 0, Rgba([255, 0, 0, 255]));
    assert!(checker.check("c", &changed).is_err());
    let sidecar = tmp.0.join("refs/c.check.toml");
    std::fs::write(&sidecar, "[[mask]]\nrect = [0, 0, 1, 1]\n").unwrap();
    assert!(checker.check("c", &changed).unwrap().passed, "masked");
    std::fs::write(&sidecar, "backends = [\"gl\"]\n").unwrap();
    let err = checker.check("c", &changed).unwrap_err().to_string();
    assert!(err.contains(".backend(gpu.backend())"), "{err}");
    let skipped = checker
        .clone()
        .backend("vulkan")
        .check_detailed("c", &changed)
        .unwrap();
    assert!(skipped.skipped);
    assert!(checker.clone().backend("gl").check("c", &changed).is_err());
    std::fs::write(&sidecar, "per_channel = 300\n").unwrap();
    let err = checker.check("c", &img).unwrap_err().to_string();
    assert!(
        err.contains("c.check.toml") && err.contains("per_channel"),
        "{err}"
    );
}

#[test]
fn blessing_on_a_backend_that_renders_the_base_exactly_writes_no_variant() {
    let (tmp, checker) = setup("same");
    let img = pattern(8, 8);
    bless(&checker.clone().backend("vulkan"), "c", &img);
    let gl = checker.clone().backend("gl").bless(BlessPolicy::ALL);
    let outcome = gl.check_detailed("c", &img).unwrap();
    assert!(outcome.blessed.is_none() && outcome.report.passed);
    assert!(!tmp.0.join("refs/c@gl.png").exists());
    let mut other = img.clone();
    other.put_pixel(0, 0, Rgba([0, 0, 0, 255]));
    let outcome = gl.check_detailed("c", &other).unwrap();
    assert_eq!(outcome.blessed, Some(tmp.0.join("refs/c@gl.png")));
}

#[test]
fn the_fix_hint_blesses_locally_and_downloads_under_ci() {
    use crate::golden::defaults::fix_hint;
    let run = Path::new("out");
    let local = fix_hint("cube", run, false, false);
    assert!(local.contains("SHADE_BLESS=cube"), "{local}");
    assert!(local.contains("shade check --accept out cube"), "{local}");
    let missing = fix_hint("cube", run, false, true);
    assert!(missing.contains("SHADE_BLESS=missing"), "{missing}");
    let ci = fix_hint("cube", run, true, false);
    assert!(!ci.contains("SHADE_BLESS"), "{ci}");
    assert!(ci.contains("download this run's folder out"), "{ci}");
    assert!(
        ci.contains("shade check --accept <downloaded folder> cube"),
        "{ci}"
    );
}
