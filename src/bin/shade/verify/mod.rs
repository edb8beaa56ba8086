//! `shade verify`: render each scene and compare it with the f64 reference (`shade::verify`),
//! with no stored image; for a failing scene, say which term of the equation is wrong and write
//! its images. The same artefacts, `results.json`, HTML report, JUnit XML and GitHub annotations
//! as `shade check`.

mod artefacts;

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{bail, Context, Result};
use clap::Parser;
use shade::golden::results::{Case, Figures, Results, Status, Verified};
use shade::golden::Tolerance;
use shade::gpu::low_level::WgslFiles;
use shade::gpu::Program;
use shade::verify::{verify_with, GpuImages, SceneImages, VerifyError, VerifyOptions, WgslImages};

use crate::check::shard::Shard;
use crate::check::{github, html, junit, scene_files};
use crate::exit::BadInput;
use crate::render;

#[derive(Parser)]
pub struct VerifyArgs {
    /// Scene files (TOML), model files or folders of them.
    scenes: Vec<PathBuf>,
    /// Where artefacts (`NAME.verdict.json`; for a failing scene `NAME.actual.png`,
    /// `NAME.reference.png`, `NAME.diff.png` and each guilty term's `NAME.TERM.gpu.png`,
    /// `.reference.png`, `.heat.png`), `results.json` and `index.html` go.
    #[arg(long, value_name = "DIR", default_value = "shade-verify")]
    out: PathBuf,
    /// Also write JUnit XML (one testcase per scene) to FILE.
    #[arg(long, value_name = "FILE")]
    junit: Option<PathBuf>,
    /// Verify only shard K of N: the scenes whose name hashes to it (as `shade check --shard`).
    #[arg(long, value_name = "K/N")]
    shard: Option<Shard>,
    /// Compare every term of every scene, not only of the failing ones (slower).
    #[arg(long)]
    all_terms: bool,
    /// Confine every file a scene reads to DIR (as `shade render --root`).
    #[arg(long, value_name = "DIR")]
    root: Option<PathBuf>,
    /// Compose the shaders with WGSL file NAME (e.g. lighting.wgsl) replaced by the text of
    /// PATH: the mutation tests' hook, to show that verify catches a planted bug (repeatable).
    #[arg(long, value_name = "NAME=PATH", hide = true)]
    wgsl: Vec<String>,
}

/// The WGSL files of `--wgsl NAME=PATH`.
fn wgsl_files(args: &[String]) -> Result<Option<WgslFiles>> {
    if args.is_empty() {
        return Ok(None);
    }
    let mut files = WgslFiles::default();
    for a in args {
        let Some((name, path)) = a.split_once('=') else {
            bail!(BadInput(format!("--wgsl {a}: expected NAME=PATH")));
        };
        let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {path}"))?;
        files = files
            .replace(name, text)
            .map_err(|e| BadInput(format!("--wgsl {a}: {e}")))?;
    }
    Ok(Some(files))
}

/// The exit-code table of `shade verify --help`.
pub const HELP: &str = "Exit codes: 0 every scene within the reference's bounds; 1 a scene \
fails (or has no reference: a mesh that cannot be traced); 2 bad input (scene, model or \
argument); 3 GPU failure; 4 I/O failure.";

/// The page's paragraph under the summary.
const INTRO: &str = "Each scene is compared with shade's f64 reference, pixel by pixel within a \
bound derived from the equation (docs/verify.md): no stored image. A failing scene names the \
terms of the equation that are wrong; their GPU and reference images and a heat map follow its \
own (heat map: the reference dimmed where within the bound, red to yellow beyond it, up to 16 \
times the bound).";

/// Runs `shade verify`; `Ok(false)` when a scene failed.
pub fn run(args: &VerifyArgs) -> Result<bool> {
    let scenes = scene_files(&args.scenes, args.shard, "verify")?;
    // Every scene is read before anything is rendered or written: a bad one stops the run.
    let mut loaded = Vec::with_capacity(scenes.len());
    for (name, path) in &scenes {
        let scene = render::load(
            Some(path),
            (None, None),
            args.root.as_deref(),
            Default::default(),
        )?;
        loaded.push((name.clone(), path.clone(), scene));
    }
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    let gpu = crate::exit::device()?;
    let wgsl = wgsl_files(&args.wgsl)?;
    let mut images: Box<dyn GpuImages> = match wgsl {
        None => Box::new(SceneImages::new(&gpu.device, &gpu.queue, Program::Lit)?),
        Some(files) => Box::new(
            WgslImages::new(&gpu.device, &gpu.queue, Program::Lit, files)
                .map_err(|e| BadInput(format!("--wgsl: {e}")))?,
        ),
    };
    let options = VerifyOptions {
        all_terms: args.all_terms,
        ..VerifyOptions::default()
    };
    let mut cases = Vec::with_capacity(loaded.len());
    for (name, path, scene) in &loaded {
        let start = Instant::now();
        let mut case = Case {
            scene: path.display().to_string(),
            ..Case::new(name)
        };
        match verify_with(scene, &options, images.as_mut()) {
            Ok(v) => {
                let verdict = &v.verdict;
                case.message = verdict.sentence.clone();
                case.figures = Some(Figures::of_verdict(verdict));
                let mut verified = Verified {
                    verdict: Some(artefacts::write_verdict(&args.out, name, verdict)?),
                    terms: Vec::new(),
                };
                if !verdict.passed {
                    case.status = Status::Fail;
                    let (images, terms) = artefacts::write_failure(&args.out, name, &v)?;
                    case.images = images;
                    verified.terms = terms;
                }
                case.verified = Some(verified);
            }
            Err(VerifyError::Render(e)) => {
                return Err(anyhow::Error::new(e)
                    .context(format!("{}: cannot render the scene", path.display())));
            }
            Err(e) => {
                case.status = Status::Error;
                case.message = e.to_string();
            }
        }
        case.seconds = start.elapsed().as_secs_f64();
        println!(
            "{name}: {}{}",
            case.status.label(),
            if case.status == Status::Pass {
                String::new()
            } else {
                format!(": {}", case.message)
            }
        );
        cases.push(case);
    }
    let results = Results {
        adapter: gpu.describe(),
        backend: Some(gpu.backend().to_owned()),
        refs: None,
        tolerance: Tolerance::EXACT,
        shard: args.shard.map(|s| (s.index, s.count)),
        cases,
    };
    results.write(&args.out)?;
    let index = args.out.join("index.html");
    let flavour = html::Flavour {
        tool: "shade verify",
        intro: Some(INTRO),
        accept: false,
    };
    shade::output::write_atomically(&index, html::page(&results, &args.out, &flavour).as_bytes())
        .with_context(|| format!("cannot write {}", index.display()))?;
    if let Some(path) = &args.junit {
        let xml = junit::junit_for(&results, &args.out, "shade verify");
        shade::output::write_atomically(path, xml.as_bytes())
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    println!("{}; report: {}", results.summary(), index.display());
    github::report_for(&results, &args.out, "shade verify")?;
    Ok(!results.failed())
}
