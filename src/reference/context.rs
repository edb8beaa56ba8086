//! What every pixel is evaluated with ([`Ctx`]): the scene, its triangles, its occluders, the
//! projection; the rays and the texture-coordinate derivatives a 2×2 quad gives.

use glam::DVec2;

use super::geometry::World;
use super::raster::{self, Cast, Screen};
use super::shading::{self, Shaded};
use crate::lighting::{Occluders, Term};
use crate::scene::Scene;

/// Everything a pixel is evaluated with.
pub(crate) struct Ctx<'a> {
    pub scene: &'a Scene,
    pub world: World,
    pub occluders: Occluders,
    pub screen: Screen,
    pub terms: Vec<Term>,
    pub blend_rank: Vec<usize>,
}

impl Ctx<'_> {
    pub fn uv_at(&self, id: u32, x: f64, y: f64) -> DVec2 {
        let (s, tri) = self.world.triangle(id);
        let Some(uvs) = &s.uvs else {
            return DVec2::ZERO;
        };
        let (_, at) = raster::at_point(&self.world, &self.screen, id, x, y);
        let w = if self.scene.shading.interpolation == crate::scene::Interpolation::Screen {
            at.screen
        } else {
            at.bary
        };
        let c = tri.corners.map(|c| uvs[c as usize]);
        c[0] * w.x + c[1] * w.y + c[2] * w.z
    }

    /// The texture-coordinate derivatives a 2×2 quad gives pixel (px, py) on triangle `id`:
    /// fine (its own row and column) and coarse (the quad's first row and column).
    pub fn derivatives(&self, id: u32, px: u32, py: u32) -> [(DVec2, DVec2); 2] {
        if self.world.triangle(id).0.uvs.is_none() {
            return [(DVec2::ZERO, DVec2::ZERO); 2];
        }
        let (qx, qy) = (f64::from(px & !1) + 0.5, f64::from(py & !1) + 0.5);
        let (x, y) = (f64::from(px) + 0.5, f64::from(py) + 0.5);
        let uv = |x: f64, y: f64| self.uv_at(id, x, y);
        let fine = (uv(qx + 1.0, y) - uv(qx, y), uv(x, qy + 1.0) - uv(x, qy));
        let coarse = (uv(qx + 1.0, qy) - uv(qx, qy), uv(qx, qy + 1.0) - uv(qx, qy));
        [fine, coarse]
    }

    pub fn shade_at(&self, id: u32, x: f64, y: f64, duv: [(DVec2, DVec2); 2]) -> Shaded {
        let (s, tri) = self.world.triangle(id);
        let (_, mut at) = raster::at_point(&self.world, &self.screen, id, x, y);
        at.duv = duv;
        shading::shade(self.scene, &self.occluders, s, tri, &at)
    }
}

impl Ctx<'_> {
    /// The ray through image point (x, y): what it meets, with masks applied.
    pub fn cast(&self, x: f64, y: f64) -> Cast {
        raster::cast(
            &self.world,
            &self.screen,
            x,
            y,
            &self.blend_rank,
            |id, _p| {
                let (s, tri) = self.world.triangle(id);
                if s.material.alpha_mode.cutoff().is_none() {
                    return true;
                }
                let px = (x.floor().max(0.0)) as u32;
                let py = (y.floor().max(0.0)) as u32;
                let duv = self.derivatives(id, px, py);
                let _ = tri;
                let uv = s.uvs.as_ref().map(|_| self.uv_at(id, x, y));
                let alpha = super::maps::values(self.scene, s, uv, &duv).map_or(1.0, |m| m.alpha);
                crate::lighting::alpha_kept(&s.material, alpha)
            },
        )
    }
}
