//! `shade render --terms DIR`: the composite and each term of the equation of one scene
//! (`shade::gpu::render_terms`), one file per term named by `Term::file_stem`.
//!
//! PNG: a term clamped to [0, 1] and encoded as the scene says (sRGB or linear); the composite
//! is drawn exactly as `shade render` draws its PNG (same renderer options, samples and program),
//! so `composite.png` is byte for byte `shade render`'s image. EXR: the raw linear values
//! (unclamped terms; the composite tone mapped, as `shade render -o x.exr` writes it). Every
//! term is checked and drawn before the folder is made or a file written: a bad term or scene
//! leaves nothing behind.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{bail, Result};
use clap::ValueEnum;
use shade::gpu::{ImageRenderer, TermRenderer};
use shade::lighting::Term;
use shade::scene::Encoding;
use shade::texture::ColorSpace;
use shade::Renderer;

use super::{load_for, png_options, program, RenderArgs};
use crate::exit;

/// The file format of term images.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, ValueEnum)]
pub enum TermFormat {
    /// 8-bit PNG, each term clamped to [0, 1] and encoded as the scene's image is.
    #[default]
    Png,
    /// 32-bit float OpenEXR: the linear values, unclamped.
    Exr,
}

impl TermFormat {
    fn extension(self) -> &'static str {
        match self {
            TermFormat::Png => "png",
            TermFormat::Exr => "exr",
        }
    }
}

/// One rendered file, held until every term is drawn.
enum Output {
    Png(image::RgbaImage),
    Exr(image::Rgba32FImage),
}

/// Runs `shade render SCENE --terms DIR`.
pub fn run(args: &RenderArgs, dir: &Path) -> Result<()> {
    if args.scenes.len() > 1 || args.scenes.iter().any(|p| p.is_dir()) {
        bail!(exit::BadInput(
            "--terms renders one scene: name a single scene or model file".into()
        ));
    }
    if args.output.is_some() {
        bail!(exit::BadInput(
            "--terms DIR is the output: leave out -o/--output".into()
        ));
    }
    if args.tile_size.is_some() {
        bail!(exit::BadInput(
            "--terms draws whole images: leave out --tile-size".into()
        ));
    }
    if dir.is_file() || extension_is_image(dir) {
        bail!(exit::BadInput(format!(
            "{}: --terms takes a folder (each term goes to <folder>/<term>.png)",
            dir.display()
        )));
    }
    let scene_path = args.scenes.first().map(PathBuf::as_path);
    let scene = load_for(args, scene_path)?;
    let mut terms: Vec<Term> = if args.term.is_empty() {
        Term::of_scene(&scene)
    } else {
        args.term.clone()
    };
    terms.dedup();
    // Every term names a light the scene has, before the device starts.
    for &term in &terms {
        shade::gpu::term_scene(&scene, term)?;
    }
    let gpu = exit::device()?;
    log::info!("rendering terms on {}", gpu.describe());
    let (device, queue) = (&gpu.device, &gpu.queue);
    let mut renderer = TermRenderer::new(device, queue)?;
    let mut outputs = Vec::with_capacity(terms.len());
    for &term in &terms {
        let start = Instant::now();
        let out = match (args.format, term) {
            (TermFormat::Png, Term::Composite) => {
                let lit = Renderer::with_program(
                    device,
                    png_options(args, scene_path, &scene),
                    program(args),
                )?;
                Output::Png(ImageRenderer::new(device, queue, lit).render(device, queue, &scene)?)
            }
            (TermFormat::Png, _) => Output::Png(to_png_pixels(
                &renderer.render(device, queue, &scene, term)?,
                scene.image.encoding,
            )),
            (TermFormat::Exr, _) => Output::Exr(renderer.render(device, queue, &scene, term)?),
        };
        let ms = start.elapsed().as_secs_f64() * 1e3;
        let file = dir.join(format!("{}.{}", term.file_stem(), args.format.extension()));
        outputs.push((file, out, ms));
    }
    std::fs::create_dir_all(dir).map_err(|e| shade::RenderError::Write {
        path: dir.to_path_buf(),
        message: format!("cannot create the output folder: {e}"),
    })?;
    for (file, out, ms) in outputs {
        match out {
            Output::Png(image) => {
                let png =
                    shade::output::encode_png(&image).map_err(|e| shade::RenderError::Write {
                        path: file.clone(),
                        message: e.to_string(),
                    })?;
                shade::output::write_atomically(&file, &png)?;
            }
            Output::Exr(image) => shade::output::write_exr(&image, &file)?,
        }
        println!(
            "wrote {} ({}x{}, drawn in {ms:.1} ms)",
            file.display(),
            scene.image.width,
            scene.image.height
        );
    }
    Ok(())
}

fn extension_is_image(path: &Path) -> bool {
    super::extension(path).is_some_and(|e| e == "png" || e == "exr")
}

/// A linear term image as 8-bit pixels: each channel clamped to [0, 1] (NaN as 0) and encoded
/// as `encoding` says; alpha linear.
fn to_png_pixels(image: &image::Rgba32FImage, encoding: Encoding) -> image::RgbaImage {
    let space = match encoding {
        Encoding::Linear => ColorSpace::Linear,
        _ => ColorSpace::Srgb,
    };
    let byte = |v: f32, s: ColorSpace| s.encode(if v.is_nan() { 0.0 } else { f64::from(v) });
    image::RgbaImage::from_fn(image.width(), image.height(), |x, y| {
        let p = image.get_pixel(x, y).0;
        image::Rgba([
            byte(p[0], space),
            byte(p[1], space),
            byte(p[2], space),
            byte(p[3], ColorSpace::Linear),
        ])
    })
}
