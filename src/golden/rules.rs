//! Per-case rules of a golden comparison: [`Rules`] (a [`Tolerance`], [`Mask`]s and the backends
//! a case runs on) and the error of reading them from TOML, [`RulesError`].
//!
//! The TOML readers (`Rules::from_toml_str`, `Rules::from_scene_toml`) need the crate feature
//! `scene-files`; the types themselves are always there.

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use super::tolerance::Tolerance;

/// The wgpu backends [`Rules::backends`] may name, as they are written.
pub const BACKEND_NAMES: [&str; 4] = ["vulkan", "gl", "metal", "dx12"];

/// How one case is judged: its [`Tolerance`], the [`Mask`]s over parts of the image, and the
/// backends it runs on.
///
/// Read from a sidecar file `NAME.check.toml` ([`Rules::from_toml_str`]) or from the `[check]`
/// table of a scene file ([`Rules::from_scene_toml`]), or built in code:
///
/// ```
/// use shade::golden::{Mask, MaskTolerance, Rules, Tolerance};
///
/// let rules = Rules::new(Tolerance::LOOSE)
///     .mask(Mask::ignore([0, 0, 16, 8]))
///     .mask(Mask::judged([16, 0, 16, 8], MaskTolerance::new(30, 255)))
///     .backends(["vulkan", "gl"]);
/// assert!(rules.runs_on("vulkan") && rules.runs_on("Vulkan"));
/// assert!(!rules.runs_on("metal"));
/// assert!(Rules::default().runs_on("metal"));
/// ```
#[non_exhaustive]
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Rules {
    /// The limits of every pixel no mask covers, and of the image as a whole (bad-pixel
    /// fraction and count, FLIP).
    #[serde(default)]
    pub tolerance: Tolerance,
    /// Rectangles judged apart: ignored, or with their own per-pixel limits. Where masks
    /// overlap, the last one in the list decides.
    #[serde(default)]
    pub masks: Vec<Mask>,
    /// The lower-case wgpu backend names the case runs on (of [`BACKEND_NAMES`]); `None`: all.
    #[serde(default)]
    pub backends: Option<Vec<String>>,
}

impl Rules {
    /// Rules of `tolerance`, with no masks, on every backend.
    #[must_use]
    pub const fn new(tolerance: Tolerance) -> Rules {
        Rules {
            tolerance,
            masks: Vec::new(),
            backends: None,
        }
    }

    /// Sets [`Rules::tolerance`].
    #[must_use]
    pub fn tolerance(mut self, tolerance: Tolerance) -> Rules {
        self.tolerance = tolerance;
        self
    }

    /// Adds a mask at the end of [`Rules::masks`].
    #[must_use]
    pub fn mask(mut self, mask: Mask) -> Rules {
        self.masks.push(mask);
        self
    }

    /// Sets [`Rules::backends`] to these names (lower-cased).
    #[must_use]
    pub fn backends<S: AsRef<str>>(mut self, names: impl IntoIterator<Item = S>) -> Rules {
        let names = names
            .into_iter()
            .map(|n| n.as_ref().to_ascii_lowercase())
            .collect();
        self.backends = Some(names);
        self
    }

    /// Whether the case runs on `backend` (a wgpu backend name such as `"vulkan"` or `"gl"`,
    /// compared without regard to case): always when [`Rules::backends`] is `None`.
    #[must_use]
    pub fn runs_on(&self, backend: &str) -> bool {
        self.backends
            .as_ref()
            .is_none_or(|list| list.iter().any(|b| b.eq_ignore_ascii_case(backend)))
    }
}

/// A rectangle of the image judged apart from the rest.
///
/// ```
/// use shade::golden::{Mask, MaskTolerance};
///
/// let clock = Mask::ignore([10, 20, 64, 32]);
/// assert_eq!(clock.tolerance, None);
/// let noisy = Mask::judged([0, 0, 8, 8], MaskTolerance::new(30, 255));
/// assert_eq!(noisy.tolerance.unwrap().per_channel, 30);
/// ```
#[non_exhaustive]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Mask {
    /// `[x, y, width, height]` in pixels from the top left. The part outside the image, if
    /// any, is clipped off when comparing.
    pub rect: [u32; 4],
    /// `None`: the pixels are ignored (counted in [`Report::masked_pixels`](super::Report)).
    /// `Some`: they are judged with these per-pixel limits instead of the tolerance's; their bad
    /// pixels count toward the image's bad-pixel count and fraction like any other.
    #[serde(default)]
    pub tolerance: Option<MaskTolerance>,
}

impl Mask {
    /// A mask whose pixels are ignored.
    #[must_use]
    pub const fn ignore(rect: [u32; 4]) -> Mask {
        Mask {
            rect,
            tolerance: None,
        }
    }

    /// A mask whose pixels are judged with `tolerance`.
    #[must_use]
    pub const fn judged(rect: [u32; 4], tolerance: MaskTolerance) -> Mask {
        Mask {
            rect,
            tolerance: Some(tolerance),
        }
    }
}

/// The per-pixel limits of a [`Mask`] that judges its pixels (the meaning of
/// [`Tolerance::per_channel`] and [`Tolerance::hard_max`], for the mask's pixels only).
#[non_exhaustive]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct MaskTolerance {
    /// A pixel whose delta is above this is a bad pixel.
    pub per_channel: u8,
    /// No pixel may have a delta above this.
    pub hard_max: u8,
}

impl MaskTolerance {
    /// Limits `per_channel` and `hard_max`.
    #[must_use]
    pub const fn new(per_channel: u8, hard_max: u8) -> MaskTolerance {
        MaskTolerance {
            per_channel,
            hard_max,
        }
    }
}

/// A key of a rules file (or of a scene file's `[check]` table) that cannot be read: the file,
/// the place, the dotted key and the rule it breaks with the allowed range, e.g.
/// ``case.check.toml:2:15: `per_channel`: 300 is out of range: must lie in 0..=255``.
#[non_exhaustive]
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{}:{line}:{column}: {}{message}", file.display(), key_prefix(key))]
pub struct RulesError {
    /// The file read.
    pub file: PathBuf,
    /// 1-based line.
    pub line: usize,
    /// 1-based column.
    pub column: usize,
    /// The dotted key, e.g. `per_channel`, `mask[1].rect` or (in a scene file)
    /// `check.max_bad_fraction`; empty for a TOML syntax error outside any table.
    pub key: String,
    /// What is wrong, with the allowed range or the known keys.
    pub message: String,
}

fn key_prefix(key: &str) -> String {
    if key.is_empty() {
        String::new()
    } else {
        format!("`{key}`: ")
    }
}

/// How the pixels of one stretch of a row are judged.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Judge {
    /// Under an ignoring mask.
    Ignore,
    /// With these limits: the tolerance's, or a mask's.
    Limits {
        /// Bad above this.
        per_channel: u8,
        /// Failing above this.
        hard_max: u8,
    },
}

/// The stretches of each row and how they are judged, from a few clipped rectangles; it
/// allocates once, not per pixel or per row.
pub(crate) struct RowSpans {
    width: u32,
    base: Judge,
    /// Clipped masks: `[x0, y0, x1, y1)` and how they judge, in list order.
    masks: Vec<([u32; 4], Judge)>,
    cuts: Vec<u32>,
}

impl RowSpans {
    /// The spans of a `width` × `height` image under `rules`.
    pub(crate) fn new(rules: &Rules, width: u32, height: u32) -> RowSpans {
        let tol = &rules.tolerance;
        let masks: Vec<([u32; 4], Judge)> = rules
            .masks
            .iter()
            .filter_map(|m| {
                let [x, y, w, h] = m.rect;
                let (x0, y0) = (x.min(width), y.min(height));
                let (x1, y1) = (
                    x.saturating_add(w).min(width),
                    y.saturating_add(h).min(height),
                );
                let judge = m.tolerance.map_or(Judge::Ignore, |t| Judge::Limits {
                    per_channel: t.per_channel,
                    hard_max: t.hard_max,
                });
                (x0 < x1 && y0 < y1).then_some(([x0, y0, x1, y1], judge))
            })
            .collect();
        let cuts = Vec::with_capacity(2 * masks.len() + 2);
        RowSpans {
            width,
            base: Judge::Limits {
                per_channel: tol.per_channel,
                hard_max: tol.hard_max,
            },
            masks,
            cuts,
        }
    }

    /// Calls `f(x0, x1, judge)` for consecutive stretches `x0..x1` covering row `y`.
    pub(crate) fn for_row(&mut self, y: u32, mut f: impl FnMut(u32, u32, Judge)) {
        if self.width == 0 {
            return;
        }
        let on_row = |r: &[u32; 4]| r[1] <= y && y < r[3];
        if !self.masks.iter().any(|(r, _)| on_row(r)) {
            f(0, self.width, self.base);
            return;
        }
        self.cuts.clear();
        self.cuts.extend([0, self.width]);
        for (r, _) in self.masks.iter().filter(|(r, _)| on_row(r)) {
            self.cuts.extend([r[0], r[2]]);
        }
        self.cuts.sort_unstable();
        self.cuts.dedup();
        for pair in self.cuts.windows(2) {
            let (x0, x1) = (pair[0], pair[1]);
            let judge = self
                .masks
                .iter()
                .rev()
                .find(|(r, _)| on_row(r) && r[0] <= x0 && x0 < r[2])
                .map_or(self.base, |(_, j)| *j);
            f(x0, x1, judge);
        }
    }
}
