//! `shade render`: one scene to a PNG or EXR file, or many scenes (files and folders) into a
//! folder in one process, reusing the device, the pipelines, the target and the readback buffer.

use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{bail, Result};
use clap::{Parser, ValueEnum};
use shade::gpu::{ImageRenderer, Program};
use shade::scene::{ShadingMode, SpecularForm, ToneMap};
use shade::{HeadlessGpu, Renderer, RendererOptions, Scene};

use crate::exit;
use crate::stats;

#[derive(Parser)]
pub struct RenderArgs {
    /// Scene files (TOML), model files (.gltf, .glb, .obj) or folders of them; without any, the
    /// built-in demo. With more than one, or a folder, every scene is rendered in one process to
    /// `<output>/<name>.png`.
    scenes: Vec<PathBuf>,
    /// Output file: .png (8-bit, encoded as the scene says) or .exr (32-bit float, linear). For
    /// many scenes, the folder the PNGs go to (default `renders`).
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// Shading mode for every object (overrides the file, per-object choices included).
    #[arg(long, value_enum)]
    mode: Option<Mode>,
    /// Specular form.
    #[arg(long, value_enum)]
    specular: Option<Specular>,
    /// Tone map applied before encoding (`none` keeps values above 1 in EXR output).
    #[arg(long, value_enum)]
    tone_map: Option<Tone>,
    /// Image width in pixels.
    #[arg(long)]
    width: Option<u32>,
    /// Image height in pixels.
    #[arg(long)]
    height: Option<u32>,
    /// Render with the general shader holding every feature, not the variants specialised to
    /// the scene (for comparison).
    #[arg(long)]
    general: bool,
    /// Print where the time went (load, GPU start, render, PNG encode, write) and the peak
    /// memory, as one JSON object per scene on stderr.
    #[arg(long)]
    stats: bool,
}

#[derive(Clone, Copy, ValueEnum)]
enum Mode {
    Flat,
    Gouraud,
    Phong,
}

#[derive(Clone, Copy, ValueEnum)]
enum Specular {
    Phong,
    BlinnPhong,
}

#[derive(Clone, Copy, ValueEnum)]
enum Tone {
    Clamp,
    Reinhard,
    None,
}

/// Whether `path` names a model file rather than a scene file.
pub fn is_model(path: &Path) -> bool {
    matches!(extension(path).as_deref(), Some("gltf" | "glb" | "obj"))
}

fn extension(path: &Path) -> Option<String> {
    path.extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
}

/// The scene to render: a scene file, a model file framed for `size`, or the demo.
pub fn load(path: Option<&Path>, size: (Option<u32>, Option<u32>)) -> Result<Scene> {
    Ok(match path {
        Some(p) if is_model(p) => {
            let options = shade::import::ImportOptions {
                width: size.0,
                height: size.1,
                ..Default::default()
            };
            shade::import::load_scene_with(p, &options)?
        }
        Some(p) => Scene::load(p)?,
        None => Scene::demo(),
    })
}

/// Runs `shade render`.
pub fn run(args: &RenderArgs) -> Result<()> {
    let batch = args.scenes.len() > 1 || args.scenes.iter().any(|p| p.is_dir());
    if batch {
        return render_batch(args);
    }
    let output = args
        .output
        .clone()
        .unwrap_or_else(|| PathBuf::from("render.png"));
    render_one(args, args.scenes.first().map(PathBuf::as_path), &output)
}

fn render_one(args: &RenderArgs, scene_path: Option<&Path>, output: &Path) -> Result<()> {
    let start = Instant::now();
    if let Some(scene_path) = scene_path {
        if same_file(scene_path, output) {
            bail!(exit::BadInput(format!(
                "the output {} is the input file itself",
                output.display()
            )));
        }
    }
    let exr = match extension(output).as_deref() {
        Some("png") => false,
        Some("exr") => true,
        _ => bail!(exit::BadInput(format!(
            "{}: the output must end in .png or .exr",
            output.display()
        ))),
    };
    let mut scene = load(scene_path, (args.width, args.height))?;
    apply_overrides(&mut scene, args)?;
    let mut stats = stats::Stats::new(start);
    stats.lap("load_ms");
    let gpu = HeadlessGpu::new()?;
    log::info!("rendering on {}", gpu.describe());
    stats.lap("gpu_start_ms");
    if exr {
        let image = shade::gpu::render_image_f32(&gpu.device, &gpu.queue, &scene)?;
        stats.lap("render_ms");
        shade::output::write_exr(&image, output)?;
        stats.lap("write_ms");
    } else {
        let renderer = Renderer::with_program(
            &gpu.device,
            RendererOptions::for_encoding(scene.image.encoding),
            program(args),
        )?;
        let mut images = ImageRenderer::new(&gpu.device, &gpu.queue, renderer);
        let image = images.render(&gpu.device, &gpu.queue, &scene)?;
        stats.lap("render_ms");
        encode_and_write(&image, output, &mut stats)?;
    }
    println!(
        "wrote {} ({}x{})",
        output.display(),
        scene.image.width,
        scene.image.height
    );
    if args.stats {
        stats.print(scene_path, (scene.image.width, scene.image.height));
    }
    Ok(())
}

/// Encodes `image` as PNG and writes it to `out` atomically, timing both.
fn encode_and_write(image: &image::RgbaImage, out: &Path, stats: &mut stats::Stats) -> Result<()> {
    let png = shade::output::encode_png(image).map_err(|e| write_error(out, &e.to_string()))?;
    stats.lap("encode_ms");
    shade::output::write_atomically(out, &png)?;
    stats.lap("write_ms");
    Ok(())
}

fn write_error(path: &Path, message: &str) -> shade::RenderError {
    shade::RenderError::Write {
        path: path.to_path_buf(),
        message: message.to_owned(),
    }
}

/// The scene files named by `paths`: files as given, folders as their scene and model files in
/// name order.
fn expand(paths: &[PathBuf]) -> Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    for p in paths {
        if p.is_dir() {
            let mut found: Vec<PathBuf> = std::fs::read_dir(p)
                .map_err(|e| anyhow::Error::new(e).context(format!("cannot read {}", p.display())))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|f| f.is_file() && (extension(f).as_deref() == Some("toml") || is_model(f)))
                .collect();
            found.sort();
            if found.is_empty() {
                bail!(exit::BadInput(format!(
                    "{}: the folder holds no scene (.toml) or model (.gltf, .glb, .obj) file",
                    p.display()
                )));
            }
            out.extend(found);
        } else {
            out.push(p.clone());
        }
    }
    Ok(out)
}

/// Many scenes in one process: every scene is read and checked first (a bad one stops the batch
/// before anything is written), then rendered with one device and one renderer per target
/// format, so pipelines built for one scene serve every later scene with the same features.
/// Checked scenes are not kept: each is read again when its turn comes, so memory does not grow
/// with the number of scenes (measured: 4000 scenes peak 1.09x the peak of 10).
fn render_batch(args: &RenderArgs) -> Result<()> {
    let start = Instant::now();
    let dir = args
        .output
        .clone()
        .unwrap_or_else(|| PathBuf::from("renders"));
    if extension(&dir).is_some_and(|e| e == "png" || e == "exr") || dir.is_file() {
        bail!(exit::BadInput(format!(
            "{}: with several scenes the output is a folder (each scene goes to <folder>/<name>.png)",
            dir.display()
        )));
    }
    let paths = expand(&args.scenes)?;
    let mut names = HashSet::new();
    let mut jobs = Vec::with_capacity(paths.len());
    for path in &paths {
        let stem = path.file_stem().unwrap_or_default().to_string_lossy();
        let out = dir.join(format!("{stem}.png"));
        if !names.insert(out.clone()) {
            bail!(exit::BadInput(format!(
                "{}: two scenes would both be written to {}",
                path.display(),
                out.display()
            )));
        }
        let mut scene = load(Some(path), (args.width, args.height))?;
        apply_overrides(&mut scene, args)?;
        jobs.push((path, out));
    }
    drop(names);
    std::fs::create_dir_all(&dir)
        .map_err(|e| write_error(&dir, &format!("cannot create the output folder: {e}")))?;
    let gpu = HeadlessGpu::new()?;
    log::info!("rendering on {}", gpu.describe());
    let mut renderers: HashMap<RendererOptions, ImageRenderer> = HashMap::new();
    // PNG encoding and writing run on a second thread while the next scene renders; at most two
    // finished images wait for it.
    let (send, receive) = std::sync::mpsc::sync_channel::<Encode>(2);
    let rendered = std::thread::scope(|s| -> Result<()> {
        let writer = s.spawn(move || write_all(receive, args.stats));
        let mut result = Ok(());
        for (path, out) in &jobs {
            let mut stats = stats::Stats::new(Instant::now());
            let scene = match load(Some(path), (args.width, args.height))
                .and_then(|mut s| apply_overrides(&mut s, args).map(|()| s))
            {
                Ok(scene) => scene,
                Err(e) => {
                    result =
                        Err(e.context(format!("{}: changed since it was checked", path.display())));
                    break;
                }
            };
            let scene = &scene;
            let options = RendererOptions::for_encoding(scene.image.encoding);
            let images = renderers.entry(options).or_insert_with(|| {
                let renderer = Renderer::with_program(&gpu.device, options, program(args))
                    .expect("the lit programs have no user code to reject");
                ImageRenderer::new(&gpu.device, &gpu.queue, renderer)
            });
            match images.render(&gpu.device, &gpu.queue, scene) {
                Ok(image) => {
                    stats.lap("render_ms");
                    let job = Encode {
                        image,
                        out,
                        scene: path,
                        stats,
                    };
                    if send.send(job).is_err() {
                        break; // the writer failed: its error is reported below
                    }
                }
                Err(e) => {
                    result = Err(anyhow::Error::new(e)
                        .context(format!("{}: cannot render the scene", path.display())));
                    break;
                }
            }
        }
        drop(send);
        let written = writer.join().expect("the PNG writer thread panicked");
        result.and(written)
    });
    rendered?;
    let seconds = start.elapsed().as_secs_f64();
    let pipelines: usize = renderers
        .values()
        .map(|r| r.renderer().pipeline_count())
        .sum();
    println!(
        "wrote {} images to {} in {seconds:.2} s ({:.1} scenes/s, {pipelines} pipelines)",
        jobs.len(),
        dir.display(),
        jobs.len() as f64 / seconds
    );
    Ok(())
}

/// A rendered image on its way to disk.
struct Encode<'a> {
    image: image::RgbaImage,
    out: &'a Path,
    scene: &'a Path,
    stats: stats::Stats,
}

/// Encodes and writes every image received, stopping at the first failure.
fn write_all(jobs: std::sync::mpsc::Receiver<Encode<'_>>, print_stats: bool) -> Result<()> {
    for mut job in jobs {
        job.stats.lap("queued_ms");
        encode_and_write(&job.image, job.out, &mut job.stats)?;
        if print_stats {
            job.stats
                .print(Some(job.scene), (job.image.width(), job.image.height()));
        }
    }
    Ok(())
}

/// The program `shade render` draws with: specialised, or the general shader with `--general`.
fn program(args: &RenderArgs) -> Program {
    if args.general {
        Program::General
    } else {
        Program::Lit
    }
}

fn apply_overrides(scene: &mut Scene, args: &RenderArgs) -> Result<()> {
    if let Some(mode) = args.mode {
        scene.shading.mode = match mode {
            Mode::Flat => ShadingMode::Flat,
            Mode::Gouraud => ShadingMode::Gouraud,
            Mode::Phong => ShadingMode::Phong,
        };
        for o in &mut scene.objects {
            o.shading = None;
        }
    }
    if let Some(s) = args.specular {
        scene.shading.specular = match s {
            Specular::Phong => SpecularForm::Phong,
            Specular::BlinnPhong => SpecularForm::BlinnPhong,
        };
    }
    if let Some(t) = args.tone_map {
        scene.image.tone_map = match t {
            Tone::Clamp => ToneMap::Clamp,
            Tone::Reinhard => ToneMap::Reinhard,
            Tone::None => ToneMap::None,
        };
    }
    for (name, value, slot) in [
        ("--width", args.width, &mut scene.image.width),
        ("--height", args.height, &mut scene.image.height),
    ] {
        if let Some(v) = value {
            if v == 0 || v > 16384 {
                bail!(exit::BadInput(format!(
                    "{name} {v} is out of range: must be in 1..=16384"
                )));
            }
            *slot = v;
        }
    }
    Ok(())
}

fn same_file(a: &Path, b: &Path) -> bool {
    matches!((a.canonicalize(), b.canonicalize()), (Ok(x), Ok(y)) if x == y)
}
