//! `shade verify` and `shade::verify`: the shipped scenes pass against the f64 reference with no
//! stored image; planted shader bugs (from `shaders/mutations.txt`) fail, and the sentence names
//! the term they broke; the sentence reaches the terminal, JUnit and the HTML report; a custom
//! shader is refused; a bad scene is exit 2, naming its file and key.

mod common;

use common::{gpu, output_text, planted, shade, temp_dir};
use shade::gpu::Program;
use shade::scene::Scene;
use shade::verify::{verify, verify_with_wgsl, VerifyError, VerifyOptions};

/// The demo scene, small (the reference's cost grows with pixels), with k_a apart from k_d so
/// a bug that swaps them shows.
fn small_demo() -> Scene {
    let mut s = Scene::demo();
    s.image.width = 128;
    s.image.height = 96;
    for (_, m) in &mut s.materials {
        m.ka *= 0.4;
    }
    s
}

/// A mutation of `shaders/mutations.txt`, by what it breaks.
fn mutation(what: &str) -> shade::gpu::low_level::WgslFiles {
    let list = include_str!("../shaders/mutations.txt");
    let m = common::parse_mutations(list, "shaders/mutations.txt")
        .into_iter()
        .find(|m| m.what == what)
        .unwrap_or_else(|| panic!("no mutation `{what}`"));
    planted(&m.file, &m.from, &m.to)
}

#[test]
fn the_small_demo_passes() {
    let gpu = gpu();
    let v = verify(
        &gpu.device,
        &gpu.queue,
        &small_demo(),
        &VerifyOptions::default(),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert!(v.passed, "{}", v.sentence);
}

/// The small demo with its objects' meshes moved `by` in their own model coordinates (in f32,
/// as a surveyed model file holds them) and their transforms moving them back.
fn far_from_model_origin(by: f32) -> Scene {
    let mut s = small_demo();
    for o in &mut s.objects {
        let shade::scene::MeshSource::Builtin { shape, segments } = o.mesh else {
            panic!("the demo's meshes are built-in");
        };
        let mut far = shade::mesh::Mesh::builtin(shape, segments);
        for p in &mut far.positions {
            *p += glam::Vec3::splat(by);
        }
        // Moved back in the model's own frame: model · T(−by).
        let shift = o
            .transform
            .matrix()
            .transform_vector3(glam::DVec3::splat(f64::from(by)));
        o.transform.translate -= shift;
        o.mesh = shade::scene::MeshSource::Shared(shade::scene::SharedMesh::new(far));
    }
    s
}

/// A mesh whose coordinates lie far from its model-space origin (as in a surveyed OBJ near
/// 14 678) draws the triangles its f32 coordinates say: the renderer uploads it relative to an
/// origin of its own, exactly, and places it in f64. Multiplied by the model matrix in f32 at
/// 10⁵ the vertices moved by some 10⁻² units, and verify failed.
#[test]
fn meshes_far_from_their_model_origin_pass() {
    let gpu = gpu();
    for by in [1.0e4_f32, 1.0e5] {
        let v = verify(
            &gpu.device,
            &gpu.queue,
            &far_from_model_origin(by),
            &VerifyOptions::default(),
        )
        .unwrap_or_else(|e| panic!("{e}"));
        assert!(v.passed, "{by:e}: {}", v.sentence);
    }
}

#[test]
fn a_planted_exponent_bug_names_the_specular_term() {
    let gpu = gpu();
    let scene = small_demo();
    let v = verify_with_wgsl(
        &gpu.device,
        &gpu.queue,
        &scene,
        mutation("the exponent n"),
        &VerifyOptions::default(),
    )
    .unwrap_or_else(|e| panic!("{e}"))
    .verdict;
    assert!(!v.passed, "the bug passed: {}", v.sentence);
    assert!(
        v.sentence.starts_with("specular of light "),
        "{}",
        v.sentence
    );
    assert!(
        v.guilty.iter().all(|t| t.starts_with("specular_")),
        "only specular terms are blamed: {:?}; {}",
        v.guilty,
        v.sentence
    );
    assert!(
        v.sentence.contains("diffuse of light 1 (point)"),
        "{}",
        v.sentence
    );
    assert!(v.sentence.ends_with(" within"), "{}", v.sentence);
}

#[test]
fn a_planted_diffuse_bug_names_the_diffuse_term() {
    let gpu = gpu();
    let v = verify_with_wgsl(
        &gpu.device,
        &gpu.queue,
        &small_demo(),
        mutation("k_a instead of k_d in the diffuse term"),
        &VerifyOptions::default(),
    )
    .unwrap_or_else(|e| panic!("{e}"))
    .verdict;
    assert!(!v.passed, "the bug passed: {}", v.sentence);
    assert!(
        v.sentence.starts_with("diffuse of light "),
        "{}",
        v.sentence
    );
    // The specular image shows it too (the mutated `term` starts the sum the specular part is
    // added to), but the diffuse term is blamed first.
    assert!(
        v.guilty[0].starts_with("diffuse_"),
        "{:?}: {}",
        v.guilty,
        v.sentence
    );
}

#[test]
fn a_custom_shader_is_refused_naming_shade_check() {
    let gpu = gpu();
    let options = VerifyOptions {
        program: Program::Custom(
            "fn user_shade(s: Surface) -> vec3<f32> { return s.normal; }".into(),
        ),
        ..VerifyOptions::default()
    };
    let e = verify(&gpu.device, &gpu.queue, &small_demo(), &options).unwrap_err();
    assert!(matches!(e, VerifyError::CustomShader), "{e:?}");
    assert!(e.to_string().contains("`shade check`"), "{e}");
}

#[test]
fn the_shipped_scenes_pass_on_the_command_line() {
    let out = temp_dir("verify-shipped");
    let run = shade()
        .args(["verify", "assets/scenes", "--out"])
        .arg(&*out)
        .output()
        .unwrap();
    let text = output_text(&run);
    assert_eq!(run.status.code(), Some(0), "{text}");
    let scenes = std::fs::read_dir("assets/scenes").unwrap().count();
    assert_eq!(text.matches(": passed").count(), scenes, "{text}");
    assert!(out.join("results.json").is_file() && out.join("index.html").is_file());
}

#[test]
fn a_failure_reaches_the_terminal_junit_and_html() {
    let dir = temp_dir("verify-report");
    let scene = dir.join("plastic.toml");
    std::fs::write(
        &scene,
        "[image]\nwidth = 96\nheight = 72\n\n[[light]]\nkind = \"point\"\nposition = [2.0, 3.0, 4.0]\n\n\
         [material.plastic]\nka = 0.1\nkd = 0.5\nks = 0.5\nn = 20.0\n\n\
         [[object]]\nmesh = \"sphere\"\nmaterial = \"plastic\"\n",
    )
    .unwrap();
    let lighting = common::wgsl_file("lighting.wgsl");
    let m = common::parse_mutations(include_str!("../shaders/mutations.txt"), "mutations")
        .into_iter()
        .find(|m| m.what == "the exponent n")
        .unwrap();
    let mutated = dir.join("lighting.wgsl");
    std::fs::write(&mutated, lighting.replacen(&m.from, &m.to, 1)).unwrap();
    let (out, junit) = (dir.join("out"), dir.join("junit.xml"));
    let run = shade()
        .arg("verify")
        .arg(&scene)
        .arg("--out")
        .arg(&out)
        .arg("--junit")
        .arg(&junit)
        .arg(format!("--wgsl=lighting.wgsl={}", mutated.display()))
        .output()
        .unwrap();
    let text = output_text(&run);
    assert_eq!(run.status.code(), Some(1), "{text}");
    let line = text
        .lines()
        .find(|l| l.starts_with("plastic: failed: specular of light 1 (point): "))
        .unwrap_or_else(|| panic!("no sentence: {text}"));
    let sentence = line.trim_start_matches("plastic: failed: ");
    let escaped = sentence
        .replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;");
    let xml = std::fs::read_to_string(&junit).unwrap();
    assert!(xml.contains(&escaped), "{xml}");
    assert!(xml.contains("classname=\"shade.verify\""), "{xml}");
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    assert!(html.contains(&escaped), "the sentence in the page");
    for what in ["gpu", "reference", "heat"] {
        let file = format!("plastic.specular_1.{what}.png");
        assert!(html.contains(&file), "{file} on the page");
        assert!(out.join(&file).is_file(), "{file} written");
    }
    assert!(
        !html.contains("id=\"accept-command\""),
        "nothing to accept in verify"
    );
}

#[test]
fn a_bad_scene_is_exit_2_naming_its_file_and_key() {
    let dir = temp_dir("verify-bad");
    let scene = dir.join("bad.toml");
    std::fs::write(&scene, "[image]\nwidth = 96\nheigth = 72\n").unwrap();
    let run = shade()
        .arg("verify")
        .arg(&scene)
        .arg("--out")
        .arg(dir.join("out"))
        .output()
        .unwrap();
    let text = output_text(&run);
    assert_eq!(run.status.code(), Some(2), "{text}");
    assert!(
        text.contains("bad.toml") && text.contains("heigth"),
        "{text}"
    );
}

#[test]
fn a_golden_verify_panics_with_the_sentence_and_records_the_case() {
    let gpu = gpu();
    let dir = temp_dir("verify-golden");
    let checker = shade::golden::Checker::new(dir.join("refs")).output(dir.join("out"));
    let scene = small_demo();
    let verdict = shade::assert_verified!(checker, gpu, "demo-small", scene);
    assert!(verdict.passed);
    let mut mutated = shade::verify::WgslImages::new(
        &gpu.device,
        &gpu.queue,
        Program::Lit,
        mutation("the exponent n"),
    )
    .unwrap();
    let e = checker
        .verify_using(
            "demo-mutated",
            &scene,
            &VerifyOptions::default(),
            &mut mutated,
        )
        .unwrap_err();
    let message = e.to_string();
    assert!(
        message.starts_with("verify `demo-mutated` failed: specular of light "),
        "{message}"
    );
    assert!(message.contains("demo-mutated.verdict.json"), "{message}");
    assert!(message.contains("demo-mutated.specular_"), "{message}");
    let results = shade::golden::Results::read(&dir.join("out")).unwrap();
    let names: Vec<(&str, shade::golden::Status)> = results
        .cases
        .iter()
        .map(|c| (c.name.as_str(), c.status))
        .collect();
    assert_eq!(
        names,
        [
            ("demo-mutated", shade::golden::Status::Fail),
            ("demo-small", shade::golden::Status::Pass)
        ]
    );
    assert!(results.cases[0].message.starts_with("specular of light "));
    // Both cases are marked verified: the verdict of each, the guilty terms' images of the
    // failure.
    let failed = results.cases[0].verified.as_ref().expect("marked verified");
    assert_eq!(failed.verdict.as_deref(), Some("demo-mutated.verdict.json"));
    assert!(!failed.terms.is_empty() && failed.terms[0].name.starts_with("specular of light"));
    assert!(results.cases[1].verified.is_some());

    // A merge of the Rust side's run keeps the verdict and the term images, shows them, and
    // offers nothing of it to accept (no stored image): accept and review say so.
    let merged = dir.join("merged");
    let run = shade()
        .args(["check", "--merge"])
        .arg(dir.join("out"))
        .arg("--out")
        .arg(&merged)
        .arg("--junit")
        .arg(dir.join("junit.xml"))
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(1), "{}", output_text(&run));
    let term = &failed.terms[0];
    for file in [&term.gpu, &term.reference, &term.heat] {
        assert!(merged.join(file).is_file(), "{file} copied");
    }
    assert!(merged.join("demo-mutated.verdict.json").is_file());
    let html = std::fs::read_to_string(merged.join("index.html")).unwrap();
    assert!(
        html.contains(&format!("src=\"{}\"", term.heat)),
        "term images shown"
    );
    assert!(!html.contains("class=\"accept-pick\""), "nothing to tick");
    assert!(
        !html.contains("Tolerance: deltas up to"),
        "no stored-image tolerance"
    );
    let xml = std::fs::read_to_string(dir.join("junit.xml")).unwrap();
    assert!(!xml.contains("file=\"\""), "{xml}");
    for how in ["--accept", "--review"] {
        let run = shade().args(["check", how]).arg(&merged).output().unwrap();
        let text = output_text(&run);
        assert_eq!(run.status.code(), Some(1), "{how}: {text}");
        assert!(
            text.contains("nothing to accept: every case of the run in")
                && text.contains("no stored image"),
            "{how}: {text}"
        );
    }
    let named = shade()
        .args(["check", "--accept"])
        .arg(&merged)
        .arg("demo-mutated")
        .arg("--refs")
        .arg(dir.join("refs"))
        .output()
        .unwrap();
    assert_eq!(named.status.code(), Some(1), "{}", output_text(&named));
    assert!(!dir.join("refs").join("demo-mutated.png").exists());
}
