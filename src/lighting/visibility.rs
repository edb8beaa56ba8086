//! Exact visibility for the reference: a shadow ray from the lit point to the light, cast
//! against every triangle of the scene (a [`Bvh`]). `V = 0` when a triangle lies strictly
//! between the point and the light, else 1; it enters the equation as
//! `I = I_a k_a + Σ_i I_pi f_at,i S_i V_i [k_d (L_i·N) + k_s (R_i·V)^n]` ([`shade_visible`]).
//! Lights that cast no shadows ([`Light::casts_shadows`]) always have `V = 1`. The occluders of a
//! scene with model files: `shade::import::occluders` (the reference reads no files itself).

use glam::DVec3;

use super::bvh::Bvh;
use super::{shade, Model};
use crate::mesh::Mesh;
use crate::scene::{Light, LightKind};

/// Segments shorter than this fraction of their length at either end are not tested: the
/// surface the point lies on (and the light's own, for a light on a surface) is not an occluder.
const RAY_EPSILON: f64 = 1e-9;

/// Every triangle of a scene in world space, ready for shadow rays.
#[derive(Debug, Clone, Default)]
pub struct Occluders {
    bvh: Bvh,
    /// Twice the diameter of the triangles' bounds: how far a ray toward a directional light
    /// must reach to leave the scene.
    reach: f64,
}

impl Occluders {
    /// The world triangles of `meshes`, each with its model matrix.
    #[must_use]
    pub fn new<'a>(meshes: impl IntoIterator<Item = (&'a Mesh, glam::DMat4)>) -> Self {
        let mut triangles = Vec::new();
        for (mesh, model) in meshes {
            let world: Vec<DVec3> = mesh
                .positions
                .iter()
                .map(|p| model.transform_point3(p.as_dvec3()))
                .collect();
            triangles.extend(
                mesh.triangles()
                    .map(|[a, b, c]| [world[a as usize], world[b as usize], world[c as usize]]),
            );
        }
        let (lo, hi) = triangles.iter().flatten().fold(
            (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
            |(lo, hi), p| (lo.min(*p), hi.max(*p)),
        );
        let reach = if triangles.is_empty() {
            1.0
        } else {
            2.0 * (hi - lo).length().max(1e-300)
        };
        Self {
            bvh: Bvh::new(triangles),
            reach,
        }
    }

    /// How many triangles can block light.
    #[must_use]
    pub fn triangle_count(&self) -> usize {
        self.bvh.len()
    }

    /// Whether a triangle lies strictly between `a` and `b` (for a camera ray: whether the
    /// point `b` is hidden from the eye `a`).
    #[must_use]
    pub fn blocked(&self, a: DVec3, b: DVec3) -> bool {
        self.bvh.any_hit(a, b - a, RAY_EPSILON, 1.0 - RAY_EPSILON)
    }

    /// `light`'s visibility from `p`: 0 if a triangle lies strictly between them, else 1. A light
    /// that casts no shadows is always visible.
    #[must_use]
    pub fn visibility(&self, light: &Light, p: DVec3) -> f64 {
        if !light.casts_shadows() {
            return 1.0;
        }
        let to_light = match light.kind {
            LightKind::Directional { direction, .. } => -direction.normalize() * self.reach,
            LightKind::Point { position, .. } | LightKind::Spot { position, .. } => position - p,
        };
        if self
            .bvh
            .any_hit(p, to_light, RAY_EPSILON, 1.0 - RAY_EPSILON)
        {
            0.0
        } else {
            1.0
        }
    }
}

/// The whole equation with each light's visibility from `p` (`occluders`), unclamped: [`shade`]
/// over the lights the point sees (visibility is 0 or 1).
#[must_use]
pub fn shade_visible(
    occluders: &Occluders,
    model: &Model<'_>,
    p: DVec3,
    normal: DVec3,
    eye: DVec3,
) -> DVec3 {
    let seen: Vec<Light> = model
        .lights
        .iter()
        .filter(|l| occluders.visibility(l, p) > 0.0)
        .copied()
        .collect();
    shade(&model.with_lights(&seen), p, normal, eye)
}
