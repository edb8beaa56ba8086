//! The images a failed verification leaves for people to look at ([`Verification::artefacts`]):
//! the GPU's and the reference's composite and their heat map, and the same three images of
//! each guilty term, with the file names `shade verify` and [`crate::golden::Checker::verify`]
//! both give them. Writing them is the caller's: the CLI stops at a failed write, a test logs it.

use image::RgbaImage;

use super::{heat_map, levels, linear, term_png, Verification};
use crate::lighting::Term;

/// One image and its file name in the output folder.
#[derive(Debug, Clone)]
pub struct Artefact {
    /// `NAME.actual.png`, `NAME.diffuse_1.heat.png`, ….
    pub file: String,
    /// The picture.
    pub image: RgbaImage,
}

/// The three images of one guilty term.
#[derive(Debug, Clone)]
pub struct TermArtefacts {
    /// The term.
    pub term: Term,
    /// The term in words ("specular of light 1 (spot)").
    pub name: String,
    /// The GPU's image of the term (`NAME.STEM.gpu.png`).
    pub gpu: Artefact,
    /// The reference's (`NAME.STEM.reference.png`).
    pub reference: Artefact,
    /// Their heat map against the term's bound (`NAME.STEM.heat.png`).
    pub heat: Artefact,
}

/// Every image of a failed verification.
#[derive(Debug, Clone)]
pub struct Artefacts {
    /// The GPU's composite, as rendered (`NAME.actual.png`).
    pub actual: Artefact,
    /// The reference's composite (`NAME.reference.png`).
    pub reference: Artefact,
    /// Their heat map against the composite's bound (`NAME.diff.png`).
    pub diff: Artefact,
    /// Each guilty term's images, in the verdict's order.
    pub terms: Vec<TermArtefacts>,
}

impl Verification {
    /// The images of this verification under the case name `name`. Guilty terms whose GPU
    /// image or reference plane was not rendered are left out.
    #[must_use]
    pub fn artefacts(&self, name: &str) -> Artefacts {
        let r = &self.reference;
        let (w, h) = (r.width, r.height);
        let named = |file: String, image: RgbaImage| Artefact { file, image };
        let terms = self
            .verdict
            .guilty
            .iter()
            .filter_map(|stem| {
                let term = stem.parse::<Term>().ok()?;
                let image = self.rendered.term(term)?;
                let (_, plane) = r.terms.iter().find(|(t, _)| *t == term)?;
                let values = linear(image);
                let file = |what: &str| format!("{name}.{stem}.{what}.png");
                Some(TermArtefacts {
                    term,
                    name: self
                        .verdict
                        .figures(term)
                        .map_or_else(|| term.to_string(), |f| f.name.clone()),
                    gpu: named(file("gpu"), term_png(&values, w, h, 1.0)),
                    reference: named(file("reference"), term_png(&plane.value, w, h, 1.0)),
                    heat: named(file("heat"), heat_map(&values, plane, w, h, 255.0)),
                })
            })
            .collect();
        Artefacts {
            actual: named(
                format!("{name}.actual.png"),
                self.rendered.composite.clone(),
            ),
            reference: named(
                format!("{name}.reference.png"),
                term_png(&r.composite.value, w, h, 1.0 / 255.0),
            ),
            diff: named(
                format!("{name}.diff.png"),
                heat_map(&levels(&self.rendered.composite), &r.composite, w, h, 1.0),
            ),
            terms,
        }
    }
}
