//! The test's side of the one oracle, `shade::reference`: a GPU image against a scene's
//! reference, within the reference's bound (as `shade verify` compares), and within the
//! tolerance a test held pixels to when it had an oracle of its own.

use glam::DVec3;
use shade::reference::{Coverage, Reference};
use shade::scene::Scene;

use super::Comparison;

/// `scene`'s f64 reference (`shade::reference`, the one oracle), its composite only.
pub fn reference_of(scene: &Scene) -> Reference {
    shade::reference::render(scene, &[]).unwrap_or_else(|e| panic!("{e}"))
}

/// `image` (an 8-bit render) against the composite of `reference`, pixel by pixel within the
/// reference's own bound (an edge pixel: within that of any surface that may own it), by the
/// comparison `shade verify` makes.
pub fn against(image: &image::RgbaImage, reference: &Reference) -> shade::verify::PlaneFigures {
    let r = reference;
    assert_eq!(
        image.dimensions(),
        (r.width, r.height),
        "image and reference sizes"
    );
    let none = vec![false; r.hits.len()];
    let pixels = shade::verify::Pixels {
        width: r.width,
        height: r.height,
        hits: &r.hits,
        coverage: &r.coverage,
        textured: &none,
        excluded: &none,
    };
    shade::verify::compare_plane(
        "composite",
        "composite",
        &r.composite,
        &shade::verify::levels(image),
        &pixels,
        1.0,
    )
}

/// `image` against the composite of `reference` (of a scene with linear encoding, whose levels
/// are the linear value × 255) within `tolerance` (1/255) on its interior pixels: those the
/// reference finds [`Coverage::Interior`] and whose 3×3 neighbourhood has no jump over 0.1 in
/// it (a hard spot edge, a nearest-filtered texel's edge: f32 and f64 may fall on different
/// sides), as [`compare_linear`](super::compare_linear) chooses them.
pub fn within_tolerance(
    image: &image::RgbaImage,
    reference: &Reference,
    tolerance: f64,
) -> Comparison {
    let w = reference.width;
    let values: Vec<DVec3> = reference
        .composite
        .value
        .iter()
        .map(|v| v.truncate() / 255.0)
        .collect();
    super::compare_linear_where(image, &values, tolerance, |x, y| {
        reference.coverage[(y * w + x) as usize] == Coverage::Interior
    })
}

/// How `image` compares with `reference`: within its bound ([`against`]), and within
/// `tolerance` (1/255) of its value on interior pixels ([`within_tolerance`]): the tolerance
/// a test held pixels to when it had an oracle of its own, so that it is no weaker where the
/// reference's bound is looser (texture filtering, whose derived bound reaches a few levels).
/// For a scene with linear encoding.
pub struct Matched {
    /// Within the bound.
    pub bound: shade::verify::PlaneFigures,
    /// Within the tolerance.
    pub tolerance: Comparison,
}

impl Matched {
    /// `image` against `reference`.
    pub fn of(image: &image::RgbaImage, reference: &Reference, tolerance: f64) -> Matched {
        Matched {
            bound: against(image, reference),
            tolerance: within_tolerance(image, reference, tolerance),
        }
    }

    /// Pixels beyond the bound or the tolerance (some may be both).
    pub fn over(&self) -> usize {
        self.bound.over as usize + self.tolerance.over
    }

    /// Both figures in words.
    pub fn describe(&self) -> String {
        format!("{}; {:?}", figures(&self.bound), self.tolerance)
    }
}

/// Asserts that `image` matches `scene`'s reference ([`Matched`]) with more than `interior`
/// pixels compared with the tolerance, naming `what`.
pub fn assert_matched(
    what: &str,
    image: &image::RgbaImage,
    scene: &Scene,
    tolerance: f64,
    interior: usize,
) {
    let m = Matched::of(image, &reference_of(scene), tolerance);
    assert!(m.over() == 0, "{what}: {}", m.describe());
    assert!(
        m.tolerance.compared > interior,
        "{what}: too few interior pixels: {}",
        m.describe()
    );
}

/// Figures of [`against`] in words, for assertion messages.
pub fn figures(f: &shade::verify::PlaneFigures) -> String {
    format!(
        "{} of {} pixels over their bound (worst {:?}; bound median {:.2}, max {:.2})",
        f.over, f.compared, f.worst, f.typical_bound, f.max_bound
    )
}
