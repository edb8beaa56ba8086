//! Reading [`Rules`] from TOML (crate feature `scene-files`): a sidecar `NAME.check.toml`, or
//! the `[check]` table of a scene file. Every value is checked as it is read, so an error names
//! the file, line, column and key and says the allowed range, as the scene-file keys do.

use std::fmt;
use std::path::Path;

use serde::de::{self, Deserializer, Visitor};
use serde::Deserialize;
use toml::Spanned;

use super::rules::{Mask, MaskTolerance, Rules, RulesError, BACKEND_NAMES};
use super::tolerance::Tolerance;
use crate::scene::{key_at, line_column, with_suggestion};

/// The keys of a sidecar file, and of a scene file's `[check]` table.
#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct CheckFile {
    tolerance: Option<Preset>,
    per_channel: Option<Level>,
    max_bad_fraction: Option<Fraction>,
    hard_max: Option<Level>,
    max_bad_pixels: Option<PixelCount>,
    backends: Option<Spanned<Vec<Backend>>>,
    #[serde(default)]
    mask: Vec<MaskFile>,
}

/// A scene file, of which only `[check]` is read (the renderer's keys are the scene reader's).
#[derive(Deserialize)]
struct SceneWithCheck {
    check: Option<CheckFile>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MaskFile {
    rect: Rect,
    per_channel: Option<Level>,
    hard_max: Option<Level>,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "lowercase")]
enum Preset {
    Exact,
    Default,
    Loose,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "lowercase")]
enum Backend {
    Vulkan,
    Gl,
    Metal,
    Dx12,
}

impl Backend {
    fn name(self) -> &'static str {
        match self {
            Backend::Vulkan => BACKEND_NAMES[0],
            Backend::Gl => BACKEND_NAMES[1],
            Backend::Metal => BACKEND_NAMES[2],
            Backend::Dx12 => BACKEND_NAMES[3],
        }
    }
}

/// A whole number in `0..=max`, or the error "N is out of range: must lie in 0..=max".
fn integer_in<'de, D: Deserializer<'de>>(d: D, max: u64) -> Result<u64, D::Error> {
    struct V(u64);
    impl<'de> Visitor<'de> for V {
        type Value = u64;
        fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
            write!(f, "an integer in 0..={}", self.0)
        }
        fn visit_i64<E: de::Error>(self, v: i64) -> Result<u64, E> {
            match u64::try_from(v) {
                Ok(v) => self.visit_u64(v),
                Err(_) => Err(E::custom(format!(
                    "{v} is out of range: must lie in 0..={}",
                    self.0
                ))),
            }
        }
        fn visit_u64<E: de::Error>(self, v: u64) -> Result<u64, E> {
            if v <= self.0 {
                Ok(v)
            } else {
                Err(E::custom(format!(
                    "{v} is out of range: must lie in 0..={}",
                    self.0
                )))
            }
        }
    }
    d.deserialize_any(V(max))
}

/// A channel level, 0..=255.
#[derive(Clone, Copy)]
struct Level(u8);

impl<'de> Deserialize<'de> for Level {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        integer_in(d, 255).map(|v| Level(v as u8))
    }
}

/// A pixel count, 0..=u32::MAX.
#[derive(Clone, Copy)]
struct PixelCount(u64);

impl<'de> Deserialize<'de> for PixelCount {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        integer_in(d, u64::from(u32::MAX)).map(PixelCount)
    }
}

/// One of a rectangle's numbers, 0..=u32::MAX.
#[derive(Clone, Copy)]
struct Coordinate(u32);

impl<'de> Deserialize<'de> for Coordinate {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        integer_in(d, u64::from(u32::MAX)).map(|v| Coordinate(v as u32))
    }
}

/// A fraction, 0.0..=1.0 (an integer 0 or 1 too).
#[derive(Clone, Copy)]
struct Fraction(f64);

impl<'de> Deserialize<'de> for Fraction {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = f64::deserialize(d)?;
        if v.is_finite() && (0.0..=1.0).contains(&v) {
            Ok(Fraction(v))
        } else {
            Err(de::Error::custom(format!(
                "{v} is out of range: must lie in 0.0..=1.0"
            )))
        }
    }
}

/// `[x, y, width, height]`, width and height at least 1.
#[derive(Clone, Copy)]
struct Rect([u32; 4]);

impl<'de> Deserialize<'de> for Rect {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = Vec::<Coordinate>::deserialize(d)?;
        let [x, y, w, h] = v[..] else {
            return Err(de::Error::custom(format!(
                "must be 4 integers [x, y, width, height], got {}",
                v.len()
            )));
        };
        if w.0 == 0 || h.0 == 0 {
            return Err(de::Error::custom(format!(
                "[{}, {}, {}, {}]: width and height must lie in 1..={}",
                x.0,
                y.0,
                w.0,
                h.0,
                u32::MAX
            )));
        }
        Ok(Rect([x.0, y.0, w.0, h.0]))
    }
}

impl Rules {
    /// Reads a sidecar rules file `NAME.check.toml`: the keys of a scene file's `[check]` table
    /// at the top level, masks as `[[mask]]` (docs/golden.md lists them). `file` names it in
    /// errors. Crate feature `scene-files`.
    ///
    /// ```
    /// use std::path::Path;
    /// use shade::golden::Rules;
    ///
    /// let text = "tolerance = \"loose\"\nhard_max = 40\n[[mask]]\nrect = [0, 0, 8, 4]\n";
    /// let rules = Rules::from_toml_str(text, Path::new("cube.check.toml")).unwrap();
    /// assert_eq!((rules.tolerance.per_channel, rules.tolerance.hard_max), (8, 40));
    /// assert_eq!(rules.masks[0].rect, [0, 0, 8, 4]);
    ///
    /// let err = Rules::from_toml_str("per_channel = 300\n", Path::new("cube.check.toml"));
    /// let err = err.unwrap_err();
    /// assert_eq!(err.key, "per_channel");
    /// assert_eq!(
    ///     err.to_string(),
    ///     "cube.check.toml:1:15: `per_channel`: 300 is out of range: must lie in 0..=255"
    /// );
    /// ```
    ///
    /// # Errors
    /// [`RulesError`] for malformed TOML, an unknown key (listing the known ones), a value of
    /// the wrong type or out of its range.
    pub fn from_toml_str(text: &str, file: &Path) -> Result<Rules, RulesError> {
        Self::from_toml_str_over(text, file, Tolerance::DEFAULT)
    }

    /// [`from_toml_str`](Self::from_toml_str) where a file naming no `tolerance` preset
    /// overrides `base` (the run's own tolerance) instead of the `default` preset.
    ///
    /// # Errors
    /// As [`Rules::from_toml_str`].
    pub fn from_toml_str_over(
        text: &str,
        file: &Path,
        base: Tolerance,
    ) -> Result<Rules, RulesError> {
        let check: CheckFile = parse(text, file)?;
        build(check, text, file, base)
    }

    /// Reads the `[check]` table of a scene file, `None` when it has none; every other table is
    /// left to the scene reader (which skips `[check]`). Keys are named `check.…` in errors.
    /// Crate feature `scene-files`.
    ///
    /// ```
    /// use std::path::Path;
    /// use shade::golden::Rules;
    ///
    /// let scene = "[[object]]\nmesh = \"cube\"\n\n[check]\nmax_bad_pixels = 100\n";
    /// let rules = Rules::from_scene_toml(scene, Path::new("cube.toml")).unwrap().unwrap();
    /// assert_eq!(rules.tolerance.max_bad_pixels, Some(100));
    /// assert_eq!(Rules::from_scene_toml("[image]\n", Path::new("a.toml")).unwrap(), None);
    /// ```
    ///
    /// # Errors
    /// As [`Rules::from_toml_str`], for the `[check]` table (and for a file that is not TOML).
    pub fn from_scene_toml(text: &str, file: &Path) -> Result<Option<Rules>, RulesError> {
        Self::from_scene_toml_over(text, file, Tolerance::DEFAULT)
    }

    /// [`from_scene_toml`](Self::from_scene_toml) where a `[check]` naming no `tolerance`
    /// preset overrides `base` (the run's own tolerance) instead of the `default` preset.
    ///
    /// # Errors
    /// As [`Rules::from_scene_toml`].
    pub fn from_scene_toml_over(
        text: &str,
        file: &Path,
        base: Tolerance,
    ) -> Result<Option<Rules>, RulesError> {
        let scene: SceneWithCheck = parse(text, file)?;
        scene.check.map(|c| build(c, text, file, base)).transpose()
    }
}

/// Parses `text` into `T`, an error pointing into the file otherwise.
fn parse<T: serde::de::DeserializeOwned>(text: &str, file: &Path) -> Result<T, RulesError> {
    if let Err(e) = text.parse::<toml::Table>() {
        let start = e.span().map_or(0, |s| s.start);
        return Err(error_at(
            text,
            file,
            start,
            format!("TOML syntax error: {}", e.message().trim()),
        ));
    }
    toml::from_str(text).map_err(|e| {
        let start = e.span().map_or(0, |s| s.start);
        let message = e.message().trim();
        // serde names its own struct; say what a mask looks like instead.
        let message = if message.contains("struct MaskFile") {
            "each mask is a table of its own: `[[mask]]` (in a scene file `[[check.mask]]`) with \
             `rect = [x, y, width, height]`, and optionally `per_channel` and `hard_max`"
                .to_owned()
        } else {
            with_suggestion(message)
        };
        error_at(text, file, start, message)
    })
}

fn error_at(text: &str, file: &Path, offset: usize, message: String) -> RulesError {
    let (line, column) = line_column(text, offset);
    RulesError {
        file: file.to_path_buf(),
        line,
        column,
        key: key_at(text, offset),
        message,
    }
}

fn build(check: CheckFile, text: &str, file: &Path, base: Tolerance) -> Result<Rules, RulesError> {
    let mut tol = match check.tolerance {
        None => base,
        Some(Preset::Exact) => Tolerance::EXACT,
        Some(Preset::Default) => Tolerance::DEFAULT,
        Some(Preset::Loose) => Tolerance::LOOSE,
    };
    if let Some(v) = check.per_channel {
        tol.per_channel = v.0;
    }
    if let Some(v) = check.max_bad_fraction {
        tol.max_bad_fraction = v.0;
    }
    if let Some(v) = check.hard_max {
        tol.hard_max = v.0;
    }
    if let Some(v) = check.max_bad_pixels {
        tol.max_bad_pixels = Some(v.0);
    }
    let backends = match check.backends {
        None => None,
        Some(list) if list.get_ref().is_empty() => {
            return Err(error_at(
                text,
                file,
                list.span().start,
                format!(
                    "must name at least one of {} (leave it out for all)",
                    BACKEND_NAMES.join(", ")
                ),
            ))
        }
        Some(list) => Some(list.get_ref().iter().map(|b| b.name().to_owned()).collect()),
    };
    let masks = check
        .mask
        .iter()
        .map(|m| match (m.per_channel, m.hard_max) {
            (None, None) => Mask::ignore(m.rect.0),
            (p, h) => Mask::judged(
                m.rect.0,
                MaskTolerance::new(
                    p.map_or(tol.per_channel, |v| v.0),
                    h.map_or(tol.hard_max, |v| v.0),
                ),
            ),
        })
        .collect();
    Ok(Rules {
        tolerance: tol,
        masks,
        backends,
    })
}
