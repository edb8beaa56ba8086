#![allow(dead_code)]
//! The shadow probe: a camera looking down at a large plane with a sphere above it, each pixel
//! compared with the f64 reference with ray-traced visibility. A pixel is "interior" when every
//! pixel within `radius` of it sees the plane and has the same visibility of every light (here
//! a pixel is at least 3 map texels wide at 1024², so 2 pixels is more than 2 texels); the rest
//! of the visible plane is "edge".

use std::fmt;

use glam::DVec3;
use shade::lighting::shade_visible;
use shade::scene::{Ambient, Encoding, Light, MeshSource, Object, Scene, ShadingMode};

/// The plane's half side.
const HALF: f64 = 30.0;

/// A 160×120 linear image of the plane y = 0 seen from above, a unit sphere over it.
pub fn shadow_scene(lights: Vec<Light>, mode: ShadingMode) -> Scene {
    let mut scene = Scene::default();
    scene.image.width = 160;
    scene.image.height = 120;
    scene.image.encoding = Encoding::Linear;
    scene.camera.eye = DVec3::new(0.0, 8.0, 0.0);
    scene.camera.target = DVec3::ZERO;
    scene.camera.up = DVec3::new(0.0, 0.0, -1.0);
    scene.camera.fov_y_deg = 60.0;
    scene.shading.mode = mode;
    scene.ambient = Ambient {
        color: DVec3::ONE,
        intensity: 0.2,
    };
    scene.lights = lights;
    // k_s = 0: the plane's diffuse term is then what Gouraud and flat interpolate too.
    scene.materials = vec![(
        "probe".into(),
        shade::scene::Material {
            ka: DVec3::splat(0.5),
            kd: DVec3::splat(0.8),
            ks: DVec3::ZERO,
            n: 1.0,
            ..shade::scene::Material::default()
        },
    )];
    scene.objects = vec![
        Object::new(MeshSource::plane()).scale(HALF),
        Object::new(MeshSource::sphere(48)).translate(DVec3::new(0.0, 1.5, 0.0)),
    ];
    scene
}

fn plane_point(scene: &Scene, x: u32, y: u32) -> DVec3 {
    let (o, d) = scene
        .camera
        .pixel_ray(x, y, scene.image.width, scene.image.height);
    o + d * (-o.y / d.y)
}

/// Each pixel's visibility of each light, `None` where something hides the plane from the eye.
pub fn visibility_reference(scene: &Scene) -> Vec<Option<Vec<f64>>> {
    let occluders = shade::import::occluders(scene).expect("built-in meshes");
    let (w, h) = (scene.image.width, scene.image.height);
    (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .map(|(x, y)| {
            let p = plane_point(scene, x, y);
            if p.x.abs() > HALF || p.z.abs() > HALF || occluders.blocked(scene.camera.eye, p) {
                return None;
            }
            Some(
                scene
                    .lights
                    .iter()
                    .map(|l| occluders.visibility(l, p))
                    .collect(),
            )
        })
        .collect()
}

/// What a comparison found.
#[derive(Debug, Default)]
pub struct Verdict {
    /// Interior pixels, and those of them over the tolerance; the largest difference (1/255).
    pub interior: usize,
    pub interior_over: usize,
    pub interior_max: f64,
    /// Interior pixels in some light's shadow.
    pub shadowed: usize,
    /// Edge pixels, and those of them over the tolerance (wrongly shadowed or lit).
    pub edge: usize,
    pub edge_wrong: usize,
    /// The longest run of wrongly lit, reference-dark pixels starting next to a hidden pixel
    /// (a gap between a caster's foot and its shadow).
    pub contact_gap_px: usize,
}

impl Verdict {
    /// The share of edge pixels over the tolerance.
    pub fn edge_wrong_share(&self) -> f64 {
        self.edge_wrong as f64 / self.edge.max(1) as f64
    }
}

impl fmt::Display for Verdict {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "interior {} ({} shadowed), over {} (max {:.2}/255); edge {}, wrong {} ({:.1} %); contact gap {} px",
            self.interior,
            self.shadowed,
            self.interior_over,
            self.interior_max,
            self.edge,
            self.edge_wrong,
            100.0 * self.edge_wrong_share(),
            self.contact_gap_px
        )
    }
}

/// Compares a Phong render of a [`shadow_scene`] with the reference, interior radius 2 pixels.
pub fn compare(scene: &Scene, image: &image::RgbaImage, tolerance: f64) -> Verdict {
    compare_within(scene, image, tolerance, 2)
}

/// [`compare`] for flat and Gouraud, which evaluate visibility per polygon or vertex: the
/// interior must keep a whole tessellation cell (of 256 segments: 3 pixels) from any edge.
pub fn compare_mode(scene: &Scene, image: &image::RgbaImage, tolerance: f64) -> Verdict {
    compare_within(scene, image, tolerance, 4)
}

/// [`compare`] with interior pixels `radius` pixels from any edge.
pub fn compare_within(
    scene: &Scene,
    image: &image::RgbaImage,
    tolerance: f64,
    radius: i32,
) -> Verdict {
    let vis = visibility_reference(scene);
    let occluders = shade::import::occluders(scene).expect("built-in meshes");
    let (w, h) = (scene.image.width as i32, scene.image.height as i32);
    let m = &scene.materials[scene.objects[0].material].1;
    let at = |x: i32, y: i32| -> Option<&Vec<f64>> {
        if x < 0 || y < 0 || x >= w || y >= h {
            return None;
        }
        vis[(y * w + x) as usize].as_ref()
    };
    let delta_at = |x: i32, y: i32| -> f64 {
        let p = plane_point(scene, x as u32, y as u32);
        let r = shade_visible(
            &occluders,
            &shade::lighting::Model {
                ambient: &scene.ambient,
                lights: &scene.lights,
                material: m,
                form: scene.shading.specular,
            },
            p,
            DVec3::Y,
            scene.camera.eye,
        )
        .clamp(DVec3::ZERO, DVec3::ONE);
        let px = image.get_pixel(x as u32, y as u32);
        (0..3)
            .map(|i| (f64::from(px[i]) - r[i] * 255.0).abs())
            .fold(0.0, f64::max)
    };
    let mut v = Verdict::default();
    let mut wrong = vec![false; (w * h) as usize];
    for y in 0..h {
        for x in 0..w {
            let Some(here) = at(x, y) else { continue };
            let interior = (-radius..=radius).all(|dy| {
                (-radius..=radius).all(|dx| at(x + dx, y + dy).is_some_and(|o| o == here))
            });
            let d = delta_at(x, y);
            wrong[(y * w + x) as usize] = d > tolerance;
            if interior {
                v.interior += 1;
                v.interior_max = v.interior_max.max(d);
                v.interior_over += usize::from(d > tolerance);
                v.shadowed += usize::from(here.contains(&0.0));
            } else {
                v.edge += 1;
                v.edge_wrong += usize::from(d > tolerance);
            }
        }
    }
    // Runs of wrong, reference-dark pixels from a hidden pixel, along rows and columns.
    let dark = |x: i32, y: i32| at(x, y).is_some_and(|s| s.iter().all(|&s| s == 0.0));
    for y in 0..h {
        for x in 0..w {
            if at(x, y).is_some() {
                continue;
            }
            for (dx, dy) in [(1, 0), (-1, 0), (0, 1), (0, -1)] {
                let mut run = 0;
                let (mut cx, mut cy) = (x + dx, y + dy);
                while dark(cx, cy) && wrong[(cy * w + cx) as usize] {
                    run += 1;
                    cx += dx;
                    cy += dy;
                }
                v.contact_gap_px = v.contact_gap_px.max(run);
            }
        }
    }
    v
}

/// Renders `scene` to every float target the device has and checks every pixel is finite and
/// in [0, 1] (an 8-bit target would hide a NaN).
pub fn assert_finite(name: &str, scene: &Scene) {
    let gpu = crate::common::gpu();
    for target in shade::gpu::FloatTarget::supported(&gpu.device) {
        let renderer = shade::Renderer::new(&gpu.device, target.options());
        let image = shade::gpu::ImageRenderer::new(&gpu.device, &gpu.queue, renderer)
            .render_f32(&gpu.device, &gpu.queue, scene)
            .unwrap_or_else(|e| panic!("{name} {}: {e}", target.name()));
        for p in image.pixels() {
            for c in &p.0[..3] {
                assert!(
                    c.is_finite() && (0.0..=1.0).contains(c),
                    "{name} {}: pixel value {c}",
                    target.name()
                );
            }
        }
    }
}

/// A shadowed spot light from the side, its cone over the sphere and the plane.
pub fn spot() -> Light {
    Light::spot(
        DVec3::new(4.0, 5.0, 2.0),
        DVec3::new(-0.8, -1.0, -0.4),
        45.0,
    )
    .shadowed(true)
}

/// A shadowed point light beside the sphere.
pub fn point() -> Light {
    Light::point(DVec3::new(3.5, 4.5, 1.5)).shadowed(true)
}

/// A shadowed directional light, 60° from the plane's normal.
pub fn directional() -> Light {
    Light::directional(DVec3::new(-1.6, -1.0, -0.7)).shadowed(true)
}

/// Lights 85° from the plane's normal (not shadowed: the tests turn that on), bright enough to
/// light it visibly.
pub fn grazing_lights() -> [(&'static str, Light); 3] {
    let (s, c) = (85f64.to_radians().sin(), 85f64.to_radians().cos());
    [
        (
            "spot",
            Light::spot(
                DVec3::new(-20.0 * s, 20.0 * c, 0.0),
                DVec3::new(s, -c, 0.0),
                10.0,
            ),
        ),
        ("point", Light::point(DVec3::new(-20.0 * s, 20.0 * c, 0.0))),
        ("directional", Light::directional(DVec3::new(s, -c, 0.0))),
    ]
    .map(|(k, l)| (k, l.intensity(8.0)))
}
