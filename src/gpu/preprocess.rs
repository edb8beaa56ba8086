//! The shader preprocessor: `//#if FEATURE` … `//#endif` blocks, nested as needed, kept only in
//! variants that have the feature.
//!
//! Why this mechanism: the directives are WGSL comments, so every file in `shaders/` is, as
//! written, the general shader with every feature (it parses and validates with naga on its own,
//! and is what `--uber` renders with); a variant only deletes lines, so its line numbers stay
//! close to the file's and no code is generated from strings. Structural features (light kinds,
//! specular form, shading mode, bindings) are removed here at the source level — naga does not
//! remove dead branches, and a binding used only in a dead branch would still be required —
//! while numeric knobs (light-loop bounds) are `override` constants set per pipeline.

use std::collections::BTreeSet;

/// Every feature name the shaders may test; a directive naming anything else is an error.
pub const KNOWN_FEATURES: &[&str] = &[
    "lights",
    "lights_overflow",
    "ambient",
    "directional",
    "directional_single",
    "directional_many",
    "point",
    "point_single",
    "point_many",
    "spot",
    "spot_single",
    "spot_many",
    "positional",
    "attenuation",
    "spot_smooth",
    "specular",
    "specular_phong",
    "specular_blinn",
    "two_sided",
    "geometric_normal",
    "vertex_color",
    "tone_clamp",
    "tone_reinhard",
    "mode_flat",
    "mode_gouraud",
    "mode_phong",
    "target_half",
    "target_bits",
];

/// A malformed directive.
#[non_exhaustive]
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum PreprocessError {
    /// `//#if` names a feature not in [`KNOWN_FEATURES`].
    #[error("line {line}: unknown feature `{feature}` in //#if")]
    UnknownFeature {
        /// 1-based line.
        line: usize,
        /// The name.
        feature: String,
    },
    /// `//#endif` without `//#if`.
    #[error("line {line}: //#endif without //#if")]
    UnmatchedEndif {
        /// 1-based line.
        line: usize,
    },
    /// `//#if` never closed.
    #[error("line {line}: //#if {feature} is never closed")]
    Unclosed {
        /// 1-based line of the `//#if`.
        line: usize,
        /// Its feature.
        feature: String,
    },
    /// A line starting with `//#` that is neither directive.
    #[error("line {line}: unknown directive `{text}` (only //#if FEATURE and //#endif)")]
    UnknownDirective {
        /// 1-based line.
        line: usize,
        /// The line.
        text: String,
    },
}

/// Keeps the blocks whose features are in `enabled`; directive lines themselves are dropped.
///
/// ```
/// use shade::gpu::preprocess::specialise;
/// let src = "a\n//#if spot\nb\n//#endif\nc\n";
/// assert_eq!(specialise(src, &["spot"].into_iter().collect()).unwrap(), "a\nb\nc\n");
/// assert_eq!(specialise(src, &Default::default()).unwrap(), "a\nc\n");
/// ```
///
/// # Errors
/// [`PreprocessError`] for an unknown feature or directive, or unbalanced blocks.
pub fn specialise(source: &str, enabled: &BTreeSet<&str>) -> Result<String, PreprocessError> {
    let mut out = String::with_capacity(source.len());
    // One entry per open block: (line, feature, whether this block is kept).
    let mut stack: Vec<(usize, &str, bool)> = Vec::new();
    for (i, line) in source.lines().enumerate() {
        let n = i + 1;
        let t = line.trim();
        if let Some(rest) = t.strip_prefix("//#") {
            if let Some(feature) = rest.strip_prefix("if ") {
                let feature = feature.trim();
                if !KNOWN_FEATURES.contains(&feature) {
                    return Err(PreprocessError::UnknownFeature {
                        line: n,
                        feature: feature.to_string(),
                    });
                }
                stack.push((n, feature, enabled.contains(feature)));
            } else if rest.trim() == "endif" {
                stack
                    .pop()
                    .ok_or(PreprocessError::UnmatchedEndif { line: n })?;
            } else {
                return Err(PreprocessError::UnknownDirective {
                    line: n,
                    text: t.to_string(),
                });
            }
            continue;
        }
        if stack.iter().all(|(_, _, keep)| *keep) {
            out.push_str(line);
            out.push('\n');
        }
    }
    match stack.pop() {
        Some((line, feature, _)) => Err(PreprocessError::Unclosed {
            line,
            feature: feature.to_string(),
        }),
        None => Ok(out),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn set<'a>(f: &[&'a str]) -> BTreeSet<&'a str> {
        f.iter().copied().collect()
    }

    #[test]
    fn nested_blocks_need_every_feature() {
        let src = "0\n//#if spot\n1\n  //#if spot_smooth\n2\n  //#endif\n3\n//#endif\n4\n";
        assert_eq!(
            specialise(src, &set(&["spot", "spot_smooth"])).unwrap(),
            "0\n1\n2\n3\n4\n"
        );
        assert_eq!(specialise(src, &set(&["spot"])).unwrap(), "0\n1\n3\n4\n");
        assert_eq!(specialise(src, &set(&["spot_smooth"])).unwrap(), "0\n4\n");
    }

    #[test]
    fn malformed_directives_are_errors() {
        assert_eq!(
            specialise("//#if sopt\n//#endif\n", &set(&[])),
            Err(PreprocessError::UnknownFeature {
                line: 1,
                feature: "sopt".into()
            })
        );
        assert_eq!(
            specialise("//#endif\n", &set(&[])),
            Err(PreprocessError::UnmatchedEndif { line: 1 })
        );
        assert!(matches!(
            specialise("//#if spot\n", &set(&[])),
            Err(PreprocessError::Unclosed { line: 1, .. })
        ));
        assert!(matches!(
            specialise("//#else\n", &set(&[])),
            Err(PreprocessError::UnknownDirective { .. })
        ));
    }

    #[test]
    fn every_directive_in_the_shaders_is_well_formed_and_every_feature_is_used() {
        let all: BTreeSet<&str> = KNOWN_FEATURES.iter().copied().collect();
        let mut used = BTreeSet::new();
        for (name, src) in super::super::shader::WGSL_FILES {
            specialise(src, &all).unwrap_or_else(|e| panic!("{name}: {e}"));
            for line in src.lines() {
                if let Some(f) = line.trim().strip_prefix("//#if ") {
                    used.insert(f.trim());
                }
            }
        }
        assert_eq!(
            used, all,
            "features declared but never tested, or the reverse"
        );
    }
}
