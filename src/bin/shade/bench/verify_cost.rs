//! `shade bench --verify`: what verify costs against check, scene by scene (the shipped
//! assets/scenes by default): `shade verify`'s work (the f64 reference, the GPU render, the
//! shadow-mapped lights' terms, the comparison; every term again when it fails) against
//! `shade check`'s (the GPU render and the comparison with a stored reference PNG).

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};
use serde::Serialize;
use shade::golden::{BlessPolicy, Checker};
use shade::gpu::{ImageRenderer, Program};
use shade::verify::{verify_with, SceneImages, VerifyOptions};
use shade::{HeadlessGpu, Renderer, RendererOptions, Scene};

use super::summary::Summary;

/// One scene's cost.
#[derive(Debug, Serialize)]
pub struct VerifyCost {
    scene: String,
    width: u32,
    height: u32,
    /// Median `shade verify` work of the scene, ms.
    verify_ms: f64,
    /// Of it, the f64 reference alone (median), ms.
    reference_ms: f64,
    /// Median `shade check` work of the scene (render and compare with a stored PNG), ms.
    check_ms: f64,
    /// verify_ms / check_ms.
    ratio: f64,
    /// Whether verify passed it.
    passed: bool,
    /// Its sentence.
    sentence: String,
    /// The composite's typical (median) bound, 1/255.
    typical_bound: f64,
    /// The composite's largest bound, 1/255.
    max_bound: f64,
    /// Spreads.
    spread: (Summary, Summary),
}

/// Times verify and check `runs` times on each of `scenes`.
pub fn run(
    gpu: &HeadlessGpu,
    scenes: &[(PathBuf, Scene)],
    runs: usize,
    scratch: &Path,
    progress: &dyn Fn(&str),
) -> Result<Vec<VerifyCost>> {
    let refs = scratch.join("verify-refs");
    let checker = Checker::new(&refs)
        .output(scratch.join("verify-out"))
        .record(false);
    let mut images = SceneImages::new(&gpu.device, &gpu.queue, Program::Lit)?;
    let mut out = Vec::new();
    for (path, scene) in scenes {
        progress(&format!("verify and check of {}", path.display()));
        let name = path
            .file_stem()
            .unwrap_or_default()
            .to_string_lossy()
            .into_owned();
        let options = RendererOptions::for_encoding(scene.image.encoding);
        let mut renderer =
            ImageRenderer::new(&gpu.device, &gpu.queue, Renderer::new(&gpu.device, options));
        // The stored reference check compares with: the render itself, blessed once.
        let image = renderer.render(&gpu.device, &gpu.queue, scene)?;
        checker
            .clone()
            .bless(BlessPolicy::ALL)
            .check(&name, &image)
            .context("cannot write the reference check compares with")?;
        let mut check = Vec::new();
        let mut verify = Vec::new();
        let mut reference = Vec::new();
        let mut last = None;
        for _ in 0..runs.max(1) {
            let t = Instant::now();
            let image = renderer.render(&gpu.device, &gpu.queue, scene)?;
            let _ = checker.check(&name, &image);
            check.push(t.elapsed().as_secs_f64() * 1e3);
            let t = Instant::now();
            let _ = shade::reference::render(scene, &shade::lighting::Term::of_scene(scene))?;
            reference.push(t.elapsed().as_secs_f64() * 1e3);
            let t = Instant::now();
            let v = verify_with(scene, &VerifyOptions::default(), &mut images)?;
            verify.push(t.elapsed().as_secs_f64() * 1e3);
            last = Some(v.verdict);
        }
        let summary = |s: &[f64]| Summary::of(s).context("a time that is not finite");
        let (c, v, r) = (summary(&check)?, summary(&verify)?, summary(&reference)?);
        let verdict = last.context("no run")?;
        out.push(VerifyCost {
            scene: path.display().to_string(),
            width: scene.image.width,
            height: scene.image.height,
            verify_ms: v.median,
            reference_ms: r.median,
            check_ms: c.median,
            ratio: v.median / c.median.max(1e-9),
            passed: verdict.passed,
            sentence: verdict.sentence,
            typical_bound: verdict.composite.typical_bound,
            max_bound: verdict.composite.max_bound,
            spread: (v, c),
        });
    }
    Ok(out)
}

/// The table of `costs`.
pub fn print(costs: &[VerifyCost]) {
    println!(
        "\n{:<28} {:>9} {:>10} {:>9} {:>9} {:>7} {:>8} {:>8}  verdict",
        "verify vs check", "size", "verify ms", "ref ms", "check ms", "ratio", "typ bd", "max bd"
    );
    for c in costs {
        let name = Path::new(&c.scene)
            .file_stem()
            .map_or_else(|| c.scene.clone(), |s| s.to_string_lossy().into_owned());
        println!(
            "{:<28} {:>9} {:>10.1} {:>9.1} {:>9.1} {:>7.1} {:>8.2} {:>8.2}  {}",
            name,
            format!("{}×{}", c.width, c.height),
            c.verify_ms,
            c.reference_ms,
            c.check_ms,
            c.ratio,
            c.typical_bound,
            c.max_bound,
            if c.passed { "passed" } else { "failed" }
        );
    }
}
