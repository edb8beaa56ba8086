//! Timing one scene: warm frames of the scene and of its floor (alternating, so both see the
//! same machine), GPU time from timestamp queries, PNG encoding, and cold runs of `shade render`
//! as separate processes.

use std::ffi::OsStr;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Instant;

use anyhow::{bail, Context, Result};
use shade::gpu::{ImageRenderer, Program};
use shade::{HeadlessGpu, Renderer, RendererOptions, Scene};

use super::summary::Summary;

/// Warm-frame measurements of one scene in this process.
#[derive(Debug, Clone)]
pub struct Warm {
    /// Triangles drawn per frame.
    pub triangles: u64,
    /// Prepare (meshes, buffers, pipelines) plus the first frame, ms.
    pub first_ms: f64,
    /// Render + readback per frame, ms.
    pub warm: Summary,
    /// The same frames drawn by the floor renderer, ms.
    pub floor: Summary,
    /// GPU time of the scene's render pass, ms (timestamp queries).
    pub gpu: Option<Summary>,
    /// GPU time of the floor's pass, ms.
    pub floor_gpu: Option<Summary>,
    /// PNG encoding of the frame, ms.
    pub encode: Summary,
    /// Bytes of the encoded PNG.
    pub png_bytes: usize,
    /// A scene with lights that cast shadows: see [`Shadowed`].
    pub shadowed: Option<Shadowed>,
}

/// The cost of shadows in a scene whose lights cast them. Warm frames of a still scene reuse
/// the maps ([`Warm::warm`]); here the camera moves a hair every frame
/// (`shade::report::shadow_pass_pair`), which makes every frame draw the maps again (as a viewer whose lights or objects move does), and the same
/// scene with shadows off is timed beside it.
#[derive(Debug, Clone)]
pub struct Shadowed {
    /// Frames that draw the maps again, ms.
    pub redrawn: Summary,
    /// The shadow pass: a frame that draws the maps again minus the same frame reusing them,
    /// taken pair by pair, ms.
    pub pass: Summary,
    /// The same scene with every light's shadows off, ms.
    pub unshadowed: Summary,
}

fn ms(since: Instant) -> f64 {
    since.elapsed().as_secs_f64() * 1e3
}

/// Prepares `scene` with a fresh renderer and with the floor, then times `frames` warm frames of
/// each, alternating, with GPU timing off (it adds a query resolve and a readback per frame),
/// then up to 10 more of each with GPU timing on for the GPU times, and PNG encodes of the last
/// image. GPU validation and out-of-memory errors of all of it are returned.
pub fn warm(gpu: &HeadlessGpu, scene: &Scene, frames: usize) -> Result<Warm> {
    let device = &gpu.device;
    let memory = device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
    let validation = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let measured = warm_unscoped(gpu, scene, frames);
    if let Some(e) = pollster::block_on(validation.pop()) {
        bail!("GPU validation error while timing: {e}");
    }
    if let Some(e) = pollster::block_on(memory.pop()) {
        bail!("out of GPU memory while timing (try a smaller scene): {e}");
    }
    measured
}

fn warm_unscoped(gpu: &HeadlessGpu, scene: &Scene, frames: usize) -> Result<Warm> {
    let (device, queue) = (&gpu.device, &gpu.queue);
    let options = RendererOptions::for_encoding(scene.image.encoding);
    let start = Instant::now();
    let mut lit = ImageRenderer::new(device, queue, Renderer::new(device, options));
    let mut lit_scene = lit.prepare(device, queue, scene)?;
    let mut image = image::RgbaImage::new(0, 0);
    lit.render_prepared_into(device, queue, &mut lit_scene, scene, &mut image)?;
    let first_ms = ms(start);
    let floor_renderer = Renderer::with_program(device, options, Program::Floor)?;
    let mut floor = ImageRenderer::new(device, queue, floor_renderer);
    let mut floor_scene = floor.prepare(device, queue, scene)?;
    let mut floor_image = image::RgbaImage::new(0, 0);
    floor.render_prepared_into(device, queue, &mut floor_scene, scene, &mut floor_image)?;

    let (mut walls, mut floors, mut gpus, mut floor_gpus) = (vec![], vec![], vec![], vec![]);
    lit.time_on_gpu(false);
    floor.time_on_gpu(false);
    for _ in 0..frames {
        let t = Instant::now();
        lit.render_prepared_into(device, queue, &mut lit_scene, scene, &mut image)?;
        walls.push(ms(t));
        let t = Instant::now();
        floor.render_prepared_into(device, queue, &mut floor_scene, scene, &mut floor_image)?;
        floors.push(ms(t));
    }
    lit.time_on_gpu(true);
    floor.time_on_gpu(true);
    for _ in 0..frames.min(10) {
        lit.render_prepared_into(device, queue, &mut lit_scene, scene, &mut image)?;
        gpus.extend(lit.last_gpu_ms());
        floor.render_prepared_into(device, queue, &mut floor_scene, scene, &mut floor_image)?;
        floor_gpus.extend(floor.last_gpu_ms());
    }
    let shadowed = if scene.lights.iter().any(shade::scene::Light::casts_shadows) {
        let mut off = scene.clone();
        off.lights = off.lights.iter().map(|l| l.shadowed(false)).collect();
        let mut plain = ImageRenderer::new(device, queue, Renderer::new(device, options));
        plain.time_on_gpu(false);
        let mut plain_scene = plain.prepare(device, queue, &off)?;
        let mut plain_image = image::RgbaImage::new(0, 0);
        let mut moving = scene.clone();
        let (mut redrawn, mut pass, mut unshadowed) = (vec![], vec![], vec![]);
        lit.time_on_gpu(false);
        for i in 0..frames {
            // A moved frame draws the maps again; the same frame once more reuses them: the
            // difference of the pair is the shadow pass.
            let (with_pass, reused) = shade::report::shadow_pass_pair(
                &mut lit,
                (device, queue),
                &mut lit_scene,
                (scene, &mut moving),
                i as u32,
                &mut image,
            )?;
            redrawn.push(with_pass);
            pass.push(with_pass - reused);
            let t = Instant::now();
            plain.render_prepared_into(device, queue, &mut plain_scene, &off, &mut plain_image)?;
            unshadowed.push(ms(t));
        }
        Some(Shadowed {
            redrawn: Summary::of(&redrawn).context("no finite samples")?,
            pass: Summary::of(&pass).context("no finite samples")?,
            unshadowed: Summary::of(&unshadowed).context("no finite samples")?,
        })
    } else {
        None
    };
    let mut encodes = Vec::with_capacity(frames);
    let mut png_bytes = 0;
    for _ in 0..frames.clamp(1, 10) {
        let t = Instant::now();
        png_bytes = shade::output::encode_png(&image)?.len();
        encodes.push(ms(t));
    }
    let summary = |v: &[f64]| Summary::of(v).context("no finite samples");
    Ok(Warm {
        triangles: lit_scene.triangle_count(),
        first_ms,
        warm: summary(&walls)?,
        floor: summary(&floors)?,
        gpu: Summary::of(&gpus),
        floor_gpu: Summary::of(&floor_gpus),
        encode: summary(&encodes)?,
        png_bytes,
        shadowed,
    })
}

/// Cold runs: `shade render SCENE --stats` as new processes.
#[derive(Debug, Clone)]
pub struct Cold {
    /// Process start to PNG on disk (the process has exited), seconds.
    pub wall: Summary,
    /// The same with Mesa's on-disk shader cache disabled: every pipeline compiles.
    pub wall_no_cache: Option<Summary>,
    /// Peak resident memory of the process, MiB.
    pub peak_mb: Option<Summary>,
}

/// Runs `shade render ARGS` as a new process (`MESA_SHADER_CACHE_DISABLE` set when
/// `disable_cache`): the seconds from spawn to exit, and what it printed on stderr.
pub(super) fn render_process(args: &[&OsStr], disable_cache: bool) -> Result<(f64, String)> {
    let exe = std::env::current_exe().context("cannot find the shade executable")?;
    let mut cmd = Command::new(exe);
    cmd.arg("render")
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    if disable_cache {
        cmd.env("MESA_SHADER_CACHE_DISABLE", "true");
    }
    let t = Instant::now();
    let done = cmd.output().context("cannot start shade render")?;
    let wall = t.elapsed().as_secs_f64();
    let stderr = String::from_utf8_lossy(&done.stderr).into_owned();
    if !done.status.success() {
        let what: Vec<String> = args
            .iter()
            .map(|a| a.to_string_lossy().into_owned())
            .collect();
        bail!("shade render {} failed: {}", what.join(" "), stderr.trim());
    }
    Ok((wall, stderr))
}

/// Runs `shade render scene` `runs` times (after one untimed run that fills the shader cache),
/// then `runs` times with the shader cache disabled when `no_cache_runs` is set.
pub fn cold(scene: &Path, out_dir: &Path, runs: usize, no_cache_runs: bool) -> Result<Cold> {
    let output = out_dir.join("cold.png");
    let args = [
        scene.as_os_str(),
        "-o".as_ref(),
        output.as_os_str(),
        "--stats".as_ref(),
    ];
    render_process(&args, false)?;
    let mut walls = Vec::new();
    let mut peaks = Vec::new();
    for _ in 0..runs {
        let (wall, stderr) = render_process(&args, false)?;
        walls.push(wall);
        peaks.extend(peak_from_stats(&stderr));
    }
    let mut no_cache = Vec::new();
    if no_cache_runs {
        for _ in 0..runs {
            no_cache.push(render_process(&args, true)?.0);
        }
    }
    Ok(Cold {
        wall: Summary::of(&walls).context("no cold runs")?,
        wall_no_cache: Summary::of(&no_cache),
        peak_mb: Summary::of(&peaks),
    })
}

/// The `peak_mb` of the JSON line `shade render --stats` prints on stderr.
fn peak_from_stats(stderr: &str) -> Option<f64> {
    stderr
        .lines()
        .filter_map(|l| serde_json::from_str::<serde_json::Value>(l).ok())
        .find_map(|v| v.get("peak_mb").and_then(serde_json::Value::as_f64))
}

/// Seconds to render all `scenes` in one `shade render` process, and the sum of rendering each
/// in its own process (the median of `runs` each).
pub fn batch(scenes: &[&Path], out_dir: &Path, runs: usize) -> Result<(Summary, Summary)> {
    let time = |args: &[&OsStr]| render_process(args, false).map(|(wall, _)| wall);
    let dir = out_dir.join("batch");
    let mut together = Vec::new();
    let mut apart = Vec::new();
    for _ in 0..runs {
        let mut args: Vec<&OsStr> = scenes.iter().map(|p| p.as_os_str()).collect();
        args.extend([OsStr::new("-o"), dir.as_os_str()]);
        together.push(time(&args)?);
        let one = out_dir.join("one.png");
        let mut sum = 0.0;
        for s in scenes {
            sum += time(&[s.as_os_str(), "-o".as_ref(), one.as_os_str()])?;
        }
        apart.push(sum);
    }
    Ok((
        Summary::of(&together).context("no batch runs")?,
        Summary::of(&apart).context("no batch runs")?,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn peak_is_read_from_the_stats_line() {
        let stderr = "MESA: warning: something\n{\"scene\":\"a.toml\",\"peak_mb\":96.5}\n";
        assert_eq!(peak_from_stats(stderr), Some(96.5));
        assert_eq!(peak_from_stats("no json here"), None);
    }
}
