//! The shadow map's edge band: where a shadow map may put a shadow's edge by its own rules,
//! so that a pixel there is not wrongly shadowed whichever side the map gives it.
//!
//! The bias rule (`src/scene/shadows.rs`) moves a receiving point `(r + 0.5 + bias)` texels
//! along its normal before the comparison, the filter reads `r` texels either side of it
//! (`r = (kernel − 1) / 2`), and the map's texel grid places an edge to half a texel. So the
//! map's edge may lie anywhere within `D = (2r + 1 + bias)` texels, measured in world units at
//! the point, of the exact edge: a pixel whose exact visibility changes within `D` of its
//! point, across the light's direction, is in the band. A texel at distance `d` from a
//! perspective map's light is `2 d tan(fov/2) / res` wide (the map's own widened field of view,
//! `src/gpu/shadow_views.rs`); directional maps fit the view and have no band here (their
//! pixels are judged by the report's limit alone).

use glam::DVec3;

use crate::gpu::shadow_views::MAX_SINGLE_MAP_CONE_DEG;
use crate::lighting::Occluders;
use crate::scene::{Light, LightKind, Scene};

/// A light's band: the occluders, and how wide the map's texels are.
pub(crate) struct Band<'a> {
    occluders: &'a Occluders,
    light: &'a Light,
    /// `D` per world unit of distance from the light (0: no band).
    reach_per_distance: f64,
    position: DVec3,
}

impl<'a> Band<'a> {
    /// The band of `scene`'s light `light` over `occluders`.
    pub fn new(scene: &Scene, light: &'a Light, occluders: &'a Occluders) -> Self {
        let settings = &scene.shadows;
        let kernel = settings.filter.kernel();
        let r = f64::from(kernel.saturating_sub(1)) / 2.0;
        let texels = 2.0 * r + 1.0 + settings.bias;
        // The map's field of view, widened for the filter's taps as shadow_views does.
        let res = f64::from(settings.resolution);
        let margin = f64::from(kernel / 2 + 1);
        let widen = |tan_half: f64| {
            if res > 2.0 * margin + 1.0 {
                tan_half * res / (res - 2.0 * margin)
            } else {
                tan_half * 2.0
            }
        };
        let (tan_half, position) = match light.kind {
            LightKind::Spot {
                position, cone_deg, ..
            } if cone_deg <= MAX_SINGLE_MAP_CONE_DEG => {
                (widen(cone_deg.max(0.5).to_radians().tan()), position)
            }
            LightKind::Spot { position, .. } | LightKind::Point { position, .. } => {
                (widen(1.0), position)
            }
            _ => (0.0, DVec3::ZERO),
        };
        Self {
            occluders,
            light,
            reach_per_distance: texels * 2.0 * tan_half / res,
            position,
        }
    }

    /// Whether the exact visibility of the light changes within the band's reach of `p`.
    pub fn holds(&self, p: DVec3) -> bool {
        if self.reach_per_distance == 0.0 {
            return false;
        }
        let to_light = self.position - p;
        let reach = self.reach_per_distance * to_light.length();
        let Some(l) = to_light.try_normalize() else {
            return false;
        };
        let here = self.occluders.visibility(self.light, p);
        let t1 = l.any_orthonormal_vector();
        let t2 = l.cross(t1);
        [
            t1,
            -t1,
            t2,
            -t2,
            (t1 + t2) * 0.5f64.sqrt(),
            -(t1 + t2) * 0.5f64.sqrt(),
        ]
        .iter()
        .any(|&u| self.occluders.visibility(self.light, p + u * reach) != here)
    }
}
