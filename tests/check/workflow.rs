//! The golden workflow end to end, as a new user runs it from a shell: bless on one backend, run
//! on the other as CI does (failing, with the command that fixes it), review and reject in a
//! terminal, accept the downloaded run folder, pass on both backends with a reference each, mask
//! a region, set a per-case tolerance, and find an orphaned reference.

use std::path::Path;
use std::process::{Command, Output};

use super::{results, small_scene, statuses, text};
use crate::common::{shade, temp_dir};

/// `shade check ARGS` in `dir` on `backend` (`vulkan` or `gl`), under CI or not.
fn on_in<S: AsRef<std::ffi::OsStr>>(dir: &Path, backend: &str, args: &[S], ci: bool) -> Output {
    let mut command = shade();
    command
        .current_dir(dir)
        .arg("check")
        .args(args)
        .env("WGPU_BACKEND", backend)
        .env_remove("SHADE_BLESS")
        .env_remove("GITHUB_ACTIONS");
    if ci {
        command.env("CI", "true");
    } else {
        command.env_remove("CI");
    }
    command.output().unwrap()
}

fn append(path: &Path, text: &str) {
    let mut kept = std::fs::read_to_string(path).unwrap();
    kept.push_str(text);
    std::fs::write(path, kept).unwrap();
}

/// The case `name` of the run in `dir`, as JSON.
fn case(dir: &Path, name: &str) -> serde_json::Value {
    results(dir)["cases"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == name)
        .unwrap()
        .clone()
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        std::fs::copy(entry.path(), to.join(entry.file_name())).unwrap();
    }
}

#[test]
fn bless_fail_on_the_other_backend_accept_mask_tolerate_and_clean_up() {
    let dir = temp_dir("workflow");
    let scenes = dir.join("scenes");
    // phong-vs-blinn differs between lavapipe and GL's llvmpipe by 1 in two pixels at 80×60:
    // under an exact rule, each backend needs its own reference.
    let highlight = small_scene(&scenes, "phong-vs-blinn", "highlight", 0.0);
    append(&highlight, "\n[check]\ntolerance = \"exact\"\n");
    let point = small_scene(&scenes, "light-point", "point", 0.0);
    let spot = small_scene(&scenes, "light-spot", "spot", 0.0);
    let refs = dir.join("refs");
    // Run from the project's folder with relative paths, as a user and a CI job do.
    let on = |backend: &str, args: &[std::ffi::OsString], ci: bool| on_in(&dir, backend, args, ci);
    let run = |out: &str| -> Vec<std::ffi::OsString> {
        ["scenes", "--refs", "refs", "--out", out]
            .map(std::ffi::OsString::from)
            .to_vec()
    };
    let plus = |mut args: Vec<std::ffi::OsString>, extra: &str| {
        args.push(extra.into());
        args
    };

    // 1. Bless on Vulkan: each reference named, each with a sidecar saying what rendered it.
    let out = on("vulkan", &plus(run("local"), "--bless"), false);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));
    for name in ["highlight", "point", "spot"] {
        assert!(text(&out).contains(&format!("blessed `{name}`: new reference")));
        let side: serde_json::Value =
            serde_json::from_slice(&std::fs::read(refs.join(format!("{name}.png.json"))).unwrap())
                .unwrap();
        assert_eq!(side["backend"], "vulkan", "{side}");
        assert!(side["adapter"].as_str().unwrap().contains("llvmpipe"));
    }
    let vulkan_highlight = std::fs::read(refs.join("highlight.png")).unwrap();

    // 2. CI runs on GL: the exact case fails, and the message says how to take CI's image.
    let out = on("gl", &run("ci-run"), true);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out));
    let ci_run = dir.join("ci-run");
    assert_eq!(statuses(&ci_run)[0], ("highlight".into(), "fail".into()));
    let failed = case(&ci_run, "highlight");
    assert!(failed["reference"]
        .as_str()
        .unwrap()
        .ends_with("highlight.png"));
    let fix = failed["fix"].as_str().unwrap();
    assert!(fix.contains("download this run's folder") && fix.contains("shade check --accept"));
    assert_eq!(results(&ci_run)["backend"], "gl");
    assert!(ci_run.join("highlight.actual.png").is_file());

    // The user downloads the folder (whose results name the CI machine's own absolute folder
    // of references), reviews it in a terminal and first rejects the change: nothing is written.
    let downloaded = dir.join("downloaded");
    copy_dir(&ci_run, &downloaded);
    let recorded = std::fs::read_to_string(downloaded.join("results.json")).unwrap();
    let elsewhere = recorded.replace(
        &format!(
            "\"refs\": {}",
            serde_json::Value::from(refs.canonicalize().unwrap().to_str().unwrap())
        ),
        "\"refs\": \"/home/runner/work/project/refs\"",
    );
    assert_ne!(recorded, elsewhere);
    std::fs::write(downloaded.join("results.json"), elsewhere).unwrap();
    let review = |answer: &str| {
        let line = format!("{} check --review downloaded", env!("CARGO_BIN_EXE_shade"));
        let mut child = Command::new("script")
            .current_dir(&dir)
            .args(["-qec", &line, "/dev/null"])
            .env_remove("CI")
            .stdin(std::process::Stdio::piped())
            .stdout(std::process::Stdio::piped())
            .spawn()
            .expect("`script` (util-linux) runs the review in a pseudo-terminal");
        use std::io::Write as _;
        child
            .stdin
            .take()
            .unwrap()
            .write_all(answer.as_bytes())
            .unwrap();
        child.wait_with_output().unwrap()
    };
    let out = review("r\n");
    let said = String::from_utf8_lossy(&out.stdout);
    assert!(said.contains("[1/1] highlight: failed"), "{said}");
    assert!(said.contains("highlight.diff.png") && said.contains("highlight.actual.png"));
    assert!(said.contains("rejected `highlight`"), "{said}");
    assert!(!refs.join("highlight@gl.png").exists());

    // 3. Accept the downloaded run: GL gets its own variant, Vulkan's reference stays.
    // The review's rejection is kept: a second review asks nothing, a plain accept leaves it.
    let again = review("");
    assert!(String::from_utf8_lossy(&again.stdout).contains("decided in an earlier review"));
    let out = on("vulkan", &["--accept".into(), "downloaded".into()], false);
    assert!(
        text(&out).contains("left `highlight`: rejected in review"),
        "{}",
        text(&out)
    );
    assert!(!refs.join("highlight@gl.png").exists());
    // Named, it is accepted: GL gets its own variant, Vulkan's reference stays.
    let out = on(
        "vulkan",
        &["--accept".into(), "downloaded".into(), "highlight".into()],
        false,
    );
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));
    assert!(
        text(&out).contains("accepted `highlight`: wrote refs/highlight@gl.png"),
        "{}",
        text(&out)
    );
    // Run from elsewhere, the relative folder is not there and the absolute one is CI's: it
    // says so instead of writing anywhere.
    let lost = on_in(
        &scenes,
        "vulkan",
        &["--accept", "../downloaded", "highlight"],
        false,
    );
    assert_eq!(lost.status.code(), Some(2), "{}", text(&lost));
    assert!(text(&lost).contains("--refs"), "{}", text(&lost));
    assert!(!Path::new("/home/runner/work/project/refs").exists());
    assert_eq!(
        std::fs::read(refs.join("highlight.png")).unwrap(),
        vulkan_highlight
    );
    let side: serde_json::Value =
        serde_json::from_slice(&std::fs::read(refs.join("highlight@gl.png.json")).unwrap())
            .unwrap();
    assert_eq!(
        (side["backend"].as_str(), side["written_by"].as_str()),
        (Some("gl"), Some("accept"))
    );

    // 4. Both backends pass, each against its own reference, and the results say which.
    let out = on("gl", &run("gl-pass"), true);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));
    let used = case(&dir.join("gl-pass"), "highlight")["reference"].clone();
    assert!(
        used.as_str().unwrap().ends_with("highlight@gl.png"),
        "{used}"
    );
    let out = on("vulkan", &run("vk-pass"), true);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));
    let used = case(&dir.join("vk-pass"), "highlight")["reference"].clone();
    assert!(used.as_str().unwrap().ends_with("highlight.png"), "{used}");

    // 5. A new object in one corner fails `point`; masking where it differs passes it.
    append(
        &point,
        "\n[[object]]\nmesh = \"sphere\"\nsegments = 12\nmaterial = \"plastic\"\n\
         translate = [-1.6, -0.6, 0.8]\nscale = 0.3\n",
    );
    let out = on("vulkan", &run("masked"), false);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out));
    let bbox: Vec<u64> = case(&dir.join("masked"), "point")["figures"]["bad_bbox"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_u64().unwrap())
        .collect();
    let (w, h) = (bbox[2] - bbox[0] + 1, bbox[3] - bbox[1] + 1);
    assert!(w * h < 80 * 60 / 4, "the change is local: {bbox:?}");
    // A mask that leaves one column out still fails; the whole region passes.
    let masked = |width: u64| {
        let text = std::fs::read_to_string(&point).unwrap();
        let text = text.split("\n[check]").next().unwrap().to_owned();
        std::fs::write(
            &point,
            format!(
                "{text}\n[check]\n[[check.mask]]\nrect = [{}, {}, {width}, {h}]\n",
                bbox[0], bbox[1]
            ),
        )
        .unwrap();
        on("vulkan", &run("masked"), false)
    };
    assert_eq!(masked(w - 1).status.code(), Some(1));
    let out = masked(w);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));

    // 6. A small change to `spot` fails the default tolerance; a rule of its own passes it.
    let moved = small_scene(&scenes, "light-spot", "spot", 0.02);
    assert_eq!(moved, spot);
    let out = on("vulkan", &run("tolerance"), false);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out));
    let max = case(&dir.join("tolerance"), "spot")["figures"]["max_delta"]
        .as_u64()
        .unwrap();
    assert!(max >= 1);
    let tolerate = |level: u64| {
        let text = std::fs::read_to_string(&spot).unwrap();
        let text = text.split("\n[check]").next().unwrap().to_owned();
        std::fs::write(
            &spot,
            format!("{text}\n[check]\nper_channel = {level}\nhard_max = {level}\n"),
        )
        .unwrap();
        on("vulkan", &run("tolerance"), false)
    };
    assert_eq!(tolerate(max - 1).status.code(), Some(1));
    let out = tolerate(max);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));
    // A bad rule names its file, key and range.
    std::fs::write(
        &spot,
        std::fs::read_to_string(&spot).unwrap() + "max_bad_fraction = 2\n",
    )
    .unwrap();
    let out = on("vulkan", &run("tolerance"), false);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out));
    assert!(
        text(&out).contains("check.max_bad_fraction"),
        "{}",
        text(&out)
    );
    assert!(text(&out).contains("spot.toml"), "{}", text(&out));

    // 7. `spot` is deleted: its reference and sidecar are orphans, reported, failed, deleted.
    std::fs::remove_file(&spot).unwrap();
    let orphans = plus(run("orphans"), "--unreferenced=report");
    let out = on("vulkan", &orphans, false);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));
    for file in ["spot.png", "spot.png.json"] {
        let named = format!("unreferenced: refs/{file}");
        assert!(text(&out).contains(&named), "{}", text(&out));
    }
    assert!(
        !text(&out).contains("highlight@gl.png (no scene"),
        "{}",
        text(&out)
    );
    let fail = plus(run("orphans"), "--unreferenced=fail");
    assert_eq!(on("vulkan", &fail, false).status.code(), Some(1));
    let delete = plus(run("orphans"), "--unreferenced=delete");
    let out = on("vulkan", &delete, false);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));
    assert!(!refs.join("spot.png").exists() && !refs.join("spot.png.json").exists());
    assert!(refs.join("highlight@gl.png").exists());
    assert_eq!(on("vulkan", &fail, false).status.code(), Some(0));

    // A rules sidecar beside a reference (in place of the scene's `[check]`): `point` runs on GL
    // only, so Vulkan skips it.
    let kept = std::fs::read_to_string(&point).unwrap();
    std::fs::write(&point, kept.split("\n[check]").next().unwrap()).unwrap();
    std::fs::write(refs.join("point.check.toml"), "backends = [\"gl\"]\n").unwrap();
    let out = on("vulkan", &run("skipped"), false);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));
    assert_eq!(
        statuses(&dir.join("skipped"))[1],
        ("point".into(), "skipped".into())
    );
}
