//! The shader preprocessor: `//#if CONDITION` … (`//#else` …) `//#endif` blocks, nested as
//! needed, kept only in variants whose features satisfy the condition. A condition is one feature,
//! `!feature`, or several of those joined by `||`.
//!
//! Why this mechanism: the directives are WGSL comments, so every file in `shaders/` parses as it
//! is, and the general shader is the files with every feature on; a variant only blanks lines
//! (directives and the lines of dropped blocks become empty lines), so a line of a variant is the
//! same line of the file and naga's errors point at the file's own lines. No code is generated
//! from strings. Structural features (light kinds, specular form, shading mode, bindings, the
//! target) are removed here at the source level: naga does not remove dead branches, and a binding
//! used only in a dead branch would still be required.

use std::collections::BTreeSet;

/// Every feature name the shaders may test; a directive naming anything else is an error.
pub const KNOWN_FEATURES: &[&str] = &[
    "shadows",
    "shadow_pcf",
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
    "attenuation",
    "spot_smooth",
    "specular",
    "diffuse",
    "specular_phong",
    "specular_blinn",
    "two_sided",
    "geometric_normal",
    "vertex_color",
    "screen",
    "map_ka",
    "map_kd",
    "map_ks",
    "map_ke",
    "textured",
    "emissive",
    "alpha_mask",
    "alpha_blend",
    "normal_map",
    "tone_clamp",
    "tone_reinhard",
    "mode_flat",
    "mode_gouraud",
    "mode_phong",
    "target_half",
    "target_bits",
    "term_visibility",
];

/// A malformed directive.
#[non_exhaustive]
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum PreprocessError {
    /// A condition names a feature not in [`KNOWN_FEATURES`].
    #[error("line {line}: unknown feature `{feature}` in //#if")]
    UnknownFeature {
        /// 1-based line.
        line: usize,
        /// The name.
        feature: String,
    },
    /// `//#else` or `//#endif` without `//#if`, or a second `//#else`.
    #[error("line {line}: {directive} without a matching //#if")]
    Unmatched {
        /// 1-based line.
        line: usize,
        /// The directive.
        directive: &'static str,
    },
    /// `//#if` never closed.
    #[error("line {line}: //#if {condition} is never closed")]
    Unclosed {
        /// 1-based line of the `//#if`.
        line: usize,
        /// Its condition.
        condition: String,
    },
    /// A line starting with `//#` that is no directive, or a condition that does not parse.
    #[error("line {line}: `{text}` is not a directive (//#if CONDITION, //#else, //#endif; a condition is `feature`, `!feature` or terms joined by `||`)")]
    UnknownDirective {
        /// 1-based line.
        line: usize,
        /// The line.
        text: String,
    },
}

/// One open block: its line, condition text, whether its own branch holds, and whether an
/// `//#else` was seen.
struct Open<'a> {
    line: usize,
    condition: &'a str,
    holds: bool,
    in_else: bool,
}

impl Open<'_> {
    fn keeps(&self) -> bool {
        self.holds != self.in_else
    }
}

/// Whether `condition` holds for `enabled`: `a`, `!a`, `a || !b || …`.
fn holds(
    condition: &str,
    enabled: &BTreeSet<&str>,
    line: usize,
    text: &str,
) -> Result<bool, PreprocessError> {
    let mut any = false;
    for term in condition.split("||") {
        let term = term.trim();
        let (negated, name) = match term.strip_prefix('!') {
            Some(rest) => (true, rest.trim()),
            None => (false, term),
        };
        if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
            return Err(PreprocessError::UnknownDirective {
                line,
                text: text.to_string(),
            });
        }
        if !KNOWN_FEATURES.contains(&name) {
            return Err(PreprocessError::UnknownFeature {
                line,
                feature: name.to_string(),
            });
        }
        any |= enabled.contains(name) != negated;
    }
    Ok(any)
}

/// Keeps the blocks whose conditions hold for `enabled`; every other line (directives included)
/// becomes an empty line, so the result has as many lines as `source`.
///
/// ```
/// use shade::gpu::low_level::preprocess::specialise;
/// let src = "a\n//#if spot || point\nb\n//#else\nc\n//#endif\nd\n";
/// assert_eq!(specialise(src, &["spot"].into_iter().collect()).unwrap(), "a\n\nb\n\n\n\nd\n");
/// assert_eq!(specialise(src, &Default::default()).unwrap(), "a\n\n\n\nc\n\nd\n");
/// ```
///
/// # Errors
/// [`PreprocessError`] for an unknown feature or directive, or unbalanced blocks.
pub fn specialise(source: &str, enabled: &BTreeSet<&str>) -> Result<String, PreprocessError> {
    let mut out = String::with_capacity(source.len());
    let mut stack: Vec<Open<'_>> = Vec::new();
    for (i, line) in source.lines().enumerate() {
        let n = i + 1;
        let t = line.trim();
        if let Some(rest) = t.strip_prefix("//#") {
            if let Some(condition) = rest.strip_prefix("if ") {
                let condition = condition.trim();
                stack.push(Open {
                    line: n,
                    condition,
                    holds: holds(condition, enabled, n, t)?,
                    in_else: false,
                });
            } else if rest.trim() == "else" {
                match stack.last_mut() {
                    Some(open) if !open.in_else => open.in_else = true,
                    _ => {
                        return Err(PreprocessError::Unmatched {
                            line: n,
                            directive: "//#else",
                        })
                    }
                }
            } else if rest.trim() == "endif" {
                stack.pop().ok_or(PreprocessError::Unmatched {
                    line: n,
                    directive: "//#endif",
                })?;
            } else {
                return Err(PreprocessError::UnknownDirective {
                    line: n,
                    text: t.to_string(),
                });
            }
            out.push('\n');
            continue;
        }
        if stack.iter().all(Open::keeps) {
            out.push_str(line);
        }
        out.push('\n');
    }
    match stack.pop() {
        Some(open) => Err(PreprocessError::Unclosed {
            line: open.line,
            condition: open.condition.to_string(),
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

    fn kept(src: &str, on: &[&str]) -> String {
        let out = specialise(src, &set(on)).unwrap();
        assert_eq!(
            out.lines().count(),
            src.lines().count(),
            "lines keep their numbers"
        );
        out.lines()
            .filter(|l| !l.is_empty())
            .collect::<Vec<_>>()
            .join(",")
    }

    #[test]
    fn nested_blocks_need_every_condition() {
        let src = "0\n//#if spot\n1\n  //#if spot_smooth\n2\n  //#endif\n3\n//#endif\n4\n";
        assert_eq!(kept(src, &["spot", "spot_smooth"]), "0,1,2,3,4");
        assert_eq!(kept(src, &["spot"]), "0,1,3,4");
        assert_eq!(kept(src, &["spot_smooth"]), "0,4");
    }

    #[test]
    fn else_negation_and_or() {
        let src = "//#if point || spot\np\n//#else\nnone\n//#endif\n//#if !ambient\nno-ambient\n//#endif\n";
        assert_eq!(kept(src, &["point"]), "p,no-ambient");
        assert_eq!(kept(src, &["spot", "ambient"]), "p");
        assert_eq!(kept(src, &[]), "none,no-ambient");
        let nested = "//#if spot\n//#if !spot_smooth\nhard\n//#else\nsoft\n//#endif\n//#else\nnone\n//#endif\n";
        assert_eq!(kept(nested, &["spot"]), "hard");
        assert_eq!(kept(nested, &["spot", "spot_smooth"]), "soft");
        assert_eq!(kept(nested, &["spot_smooth"]), "none");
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
            Err(PreprocessError::Unmatched {
                line: 1,
                directive: "//#endif"
            })
        );
        assert!(matches!(
            specialise("//#if spot\n", &set(&[])),
            Err(PreprocessError::Unclosed { line: 1, .. })
        ));
        assert!(matches!(
            specialise("//#else\n", &set(&[])),
            Err(PreprocessError::Unmatched { .. })
        ));
        assert!(matches!(
            specialise("//#if spot\n//#else\n//#else\n//#endif\n", &set(&[])),
            Err(PreprocessError::Unmatched { line: 3, .. })
        ));
        for bad in [
            "//#if spot &&\n//#endif\n",
            "//#if ||\n//#endif\n",
            "//#elif x\n",
        ] {
            assert!(
                matches!(
                    specialise(bad, &set(&[])),
                    Err(PreprocessError::UnknownDirective { .. })
                ),
                "{bad}"
            );
        }
    }
}
