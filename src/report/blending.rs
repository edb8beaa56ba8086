//! Sorted alpha blending's error against its cost (`shade report`'s blending rows).
//!
//! shade draws blended surfaces ([`AlphaMode::Blend`]) after the opaque ones, each object whole,
//! back to front by the distance of its bounds' centre from the eye. That is exact where the
//! objects' depth ranges do not interleave along any ray, and wrong where they do: two panels
//! that cross are each composited whole, one over the other, though each is in front of the
//! other on one side of the crossing. The reference composites exactly, per pixel: it meets
//! every panel along the ray through the pixel's centre, lights each hit with
//! [`crate::lighting`], and composites the hits in depth order ([`composite`]).
//!
//! Two scenes, each over an opaque lit back panel: `separate` (two blended panels at distinct
//! depths: the sort is right) and `crossing` (two blended panels through each other). Each row
//! gives the error against the reference and the frame time, beside the same scene drawn with
//! every panel opaque: what blending costs.

use glam::DVec3;
use serde::{Deserialize, Serialize};

use super::timing::Bench;
use super::ReportError;
use crate::lighting::{composite, shade_clamped, Model};
use crate::scene::{
    AlphaMode, Ambient, BuiltinMesh, Encoding, Light, Material, MeshSource, Object, Scene,
    ShadingMode,
};

/// The size the blending rows are measured at.
pub const SIZE: (u32, u32) = (256, 192);

/// A pixel is wrong where a channel is off by more than this (2/255: the 8-bit target's
/// rounding of each of the two blends).
pub const WRONG: f64 = 2.0 / 255.0;

/// One scene's error and cost.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BlendRow {
    /// `separate` or `crossing`.
    pub case: String,
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// RMSE in linear values over the whole image, against exact compositing.
    pub rmse: f64,
    /// Largest channel error.
    pub max: f64,
    /// Fraction of the pixels with a channel off by more than 2/255.
    pub wrong: f64,
    /// Best wall time of a warm frame, blended, ms.
    pub frame_ms: f64,
    /// The same scene with every panel opaque, ms.
    pub opaque_ms: f64,
}

/// A panel: the built-in plane (2 × 2, facing +y) turned to face +z, then `rotate_y` degrees
/// about y, scaled by `scale`, at `at`.
fn panel(material: usize, at: DVec3, rotate_y: f64, scale: f64) -> Object {
    Object::new(MeshSource::Builtin {
        shape: BuiltinMesh::Plane,
        segments: 1,
    })
    .material(material)
    .rotate_deg(DVec3::new(90.0, rotate_y, 0.0))
    .scale(scale)
    .translate(at)
}

/// The scene of `case` (`separate` or `crossing`), lit by a directional light and ambient, in
/// Phong mode, linear encoding.
#[must_use]
pub fn scene(case: &str, width: u32, height: u32) -> Scene {
    let mut s = Scene::new()
        .size(width, height)
        .looking_at(DVec3::new(0.0, 0.3, 4.0), DVec3::ZERO)
        .shading_mode(ShadingMode::Phong)
        .light(Light::directional(DVec3::new(-0.3, -0.5, -1.0)).intensity(0.8));
    s.ambient = Ambient {
        color: DVec3::ONE,
        intensity: 0.2,
    };
    s.image.encoding = Encoding::Linear;
    s.image.background = DVec3::splat(0.1);
    let back = s.add_material("back", Material::of_color(DVec3::new(0.8, 0.3, 0.2)));
    let glass = |c: DVec3, a: f64| Material::of_color(c).opacity(a).alpha_blend();
    let green = s.add_material("green", glass(DVec3::new(0.2, 0.8, 0.3), 0.5));
    let blue = s.add_material("blue", glass(DVec3::new(0.2, 0.3, 0.9), 0.4));
    let s = s.object(panel(back, DVec3::new(0.0, 0.0, -1.0), 0.0, 1.8));
    match case {
        "separate" => s
            .object(panel(green, DVec3::new(-0.3, 0.0, 0.0), 10.0, 0.8))
            .object(panel(blue, DVec3::new(0.3, 0.1, 0.6), -10.0, 0.7)),
        _ => s.object(panel(green, DVec3::ZERO, 35.0, 0.9)).object(panel(
            blue,
            DVec3::new(0.0, 0.1, 0.0),
            -35.0,
            0.9,
        )),
    }
}

/// Where the ray `o + t d` meets object `o`'s panel (the plane y = 0, |x|, |z| <= 1, in model
/// space): `t` and the world point, if it does in front of the eye.
fn hit(object: &Object, o: DVec3, d: DVec3) -> Option<(f64, DVec3)> {
    let inv = object.transform.matrix().inverse();
    let (mo, md) = (inv.transform_point3(o), inv.transform_vector3(d));
    if md.y.abs() < 1e-15 {
        return None;
    }
    let t = -mo.y / md.y;
    let m = mo + md * t;
    (t > 0.0 && m.x.abs() <= 1.0 && m.z.abs() <= 1.0).then(|| (t, o + d * t))
}

/// The exact image of a [`scene`]: at each pixel's centre every panel the ray meets, lit by
/// the oracle (its normal turned to the eye), composited in depth order over the background.
#[must_use]
pub fn reference(scene: &Scene) -> Vec<DVec3> {
    let (w, h) = (scene.image.width, scene.image.height);
    let eye = scene.camera.eye;
    let mut out = Vec::with_capacity((w * h) as usize);
    for y in 0..h {
        for x in 0..w {
            let (o, d) = scene.camera.pixel_ray(x, y, w, h);
            let layers: Vec<(f64, DVec3, f64)> = scene
                .objects
                .iter()
                .filter_map(|obj| {
                    let (t, p) = hit(obj, o, d)?;
                    let m = scene.material_of(obj);
                    let normal = obj.transform.normal_matrix() * DVec3::Y;
                    let mut n = normal.normalize();
                    if n.dot(eye - p) < 0.0 {
                        n = -n;
                    }
                    let c = shade_clamped(&Model::of(scene, m), p, n, eye);
                    let alpha = if m.alpha_mode.blends() {
                        m.opacity
                    } else {
                        1.0
                    };
                    Some((t, c, alpha))
                })
                .collect();
            out.push(composite(&layers, scene.image.background));
        }
    }
    out
}

/// RMSE, largest error and the wrong fraction of a linear RGBA8 image against `reference`.
fn figures(image: &image::RgbaImage, reference: &[DVec3]) -> (f64, f64, f64) {
    let (mut sum, mut max, mut wrong) = (0.0, 0.0f64, 0usize);
    for (p, r) in image.pixels().zip(reference) {
        let got = DVec3::new(p.0[0].into(), p.0[1].into(), p.0[2].into()) / 255.0;
        let e = (got - *r).abs();
        sum += e.length_squared();
        max = max.max(e.max_element());
        wrong += usize::from(e.max_element() > WRONG);
    }
    let n = reference.len().max(1) as f64;
    ((sum / (3.0 * n)).sqrt(), max, wrong as f64 / n)
}

/// Measures both cases at `width` × `height`, `frames` timed frames each.
///
/// # Errors
/// Any [`crate::RenderError`], as [`ReportError::Render`].
pub fn run(
    bench: &Bench,
    width: u32,
    height: u32,
    frames: u32,
) -> Result<Vec<BlendRow>, ReportError> {
    let mut rows = Vec::new();
    for case in ["separate", "crossing"] {
        let s = scene(case, width, height);
        let exact = reference(&s);
        let frame = |s: &Scene| -> Result<super::timing::Measured, ReportError> {
            let mut prepared = bench.prepare(s)?;
            bench
                .measure(&mut prepared, s, frames)?
                .ok_or_else(|| ReportError::InvalidScene {
                    message: "the blending scene changed between preparing and measuring".into(),
                })
        };
        let blended = frame(&s)?;
        let mut opaque = s.clone();
        for (_, m) in &mut opaque.materials {
            m.alpha_mode = AlphaMode::Opaque;
        }
        let opaque_ms = frame(&opaque)?.frame_ms;
        let (rmse, max, wrong) = figures(&blended.image, &exact);
        rows.push(BlendRow {
            case: case.to_string(),
            width,
            height,
            rmse,
            max,
            wrong,
            frame_ms: blended.frame_ms,
            opaque_ms,
        });
    }
    Ok(rows)
}

/// The rows as a table (the columns of `blending.csv`).
#[must_use]
pub fn table(rows: &[BlendRow]) -> String {
    let mut out = format!(
        "{:<10} {:>9} {:>8} {:>8} {:>9} {:>9} {:>10}\n",
        "blending", "size", "rmse", "max", "wrong %", "frame ms", "opaque ms"
    );
    for r in rows {
        out.push_str(&format!(
            "{:<10} {:>9} {:>8.4} {:>8.4} {:>9.3} {:>9.2} {:>10.2}\n",
            r.case,
            format!("{}x{}", r.width, r.height),
            r.rmse,
            r.max,
            100.0 * r.wrong,
            r.frame_ms,
            r.opaque_ms
        ));
    }
    out
}

/// The finding: where sorting objects is exact, where not, and the cost of blending.
#[must_use]
pub fn finding(rows: &[BlendRow]) -> String {
    let pick = |case: &str| rows.iter().find(|r| r.case == case);
    match (pick("separate"), pick("crossing")) {
        (Some(s), Some(c)) => format!(
            "Alpha blending (objects sorted back to front): {:.3} % of the pixels wrong where \
             the panels are apart (max {:.4}), {:.2} % where they cross (max {:.3}); a frame \
             costs {:.2} ms blended against {:.2} ms opaque.\n",
            100.0 * s.wrong,
            s.max,
            100.0 * c.wrong,
            c.max,
            c.frame_ms,
            c.opaque_ms
        ),
        _ => "Alpha blending: no rows.\n".to_string(),
    }
}

/// `blending.csv`.
#[must_use]
pub fn csv(rows: &[BlendRow]) -> String {
    let mut out = String::from("case,width,height,rmse,max,wrong,frame_ms,opaque_ms\n");
    for r in rows {
        out.push_str(&format!(
            "{},{},{},{},{},{},{},{}\n",
            r.case, r.width, r.height, r.rmse, r.max, r.wrong, r.frame_ms, r.opaque_ms
        ));
    }
    out
}

/// Writes `blending.csv` and `blending.json` into `dir`.
///
/// # Errors
/// [`ReportError::Io`] naming the file.
pub fn write_files(dir: &std::path::Path, rows: &[BlendRow]) -> Result<(), ReportError> {
    super::tables::write_rows(dir, "blending", &csv(rows), rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_crossing_panels_change_order_across_the_image() {
        // Left of the crossing one panel is nearer, right of it the other: no order of whole
        // objects composites both sides right, and the reference follows the rays.
        let s = scene("crossing", 64, 48);
        let exact = reference(&s);
        // Along the middle row, where the ray meets both panels: which one is nearer.
        let nearer: Vec<bool> = (0..64)
            .filter_map(|x| {
                let (o, d) = s.camera.pixel_ray(x, 24, 64, 48);
                let t = |i: usize| hit(&s.objects[i], o, d).map(|h| h.0);
                Some(t(1)? < t(2)?)
            })
            .collect();
        assert!(nearer.len() > 10 && nearer.contains(&true) && nearer.contains(&false));
        // The background shows where no panel is.
        assert_eq!(exact[0], DVec3::splat(0.1));
    }
}
