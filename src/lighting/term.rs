//! The terms of the equation, one at a time: what `shade render --terms`, the reference's term
//! images and `shade verify`'s explanations name.
//!
//! `I = I_a k_a + k_e + Σ_i I_pi f_at,i V_i [k_d (L_i·N) + k_s (R_i·V)^n]`: the ambient term
//! `I_a k_a`, the emission `k_e`, and per light `i` (an index into `Scene::lights`) its diffuse
//! term `I_pi f_at,i S_i V_i k_d (L_i·N)`, its specular term `I_pi f_at,i S_i V_i k_s (R_i·V)^n`
//! and its visibility `V_i` (1 lit, 0 in shadow; only for a light that casts shadows). Each term
//! carries the texture map of its factor (k_a, k_e, k_d, k_s). The composite is the whole
//! equation, tone mapped and encoded: what `shade render` writes.

use std::fmt;
use std::str::FromStr;

use crate::scene::Scene;

/// One term of the equation, or the whole of it.
#[non_exhaustive]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Term {
    /// The whole equation, tone mapped and encoded: the rendered image.
    Composite,
    /// `I_a k_a`.
    Ambient,
    /// `k_e`, the material's own light.
    Emission,
    /// `I_pi f_at,i S_i V_i k_d (L_i·N)` of light `i`.
    Diffuse(usize),
    /// `I_pi f_at,i S_i V_i k_s (R_i·V)^n` (or `(N·H)^n`) of light `i`.
    Specular(usize),
    /// The visibility `V_i` of light `i` (1 lit, 0 in shadow), for a light with shadows.
    Shadow(usize),
}

impl Term {
    /// The terms `scene` has, in the order of the equation: the composite, the ambient term
    /// where there is ambient light, the emission where a material emits, then per light its
    /// diffuse and specular terms (the specular term where some material has k_s) and its
    /// visibility where it casts shadows.
    #[must_use]
    pub fn of_scene(scene: &Scene) -> Vec<Term> {
        let mut terms = vec![Term::Composite];
        let used = || {
            scene
                .objects
                .iter()
                .filter_map(|o| scene.materials.get(o.material).map(|m| &m.1))
        };
        if scene.ambient.radiance() != glam::DVec3::ZERO {
            terms.push(Term::Ambient);
        }
        if used().any(|m| m.ke != glam::DVec3::ZERO || m.maps.ke.is_some()) {
            terms.push(Term::Emission);
        }
        let specular = used().any(|m| m.ks != glam::DVec3::ZERO);
        for (i, light) in scene.lights.iter().enumerate() {
            terms.push(Term::Diffuse(i));
            if specular {
                terms.push(Term::Specular(i));
            }
            if light.shadows {
                terms.push(Term::Shadow(i));
            }
        }
        terms
    }

    /// The light the term belongs to, if any.
    #[must_use]
    pub fn light(self) -> Option<usize> {
        match self {
            Term::Diffuse(i) | Term::Specular(i) | Term::Shadow(i) => Some(i),
            _ => None,
        }
    }

    /// A file stem for the term's image: `composite`, `ambient`, `emission`, `diffuse_1`,
    /// `specular_1`, `shadow_1` (lights numbered from 1, as [`Display`](fmt::Display) does).
    #[must_use]
    pub fn file_stem(self) -> String {
        match self {
            Term::Composite => "composite".into(),
            Term::Ambient => "ambient".into(),
            Term::Emission => "emission".into(),
            Term::Diffuse(i) => format!("diffuse_{}", i + 1),
            Term::Specular(i) => format!("specular_{}", i + 1),
            Term::Shadow(i) => format!("shadow_{}", i + 1),
        }
    }

    /// The term in words, naming its light's kind: `specular of light 1 (spot)`.
    #[must_use]
    pub fn describe(self, scene: &Scene) -> String {
        let kind = |i: usize| {
            scene
                .lights
                .get(i)
                .map_or("missing", |l| l.kind_name())
                .to_owned()
        };
        match self {
            Term::Diffuse(i) => format!("diffuse of light {} ({})", i + 1, kind(i)),
            Term::Specular(i) => format!("specular of light {} ({})", i + 1, kind(i)),
            Term::Shadow(i) => format!("shadow of light {} ({})", i + 1, kind(i)),
            other => other.to_string(),
        }
    }
}

impl fmt::Display for Term {
    /// `composite`, `ambient`, `emission`, `diffuse of light 1`, `specular of light 1`,
    /// `shadow of light 1`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Term::Composite => f.write_str("composite"),
            Term::Ambient => f.write_str("ambient"),
            Term::Emission => f.write_str("emission"),
            Term::Diffuse(i) => write!(f, "diffuse of light {}", i + 1),
            Term::Specular(i) => write!(f, "specular of light {}", i + 1),
            Term::Shadow(i) => write!(f, "shadow of light {}", i + 1),
        }
    }
}

/// A term that cannot be read from text: what [`Term::from_str`] accepts is its message.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "unknown term `{0}`: expected composite, ambient, emission, diffuse_N, specular_N or \
     shadow_N (N a light's number, from 1)"
)]
pub struct TermParseError(pub String);

impl FromStr for Term {
    type Err = TermParseError;

    /// The inverse of [`Term::file_stem`].
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let bad = || TermParseError(s.to_owned());
        let numbered = |rest: &str| -> Result<usize, TermParseError> {
            match rest.parse::<usize>() {
                Ok(n) if n >= 1 => Ok(n - 1),
                _ => Err(bad()),
            }
        };
        match s {
            "composite" => Ok(Term::Composite),
            "ambient" => Ok(Term::Ambient),
            "emission" => Ok(Term::Emission),
            _ => {
                if let Some(rest) = s.strip_prefix("diffuse_") {
                    numbered(rest).map(Term::Diffuse)
                } else if let Some(rest) = s.strip_prefix("specular_") {
                    numbered(rest).map(Term::Specular)
                } else if let Some(rest) = s.strip_prefix("shadow_") {
                    numbered(rest).map(Term::Shadow)
                } else {
                    Err(bad())
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_stems_round_trip_and_number_lights_from_one() {
        for t in [
            Term::Composite,
            Term::Ambient,
            Term::Emission,
            Term::Diffuse(0),
            Term::Specular(2),
            Term::Shadow(11),
        ] {
            assert_eq!(t.file_stem().parse::<Term>(), Ok(t));
        }
        assert_eq!(Term::Specular(0).file_stem(), "specular_1");
        for bad in [
            "",
            "diffuse",
            "diffuse_0",
            "diffuse_x",
            "Ambient",
            "shadow_-1",
        ] {
            assert!(bad.parse::<Term>().is_err(), "{bad}");
        }
    }

    #[test]
    fn a_scene_lists_the_terms_it_has() {
        use crate::scene::{Light, MeshSource, Object};
        let mut shadowed = Light::point(glam::DVec3::new(1.0, 2.0, 3.0));
        shadowed.shadows = true;
        let scene = Scene::new()
            .light(Light::spot(glam::DVec3::Y, glam::DVec3::NEG_Y, 30.0))
            .light(shadowed)
            .object(Object::new(MeshSource::sphere(8)));
        let terms = Term::of_scene(&scene);
        assert_eq!(terms[0], Term::Composite);
        assert!(terms.contains(&Term::Diffuse(0)));
        assert!(terms.contains(&Term::Shadow(1)));
        assert!(!terms.contains(&Term::Shadow(0)));
        let described = Term::Specular(0).describe(&scene);
        assert_eq!(described, "specular of light 1 (spot)");
    }
}
