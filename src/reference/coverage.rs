//! How each pixel is compared ([`Coverage`]): by value where its footprint shows one surface,
//! with one-sided care where a discontinuity lies in the footprint, and by coverage where the
//! pixel centre lies within the rasteriser's snapping of one (an edge), or where two surfaces
//! lie within the depth buffer's resolution of each other (near-coplanar).
//!
//! A discontinuity is a change of object, of polygon in flat mode, of the side seen, between a
//! surface and the background, or a jump in depth on the same object (a silhouette over its own
//! far side): a neighbour's hit lying off the centre's triangle plane by more than that plane's
//! own depth change over the pixel.

use glam::{DVec2, DVec3};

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
    // An edge within the snapping of the centre: one of the centre's triangle's own edges
    // comes within the reach (any other triangle whose projection comes that near lies across
    // one of them), or a discontinuity lies in the footprint (the background's pixels have no
    // triangle of their own).
    let near_edge = centre
        .hit
        .is_some_and(|(id, _)| boundary_distance(ctx, id, x, y) <= edge_reach());
    if footprint || near_edge {
        others.extend(edge_owners(ctx, centre, px, py));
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

/// The screen distance (pixels) from (x, y) to triangle `id`'s projection, clipped as the GPU
/// clips it ([`screen_polygon`]): 0 inside it, and 0 where nothing of it is drawn.
fn distance_to(ctx: &Ctx<'_>, id: u32, x: f64, y: f64) -> f64 {
    let q = screen_polygon(ctx, id);
    if q.len() < 3 {
        return 0.0;
    }
    let p = DVec2::new(x, y);
    let sides: Vec<f64> = (0..q.len())
        .map(|i| (q[(i + 1) % q.len()] - q[i]).perp_dot(p - q[i]))
        .collect();
    if sides.iter().all(|v| *v >= 0.0) || sides.iter().all(|v| *v <= 0.0) {
        return 0.0;
    }
    outline_distance(&q, p)
}

/// Whether triangle `b` shares a corner (a world position, same object) with `a`: a triangle
/// of `a`'s own sheet around a vertex near the centre.
fn shares_corner(ctx: &Ctx<'_>, a: u32, b: u32) -> bool {
    let (sa, _) = ctx.world.triangle(a);
    let (sb, _) = ctx.world.triangle(b);
    let (ca, cb) = (ctx.world.corners(a), ctx.world.corners(b));
    sa.object == sb.object && ca.iter().any(|p| cb.contains(p))
}

/// Whether triangle `o` continues triangle `a`'s sheet across `a`'s edge from world point `p`
/// to `q`: the same object, both ends among `o`'s corners, and `o`'s third corner on the other
/// side of the edge on screen. A triangle folded back onto `a`'s side (a silhouette of a
/// two-sided or open mesh) shares the edge but covers nothing beyond it: snapping may move the
/// edge past the centre and leave it to neither.
fn continues_across(ctx: &Ctx<'_>, a: u32, o: u32, p: DVec3, q: DVec3) -> bool {
    let (sa, _) = ctx.world.triangle(a);
    let (so, _) = ctx.world.triangle(o);
    let (ca, co) = (ctx.world.corners(a), ctx.world.corners(o));
    if sa.object != so.object || !co.contains(&p) || !co.contains(&q) {
        return false;
    }
    let third = |c: &[DVec3; 3]| c.iter().copied().find(|v| *v != p && *v != q);
    let screen = &ctx.screen;
    let (Some(ta), Some(to)) = (third(&ca), third(&co)) else {
        return false;
    };
    let pr = |v: DVec3| screen.project(v).map(|v| v.0);
    let (Some(p2), Some(q2), Some(a2), Some(o2)) = (pr(p), pr(q), pr(ta), pr(to)) else {
        return false;
    };
    let side = |v: DVec2| (q2 - p2).perp_dot(v - p2);
    side(a2) * side(o2) < 0.0
}

/// Triangle `id` as the rasteriser receives it: clipped in clip space against the near and far
/// planes (reversed depth: NDC z = 1 near, 0 far, so `w − z ≥ 0` and `z ≥ 0` inside), as the
/// GPU clips it, and projected to the image (pixels). Empty where nothing of it is inside; a
/// triangle wholly inside is its three projected corners.
fn screen_polygon(ctx: &Ctx<'_>, id: u32) -> Vec<DVec2> {
    let mut poly: Vec<glam::DVec4> = ctx.world.corners(id).map(|p| ctx.screen.clip(p)).to_vec();
    let planes: [fn(&glam::DVec4) -> f64; 2] = [|c| c.w - c.z, |c| c.z];
    for inside in planes {
        let mut kept = Vec::with_capacity(poly.len() + 1);
        for i in 0..poly.len() {
            let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
            let (da, db) = (inside(&a), inside(&b));
            if da >= 0.0 {
                kept.push(a);
            }
            if (da >= 0.0) != (db >= 0.0) {
                kept.push(a + (b - a) * (da / (da - db)));
            }
        }
        poly = kept;
    }
    poly.iter()
        .filter(|c| c.w > 0.0)
        .map(|c| ctx.screen.image_of(*c))
        .collect()
}

/// The smallest width (pixels) of triangle `id`'s projection ([`screen_polygon`]): over its
/// edges, the farthest corner's distance from the edge's line (for a triangle, twice its area
/// over its longest edge). Below twice the snapping, the rounded primitive may be degenerate
/// or flipped; 0 for nothing drawn.
fn min_height(ctx: &Ctx<'_>, id: u32) -> f64 {
    let q = screen_polygon(ctx, id);
    if q.len() < 3 {
        return 0.0;
    }
    let n = q.len();
    (0..n)
        .map(|i| {
            let (a, b) = (q[i], q[(i + 1) % n]);
            let len = a.distance(b);
            if len <= 0.0 {
                return 0.0;
            }
            q.iter()
                .map(|p| (b - a).perp_dot(*p - a).abs() / len)
                .fold(0.0, f64::max)
        })
        .fold(f64::INFINITY, f64::min)
}

/// The distance (pixels) from image point (x, y) to the boundary of triangle `id`'s
/// projection, clipped as the GPU clips it ([`screen_polygon`]); 0 where nothing is drawn.
fn boundary_distance(ctx: &Ctx<'_>, id: u32, x: f64, y: f64) -> f64 {
    let q = screen_polygon(ctx, id);
    if q.len() < 3 {
        return 0.0;
    }
    outline_distance(&q, DVec2::new(x, y))
}

/// The distance from `p` to the outline of polygon `q`.
fn outline_distance(q: &[DVec2], p: DVec2) -> f64 {
    (0..q.len())
        .map(|i| segment_distance(q[i], q[(i + 1) % q.len()], p))
        .fold(f64::INFINITY, f64::min)
}

/// The other surfaces that may own pixel (px, py) because an edge lies within the snapping of
/// its centre. The candidates are every triangle whose projection may come within the reach
/// (a BVH query around the centre's ray); of them, those whose projection does come within the
/// reach, evaluated at the centre on their own plane (as the GPU's plane equations give a
/// fragment there: the rasteriser decides coverage on the snapped vertices, while depth and
/// attributes are interpolated at the sample from the triangle's plane, so a triangle that
/// owns the sample while its exact projection misses it is extrapolated to it):
///
/// - a triangle of the centre's own sheet ([`shares_corner`]): the snapped fan gives the centre
///   to one of them, and its value there is its own plane's, with its own texture
///   derivatives (a different LOD) and, for a sliver whose extent across the edge is below the
///   snapping, weights and depth far outside [0, 1] (a triangle 0.0005 px tall extrapolated
///   0.002 px has weights near ±4). Where such a triangle owns the centre but its fragment
///   lies behind the centre's surface, the depth test keeps any other surface in front of
///   that fragment; where its fragment is not drawn (culled, clipped), any surface there,
///   and the background;
/// - another surface in front of the centre's;
/// - where an edge of the centre's triangle within the reach is open (no triangle of its sheet
///   shares it: a silhouette or a hole), any surface drawn there, and the background.
fn edge_owners(ctx: &Ctx<'_>, centre: &Cast, px: u32, py: u32) -> Vec<Cast> {
    let (x, y) = (f64::from(px) + 0.5, f64::from(py) + 0.5);
    let reach = edge_reach();
    let screen = &ctx.screen;
    let eye = screen.eye;
    let dir = screen.ray(x, y);
    // A pixel's angle is largest at the image centre: 2 tan(fov/2) / height per pixel there
    // (the projection's y scale gives it); twice that covers the reach with margin.
    let per_px = 2.0 / (screen.view_proj.y_axis.y.abs().max(1e-300) * screen.height);
    let candidates = ctx.world.bvh.near_ray(eye, dir, 2.0 * reach * per_px);
    let a = centre.hit;
    // The centre's open edges within the reach: no candidate of its sheet continues across
    // them.
    let a_open = a.is_some_and(|(a, _)| {
        let c = ctx.world.corners(a);
        (0..3).any(|e| {
            let (i, j) = (e, (e + 1) % 3);
            let near = match (screen.project(c[i]), screen.project(c[j])) {
                (Some((p, _)), Some((q, _))) => segment_distance(p, q, DVec2::new(x, y)) <= reach,
                _ => true,
            };
            near && !candidates
                .iter()
                .any(|&o| o != a && continues_across(ctx, a, o, c[i], c[j]))
        })
    });
    let a_depth = a.map(|(_, t)| screen.depth(eye + dir * t));
    let mut out: Vec<Cast> = Vec::new();
    // Other sheets' triangles drawn within the reach, with their depth at the centre.
    let mut others: Vec<(u32, f64, f64)> = Vec::new();
    // The deepest depth a fragment of the centre's sheet may have at the centre (`None`: the
    // sheet may leave the centre uncovered).
    let mut sheet_depth = a_depth;
    let mut uncovered = a_open;
    for &b in &candidates {
        if a.is_some_and(|(a, _)| a == b) {
            continue;
        }
        let (pb, _) = super::raster::at_point(&ctx.world, screen, b, x, y);
        let (sb, _) = ctx.world.triangle(b);
        if sb.material.alpha_mode.blends() || distance_to(ctx, b, x, y) > reach {
            continue;
        }
        // Each vertex may lie `reach` from its exact place (the snapping and f32 rounding):
        // where a corner lies within twice that of the opposite edge, the rounded triangle may
        // be degenerate or flipped, and the plane equations built from it give the sample
        // weights and a depth with no bound (in f32, a plane through a triangle of 10^-5 px²
        // extrapolated 0.0004 px has weights off by more than their size). Its fragment, and
        // whether it hides what lies behind, may be anything.
        if min_height(ctx, b) <= 2.0 * reach {
            out.push(Cast {
                hit: Some((b, pb.distance(eye))),
                layers: centre.layers.clone(),
                undetermined: true,
            });
            continue;
        }
        let drawn = super::raster::drawn(&ctx.world, screen, b, pb);
        let zb = screen.depth(pb);
        if a.is_some_and(|(a, _)| shares_corner(ctx, a, b)) {
            if drawn {
                out.push(Cast {
                    hit: Some((b, pb.distance(eye))),
                    layers: centre.layers.clone(),
                    undetermined: false,
                });
                sheet_depth = sheet_depth.map(|z| z.min(zb));
            } else {
                uncovered = true;
            }
        } else if drawn {
            others.push((b, zb, pb.distance(eye)));
        }
    }
    for (b, zb, tb) in others {
        // Reversed depth: greater is nearer. In front of the centre's surface, or of the
        // deepest fragment its sheet may give the centre, or anywhere where the sheet may
        // leave the centre uncovered.
        let kept =
            uncovered || a_depth.is_none_or(|z| zb >= z) || sheet_depth.is_some_and(|z| zb >= z);
        if kept {
            out.push(Cast {
                hit: Some((b, tb)),
                layers: centre.layers.clone(),
                undetermined: false,
            });
        }
    }
    if uncovered {
        out.push(Cast {
            hit: None,
            layers: Vec::new(),
            undetermined: false,
        });
    }
    out
}

fn segment_distance(a: DVec2, b: DVec2, p: DVec2) -> f64 {
    let d = b - a;
    let t = if d.length_squared() > 0.0 {
        ((p - a).dot(d) / d.length_squared()).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a + d * t).distance(p)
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
        undetermined: false,
    })
}
