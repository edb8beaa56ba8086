//! Where each shadow map looks: the light's view and projection, in f64, for every light that
//! casts shadows (`docs/shadows.md`).
//!
//! - A spotlight of cone up to [`MAX_SINGLE_MAP_CONE_DEG`]: one perspective map over the cone.
//! - A point light, or a wider spot: a cube of six 90° maps (faces +x, −x, +y, −y, +z, −z),
//!   each widened by the filter's reach so taps near a face's edge stay on it.
//! - A directional light: an orthographic map fitted to the part of the scene's bounds the
//!   camera sees (its frustum out to the far plane, [`ShadowSettings::distance`] or the
//!   bounds, whichever is nearer), deep enough to hold every caster along the light.
//!
//! Perspective maps use an infinite reversed projection (depth = near / distance along the
//! axis), orthographic ones a reversed depth over the bounds: 1 nearest the light. Matrices are
//! built in world space and made camera-relative (the eye subtracted) in f64 before the one
//! conversion to f32.

use glam::{DMat4, DVec3};

use super::uniforms::ShadowViewRaw;
use crate::scene::{Camera, Light, LightKind, ShadowSettings};

/// The widest spotlight cone given one perspective map; wider cones get a cube.
pub const MAX_SINGLE_MAP_CONE_DEG: f64 = 60.0;

/// An axis-aligned box in world space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Bounds {
    pub min: DVec3,
    pub max: DVec3,
}

impl Bounds {
    pub(crate) const EMPTY: Self = Self {
        min: DVec3::splat(f64::INFINITY),
        max: DVec3::splat(f64::NEG_INFINITY),
    };

    #[cfg(test)]
    pub(crate) fn with_sphere(self, center: DVec3, radius: f64) -> Self {
        Self {
            min: self.min.min(center - radius),
            max: self.max.max(center + radius),
        }
    }

    /// The world box of the model-space box `center ± half` placed by `model`.
    pub(crate) fn with_box(self, model: DMat4, center: DVec3, half: DVec3) -> Self {
        let b = Bounds {
            min: center - half,
            max: center + half,
        };
        b.corners().iter().fold(self, |acc, &c| {
            let w = model.transform_point3(c);
            Bounds {
                min: acc.min.min(w),
                max: acc.max.max(w),
            }
        })
    }

    /// Its six faces as inward planes (n, d): inside where `n·p + d >= 0`.
    fn planes(&self) -> [(DVec3, f64); 6] {
        [
            (DVec3::X, -self.min.x),
            (DVec3::NEG_X, self.max.x),
            (DVec3::Y, -self.min.y),
            (DVec3::NEG_Y, self.max.y),
            (DVec3::Z, -self.min.z),
            (DVec3::NEG_Z, self.max.z),
        ]
    }

    /// What f32 rounding moves a vertex of the box by, camera-relative to `eye`: `ulps` units
    /// in the last place of its largest coordinate.
    pub(crate) fn f32_slack(&self, eye: DVec3, ulps: f64) -> f64 {
        if self.is_empty() {
            return 0.0;
        }
        let far = (self.min - eye)
            .abs()
            .max((self.max - eye).abs())
            .max_element();
        far * ulps * f64::from(f32::EPSILON) / 2.0
    }

    fn is_empty(&self) -> bool {
        !(self.min.cmple(self.max).all())
    }

    fn corners(&self) -> [DVec3; 8] {
        std::array::from_fn(|i| {
            DVec3::new(
                if i & 1 == 0 { self.min.x } else { self.max.x },
                if i & 2 == 0 { self.min.y } else { self.max.y },
                if i & 4 == 0 { self.min.z } else { self.max.z },
            )
        })
    }

    /// The largest distance from `p` to the box.
    fn farthest_from(&self, p: DVec3) -> f64 {
        self.corners()
            .iter()
            .map(|c| c.distance(p))
            .fold(0.0, f64::max)
    }
}

/// A map's view: world → light clip, and the texel-size terms of [`ShadowViewRaw::texel`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct View {
    pub world_to_clip: DMat4,
    /// A texel's world size is `texel_base + texel_per_depth · clip.w`.
    pub texel_base: f64,
    pub texel_per_depth: f64,
}

impl View {
    /// The uniform, made camera-relative for `eye`; the normal offset is `offset_texels`
    /// texels plus `slack` world units (the f32 rounding of the scene's coordinates). `cube`:
    /// the light's six faces start at layer `first_layer` (else its one map is that layer).
    pub(crate) fn raw(
        &self,
        eye: DVec3,
        (offset_texels, slack): (f64, f64),
        resolution: u32,
        (cube, first_layer): (Option<Cube>, usize),
    ) -> ShadowViewRaw {
        let relative = self.world_to_clip * DMat4::from_translation(eye);
        ShadowViewRaw {
            view_proj: relative.as_mat4().to_cols_array_2d(),
            texel: [
                (self.texel_base + slack / offset_texels) as f32,
                self.texel_per_depth as f32,
                offset_texels as f32,
                1.0 / resolution as f32,
            ],
            cube: match cube {
                Some(c) => [
                    c.inv_tan_half as f32,
                    c.near as f32,
                    first_layer as f32,
                    1.0,
                ],
                None => [0.0, 0.0, first_layer as f32, 0.0],
            },
        }
    }
}

/// A cube's projection, the same for its six faces (shaders/mesh.wgsl `visibility` projects
/// onto the face itself: `ndc = (p·R, p·U) · inv_tan_half / ma`, depth `near / ma`, with `ma`
/// the distance along the face's axis).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Cube {
    pub inv_tan_half: f64,
    pub near: f64,
}

/// The views of `light` (none for a light that casts no shadows), for maps of `resolution`
/// texels a side sampled with `settings`' filter, in a scene whose casters lie in `bounds`.
pub(crate) fn light_views(
    light: &Light,
    settings: &ShadowSettings,
    resolution: u32,
    bounds: Bounds,
    camera: &Camera,
    aspect: f64,
) -> (Vec<View>, Option<Cube>) {
    if !light.casts_shadows() || bounds.is_empty() {
        return (Vec::new(), None);
    }
    // Taps reach this many texels past the centre; the map keeps a texel more of margin.
    let margin = f64::from(settings.filter.kernel() / 2 + 1);
    let widen = |tan_half: f64| {
        let res = f64::from(resolution);
        if res > 2.0 * margin + 1.0 {
            tan_half * res / (res - 2.0 * margin)
        } else {
            tan_half * 2.0
        }
    };
    match light.kind {
        LightKind::Spot {
            position,
            direction,
            cone_deg,
            ..
        } if cone_deg <= MAX_SINGLE_MAP_CONE_DEG => {
            let tan_half = widen(cone_deg.max(0.5).to_radians().tan());
            let view = perspective(
                position,
                direction.normalize(),
                tan_half,
                bounds,
                resolution,
            );
            (vec![view], None)
        }
        LightKind::Spot { position, .. } | LightKind::Point { position, .. } => {
            let tan_half = widen(1.0);
            let cube = Cube {
                inv_tan_half: 1.0 / tan_half,
                near: near_of(position, bounds),
            };
            let faces = CUBE_FACES
                .iter()
                .map(|&axis| perspective(position, axis, tan_half, bounds, resolution))
                .collect();
            (faces, Some(cube))
        }
        LightKind::Directional { direction, .. } => (
            vec![orthographic(
                direction.normalize(),
                settings,
                resolution,
                bounds,
                camera,
                aspect,
                margin,
            )],
            None,
        ),
    }
}

/// The light's [`LightRaw::shadow`](super::uniforms::LightRaw::shadow) code: 1 + the index of
/// its entry in the lit shaders' views, 0 for none.
pub(crate) fn shadow_code(view: Option<usize>) -> u32 {
    view.map_or(0, |v| v as u32 + 1)
}

/// The cube faces' axes, in the order of WGSL `cube_face`.
const CUBE_FACES: [DVec3; 6] = [
    DVec3::X,
    DVec3::NEG_X,
    DVec3::Y,
    DVec3::NEG_Y,
    DVec3::Z,
    DVec3::NEG_Z,
];

/// An up vector not parallel to `forward`.
fn up_for(forward: DVec3) -> DVec3 {
    if forward.y.abs() > 0.9 {
        DVec3::Z
    } else {
        DVec3::Y
    }
}

/// A perspective map's near plane: casters nearer the light are not drawn. A thousandth of the
/// scene's reach from the light: depth near the light then keeps its precision where the
/// backend maps depth through [−1, 1] (wgpu's GL backend: `2z − w` cancels for a tiny near,
/// and a millionth made every spotlit plane shadow itself there).
fn near_of(position: DVec3, bounds: Bounds) -> f64 {
    (bounds.farthest_from(position) * 1e-3).max(1e-12)
}

fn perspective(
    position: DVec3,
    forward: DVec3,
    tan_half: f64,
    bounds: Bounds,
    resolution: u32,
) -> View {
    let view = glam::dcamera::rh::view::look_to_mat4(position, forward, up_for(forward));
    let near = near_of(position, bounds);
    let proj = glam::dcamera::rh::proj::directx::perspective_infinite_reverse(
        2.0 * tan_half.atan(),
        1.0,
        near,
    );
    View {
        world_to_clip: proj * view,
        texel_base: 0.0,
        texel_per_depth: 2.0 * tan_half / f64::from(resolution),
    }
}

fn orthographic(
    direction: DVec3,
    settings: &ShadowSettings,
    resolution: u32,
    bounds: Bounds,
    camera: &Camera,
    aspect: f64,
    margin: f64,
) -> View {
    let center = (bounds.min + bounds.max) / 2.0;
    let view = glam::dcamera::rh::view::look_to_mat4(center, direction, up_for(direction));
    let to_light = |p: DVec3| view.transform_point3(p);
    let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
    for c in bounds.corners() {
        let q = to_light(c);
        (lo, hi) = (lo.min(q), hi.max(q));
    }
    // What the camera sees: its frustum out to the far plane, the distance or the bounds.
    let mut far = camera.far.min(bounds.farthest_from(camera.eye));
    if let Some(d) = settings.distance {
        far = far.min(d);
    }
    // The visible part of the bounds (the frustum ∩ the box), across the light (x, y); along
    // it, all of the bounds: every caster, seen or not.
    let frustum = frustum_corners(camera, aspect, camera.near.min(far), far);
    let (mut flo, mut fhi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
    for q in intersection_points(&frustum, &bounds).map(to_light) {
        (flo, fhi) = (flo.min(q), fhi.max(q));
    }
    let (x0, x1, y0, y1) = if flo.x <= fhi.x && flo.y <= fhi.y {
        (flo.x, fhi.x, flo.y, fhi.y)
    } else {
        (lo.x, hi.x, lo.y, hi.y)
    };
    // Square texels, a margin for the filter's taps, never a zero extent.
    let side = (x1 - x0)
        .max(y1 - y0)
        .max(1e-9 * (hi - lo).length())
        .max(1e-300);
    let res = f64::from(resolution);
    let half = side / 2.0
        * if res > 2.0 * margin + 1.0 {
            res / (res - 2.0 * margin)
        } else {
            2.0
        };
    let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
    // Along the light, every caster that can shade the region: the bounds within the column
    // over it (a 1e6-unit plane seen edge-on by the light would otherwise spread the depth
    // range, and its f32 steps, over the whole plane).
    let inverse = view.inverse();
    let column: [DVec3; 8] = std::array::from_fn(|i| {
        inverse.transform_point3(DVec3::new(
            if i & 1 == 0 { x0 } else { x1 },
            if i & 2 == 0 { y0 } else { y1 },
            if i & 4 == 0 { hi.z } else { lo.z },
        ))
    });
    let (mut zlo, mut zhi) = (f64::INFINITY, f64::NEG_INFINITY);
    for q in intersection_points(&column, &bounds).map(to_light) {
        (zlo, zhi) = (zlo.min(q.z), zhi.max(q.z));
    }
    if zlo.is_nan() || zhi.is_nan() || zlo > zhi {
        (zlo, zhi) = (lo.z, hi.z);
    }
    // Looking down -z: the nearest caster is at z = zhi, the farthest at zlo.
    let depth = (zhi - zlo).max(side * 1e-6);
    let (near, far) = (-zhi - depth * 0.01, -zlo + depth * 0.01);
    let proj = glam::dcamera::rh::proj::directx::orthographic(
        cx - half,
        cx + half,
        cy - half,
        cy + half,
        far,
        near,
    );
    View {
        world_to_clip: proj * view,
        texel_base: 2.0 * half / res,
        texel_per_depth: 0.0,
    }
}

/// The eight corners of the camera's frustum between `near` and `far`, in world space.
fn frustum_corners(camera: &Camera, aspect: f64, near: f64, far: f64) -> [DVec3; 8] {
    let forward = (camera.target - camera.eye).normalize();
    let right = forward.cross(camera.up.normalize()).normalize();
    let up = right.cross(forward);
    let tan_y = (camera.fov_y_deg.to_radians() / 2.0).tan();
    let tan_x = tan_y * aspect;
    std::array::from_fn(|i| {
        let d = if i & 4 == 0 { near } else { far };
        let sx = if i & 1 == 0 { -1.0 } else { 1.0 };
        let sy = if i & 2 == 0 { -1.0 } else { 1.0 };
        camera.eye + forward * d + right * (sx * tan_x * d) + up * (sy * tan_y * d)
    })
}

/// The 12 edges of a box or frustum whose corners are indexed by bits (x, y, z or near/far).
const EDGES: [(usize, usize); 12] = [
    (0, 1),
    (2, 3),
    (4, 5),
    (6, 7),
    (0, 2),
    (1, 3),
    (4, 6),
    (5, 7),
    (0, 4),
    (1, 5),
    (2, 6),
    (3, 7),
];

/// The inward planes of a frustum given by its corners (bits: x, y, near/far).
fn frustum_planes(c: &[DVec3; 8]) -> [(DVec3, f64); 6] {
    let centre = c.iter().copied().sum::<DVec3>() / 8.0;
    let plane = |a: usize, b: usize, d: usize| {
        let n = (c[b] - c[a]).cross(c[d] - c[a]).normalize_or_zero();
        let n = if n.dot(centre - c[a]) < 0.0 { -n } else { n };
        (n, -n.dot(c[a]))
    };
    [
        plane(0, 1, 2),
        plane(4, 5, 6),
        plane(0, 2, 4),
        plane(1, 3, 5),
        plane(0, 1, 4),
        plane(2, 3, 6),
    ]
}

/// The part of segment `a`–`b` inside the convex set of `planes`, if any.
fn clip(a: DVec3, b: DVec3, planes: &[(DVec3, f64); 6]) -> Option<(DVec3, DVec3)> {
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    let d = b - a;
    for &(n, k) in planes {
        let (fa, fd) = (n.dot(a) + k, n.dot(d));
        if fd.abs() < 1e-300 {
            if fa < 0.0 {
                return None;
            }
        } else {
            let t = -fa / fd;
            if fd > 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
        if t0 > t1 {
            return None;
        }
    }
    Some((a + d * t0, a + d * t1))
}

/// Points whose hull is the frustum ∩ the box: each one's edges clipped to the other.
fn intersection_points(frustum: &[DVec3; 8], bounds: &Bounds) -> impl Iterator<Item = DVec3> {
    let (box_planes, box_corners) = (bounds.planes(), bounds.corners());
    let frustum_planes = frustum_planes(frustum);
    let mut points = Vec::with_capacity(48);
    for (i, j) in EDGES {
        if let Some((p, q)) = clip(frustum[i], frustum[j], &box_planes) {
            points.extend([p, q]);
        }
        if let Some((p, q)) = clip(box_corners[i], box_corners[j], &frustum_planes) {
            points.extend([p, q]);
        }
    }
    points.into_iter()
}

/// The point `p` (world) in the clip space of `view`, divided: (x, y) in −1..1 on the map,
/// z the stored depth. For tests.
#[must_use]
#[cfg(test)]
pub(crate) fn project(view: &View, p: DVec3) -> DVec3 {
    let c: glam::DVec4 = view.world_to_clip * p.extend(1.0);
    c.truncate() / c.w
}

#[cfg(test)]
#[path = "shadow_views_tests.rs"]
mod tests;
