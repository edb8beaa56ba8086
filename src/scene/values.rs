//! Scalar and vector values of scene files that check their own range when read, so a bad value
//! is reported by the TOML reader with its line, column and the rule it breaks.

use serde::de::{self, Deserializer, SeqAccess, Visitor};
use serde::Deserialize;
use std::fmt;

/// A finite number that `ok` accepts, or the error "`v` is out of range: `rule`".
pub(super) fn checked_f64<'de, D: Deserializer<'de>>(
    d: D,
    ok: fn(f64) -> bool,
    rule: &str,
) -> Result<f64, D::Error> {
    let v = f64::deserialize(d)?;
    if v.is_finite() && ok(v) {
        Ok(v)
    } else {
        Err(de::Error::custom(format!("{v} is out of range: {rule}")))
    }
}

/// An integer that `ok` accepts, or the error "`v` is out of range: `rule`".
pub(super) fn checked_u32<'de, D: Deserializer<'de>>(
    d: D,
    ok: fn(i64) -> bool,
    rule: &str,
) -> Result<u32, D::Error> {
    let v = i64::deserialize(d)?;
    match u32::try_from(v) {
        Ok(n) if ok(v) => Ok(n),
        _ => Err(de::Error::custom(format!("{v} is out of range: {rule}"))),
    }
}

macro_rules! bounded_number {
    ($(#[$doc:meta])* $name:ident, $rule:literal, $ok:expr) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub(crate) struct $name(pub f64);
        impl<'de> Deserialize<'de> for $name {
            fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                checked_f64(d, $ok, $rule).map($name)
            }
        }
    };
}

bounded_number!(
    /// A finite number >= 0.
    NonNegative, "must be a finite number >= 0", |v| v >= 0.0);
bounded_number!(
    /// A finite number > 0.
    Positive, "must be a finite number > 0", |v| v > 0.0);
bounded_number!(
    /// An angle in the open interval (0°, 180°).
    FieldOfView, "must be in (0, 180) degrees", |v| v > 0.0 && v < 180.0);
bounded_number!(
    /// A cone half-aperture in [0°, 180°].
    ConeAngle, "must be in [0, 180] degrees", |v| (0.0..=180.0).contains(&v));

/// Image width or height in pixels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ImageSize(pub u32);

/// The largest accepted image side. Images larger than the device's largest texture are drawn
/// in tiles.
pub const MAX_IMAGE_SIDE: u32 = 65536;

impl<'de> Deserialize<'de> for ImageSize {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let rule = format!("must be an integer in 1..={MAX_IMAGE_SIDE}");
        checked_u32(d, |v| (1..=i64::from(MAX_IMAGE_SIDE)).contains(&v), &rule).map(ImageSize)
    }
}

/// Tessellation of a built-in mesh.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Segments(pub u32);

/// The largest accepted tessellation.
pub(crate) const MAX_SEGMENTS: u32 = 4096;

impl<'de> Deserialize<'de> for Segments {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let rule = format!("must be an integer in 1..={MAX_SEGMENTS}");
        checked_u32(d, |v| (1..=i64::from(MAX_SEGMENTS)).contains(&v), &rule).map(Segments)
    }
}

/// Three numbers, or (where `splat` is allowed) one number meaning the same for all three, each
/// checked by a rule.
fn vec3_or_number<'de, D: Deserializer<'de>>(
    d: D,
    splat: bool,
    ok: fn(f64) -> bool,
    rule: &'static str,
) -> Result<[f64; 3], D::Error> {
    struct V {
        splat: bool,
        ok: fn(f64) -> bool,
        rule: &'static str,
    }
    impl V {
        fn check<E: de::Error>(&self, v: f64) -> Result<f64, E> {
            if v.is_finite() && (self.ok)(v) {
                Ok(v)
            } else {
                Err(E::custom(format!("{v} is out of range: {}", self.rule)))
            }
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
    d.deserialize_any(V { splat, ok, rule })
}

macro_rules! vector {
    ($(#[$doc:meta])* $name:ident, $splat:expr, $rule:literal, $ok:expr) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub(crate) struct $name(pub [f64; 3]);
        impl<'de> Deserialize<'de> for $name {
            fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                vec3_or_number(d, $splat, $ok, $rule).map($name)
            }
        }
    };
}

vector!(
    /// A point or offset: three finite numbers.
    Vec3, false, "each component must be a finite number", |_| true);
vector!(
    /// A reflection coefficient: a number or [r, g, b], each in 0..1.
    Coefficient, true, "each channel must be in 0..1", |v| (0.0..=1.0).contains(&v));
vector!(
    /// A colour: [r, g, b], each >= 0.
    Color, false, "each channel must be >= 0", |v| v >= 0.0);
vector!(
    /// A scale: a number or [x, y, z].
    Scale, true, "each component must be a finite number", |_| true);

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
            Err(de::Error::custom(
                "a direction must have a non-zero, finite length",
            ))
        }
    }
}
