//! Runs a [`SweepSpec`]: the exact references on the CPU first, then every GPU configuration,
//! one [`Row`] each.

use std::collections::HashMap;

use serde::{Deserialize, Deserializer, Serialize};

use super::analytic::reference_image;
use super::metrics::{error_figures, highlight_capture, LinearImage};
use super::sweep::{scene, Case, LightSetup, Pass, SweepSpec, BACKGROUND_BYTES};
use super::timing::{Bench, Measured, Prepared};
use super::ReportError;
use crate::mesh::Mesh;
use crate::scene::{BuiltinMesh, Scene, ShadingMode};

/// One measured configuration: what was drawn, how far it is from the exact image, what it
/// cost. Optional figures are `null` in JSON and empty in CSV.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// `sphere`, `torus` or `plane`.
    pub surface: String,
    /// `flat`, `gouraud` or `phong`.
    pub mode: String,
    /// `phong`, `blinn-phong`, or `none` for the diffuse material.
    pub specular: String,
    /// Specular exponent; `None` for the diffuse material.
    pub n: Option<f64>,
    /// Specular reflection k_s.
    #[serde(deserialize_with = "nan_if_null")]
    pub ks: f64,
    /// Light setup name.
    pub lights: String,
    /// Tessellation (`segments` of the built-in mesh).
    pub segments: u32,
    /// Triangles drawn.
    pub triangles: u64,
    /// Vertices uploaded (the faceted form of flat shading repeats shared vertices).
    pub vertices: u64,
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// RMSE (linear, over pixels covered in both images).
    #[serde(deserialize_with = "nan_if_null")]
    pub rmse: f64,
    /// Largest channel error.
    #[serde(deserialize_with = "nan_if_null")]
    pub max: f64,
    /// 99th percentile of the per-pixel error.
    #[serde(deserialize_with = "nan_if_null")]
    pub p99: f64,
    /// PSNR in dB.
    #[serde(deserialize_with = "nan_if_null")]
    pub psnr: f64,
    /// RMSE away from the silhouette (where the exact `N·V` >= 0.5).
    #[serde(deserialize_with = "nan_if_null")]
    pub rmse_interior: f64,
    /// Mean FLIP error of the sRGB images (feature `flip`); `None` without it.
    pub flip: Option<f64>,
    /// Pixels covered in both images.
    pub covered: u64,
    /// Of those, pixels with a channel error over 0.1.
    pub gross_px: u64,
    /// Pixels covered in one image only.
    pub silhouette_px: u64,
    /// `silhouette_px` over the pixels covered in either image.
    #[serde(deserialize_with = "nan_if_null")]
    pub silhouette: f64,
    /// Peak of the rendered specular highlight over the reference's (1: all of it; near 0:
    /// missed); `None` for the diffuse material.
    pub highlight: Option<f64>,
    /// Best GPU time of the render pass over the timed frames (timestamp queries), if the
    /// adapter has them.
    pub gpu_ms: Option<f64>,
    /// Best warm wall time of a frame over the timed frames: render, copy and readback.
    #[serde(deserialize_with = "nan_if_null")]
    pub frame_ms: f64,
    /// Time to the first image of a fresh renderer: pipelines, mesh upload, one frame.
    #[serde(deserialize_with = "nan_if_null")]
    pub first_ms: f64,
}

/// JSON has no NaN or infinity: serde_json writes them as `null`, read back as NaN.
pub(super) fn nan_if_null<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// What the sweep tells its caller as it goes.
#[non_exhaustive]
#[derive(Debug)]
pub enum Progress<'a> {
    /// A stage begins (computing references, preparing a mesh).
    Stage(String),
    /// A row is done.
    Row(&'a Row),
}

/// Runs every pass of `spec` on `bench`, calling `progress` as it goes.
///
/// # Errors
/// A [`ReportError`] from the reference renderer or the GPU.
pub fn run_sweep(
    spec: &SweepSpec,
    bench: &Bench,
    progress: &mut dyn FnMut(Progress<'_>),
) -> Result<Vec<Row>, ReportError> {
    let mut rows = Vec::with_capacity(spec.row_count() as usize);
    for pass in &spec.passes {
        for &surface in &pass.surfaces {
            run_surface(pass, surface, spec.warm_frames, bench, progress, &mut rows)?;
        }
    }
    Ok(rows)
}

/// One surface of one pass, with its exact references (one per case).
struct SurfaceRun<'a> {
    surface: BuiltinMesh,
    size: (u32, u32),
    frames: u32,
    bench: &'a Bench,
    cases: Vec<Case>,
    references: Vec<LinearImage>,
}

fn run_surface(
    pass: &Pass,
    surface: BuiltinMesh,
    frames: u32,
    bench: &Bench,
    progress: &mut dyn FnMut(Progress<'_>),
    rows: &mut Vec<Row>,
) -> Result<(), ReportError> {
    let cases = pass.cases();
    let (w, h) = (pass.width, pass.height);
    progress(Progress::Stage(format!(
        "{} references {w}x{h}",
        surface.name()
    )));
    let references = cases
        .iter()
        .map(|c| reference_image(&scene(surface, 1, ShadingMode::Phong, c, w, h)))
        .collect::<Result<Vec<_>, _>>()?;
    let run = SurfaceRun {
        surface,
        size: (w, h),
        frames,
        bench,
        cases,
        references,
    };
    for &segments in &pass.segments {
        let mesh = Mesh::builtin(surface, segments);
        for &mode in &pass.modes {
            progress(Progress::Stage(format!(
                "{} {} segments={segments}",
                surface.name(),
                mode.name()
            )));
            run.mode(segments, &mesh, mode, progress, rows)?;
        }
    }
    Ok(())
}

impl SurfaceRun<'_> {
    /// Every case of the surface at `segments`, shaded `mode`: one row each.
    fn mode(
        &self,
        segments: u32,
        mesh: &Mesh,
        mode: ShadingMode,
        progress: &mut dyn FnMut(Progress<'_>),
        rows: &mut Vec<Row>,
    ) -> Result<(), ReportError> {
        let (w, h) = self.size;
        let mut prepared: Option<Prepared> = None;
        // Per light setup, the index of its diffuse case and the GPU's diffuse image.
        let mut diffuse: HashMap<LightSetup, (usize, LinearImage)> = HashMap::new();
        for (i, case) in self.cases.iter().enumerate() {
            let s = scene(self.surface, segments, mode, case, w, h);
            let (measured, p) = measure_case(self.bench, &mut prepared, &s, self.frames)?;
            let counts = Counts::new(self.surface, segments, mesh, mode, p);
            let actual = LinearImage::from_linear_rgba8(&measured.image, BACKGROUND_BYTES);
            let highlight = match (case.specular, diffuse.get(&case.lights)) {
                (Some(_), Some((d, actual_diffuse))) => Some(highlight_capture(
                    &self.references[i],
                    &self.references[*d],
                    &actual,
                    actual_diffuse,
                )),
                _ => None,
            };
            let row = make_row(
                case,
                &counts,
                &self.references[i],
                &actual,
                &measured,
                highlight,
            );
            progress(Progress::Row(&row));
            rows.push(row);
            if case.specular.is_none() {
                diffuse.insert(case.lights, (i, actual));
            }
        }
        Ok(())
    }
}

/// Measures `scene` on the scene prepared in `slot`, or, where there is none yet or it cannot be
/// updated to `scene` (it needs other shader variants), on one prepared afresh into `slot`.
fn measure_case<'p>(
    bench: &Bench,
    slot: &'p mut Option<Prepared>,
    scene: &Scene,
    frames: u32,
) -> Result<(Measured, &'p Prepared), ReportError> {
    let reused = match slot.as_mut() {
        Some(p) => bench.measure(p, scene, frames)?,
        None => None,
    };
    let m = match reused {
        Some(m) => m,
        None => {
            let p = slot.insert(bench.prepare(scene)?);
            bench
                .measure(p, scene, frames)?
                .expect("a scene is drawn as it was just prepared")
        }
    };
    let p = slot.as_ref().expect("prepared above or before");
    Ok((m, p))
}

/// What a row knows of its mesh.
struct Counts {
    surface: &'static str,
    mode: ShadingMode,
    segments: u32,
    triangles: u64,
    vertices: u64,
    first_ms: f64,
}

impl Counts {
    fn new(
        surface: BuiltinMesh,
        segments: u32,
        mesh: &Mesh,
        mode: ShadingMode,
        prepared: &Prepared,
    ) -> Counts {
        let vertices = match mode {
            ShadingMode::Flat => mesh.polygons().map(<[u32]>::len).sum::<usize>(),
            _ => mesh.vertex_count(),
        } as u64;
        Counts {
            surface: surface.name(),
            mode,
            segments,
            triangles: prepared.triangles,
            vertices,
            first_ms: prepared.first_ms,
        }
    }
}

fn make_row(
    case: &Case,
    counts: &Counts,
    reference: &LinearImage,
    actual: &LinearImage,
    measured: &Measured,
    highlight: Option<f64>,
) -> Row {
    let e = error_figures(reference, actual);
    Row {
        surface: counts.surface.to_string(),
        mode: counts.mode.name().to_string(),
        specular: case.specular_name().to_string(),
        n: case.specular.map(|(_, n)| n),
        ks: case.material().ks.x,
        lights: case.lights.name().to_string(),
        segments: counts.segments,
        triangles: counts.triangles,
        vertices: counts.vertices,
        width: reference.width,
        height: reference.height,
        rmse: e.rmse,
        max: e.max,
        p99: e.p99,
        psnr: e.psnr,
        rmse_interior: e.rmse_interior,
        flip: flip_mean(reference, actual),
        covered: e.covered,
        gross_px: e.gross_pixels,
        silhouette_px: e.silhouette_pixels,
        silhouette: e.silhouette_fraction,
        highlight,
        gpu_ms: measured.gpu_ms,
        frame_ms: measured.frame_ms,
        first_ms: counts.first_ms,
    }
}

/// Mean FLIP of the sRGB-encoded images, uncovered pixels black in both.
#[cfg(feature = "flip")]
fn flip_mean(reference: &LinearImage, actual: &LinearImage) -> Option<f64> {
    let black = glam::DVec3::ZERO;
    let score =
        crate::golden::flip_score(&reference.to_srgb8(black), &actual.to_srgb8(black), 0.99);
    Some(f64::from(score.mean))
}

/// Without the `flip` feature there is no FLIP figure.
#[cfg(not(feature = "flip"))]
fn flip_mean(_reference: &LinearImage, _actual: &LinearImage) -> Option<f64> {
    None
}
