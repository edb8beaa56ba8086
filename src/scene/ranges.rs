//! The ranges of scene values, in one table: each rule's test and its words. The TOML reader
//! (`values.rs`) checks values with them as it reads, and [`Scene::validate`](super::Scene::validate)
//! checks a scene however it was made with the same ones, so both say the same thing.

/// A rule on a number (each component of a vector): the test and its words.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Range {
    /// Whether a finite value keeps the rule (non-finite values never do).
    pub(crate) ok: fn(f64) -> bool,
    /// The rule, as errors say it: "must be …".
    pub(crate) rule: &'static str,
}

impl Range {
    /// `v` if it is finite and keeps the rule, else "`v` is out of range: `rule`".
    pub(crate) fn check(self, v: f64) -> Result<f64, String> {
        if v.is_finite() && (self.ok)(v) {
            Ok(v)
        } else {
            Err(format!("{v} is out of range: {}", self.rule))
        }
    }
}

/// Any finite number (positions, offsets, angles of rotation, scales).
pub(crate) const FINITE: Range = Range {
    ok: |_| true,
    rule: "each component must be a finite number",
};
/// A finite number >= 0 (intensities, exponents).
pub(crate) const NON_NEGATIVE: Range = Range {
    ok: |v| v >= 0.0,
    rule: "must be a finite number >= 0",
};
/// A finite number > 0 (near and far planes).
pub(crate) const POSITIVE: Range = Range {
    ok: |v| v > 0.0,
    rule: "must be a finite number > 0",
};
/// A vertical field of view in the open interval (0°, 180°).
pub(crate) const FIELD_OF_VIEW: Range = Range {
    ok: |v| v > 0.0 && v < 180.0,
    rule: "must be in (0, 180) degrees",
};
/// A cone half-aperture in [0°, 180°].
pub(crate) const CONE_ANGLE: Range = Range {
    ok: |v| (0.0..=180.0).contains(&v),
    rule: "must be in [0, 180] degrees",
};
/// Each channel of a colour, >= 0.
pub(crate) const COLOR: Range = Range {
    ok: |v| v >= 0.0,
    rule: "each channel must be >= 0",
};
/// Each channel of a reflection coefficient, in 0..1.
pub(crate) const COEFFICIENT: Range = Range {
    ok: |v| (0.0..=1.0).contains(&v),
    rule: "each channel must be in 0..1",
};
/// A single number in 0..1: an alpha factor, an alpha cutoff.
pub(crate) const FRACTION: Range = Range {
    ok: |v| (0.0..=1.0).contains(&v),
    rule: "must be in 0..1",
};
/// Each factor of an attenuation `[c1, c2, c3]`, >= 0.
pub(crate) const ATTENUATION: Range = Range {
    ok: |v| v >= 0.0,
    rule: "each factor must be a finite number >= 0",
};

/// A rule on a whole number: `1..=max`, odd only where `odd`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Count {
    /// The largest accepted value.
    pub(crate) max: u32,
    /// Whether only odd values are accepted.
    pub(crate) odd: bool,
}

impl Count {
    /// `v` if it keeps the rule, else "`v` is out of range: must be an (odd) integer in 1..=max".
    pub(crate) fn check(self, v: i64) -> Result<u32, String> {
        match u32::try_from(v) {
            Ok(n) if (1..=self.max).contains(&n) && (!self.odd || n % 2 == 1) => Ok(n),
            _ => Err(format!(
                "{v} is out of range: must be an {}integer in 1..={}",
                if self.odd { "odd " } else { "" },
                self.max
            )),
        }
    }
}

/// The smallest accepted map resolution.
pub const MIN_SHADOW_RESOLUTION: u32 = 1;
/// The largest accepted map resolution; the device's largest 2-D texture may bound it further
/// (the renderer then uses that, `RenderError` is never raised for it).
pub const MAX_SHADOW_RESOLUTION: u32 = 16384;
/// The widest percentage-closer filter kernel (texels per side).
pub const MAX_PCF_KERNEL: u32 = 9;
/// The largest accepted bias, in texels.
pub const MAX_SHADOW_BIAS: f64 = 16.0;

/// The largest accepted image side. Images larger than the device's largest texture are drawn
/// in tiles.
pub const MAX_IMAGE_SIDE: u32 = 65536;
/// The largest accepted tessellation of a built-in mesh.
pub(crate) const MAX_SEGMENTS: u32 = 4096;
/// Image width or height in pixels.
pub(crate) const IMAGE_SIDE: Count = Count {
    max: MAX_IMAGE_SIDE,
    odd: false,
};
/// Tessellation of a built-in mesh.
pub(crate) const SEGMENTS: Count = Count {
    max: MAX_SEGMENTS,
    odd: false,
};
/// Texels per side of a shadow map (from [`MIN_SHADOW_RESOLUTION`], which is 1).
pub(crate) const SHADOW_RESOLUTION: Count = Count {
    max: MAX_SHADOW_RESOLUTION,
    odd: false,
};
/// The side of a PCF kernel: odd, so it has a centre.
pub(crate) const PCF_KERNEL: Count = Count {
    max: MAX_PCF_KERNEL,
    odd: true,
};
/// A shadow map's depth bias, in texels (`0..=MAX_SHADOW_BIAS`).
pub(crate) const SHADOW_BIAS: Range = Range {
    ok: |v| (0.0..=MAX_SHADOW_BIAS).contains(&v),
    rule: "must be a number in 0..=16 (texels)",
};

/// The largest texture offset or scale accepted (each component), so that `u·scale + offset`
/// stays exact enough in f32.
pub(crate) const UV_LIMIT: f64 = 1e6;

/// Whether each component of a texture offset or scale is finite and within ±[`UV_LIMIT`].
pub(crate) fn uv_ok(v: [f64; 2]) -> bool {
    v.iter().all(|x| x.is_finite() && x.abs() <= UV_LIMIT)
}

/// The words of the texture transform's rule.
pub(crate) const UV_RULE: &str = "must be two finite numbers within ±1e6";

/// The rules across a camera's fields: near before far, eye and target apart, up not along the
/// view. The broken one, as the key it names and its words.
pub(crate) fn camera_rule(
    eye: glam::DVec3,
    target: glam::DVec3,
    up: glam::DVec3,
    (near, far): (f64, f64),
) -> Result<(), (&'static str, String)> {
    if near >= far {
        return Err((
            "far",
            format!("near ({near}) must be less than far ({far})"),
        ));
    }
    let Some(view) = (target - eye).try_normalize() else {
        return Err(("target", "eye and target must differ".into()));
    };
    if up
        .try_normalize()
        .is_none_or(|up| view.cross(up).length() < 1e-9)
    {
        return Err((
            "up",
            "up must not be parallel to the view direction (target - eye)".into(),
        ));
    }
    Ok(())
}

/// A spot's inner cone is no wider than its cone.
pub(crate) fn inner_cone_rule(cone_deg: f64, inner_cone_deg: f64) -> Result<(), String> {
    if inner_cone_deg > cone_deg {
        Err(format!(
            "must be <= cone_deg ({cone_deg}), got {inner_cone_deg}"
        ))
    } else {
        Ok(())
    }
}

/// The words of a direction's rule.
pub(crate) const DIRECTION_RULE: &str = "a direction must have a non-zero, finite length";

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_words_name_the_bounds_they_test() {
        assert_eq!(MIN_SHADOW_RESOLUTION, 1, "counts start at 1");
        let bias = super::MAX_SHADOW_BIAS;
        assert!(SHADOW_BIAS.rule.contains(&format!("0..={bias}")));
        assert!(SHADOW_BIAS.check(bias).is_ok() && SHADOW_BIAS.check(bias + 1e-9).is_err());
        assert_eq!(PCF_KERNEL.check(9), Ok(9));
        assert_eq!(
            PCF_KERNEL.check(4).unwrap_err(),
            "4 is out of range: must be an odd integer in 1..=9"
        );
        assert!(SEGMENTS.check(0).is_err() && SEGMENTS.check(i64::from(u32::MAX) + 1).is_err());
        assert_eq!(
            FIELD_OF_VIEW.check(f64::NAN).unwrap_err(),
            "NaN is out of range: must be in (0, 180) degrees"
        );
    }
}
