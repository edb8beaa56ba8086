//! `shade bench --soak N`: does memory hold steady over long runs? N warm frames of each scene in
//! every shading mode, N prepare/render/drop cycles of each scene, and the batch renderer over
//! many scenes against a few. Resident memory is read after every frame (or scene) and the
//! growth is the least-squares slope over the run after its first tenth (warm-up).

use std::ffi::OsStr;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use serde::Serialize;
use shade::gpu::ImageRenderer;
use shade::report::least_squares;
use shade::scene::ShadingMode;
use shade::{HeadlessGpu, Renderer, RendererOptions, Scene};

/// One long run in this process.
#[derive(Debug, Serialize)]
pub struct Run {
    /// Scene file stem.
    pub scene: String,
    /// Shading mode every object was drawn in, or `"as written"`.
    pub mode: String,
    /// `"warm frames"` or `"prepare and drop"`.
    pub path: &'static str,
    /// Frames (or cycles).
    pub count: usize,
    /// Resident memory after the first frame, MiB.
    pub start_mb: f64,
    /// Resident memory after the last frame, MiB.
    pub end_mb: f64,
    /// Least-squares growth of resident memory per frame (or cycle) after the warm-up, bytes.
    pub bytes_per_frame: f64,
}

/// The batch renderer over many scenes against a few.
#[derive(Debug, Serialize)]
pub struct BatchSoak {
    /// Scenes in the small batch.
    pub small: usize,
    /// Scenes in the large batch.
    pub large: usize,
    /// Peak resident memory of the small batch's process, MiB.
    pub small_peak_mb: f64,
    /// Peak resident memory of the large batch's process, MiB.
    pub large_peak_mb: f64,
    /// large_peak_mb / small_peak_mb.
    pub ratio: f64,
    /// Least-squares growth of the peak per scene over the large batch after its first tenth,
    /// bytes.
    pub bytes_per_scene: f64,
}

/// What `--soak` measured.
#[derive(Debug, Serialize)]
pub struct Soak {
    /// The runs in this process.
    pub runs: Vec<Run>,
    /// The batch renderer, as child processes.
    pub batch: Option<BatchSoak>,
}

/// Resident memory of this process in bytes (`VmRSS`), where the system reports it.
fn rss() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find_map(|l| l.strip_prefix("VmRSS:"))?;
    Some(line.split_whitespace().next()?.parse::<u64>().ok()? * 1024)
}

/// The growth per sample after the first tenth of `samples` (bytes), by least squares.
fn slope(samples: &[u64]) -> f64 {
    let skip = samples.len() / 10;
    let points: Vec<(f64, f64)> = samples
        .iter()
        .enumerate()
        .skip(skip)
        .map(|(i, &b)| (i as f64, b as f64))
        .collect();
    least_squares(&points).map_or(0.0, |(s, _)| s)
}

fn run_of(scene: &str, mode: &str, path: &'static str, samples: &[u64]) -> Run {
    let mb = |b: u64| b as f64 / f64::from(1 << 20);
    Run {
        scene: scene.to_owned(),
        mode: mode.to_owned(),
        path,
        count: samples.len(),
        start_mb: samples.first().map_or(0.0, |&b| mb(b)),
        end_mb: samples.last().map_or(0.0, |&b| mb(b)),
        bytes_per_frame: slope(samples),
    }
}

/// `scene` with every object drawn in `mode`.
fn in_mode(scene: &Scene, mode: ShadingMode) -> Scene {
    let mut s = scene.clone();
    s.shading.mode = mode;
    for o in &mut s.objects {
        o.shading = None;
    }
    s
}

/// Warm frames of `scene` in every mode, then prepare/render/drop cycles of it as written.
pub fn scene(gpu: &HeadlessGpu, name: &str, scene: &Scene, n: usize) -> Result<Vec<Run>> {
    let (device, queue) = (&gpu.device, &gpu.queue);
    let options = RendererOptions::for_encoding(scene.image.encoding);
    let mut runs = Vec::new();
    let mut image = image::RgbaImage::new(0, 0);
    for mode in ShadingMode::ALL {
        let moded = in_mode(scene, mode);
        let mut images = ImageRenderer::new(device, queue, Renderer::new(device, options));
        images.time_on_gpu(false);
        let mut prepared = images.prepare(device, queue, &moded)?;
        let mut samples = Vec::with_capacity(n);
        for _ in 0..n {
            images.render_prepared_into(device, queue, &mut prepared, &moded, &mut image)?;
            samples.extend(rss());
        }
        runs.push(run_of(name, mode.name(), "warm frames", &samples));
    }
    let mut images = ImageRenderer::new(device, queue, Renderer::new(device, options));
    let mut samples = Vec::with_capacity(n);
    for _ in 0..n {
        drop(images.render(device, queue, scene)?);
        samples.extend(rss());
    }
    runs.push(run_of(name, "as written", "prepare and drop", &samples));
    Ok(runs)
}

/// `shade render FOLDER --stats` over `small` and then `large` copies of `scenes` (cycled), as
/// child processes: the peak of each, and the slope of the peak over the large one.
pub fn batch(scenes: &[PathBuf], tmp: &Path, small: usize, large: usize) -> Result<BatchSoak> {
    let mut peaks = Vec::new();
    for count in [small, large] {
        let dir = tmp.join(format!("soak-{count}"));
        std::fs::create_dir_all(&dir)
            .with_context(|| format!("cannot create {}", dir.display()))?;
        for i in 0..count {
            let from = &scenes[i % scenes.len()];
            let text = std::fs::read_to_string(from)
                .with_context(|| format!("cannot read {}", from.display()))?;
            // Mesh paths in the scene are relative to its folder: name them absolutely.
            let folder = from.parent().unwrap_or(Path::new("."));
            let folder = folder
                .canonicalize()
                .with_context(|| format!("cannot resolve {}", folder.display()))?;
            let text = absolute_meshes(&text, &folder);
            std::fs::write(dir.join(format!("s{i:06}.toml")), text)
                .with_context(|| format!("cannot write into {}", dir.display()))?;
        }
        let out = tmp.join(format!("soak-{count}-out"));
        let args = [
            dir.as_os_str(),
            OsStr::new("-o"),
            out.as_os_str(),
            OsStr::new("--stats"),
        ];
        let (_, stderr) = super::measure::render_process(&args, false)?;
        let scene_peaks: Vec<f64> = stderr
            .lines()
            .filter_map(|l| serde_json::from_str::<serde_json::Value>(l).ok())
            .filter_map(|v| v.get("peak_mb").and_then(serde_json::Value::as_f64))
            .collect();
        let _ = std::fs::remove_dir_all(&dir);
        let _ = std::fs::remove_dir_all(&out);
        peaks.push(scene_peaks);
    }
    let peak = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
    let bytes: Vec<u64> = peaks[1].iter().map(|mb| (mb * 1048576.0) as u64).collect();
    let (small_peak_mb, large_peak_mb) = (peak(&peaks[0]), peak(&peaks[1]));
    Ok(BatchSoak {
        small,
        large,
        small_peak_mb,
        large_peak_mb,
        ratio: large_peak_mb / small_peak_mb,
        bytes_per_scene: slope(&bytes),
    })
}

/// `text` with every `mesh = "relative/path"` made absolute against `folder` (built-in mesh
/// names have no extension and are left alone).
fn absolute_meshes(text: &str, folder: &Path) -> String {
    text.lines()
        .map(|line| {
            let trimmed = line.trim_start();
            let Some(rest) = trimmed.strip_prefix("mesh") else {
                return line.to_owned();
            };
            let value = rest.trim_start().strip_prefix('=').map(str::trim);
            match value.and_then(|v| v.strip_prefix('"')?.strip_suffix('"')) {
                Some(p) if Path::new(p).extension().is_some() && Path::new(p).is_relative() => {
                    let abs = folder.join(p);
                    format!("mesh = {:?}", abs.display().to_string())
                }
                _ => line.to_owned(),
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// Prints the soak tables.
pub fn print(soak: &Soak) {
    println!(
        "{:<18} {:<11} {:<17} {:>7} {:>9} {:>9} {:>13}",
        "scene", "mode", "path", "count", "start MB", "end MB", "bytes/frame"
    );
    for r in &soak.runs {
        println!(
            "{:<18} {:<11} {:<17} {:>7} {:>9.1} {:>9.1} {:>13.0}",
            r.scene, r.mode, r.path, r.count, r.start_mb, r.end_mb, r.bytes_per_frame
        );
    }
    if let Some(b) = &soak.batch {
        println!(
            "batch: {} scenes peak {:.1} MB, {} scenes peak {:.1} MB ({:.2}x); {:.0} bytes per scene",
            b.small, b.small_peak_mb, b.large, b.large_peak_mb, b.ratio, b.bytes_per_scene
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slope_skips_the_warm_up_and_fits_the_rest() {
        let mut samples = vec![0u64, 1000, 5000];
        samples.extend((0..27).map(|i| 10_000 + 100 * i));
        assert!(
            (slope(&samples) - 100.0).abs() < 1e-6,
            "{}",
            slope(&samples)
        );
        assert_eq!(slope(&[7; 50]), 0.0);
    }

    #[test]
    fn mesh_paths_become_absolute_and_built_ins_stay() {
        let text = "[[object]]\nmesh = \"models/bunny.obj\"\n[[object]]\nmesh = \"sphere\"\n";
        let out = absolute_meshes(text, Path::new("/a/b"));
        assert!(out.contains("mesh = \"/a/b/models/bunny.obj\""), "{out}");
        assert!(out.contains("mesh = \"sphere\""), "{out}");
    }
}
