//! How far a render may drift from its reference: [`Tolerance`] and [`FlipThresholds`].

use serde::{Deserialize, Serialize};

/// The limits a comparison is judged against; plain data, so it can live in a test or a file.
///
/// A pixel's *delta* is the largest absolute difference over its four RGBA channels (0..=255).
/// An image passes when its sizes match, no pixel's delta exceeds [`hard_max`](Self::hard_max),
/// at most a [`max_bad_fraction`](Self::max_bad_fraction) of pixels (and, where
/// [`max_bad_pixels`](Self::max_bad_pixels) is set, at most that many) have a delta above
/// [`per_channel`](Self::per_channel), and, where [`flip`](Self::flip) is set, the FLIP
/// figures are within their thresholds.
///
/// ```
/// use shade::golden::{FlipThresholds, Tolerance};
///
/// assert_eq!(Tolerance::default(), Tolerance::DEFAULT);
/// let strict = Tolerance::EXACT.per_channel(1);
/// assert_eq!(strict.hard_max, 0);
/// let perceptual = Tolerance::LOOSE.with_flip(FlipThresholds::DEFAULT);
/// assert!(perceptual.flip.is_some());
/// let counted = Tolerance::DEFAULT.max_bad_pixels(100);
/// assert_eq!(counted.max_bad_pixels, Some(100));
/// assert_eq!(Tolerance::DEFAULT.max_bad_pixels, None);
/// ```
#[non_exhaustive]
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Tolerance {
    /// A pixel whose delta is above this counts as a *bad* pixel.
    pub per_channel: u8,
    /// The largest fraction (0.0..=1.0) of bad pixels allowed.
    pub max_bad_fraction: f64,
    /// No pixel may have a delta above this.
    pub hard_max: u8,
    /// The most bad pixels allowed, as a count, beside the fraction; `None` (the presets): no
    /// limit but [`max_bad_fraction`](Self::max_bad_fraction).
    #[serde(default)]
    pub max_bad_pixels: Option<u64>,
    /// Perceptual (NVIDIA FLIP) limits; needs the crate feature `flip`. With the feature off,
    /// `Some(..)` makes every comparison fail, saying so, rather than silently pass.
    #[serde(default)]
    pub flip: Option<FlipThresholds>,
}

crate::chain::chained!(const Tolerance {
    /// Sets [`Tolerance::per_channel`].
    per_channel: u8,
    /// Sets [`Tolerance::max_bad_fraction`].
    max_bad_fraction: f64,
    /// Sets [`Tolerance::hard_max`].
    hard_max: u8,
});

/// Limits on the FLIP error map (per-pixel perceptual error in 0.0..=1.0).
#[non_exhaustive]
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FlipThresholds {
    /// The largest mean FLIP error allowed.
    pub mean: f32,
    /// Which percentile of the per-pixel errors to check, as a fraction (e.g. `0.99`).
    pub percentile: f32,
    /// The largest value allowed at that percentile.
    pub percentile_max: f32,
}

impl FlipThresholds {
    /// A middling default: mean ≤ 0.01 and 99th percentile ≤ 0.1.
    pub const DEFAULT: FlipThresholds = FlipThresholds {
        mean: 0.01,
        percentile: 0.99,
        percentile_max: 0.1,
    };
}

impl Default for FlipThresholds {
    fn default() -> Self {
        Self::DEFAULT
    }
}

impl Tolerance {
    /// Every channel of every pixel must match exactly.
    pub const EXACT: Tolerance = Tolerance {
        per_channel: 0,
        max_bad_fraction: 0.0,
        hard_max: 0,
        max_bad_pixels: None,
        flip: None,
    };

    /// Deltas up to 2 are ignored, at most 0.1 % of pixels may exceed that, none may exceed 32.
    pub const DEFAULT: Tolerance = Tolerance {
        per_channel: 2,
        max_bad_fraction: 0.001,
        hard_max: 32,
        max_bad_pixels: None,
        flip: None,
    };

    /// Deltas up to 8 are ignored, at most 1 % of pixels may exceed that, none may exceed 64.
    pub const LOOSE: Tolerance = Tolerance {
        per_channel: 8,
        max_bad_fraction: 0.01,
        hard_max: 64,
        max_bad_pixels: None,
        flip: None,
    };

    /// Sets [`Tolerance::max_bad_pixels`] to `Some(n)`.
    #[must_use]
    pub const fn max_bad_pixels(self, n: u64) -> Tolerance {
        Tolerance {
            max_bad_pixels: Some(n),
            ..self
        }
    }

    /// This tolerance with FLIP thresholds added (see [`Tolerance::flip`]).
    pub const fn with_flip(self, flip: FlipThresholds) -> Tolerance {
        Tolerance {
            flip: Some(flip),
            ..self
        }
    }
}

impl Default for Tolerance {
    /// [`Tolerance::DEFAULT`].
    fn default() -> Self {
        Self::DEFAULT
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_have_the_documented_values() {
        assert_eq!(
            (Tolerance::EXACT.per_channel, Tolerance::EXACT.hard_max),
            (0, 0)
        );
        assert_eq!(Tolerance::EXACT.max_bad_fraction, 0.0);
        assert_eq!(
            (Tolerance::DEFAULT.per_channel, Tolerance::DEFAULT.hard_max),
            (2, 32)
        );
        assert_eq!(Tolerance::DEFAULT.max_bad_fraction, 0.001);
        assert_eq!(
            (Tolerance::LOOSE.per_channel, Tolerance::LOOSE.hard_max),
            (8, 64)
        );
        assert_eq!(Tolerance::LOOSE.max_bad_fraction, 0.01);
        assert!(Tolerance::DEFAULT.flip.is_none());
        for t in [Tolerance::EXACT, Tolerance::DEFAULT, Tolerance::LOOSE] {
            assert_eq!(t.max_bad_pixels, None);
        }
    }

    #[test]
    fn max_bad_pixels_defaults_to_none_in_json() {
        let json = r#"{"per_channel": 2, "max_bad_fraction": 0.001, "hard_max": 32}"#;
        let t: Tolerance = serde_json::from_str(json).unwrap();
        assert_eq!(t, Tolerance::DEFAULT);
        let t = Tolerance::DEFAULT.max_bad_pixels(7);
        let back: Tolerance = serde_json::from_str(&serde_json::to_string(&t).unwrap()).unwrap();
        assert_eq!(back.max_bad_pixels, Some(7));
    }

    #[test]
    fn tolerance_round_trips_through_json() {
        let t = Tolerance::LOOSE.with_flip(FlipThresholds::DEFAULT);
        let json = serde_json::to_string(&t).unwrap();
        let back: Tolerance = serde_json::from_str(&json).unwrap();
        assert_eq!(back, t);
    }
}
