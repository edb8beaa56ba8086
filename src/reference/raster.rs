//! Rays through the image and where they meet the triangles: the GPU's rasterisation in f64.
//! A ray leaves the eye through any point of the image (pixel centres: `Camera::pixel_ray`'s
//! rule); the closest triangle is the one the depth test keeps, among those the rasteriser
//! draws there: within the near and far planes, not culled, not dropped by an alpha mask.
//! Blended surfaces in front of it are the layers composited over it, in the GPU's draw order.

use glam::{DMat4, DVec2, DVec3, DVec4};

use super::geometry::{safe_normalize, World};
use super::shading::At;
use crate::scene::Scene;

/// The image's projection: camera-relative world → clip, and the image size.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Screen {
    pub view_proj: DMat4,
    pub inverse: DMat4,
    pub eye: DVec3,
    pub width: f64,
    pub height: f64,
}

impl Screen {
    pub fn of(scene: &Scene) -> Self {
        let (w, h) = (
            f64::from(scene.image.width.max(1)),
            f64::from(scene.image.height.max(1)),
        );
        let view_proj = scene.camera.view_projection(w / h);
        Self {
            view_proj,
            inverse: view_proj.inverse(),
            eye: scene.camera.eye,
            width: w,
            height: h,
        }
    }

    /// The unit direction of the ray through image point (`x`, `y`) in pixels from the top
    /// left (a pixel's centre is at + 0.5), as `Camera::pixel_ray` unprojects it.
    pub fn ray(&self, x: f64, y: f64) -> DVec3 {
        let ndc_x = 2.0 * x / self.width - 1.0;
        let ndc_y = 1.0 - 2.0 * y / self.height;
        let far = self.inverse * DVec4::new(ndc_x, ndc_y, 0.5, 1.0);
        safe_normalize(far.truncate() / far.w)
    }

    /// Clip coordinates of world point `p`.
    pub fn clip(&self, p: DVec3) -> DVec4 {
        self.view_proj * (p - self.eye).extend(1.0)
    }

    /// Image position (pixels) and depth (NDC z) of world point `p`; `None` behind the eye.
    pub fn project(&self, p: DVec3) -> Option<(DVec2, f64)> {
        let c = self.clip(p);
        if c.w <= 0.0 {
            return None;
        }
        Some((self.image_of(c), c.z / c.w))
    }

    /// Image position (pixels) of clip-space point `c` (`c.w ≠ 0`; behind the eye, `c.w < 0`,
    /// the point projects through the eye to the far side).
    pub fn image_of(&self, c: DVec4) -> DVec2 {
        DVec2::new(
            (c.x / c.w + 1.0) * 0.5 * self.width,
            (1.0 - c.y / c.w) * 0.5 * self.height,
        )
    }

    /// The NDC depth of world point `p` (reversed: 1 at the near plane, 0 at the far one), or
    /// NaN behind the eye.
    pub fn depth(&self, p: DVec3) -> f64 {
        let c = self.clip(p);
        if c.w > 0.0 {
            c.z / c.w
        } else {
            f64::NAN
        }
    }
}

/// Whether the triangle's visible side is the one its normals point to, and whether it is
/// counter-clockwise seen from the eye.
pub(crate) fn facing(world: &World, id: u32, eye: DVec3) -> (bool, bool) {
    let (s, _) = world.triangle(id);
    let c = world.corners(id);
    let g = (c[1] - c[0]).cross(c[2] - c[0]);
    let ccw = g.dot(eye - c[0]) > 0.0;
    (ccw != s.mirrored, ccw)
}

/// Where the ray through image point (`x`, `y`) meets the plane of triangle `id`: the
/// evaluation point of the triangle there (what the GPU's plane equations give at that pixel,
/// inside the triangle or not: helper pixels of a quad), with its interpolation weights.
pub(crate) fn at_point(world: &World, screen: &Screen, id: u32, x: f64, y: f64) -> (DVec3, At) {
    let c = world.corners(id);
    let dir = screen.ray(x, y);
    let e1 = c[1] - c[0];
    let e2 = c[2] - c[0];
    let g = e1.cross(e2);
    let denom = g.dot(dir);
    let t = if denom.abs() > 1e-300 {
        g.dot(c[0] - screen.eye) / denom
    } else {
        0.0
    };
    let p = screen.eye + dir * t;
    let bary = barycentric(c, p);
    // Screen-linear weights: the 2-D barycentrics of (x, y) among the projected corners,
    // μ_i = λ_i w_i / Σ λ_j w_j from the plane's weights λ and the corners' clip w. A corner
    // behind the eye (w < 0) projects through it to the far side of the image: the values stay
    // the affine function of image position that the three projected corners define, which is
    // what the clipper gives the vertices it makes on the near plane (Vulkan, "Clipping Shader
    // Outputs": a NoPerspective output's t is adjusted to vary linearly in framebuffer space;
    // Mesa's draw_pipe_clip.c computes that t from the corners divided by their own w). A
    // corner on the eye plane (w = 0) gets weight 0, the limit of its image going to infinity.
    let w = DVec3::from_array(c.map(|q| screen.clip(q).w));
    let lw = bary * w;
    let sum = lw.x + lw.y + lw.z;
    let screen_w = if sum.abs() > 1e-300 { lw / sum } else { bary };
    let mut geometric = safe_normalize(g);
    if geometric.dot(screen.eye - p) < 0.0 {
        geometric = -geometric;
    }
    let (shows_front, _) = facing(world, id, screen.eye);
    (
        p,
        At {
            bary,
            screen: screen_w,
            shows_front,
            geometric,
            duv: [(DVec2::ZERO, DVec2::ZERO); 2],
        },
    )
}

/// Barycentric weights of `p` (on the triangle's plane) in triangle `c`; the centroid's for a
/// degenerate triangle.
pub(crate) fn barycentric(c: [DVec3; 3], p: DVec3) -> DVec3 {
    let (e1, e2, d) = (c[1] - c[0], c[2] - c[0], p - c[0]);
    let (a, b, cc) = (e1.dot(e1), e1.dot(e2), e2.dot(e2));
    let (d1, d2) = (d.dot(e1), d.dot(e2));
    let det = a * cc - b * b;
    if det.abs() <= 1e-300 || !det.is_finite() {
        return DVec3::splat(1.0 / 3.0);
    }
    let v = (cc * d1 - b * d2) / det;
    let w = (a * d2 - b * d1) / det;
    DVec3::new(1.0 - v - w, v, w)
}

/// What a ray met: the opaque (or masked) surface the depth test keeps, and the blended
/// surfaces in front of it in the order the GPU draws them.
#[derive(Debug, Clone, Default)]
pub(crate) struct Cast {
    pub hit: Option<(u32, f64)>,
    pub layers: Vec<(u32, f64)>,
    /// The hit's plane at the sample is not determined by the rasteriser's rules (a sliver
    /// the snapping may collapse or flip, `coverage.rs`): any value may show.
    pub undetermined: bool,
}

/// The rasteriser's rules for one candidate: inside the clip volume, not culled.
pub(crate) fn drawn(world: &World, screen: &Screen, id: u32, p: DVec3) -> bool {
    let z = screen.depth(p);
    if !(0.0..=1.0).contains(&z) {
        return false;
    }
    let (s, _) = world.triangle(id);
    let (shows_front, _) = facing(world, id, screen.eye);
    !s.cull_back || shows_front
}

/// Casts the ray through image point (`x`, `y`). `masked(id, p)` says whether a masked
/// surface's fragment there is kept.
pub(crate) fn cast(
    world: &World,
    screen: &Screen,
    x: f64,
    y: f64,
    blend_rank: &[usize],
    mut kept: impl FnMut(u32, DVec3) -> bool,
) -> Cast {
    let dir = screen.ray(x, y);
    let eye = screen.eye;
    let hit = world
        .bvh
        .closest_hit(eye, dir, (0.0, f64::INFINITY), |id, t| {
            let p = eye + dir * t;
            let (s, _) = world.triangle(id);
            !s.material.alpha_mode.blends() && drawn(world, screen, id, p) && kept(id, p)
        });
    let mut layers = Vec::new();
    if blend_rank.iter().any(|&r| r != usize::MAX) {
        let reach = hit.map_or(f64::INFINITY, |h| h.1);
        for (id, t) in world.bvh.all_hits(eye, dir, 0.0, reach) {
            let (s, tri) = world.triangle(id);
            let p = eye + dir * t;
            if s.material.alpha_mode.blends() && drawn(world, screen, id, p) {
                // Draw order: objects back to front by their bounds' centre, then triangles in
                // index order (no depth write: all of them blend).
                let rank = blend_rank[s.object as usize];
                let _ = tri;
                layers.push((id, t, rank));
            }
        }
        layers.sort_by(|a, b| a.2.cmp(&b.2).then(a.0.cmp(&b.0)));
    }
    Cast {
        hit,
        layers: layers.into_iter().map(|(id, t, _)| (id, t)).collect(),
        undetermined: false,
    }
}
