//! A verdict from a reference and the GPU's images: the shadow rule of each shadow-mapped light
//! first (which pixels its map disagrees on), then the composite and each term by value with
//! those pixels left out.

use glam::DVec4;

use super::compare::{compare_plane, levels, linear, Pixels};
use super::explain::{guilty, sentence};
use super::shadow_limits::shadow_limit;
use super::verdict::{ShadowFigures, Verdict};
use super::VerifyError;
use crate::lighting::Term;
use crate::reference::{Coverage, Plane, Reference};
use crate::scene::Scene;

/// A pixel is wrongly shadowed where the map's visibility and the exact one differ by more than
/// this: on the other side of the shadow's edge (for a filtered map, past the middle of its
/// penumbra), not merely softened.
pub const WRONG_VISIBILITY: f64 = 0.5;

/// A light matters at a pixel (its shadow can make the pixel wrong) where its diffuse plus
/// specular term, with or without the shadow, exceeds this: 2/255, the `shade report` shadow
/// rows' threshold of a wrong pixel.
const MATTERS: f64 = 2.0 / 255.0;

/// The GPU's images of a scene: the composite as `shade render` writes it, and term images.
#[derive(Debug, Clone)]
pub struct Rendered {
    /// The composite, 8-bit.
    pub composite: image::RgbaImage,
    /// Term images, linear.
    pub terms: Vec<(Term, image::Rgba32FImage)>,
}

impl Rendered {
    /// The GPU's image of `term`.
    #[must_use]
    pub fn term(&self, term: Term) -> Option<&image::Rgba32FImage> {
        self.terms.iter().find(|(t, _)| *t == term).map(|(_, i)| i)
    }
}

fn plane(reference: &Reference, term: Term) -> Option<&Plane> {
    reference
        .terms
        .iter()
        .find(|(t, _)| *t == term)
        .map(|(_, p)| p)
}

/// Per pixel: whether the factor of `term` has a texture map on the object hit.
fn textured(scene: &Scene, reference: &Reference, term: Term) -> Vec<bool> {
    reference
        .hits
        .iter()
        .map(|hit| {
            let Some(hit) = hit else { return false };
            let Some(object) = scene.objects.get(hit.object as usize) else {
                return false;
            };
            let Some((_, m)) = scene.materials.get(object.material) else {
                return false;
            };
            let maps = &m.maps;
            match term {
                Term::Ambient => maps.ka.is_some(),
                Term::Emission => maps.ke.is_some(),
                Term::Diffuse(_) => maps.kd.is_some(),
                Term::Specular(_) => maps.ks.is_some(),
                Term::Shadow(_) => false,
                _ => maps.ka.is_some() || maps.kd.is_some() || maps.ks.is_some(),
            }
        })
        .collect()
}

/// The shadow rule of light `i`, and the pixels its map disagrees on.
fn shadow_rule(
    scene: &Scene,
    reference: &Reference,
    rendered: &Rendered,
    i: usize,
) -> Option<(ShadowFigures, Vec<bool>)> {
    let exact = plane(reference, Term::Shadow(i))?;
    let gpu = linear(rendered.term(Term::Shadow(i))?);
    let n = gpu.len().min(exact.value.len());
    // The light's diffuse plus specular, reference and GPU, where both were rendered.
    let lit = |term: Term| -> (Vec<DVec4>, Vec<DVec4>) {
        let r = plane(reference, term)
            .map(|p| p.value.clone())
            .unwrap_or_default();
        let g = rendered.term(term).map(linear).unwrap_or_default();
        (r, g)
    };
    let (rd, gd) = lit(Term::Diffuse(i));
    let (rs, gs) = lit(Term::Specular(i));
    let known = !rd.is_empty() && !gd.is_empty();
    let at = |v: &[DVec4], p: usize| v.get(p).map_or(0.0, |c| c.truncate().max_element());
    let mut f = ShadowFigures {
        light: i,
        name: Term::Shadow(i).describe(scene),
        judged: 0,
        terminator: 0,
        edge_band: 0,
        disagree: 0,
        wrong: 0,
        fraction: 0.0,
        limit: 0.0,
        source: String::new(),
        region: None,
    };
    let limit = shadow_limit(&scene.lights[i], &scene.shadows);
    f.limit = limit.fraction;
    f.source = limit.source;
    let occluders = crate::import::occluders(scene).ok();
    let band = occluders
        .as_ref()
        .map(|o| super::shadow_band::Band::new(scene, &scene.lights[i], o));
    let mut mask = vec![false; reference.hits.len()];
    for p in 0..n {
        if reference.hits[p].is_none() {
            continue;
        }
        let dv = (gpu[p].x - exact.value[p].x).abs();
        // The reference's composite and terms hold exact visibility: where the map's differs
        // at all (beyond f32 rounding), even within the visibility's own bound (a penumbra's
        // fringe), their values cannot be compared, and the shadow rule judges the pixel.
        if dv.is_nan() || dv > f64::from(f32::EPSILON) {
            mask[p] = true;
            f.disagree += 1;
        }
        if reference.coverage.get(p) == Some(&Coverage::Edge) {
            continue;
        }
        // On the light's shadow terminator the mesh's facets and its shading normals disagree
        // about the side that faces the light: exact rays and the map's normal offset read it
        // differently by design (Reference::terminator). Left out of the count, as edges are.
        if i < 64 && reference.terminator.get(p).is_some_and(|t| t >> i & 1 == 1) {
            f.terminator += 1;
            continue;
        }
        f.judged += 1;
        let matters = !known || (at(&rd, p) + at(&rs, p)).max(at(&gd, p) + at(&gs, p)) > MATTERS;
        if (dv.is_nan() || dv > WRONG_VISIBILITY) && matters {
            // Within the map's edge band (shadow_band.rs) either side is the map's to give.
            if let (Some(band), Some(hit)) = (&band, reference.hits[p]) {
                let (x, y) = (
                    (p % reference.width as usize) as u32,
                    (p / reference.width as usize) as u32,
                );
                let (eye, dir) = scene
                    .camera
                    .pixel_ray(x, y, reference.width, reference.height);
                if band.holds(eye + dir * hit.depth) {
                    f.edge_band += 1;
                    continue;
                }
            }
            f.wrong += 1;
            let (x, y) = (
                (p % reference.width as usize) as u32,
                (p / reference.width as usize) as u32,
            );
            f.region = Some(match f.region {
                None => [x, y, x, y],
                Some([x0, y0, x1, y1]) => [x0.min(x), y0.min(y), x1.max(x), y1.max(y)],
            });
        }
    }
    f.fraction = if f.judged == 0 {
        0.0
    } else {
        f.wrong as f64 / f.judged as f64
    };
    Some((f, mask))
}

fn pixels<'a>(reference: &'a Reference, textured: &'a [bool], excluded: &'a [bool]) -> Pixels<'a> {
    Pixels {
        width: reference.width,
        height: reference.height,
        hits: &reference.hits,
        coverage: &reference.coverage,
        textured,
        excluded,
    }
}

/// Judges the GPU's images against `reference`.
///
/// # Errors
/// [`VerifyError::Size`] when an image is not the reference's size.
pub fn judge(
    scene: &Scene,
    reference: &Reference,
    rendered: &Rendered,
) -> Result<Verdict, VerifyError> {
    let want = (reference.width, reference.height);
    let size = |what: String, got: (u32, u32)| -> Result<(), VerifyError> {
        if got == want {
            Ok(())
        } else {
            Err(VerifyError::Size { what, got, want })
        }
    };
    size("composite".into(), rendered.composite.dimensions())?;
    for (t, image) in &rendered.terms {
        size(format!("{t} image"), image.dimensions())?;
    }
    let n = (want.0 as usize) * (want.1 as usize);
    let mut shadows = Vec::new();
    let mut masks: Vec<(usize, Vec<bool>)> = Vec::new();
    for (i, light) in scene.lights.iter().enumerate() {
        if light.shadows {
            if let Some((f, mask)) = shadow_rule(scene, reference, rendered, i) {
                shadows.push(f);
                masks.push((i, mask));
            }
        }
    }
    let mut any = vec![false; n];
    for (_, m) in &masks {
        for (a, b) in any.iter_mut().zip(m) {
            *a |= *b;
        }
    }
    let none = vec![false; n];
    let tex = textured(scene, reference, Term::Composite);
    let composite = compare_plane(
        "composite",
        "composite",
        &reference.composite,
        &levels(&rendered.composite),
        &pixels(reference, &tex, &any),
        1.0,
    );
    let mut terms = Vec::new();
    for (term, image) in &rendered.terms {
        if matches!(term, Term::Shadow(_)) {
            continue;
        }
        let Some(p) = plane(reference, *term) else {
            continue;
        };
        let excluded = term
            .light()
            .and_then(|i| masks.iter().find(|(l, _)| *l == i))
            .map_or(&none, |(_, m)| m);
        let tex = textured(scene, reference, *term);
        terms.push(compare_plane(
            &term.file_stem(),
            &term.describe(scene),
            p,
            &linear(image),
            &pixels(reference, &tex, excluded),
            255.0,
        ));
    }
    for t in &mut terms {
        t.over_where_composite_fails = t
            .over_mask
            .iter()
            .zip(&composite.over_mask)
            .filter(|(a, b)| **a && **b)
            .count() as u64;
    }
    let passed = composite.passed() && shadows.iter().all(ShadowFigures::passed);
    let mut verdict = Verdict {
        width: want.0,
        height: want.1,
        passed,
        composite,
        terms,
        shadows,
        guilty: Vec::new(),
        sentence: String::new(),
    };
    verdict.guilty = guilty(&verdict);
    verdict.sentence = sentence(&verdict);
    Ok(verdict)
}
