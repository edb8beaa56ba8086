//! Scalar and vector values of scene files that check their own range when read, so a bad value
//! is reported by the TOML reader with its line, column and the rule it breaks. The ranges are
//! those of `ranges.rs`, which `Scene::validate` applies too.

use serde::de::{self, Deserializer, SeqAccess, Visitor};
use serde::Deserialize;
use std::fmt;

use super::ranges::{self, Range};

/// `bounded!(Name(T), RULE)`: a value of type `T` read from a scene file that keeps `RULE` (a
/// [`Range`] for numbers, a [`Count`] for whole numbers), or the error of the rule's words.
macro_rules! bounded {
    ($(#[$doc:meta])* $name:ident($out:ty), $rule:expr) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub(crate) struct $name(pub $out);
        impl<'de> Deserialize<'de> for $name {
            fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                let raw = Deserialize::deserialize(d)?;
                $rule.check(raw).map($name).map_err(de::Error::custom)
            }
        }
    };
}
#[cfg(feature = "scene-files")]
pub(super) use bounded;

bounded!(
    /// A finite number >= 0.
    NonNegative(f64), ranges::NON_NEGATIVE);
bounded!(
    /// A finite number > 0.
    Positive(f64), ranges::POSITIVE);
bounded!(
    /// A number in 0..1 (an alpha, a cutoff).
    Fraction(f64), ranges::FRACTION);
bounded!(
    /// An angle in the open interval (0°, 180°).
    FieldOfView(f64), ranges::FIELD_OF_VIEW);
bounded!(
    /// A cone half-aperture in [0°, 180°].
    ConeAngle(f64), ranges::CONE_ANGLE);
bounded!(
    /// Image width or height in pixels.
    ImageSize(u32), ranges::IMAGE_SIDE);
bounded!(
    /// Tessellation of a built-in mesh.
    Segments(u32), ranges::SEGMENTS);

/// Three numbers, or (where `splat` is allowed) one number meaning the same for all three, each
/// checked by a rule.
fn vec3_or_number<'de, D: Deserializer<'de>>(
    d: D,
    splat: bool,
    range: Range,
) -> Result<[f64; 3], D::Error> {
    struct V {
        splat: bool,
        range: Range,
    }
    impl V {
        fn check<E: de::Error>(&self, v: f64) -> Result<f64, E> {
            self.range.check(v).map_err(E::custom)
        }
    }
    impl<'de> Visitor<'de> for V {
        type Value = [f64; 3];
        fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
            if self.splat {
                write!(f, "a number or an array of 3 numbers")
            } else {
                write!(f, "an array of 3 numbers")
            }
        }
        fn visit_f64<E: de::Error>(self, v: f64) -> Result<[f64; 3], E> {
            if !self.splat {
                return Err(E::invalid_type(de::Unexpected::Float(v), &self));
            }
            let v = self.check(v)?;
            Ok([v; 3])
        }
        fn visit_i64<E: de::Error>(self, v: i64) -> Result<[f64; 3], E> {
            if !self.splat {
                return Err(E::invalid_type(de::Unexpected::Signed(v), &self));
            }
            self.visit_f64(v as f64)
        }
        fn visit_u64<E: de::Error>(self, v: u64) -> Result<[f64; 3], E> {
            self.visit_i64(v as i64)
        }
        fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<[f64; 3], A::Error> {
            let mut out = [0.0; 3];
            for (i, slot) in out.iter_mut().enumerate() {
                let v: f64 = seq
                    .next_element()?
                    .ok_or_else(|| de::Error::invalid_length(i, &self))?;
                *slot = self.check(v)?;
            }
            if seq.next_element::<de::IgnoredAny>()?.is_some() {
                return Err(de::Error::invalid_length(4, &self));
            }
            Ok(out)
        }
    }
    d.deserialize_any(V { splat, range })
}

macro_rules! vector {
    ($(#[$doc:meta])* $name:ident, $splat:expr, $range:expr) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub(crate) struct $name(pub [f64; 3]);
        impl<'de> Deserialize<'de> for $name {
            fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                vec3_or_number(d, $splat, $range).map($name)
            }
        }
    };
}

vector!(
    /// A point or offset: three finite numbers.
    Vec3, false, ranges::FINITE);
vector!(
    /// A reflection coefficient: a number or [r, g, b], each in 0..1.
    Coefficient, true, ranges::COEFFICIENT);
vector!(
    /// A colour: [r, g, b], each >= 0.
    Color, false, ranges::COLOR);
vector!(
    /// A scale: a number or [x, y, z].
    Scale, true, ranges::FINITE);

/// A direction: three finite numbers, not all zero.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Direction(pub [f64; 3]);

impl<'de> Deserialize<'de> for Direction {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = Vec3::deserialize(d)?.0;
        let len2 = v.iter().map(|c| c * c).sum::<f64>();
        if len2 > 0.0 && len2.is_finite() {
            Ok(Direction(v))
        } else {
            Err(de::Error::custom(ranges::DIRECTION_RULE))
        }
    }
}
