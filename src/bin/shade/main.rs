//! The `shade` command line: render scenes and models to PNG or EXR, print shader variants,
//! measure error against cost and speed against the floor, print the adapter.

mod bench;
mod check;
mod environment;
mod exit;
mod model_choice;
mod render;
mod report;
mod stats;
mod verify;

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use shade::gpu::low_level::scene_pipelines;
use shade::gpu::Program;

#[derive(Parser)]
#[command(
    name = "shade",
    version,
    about = "Render the classic local illumination model on the GPU",
    after_help = exit::HELP
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render a scene file, a model file (.gltf, .glb, .obj) or the built-in demo to PNG or EXR.
    #[command(after_help = exit::HELP)]
    Render(render::RenderArgs),
    /// Print the final WGSL of every pipeline a scene uses, with its feature key.
    #[command(after_help = exit::HELP)]
    Shader(ShaderArgs),
    /// Render scenes and compare each with its reference PNG: artefacts, an HTML report
    /// (index.html), JUnit XML, shards. Exit code 1 when a scene fails or lacks its reference.
    #[command(after_help = exit::CHECK_HELP)]
    Check(check::CheckArgs),
    /// Render scenes and compare each with shade's f64 reference within its derived bounds: no
    /// stored image; a failure names the wrong term of the equation. Artefacts, an HTML report
    /// (index.html), JUnit XML, shards, as `shade check`. Exit code 1 when a scene fails.
    #[command(after_help = verify::HELP)]
    Verify(verify::VerifyArgs),
    /// Print the adapter shade renders on.
    Info,
    /// Measure each shading mode's error against the exact image, and its cost, on this machine.
    Report(report::ReportArgs),
    /// Time the benchmark scenes: cold start, warm frames, GPU time, the constant-colour floor,
    /// PNG encoding and peak memory; with --scaling, time against pixels, triangles and lights.
    Bench(bench::BenchArgs),
}

#[derive(Parser)]
struct ShaderArgs {
    /// Scene or model file; without it, the built-in demo.
    scene: Option<PathBuf>,
    /// Print the general shader instead of the specialised variants.
    #[arg(long)]
    general: bool,
}

fn main() {
    environment::prepare();
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn")).init();
    let cli = Cli::parse();
    let judged = match &cli.command {
        Command::Check(args) => Some(check::run(args)),
        Command::Verify(args) => Some(verify::run(args)),
        _ => None,
    };
    let code = if let Some(judged) = judged {
        match judged {
            Ok(true) => exit::OK,
            Ok(false) => exit::MISMATCH,
            Err(e) => exit::report(&e),
        }
    } else {
        match run(cli) {
            Ok(()) => exit::OK,
            Err(e) => exit::report(&e),
        }
    };
    exit::end(code)
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Check(_) | Command::Verify(_) => unreachable!("handled in main"),
        Command::Render(args) => render::run(&args),
        Command::Bench(args) => bench::run(&args),
        Command::Shader(args) => shader(&args),
        Command::Report(args) => report::run(&args),
        Command::Info => {
            let gpu = exit::device()?;
            println!("{}", gpu.describe());
            Ok(())
        }
    }
}

fn shader(args: &ShaderArgs) -> Result<()> {
    let scene = render::load(
        args.scene.as_deref(),
        (None, None),
        None,
        Default::default(),
    )?;
    let program = if args.general {
        Program::General
    } else {
        Program::Lit
    };
    let (variants, of_object) =
        scene_pipelines(&scene, &program).context("cannot compose the shaders")?;
    // Which pipeline each object got, and why that kind: the measured choice is in
    // docs/performance.md ("Compile or run") and `shade bench --suite`.
    let kind = if args.general {
        "the general pipeline (every feature: one compile serves every scene, frames \
         1.6-4.3x slower on lavapipe, docs/specialisation.md)"
    } else {
        "a pipeline specialised to its features (a compile per new key, the fastest frames; \
         measured against the general one by `shade bench --suite`)"
    };
    println!(
        "// {} objects, {} pipelines; each object is drawn with {kind}",
        of_object.len(),
        variants.len()
    );
    for (object, pipeline) in of_object.iter().enumerate() {
        println!(
            "//   object {object} ({:?}): pipeline {}",
            scene.mode_of(&scene.objects[object]),
            pipeline + 1
        );
    }
    for (i, (key, wgsl)) in variants.iter().enumerate() {
        println!("// ==== pipeline {} of {}: {key}", i + 1, variants.len());
        println!("{wgsl}");
    }
    Ok(())
}
