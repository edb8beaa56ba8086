//! `shade check` as a CI runner runs it, the environment set on the process as GitHub Actions
//! sets it: `::error` annotations on stdout and a step summary appended to
//! `$GITHUB_STEP_SUMMARY` (and nothing of either elsewhere), JUnit attachments, and the HTML
//! report's accept command, loaded in headless Chromium, following the ticked cases.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

use common::{browser_dom, output_text as text, shade};

/// What another step wrote into the step summary before `shade check` ran.
const EARLIER: &str = "## An earlier step\n\nIt wrote this first.\n";

/// The folder of references, the out folder and the JUnit file, relative to the fixture's folder
/// (the working folder of every run, as a CI job runs in its checkout).
const REFS: &str = "refs";
const OUT: &str = "ci out";
const JUNIT: &str = "junit.xml";

/// One run of `shade check` under GitHub Actions: `light-point` fails (its light moved since
/// blessing), `phong-vs-blinn` lacks its reference, `light-spot` passes.
struct Fixture {
    dir: PathBuf,
    run: Output,
    summary: PathBuf,
}

fn fixture() -> &'static Fixture {
    static FIXTURE: OnceLock<Fixture> = OnceLock::new();
    FIXTURE.get_or_init(|| {
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("check_ci");
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        for name in ["light-point", "light-spot", "phong-vs-blinn"] {
            small_scene(&dir.join("scenes"), name, 0.0);
        }
        let bless = check(
            &dir,
            &["scenes", "--refs", REFS, "--out", "bless", "--bless"],
        )
        .output();
        assert_eq!(bless.unwrap().status.code(), Some(0));
        small_scene(&dir.join("scenes"), "light-point", 0.6);
        std::fs::remove_file(dir.join(REFS).join("phong-vs-blinn.png")).unwrap();
        let summary = dir.join("summary.md");
        std::fs::write(&summary, EARLIER).unwrap();
        let run = check(
            &dir,
            &["scenes", "--refs", REFS, "--out", OUT, "--junit", JUNIT],
        )
        .env("GITHUB_ACTIONS", "true")
        .env("GITHUB_STEP_SUMMARY", &summary)
        .env("CI", "true")
        .output()
        .unwrap();
        assert_eq!(run.status.code(), Some(1), "{}", text(&run));
        Fixture { dir, run, summary }
    })
}

/// `shade check ARGS` in `dir`, with none of the CI variables this machine may have set.
fn check(dir: &Path, args: &[&str]) -> Command {
    let mut command = shade();
    command
        .current_dir(dir)
        .arg("check")
        .args(args)
        .env_remove("SHADE_BLESS")
        .env_remove("CI")
        .env_remove("GITHUB_ACTIONS")
        .env_remove("GITHUB_STEP_SUMMARY");
    command
}

fn small_scene(dir: &Path, name: &str, nudge: f64) {
    common::small_scene(dir, name, name, nudge);
}

fn results(dir: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(dir.join("results.json")).unwrap()).unwrap()
}

/// The case `name` of `results`.
fn case<'a>(results: &'a serde_json::Value, name: &str) -> &'a serde_json::Value {
    results["cases"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == name)
        .unwrap_or_else(|| panic!("no case {name}"))
}

/// The workflow commands a run printed.
fn commands(run: &Output) -> Vec<String> {
    String::from_utf8_lossy(&run.stdout)
        .lines()
        .filter(|l| l.starts_with("::"))
        .map(str::to_owned)
        .collect()
}

/// GitHub's `escapeData`, written here again so the test does not trust the binary's.
fn data(s: &str) -> String {
    s.replace('%', "%25")
        .replace('\r', "%0D")
        .replace('\n', "%0A")
}

/// The annotation a failing case of `results` (its artefacts in `out`) should have.
fn expected_annotation(case: &serde_json::Value, out: &str, title: &str) -> String {
    let mut lines = vec![case["message"]
        .as_str()
        .unwrap()
        .lines()
        .next()
        .unwrap()
        .to_owned()];
    if let Some(f) = case["figures"].as_object() {
        lines.push(format!(
            "max delta {}, {} bad pixels ({:.4} %)",
            f["max_delta"],
            f["bad_pixels"],
            f["bad_fraction"].as_f64().unwrap() * 100.0
        ));
    }
    if let Some(r) = case["reference"].as_str() {
        lines.push(format!("reference: {r}"));
    }
    lines.push(format!(
        "actual: {out}/{}",
        case["images"]["actual"].as_str().unwrap()
    ));
    if let Some(fix) = case["fix"].as_str() {
        lines.push(fix.to_owned());
    }
    let scene = case["scene"].as_str().unwrap();
    let file = if scene.is_empty() {
        String::new()
    } else {
        format!(
            "file={},",
            data(scene).replace(':', "%3A").replace(',', "%2C")
        )
    };
    format!("::error {file}title={title}::{}", data(&lines.join("\n")))
}

#[test]
fn each_failing_scene_is_annotated_on_its_file() {
    let f = fixture();
    let results = results(&f.dir.join(OUT));
    let lines = commands(&f.run);
    assert_eq!(lines.len(), 2, "{}", text(&f.run));
    let (fail, missing) = (&lines[0], &lines[1]);
    assert!(
        fail.starts_with(
            "::error file=scenes/light-point.toml,title=shade check%3A light-point failed::"
        ),
        "{fail}"
    );
    // The parts of the message are lines, escaped: no line break ends the command early.
    assert!(fail.contains("%0Amax delta "), "{fail}");
    assert!(
        fail.contains("%0Aactual: ci out/light-point.actual.png"),
        "{fail}"
    );
    assert_eq!(
        fail,
        &expected_annotation(
            case(&results, "light-point"),
            OUT,
            "shade check%3A light-point failed"
        )
    );
    assert!(
        missing.starts_with(
            "::error file=scenes/phong-vs-blinn.toml,\
             title=shade check%3A phong-vs-blinn missing reference::no reference at "
        ),
        "{missing}"
    );
    assert!(
        missing.contains("%0Aactual: ci out/phong-vs-blinn.actual.png"),
        "{missing}"
    );
    assert_eq!(
        missing,
        &expected_annotation(
            case(&results, "phong-vs-blinn"),
            OUT,
            "shade check%3A phong-vs-blinn missing reference"
        )
    );
}

#[test]
fn odd_characters_are_escaped_as_github_reads_them() {
    // A merge re-reports a results file: one written here, with every character GitHub's
    // workflow commands escape, and a Rust test's image (no scene file).
    let f = fixture();
    let crafted = f.dir.join("crafted");
    std::fs::create_dir_all(&crafted).unwrap();
    let mut results = results(&f.dir.join(OUT));
    results["cases"] = serde_json::json!([
        {
            "name": "a,b:c", "scene": "scenes/odd, name: 100%.toml", "status": "fail",
            "message": "50% too bright\nand more", "seconds": 0.0,
            "figures": { "size": [80, 60], "size_mismatch": null, "max_delta": 40,
                         "bad_pixels": 12, "bad_fraction": 0.0025, "bad_bbox": [1, 2, 3, 4],
                         "worst": [2, 3] },
            "images": { "actual": "a.actual.png", "diff": "a.diff.png",
                        "reference": "a.reference.png" },
            "reference": "refs/a,b:c.png", "fix": "accept it:\r\nshade check --accept OUT a,b:c"
        },
        {
            "name": "from-rust", "scene": "", "status": "missing", "seconds": 0.0,
            "message": "no reference at refs/from-rust.png", "figures": null,
            "images": { "actual": "from-rust.actual.png" }
        }
    ]);
    std::fs::write(crafted.join("results.json"), results.to_string()).unwrap();
    let run = check(&f.dir, &["--merge", "crafted", "--out", "crafted-merged"])
        .env("GITHUB_ACTIONS", "true")
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(1), "{}", text(&run));
    assert_eq!(
        commands(&run),
        [
            "::error file=scenes/odd%2C name%3A 100%25.toml,title=shade check%3A a%2Cb%3Ac failed::\
             50%25 too bright%0Amax delta 40, 12 bad pixels (0.2500 %25)%0A\
             reference: refs/a,b:c.png%0Aactual: crafted-merged/../crafted/a.actual.png%0A\
             accept it:%0D%0Ashade check --accept OUT a,b:c",
            "::error title=shade check%3A from-rust missing reference::\
             no reference at refs/from-rust.png%0A\
             actual: crafted-merged/../crafted/from-rust.actual.png",
        ]
    );
}

#[test]
fn the_step_summary_is_appended_with_a_table_of_failures() {
    let f = fixture();
    let results = results(&f.dir.join(OUT));
    let summary = std::fs::read_to_string(&f.summary).unwrap();
    let ours = summary
        .strip_prefix(EARLIER)
        .unwrap_or_else(|| panic!("the earlier step's summary is kept first:\n{summary}"));
    assert_eq!(ours.matches("## shade check").count(), 1, "{ours}");
    assert!(
        ours.contains("**3 scenes: 1 passed, 1 failed, 1 missing reference**"),
        "{ours}"
    );
    assert!(
        ours.contains(&format!(
            "Adapter: `{}`",
            results["adapter"].as_str().unwrap()
        )),
        "{ours}"
    );
    assert!(ours.contains("; backend: `"), "{ours}");
    assert!(
        ours.contains("| case | status | max delta | bad pixels | reference | actual |"),
        "{ours}"
    );
    let row = |name: &str| {
        ours.lines()
            .find(|l| l.starts_with(&format!("| {name} |")))
            .map(str::to_owned)
    };
    let fail = row("light-point").unwrap_or_else(|| panic!("no row:\n{ours}"));
    let figures = &case(&results, "light-point")["figures"];
    assert!(
        fail.starts_with(&format!(
            "| light-point | failed | {} | {} (",
            figures["max_delta"], figures["bad_pixels"]
        )),
        "{fail}"
    );
    assert!(
        fail.ends_with("| `ci out/light-point.actual.png` |"),
        "{fail}"
    );
    let missing = row("phong-vs-blinn").unwrap_or_else(|| panic!("no row:\n{ours}"));
    assert!(
        missing.starts_with("| phong-vs-blinn | missing reference | — | — |"),
        "{missing}"
    );
    assert!(row("light-spot").is_none(), "a pass is no failure:\n{ours}");
    for name in ["light-point", "phong-vs-blinn"] {
        let c = case(&results, name);
        for said in [&c["reference"], &c["fix"]] {
            if let Some(said) = said.as_str() {
                // As a table cell writes it.
                // Code spans show `<` as typed: no entities in them.
                assert!(ours.contains(said), "{said} not in\n{ours}");
                assert!(!ours.contains("&lt;downloaded"), "{ours}");
            }
        }
    }
    assert!(
        ours.contains("upload that `--out` folder as an artefact"),
        "{ours}"
    );
    assert!(ours.contains("shade check --accept <folder>"), "{ours}");
}

#[test]
fn nothing_is_annotated_outside_github_actions() {
    let f = fixture();
    let summary = f.dir.join("local-summary.md");
    std::fs::write(&summary, EARLIER).unwrap();
    let local = check(&f.dir, &["scenes", "--refs", REFS, "--out", "local"])
        .env("GITHUB_STEP_SUMMARY", &summary)
        .output()
        .unwrap();
    let other = check(&f.dir, &["--merge", OUT, "--out", "merged-elsewhere"])
        .env("GITHUB_ACTIONS", "false")
        .env("GITHUB_STEP_SUMMARY", &summary)
        .env("CI", "true")
        .output()
        .unwrap();
    for run in [local, other] {
        assert_eq!(run.status.code(), Some(1), "{}", text(&run));
        assert!(text(&run).contains("1 failed"), "{}", text(&run));
        assert!(commands(&run).is_empty(), "{}", text(&run));
        assert!(!text(&run).contains("::error"), "{}", text(&run));
    }
    assert_eq!(std::fs::read_to_string(&summary).unwrap(), EARLIER);
}

#[test]
fn junit_failures_attach_their_artefacts() {
    let f = fixture();
    let results = results(&f.dir.join(OUT));
    let xml = std::fs::read_to_string(f.dir.join(JUNIT)).unwrap();
    let testcase = |name: &str| -> String {
        let start = xml
            .find(&format!(
                "<testcase classname=\"shade.check\" name=\"{name}\""
            ))
            .unwrap_or_else(|| panic!("no testcase {name}:\n{xml}"));
        let rest = &xml[start..];
        let open = rest.find('>').unwrap() + 1;
        let end = if rest[..open].ends_with("/>") {
            open
        } else {
            rest.find("</testcase>").unwrap() + "</testcase>".len()
        };
        xml[start..start + end].to_owned()
    };
    for (name, images) in [
        (
            "light-point",
            &["actual.png", "diff.png", "reference.png"][..],
        ),
        ("phong-vs-blinn", &["actual.png"][..]),
        ("light-spot", &[][..]),
    ] {
        let element = testcase(name);
        let attached: Vec<PathBuf> = element
            .lines()
            .filter_map(|l| l.trim().strip_prefix("[[ATTACHMENT|"))
            .map(|l| PathBuf::from(l.strip_suffix("]]").unwrap()))
            .collect();
        assert_eq!(attached.len(), images.len(), "{element}");
        for (path, image) in attached.iter().zip(images) {
            assert!(path.is_absolute(), "{}", path.display());
            assert!(path.is_file(), "{} does not exist", path.display());
            assert!(
                path.ends_with(format!("ci out/{name}.{image}")),
                "{}",
                path.display()
            );
        }
        if !images.is_empty() {
            let out_at = element.find("<system-out>").expect("attachments");
            assert!(element.find("<failure ").unwrap() < out_at, "{element}");
            let c = case(&results, name);
            for said in [&c["reference"], &c["fix"]] {
                if let Some(said) = said.as_str() {
                    let escaped = said
                        .replace('&', "&amp;")
                        .replace('<', "&lt;")
                        .replace('>', "&gt;")
                        .replace('\'', "&apos;");
                    assert!(element.contains(&escaped), "{said} not in\n{element}");
                }
            }
        }
    }
}

/// The text of the accept command in `html`.
fn accept_command(html: &str) -> String {
    let start = html
        .find("<code id=\"accept-command\"")
        .unwrap_or_else(|| panic!("no accept command:\n{html}"));
    let start = start + html[start..].find('>').unwrap() + 1;
    let end = start + html[start..].find("</code>").unwrap();
    html[start..end]
        .replace("&apos;", "'")
        .replace("&quot;", "\"")
        .replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&amp;", "&")
}

#[test]
fn the_report_accepts_the_ticked_cases() {
    let f = fixture();
    let page = f.dir.join(OUT).join("index.html");
    let html = std::fs::read_to_string(&page).unwrap();
    assert!(html.contains("Accept the ticked cases"));
    assert!(
        !html.contains("http://") && !html.contains("https://"),
        "fetches"
    );
    let all = "shade check --accept 'ci out' light-point phong-vs-blinn";
    assert_eq!(accept_command(&html), all, "as written");
    let results = results(&f.dir.join(OUT));
    for name in ["light-point", "phong-vs-blinn"] {
        if let Some(reference) = case(&results, name)["reference"].as_str() {
            assert!(html.contains(reference), "{reference}");
        }
    }
    let Some(dom) = browser_dom(&page, "") else {
        return;
    };
    assert_eq!(accept_command(&dom), all, "once the script ran");
    assert_eq!(
        dom.matches("class=\"accept-pick\"").count(),
        2,
        "a box per failing case"
    );
    let one = browser_dom(&page, "#untick=light-point").unwrap();
    assert_eq!(
        accept_command(&one),
        "shade check --accept 'ci out' phong-vs-blinn"
    );
    assert!(one.contains("data-count=\"1\""));
    let none = browser_dom(&page, "#untick=light-point&untick=phong-vs-blinn").unwrap();
    assert!(
        !accept_command(&none).contains("shade check --accept"),
        "{}",
        accept_command(&none)
    );
    assert!(none.contains("id=\"accept-copy\" disabled"), "{none}");

    // Copy, clicked on the page from file://: the clipboard copies, or the command is selected;
    // nothing throws. (A copy of the page, with a script that clicks, beside the original.)
    let clicked = f.dir.join(OUT).join("clicked.html");
    let script = "<script>\
        const failed = e => { document.body.dataset.error = String(e.message || e.reason); };\
        window.addEventListener('error', failed);\
        window.addEventListener('unhandledrejection', failed);\
        document.getElementById('accept-copy').click();\
        </script></body>";
    std::fs::write(&clicked, html.replace("</body>", script)).unwrap();
    let dom = browser_dom(&clicked, "").unwrap();
    assert!(!dom.contains("data-error"), "{dom}");
    let said = dom.find("id=\"accept-said\"").expect("the copy's answer");
    let said = &dom[said..];
    assert!(
        said.contains(">copied</span>") || said.contains(">selected: press Ctrl+C to copy</span>"),
        "{}",
        &said[..said.len().min(200)]
    );
}
