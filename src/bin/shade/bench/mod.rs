//! `shade bench`: how fast headless rendering is on this machine, scene by scene, against the
//! floor (the same geometry with a constant-colour fragment stage), and how it scales.

mod equation;
mod measure;
mod scaling;
mod soak;
mod suite;
mod summary;
mod verify_cost;

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use serde::Serialize;
use shade::{HeadlessGpu, Scene};

use crate::exit;
use summary::Summary;

/// The shipped benchmark scenes.
const BENCH_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/bench");
/// The shipped example scenes (soaked with the benchmark scenes).
const SCENES_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/scenes");

/// Options of `shade bench`.
#[derive(clap::Args)]
pub struct BenchArgs {
    /// Scene files to time; without any, every scene in the shipped assets/bench/.
    pub scenes: Vec<PathBuf>,
    /// Warm frames per scene (each also drawn by the floor).
    #[arg(long, value_name = "N", default_value_t = 30)]
    pub frames: usize,
    /// Cold runs (`shade render` as a new process) per scene; 0 leaves them out.
    #[arg(long, value_name = "N", default_value_t = 5)]
    pub cold_runs: usize,
    /// Also time cold runs with Mesa's on-disk shader cache disabled.
    #[arg(long)]
    pub no_cache: bool,
    /// Also sweep pixels (256² to 4K), triangles (1 k to 4 M) and lights (1 to 256) and fit
    /// the exponent of time against each.
    #[arg(long)]
    pub scaling: bool,
    /// Smaller sweeps (for a quick look; docs/performance.md's numbers use the full ones).
    #[arg(long)]
    pub quick: bool,
    /// Print the results as JSON on stdout instead of tables.
    #[arg(long)]
    pub json: bool,
    /// Also write the JSON results to this file.
    #[arg(long, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// Instead of timing, measure whether memory holds steady: N warm frames of each scene in
    /// every shading mode and N prepare/render/drop cycles (without scenes: every shipped
    /// benchmark and example scene), then the batch renderer (see --soak-batch).
    #[arg(long, value_name = "N")]
    pub soak: Option<usize>,
    /// Scene counts of the two batches --soak compares (0,0 leaves the batch out).
    #[arg(
        long,
        value_name = "SMALL,LARGE",
        default_value = "10,1000",
        value_delimiter = ','
    )]
    pub soak_batch: Vec<usize>,
    /// Instead of timing frames, time `shade verify`'s work per scene against `shade check`'s
    /// (without scenes: the shipped assets/scenes), --frames runs of each (at most 5).
    #[arg(long)]
    pub verify: bool,
    /// Instead of timing frames, time a golden suite: `shade check DIR` in one process
    /// (--cold-runs times, at least 1) against one process per scene, with the split of the
    /// time (compile, prepare, draw, readback, compare), peak memory, and the folder drawn with
    /// the specialised pipelines against the general one.
    #[arg(long, value_name = "DIR")]
    pub suite: Option<PathBuf>,
    /// The suite's references (--suite); without it, they are blessed into a scratch folder
    /// first.
    #[arg(
        long,
        value_name = "DIR",
        requires = "suite",
        conflicts_with = "copies"
    )]
    pub refs: Option<PathBuf>,
    /// Time K copies of the --suite folder side by side (scenes renamed `NAME-01`, …): a suite
    /// of many scenes sharing their pipelines.
    #[arg(long, value_name = "K", requires = "suite")]
    pub copies: Option<usize>,
    /// Instead of timing scenes, time one scene (default: the shipped sphere-720p) drawn by the
    /// floor, by shaders that build the equation up term by term over the same fragments, and
    /// by the lit pipeline: what each term costs (--frames frames each, in turn).
    #[arg(long)]
    pub equation: bool,
}

/// The results of one scene (the `--json` object).
#[derive(Debug, Serialize)]
struct SceneResult {
    scene: String,
    width: u32,
    height: u32,
    triangles: u64,
    lights: usize,
    /// Median warm frame: render + readback, ms.
    warm_ms: f64,
    /// Median cold run: process start to PNG on disk, s.
    cold_s: Option<f64>,
    /// Median cold run with the shader cache disabled, s.
    cold_no_cache_s: Option<f64>,
    /// Median GPU time of the render pass, ms (timestamp queries).
    gpu_ms: Option<f64>,
    /// Median warm frame of the floor, ms.
    floor_ms: f64,
    /// warm_ms / floor_ms.
    floor_ratio: f64,
    /// Median PNG encode, ms.
    encode_ms: f64,
    png_bytes: usize,
    /// Median peak resident memory of a cold run, MiB.
    peak_mb: Option<f64>,
    /// Prepare plus first frame in a warm process, ms.
    first_ms: f64,
    /// With shadowed lights: the median frame that draws the maps again, ms.
    shadowed_frame_ms: Option<f64>,
    /// The shadow pass alone: the median over pairs of a frame that draws the maps minus the
    /// same frame reusing them, ms.
    shadow_pass_ms: Option<f64>,
    /// The same scene with shadows off, ms; `shadowed_frame_ms / unshadowed_ms` is the cost.
    unshadowed_ms: Option<f64>,
    /// Every measured quantity with its spread.
    spread: Spread,
}

#[derive(Debug, Serialize)]
struct Spread {
    warm_ms: Summary,
    floor_ms: Summary,
    gpu_ms: Option<Summary>,
    floor_gpu_ms: Option<Summary>,
    encode_ms: Summary,
    cold_s: Option<Summary>,
    cold_no_cache_s: Option<Summary>,
    peak_mb: Option<Summary>,
}

#[derive(Debug, Serialize)]
struct Batch {
    scenes: usize,
    /// All scenes in one `shade render` process, s.
    together_s: Summary,
    /// The sum of one process per scene, s.
    apart_s: Summary,
    scenes_per_s: f64,
    speedup: f64,
}

#[derive(Debug, Serialize)]
struct Report {
    adapter: String,
    cpus: usize,
    scenes: Vec<SceneResult>,
    batch: Option<Batch>,
    scaling: Vec<scaling::Sweep>,
}

#[derive(Debug, Serialize)]
struct SoakReport {
    adapter: String,
    frames: usize,
    soak: soak::Soak,
}

fn default_scenes() -> Result<Vec<PathBuf>> {
    scenes_in(BENCH_DIR)
}

fn scenes_in(dir: &str) -> Result<Vec<PathBuf>> {
    let mut found: Vec<PathBuf> = std::fs::read_dir(dir)
        .with_context(|| {
            format!("cannot read the shipped scenes in {dir}: name scene files instead")
        })?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    found.sort();
    Ok(found)
}

/// Runs `shade bench`.
pub fn run(args: &BenchArgs) -> Result<()> {
    if args.frames < 3 {
        bail!(exit::BadInput(format!(
            "--frames {} is out of range: must be at least 3",
            args.frames
        )));
    }
    if let Some(n) = args.soak {
        return run_soak(args, n);
    }
    if args.verify {
        return run_verify(args);
    }
    if let Some(folder) = &args.suite {
        return run_suite(args, folder);
    }
    if args.equation {
        return run_equation(args);
    }
    let paths = if args.scenes.is_empty() {
        default_scenes()?
    } else {
        args.scenes.clone()
    };
    let scenes: Vec<(PathBuf, Scene)> = paths
        .iter()
        .map(|p| {
            Ok((
                p.clone(),
                crate::render::load(Some(p), (None, None), None, Default::default())?,
            ))
        })
        .collect::<Result<_>>()?;
    let gpu = crate::exit::device_with_timestamps()?;
    let progress = |what: &str| {
        if !args.json {
            eprintln!("  timing {what}");
        }
    };
    let tmp = tempfile::Builder::new()
        .prefix("shade-bench-")
        .tempdir()
        .context("cannot create a scratch folder")?;
    let mut results = Vec::new();
    for (path, scene) in &scenes {
        progress(&path.display().to_string());
        results.push(time_scene(gpu, path, scene, args, tmp.path())?);
    }
    let batch = if args.cold_runs > 0 && scenes.len() > 1 {
        progress("the batch");
        let list: Vec<&Path> = paths.iter().map(PathBuf::as_path).collect();
        // A failed batch (e.g. two scenes with the same file name, which a batch refuses) is
        // reported and left out; the per-scene results stand.
        match measure::batch(&list, tmp.path(), args.cold_runs.min(3)) {
            Ok((together, apart)) => Some(Batch {
                scenes: list.len(),
                scenes_per_s: list.len() as f64 / together.median,
                speedup: apart.median / together.median,
                together_s: together,
                apart_s: apart,
            }),
            Err(e) => {
                eprintln!("warning: the batch was not timed: {e:#}");
                None
            }
        }
    } else {
        None
    };
    let scaling = if args.scaling {
        scaling::run(gpu, args.frames.min(10), args.quick, &progress)?
    } else {
        Vec::new()
    };
    let report = Report {
        adapter: gpu.describe(),
        cpus: std::thread::available_parallelism().map_or(1, usize::from),
        scenes: results,
        batch,
        scaling,
    };
    emit(args, &report, || {
        print_tables(&report, gpu.has_timestamps());
    })
}

/// Writes `report` as JSON to `--output` if given, and prints it (`--json`) or, with `tables`,
/// as tables.
fn emit(args: &BenchArgs, report: &impl Serialize, tables: impl FnOnce()) -> Result<()> {
    let json = serde_json::to_string_pretty(report)?;
    if let Some(out) = &args.output {
        shade::output::write_atomically(out, json.as_bytes())?;
    }
    if args.json {
        println!("{json}");
    } else {
        tables();
    }
    Ok(())
}

/// `shade bench --soak N`.
#[derive(Debug, Serialize)]
struct VerifyReport {
    adapter: String,
    cpus: usize,
    runs: usize,
    verify: Vec<verify_cost::VerifyCost>,
}

/// `shade bench --verify`.
fn run_verify(args: &BenchArgs) -> Result<()> {
    let paths = if args.scenes.is_empty() {
        scenes_in(SCENES_DIR)?
    } else {
        args.scenes.clone()
    };
    let scenes: Vec<(PathBuf, Scene)> = paths
        .iter()
        .map(|p| {
            Ok((
                p.clone(),
                crate::render::load(Some(p), (None, None), None, Default::default())?,
            ))
        })
        .collect::<Result<_>>()?;
    let gpu = crate::exit::device()?;
    let tmp = tempfile::Builder::new()
        .prefix("shade-bench-verify-")
        .tempdir()
        .context("cannot create a scratch folder")?;
    let progress = |what: &str| {
        if !args.json {
            eprintln!("  timing {what}");
        }
    };
    let runs = args.frames.min(5);
    let verify = verify_cost::run(gpu, &scenes, runs, tmp.path(), &progress)?;
    let report = VerifyReport {
        adapter: gpu.describe(),
        cpus: std::thread::available_parallelism().map_or(1, usize::from),
        runs,
        verify,
    };
    emit(args, &report, || {
        println!(
            "adapter: {} ({} CPUs), {runs} runs each, medians",
            report.adapter, report.cpus
        );
        verify_cost::print(&report.verify);
    })
}

/// `shade bench --equation [SCENE]`.
fn run_equation(args: &BenchArgs) -> Result<()> {
    let path = match args.scenes.as_slice() {
        [] => PathBuf::from(BENCH_DIR).join("sphere-720p.toml"),
        [one] => one.clone(),
        _ => bail!(exit::BadInput(
            "--equation times one scene: name at most one".to_owned()
        )),
    };
    let scene = crate::render::load(Some(&path), (None, None), None, Default::default())?;
    let gpu = crate::exit::device()?;
    let report = equation::run(gpu, &scene, &path, args.frames)?;
    emit(args, &report, || equation::print(&report))
}

/// `shade bench --suite DIR`.
fn run_suite(args: &BenchArgs, folder: &Path) -> Result<()> {
    let progress = |what: &str| {
        if !args.json {
            eprintln!("  timing {what}");
        }
    };
    let gpu = crate::exit::device()?;
    let suite = suite::run(
        folder,
        args.copies.unwrap_or(1),
        args.refs.as_deref(),
        args.cold_runs.max(1),
        &progress,
    )?;
    #[derive(Serialize)]
    struct SuiteReport<'a> {
        adapter: String,
        cpus: usize,
        suite: &'a suite::Suite,
    }
    let report = SuiteReport {
        adapter: gpu.describe(),
        cpus: std::thread::available_parallelism().map_or(1, usize::from),
        suite: &suite,
    };
    emit(args, &report, || {
        println!("adapter: {} ({} CPUs)", report.adapter, report.cpus);
        suite::print(&suite);
    })
}

fn run_soak(args: &BenchArgs, n: usize) -> Result<()> {
    if n < 10 {
        bail!(exit::BadInput(format!(
            "--soak {n} is out of range: must be at least 10"
        )));
    }
    let paths = if args.scenes.is_empty() {
        let mut all = default_scenes()?;
        all.extend(scenes_in(SCENES_DIR)?);
        all
    } else {
        args.scenes.clone()
    };
    let gpu = crate::exit::device()?;
    let mut runs = Vec::new();
    for path in &paths {
        if !args.json {
            eprintln!("  soaking {}", path.display());
        }
        let scene = crate::render::load(Some(path), (None, None), None, Default::default())?;
        let name = path.file_stem().unwrap_or_default().to_string_lossy();
        runs.extend(
            soak::scene(gpu, &name, &scene, n)
                .with_context(|| format!("soaking {}", path.display()))?,
        );
    }
    let batch = match args.soak_batch[..] {
        [small, large] if small > 0 && large > 0 => {
            if !args.json {
                eprintln!("  soaking the batch: {small} scenes, then {large}");
            }
            let tmp = tempfile::Builder::new()
                .prefix("shade-bench-")
                .tempdir()
                .context("cannot create a scratch folder")?;
            Some(soak::batch(&paths, tmp.path(), small, large)?)
        }
        [_, _] => None,
        _ => bail!(exit::BadInput(
            "--soak-batch takes two scene counts: SMALL,LARGE".into()
        )),
    };
    let report = SoakReport {
        adapter: gpu.describe(),
        frames: n,
        soak: soak::Soak { runs, batch },
    };
    emit(args, &report, || {
        println!("adapter: {}", report.adapter);
        soak::print(&report.soak);
    })
}

fn time_scene(
    gpu: &HeadlessGpu,
    path: &Path,
    scene: &Scene,
    args: &BenchArgs,
    tmp: &Path,
) -> Result<SceneResult> {
    let warm = measure::warm(gpu, scene, args.frames)
        .with_context(|| format!("timing {}", path.display()))?;
    let cold = if args.cold_runs > 0 {
        Some(measure::cold(path, tmp, args.cold_runs, args.no_cache)?)
    } else {
        None
    };
    let name = path.file_stem().unwrap_or_default().to_string_lossy();
    Ok(SceneResult {
        scene: name.into_owned(),
        width: scene.image.width,
        height: scene.image.height,
        triangles: warm.triangles,
        lights: scene.lights.len(),
        warm_ms: warm.warm.median,
        cold_s: cold.as_ref().map(|c| c.wall.median),
        cold_no_cache_s: cold
            .as_ref()
            .and_then(|c| c.wall_no_cache.map(|s| s.median)),
        gpu_ms: warm.gpu.map(|s| s.median),
        floor_ms: warm.floor.median,
        floor_ratio: warm.warm.median / warm.floor.median,
        encode_ms: warm.encode.median,
        png_bytes: warm.png_bytes,
        peak_mb: cold.as_ref().and_then(|c| c.peak_mb.map(|s| s.median)),
        first_ms: warm.first_ms,
        shadowed_frame_ms: warm.shadowed.as_ref().map(|s| s.redrawn.median),
        shadow_pass_ms: warm.shadowed.as_ref().map(|s| s.pass.median),
        unshadowed_ms: warm.shadowed.as_ref().map(|s| s.unshadowed.median),
        spread: Spread {
            warm_ms: warm.warm,
            floor_ms: warm.floor,
            gpu_ms: warm.gpu,
            floor_gpu_ms: warm.floor_gpu,
            encode_ms: warm.encode,
            cold_s: cold.as_ref().map(|c| c.wall),
            cold_no_cache_s: cold.as_ref().and_then(|c| c.wall_no_cache),
            peak_mb: cold.as_ref().and_then(|c| c.peak_mb),
        },
    })
}

fn opt(v: Option<f64>, scale: f64, digits: usize) -> String {
    v.map_or_else(|| "-".to_owned(), |v| format!("{:.digits$}", v * scale))
}

fn print_tables(report: &Report, timestamps: bool) {
    println!("adapter: {} ({} CPUs)", report.adapter, report.cpus);
    println!(
        "{:<16} {:>9} {:>9} {:>8} {:>10} {:>8} {:>9} {:>7} {:>9} {:>8} {:>8} {:>8}",
        "scene",
        "size",
        "triangles",
        "lights",
        "warm ms",
        "±IQR %",
        "floor ms",
        "ratio",
        "gpu ms",
        "encode",
        "cold ms",
        "peak MB"
    );
    for s in &report.scenes {
        println!(
            "{:<16} {:>9} {:>9} {:>8} {:>10.2} {:>8.0} {:>9.2} {:>7.2} {:>9} {:>8.2} {:>8} {:>8}",
            s.scene,
            format!("{}x{}", s.width, s.height),
            s.triangles,
            s.lights,
            s.warm_ms,
            s.spread.warm_ms.spread_percent(),
            s.floor_ms,
            s.floor_ratio,
            opt(s.gpu_ms, 1.0, 2),
            s.encode_ms,
            opt(s.cold_s, 1e3, 0),
            opt(s.peak_mb, 1.0, 0),
        );
    }
    if !timestamps {
        println!("(gpu ms: this adapter has no timestamp queries)");
    }
    for s in &report.scenes {
        if let (Some(frame), Some(pass), Some(off)) =
            (s.shadowed_frame_ms, s.shadow_pass_ms, s.unshadowed_ms)
        {
            println!(
                "{}: shadows redrawn {frame:.2} ms a frame (of it the shadow pass {pass:.2} ms); maps reused {:.2} ms; shadows off {off:.2} ms: {:.2}x redrawn, {:.2}x reused",
                s.scene,
                s.warm_ms,
                frame / off,
                s.warm_ms / off
            );
        }
    }
    if report.scenes.iter().any(|s| s.cold_no_cache_s.is_some()) {
        for s in &report.scenes {
            println!(
                "{}: cold {} ms with the shader cache, {} ms without",
                s.scene,
                opt(s.cold_s, 1e3, 0),
                opt(s.cold_no_cache_s, 1e3, 0)
            );
        }
    }
    if let Some(b) = &report.batch {
        println!(
            "batch: {} scenes in one process {:.2} s ({:.1} scenes/s), one process each {:.2} s: {:.1}x faster",
            b.scenes, b.together_s.median, b.scenes_per_s, b.apart_s.median, b.speedup
        );
    }
    for sweep in &report.scaling {
        println!(
            "\nscaling with {}: exponent {} (upper half {}, floor {}); line {} ms per unit + {} ms, R² {}",
            sweep.sweep,
            opt(sweep.exponent, 1.0, 2),
            opt(sweep.exponent_upper, 1.0, 2),
            opt(sweep.floor_exponent, 1.0, 2),
            opt(sweep.ms_per_unit, 1.0, 7),
            opt(sweep.fixed_ms, 1.0, 2),
            opt(sweep.linear_r2, 1.0, 3),
        );
        println!(
            "{:>12} {:>11} {:>10} {:>10} {:>10} {:>9}",
            sweep.sweep, "size", "triangles", "warm ms", "floor ms", "gpu ms"
        );
        for p in &sweep.points {
            println!(
                "{:>12} {:>11} {:>10} {:>10.2} {:>10.2} {:>9}",
                p.x,
                format!("{}x{}", p.width, p.height),
                p.triangles,
                p.warm_ms,
                p.floor_ms,
                opt(p.gpu_ms, 1.0, 2)
            );
        }
    }
}
