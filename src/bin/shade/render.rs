//! `shade render`: one scene to a PNG or EXR file, or many scenes (files and folders) into a
//! folder in one process, reusing the device, the pipelines, the target and the readback buffer.

use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{bail, Result};
use clap::{Parser, ValueEnum};
use shade::gpu::{ImageRenderer, Program};
use shade::import::CameraChoice;
use shade::scene::{ShadingMode, SpecularForm, ToneMap};
use shade::{HeadlessGpu, Renderer, RendererOptions, Scene};

use crate::exit;
pub use crate::model_choice::{extension, is_model};
use crate::model_choice::{parse_camera, parse_samples, ModelChoice};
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
    /// Every light casts shadows (shadow maps; model files import with shadows off).
    #[arg(long)]
    shadows: bool,
    /// Texels per side of each shadow map (default: the scene's, 1024).
    #[arg(long, value_name = "N")]
    shadow_resolution: Option<u32>,
    /// Render with the general shader holding every feature, not the variants specialised to
    /// the scene (for comparison).
    #[arg(long)]
    general: bool,
    /// Print where the time went (load, GPU start, render, PNG encode, write) and the peak
    /// memory, as one JSON object per scene on stderr.
    #[arg(long)]
    stats: bool,
    /// Draw in tiles of at most N×N pixels, streamed into the output row band by row band.
    /// Images larger than the device's largest texture, or over 16 megapixels, are drawn this
    /// way anyway (tiles as large as the device allows).
    #[arg(long, value_name = "N")]
    tile_size: Option<u32>,
    /// Confine every file the scene reads (the scene file, model files, their buffers and
    /// material libraries) to DIR: a path that resolves outside it, through `..` or a symbolic
    /// link, is an error naming the path and the root.
    #[arg(long, value_name = "DIR")]
    root: Option<PathBuf>,
    /// glTF files: draw scene N of the file instead of its default scene.
    #[arg(long = "scene", value_name = "N")]
    model_scene: Option<usize>,
    /// Model files: see the model through glTF camera N, or `auto`: a camera framing the whole
    /// model, as if the file had none. Default: the file's first perspective camera, else auto.
    #[arg(long, value_name = "N|auto", value_parser = parse_camera)]
    camera: Option<CameraChoice>,
    /// Samples per pixel, 1 or 4 (multisampled anti-aliasing). Default: 4 for model files, whose
    /// edges are their own (measured in docs/models.md: 16–80 % fewer wrong edge pixels for
    /// 1.3–2.6× the frame, a few milliseconds of a run), 1 for scene files, whose pixels the
    /// tests compare with the equation. PNG output only (EXR and tiled images are 1).
    #[arg(long, value_name = "N", value_parser = parse_samples)]
    samples: Option<u32>,
    /// Model files: a part of the file that is read but not drawn (occlusion maps, skins,
    /// animations, KHR_materials_* extensions, ...) is an error (exit 2), not a warning.
    #[arg(long)]
    strict: bool,
    /// Write the composite and each term of the equation the scene has into DIR, one file a
    /// term: composite, ambient, emission, and per light (numbered from 1) diffuse_N,
    /// specular_N and shadow_N (its visibility, where it casts shadows). Terms are linear and
    /// unclamped; a PNG clamps them to 0..1 and encodes them as the scene says, and
    /// composite.png is the image `shade render` writes. One scene only.
    #[arg(long, value_name = "DIR")]
    terms: Option<PathBuf>,
    /// With --terms: only this term (composite, ambient, emission, diffuse_N, specular_N,
    /// shadow_N); repeat for more.
    #[arg(long = "term", value_name = "TERM", requires = "terms")]
    term: Vec<shade::lighting::Term>,
    /// With --terms: the files' format, png or exr (32-bit float, the linear values).
    #[arg(long, value_enum, default_value = "png", requires = "terms")]
    format: terms::TermFormat,
}

// `shade render --terms`.
#[path = "render_terms.rs"]
mod terms;

/// The options of a PNG render of the scene at `path`: its encoding's format, and `--samples`
/// or the default for its kind (4 for model files, 1 otherwise).
fn png_options(args: &RenderArgs, path: Option<&Path>, scene: &Scene) -> RendererOptions {
    let samples = args
        .samples
        .unwrap_or(if path.is_some_and(is_model) { 4 } else { 1 });
    RendererOptions::for_encoding(scene.image.encoding).sample_count(samples)
}

impl RenderArgs {
    fn model_choice(&self) -> ModelChoice {
        ModelChoice {
            scene: self.model_scene,
            camera: self.camera.unwrap_or_default(),
            strict: self.strict,
        }
    }
}

/// Images over this many pixels are drawn in tiles streamed into the output, so a render's memory
/// does not grow with its size.
const STREAMED_PIXELS: u64 = 16 << 20;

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

/// The scene to render: a scene file, a model file framed for `size` (its scene and camera as
/// `choice` says), or the demo; with a `root`, every file read must lie inside it.
pub fn load(
    path: Option<&Path>,
    size: (Option<u32>, Option<u32>),
    root: Option<&Path>,
    choice: ModelChoice,
) -> Result<Scene> {
    choice.check(path)?;
    Ok(match path {
        Some(p) if is_model(p) => {
            let options = shade::import::ImportOptions::default()
                .width(size.0)
                .height(size.1)
                .root(root.map(Path::to_path_buf))
                .scene(choice.scene)
                .camera(choice.camera)
                .strict(choice.strict);
            let mut scene = shade::import::load_scene_with(p, &options)?;
            scene.root = options.root;
            scene
        }
        Some(p) => Scene::load_within(p, root)?,
        None => Scene::demo(),
    })
}

/// The scene `shade render` draws from `path`: [`load`] at the arguments' size and model
/// choice, with their overrides applied.
pub fn load_for(args: &RenderArgs, path: Option<&Path>) -> Result<Scene> {
    let mut scene = load(
        path,
        (args.width, args.height),
        args.root.as_deref(),
        args.model_choice(),
    )?;
    apply_overrides(&mut scene, args)?;
    Ok(scene)
}

/// Runs `shade render`.
pub fn run(args: &RenderArgs) -> Result<()> {
    if let Some(dir) = &args.terms {
        return terms::run(args, dir);
    }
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
    let scene = load_for(args, scene_path)?;
    let mut stats = stats::Stats::new(start);
    stats.lap("load_ms");
    let gpu = exit::device()?;
    log::info!("rendering on {}", gpu.describe());
    stats.lap("gpu_start_ms");
    let (w, h) = (scene.image.width, scene.image.height);
    let max = gpu.device.limits().max_texture_dimension_2d;
    let streamed = args.tile_size.is_some()
        || w > max
        || h > max
        || u64::from(w) * u64::from(h) > STREAMED_PIXELS;
    if streamed {
        render_streamed(args, gpu, &scene, output, exr)?;
        stats.lap("render_ms");
    } else if exr {
        let image = shade::gpu::render_image_f32(&gpu.device, &gpu.queue, &scene)?;
        stats.lap("render_ms");
        shade::output::write_exr(&image, output)?;
        stats.lap("write_ms");
    } else {
        let renderer = Renderer::with_program(
            &gpu.device,
            png_options(args, scene_path, &scene),
            program(args),
        )?;
        let mut images = ImageRenderer::new(&gpu.device, &gpu.queue, renderer);
        images.time_on_gpu(false);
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

/// Draws `scene` in tiles, row band by row band, straight into the PNG or EXR writer: memory
/// stays bounded whatever the image size.
fn render_streamed(
    args: &RenderArgs,
    gpu: &HeadlessGpu,
    scene: &Scene,
    output: &Path,
    exr: bool,
) -> Result<()> {
    use shade::gpu::BandPixels;
    let (device, queue) = (&gpu.device, &gpu.queue);
    let size = (scene.image.width, scene.image.height);
    let options = if exr {
        shade::gpu::FloatTarget::best(device)?.options()
    } else {
        RendererOptions::for_encoding(scene.image.encoding)
    };
    let renderer = Renderer::with_program(device, options, program(args))?;
    let mut images = ImageRenderer::new(device, queue, renderer);
    images.time_on_gpu(false);
    images.set_tile_size(args.tile_size);
    let wrong = || shade::RenderError::Readback {
        message: "the target gave other pixels than the output takes".into(),
    };
    if exr {
        shade::output::write_exr_rows(output, size, &mut |sink| {
            images.render_rows(device, queue, scene, &mut |band| match band.pixels {
                BandPixels::Rgba32F(p) => sink(p),
                _ => Err(wrong()),
            })
        })?;
    } else {
        shade::output::write_png_rows(output, size, &mut |sink| {
            images.render_rows(device, queue, scene, &mut |band| match band.pixels {
                BandPixels::Rgba8(p) => sink(p),
                _ => Err(wrong()),
            })
        })?;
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
pub fn expand(paths: &[PathBuf]) -> Result<Vec<PathBuf>> {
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
        load_for(args, Some(path))?;
        jobs.push((path, out));
    }
    drop(names);
    std::fs::create_dir_all(&dir)
        .map_err(|e| write_error(&dir, &format!("cannot create the output folder: {e}")))?;
    let mut gpu = exit::device()?;
    log::info!("rendering on {}", gpu.describe());
    let mut recovered = false;
    // A test hook, not an interface: destroy the device after this many scenes, as a driver
    // reset would (tests/batch_and_bench.rs shows the batch recovers).
    let lose_after: Option<usize> = std::env::var("SHADE_TEST_LOSE_DEVICE_AFTER")
        .ok()
        .and_then(|v| v.parse().ok());
    let mut renderers: HashMap<RendererOptions, ImageRenderer> = HashMap::new();
    // PNG encoding and writing run on a second thread while the next scene renders; at most two
    // finished images wait for it.
    let (send, receive) = std::sync::mpsc::sync_channel::<Encode>(2);
    let rendered = std::thread::scope(|s| -> Result<()> {
        let writer = s.spawn(move || write_all(receive, args.stats));
        let mut result = Ok(());
        for (index, (path, out)) in jobs.iter().enumerate() {
            if lose_after == Some(index) {
                gpu.device.destroy();
            }
            let mut stats = stats::Stats::new(Instant::now());
            let scene = match load_for(args, Some(path)) {
                Ok(scene) => scene,
                Err(e) => {
                    result =
                        Err(e.context(format!("{}: changed since it was checked", path.display())));
                    break;
                }
            };
            let scene = &scene;
            let options = png_options(args, Some(path), scene);
            let mut rendered = render_in_batch(&mut renderers, gpu, options, args, scene);
            if let (Err(shade::RenderError::DeviceLost { .. }), false) = (&rendered, recovered) {
                // Once per batch: a new device, new renderers, and this scene again.
                eprintln!(
                    "warning: {}: the GPU device was lost while rendering this scene; \
                     made a new device and rendered it again",
                    path.display()
                );
                recovered = true;
                renderers.clear();
                match exit::device() {
                    Ok(new) => {
                        gpu = new;
                        rendered = render_in_batch(&mut renderers, gpu, options, args, scene);
                    }
                    Err(e) => rendered = Err(e),
                }
            }
            match rendered {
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

/// Renders `scene` with the batch's renderer for `options` (made on first use).
fn render_in_batch(
    renderers: &mut HashMap<RendererOptions, ImageRenderer>,
    gpu: &HeadlessGpu,
    options: RendererOptions,
    args: &RenderArgs,
    scene: &Scene,
) -> Result<image::RgbaImage, shade::RenderError> {
    let images = renderers.entry(options).or_insert_with(|| {
        let renderer = Renderer::with_program(&gpu.device, options, program(args))
            .expect("the lit programs have no user code to reject");
        let mut images = ImageRenderer::new(&gpu.device, &gpu.queue, renderer);
        images.time_on_gpu(false);
        images
    });
    images.render(&gpu.device, &gpu.queue, scene)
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
            if v == 0 || v > shade::scene::MAX_IMAGE_SIDE {
                bail!(exit::BadInput(format!(
                    "{name} {v} is out of range: must be in 1..={}",
                    shade::scene::MAX_IMAGE_SIDE
                )));
            }
            *slot = v;
        }
    }
    if args.shadows {
        scene.lights = scene.lights.iter().map(|l| l.shadowed(true)).collect();
    }
    if let Some(r) = args.shadow_resolution {
        let max = shade::scene::MAX_SHADOW_RESOLUTION;
        if r == 0 || r > max {
            bail!(exit::BadInput(format!(
                "--shadow-resolution {r} is out of range: must be in 1..={max}"
            )));
        }
        scene.shadows.resolution = r;
    }
    if args.tile_size == Some(0) {
        bail!(exit::BadInput(
            "--tile-size 0 is out of range: must be at least 1".into()
        ));
    }
    Ok(())
}

fn same_file(a: &Path, b: &Path) -> bool {
    matches!((a.canonicalize(), b.canonicalize()), (Ok(x), Ok(y)) if x == y)
}
