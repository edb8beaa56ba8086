//! `shade check`: render a folder of scenes in one process and compare each with its reference
//! PNG, writing artefacts, `results.json`, an HTML report and optionally JUnit XML; or merge the
//! results of several shards into one report.

mod accept;
pub mod github;
pub use shade::golden::{html, junit};
pub mod shard;
mod unreferenced;

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use anyhow::{bail, Context, Result};
use clap::{Parser, ValueEnum};
use shade::golden::{BlessPolicy, Checker, Drawn, Rules, Tolerance};
use shade::gpu::ImageRenderer;
use shade::{Renderer, RendererOptions};

use crate::exit::BadInput;
use crate::render;
use shade::golden::results::{to_url, Results};
use shard::Shard;

#[derive(Parser)]
pub struct CheckArgs {
    /// Scene files (TOML), model files or folders of them; each scene `NAME.toml` is compared
    /// with `<refs>/NAME.png` (or `<refs>/NAME@BACKEND.png` where the run's backend has its own).
    /// With --accept: the names of the cases to accept.
    scenes: Vec<PathBuf>,
    /// The folder of reference PNGs (with --accept or --review: by default the one the run
    /// used, from its results.json).
    #[arg(long, value_name = "DIR", required_unless_present_any = ["merge", "accept", "review"])]
    refs: Option<PathBuf>,
    /// Where artefacts (`NAME.actual.png`, `NAME.diff.png`, `NAME.report.json`,
    /// `NAME.reference.png`), `results.json` and `index.html` go.
    #[arg(long, value_name = "DIR", default_value = "shade-check")]
    out: PathBuf,
    /// The tolerance preset of shade::golden (exact: no difference; default: deltas up to 2
    /// ignored, 0.1 % of pixels beyond, none beyond 32; loose: 8, 1 %, 64).
    #[arg(long, value_enum, default_value_t = Preset::Default)]
    tolerance: Preset,
    /// Overrides the preset: a pixel whose largest channel delta is above this is bad (0-255).
    #[arg(long, value_name = "DELTA")]
    per_channel: Option<u8>,
    /// Overrides the preset: the largest fraction of bad pixels allowed (0.0-1.0).
    #[arg(long, value_name = "FRACTION")]
    max_bad_fraction: Option<f64>,
    /// Overrides the preset: at most this many bad pixels, beside the fraction.
    #[arg(long, value_name = "COUNT")]
    max_bad_pixels: Option<u64>,
    /// Overrides the preset: no pixel may differ by more than this (0-255).
    #[arg(long, value_name = "DELTA")]
    hard_max: Option<u8>,
    /// Write references, naming each: `--bless` or `--bless=changed` those missing or failing,
    /// `--bless=missing` only the missing ones, `--bless=all` every one. A reference another
    /// backend rendered is kept and the run's own variant `NAME@BACKEND.png` written beside it.
    /// Refused when CI is set, unless --force.
    #[arg(long, value_enum, value_name = "WHICH", num_args = 0..=1, require_equals = true, default_missing_value = "changed")]
    bless: Option<BlessMode>,
    /// Bless even when CI is set; accept over a reference another adapter rendered.
    #[arg(long)]
    force: bool,
    /// Take the actual images of an earlier run (its --out folder, e.g. downloaded from CI) as
    /// references: its failed and missing cases, or the NAMEs given. Names each file written.
    #[arg(long, value_name = "RUN_DIR", conflicts_with_all = ["merge", "review", "bless", "shard"])]
    accept: Option<PathBuf>,
    /// Step through the failures of an earlier run (its --out folder) in the terminal: accept,
    /// reject or skip each.
    #[arg(long, value_name = "RUN_DIR", conflicts_with_all = ["merge", "accept", "bless", "shard"])]
    review: Option<PathBuf>,
    /// References in --refs whose scene is not in this run: `report` names them, `fail` also
    /// fails the run, `delete` removes them (naming each). Not with --shard.
    #[arg(long, value_enum, value_name = "WHAT", conflicts_with_all = ["shard", "merge", "accept", "review"])]
    unreferenced: Option<unreferenced::Unreferenced>,
    /// Also write JUnit XML (one testcase per scene) to FILE.
    #[arg(long, value_name = "FILE")]
    junit: Option<PathBuf>,
    /// Check only shard K of N: the scenes whose name hashes to it (a stable hash, so N jobs
    /// with K = 1..N check every scene exactly once).
    #[arg(long, value_name = "K/N")]
    shard: Option<Shard>,
    /// Merge the results of shards (their --out folders) into one report in --out, instead of
    /// checking scenes.
    #[arg(long, value_name = "DIR", num_args = 1.., conflicts_with_all = ["refs", "scenes", "bless", "shard"])]
    merge: Vec<PathBuf>,
    /// Confine every file a scene reads to DIR (as `shade render --root`).
    #[arg(long, value_name = "DIR")]
    root: Option<PathBuf>,
    /// Print where the run's time went (loading scenes, building pipelines, preparing, drawing,
    /// readback, comparing, the report) and the peak memory, as one JSON object on stderr
    /// (read by `shade bench --suite`).
    #[arg(long)]
    stats: bool,
    /// Keep compiled pipelines in DIR across runs (wgpu's pipeline cache, Vulkan only; safe
    /// for processes sharing DIR, which must be a folder only you can write: its bytes reach the
    /// driver). On lavapipe, whose cache is empty, Mesa's own shader cache does this instead
    /// (docs/performance.md).
    #[arg(long, value_name = "DIR")]
    pipeline_cache: Option<PathBuf>,
    /// Scenes drawn at once, each lane with renderers and pipelines of its own (default 1; more
    /// can pay on machines with more cores: docs/performance.md). Results do not depend on it.
    #[arg(short = 'j', long, value_name = "N")]
    jobs: Option<usize>,
}

/// Where a run's time went, in seconds (`--stats`), summed over the lanes. Lanes and the
/// comparing thread run at once, so the parts add up to more than the run.
#[derive(Default, serde::Serialize)]
struct RunTimes {
    scenes: usize,
    lanes: usize,
    seconds: f64,
    load_s: f64,
    compile_s: f64,
    prepare_s: f64,
    draw_s: f64,
    readback_s: f64,
    compare_s: f64,
    report_s: f64,
    pipelines: usize,
    peak_mb: Option<f64>,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum BlessMode {
    /// References that are missing.
    Missing,
    /// References that are missing or fail.
    Changed,
    /// Every reference.
    All,
}

#[derive(Clone, Copy, ValueEnum)]
enum Preset {
    Exact,
    Default,
    Loose,
}

/// Runs `shade check`; `Ok(false)` when a scene failed or lacks its reference.
pub fn run(args: &CheckArgs) -> Result<bool> {
    if let Some(run_dir) = &args.accept {
        return accept::accept(args, run_dir);
    }
    if let Some(run_dir) = &args.review {
        return accept::review(args, run_dir);
    }
    let started = std::time::Instant::now();
    let mut times = RunTimes::default();
    let results = if args.merge.is_empty() {
        check(args, &mut times)?
    } else {
        merge(args)?
    };
    let reporting = std::time::Instant::now();
    results.write(&args.out)?;
    let index = args.out.join("index.html");
    shade::output::write_atomically(&index, html::html(&results, &args.out).as_bytes())
        .with_context(|| format!("cannot write {}", index.display()))?;
    if let Some(path) = &args.junit {
        shade::output::write_atomically(path, junit::junit(&results, &args.out).as_bytes())
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    for case in results.cases.iter().filter(|c| c.status.is_failure()) {
        let mut rules = case.message.lines();
        eprintln!(
            "{}: {}: {}",
            case.name,
            case.status.label(),
            rules.next().unwrap_or("")
        );
        for rule in rules {
            eprintln!("  {rule}");
        }
        if let Some(reference) = &case.reference {
            eprintln!("  reference: {reference}");
        }
        if let Some(actual) = &case.images.actual {
            eprintln!("  actual:    {}", args.out.join(actual).display());
        }
        if let Some(fix) = &case.fix {
            eprintln!("  {fix}");
        }
    }
    if args.stats {
        times.report_s = reporting.elapsed().as_secs_f64();
        times.seconds = started.elapsed().as_secs_f64();
        times.scenes = results.cases.len();
        times.peak_mb = crate::stats::peak_mb();
        eprintln!("{}", serde_json::to_string(&times)?);
    }
    println!("{}; report: {}", results.summary(), index.display());
    github::report(&results, &args.out)?;
    let orphans_fail = match (args.unreferenced, &args.refs) {
        (Some(what), Some(refs)) => unreferenced::handle(what, refs, &results)?,
        _ => false,
    };
    Ok(!results.failed() && !orphans_fail)
}

fn tolerance(args: &CheckArgs) -> Result<Tolerance> {
    let mut t = match args.tolerance {
        Preset::Exact => Tolerance::EXACT,
        Preset::Default => Tolerance::DEFAULT,
        Preset::Loose => Tolerance::LOOSE,
    };
    if let Some(v) = args.per_channel {
        t.per_channel = v;
    }
    if let Some(v) = args.hard_max {
        t.hard_max = v;
    }
    if let Some(v) = args.max_bad_pixels {
        t = t.max_bad_pixels(v);
    }
    if let Some(v) = args.max_bad_fraction {
        if !(0.0..=1.0).contains(&v) {
            bail!(BadInput(format!(
                "--max-bad-fraction {v}: must lie in 0.0..=1.0"
            )));
        }
        t.max_bad_fraction = v;
    }
    Ok(t)
}

/// The scenes of this run, by name, in name order.
fn scenes(args: &CheckArgs) -> Result<Vec<(String, PathBuf)>> {
    scene_files(&args.scenes, args.shard, "check")
}

/// The scene files named by `paths` (files or folders of them), by name, in name order, those
/// of `shard` only; `verb` (`check`, `verify`) says what is done with them.
pub fn scene_files(
    paths: &[PathBuf],
    shard: Option<Shard>,
    verb: &str,
) -> Result<Vec<(String, PathBuf)>> {
    if paths.is_empty() {
        bail!(BadInput(format!(
            "name the scenes to {verb} (files or folders)"
        )));
    }
    if let Some(missing) = paths.iter().find(|p| !p.exists()) {
        bail!(BadInput(format!(
            "{}: no such scene file or folder",
            missing.display()
        )));
    }
    let mut seen = HashMap::new();
    let mut out = Vec::new();
    for path in render::expand(paths)? {
        let name = path
            .file_stem()
            .unwrap_or_default()
            .to_string_lossy()
            .into_owned();
        if let Some(first) = seen.insert(name.clone(), path.clone()) {
            let shared = if verb == "check" {
                "one reference"
            } else {
                "one name in the report"
            };
            bail!(BadInput(format!(
                "{} and {}: two scenes named `{name}` would share {shared}",
                first.display(),
                path.display()
            )));
        }
        if shard.is_none_or(|s| s.holds(&name)) {
            out.push((name, path));
        }
    }
    out.sort();
    Ok(out)
}

fn check(args: &CheckArgs, times: &mut RunTimes) -> Result<Results> {
    let refs = args
        .refs
        .clone()
        .expect("clap requires --refs without --merge");
    let tolerance = tolerance(args)?;
    if args.jobs == Some(0) {
        bail!(BadInput("-j 0: at least one lane must draw".to_owned()));
    }
    let ci = BlessPolicy::from_env().ci;
    if args.bless.is_some() && ci && !args.force {
        bail!(BadInput(
            "refusing to bless: CI is set (references are blessed locally; --force overrides)"
                .to_owned()
        ));
    }
    if args.unreferenced == Some(unreferenced::Unreferenced::Delete)
        && args.scenes.iter().any(|p| !p.is_dir())
    {
        bail!(BadInput(
            "--unreferenced=delete needs whole folders of scenes: with a scene file named, every \
             other scene's reference would count as unreferenced"
                .to_owned()
        ));
    }
    let scenes = scenes(args)?;
    // Every scene, and its rules, is read before anything is rendered or written: a bad one
    // stops the run.
    let mut rules = HashMap::new();
    for (name, path) in &scenes {
        render::load(
            Some(path),
            (None, None),
            args.root.as_deref(),
            Default::default(),
        )?;
        if let Some(r) = scene_rules(path, tolerance)? {
            rules.insert(name.clone(), r);
        }
    }
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    let gpu = crate::exit::device()?;
    let bless = match args.bless {
        None => BlessPolicy::NEVER,
        Some(BlessMode::Missing) => BlessPolicy::from_vars(Some("missing"), None),
        Some(BlessMode::Changed) => BlessPolicy::from_vars(Some("changed"), None),
        Some(BlessMode::All) => BlessPolicy::ALL,
    };
    let checker = Checker::new(&refs)
        .output(&args.out)
        .tolerance(tolerance)
        .adapter_info(gpu.describe())
        .backend(gpu.backend())
        .bless(bless.in_ci(ci && !args.force))
        .record(false);
    // The references' own rules (`NAME.check.toml`) too, before anything is rendered.
    for (name, _) in &scenes {
        checker
            .rules_for(name, rules.get(name))
            .map_err(|e| BadInput(e.to_string()))?;
    }
    // The cache is an optimisation: a folder that cannot hold it is named, not fatal.
    let store =
        args.pipeline_cache.as_ref().and_then(|dir| {
            match shade::gpu::PipelineStore::open(&gpu.device, &gpu.adapter.get_info(), dir) {
                Ok(Some(store)) => Some(store),
                Ok(None) => {
                    log::warn!(
                        "--pipeline-cache {}: the {} backend keeps no pipeline cache; not used",
                        dir.display(),
                        gpu.backend()
                    );
                    None
                }
                Err(e) => {
                    log::warn!(
                        "--pipeline-cache {}: cannot keep a cache there ({e}); not used",
                        dir.display()
                    );
                    None
                }
            }
        });
    // Scenes are drawn on `jobs` lanes while another thread compares the images drawn so far
    // and writes their artefacts.
    let compare = std::sync::Mutex::new(Duration::ZERO);
    let jobs = args.jobs.unwrap_or_else(default_jobs);
    let lanes: Vec<Lane> = (0..jobs.min(scenes.len()).max(1))
        .map(|_| Lane::default())
        .collect();
    let draw = |lane: &mut Lane, name: &str, path: &Path| -> Result<Drawn> {
        let start = Instant::now();
        if let Some(r) = rules.get(name).filter(|r| !r.runs_on(gpu.backend())) {
            return Ok(Drawn::Case(Box::new(shade::golden::skipped_case(
                name,
                path,
                r,
                gpu.backend(),
            ))));
        }
        let scene = render::load(
            Some(path),
            (None, None),
            args.root.as_deref(),
            Default::default(),
        )?;
        let loaded = Instant::now();
        lane.load += loaded - start;
        let options = RendererOptions::for_encoding(scene.image.encoding);
        let images = lane.renderers.entry(options).or_insert_with(|| {
            let mut renderer = Renderer::new(&gpu.device, options);
            renderer.set_pipeline_cache(store.as_ref().map(|s| s.cache().clone()));
            let mut images = ImageRenderer::new(&gpu.device, &gpu.queue, renderer);
            images.time_on_gpu(false);
            images
        });
        let image = images
            .render(&gpu.device, &gpu.queue, &scene)
            .with_context(|| format!("{}: cannot render the scene", path.display()))?;
        lane.render += loaded.elapsed();
        Ok(Drawn::Image(image))
    };
    let check_one = |name: &str, image: &image::RgbaImage| -> Result<shade::golden::Case> {
        let start = Instant::now();
        let fix = |missing| fix(name, checker.output_dir(), ci, missing);
        let case =
            shade::golden::case_of(&checker, name, image, rules.get(name), gpu.backend(), &fix)?;
        *compare
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner) += start.elapsed();
        Ok(case)
    };
    let (cases, lanes) = shade::golden::check_overlapped(&scenes, lanes, draw, check_one)?;
    times.compare_s = compare
        .into_inner()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
        .as_secs_f64();
    times.lanes = lanes.len();
    let mut render = 0.0;
    for lane in &lanes {
        times.load_s += lane.load.as_secs_f64();
        render += lane.render.as_secs_f64();
        for images in lane.renderers.values() {
            times.compile_s += images.renderer().compile_seconds();
            times.draw_s += images.wait_seconds();
            times.readback_s += images.readback_seconds();
            times.pipelines += images.renderer().pipeline_count();
        }
    }
    times.prepare_s = (render - times.compile_s - times.draw_s - times.readback_s).max(0.0);
    if let Some(store) = &store {
        match store.save() {
            Ok(saved) => log::info!(
                "pipeline cache {}: {} bytes read, {saved} saved",
                store.path().display(),
                store.loaded_bytes()
            ),
            Err(e) => log::warn!("cannot save {}: {e}", store.path().display()),
        }
    }
    Ok(Results {
        adapter: gpu.describe(),
        backend: Some(gpu.backend().to_owned()),
        refs: Some(
            refs.canonicalize()
                .unwrap_or(refs.clone())
                .display()
                .to_string(),
        ),
        tolerance,
        shard: args.shard.map(|s| (s.index, s.count)),
        cases,
    })
}

/// One lane of a run: its renderers (so its own pipelines) and where its time went.
#[derive(Default)]
struct Lane {
    renderers: HashMap<RendererOptions, ImageRenderer>,
    load: Duration,
    render: Duration,
}

/// Lanes when `--jobs` is not given: one. On the 2-core machine docs/performance.md measures,
/// a second lane made a suite of new features 10 % faster and a warm suite 5 % slower, with
/// twice the memory; the one lane already builds a scene's pipelines on every core and
/// compares on another thread.
fn default_jobs() -> usize {
    1
}

/// The `[check]` table of a scene file (`None` for a model file, or a scene without one), over
/// the run's tolerance.
fn scene_rules(path: &Path, tolerance: Tolerance) -> Result<Option<Rules>> {
    if render::is_model(path) {
        return Ok(None);
    }
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    Rules::from_scene_toml_over(&text, path, tolerance).map_err(|e| BadInput(e.to_string()).into())
}

/// How to act on the failure of `name`, whose actual image is in `out`: locally, accept it or
/// bless; under CI, download `out` and accept it where the references live.
fn fix(name: &str, out: &Path, ci: bool, missing: bool) -> String {
    if ci {
        format!(
            "if the actual image is right: download this run's folder {} (upload it as a CI \
             artefact) and accept it where the references live: \
             `shade check --accept <downloaded folder> {name}`",
            out.display()
        )
    } else {
        format!(
            "if the actual image is right, accept it: `shade check --accept {} {name}` \
             (or rerun with {})",
            out.display(),
            if missing {
                "--bless=missing"
            } else {
                "--bless"
            }
        )
    }
}

/// Whether `a` and `b` name one existing file.
fn same_file(a: &Path, b: &Path) -> bool {
    matches!((a.canonicalize(), b.canonicalize()), (Ok(a), Ok(b)) if a == b)
}

fn merge(args: &CheckArgs) -> Result<Results> {
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    let mut all: Option<Results> = None;
    let mut names = HashMap::new();
    for dir in &args.merge {
        let mut part = Results::read(dir).map_err(|e| {
            BadInput(format!(
                "{e}; run `shade check --out {}` there first",
                dir.display()
            ))
        })?;
        // The images come along, so the merged folder stands on its own (uploaded as one
        // artefact); cases never overlap, so their file names do not either.
        // (An image that is not there keeps its path, relative to the merged folder.)
        let prefix = shade::golden::results::relative_path(&args.out, dir)?;
        for case in &mut part.cases {
            for image in case.files_mut() {
                let from = dir.join(&*image);
                let name = from.file_name().map(|n| n.to_string_lossy().into_owned());
                let Some(name) = name.filter(|_| from.is_file()) else {
                    *image = to_url(&prefix.join(&*image));
                    continue;
                };
                let to = args.out.join(&name);
                if !same_file(&from, &to) {
                    std::fs::copy(&from, &to).with_context(|| {
                        format!("cannot copy {} into {}", from.display(), args.out.display())
                    })?;
                }
                *image = name;
            }
        }
        for case in &part.cases {
            if let Some(other) = names.insert(case.name.clone(), dir.clone()) {
                bail!(BadInput(format!(
                    "`{}` is in both {} and {}: the shards overlap",
                    case.name,
                    other.display(),
                    dir.display()
                )));
            }
        }
        match &mut all {
            None => {
                all = Some(Results {
                    shard: None,
                    ..part
                })
            }
            Some(all) => {
                if all.tolerance != part.tolerance {
                    bail!(BadInput(format!(
                        "{}: checked with another tolerance than {}",
                        dir.display(),
                        args.merge[0].display()
                    )));
                }
                if !all.adapter.split("; ").any(|a| a == part.adapter) {
                    all.adapter = format!("{}; {}", all.adapter, part.adapter);
                }
                all.cases.extend(part.cases);
            }
        }
    }
    let mut all = all.expect("clap requires at least one --merge folder");
    all.cases.sort_by(|a, b| a.name.cmp(&b.name));
    Ok(all)
}
