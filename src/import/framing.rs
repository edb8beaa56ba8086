//! The last step of every import: image size, the camera (the file's, or one framing the
//! model's bounding sphere), and the lights (the file's at an automatic exposure, or a default
//! rig). See `docs/models.md`.

use glam::{DMat3, DVec3};

use super::{ImportError, ImportOptions, Imported, Reader};
use crate::mesh::Mesh;
use crate::scene::{Ambient, Attenuation, Camera, Light, LightKind, MeshSource, Scene};

/// Ambient intensity (white) with the default light rig.
pub const DEFAULT_AMBIENT: f64 = 0.15;
/// Ambient intensity (white) when the file brings its own lights: a stand-in for the
/// environment light glTF viewers add.
pub const FILE_LIGHTS_AMBIENT: f64 = 0.08;
/// Vertical field of view of a framing camera, in degrees.
const FRAMING_FOV_DEG: f64 = 40.0;
/// The direction a framing camera looks from (from the model's front, right and above; glTF
/// and most OBJ files face +Z with +Y up).
const FRAMING_FROM: DVec3 = DVec3::new(0.45, 0.35, 1.0);
/// Polygons sampled for the automatic exposure.
const EXPOSURE_SAMPLES: usize = 20_000;
/// The fraction of lit samples whose illuminance stays at or below 1 after exposure.
const EXPOSURE_PERCENTILE: f64 = 0.9;

/// A light as the file defines it, in its photometric units (candela for point and spot lights,
/// lux for directional ones), placed in world space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct FileLight {
    /// Point, spot or directional, with its position and direction; intensity and attenuation
    /// are replaced by [`finish`].
    pub light: Light,
    /// Photometric intensity.
    pub intensity: f64,
}

/// The finished scene of an import.
pub(super) fn finish(
    reader: &Reader,
    imported: Imported,
    options: &ImportOptions,
) -> Result<Scene, ImportError> {
    let Imported {
        mut scene,
        camera,
        lights,
    } = imported;
    if scene.objects.is_empty() {
        return Err(reader.invalid("nothing to draw: the file has no triangles in its scene"));
    }
    let aspect_from_file = camera.as_ref().and_then(|c| c.1);
    let (width, height) = image_size(options, aspect_from_file);
    scene.image.width = width;
    scene.image.height = height;
    let (centre, radius) = bounding_sphere(&scene);
    match camera {
        Some((mut cam, _)) => {
            if !cam.far.is_finite() {
                cam.far = (cam.eye - centre).length() + 2.0 * radius;
                cam.far = cam.far.max(cam.near * 2.0);
            }
            scene.camera = cam;
        }
        None => scene.camera = framing_camera(centre, radius, scene.aspect()),
    }
    if lights.is_empty() {
        scene.lights = default_light_rig(&scene.camera);
        scene.ambient = white(DEFAULT_AMBIENT);
    } else {
        let k = exposure(&scene, &lights);
        let d0 = 0.01 * radius;
        scene.lights = lights.iter().map(|l| expose(l, k, d0)).collect();
        scene.ambient = white(FILE_LIGHTS_AMBIENT);
    }
    Ok(scene)
}

fn white(intensity: f64) -> Ambient {
    Ambient {
        color: DVec3::ONE,
        intensity,
    }
}

/// Width and height: the options', else from the file camera's aspect ratio with the other side,
/// else 640 × 480.
fn image_size(options: &ImportOptions, aspect: Option<f64>) -> (u32, u32) {
    let clamp = |v: f64| v.round().clamp(1.0, 16384.0) as u32;
    let aspect = aspect.filter(|a| a.is_finite() && *a > 0.0);
    match (options.width, options.height, aspect) {
        (Some(w), Some(h), _) => (w, h),
        (Some(w), None, Some(a)) => (w, clamp(f64::from(w) / a)),
        (None, Some(h), Some(a)) => (clamp(f64::from(h) * a), h),
        (None, None, Some(a)) => (clamp(480.0 * a), 480),
        (Some(w), None, None) => (w, clamp(f64::from(w) * 0.75)),
        (None, Some(h), None) => (clamp(f64::from(h) / 0.75), h),
        (None, None, None) => (640, 480),
    }
}

/// Calls `f` with every vertex of every object in world space (and its object's mesh).
fn for_each_mesh(scene: &Scene, mut f: impl FnMut(&Mesh, glam::DMat4)) {
    for object in &scene.objects {
        let m = object.transform.matrix();
        match &object.mesh {
            MeshSource::Shared(mesh) => f(&mesh.0, m),
            MeshSource::Builtin { shape, segments } => f(&Mesh::builtin(*shape, *segments), m),
            MeshSource::File(path) => {
                if let Ok(mesh) = super::load_file(path) {
                    f(&mesh, m);
                }
            }
        }
    }
}

/// Centre (of the world-space bounding box) and radius (the farthest vertex from it) of the
/// scene's objects; radius 1 around the origin for an empty or single-point scene.
fn bounding_sphere(scene: &Scene) -> (DVec3, f64) {
    let mut lo = DVec3::INFINITY;
    let mut hi = DVec3::NEG_INFINITY;
    for_each_mesh(scene, |mesh, m| {
        for p in &mesh.positions {
            let w = m.transform_point3(p.as_dvec3());
            lo = lo.min(w);
            hi = hi.max(w);
        }
    });
    if !(lo.is_finite() && hi.is_finite()) {
        return (DVec3::ZERO, 1.0);
    }
    let centre = (lo + hi) * 0.5;
    let mut r2: f64 = 0.0;
    for_each_mesh(scene, |mesh, m| {
        for p in &mesh.positions {
            r2 = r2.max((m.transform_point3(p.as_dvec3()) - centre).length_squared());
        }
    });
    let r = r2.sqrt();
    (centre, if r > 0.0 && r.is_finite() { r } else { 1.0 })
}

/// A camera looking at `centre` from [`FRAMING_FROM`], far enough that the sphere of `radius`
/// fits the narrower of the two fields of view with a 5 % margin.
fn framing_camera(centre: DVec3, radius: f64, aspect: f64) -> Camera {
    let half_v = (FRAMING_FOV_DEG / 2.0).to_radians();
    let half_h = (half_v.tan() * aspect).atan();
    let distance = 1.05 * radius / half_v.min(half_h).sin();
    let eye = centre + FRAMING_FROM.normalize() * distance;
    Camera {
        eye,
        target: centre,
        up: DVec3::Y,
        fov_y_deg: FRAMING_FOV_DEG,
        near: ((distance - radius) * 0.5).max(distance * 1e-4),
        far: distance + 2.0 * radius,
    }
}

/// Re-fits the camera of `scene` to its objects for the current image size, as an import does
/// when the file has no camera: use it after changing `scene.image` of an imported scene.
///
/// ```
/// let mut scene = shade::Scene::demo();
/// scene.image.width = 100;
/// scene.image.height = 400;
/// shade::import::frame_camera(&mut scene);
/// assert!((scene.camera.eye - scene.camera.target).length() > 5.0);
/// ```
pub fn frame_camera(scene: &mut Scene) {
    let (centre, radius) = bounding_sphere(scene);
    scene.camera = framing_camera(centre, radius, scene.aspect());
}

/// The brightest a white Lambertian surface (`k_a = k_d = 1`) gets under the default rig and
/// [`DEFAULT_AMBIENT`], at the best-lit normal: below 1, so that diffuse light never clips and
/// specular highlights have headroom (see "Exposure" in `docs/models.md`).
pub const RIG_WHITE_PEAK: f64 = 0.9;

/// The default light rig, fixed to `camera`: a key light from the upper left, a fill light from
/// the right and a back light from above behind the model, in the ratio 0.8 : 0.3 : 0.3, all
/// directional, so that their effect does not depend on the model's size. They are scaled
/// together so that a white surface peaks at [`RIG_WHITE_PEAK`] (key about 0.67). Used with
/// [`DEFAULT_AMBIENT`] when a file has no lights.
///
/// ```
/// let rig = shade::import::default_light_rig(&shade::scene::Camera::default());
/// assert_eq!(rig.len(), 3);
/// ```
#[must_use]
pub fn default_light_rig(camera: &Camera) -> Vec<Light> {
    let forward = (camera.target - camera.eye).normalize_or(DVec3::NEG_Z);
    let right = forward.cross(camera.up).normalize_or(DVec3::X);
    let up = right.cross(forward);
    // Directions towards each light in camera space: x right, y up, z towards the viewer.
    let basis = DMat3::from_cols(right, up, -forward);
    let rig = [
        (DVec3::new(-0.6, 0.7, 0.6), 0.8),
        (DVec3::new(0.8, 0.1, 0.5), 0.3),
        (DVec3::new(0.2, 0.8, -0.6), 0.3),
    ];
    let scale = (RIG_WHITE_PEAK - DEFAULT_AMBIENT) / diffuse_peak(&rig);
    rig.iter()
        .map(|&(towards, intensity)| {
            Light::directional(-(basis * towards.normalize())).intensity(intensity * scale)
        })
        .collect()
}

/// `max_N Σ_i w_i max(0, l_i·N)` over unit normals N for directional lights towards `l_i` with
/// weights `w_i`: the largest `|Σ_{i∈S} w_i l_i|` over the subsets S of the lights (on the region
/// of normals where exactly S is lit the sum is `(Σ_S w_i l_i)·N`; the best such N lights at
/// least S).
fn diffuse_peak(lights: &[(DVec3, f64)]) -> f64 {
    (1u32..1 << lights.len())
        .map(|subset| {
            lights
                .iter()
                .enumerate()
                .filter(|(i, _)| subset & (1 << i) != 0)
                .map(|(_, &(l, w))| l.normalize() * w)
                .sum::<DVec3>()
                .length()
        })
        .fold(0.0, f64::max)
}

/// Illuminance of one file light at `p` with normal `n`, both sides lit, in the file's units
/// (inverse square for positional lights, the spot cone as shade draws it).
fn illuminance(l: &FileLight, p: DVec3, n: DVec3) -> f64 {
    let luminance = |c: DVec3| 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z;
    let color = luminance(l.light.color);
    match l.light.kind {
        LightKind::Directional { direction } => l.intensity * color * n.dot(-direction).abs(),
        LightKind::Point { position, .. } => {
            let to = position - p;
            let d2 = to.length_squared().max(1e-12);
            l.intensity * color * n.dot(to / d2.sqrt()).abs() / d2
        }
        LightKind::Spot {
            position,
            direction,
            cone_deg,
            inner_cone_deg,
            ..
        } => {
            let to = position - p;
            let d2 = to.length_squared().max(1e-12);
            let l_dir = to / d2.sqrt();
            let s = crate::lighting::spot_factor(cone_deg, inner_cone_deg, (-l_dir).dot(direction));
            l.intensity * color * s * n.dot(l_dir).abs() / d2
        }
    }
}

/// The exposure `k` that maps the [`EXPOSURE_PERCENTILE`] of the lit polygons' illuminance (at
/// their centroids, up to [`EXPOSURE_SAMPLES`] of them) to 1; `1/π` if nothing is lit.
fn exposure(scene: &Scene, lights: &[FileLight]) -> f64 {
    let total: usize = scene
        .objects
        .iter()
        .map(|o| match &o.mesh {
            MeshSource::Shared(m) => m.0.polygon_count(),
            _ => 1,
        })
        .sum();
    let step = total.div_ceil(EXPOSURE_SAMPLES).max(1);
    let mut samples = Vec::new();
    let mut counter = 0usize;
    for_each_mesh(scene, |mesh, m| {
        let normal_matrix = crate::scene::cofactor_normal_matrix(DMat3::from_mat4(m));
        for polygon in mesh.polygons() {
            counter += 1;
            if !counter.is_multiple_of(step) {
                continue;
            }
            let Some(n) = crate::mesh::face_normal(&mesh.positions, polygon) else {
                continue;
            };
            let p = m.transform_point3(crate::mesh::polygon_centroid(&mesh.positions, polygon));
            let n = (normal_matrix * n).normalize_or_zero();
            let e: f64 = lights.iter().map(|l| illuminance(l, p, n)).sum();
            if e > 0.0 && e.is_finite() {
                samples.push(e);
            }
        }
    });
    if samples.is_empty() {
        return std::f64::consts::FRAC_1_PI;
    }
    samples.sort_by(f64::total_cmp);
    let at = ((samples.len() - 1) as f64 * EXPOSURE_PERCENTILE).round() as usize;
    1.0 / samples[at]
}

/// A file light in shade's terms at exposure `k`: `I_p = color · intensity · k` for directional
/// lights; for positional ones the inverse-square law written with shade's clamped attenuation,
/// `I_p = color · intensity · k / d0²` and `(c1, c2, c3) = (0, 0, 1/d0²)`, which equals
/// `intensity · k / d²` at every distance `d >= d0`.
fn expose(l: &FileLight, k: f64, d0: f64) -> Light {
    let d0 = if d0 > 0.0 && d0.is_finite() { d0 } else { 0.01 };
    let inverse_square = Attenuation {
        constant: 0.0,
        linear: 0.0,
        quadratic: 1.0 / (d0 * d0),
    };
    let positional = l.intensity * k / (d0 * d0);
    let light = l.light.shadowed(false);
    match light.kind {
        LightKind::Directional { .. } => light.intensity(l.intensity * k),
        _ => light.intensity(positional).attenuated_by(inverse_square),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exposed_point_light_follows_the_inverse_square_law() {
        let file = FileLight {
            light: Light::point(DVec3::ZERO).intensity(0.0),
            intensity: 40.0,
        };
        let (k, d0) = (0.25, 0.02);
        let light = expose(&file, k, d0);
        for d in [0.02, 0.1, 1.0, 7.0] {
            let shade =
                light.radiance().x * crate::lighting::attenuation_factor(light.attenuation(), d);
            let want = 40.0 * k / (d * d);
            assert!((shade - want).abs() < 1e-9 * want, "{d}: {shade} vs {want}");
        }
    }

    #[test]
    fn framing_fits_the_sphere_in_both_directions() {
        for aspect in [0.25, 1.0, 4.0] {
            let cam = framing_camera(DVec3::new(1.0, 2.0, 3.0), 2.0, aspect);
            let d = (cam.eye - cam.target).length();
            let half_v = 20f64.to_radians();
            let half_h = (half_v.tan() * aspect).atan();
            assert!(2.0 / d <= half_v.min(half_h).sin() + 1e-12);
            assert!(cam.near < d - 2.0 && cam.far > d + 2.0);
        }
    }

    #[test]
    fn image_size_follows_options_then_the_camera_aspect() {
        let o = |w, h| ImportOptions {
            width: w,
            height: h,
            ..ImportOptions::default()
        };
        assert_eq!(image_size(&o(None, None), None), (640, 480));
        assert_eq!(image_size(&o(None, None), Some(2.0)), (960, 480));
        assert_eq!(image_size(&o(Some(100), None), Some(2.0)), (100, 50));
        assert_eq!(image_size(&o(Some(100), Some(10)), Some(2.0)), (100, 10));
        assert_eq!(image_size(&o(None, Some(30)), None), (40, 30));
    }

    #[test]
    fn a_white_surface_peaks_below_one_under_the_rig() {
        let cam = Camera::default();
        let rig = default_light_rig(&cam);
        // Brute force over many normals: the peak is RIG_WHITE_PEAK, never more.
        let mut peak = 0.0f64;
        for i in 0..20_000 {
            let z = 1.0 - 2.0 * (f64::from(i) + 0.5) / 20_000.0;
            let phi = f64::from(i) * 2.399_963_229_728_653;
            let r = (1.0 - z * z).sqrt();
            let n = DVec3::new(r * phi.cos(), r * phi.sin(), z);
            let e: f64 = rig
                .iter()
                .map(|l| {
                    let LightKind::Directional { direction } = l.kind else {
                        panic!()
                    };
                    l.intensity * n.dot(-direction).max(0.0)
                })
                .sum();
            peak = peak.max(DEFAULT_AMBIENT + e);
        }
        assert!(peak <= RIG_WHITE_PEAK + 1e-12, "{peak}");
        assert!(peak > RIG_WHITE_PEAK - 1e-3, "{peak}");
    }

    #[test]
    fn the_rig_lights_what_the_camera_sees() {
        let cam = Camera::default();
        let rig = default_light_rig(&cam);
        // The key light comes from the viewer's side, upper left.
        let LightKind::Directional { direction } = rig[0].kind else {
            panic!()
        };
        assert!(
            direction.z < 0.0 && direction.y < 0.0 && direction.x > 0.0,
            "{direction}"
        );
    }
}
