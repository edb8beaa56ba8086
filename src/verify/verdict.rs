//! What verify found: figures per compared plane (the composite, each term), per shadowed light,
//! and the sentence that explains a failure. Serialises to JSON (`NAME.verdict.json`).

use serde::{Deserialize, Serialize};

use crate::lighting::Term;
use crate::reference::Coverage;

/// What kind of failure a plane shows.
#[non_exhaustive]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FailureKind {
    /// Most failing pixels lie on an edge or footprint, or where the reference saw another
    /// surface or the background: what is drawn where, not how it is lit.
    Coverage,
    /// The surface is right but its value is not: the equation's evaluation.
    Shading,
    /// Most failing pixels are textured on the term's factor.
    TextureFiltering,
    /// A shadow map wrongly shadows more pixels than `shade report` measured for its settings.
    Shadowing,
}

impl FailureKind {
    /// The kind in words.
    #[must_use]
    pub fn word(self) -> &'static str {
        match self {
            FailureKind::Coverage => "coverage",
            FailureKind::Shading => "shading",
            FailureKind::TextureFiltering => "texture filtering",
            FailureKind::Shadowing => "shadowing",
        }
    }
}

/// The worst pixel of a plane.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Worst {
    /// Column.
    pub x: u32,
    /// Row.
    pub y: u32,
    /// GPU − reference in its worst channel, 1/255 units.
    pub delta: f64,
    /// The bound there, 1/255 units.
    pub bound: f64,
    /// The pixel's coverage.
    pub coverage: CoverageName,
}

/// The figures of one compared plane, in 1/255 units.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlaneFigures {
    /// The term's file stem (`composite`, `specular_1`, …: [`Term::file_stem`]).
    pub term: String,
    /// The term in words (`specular of light 1 (spot)`).
    pub name: String,
    /// Pixels compared.
    pub compared: u64,
    /// Pixels over their bound.
    pub over: u64,
    /// Pixels left out (a shadow map disagreeing with exact visibility there).
    pub excluded: u64,
    /// Of `over`, those on an edge or footprint, or on the reference's background.
    pub over_on_edges: u64,
    /// Of `over`, those textured on the term's factor.
    pub over_textured: u64,
    /// The pixel furthest beyond its bound.
    pub worst: Option<Worst>,
    /// The median bound of the compared pixels.
    pub typical_bound: f64,
    /// The largest finite bound of the compared pixels.
    pub max_bound: f64,
    /// Where the failing pixels are, `[x0, y0, x1, y1]` inclusive.
    pub region: Option<[u32; 4]>,
    /// What kind of failure it is, when it fails.
    pub kind: Option<FailureKind>,
    /// Of `over`, those where the composite fails too (for a term; what makes it guilty).
    #[serde(default)]
    pub over_where_composite_fails: u64,
    /// Per pixel: over its bound (not serialised).
    #[serde(skip)]
    pub over_mask: Vec<bool>,
}

impl PlaneFigures {
    /// Empty figures of `term` (a file stem) named `name`.
    #[must_use]
    pub fn new(term: &str, name: &str) -> PlaneFigures {
        PlaneFigures {
            term: term.to_owned(),
            name: name.to_owned(),
            compared: 0,
            over: 0,
            excluded: 0,
            over_on_edges: 0,
            over_textured: 0,
            worst: None,
            typical_bound: 0.0,
            max_bound: 0.0,
            region: None,
            kind: None,
            over_where_composite_fails: 0,
            over_mask: Vec::new(),
        }
    }

    /// The term compared.
    #[must_use]
    pub fn term(&self) -> Option<Term> {
        self.term.parse().ok()
    }

    /// Whether every compared pixel is within its bound.
    #[must_use]
    pub fn passed(&self) -> bool {
        self.over == 0
    }
}

/// The shadow rule's figures of one shadow-mapped light.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShadowFigures {
    /// The light's index in `Scene::lights`.
    pub light: usize,
    /// `shadow of light 1 (spot)`.
    pub name: String,
    /// Pixels judged: those the reference hit (not on an edge, not on the terminator).
    pub judged: u64,
    /// Pixels on the light's shadow terminator
    /// ([`Reference::terminator`](crate::reference::Reference::terminator)), not judged.
    pub terminator: u64,
    /// Pixels wrongly shadowed within the map's edge band (`shadow_band.rs`: where the bias
    /// rule, the filter and the texel grid let the map put the edge), not counted as wrong.
    pub edge_band: u64,
    /// Pixels where the map's visibility differs from exact visibility beyond its bound: left
    /// out of the value comparisons of the composite and of this light's terms.
    pub disagree: u64,
    /// Pixels wrongly shadowed: |V_gpu − V_exact| > 0.5.
    pub wrong: u64,
    /// `wrong / judged`.
    pub fraction: f64,
    /// The limit that applies ([`shadow_limit`](super::shadow_limit)).
    pub limit: f64,
    /// Where the limit comes from.
    pub source: String,
    /// Where the wrong pixels are.
    pub region: Option<[u32; 4]>,
}

impl ShadowFigures {
    /// Whether the light wrongly shadows no more than its limit.
    #[must_use]
    pub fn passed(&self) -> bool {
        self.fraction <= self.limit
    }
}

/// What verify found for one scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Verdict {
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// Whether the scene passes: the composite within its bounds, and every shadow rule. (The
    /// terms explain a failure; they do not make one.)
    pub passed: bool,
    /// The composite's figures (8-bit levels).
    pub composite: PlaneFigures,
    /// Each compared term's figures (linear × 255), in the equation's order; empty where the
    /// composite passed and the terms were not rendered.
    pub terms: Vec<PlaneFigures>,
    /// The shadow rule of each shadow-mapped light.
    pub shadows: Vec<ShadowFigures>,
    /// The terms to blame, as file stems, worst first.
    pub guilty: Vec<String>,
    /// One sentence: `passed: …` or what failed, term by term.
    pub sentence: String,
}

impl Verdict {
    /// The figures of the plane of `term`.
    #[must_use]
    pub fn figures(&self, term: Term) -> Option<&PlaneFigures> {
        let stem = term.file_stem();
        std::iter::once(&self.composite)
            .chain(&self.terms)
            .find(|f| f.term == stem)
    }

    /// The verdict as pretty JSON.
    #[must_use]
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"))
    }
}

/// A pixel's coverage, as the figures name it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CoverageName {
    /// [`Coverage::Interior`].
    Interior,
    /// [`Coverage::Footprint`].
    Footprint,
    /// [`Coverage::Edge`].
    Edge,
}

impl CoverageName {
    pub(crate) fn of(c: Coverage) -> CoverageName {
        match c {
            Coverage::Interior => CoverageName::Interior,
            Coverage::Footprint => CoverageName::Footprint,
            Coverage::Edge => CoverageName::Edge,
        }
    }
}
