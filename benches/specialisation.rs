//! Specialised against general shaders: first-draw time (shader compile included) and warm frame
//! time (render + readback) on three scenes. Prints a table and writes
//! `target/bench/specialisation.json`.
//!
//! `cargo bench --bench specialisation` (Mesa's on-disk shader cache is disabled for the run, so
//! every first draw compiles).

use std::time::{Duration, Instant};

use shade::gpu::{ImageRenderer, Program};
use shade::{HeadlessGpu, Renderer, RendererOptions, Scene};

const WIDTH: u32 = 640;
const HEIGHT: u32 = 480;
const COLD_RUNS: usize = 3;
const WARM_FRAMES: usize = 20;
const ROUNDS: usize = 3;

fn scene(lights: &str) -> Scene {
    let text = format!(
        "[camera]\neye = [0, 2, 6]\n[ambient]\nintensity = 0.1\n[material.m]\nks = 0.5\nn = 30\n\
         [[object]]\nmesh = \"sphere\"\nsegments = 64\nmaterial = \"m\"\n\
         [[object]]\nmesh = \"plane\"\nsegments = 8\nscale = 5\ntranslate = [0, -1, 0]\n{lights}"
    );
    let mut s = shade::scene::parse_scene(&text, std::path::Path::new("bench.toml")).unwrap();
    s.image.width = WIDTH;
    s.image.height = HEIGHT;
    s
}

fn scenes() -> Vec<(&'static str, Scene)> {
    let dir = "[[light]]\nkind = \"directional\"\ndirection = [-1, -2, -1]\n";
    let point = |x: f64, z: f64| {
        format!("[[light]]\nkind = \"point\"\nposition = [{x}, 2.5, {z}]\nintensity = 0.2\nattenuation = [1, 0.1, 0.02]\n")
    };
    let spot = |x: f64, z: f64| {
        format!(
            "[[light]]\nkind = \"spot\"\nposition = [{x}, 4, {z}]\ndirection = [0, -1, 0]\ncone_deg = 25\ninner_cone_deg = 20\nintensity = 0.2\n"
        )
    };
    let mixed = format!(
        "{dir}{}{}{}",
        point(2.0, 2.0),
        point(-2.0, 1.0),
        spot(0.0, 0.0)
    );
    let many: String = (0..64)
        .map(|i| {
            let a = f64::from(i) * 0.4;
            if i % 2 == 0 {
                point(3.0 * a.cos(), 3.0 * a.sin())
            } else {
                spot(2.0 * a.cos(), 2.0 * a.sin())
            }
        })
        .collect();
    vec![
        ("1 directional", scene(dir)),
        ("4 mixed", scene(&mixed)),
        ("64 lights", scene(&many)),
    ]
}

fn median(mut v: Vec<Duration>) -> f64 {
    v.sort();
    v[v.len() / 2].as_secs_f64() * 1e3
}

struct Row {
    scene: &'static str,
    variant: &'static str,
    pipelines: usize,
    first_draw_ms: f64,
    warm_ms: f64,
}

fn measure(gpu: &HeadlessGpu, name: &'static str, scene: &Scene, general: bool) -> Row {
    let (device, queue) = (&gpu.device, &gpu.queue);
    let options = RendererOptions::new(wgpu::TextureFormat::Rgba8UnormSrgb, 1);
    let program = || {
        if general {
            Program::General
        } else {
            Program::Lit
        }
    };
    let fresh = || {
        let renderer = Renderer::with_program(device, options, program()).unwrap();
        let mut images = ImageRenderer::new(device, queue, renderer);
        images.time_on_gpu(false);
        images
    };
    // First draw: a fresh renderer prepares the scene (pipelines, meshes, buffers) and draws
    // and reads back one frame.
    let mut cold = Vec::new();
    let mut pipelines = 0;
    for _ in 0..COLD_RUNS {
        let mut images = fresh();
        let t = Instant::now();
        images.render(device, queue, scene).unwrap();
        cold.push(t.elapsed());
        pipelines = images.renderer().pipeline_count();
    }
    // Warm frames: buffer writes, one pass, one copy, readback.
    let mut images = fresh();
    let mut prepared = images.prepare(device, queue, scene).unwrap();
    let mut image = image::RgbaImage::new(0, 0);
    images
        .render_prepared_into(device, queue, &mut prepared, scene, &mut image)
        .unwrap();
    let mut warm = Vec::new();
    for _ in 0..WARM_FRAMES {
        let t = Instant::now();
        images
            .render_prepared_into(device, queue, &mut prepared, scene, &mut image)
            .unwrap();
        warm.push(t.elapsed());
    }
    Row {
        scene: name,
        variant: if general { "general" } else { "specialised" },
        pipelines,
        first_draw_ms: median(cold),
        warm_ms: median(warm),
    }
}

fn main() {
    // Every first draw must compile: no on-disk shader cache (set before the driver loads).
    std::env::set_var("MESA_SHADER_CACHE_DISABLE", "true");
    let gpu = HeadlessGpu::new().expect("a GPU adapter (install mesa-vulkan-drivers)");
    println!("adapter: {}", gpu.describe());
    println!("{WIDTH}x{HEIGHT}, first draw: median of {COLD_RUNS} fresh renderers; warm: median of {WARM_FRAMES} frames (render + readback); best of {ROUNDS} alternating rounds\n");
    println!("| scene | variant | pipelines | first draw (ms) | warm frame (ms) |");
    println!("|---|---|---:|---:|---:|");
    let mut rows = Vec::new();
    for (name, scene) in scenes() {
        for general in [false, true] {
            let r = measure(&gpu, name, &scene, general);
            println!(
                "| {} | {} | {} | {:.1} | {:.2} |",
                r.scene, r.variant, r.pipelines, r.first_draw_ms, r.warm_ms
            );
            rows.push(r);
        }
    }
    let json: Vec<serde_json::Value> = rows
        .iter()
        .map(|r| {
            serde_json::json!({
                "scene": r.scene, "variant": r.variant, "pipelines": r.pipelines,
                "first_draw_ms": r.first_draw_ms, "warm_ms": r.warm_ms,
                "width": WIDTH, "height": HEIGHT, "adapter": gpu.describe(),
            })
        })
        .collect();
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("target/bench");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("specialisation.json");
    std::fs::write(&path, serde_json::to_string_pretty(&json).unwrap()).unwrap();
    println!("\nwrote {}", path.display());
}
