//! Texture filtering's error against its cost (`shade report`'s texture rows): a high-frequency
//! checker on a plane receding to near the horizon, drawn with nearest, bilinear, mipmapped
//! (nearest level) and trilinear filtering, against an f64 reference supersampled 16 times per
//! pixel.
//!
//! The reference is the texture as a continuous function — its level 0 reconstructed
//! bilinearly, which is what glTF's LINEAR magnification filter defines — integrated over each
//! pixel: through 4 × 4 stratified points of the pixel it casts the camera's rays onto the
//! plane, evaluates the texture there, lights it with [`crate::lighting`] and averages in linear
//! space, the box-filtered image a perfect filter would give. Where a pixel covers more than
//! about 4 × 4 texels (the top rows) 16 samples converge less well: each row also gives the
//! difference between the 16× and a 64× reference, the reference's own error.

use std::sync::Arc;

use glam::{DVec2, DVec3, DVec4};
use serde::{Deserialize, Serialize};

use super::metrics::{error_figures, LinearImage};
use super::timing::Bench;
use super::ReportError;
use crate::scene::{
    Ambient, BuiltinMesh, Encoding, Light, Material, MeshSource, Object, Scene, ShadingMode,
    Transform,
};
use crate::texture::{
    sample_level, ColorSpace, Filter, Sampler, TextureImage, TextureMap, UvTransform, Wrap,
};

/// Half the side of the plane, in world units.
const HALF: f64 = 40.0;
/// Texels along each side of the checker texture (cells of `CELL` texels).
pub const TEXELS: u32 = 64;
/// Texels per checker cell side.
const CELL: u32 = 2;
/// How often the texture repeats along each side of the plane.
pub const TILES: f64 = 8.0;
/// Reference samples per pixel side (4 × 4 = 16 per pixel).
pub const SUPERSAMPLE: u32 = 4;

/// One filter's error and cost.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TextureRow {
    /// `nearest`, `bilinear`, `mip-nearest` or `trilinear`.
    pub filter: String,
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// RMSE in linear values over the whole image.
    pub rmse: f64,
    /// Largest channel error.
    pub max: f64,
    /// 99th percentile of the per-pixel error.
    pub p99: f64,
    /// PSNR in dB.
    pub psnr: f64,
    /// RMSE over the far half of the image (its top rows: the minified texture).
    pub rmse_far: f64,
    /// RMSE over the near half (the magnified texture).
    pub rmse_near: f64,
    /// RMSE of the 16× reference against a 64× one: how far the reference itself is from
    /// converged (the same for every filter).
    pub reference_rmse: f64,
    /// Best warm wall time of a frame, milliseconds.
    pub frame_ms: f64,
    /// Best GPU time of the render pass, if the adapter has timestamp queries.
    pub gpu_ms: Option<f64>,
    /// Time to the first image: pipelines, uploads (the mip chain included), one frame.
    pub first_ms: f64,
}

/// The filters measured, by name.
#[must_use]
pub fn filters() -> Vec<(&'static str, Sampler)> {
    let s = |filter: Filter, mip: Option<Filter>| Sampler {
        wrap_u: Wrap::Repeat,
        wrap_v: Wrap::Repeat,
        mag: filter,
        min: filter,
        mip,
    };
    vec![
        ("nearest", s(Filter::Nearest, None)),
        ("bilinear", s(Filter::Linear, None)),
        ("mip-nearest", s(Filter::Linear, Some(Filter::Nearest))),
        ("trilinear", s(Filter::Linear, Some(Filter::Linear))),
    ]
}

/// The checker: [`TEXELS`]² linear texels, cells of `CELL` texels, red and green.
#[must_use]
pub fn checker() -> TextureImage {
    let texels = (0..TEXELS * TEXELS)
        .map(|i| {
            let (x, y) = (i % TEXELS / CELL, i / TEXELS / CELL);
            if (x + y).is_multiple_of(2) {
                [230, 40, 30, 255]
            } else {
                [40, 200, 90, 255]
            }
        })
        .collect();
    TextureImage::new(TEXELS, TEXELS, texels, ColorSpace::Linear)
}

/// The scene of the texture rows at `width` × `height` with `sampler`: the plane seen from
/// 1 unit above, looking 18° down with a 30° field of view, so that the top row meets it some
/// 17 units away at 3.4° (about 5 texels a pixel along the depth, a third of one across) and the
/// bottom row 1.8 units away (a texel over 17 × 31 pixels); a white directional light from above and ambient
/// light, k_a = k_d = 1 mapped, no specular term.
#[must_use]
pub fn scene(width: u32, height: u32, sampler: Sampler, image: Arc<TextureImage>) -> Scene {
    let mut s = Scene::default();
    s.image.width = width;
    s.image.height = height;
    s.image.encoding = Encoding::Linear;
    s.camera.eye = DVec3::new(0.0, 1.0, 0.0);
    s.camera.target = DVec3::new(0.0, 0.0, -3.0);
    s.camera.up = DVec3::Y;
    s.camera.fov_y_deg = 30.0;
    s.camera.near = 0.05;
    s.camera.far = 100.0;
    s.ambient = Ambient {
        color: DVec3::ONE,
        intensity: 0.3,
    };
    s.lights = vec![Light::directional(DVec3::NEG_Y).intensity(0.7)];
    let mut material = Material {
        ka: DVec3::ONE,
        kd: DVec3::ONE,
        ks: DVec3::ZERO,
        n: 1.0,
        ..Material::default()
    };
    material.maps.ka = Some(0);
    material.maps.kd = Some(0);
    s.materials = vec![("checker".into(), material)];
    s.textures = vec![TextureMap {
        sampler,
        transform: UvTransform {
            scale: DVec2::splat(TILES),
            ..UvTransform::IDENTITY
        },
        ..TextureMap::new(image, "checker")
    }];
    s.shading.mode = ShadingMode::Phong;
    s.objects = vec![Object {
        mesh: MeshSource::Builtin {
            shape: BuiltinMesh::Plane,
            segments: 1,
        },
        material: 0,
        transform: Transform {
            scale: DVec3::splat(HALF),
            ..Transform::default()
        },
        shading: None,
    }];
    s
}

/// The f64 reference of [`scene`] with `side` × `side` samples per pixel: see the module
/// documentation. `flip_v` mirrors the texture coordinates (for tests proving a wrong reference
/// is caught).
#[must_use]
pub fn reference(scene: &Scene, side: u32, flip_v: bool) -> LinearImage {
    let (w, h) = (scene.image.width, scene.image.height);
    let inv = scene
        .camera
        .view_projection(f64::from(w) / f64::from(h))
        .inverse();
    let map = &scene.textures[0];
    let m = scene.materials[0].1;
    let mut out = LinearImage::new(w, h, scene.image.background);
    let n = f64::from(side);
    for y in 0..h {
        for x in 0..w {
            let mut sum = DVec3::ZERO;
            let mut hits = 0u32;
            for sy in 0..side {
                for sx in 0..side {
                    let fx = f64::from(x) + (f64::from(sx) + 0.5) / n;
                    let fy = f64::from(y) + (f64::from(sy) + 0.5) / n;
                    let ndc = DVec4::new(
                        2.0 * fx / f64::from(w) - 1.0,
                        1.0 - 2.0 * fy / f64::from(h),
                        0.5,
                        1.0,
                    );
                    let far = inv * ndc;
                    // The view-projection is camera-relative: the point is relative to the eye.
                    let dir = (far.truncate() / far.w).normalize();
                    if dir.y >= 0.0 {
                        continue;
                    }
                    let p = scene.camera.eye + dir * (-scene.camera.eye.y / dir.y);
                    if p.x.abs().max(p.z.abs()) > HALF {
                        continue;
                    }
                    let mut uv = DVec2::new(p.x / HALF + 1.0, p.z / HALF + 1.0) * 0.5;
                    if flip_v {
                        uv.y = 1.0 - uv.y;
                    }
                    let t = map.transform.apply(uv);
                    let c = sample_level(&map.image, &map.sampler, 0, t, Filter::Linear).truncate();
                    let mapped = Material {
                        ka: m.ka * c,
                        kd: m.kd * c,
                        ..m
                    };
                    sum += crate::lighting::shade_clamped(
                        &crate::lighting::Model::of(scene, &mapped),
                        p,
                        DVec3::Y,
                        scene.camera.eye,
                    );
                    hits += 1;
                }
            }
            if hits == side * side {
                out.set(x, y, sum / f64::from(hits));
            }
        }
    }
    out
}

/// RMSE over the rows `rows` of the pixels covered in both images.
fn rmse_rows(reference: &LinearImage, actual: &LinearImage, rows: std::ops::Range<u32>) -> f64 {
    let (mut sum, mut n) = (0.0, 0u64);
    for y in rows {
        for x in 0..reference.width {
            if reference.is_covered(x, y) && actual.is_covered(x, y) {
                sum += (actual.pixel(x, y) - reference.pixel(x, y)).length_squared();
                n += 1;
            }
        }
    }
    (sum / (3.0 * n.max(1) as f64)).sqrt()
}

/// Measures every filter of [`filters`] at `width` × `height`, `frames` timed frames each.
///
/// # Errors
/// Any [`crate::RenderError`], as [`ReportError::Render`].
pub fn run(
    bench: &Bench,
    width: u32,
    height: u32,
    frames: u32,
) -> Result<Vec<TextureRow>, ReportError> {
    let image = Arc::new(checker());
    let mut rows = Vec::new();
    let mut exact = None;
    for (name, sampler) in filters() {
        let s = scene(width, height, sampler, image.clone());
        let (exact, reference_rmse) = exact.get_or_insert_with(|| {
            let exact = reference(&s, SUPERSAMPLE, false);
            let finer = reference(&s, 2 * SUPERSAMPLE, false);
            let own = error_figures(&finer, &exact).rmse;
            (exact, own)
        });
        let reference_rmse = *reference_rmse;
        let mut prepared = bench.prepare(&s)?;
        let first_ms = prepared.first_ms;
        let measured =
            bench
                .measure(&mut prepared, &s, frames)?
                .ok_or_else(|| ReportError::InvalidScene {
                    message: "the texture scene changed between preparing and measuring".into(),
                })?;
        let background = s.image.background * 255.0;
        let actual = LinearImage::from_linear_rgba8(
            &measured.image,
            [background.x, background.y, background.z].map(|c| c.round() as u8),
        );
        let e = error_figures(exact, &actual);
        rows.push(TextureRow {
            filter: name.to_string(),
            width,
            height,
            rmse: e.rmse,
            max: e.max,
            p99: e.p99,
            psnr: e.psnr,
            rmse_far: rmse_rows(exact, &actual, 0..height / 2),
            rmse_near: rmse_rows(exact, &actual, height / 2..height),
            reference_rmse,
            frame_ms: measured.frame_ms,
            gpu_ms: measured.gpu_ms,
            first_ms,
        });
    }
    Ok(rows)
}

/// The rows as a table (the same columns as `texture.csv`).
#[must_use]
pub fn table(rows: &[TextureRow]) -> String {
    let mut out = format!(
        "{:<12} {:>9} {:>8} {:>8} {:>8} {:>9} {:>9} {:>9} {:>8} {:>9} {:>8}\n",
        "filter",
        "size",
        "rmse",
        "p99",
        "max",
        "psnr dB",
        "far rmse",
        "near rms",
        "frame ms",
        "first ms",
        "ref rmse"
    );
    for r in rows {
        out.push_str(&format!(
            "{:<12} {:>9} {:>8.4} {:>8.4} {:>8.4} {:>9.2} {:>9.4} {:>9.4} {:>8.2} {:>9.1} {:>8.4}\n",
            r.filter,
            format!("{}x{}", r.width, r.height),
            r.rmse,
            r.p99,
            r.max,
            r.psnr,
            r.rmse_far,
            r.rmse_near,
            r.frame_ms,
            r.first_ms,
            r.reference_rmse
        ));
    }
    out
}

/// The finding: the cheapest filter (by frame time) whose PSNR meets `budget_db`, or the best
/// one when none does.
#[must_use]
pub fn finding(rows: &[TextureRow], budget_db: f64) -> String {
    let best = rows.iter().max_by(|a, b| a.psnr.total_cmp(&b.psnr));
    let meeting = rows
        .iter()
        .filter(|r| r.psnr >= budget_db)
        .min_by(|a, b| a.frame_ms.total_cmp(&b.frame_ms));
    match (meeting, best) {
        (Some(r), _) => format!(
            "Texture filtering: {} is the cheapest filter meeting {budget_db} dB ({:.1} dB, {:.2} ms a frame).",
            r.filter, r.psnr, r.frame_ms
        ),
        (None, Some(b)) => format!(
            "Texture filtering: no filter meets {budget_db} dB; the best is {} at {:.1} dB ({:.2} ms a frame).",
            b.filter, b.psnr, b.frame_ms
        ),
        (None, None) => "Texture filtering: no rows.".to_string(),
    }
}

/// `texture.csv`.
#[must_use]
pub fn csv(rows: &[TextureRow]) -> String {
    let mut out =
        String::from("filter,width,height,rmse,max,p99,psnr,rmse_far,rmse_near,reference_rmse,frame_ms,gpu_ms,first_ms\n");
    for r in rows {
        out.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
            r.filter,
            r.width,
            r.height,
            r.rmse,
            r.max,
            r.p99,
            r.psnr,
            r.rmse_far,
            r.rmse_near,
            r.reference_rmse,
            r.frame_ms,
            r.gpu_ms.map_or(String::new(), |g| g.to_string()),
            r.first_ms
        ));
    }
    out
}

/// Writes `texture.csv` and `texture.json` into `dir`.
///
/// # Errors
/// [`ReportError::Io`] naming the file.
pub fn write_files(dir: &std::path::Path, rows: &[TextureRow]) -> Result<(), ReportError> {
    super::tables::write_rows(dir, "texture", &csv(rows), rows)
}
