//! Shadow maps' error against their cost (`shade report`'s shadow rows): a unit sphere resting
//! over a 6 × 6 square, lit by one shadowed light of each kind in turn (a spot light's
//! perspective map, a point light's cube, a directional light's fitted orthographic map), at
//! each map resolution and filter, against the exact visibility of the analytic reference
//! ([`super::analytic`]: shadow rays against the true sphere and square).
//!
//! Each row gives the image's error against the exact shadowed image and, to separate the map
//! from the rest of the renderer, the **wrongly shadowed pixels**: of the pixels where the
//! same frame with the light's shadows off is right (within [`WRONG`] of the exact unshadowed
//! image in every channel — the tessellated silhouette and 8-bit rounding are the floor, not
//! the map's doing), those the shadow made wrong (beyond [`WRONG`] of the exact shadowed
//! image). Costs are a frame that reuses its maps (a still scene), one that draws them again (a
//! moving one), the shadow pass alone, and the frame with shadows off.

use glam::DVec3;
use serde::{Deserialize, Serialize};

use super::analytic::reference_image;
use super::metrics::{error_figures, LinearImage};
use super::runner::nan_if_null;
use super::sweep::{BACKGROUND, BACKGROUND_BYTES};
use super::timing::Bench;
use super::ReportError;
use crate::scene::{
    Ambient, BuiltinMesh, Encoding, Light, Material, MeshSource, Object, Scene, ShadingMode,
    ShadowFilter, ShadowSettings, Transform,
};

/// A pixel is wrong when a channel is further than this from the exact value: 2/255, the
/// shadow probes' tolerance (tests/shadows.rs).
pub const WRONG: f64 = 2.0 / 255.0;
/// Segments of the sphere: its polygonal silhouette is within 1.2e-3 of the true one, under a
/// tenth of a pixel here.
const SEGMENTS: u32 = 64;
/// The light kinds measured, in order.
pub const KINDS: [&str; 3] = ["spot", "point", "directional"];

/// One light kind, map resolution and filter: its error and cost.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShadowRow {
    /// `spot`, `point` or `directional`.
    pub light: String,
    /// `hard`, `pcf3`, `pcf5`, …
    pub filter: String,
    /// Texels per side of each map.
    pub resolution: u32,
    /// Map layers the light uses (1, or 6 for a cube).
    pub layers: usize,
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// RMSE in linear values against the exact shadowed image.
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
    /// Wrongly shadowed pixels over `judged_px` (see the module documentation); NaN when no
    /// pixel is judged. Figures that JSON cannot hold (NaN) are `null` there.
    #[serde(deserialize_with = "nan_if_null")]
    pub wrong: f64,
    /// Wrongly shadowed pixels.
    pub wrong_px: u64,
    /// Pixels covered in every image where the frame with shadows off is right.
    pub judged_px: u64,
    /// PSNR of the frame with shadows off against the exact unshadowed image: the floor.
    #[serde(deserialize_with = "nan_if_null")]
    pub floor_psnr: f64,
    /// Best warm wall time of a frame that reuses its maps, ms.
    #[serde(deserialize_with = "nan_if_null")]
    pub frame_ms: f64,
    /// Best warm wall time of a frame that draws its maps again, ms.
    #[serde(deserialize_with = "nan_if_null")]
    pub redrawn_ms: f64,
    /// The shadow pass: median of a redrawn frame minus the same frame reusing the maps, ms.
    #[serde(deserialize_with = "nan_if_null")]
    pub pass_ms: f64,
    /// Best warm wall time of the frame with shadows off, ms.
    #[serde(deserialize_with = "nan_if_null")]
    pub unshadowed_ms: f64,
    /// Time to the first image: pipelines, uploads, the maps allocated and drawn, one frame.
    #[serde(deserialize_with = "nan_if_null")]
    pub first_ms: f64,
}

/// What a shadow sweep measures.
#[derive(Debug, Clone, PartialEq)]
pub struct ShadowSpec {
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// Map resolutions.
    pub resolutions: Vec<u32>,
    /// Filters.
    pub filters: Vec<ShadowFilter>,
}

impl ShadowSpec {
    /// 480 × 360, resolutions 256 to 4096 by powers of two, hard, PCF 3 and PCF 5: 45 rows.
    #[must_use]
    pub fn full() -> ShadowSpec {
        ShadowSpec {
            width: 480,
            height: 360,
            resolutions: vec![256, 512, 1024, 2048, 4096],
            filters: vec![
                ShadowFilter::Hard,
                ShadowFilter::Pcf { kernel: 3 },
                ShadowFilter::Pcf { kernel: 5 },
            ],
        }
    }

    /// 160 × 120, resolutions 256 and 1024, hard and PCF 3: 12 rows.
    #[must_use]
    pub fn quick() -> ShadowSpec {
        ShadowSpec {
            width: 160,
            height: 120,
            resolutions: vec![256, 1024],
            filters: vec![ShadowFilter::Hard, ShadowFilter::Pcf { kernel: 3 }],
        }
    }

    /// Rows the spec makes.
    #[must_use]
    pub fn row_count(&self) -> usize {
        KINDS.len() * self.resolutions.len() * self.filters.len()
    }
}

/// A filter's name in the rows: `hard`, or `pcf` and its kernel.
#[must_use]
pub fn filter_name(filter: ShadowFilter) -> String {
    match filter {
        ShadowFilter::Hard => "hard".into(),
        ShadowFilter::Pcf { kernel } => format!("pcf{kernel}"),
    }
}

/// The light of kind `kind` ([`KINDS`]), casting shadows or not.
///
/// # Panics
/// If `kind` is not one of [`KINDS`].
#[must_use]
pub fn light(kind: &str, shadows: bool) -> Light {
    let (color, intensity) = (DVec3::ONE, 0.8);
    match kind {
        "spot" => Light::spot(
            DVec3::new(2.0, 5.0, 2.0),
            DVec3::new(-2.3, -5.0, -2.3).normalize(),
            35.0,
        )
        .inner_cone(30.0)
        .color(color)
        .intensity(intensity)
        .shadowed(shadows),
        "point" => Light::point(DVec3::new(1.5, 3.5, 1.5))
            .color(color)
            .intensity(intensity)
            .shadowed(shadows),
        "directional" => Light::directional(DVec3::new(-0.4, -1.0, -0.3).normalize())
            .color(color)
            .intensity(intensity)
            .shadowed(shadows),
        other => panic!("no light kind {other}"),
    }
}

/// The scene of the shadow rows: the unit sphere at (0, 1, 0) (k_d 0.7, k_s 0.3, n 32) resting on
/// the square |x|, |z| <= 3 at y = 0 (k_d 0.8), Phong shading, ambient 0.2 and the light `light`,
/// seen from (0, 3.5, 6) toward (0, 0.6, 0) with a 40° field of view, linear over the sweep's
/// background, the maps at `settings`.
#[must_use]
pub fn scene(light: Light, settings: ShadowSettings, width: u32, height: u32) -> Scene {
    let mut s = Scene::default();
    (s.image.width, s.image.height) = (width, height);
    s.image.encoding = Encoding::Linear;
    s.image.background = BACKGROUND;
    s.camera.eye = DVec3::new(0.0, 3.5, 6.0);
    s.camera.target = DVec3::new(0.0, 0.6, 0.0);
    s.camera.up = DVec3::Y;
    s.camera.fov_y_deg = 40.0;
    s.camera.near = 0.1;
    s.camera.far = 50.0;
    s.ambient = Ambient {
        color: DVec3::ONE,
        intensity: 0.2,
    };
    s.lights = vec![light];
    s.shadows = settings;
    s.shading.mode = ShadingMode::Phong;
    let material = |kd: f64, ks: f64, n: f64| Material {
        ka: DVec3::splat(kd),
        kd: DVec3::splat(kd),
        ks: DVec3::splat(ks),
        n,
        ..Material::default()
    };
    s.materials = vec![
        ("ball".into(), material(0.7, 0.3, 32.0)),
        ("floor".into(), material(0.8, 0.0, 1.0)),
    ];
    let object = |shape, segments, material, transform| Object {
        mesh: MeshSource::Builtin { shape, segments },
        material,
        transform,
        shading: None,
    };
    s.objects = vec![
        object(
            BuiltinMesh::Sphere,
            SEGMENTS,
            0,
            Transform {
                translate: DVec3::Y,
                ..Transform::default()
            },
        ),
        object(
            BuiltinMesh::Plane,
            1,
            1,
            Transform {
                scale: DVec3::splat(3.0),
                ..Transform::default()
            },
        ),
    ];
    s
}

/// `(wrong, judged)`: of the pixels covered in all four images where `floor` (shadows off) is
/// within [`WRONG`] of `exact_floor` (`judged`), those where `actual` is not within [`WRONG`] of
/// `exact` (`wrong`).
#[must_use]
pub fn wrongly_shadowed(
    exact: &LinearImage,
    actual: &LinearImage,
    exact_floor: &LinearImage,
    floor: &LinearImage,
) -> (u64, u64) {
    let off = |a: DVec3, b: DVec3| (a - b).abs().max_element() > WRONG;
    let (mut wrong, mut judged) = (0, 0);
    for y in 0..exact.height {
        for x in 0..exact.width {
            let all = [exact, actual, exact_floor, floor]
                .iter()
                .all(|i| i.is_covered(x, y));
            if !all || off(floor.pixel(x, y), exact_floor.pixel(x, y)) {
                continue;
            }
            judged += 1;
            wrong += u64::from(off(actual.pixel(x, y), exact.pixel(x, y)));
        }
    }
    (wrong, judged)
}

/// One light kind's frame with shadows off: its exact and GPU images and its cost.
struct Floor {
    exact: LinearImage,
    image: LinearImage,
    psnr: f64,
    frame_ms: f64,
}

fn linear(image: &image::RgbaImage) -> LinearImage {
    LinearImage::from_linear_rgba8(image, BACKGROUND_BYTES)
}

fn changed(what: &str) -> ReportError {
    ReportError::InvalidScene {
        message: format!("the {what} scene changed between preparing and measuring"),
    }
}

fn floor(bench: &Bench, kind: &str, spec: &ShadowSpec, frames: u32) -> Result<Floor, ReportError> {
    let s = scene(
        light(kind, false),
        ShadowSettings::default(),
        spec.width,
        spec.height,
    );
    let exact = reference_image(&s)?;
    let mut prepared = bench.prepare(&s)?;
    let m = bench
        .measure(&mut prepared, &s, frames)?
        .ok_or_else(|| changed("unshadowed"))?;
    let image = linear(&m.image);
    Ok(Floor {
        psnr: error_figures(&exact, &image).psnr,
        exact,
        image,
        frame_ms: m.frame_ms,
    })
}

/// Measures every light kind × resolution × filter of `spec`, `frames` timed frames each,
/// calling `progress` with each row.
///
/// # Errors
/// A [`ReportError`] from the reference renderer or the GPU.
pub fn run(
    bench: &Bench,
    spec: &ShadowSpec,
    frames: u32,
    progress: &mut dyn FnMut(&ShadowRow),
) -> Result<Vec<ShadowRow>, ReportError> {
    let mut rows = Vec::with_capacity(spec.row_count());
    for kind in KINDS {
        let floor = floor(bench, kind, spec, frames)?;
        let exact = reference_image(&scene(
            light(kind, true),
            ShadowSettings::default(),
            spec.width,
            spec.height,
        ))?;
        for &resolution in &spec.resolutions {
            for &filter in &spec.filters {
                let settings = ShadowSettings {
                    resolution,
                    filter,
                    ..ShadowSettings::default()
                };
                let s = scene(light(kind, true), settings, spec.width, spec.height);
                let row = measure(bench, &s, frames, &floor, &exact)?;
                progress(&row);
                rows.push(row);
            }
        }
    }
    Ok(rows)
}

/// One row: `s` prepared afresh (its first-image time is the row's), then timed.
fn measure(
    bench: &Bench,
    s: &Scene,
    frames: u32,
    floor: &Floor,
    exact: &LinearImage,
) -> Result<ShadowRow, ReportError> {
    let mut p = bench.prepare(s)?;
    let m = bench
        .measure(&mut p, s, frames)?
        .ok_or_else(|| changed("shadow"))?;
    let redrawn = bench
        .measure_redrawn(&mut p, s, frames)?
        .ok_or_else(|| changed("shadow"))?;
    let actual = linear(&m.image);
    let e = error_figures(exact, &actual);
    let (wrong_px, judged_px) = wrongly_shadowed(exact, &actual, &floor.exact, &floor.image);
    Ok(ShadowRow {
        light: s.lights[0].kind_name().to_string(),
        filter: filter_name(s.shadows.filter),
        resolution: s.shadows.resolution,
        layers: p.shadow_map_layers,
        width: s.image.width,
        height: s.image.height,
        rmse: e.rmse,
        max: e.max,
        p99: e.p99,
        psnr: e.psnr,
        wrong: if judged_px == 0 {
            f64::NAN
        } else {
            wrong_px as f64 / judged_px as f64
        },
        wrong_px,
        judged_px,
        floor_psnr: floor.psnr,
        frame_ms: m.frame_ms,
        redrawn_ms: redrawn.frame_ms,
        pass_ms: redrawn.pass_ms,
        unshadowed_ms: floor.frame_ms,
        first_ms: p.first_ms,
    })
}

/// The rows as a table (the columns of `shadows.csv`, fewer).
#[must_use]
pub fn table(rows: &[ShadowRow]) -> String {
    let mut out = format!(
        "{:<12} {:<6} {:>5} {:>9} {:>8} {:>8} {:>8} {:>8} {:>8} {:>9} {:>8} {:>8} {:>8}\n",
        "light",
        "filter",
        "res",
        "size",
        "rmse",
        "psnr dB",
        "wrong %",
        "floor dB",
        "frame ms",
        "redrawn",
        "pass ms",
        "off ms",
        "first ms"
    );
    for r in rows {
        out.push_str(&format!(
            "{:<12} {:<6} {:>5} {:>9} {:>8.5} {:>8.2} {:>8.3} {:>8.2} {:>8.2} {:>9.2} {:>8.2} {:>8.2} {:>8.1}\n",
            r.light,
            r.filter,
            r.resolution,
            format!("{}x{}", r.width, r.height),
            r.rmse,
            r.psnr,
            100.0 * r.wrong,
            r.floor_psnr,
            r.frame_ms,
            r.redrawn_ms,
            r.pass_ms,
            r.unshadowed_ms,
            r.first_ms
        ));
    }
    out
}

/// `shadows.csv`.
#[must_use]
pub fn csv(rows: &[ShadowRow]) -> String {
    let mut out = String::from(
        "light,filter,resolution,layers,width,height,rmse,max,p99,psnr,wrong,wrong_px,judged_px,\
         floor_psnr,frame_ms,redrawn_ms,pass_ms,unshadowed_ms,first_ms\n",
    );
    for r in rows {
        out.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
            r.light,
            r.filter,
            r.resolution,
            r.layers,
            r.width,
            r.height,
            r.rmse,
            r.max,
            r.p99,
            r.psnr,
            r.wrong,
            r.wrong_px,
            r.judged_px,
            r.floor_psnr,
            r.frame_ms,
            r.redrawn_ms,
            r.pass_ms,
            r.unshadowed_ms,
            r.first_ms
        ));
    }
    out
}

/// Writes `shadows.csv` and `shadows.json` into `dir`.
///
/// # Errors
/// [`ReportError::Io`] naming the file.
pub fn write_files(dir: &std::path::Path, rows: &[ShadowRow]) -> Result<(), ReportError> {
    super::tables::write_rows(dir, "shadows", &csv(rows), rows)
}

/// The wrongly shadowed budget of [`finding`]: one pixel in a thousand.
pub const WRONG_BUDGET: f64 = 1e-3;

/// The cheapest row of `kind` by the cost of a moving scene (`redrawn_ms`) that `meets`.
fn cheapest<'r>(
    rows: &'r [ShadowRow],
    kind: &str,
    meets: impl Fn(&ShadowRow) -> bool,
) -> Option<&'r ShadowRow> {
    rows.iter()
        .filter(|r| r.light == kind && r.redrawn_ms.is_finite() && meets(r))
        .min_by(|a, b| a.redrawn_ms.total_cmp(&b.redrawn_ms))
}

/// The findings, one line per light kind: the cheapest setting (by the frame that draws its
/// maps again) with at most [`WRONG_BUDGET`] of its pixels wrongly shadowed, and the cheapest
/// whose PSNR meets `budget_db`, or the best there is when none does.
#[must_use]
pub fn finding(rows: &[ShadowRow], budget_db: f64) -> String {
    let setting = |r: &ShadowRow| {
        format!(
            "{} at {}² ({:.3} % wrong, {:.1} dB, {:.2} ms a moving frame, {:.2} ms a still one)",
            r.filter,
            r.resolution,
            100.0 * r.wrong,
            r.psnr,
            r.redrawn_ms,
            r.frame_ms
        )
    };
    let mut out = String::new();
    for kind in KINDS {
        let Some(best) = rows
            .iter()
            .filter(|r| r.light == kind && r.psnr.is_finite())
            .max_by(|a, b| a.psnr.total_cmp(&b.psnr))
        else {
            continue;
        };
        let wrong = cheapest(rows, kind, |r| r.wrong <= WRONG_BUDGET).map_or_else(
            || format!("none reaches {} % wrong", 100.0 * WRONG_BUDGET),
            setting,
        );
        let psnr = cheapest(rows, kind, |r| r.psnr >= budget_db).map_or_else(
            || format!("none meets {budget_db} dB; the best is {}", setting(best)),
            setting,
        );
        out.push_str(&format!(
            "Shadows, {kind} light: cheapest within {} % wrongly shadowed pixels: {wrong}; \
             cheapest meeting {budget_db} dB: {psnr}.\n",
            100.0 * WRONG_BUDGET
        ));
    }
    out
}
