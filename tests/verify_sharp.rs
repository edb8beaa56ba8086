//! `shade verify` is sharp: every plausible shader bug in `shaders/mutations.txt`, planted into
//! the WGSL, makes verify fail on the shipped scenes, the test models or the mutation probes
//! (`tests/mutations/probes.rs`), with no stored image; where a bug touches one term of the
//! equation, verify's sentence names that term. A mutation proven equivalent must pass.
//!
//! The scenes are verified with the real shaders first (they must pass: the same soundness
//! `tests/verify.rs` checks on more scenes), so a failure here is the planted bug's.

mod common;
#[path = "mutations/probes.rs"]
mod probes;

use std::path::Path;

use shade::gpu::low_level::WgslFiles;
use shade::gpu::Program;
use shade::scene::Scene;
use shade::verify::{verify_with_wgsl, VerifyOptions};

const MUTATIONS: &str = include_str!("../shaders/mutations.txt");

/// One probe of the mutation test (the type `probes.rs` builds).
pub struct Probe {
    pub name: &'static str,
    pub scene: Scene,
    pub program: Program,
}

/// For a mutation whose description contains the first text, the term the sentence must name
/// (a fragment of it: `specular`, or a light's kind for a bug in both terms of one kind).
const NAMED: &[(&str, &str)] = &[
    ("the exponent n", "specular"),
    ("n = 0: the constant k_s", "specular"),
    ("Phong: the reflection's sign", "specular"),
    ("Phong: R·N instead of R·V", "specular"),
    ("Blinn-Phong: the half vector", "specular"),
    ("k_a instead of k_d in the diffuse term", "diffuse"),
    ("k_d instead of k_s in the specular term", "specular"),
    ("k_d instead of k_a in the ambient term", "ambient"),
    ("directional: L points the wrong way", "(directional)"),
    ("spot: the cone turned inside out", "(spot)"),
    ("spot: the axis compared the wrong way", "(spot)"),
    ("spot: the soft edge's smoothstep", "(spot)"),
    ("the k_s map's channels swapped", "specular"),
    ("Phong: the k_s map dropped", "specular"),
    ("Gouraud and flat: the k_s map dropped", "specular"),
    ("Phong: the k_a map on k_d", "diffuse"),
    (
        "Gouraud and flat: the k_d map on the ambient term",
        "ambient",
    ),
    ("Gouraud and flat: k_d in the ambient term", "ambient"),
];

/// A scene to verify, named for messages.
struct Case {
    name: String,
    scene: Scene,
    program: Program,
}

/// The shipped scenes at a third of their size, then the probes.
fn cases() -> Vec<Case> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    let mut out: Vec<Case> = files
        .iter()
        .map(|p| {
            let mut scene = Scene::load(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            scene.image.width = (scene.image.width / 3).max(16);
            scene.image.height = (scene.image.height / 3).max(16);
            Case {
                name: p.file_name().unwrap().to_string_lossy().into_owned(),
                scene,
                program: Program::Lit,
            }
        })
        .collect();
    out.extend(probes::probes().into_iter().map(|p| Case {
        name: format!("probe {}", p.name),
        scene: p.scene,
        program: p.program,
    }));
    out
}

/// The first case that `wgsl` fails, with verify's sentence (or the error).
fn first_failure(wgsl: &WgslFiles, cases: &[Case]) -> Option<(String, String)> {
    let gpu = common::gpu();
    for case in cases {
        let options = VerifyOptions {
            program: case.program.clone(),
            ..VerifyOptions::default()
        };
        match verify_with_wgsl(&gpu.device, &gpu.queue, &case.scene, wgsl.clone(), &options) {
            Err(e) => return Some((case.name.clone(), format!("error: {e}"))),
            Ok(v) if !v.verdict.passed => {
                return Some((case.name.clone(), v.verdict.sentence.clone()))
            }
            Ok(_) => {}
        }
    }
    None
}

#[test]
fn every_planted_shader_bug_fails_verify_and_names_its_term() {
    let start = std::time::Instant::now();
    let cases = cases();
    // The real shaders pass every case.
    if let Some((name, why)) = first_failure(&WgslFiles::default(), &cases) {
        panic!("the real shaders fail verify on {name}: {why}");
    }
    let list = common::parse_mutations(MUTATIONS, "shaders/mutations.txt");
    let mut wrong = Vec::new();
    for m in &list {
        let original = common::wgsl_file(&m.file);
        let mutated = WgslFiles::default()
            .replace(&m.file, original.replacen(&m.from, &m.to, 1))
            .unwrap_or_else(|e| panic!("shaders/mutations.txt:{}: {e}", m.line));
        let caught = first_failure(&mutated, &cases);
        let named = NAMED
            .iter()
            .find(|(what, _)| m.what.contains(what))
            .map(|(_, term)| *term);
        match (&caught, &m.equivalent, named) {
            (None, None, _) => wrong.push(format!(
                "shaders/mutations.txt:{}: {} survived verify on every case",
                m.line, m.what
            )),
            (Some((name, why)), Some(eq), _) => wrong.push(format!(
                "shaders/mutations.txt:{}: marked equivalent ({eq}) but fails {name}: {why}",
                m.line
            )),
            (Some((name, why)), None, Some(term)) if !why.contains(term) => wrong.push(format!(
                "shaders/mutations.txt:{}: {} fails {name} without naming `{term}`: {why}",
                m.line, m.what
            )),
            _ => {}
        }
        eprintln!(
            "{:>3}: {:<60} {}",
            m.line,
            m.what,
            caught
                .as_ref()
                .map_or("(passed)".to_owned(), |(n, w)| format!("{n}: {w}"))
        );
    }
    eprintln!(
        "{} mutations, {} cases, {:.1} s",
        list.len(),
        cases.len(),
        start.elapsed().as_secs_f64()
    );
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}
