//! The exact reference: a CPU renderer, in f64, of the analytic surfaces that shade's built-in
//! meshes approximate.
//!
//! Every built-in sphere, torus and plane of a scene is replaced by the true surface (the unit
//! sphere, the torus of radii [`TORUS_MAJOR_RADIUS`] and [`TORUS_MINOR_RADIUS`] around +y, the
//! 2×2 square in XZ; the cube, exact as a mesh, is cast as itself), placed by its object's transform. Through the centre of each pixel a ray is
//! cast with the scene's camera; at the nearest hit the exact normal of the true surface (turned to
//! face the eye, as the GPU lights both sides) is lit by [`shade_clamped`] with the scene's lights
//! (a light that casts shadows adds its term only where a shadow ray to it meets no true surface),
//! ambient light, the object's material and the scene's specular form. The result is a linear float
//! image ([`LinearImage`]) with a coverage mask.
//!
//! ```
//! use shade::report::reference_image;
//! use shade::scene::{BuiltinMesh, Light, MeshSource, Object, Scene};
//!
//! let mut scene = Scene::default();
//! (scene.image.width, scene.image.height) = (33, 33);
//! scene.lights.push(Light::directional(glam::DVec3::new(0.0, 0.0, -1.0)));
//! scene.objects.push(Object {
//!     mesh: MeshSource::Builtin { shape: BuiltinMesh::Sphere, segments: 8 },
//!     material: 0,
//!     transform: Default::default(),
//!     shading: None,
//! });
//! let image = reference_image(&scene)?;
//! // The centre pixel sees the sphere head on, lit head on: k_d · 1 + k_s · 1 = 0.8 + 0.2.
//! assert!((image.pixel(16, 16).x - 1.0).abs() < 1e-9);
//! assert!(!image.is_covered(0, 0));
//! # Ok::<(), shade::report::ReportError>(())
//! ```

use glam::{DMat3, DMat4, DVec3, DVec4};

use super::metrics::LinearImage;
use super::ReportError;
use crate::lighting::{shade_clamped, Model};
use crate::mesh::{TORUS_MAJOR_RADIUS, TORUS_MINOR_RADIUS};
use crate::scene::{BuiltinMesh, Light, LightKind, MeshSource, Object, Scene};

/// An analytic surface in its model space.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Surface {
    /// The unit sphere around the origin.
    Sphere,
    /// The torus around +y with radii [`TORUS_MAJOR_RADIUS`] and [`TORUS_MINOR_RADIUS`].
    Torus,
    /// The square |x| <= 1, |z| <= 1 at y = 0.
    Plane,
    /// The cube |x|, |y|, |z| <= 1 (the built-in cube is exact: this is its own surface).
    Cube,
}

impl Surface {
    /// The analytic surface a built-in mesh approximates; `None` for model files.
    #[must_use]
    pub fn of_mesh(mesh: &MeshSource) -> Option<Surface> {
        match mesh {
            MeshSource::Builtin {
                shape: BuiltinMesh::Sphere,
                ..
            } => Some(Surface::Sphere),
            MeshSource::Builtin {
                shape: BuiltinMesh::Torus,
                ..
            } => Some(Surface::Torus),
            MeshSource::Builtin {
                shape: BuiltinMesh::Plane,
                ..
            } => Some(Surface::Plane),
            MeshSource::Builtin {
                shape: BuiltinMesh::Cube,
                ..
            } => Some(Surface::Cube),
            _ => None,
        }
    }

    /// The nearest hit of the ray `o + t d` (model space, `d` unit) with `t > 0`: the ray
    /// parameter and the unit outward normal there.
    #[must_use]
    pub fn intersect(self, o: DVec3, d: DVec3) -> Option<(f64, DVec3)> {
        match self {
            Surface::Sphere => intersect_sphere(o, d, 1.0).map(|t| (t, (o + t * d).normalize())),
            Surface::Torus => intersect_torus(o, d),
            Surface::Plane => {
                if d.y.abs() < 1e-300 {
                    return None;
                }
                let t = -o.y / d.y;
                let p = o + t * d;
                (t > 0.0 && p.x.abs() <= 1.0 && p.z.abs() <= 1.0).then_some((t, DVec3::Y))
            }
            Surface::Cube => intersect_cube(o, d),
        }
    }
}

/// The nearest `t > 0` where the ray meets the cube |x|, |y|, |z| <= 1 from outside, with the
/// outward normal of the face it enters (slabs; a ray from inside sees no face).
fn intersect_cube(o: DVec3, d: DVec3) -> Option<(f64, DVec3)> {
    let mut near = (f64::NEG_INFINITY, DVec3::ZERO);
    let mut far = f64::INFINITY;
    for axis in 0..3 {
        let (oa, da) = (o[axis], d[axis]);
        if da.abs() < 1e-300 {
            if oa.abs() > 1.0 {
                return None;
            }
            continue;
        }
        let (t0, t1) = ((-1.0 - oa) / da, (1.0 - oa) / da);
        let (enter, leave) = (t0.min(t1), t0.max(t1));
        if enter > near.0 {
            near = (enter, DVec3::AXES[axis] * -da.signum());
        }
        far = far.min(leave);
    }
    (near.0 <= far && near.0 > 0.0).then_some(near)
}

/// The nearest `t > 0` where the ray meets the sphere of `radius` around the origin.
fn intersect_sphere(o: DVec3, d: DVec3, radius: f64) -> Option<f64> {
    // |o + t d|² = r²  with |d| = 1:  t² + 2 b t + c = 0.
    let b = o.dot(d);
    let c = o.length_squared() - radius * radius;
    let disc = b * b - c;
    if disc < 0.0 {
        return None;
    }
    let root = disc.sqrt();
    // The numerically stable pair of roots.
    let q = -b - root.copysign(b);
    let (t0, t1) = if q == 0.0 {
        (0.0, 0.0)
    } else {
        let (a, b) = (q, c / q);
        (a.min(b), a.max(b))
    };
    if t0 > 0.0 {
        Some(t0)
    } else if t1 > 0.0 {
        Some(t1)
    } else {
        None
    }
}

/// The exact signed distance to the torus.
fn torus_distance(p: DVec3) -> f64 {
    let major = f64::from(TORUS_MAJOR_RADIUS);
    let minor = f64::from(TORUS_MINOR_RADIUS);
    let ring = DVec3::new(p.x, 0.0, p.z).length() - major;
    (ring * ring + p.y * p.y).sqrt() - minor
}

/// The unit outward normal of the torus at (or near) `p`: away from the nearest point of the
/// tube's centre circle.
fn torus_normal(p: DVec3) -> DVec3 {
    let major = f64::from(TORUS_MAJOR_RADIUS);
    let radial = DVec3::new(p.x, 0.0, p.z);
    let centre = radial.try_normalize().unwrap_or(DVec3::X) * major;
    (p - centre).normalize()
}

/// Sphere tracing with the exact distance (it never steps through the surface), from where the
/// ray enters the torus' bounding sphere, then a few Newton steps on the distance along the ray.
fn intersect_torus(o: DVec3, d: DVec3) -> Option<(f64, DVec3)> {
    const HIT: f64 = 1e-10;
    const STEPS: usize = 4000;
    let bound = f64::from(TORUS_MAJOR_RADIUS + TORUS_MINOR_RADIUS) + 1e-6;
    let b = o.dot(d);
    let disc = b * b - (o.length_squared() - bound * bound);
    if disc < 0.0 {
        return None;
    }
    let (mut t, t_exit) = ((-b - disc.sqrt()).max(0.0), -b + disc.sqrt());
    for _ in 0..STEPS {
        let dist = torus_distance(o + t * d);
        if dist < HIT {
            for _ in 0..3 {
                let p = o + t * d;
                let slope = torus_normal(p).dot(d);
                if slope.abs() < 1e-3 {
                    break;
                }
                t -= torus_distance(p) / slope;
            }
            let p = o + t * d;
            return Some((t, torus_normal(p)));
        }
        t += dist;
        if t > t_exit {
            return None;
        }
    }
    None
}

/// One object as the renderer sees it: its surface and the maps between model and world space.
#[derive(Debug, Clone, Copy)]
struct Placed {
    surface: Surface,
    to_model: DMat4,
    to_world: DMat4,
    normal_matrix: DMat3,
    material: usize,
}

impl Placed {
    fn new(object: &Object, index: usize) -> Result<Placed, ReportError> {
        let surface = Surface::of_mesh(&object.mesh).ok_or_else(|| ReportError::Unsupported {
            message: format!(
                "object {index} is not a built-in mesh ({:?}): it has no \
                 analytic surface",
                object.mesh
            ),
        })?;
        let to_world = object.transform.matrix();
        if to_world.determinant().abs() < 1e-300 {
            return Err(ReportError::Unsupported {
                message: format!("object {index} has a singular transform"),
            });
        }
        Ok(Placed {
            surface,
            to_model: to_world.inverse(),
            to_world,
            normal_matrix: object.transform.normal_matrix(),
            material: object.material,
        })
    }

    /// The nearest hit of the world ray `eye + s dir`: world distance `s`, world point and unit
    /// world normal.
    fn hit(&self, eye: DVec3, dir: DVec3) -> Option<(f64, DVec3, DVec3)> {
        let o = self.to_model.transform_point3(eye);
        let d_model = self.to_model.transform_vector3(dir);
        let scale = d_model.length();
        let (t, n_model) = self.surface.intersect(o, d_model / scale)?;
        let p = self.to_world.transform_point3(o + t * d_model / scale);
        let n = (self.normal_matrix * n_model).normalize();
        Some(((p - eye).length(), p, n))
    }
}

/// World-space unit directions of the rays through the pixel centres, row by row from the top:
/// the same rays as [`Camera::pixel_ray`](crate::scene::Camera::pixel_ray), with the matrix
/// inverted once.
#[must_use]
pub fn pixel_rays(scene: &Scene) -> Vec<DVec3> {
    let (w, h) = (scene.image.width, scene.image.height);
    let inv = scene.camera.view_projection(scene.aspect()).inverse();
    let mut rays = Vec::with_capacity(w as usize * h as usize);
    for py in 0..h {
        let ndc_y = 1.0 - 2.0 * (f64::from(py) + 0.5) / f64::from(h);
        for px in 0..w {
            let ndc_x = 2.0 * (f64::from(px) + 0.5) / f64::from(w) - 1.0;
            let far = inv * DVec4::new(ndc_x, ndc_y, 0.5, 1.0);
            rays.push((far.truncate() / far.w).normalize());
        }
    }
    rays
}

/// The exact image of `scene` with its meshes replaced by their analytic surfaces (see the
/// module documentation), computed on up to `threads` threads.
///
/// # Errors
/// [`ReportError::Unsupported`] if an object is not a built-in mesh (a model file), or its
/// transform is singular; [`ReportError::InvalidScene`] if it names a missing material.
pub fn reference_image_threads(scene: &Scene, threads: usize) -> Result<LinearImage, ReportError> {
    let placed = scene
        .objects
        .iter()
        .enumerate()
        .map(|(i, o)| {
            if o.material >= scene.materials.len() {
                return Err(ReportError::InvalidScene {
                    message: format!("object {i} uses missing material {}", o.material),
                });
            }
            Placed::new(o, i)
        })
        .collect::<Result<Vec<_>, _>>()?;
    let (w, h) = (scene.image.width as usize, scene.image.height as usize);
    let rays = pixel_rays(scene);
    let mut image = LinearImage::new(w as u32, h as u32, scene.image.background);
    let mut facing = vec![0.0; w * h];
    let chunk_len = h.div_ceil(threads.max(1)).max(1) * w;
    std::thread::scope(|s| {
        for (chunk, ((pixels, covered), facing)) in image
            .pixels
            .chunks_mut(chunk_len)
            .zip(image.covered.chunks_mut(chunk_len))
            .zip(facing.chunks_mut(chunk_len))
            .enumerate()
        {
            let (rays, placed) = (&rays, &placed);
            s.spawn(move || {
                let start = chunk * chunk_len;
                for (i, px) in pixels.iter_mut().enumerate() {
                    if let Some((c, n_dot_v)) = shade_ray(scene, placed, rays[start + i]) {
                        *px = c;
                        covered[i] = true;
                        facing[i] = n_dot_v;
                    }
                }
            });
        }
    });
    image.facing = Some(facing);
    Ok(image)
}

/// The exact image of `scene` with its built-in meshes replaced by the analytic surfaces they
/// approximate (unit sphere, torus, square, cube), ray cast in f64 with the same camera, lights
/// and equation ([`crate::lighting`]), on as many threads as the machine has cores. The result
/// is linear, with a coverage mask and each pixel's exact `N·V`.
///
/// # Errors
/// [`ReportError::Unsupported`] if an object is not a built-in mesh (a model file), or its
/// transform is singular; [`ReportError::InvalidScene`] if it names a missing material.
pub fn reference_image(scene: &Scene) -> Result<LinearImage, ReportError> {
    let threads = std::thread::available_parallelism().map_or(1, std::num::NonZero::get);
    reference_image_threads(scene, threads)
}

/// The clamped colour seen along `dir` from the eye and `N·V` there, or `None` where no surface
/// is hit.
fn shade_ray(scene: &Scene, placed: &[Placed], dir: DVec3) -> Option<(DVec3, f64)> {
    let eye = scene.camera.eye;
    let (_, p, mut n, material) = placed
        .iter()
        .filter_map(|o| o.hit(eye, dir).map(|(s, p, n)| (s, p, n, o.material)))
        .min_by(|a, b| a.0.total_cmp(&b.0))?;
    // Both sides are lit: the side the eye sees.
    if n.dot(eye - p) < 0.0 {
        n = -n;
    }
    // Each light that casts shadows adds its term only if a shadow ray to it meets no true
    // surface.
    let seen: Vec<Light> = scene
        .lights
        .iter()
        .filter(|l| !blocked(placed, l, p))
        .copied()
        .collect();
    let color = shade_clamped(
        &Model::of(scene, &scene.materials[material].1).with_lights(&seen),
        p,
        n,
        eye,
    );
    Some((color, n.dot(-dir)))
}

/// Whether a true surface lies between `p` and `light` (never for a light without shadows).
/// The ray starts a hair off `p` (1e-9 of the distance to the light, or of `|p|` for a
/// directional light; at least 1e-9), so that the surface `p` lies on is not hit at the start but
/// is where it curves back (the torus shadows itself).
fn blocked(placed: &[Placed], light: &Light, p: DVec3) -> bool {
    if !light.casts_shadows() {
        return false;
    }
    let (dir, reach) = match light.kind {
        LightKind::Directional { direction, .. } => (-direction.normalize(), f64::INFINITY),
        LightKind::Point { position, .. } | LightKind::Spot { position, .. } => {
            let to = position - p;
            let d = to.length();
            if d < crate::lighting::MIN_LIGHT_DISTANCE {
                return false;
            }
            (to / d, d)
        }
    };
    // A directional light's reach is infinite: its hair is relative to the point's own size.
    // (It once was 1e-9 of 1e9, a whole unit: rays grazing a unit sphere started past it.)
    let scale = if reach.is_finite() { reach } else { p.length() };
    let start = (1e-9 * scale).max(1e-9);
    let origin = p + dir * start;
    placed.iter().any(|o| {
        o.hit(origin, dir)
            .is_some_and(|(s, _, _)| s > 0.0 && s < reach - 2.0 * start)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cube_rays_enter_the_face_they_meet() {
        let hit = |o: DVec3, d: DVec3| Surface::Cube.intersect(o, d.normalize());
        assert_eq!(
            hit(DVec3::new(0.2, 0.3, 5.0), -DVec3::Z),
            Some((4.0, DVec3::Z))
        );
        assert_eq!(
            hit(DVec3::new(-3.0, 0.5, 0.0), DVec3::X),
            Some((2.0, -DVec3::X))
        );
        let (t, n) = hit(DVec3::new(0.0, 4.0, 0.9), DVec3::new(0.0, -1.0, 0.0)).unwrap();
        assert!((t - 3.0).abs() < 1e-12 && n == DVec3::Y);
        // Past an edge, parallel outside a slab, and from inside: no hit.
        assert_eq!(hit(DVec3::new(1.5, 0.0, 5.0), -DVec3::Z), None);
        assert_eq!(hit(DVec3::new(0.0, 2.0, 5.0), -DVec3::Z), None);
        assert_eq!(hit(DVec3::ZERO, DVec3::X), None);
        // Behind the ray's origin.
        assert_eq!(hit(DVec3::new(0.0, 0.0, 5.0), DVec3::Z), None);
    }

    #[test]
    fn rays_match_the_cameras_pixel_rays() {
        let mut scene = Scene::default();
        (scene.image.width, scene.image.height) = (7, 5);
        scene.camera.eye = DVec3::new(1.0, 2.0, 6.0);
        let rays = pixel_rays(&scene);
        for (py, px) in [(0, 0), (4, 6), (2, 3)] {
            let (_, d) = scene.camera.pixel_ray(px, py, 7, 5);
            assert!((rays[(py * 7 + px) as usize] - d).length() < 1e-12);
        }
    }

    #[test]
    fn torus_hits_lie_on_the_torus_with_the_true_normal() {
        let o = DVec3::new(0.3, 2.0, 3.0);
        for target in [DVec3::new(1.0, 0.0, 0.0), DVec3::new(0.0, 0.3, 1.1)] {
            let d = (target - o).normalize();
            let (t, n) = Surface::Torus.intersect(o, d).expect("hit");
            let p = o + t * d;
            assert!(torus_distance(p).abs() < 1e-9, "{p}");
            assert!((n - torus_normal(p)).length() < 1e-12);
            // No nearer hit: march finely from the eye.
            let steps = 20_000;
            assert!((0..steps)
                .all(|i| torus_distance(o + d * (t * f64::from(i) / f64::from(steps))) > -1e-9));
        }
        // Through the hole, straight down the axis: a miss.
        assert!(Surface::Torus
            .intersect(DVec3::new(0.0, 3.0, 0.0), DVec3::NEG_Y)
            .is_none());
    }

    #[test]
    fn sphere_hit_from_outside_and_inside() {
        let (t, n) = Surface::Sphere
            .intersect(DVec3::new(0.0, 0.0, 5.0), DVec3::NEG_Z)
            .unwrap();
        assert!((t - 4.0).abs() < 1e-12 && (n - DVec3::Z).length() < 1e-12);
        let (t, _) = Surface::Sphere.intersect(DVec3::ZERO, DVec3::X).unwrap();
        assert!((t - 1.0).abs() < 1e-12);
    }

    #[test]
    fn a_directional_shadow_ray_meets_a_caster_within_a_unit_of_its_start() {
        // Under the unit sphere, the ray up from (0.9, -0.5, 0) crosses it for t in
        // [0.064, 0.936]: a ray started a whole unit off the point (as it once was) misses it.
        let sphere = Placed::new(&Object::new(MeshSource::sphere(8)), 0).unwrap();
        let light = Light::directional(-DVec3::Y).shadowed(true);
        assert!(blocked(&[sphere], &light, DVec3::new(0.9, -0.5, 0.0)));
        assert!(!blocked(&[sphere], &light, DVec3::new(1.01, -0.5, 0.0)));
        assert!(!blocked(
            &[sphere],
            &light.shadowed(false),
            DVec3::new(0.9, -0.5, 0.0)
        ));
    }

    #[test]
    fn shadows_of_a_sphere_and_a_torus_over_the_square_are_exact() {
        use crate::scene::{Light, MeshSource, Object};
        // Looking down at the square (scaled 4) with a sphere or a torus (scaled 0.5) 5 above it,
        // the light travelling along (-0.3, -1, 0): the shadow's centre falls at (-1.5, 0, 0).
        // Under the sphere it is dark (ambient only); the torus's hole lets the light through
        // there, its tube's shadow is a ring around it.
        let light = Light::directional(DVec3::new(-0.3, -1.0, 0.0));
        for (caster, centre_lit) in [
            (MeshSource::sphere(32), false),
            (MeshSource::torus(32), true),
        ] {
            let mut scene = Scene::default();
            (scene.image.width, scene.image.height) = (81, 81);
            scene.camera.eye = DVec3::new(0.0, 10.0, 0.0);
            scene.camera.target = DVec3::ZERO;
            scene.camera.up = DVec3::new(0.0, 0.0, -1.0);
            scene.ambient.intensity = 0.25;
            scene.lights = vec![light.shadowed(true)];
            scene.objects = vec![
                Object::new(MeshSource::plane()).scale(4.0),
                Object::new(caster)
                    .scale(0.5)
                    .translate(DVec3::new(0.0, 5.0, 0.0)),
            ];
            let shadowed = reference_image(&scene).unwrap();
            let mut open = scene.clone();
            open.lights = vec![light];
            let lit = reference_image(&open).unwrap();
            let ambient = 0.25 * scene.materials[0].1.ka.x;
            // The pixel whose ray meets the plane nearest a point.
            let at = |x: f64, z: f64| {
                let rays = pixel_rays(&scene);
                let best = (0..rays.len())
                    .min_by(|&i, &j| {
                        let hit = |k: usize| {
                            let d = rays[k];
                            let p = scene.camera.eye + d * (-scene.camera.eye.y / d.y);
                            p.distance(DVec3::new(x, 0.0, z))
                        };
                        hit(i).total_cmp(&hit(j))
                    })
                    .unwrap();
                ((best % 81) as u32, (best / 81) as u32)
            };
            let (cx, cy) = at(-1.5, 0.0);
            let (centre, centre_open) = (shadowed.pixel(cx, cy).x, lit.pixel(cx, cy).x);
            if centre_lit {
                assert_eq!(
                    centre, centre_open,
                    "the torus's hole lets the light through"
                );
                let (tx, ty) = at(-1.5, 0.5);
                assert!(
                    (shadowed.pixel(tx, ty).x - ambient).abs() < 1e-12,
                    "the tube's shadow"
                );
            } else {
                assert!(
                    (centre - ambient).abs() < 1e-12,
                    "under the sphere: {centre}"
                );
                assert!(centre_open > ambient + 0.1);
            }
            // Far from the shadow the light is never blocked.
            let (fx, fy) = at(1.5, 1.5);
            assert_eq!(shadowed.pixel(fx, fy), lit.pixel(fx, fy));
        }
    }
}
