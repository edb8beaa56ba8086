//! [`render`]: every pixel's ray, its value and bound, its coverage; rows split over two
//! threads.

use glam::{DVec3, DVec4};

use super::bound::{encode_rgba, encoder_tolerance, through_encoding, QUANTISATION, SNAP_PX};
use super::context::Ctx;
use super::coverage::{self, Key};
use super::geometry::World;
use super::raster::{self, Cast, Screen};
use super::shading::{self, Shaded};
use super::{Coverage, Hit, Plane, Reference, ReferenceError};
use crate::lighting::Term;
use crate::scene::{Scene, ShadingMode};

/// Relative rounding of a half-float term target (10-bit mantissa, round to nearest): the
/// coarsest target a term image is rendered into.
const HALF_ROUNDING: f64 = 1.0 / 2048.0;

/// Threads the rows are split over.
const THREADS: usize = 2;

/// One surface's value at a pixel: the composite and each term, with their bounds.
#[derive(Debug, Clone)]
pub(crate) struct Sample {
    pub composite: (DVec4, DVec4),
    pub terms: Vec<(DVec4, DVec4)>,
    pub visible: u64,
    /// Bit `i` set where light `i` (the first 64) meets the surface at its shadow terminator
    /// ([`Ctx::terminator`]).
    pub terminator: u64,
    pub alpha: f64,
    /// The linear (tone-mapped) colour, for blending.
    pub linear: DVec3,
}

fn term_value(sh: &Shaded, term: Term) -> (DVec3, DVec3) {
    match term {
        Term::Ambient => (
            sh.ambient,
            sh.ambient.abs() * 4.0 * shading::ULP + sh.texture.ambient,
        ),
        Term::Emission => (sh.emission, sh.texture.emission),
        Term::Diffuse(i) => (
            sh.diffuse.get(i).copied().unwrap_or_default(),
            sh.light_error.get(i).map_or(DVec3::ZERO, |e| e.0)
                + sh.texture.diffuse.get(i).copied().unwrap_or_default(),
        ),
        Term::Specular(i) => (
            sh.specular.get(i).copied().unwrap_or_default(),
            sh.light_error.get(i).map_or(DVec3::ZERO, |e| e.1)
                + sh.texture.specular.get(i).copied().unwrap_or_default(),
        ),
        Term::Shadow(i) => (
            DVec3::splat(sh.visibility.get(i).copied().unwrap_or(1.0)),
            DVec3::ZERO,
        ),
        _ => (sh.mapped, DVec3::ZERO),
    }
}

impl Ctx<'_> {
    /// The lights (bit `i`, the first 64, those with shadows) whose exact shadow ray from a
    /// point where the mode evaluates the model on triangle `id` (flat: the polygon's centroid;
    /// Gouraud: each vertex; Phong: the pixel's point at image point (x, y)) first meets the
    /// same object's own facets next to it: the triangle's polygon, or a triangle sharing a
    /// vertex with it. That is the polygon mesh shadowing itself at the scale of its facets: at
    /// the shadow terminator of a smooth-shaded mesh, whose facets block light its shading
    /// normals face, and at the centroid of a non-planar polygon, which lies off its triangles.
    /// The shadow map reads those points after the bias rule's normal offset
    /// (`src/scene/shadows.rs`), which clears the facets next to the point by design, so exact
    /// rays and the map disagree there for a reason that is neither; `shade verify` leaves
    /// those pixels out of the shadow rule's count (ray tracing's "shadow terminator problem").
    fn terminator(&self, id: u32, x: f64, y: f64) -> u64 {
        let (s, tri) = self.world.triangle(id);
        let surface = self.world.owner[id as usize].0;
        let points: Vec<glam::DVec3> = match s.mode {
            ShadingMode::Flat => vec![s.poly_center[tri.polygon as usize]],
            ShadingMode::Gouraud => tri.v.iter().map(|&v| s.positions[v as usize]).collect(),
            _ => vec![raster::at_point(&self.world, &self.screen, id, x, y).0],
        };
        let next_to = |j: u32| {
            let (owner, k) = self.world.owner[j as usize];
            if owner != surface {
                return false;
            }
            let other = &s.tris[k as usize];
            other.polygon == tri.polygon || other.v.iter().any(|v| tri.v.contains(v))
        };
        let mut bits = 0u64;
        for (i, light) in self.scene.lights.iter().enumerate().take(64) {
            if !light.shadows {
                continue;
            }
            let own = points.iter().any(|&e| {
                let (dir, range) = match light.kind {
                    crate::scene::LightKind::Directional { direction, .. } => {
                        (-direction, (1e-9, f64::INFINITY))
                    }
                    crate::scene::LightKind::Point { position, .. }
                    | crate::scene::LightKind::Spot { position, .. } => {
                        (position - e, (1e-9, 1.0 - 1e-9))
                    }
                };
                self.world
                    .bvh
                    .closest_hit(e, dir, range, |_, _| true)
                    .is_some_and(|(j, _)| next_to(j))
            });
            if own {
                bits |= 1 << i;
            }
        }
        bits
    }

    fn composite_of(&self, sh: &Shaded) -> DVec4 {
        encode_rgba(sh.mapped, 1.0, self.scene.image.encoding)
    }

    /// Triangle `id`'s value at pixel (px, py) (at its centre, on the triangle's plane), with
    /// its bound.
    pub fn sample(&self, id: u32, px: u32, py: u32) -> Sample {
        let (x, y) = (f64::from(px) + 0.5, f64::from(py) + 0.5);
        let duv = self.derivatives(id, px, py);
        let sh = self.shade_at(id, x, y, duv);
        let (s, _) = self.world.triangle(id);
        let image = &self.scene.image;
        // (c) The value's screen gradient on this surface, from points half a pixel either
        // side on the same triangle's plane (a central difference over one pixel).
        // A flat polygon without maps is one value: its gradient is 0 (the same sample four
        // times).
        let constant =
            s.mode == ShadingMode::Flat && (s.uvs.is_none() || s.material.maps.is_empty());
        let around = if constant {
            [sh.clone(), sh.clone(), sh.clone(), sh.clone()]
        } else {
            [(0.5, 0.0), (-0.5, 0.0), (0.0, 0.5), (0.0, -0.5)]
                .map(|(dx, dy)| self.shade_at(id, x + dx, y + dy, duv))
        };
        let grad = |f: &dyn Fn(&Shaded) -> DVec4| -> DVec4 {
            (f(&around[0]) - f(&around[1])).abs() + (f(&around[2]) - f(&around[3])).abs()
        };
        let gouraud_plain =
            s.mode == ShadingMode::Gouraud && (s.uvs.is_none() || s.material.maps.is_empty());
        let value = self.composite_of(&sh);
        let linear_error = sh.error + sh.texture.total() + sh.mapped.abs() * 4.0 * shading::ULP;
        let (base, e) = if gouraud_plain {
            (sh.mapped, linear_error)
        } else {
            (sh.sum, linear_error)
        };
        let enc = through_encoding(base, e, image.tone_map, image.encoding, !gouraud_plain);
        let geometric = grad(&|v| self.composite_of(v)) * SNAP_PX;
        let encoder = |c: f64| encoder_tolerance(c, image.encoding);
        let quantisation = DVec4::new(
            encoder(sh.mapped.x),
            encoder(sh.mapped.y),
            encoder(sh.mapped.z),
            QUANTISATION,
        );
        let bound = quantisation + enc.extend(0.0) + geometric.with_w(0.0);
        let terms = self
            .terms
            .iter()
            .map(|&t| {
                let (v, e) = term_value(&sh, t);
                let g = grad(&|s| term_value(s, t).0.extend(1.0)) * SNAP_PX;
                let b = e + v.abs() * HALF_ROUNDING + g.truncate();
                (v.extend(1.0), b.extend(0.0))
            })
            .collect();
        let visible = sh
            .visibility
            .iter()
            .take(64)
            .enumerate()
            .fold(0u64, |acc, (i, v)| acc | (u64::from(*v > 0.0) << i));
        Sample {
            composite: (value, bound),
            terms,
            visible,
            terminator: self.terminator(id, x, y),
            alpha: sh.alpha,
            linear: sh.mapped,
        }
    }

    /// The background's sample.
    pub fn background(&self) -> Sample {
        let image = &self.scene.image;
        let c = crate::lighting::tone_map(image.background, crate::scene::ToneMap::Clamp);
        Sample {
            composite: (
                encode_rgba(c, 1.0, image.encoding),
                DVec4::new(
                    encoder_tolerance(c.x, image.encoding),
                    encoder_tolerance(c.y, image.encoding),
                    encoder_tolerance(c.z, image.encoding),
                    QUANTISATION,
                ),
            ),
            terms: self
                .terms
                .iter()
                .map(|_| (DVec4::ZERO, DVec4::new(0.0, 0.0, 0.0, 1.0)))
                .collect(),
            visible: 0,
            terminator: 0,
            alpha: 1.0,
            linear: c,
        }
    }

    /// The whole pixel: the opaque surface's sample, with the blended layers over it.
    pub fn pixel(&self, cast: &Cast, px: u32, py: u32) -> Sample {
        if cast.undetermined {
            // Any value (coverage.rs: a sliver the snapping may collapse or flip).
            let any = (DVec4::ZERO, DVec4::splat(f64::INFINITY));
            let mut s = self.background();
            s.composite = any;
            s.terms = self.terms.iter().map(|_| any).collect();
            return s;
        }
        let mut out = match cast.hit {
            Some((id, _)) => self.sample(id, px, py),
            None => self.background(),
        };
        for &(id, _) in &cast.layers {
            let layer = self.sample(id, px, py);
            let a = layer.alpha.clamp(0.0, 1.0);
            let c = crate::lighting::composite(&[(0.0, layer.linear, a)], out.linear);
            out.linear = c;
            out.composite.0 = encode_rgba(c, 1.0, self.scene.image.encoding);
            // Each layer's colour and the target's rounding before the next (the target holds
            // 8 bits between draws).
            out.composite.1 += layer.composite.1 * a + DVec4::splat(QUANTISATION);
            for (t, l) in out.terms.iter_mut().zip(&layer.terms) {
                t.0 = l.0 * a + t.0 * (1.0 - a);
                t.1 = l.1 * a + t.1 * (1.0 - a);
            }
        }
        out
    }
}

fn rows<T: Send>(height: u32, f: impl Fn(u32) -> Vec<T> + Sync) -> Vec<T> {
    let f = &f;
    let chunks: Vec<Vec<T>> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..THREADS)
            .map(|k| {
                scope.spawn(move || {
                    let mut out = Vec::new();
                    let mut y = k as u32;
                    while y < height {
                        out.push((y, f(y)));
                        y += THREADS as u32;
                    }
                    out
                })
            })
            .collect();
        let mut all: Vec<(u32, Vec<T>)> = handles
            .into_iter()
            .flat_map(|h| h.join().unwrap_or_default())
            .collect();
        all.sort_by_key(|r| r.0);
        all.into_iter().map(|r| r.1).collect()
    });
    chunks.into_iter().flatten().collect()
}

/// Renders `scene`'s reference: the composite and each of `terms` (a [`Term::Composite`] among
/// them is ignored: the composite is always made).
///
/// # Errors
/// [`ReferenceError`] when a mesh cannot be loaded or a term names a missing light.
pub fn render(scene: &Scene, terms: &[Term]) -> Result<Reference, ReferenceError> {
    let count = scene.lights.len();
    for &term in terms {
        if let Some(i) = term.light().filter(|&i| i >= count) {
            return Err(ReferenceError::NoSuchLight {
                term,
                light: i + 1,
                count,
            });
        }
    }
    let terms: Vec<Term> = terms
        .iter()
        .copied()
        .filter(|t| *t != Term::Composite)
        .collect();
    let world = World::new(scene)?;
    let occluders =
        crate::import::occluders(scene).map_err(|e| ReferenceError::Mesh(e.to_string()))?;
    let screen = Screen::of(scene);
    // Blended objects are drawn back to front by their bounds' centre's distance.
    let mut blended: Vec<(f64, usize)> = world
        .surfaces
        .iter()
        .filter(|s| s.material.alpha_mode.blends())
        .map(|s| {
            let (lo, hi) = s.positions.iter().fold(
                (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
                |(lo, hi), p| (lo.min(*p), hi.max(*p)),
            );
            (
                (lo + hi).distance(scene.camera.eye * 2.0) * 0.5,
                s.object as usize,
            )
        })
        .collect();
    blended.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
    let mut blend_rank = vec![usize::MAX; scene.objects.len()];
    for (rank, (_, o)) in blended.iter().enumerate() {
        blend_rank[*o] = rank;
    }
    let ctx = Ctx {
        scene,
        world,
        occluders,
        screen,
        terms,
        blend_rank,
    };
    let (w, h) = (scene.image.width, scene.image.height);
    let casts: Vec<Cast> = rows(h, |py| {
        (0..w)
            .map(|px| ctx.cast(f64::from(px) + 0.5, f64::from(py) + 0.5))
            .collect()
    });
    let keys: Vec<Option<Key>> = casts.iter().map(|c| coverage::key(&ctx, c)).collect();
    let per: Vec<(Sample, Coverage, Vec<Sample>)> = rows(h, |py| {
        (0..w)
            .map(|px| {
                let i = (py * w + px) as usize;
                let sample = ctx.pixel(&casts[i], px, py);
                let (cov, others) = coverage::classify(&ctx, &casts, &keys, px, py);
                let alts = others
                    .iter()
                    .map(|c| ctx.pixel(c, px, py))
                    .collect::<Vec<_>>();
                (sample, cov, alts)
            })
            .collect()
    });
    let n = per.len();
    let mut composite = Plane {
        value: Vec::with_capacity(n),
        bound: Vec::with_capacity(n),
        alternatives: Vec::with_capacity(n),
    };
    let mut term_planes: Vec<Plane> = ctx.terms.iter().map(|_| Plane::default()).collect();
    let mut coverage = Vec::with_capacity(n);
    let mut visible = Vec::with_capacity(n);
    let mut terminator = Vec::with_capacity(n);
    for (sample, cov, alts) in per {
        composite.value.push(sample.composite.0);
        composite.bound.push(sample.composite.1);
        composite
            .alternatives
            .push(alts.iter().map(|a| a.composite).collect());
        for (k, plane) in term_planes.iter_mut().enumerate() {
            plane.value.push(sample.terms[k].0);
            plane.bound.push(sample.terms[k].1);
            plane
                .alternatives
                .push(alts.iter().map(|a| a.terms[k]).collect());
        }
        coverage.push(cov);
        visible.push(sample.visible);
        terminator.push(sample.terminator);
    }
    let hits = casts
        .iter()
        .map(|c| {
            c.hit.map(|(id, t)| {
                let (s, tri) = ctx.world.triangle(id);
                let (_, ccw) = raster::facing(&ctx.world, id, ctx.screen.eye);
                Hit {
                    object: s.object,
                    polygon: tri.polygon,
                    triangle: ctx.world.owner[id as usize].1,
                    depth: t,
                    front: ccw,
                }
            })
        })
        .collect();
    Ok(Reference {
        width: w,
        height: h,
        hits,
        coverage,
        composite,
        terms: ctx.terms.iter().copied().zip(term_planes).collect(),
        visible,
        terminator,
    })
}
