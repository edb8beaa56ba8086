//! How each pixel is compared ([`Coverage`]): by value where its footprint shows one surface,
//! with one-sided care where a discontinuity lies in the footprint, and by coverage where the
//! pixel centre lies within the rasteriser's snapping of one (an edge), or where two surfaces
//! lie within the depth buffer's resolution of each other (near-coplanar).
//!
//! A discontinuity is a change of object, of polygon in flat mode, of the side seen, between a
//! surface and the background, or a jump in depth on the same object (a silhouette over its own
//! far side): a neighbour's hit lying off the centre's triangle plane by more than that plane's
//! own depth change over the pixel.

use super::context::Ctx;
use super::raster::Cast;
use super::Coverage;
use crate::scene::ShadingMode;

/// What a pixel shows, for telling discontinuities: object, polygon (flat mode; else
/// `u32::MAX`), and the side seen.
pub(crate) type Key = (u32, u32, bool);

/// `cast`'s key (`None`: the background).
pub(crate) fn key(ctx: &Ctx<'_>, cast: &Cast) -> Option<Key> {
    cast.hit.map(|(id, _)| {
        let (s, tri) = ctx.world.triangle(id);
        let polygon = if s.mode == ShadingMode::Flat {
            tri.polygon
        } else {
            u32::MAX
        };
        let (front, _) = super::raster::facing(&ctx.world, id, ctx.screen.eye);
        (s.object, polygon, front)
    })
}

/// Whether `b` continues `a`'s surface: the same key, and `b`'s hit within the depth change that
/// `a`'s triangle plane itself makes between the two rays.
fn continues(
    ctx: &Ctx<'_>,
    a: &Cast,
    ka: Option<Key>,
    b: &Cast,
    kb: Option<Key>,
    b_xy: (f64, f64),
) -> bool {
    if ka != kb {
        return false;
    }
    let (Some((ia, ta)), Some((ib, tb))) = (a.hit, b.hit) else {
        return true;
    };
    if ia == ib {
        return true;
    }
    let (pb, _) = super::raster::at_point(&ctx.world, &ctx.screen, ia, b_xy.0, b_xy.1);
    let t_plane = pb.distance(ctx.screen.eye);
    (tb - t_plane).abs() <= (t_plane - ta).abs() + 1e-9 * ta.abs()
}

/// The distance (pixels) from a pixel's centre within which an edge may cover it: the
/// rasteriser's snapping and the f32 rounding of the projected vertices (`SNAP_PX`).
fn edge_reach() -> f64 {
    super::bound::SNAP_PX
}

/// Pixel (px, py)'s coverage, and the casts of the other surfaces that may own it (for an
/// edge).
pub(crate) fn classify(
    ctx: &Ctx<'_>,
    casts: &[Cast],
    keys: &[Option<Key>],
    px: u32,
    py: u32,
) -> (Coverage, Vec<Cast>) {
    let (w, h) = (ctx.scene.image.width, ctx.scene.image.height);
    let i = (py * w + px) as usize;
    let centre = &casts[i];
    let k = keys[i];
    let mut footprint = false;
    for dy in -1i64..=1 {
        for dx in -1i64..=1 {
            let (nx, ny) = (i64::from(px) + dx, i64::from(py) + dy);
            if (dx, dy) == (0, 0) || nx < 0 || ny < 0 || nx >= i64::from(w) || ny >= i64::from(h) {
                continue;
            }
            let j = (ny as u32 * w + nx as u32) as usize;
            let xy = (nx as f64 + 0.5, ny as f64 + 0.5);
            if !continues(ctx, centre, k, &casts[j], keys[j], xy) {
                footprint = true;
            }
        }
    }
    let mut others: Vec<Cast> = Vec::new();
    let (x, y) = (f64::from(px) + 0.5, f64::from(py) + 0.5);
    // Near-coplanar surfaces: another drawn surface within the depth buffer's resolution.
    if let Some(other) = coplanar(ctx, centre, x, y) {
        others.push(other);
    }
    if footprint {
        // Rays nudged across any edge within reach: 8 directions, 1.1 × the reach (a straight
        // edge within the reach is crossed by the nearest of them, 22.5° off its normal).
        let r = 1.1 * edge_reach();
        for k8 in 0..8 {
            let a = f64::from(k8) * std::f64::consts::FRAC_PI_4;
            let (nx, ny) = (x + r * a.cos(), y + r * a.sin());
            let c = ctx.cast(nx, ny);
            let kc = key(ctx, &c);
            if continues(ctx, centre, k, &c, kc, (nx, ny)) {
                continue;
            }
            let same = |o: &Cast| o.hit.map(|h| h.0) == c.hit.map(|h| h.0);
            if !others.iter().any(same) {
                others.push(c);
            }
        }
    }
    let coverage = if !others.is_empty() {
        Coverage::Edge
    } else if footprint {
        Coverage::Footprint
    } else {
        Coverage::Interior
    };
    (coverage, others)
}

/// Another surface the depth test may keep at (x, y): within the depth buffer's resolution of
/// the hit (Depth32Float: 2^-24 relative, and each surface's depth moving by its gradient
/// times the snapping).
fn coplanar(ctx: &Ctx<'_>, centre: &Cast, x: f64, y: f64) -> Option<Cast> {
    let (id, t) = centre.hit?;
    let screen = &ctx.screen;
    let eye = screen.eye;
    let dir = screen.ray(x, y);
    let z = screen.depth(eye + dir * t);
    let gradient = |id: u32| {
        let d = |dx: f64, dy: f64| {
            let (p, _) = super::raster::at_point(&ctx.world, screen, id, x + dx, y + dy);
            screen.depth(p)
        };
        (d(0.5, 0.0) - d(-0.5, 0.0)).abs() + (d(0.0, 0.5) - d(0.0, -0.5)).abs()
    };
    let gz = gradient(id);
    let tol_of = |g: f64| (g + gz) * super::bound::SNAP_PX + 8.0 * z.abs() * (1.0 / 16_777_216.0);
    // Depth ∝ 1/t: a window in t a little wider than the tolerance allows.
    let rel = (4.0 * tol_of(gz) / z.abs().max(1e-300)).min(0.5);
    let found =
        ctx.world
            .bvh
            .closest_hit(eye, dir, (t * (1.0 - rel), t * (1.0 + rel)), |other, s| {
                if other == id {
                    return false;
                }
                let p = eye + dir * s;
                let (so, _) = ctx.world.triangle(other);
                if so.material.alpha_mode.blends()
                    || !super::raster::drawn(&ctx.world, screen, other, p)
                {
                    return false;
                }
                (screen.depth(p) - z).abs() <= tol_of(gradient(other))
            })?;
    // The same surface continued (a shared edge through the centre) is no alternative.
    let (a, b) = (ctx.world.triangle(id), ctx.world.triangle(found.0));
    if a.0.object == b.0.object && a.1.v.iter().filter(|v| b.1.v.contains(v)).count() >= 2 {
        return None;
    }
    Some(Cast {
        hit: Some(found),
        layers: centre.layers.clone(),
    })
}
