//! `shade bench --equation`: whether the per-pixel equation itself is what a Phong frame costs
//! above its floor. The scene is drawn by the floor (constant colour), by user shaders that
//! build the equation up term by term over the same fragments (`Program::Custom`: the
//! interpolated normal alone, then ambient and diffuse, then the specular power), and by the
//! specialised lit pipeline, frames taken in turn so each sees the same machine.

use std::path::Path;

use anyhow::{Context, Result};
use serde::Serialize;
use shade::gpu::{ImageRenderer, Program};
use shade::{HeadlessGpu, Renderer, RendererOptions, Scene};

use super::summary::Summary;

/// The user-shader steps: name and the body of `user_shade`, for one point light at `LIGHT`
/// (camera-relative, as `Surface::position` is).
const STEPS: [(&str, &str); 4] = [
    ("normal", "return s.normal * 0.5 + vec3<f32>(0.5);"),
    (
        "ambient + diffuse",
        "let l = normalize(LIGHT - s.position);
         return KA * 0.1 + KD * max(dot(s.normal, l), 0.0);",
    ),
    (
        "ambient + diffuse + specular",
        "let l = normalize(LIGHT - s.position);
         let r = reflect(-l, s.normal);
         let spec = pow(max(dot(r, s.view), 0.0), 32.0);
         return KA * 0.1 + KD * max(dot(s.normal, l), 0.0) + vec3<f32>(0.5 * spec);",
    ),
    (
        "the same, inputs from the uniforms",
        "let light = lights[0];
         let l = normalize(light.position - s.position);
         let r = reflect(-l, s.normal);
         let spec = pow(max(dot(r, s.view), 0.0), object.shininess);
         let lit = object.kd.rgb * max(dot(s.normal, l), 0.0) + object.ks * spec;
         return frame.ambient.rgb * object.ka.rgb + light.radiance * lit;",
    ),
];

/// What `shade bench --equation` found (its `--json` object).
#[derive(Debug, Serialize)]
pub struct Report {
    adapter: String,
    scene: String,
    frames: usize,
    steps: Vec<Step>,
}

/// One row of the table.
#[derive(Debug, Serialize)]
pub struct Step {
    drawn_by: String,
    /// Median warm frame, ms, with its spread.
    frame: Summary,
    /// frame / the floor's median.
    ratio: f64,
}

fn user_wgsl(scene: &Scene, body: &str) -> String {
    // The first light's position relative to the camera, as the fragment stage sees positions.
    let light = scene
        .lights
        .first()
        .and_then(|l| l.position())
        .unwrap_or(glam::DVec3::new(2.0, 3.0, 4.0))
        - scene.camera.eye;
    format!(
        "const LIGHT: vec3<f32> = vec3<f32>({:?}, {:?}, {:?});\n\
         const KA: vec3<f32> = vec3<f32>(0.8, 0.3, 0.2);\n\
         const KD: vec3<f32> = vec3<f32>(0.8, 0.3, 0.2);\n\
         fn user_shade(s: Surface) -> vec3<f32> {{\n    {body}\n}}\n",
        light.x as f32, light.y as f32, light.z as f32
    )
}

/// Times `scene` (read from `path`) drawn by each program, `frames` warm frames each, in turn.
pub fn run(gpu: &HeadlessGpu, scene: &Scene, path: &Path, frames: usize) -> Result<Report> {
    let (device, queue) = (&gpu.device, &gpu.queue);
    let options = RendererOptions::for_encoding(scene.image.encoding);
    let mut programs: Vec<(String, Program)> = vec![("floor".into(), Program::Floor)];
    for (name, body) in STEPS {
        programs.push((name.into(), Program::Custom(user_wgsl(scene, body))));
    }
    programs.push(("the lit pipeline (the equation)".into(), Program::Lit));
    let mut drawers = Vec::new();
    for (name, program) in programs {
        let renderer = Renderer::with_program(device, options, program)
            .with_context(|| format!("cannot build the {name} renderer"))?;
        let mut images = ImageRenderer::new(device, queue, renderer);
        images.time_on_gpu(false);
        let prepared = images.prepare(device, queue, scene)?;
        drawers.push((
            name,
            images,
            prepared,
            image::RgbaImage::new(0, 0),
            Vec::new(),
        ));
    }
    for round in 0..=frames {
        for (_, images, prepared, image, times) in &mut drawers {
            let start = std::time::Instant::now();
            images.render_prepared_into(device, queue, prepared, scene, image)?;
            // The first round builds llvmpipe's code: not timed.
            if round > 0 {
                times.push(start.elapsed().as_secs_f64() * 1e3);
            }
        }
    }
    let floor = Summary::of(&drawers[0].4).context("no frames")?.median;
    let steps = drawers
        .into_iter()
        .map(|(name, _, _, _, times)| {
            let frame = Summary::of(&times).context("no frames")?;
            Ok(Step {
                drawn_by: name,
                ratio: frame.median / floor,
                frame,
            })
        })
        .collect::<Result<_>>()?;
    Ok(Report {
        adapter: gpu.describe(),
        scene: path.display().to_string(),
        frames,
        steps,
    })
}

/// Prints the report as a table.
pub fn print(report: &Report) {
    println!("adapter: {}", report.adapter);
    println!(
        "{}: the same fragments, the equation built up term by term",
        report.scene
    );
    println!(
        "{:<34} {:>9} {:>7} {:>9}",
        "drawn by", "frame ms", "±IQR", "x floor"
    );
    for s in &report.steps {
        println!(
            "{:<34} {:>9.2} {:>7.2} {:>9.2}",
            s.drawn_by,
            s.frame.median,
            (s.frame.p75 - s.frame.p25) / 2.0,
            s.ratio
        );
    }
}
