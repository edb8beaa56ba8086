//! Shadow settings: how the lights that cast shadows ([`Light::casts_shadows`]) are drawn with
//! shadow maps (`[shadows]` in scene files). The model per channel becomes
//! `I = I_a k_a + Σ_i I_pi f_at,i S_i V_i [k_d (L_i·N) + k_s (R_i·V)^n]` with `V_i ∈ [0, 1]` the
//! light's visibility from the point; the ambient term is never blocked.
//!
//! [`Light::casts_shadows`]: super::Light::casts_shadows

use super::SceneError;

/// How a shadow map is sampled.
#[non_exhaustive]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ShadowFilter {
    /// One depth comparison: visibility is 0 or 1, with texel-sized stair steps at the edge.
    Hard,
    /// Percentage-closer filtering over the `kernel × kernel` texels around the point, weighted
    /// by a tent (`(kernel − 1)²` bilinear comparisons; `kernel` odd, 3..=[`MAX_PCF_KERNEL`](super::MAX_PCF_KERNEL)):
    /// soft edges about `kernel` texels wide.
    Pcf {
        /// Texels per side.
        kernel: u32,
    },
}

impl Default for ShadowFilter {
    /// PCF 3 × 3.
    fn default() -> Self {
        ShadowFilter::Pcf { kernel: 3 }
    }
}

impl ShadowFilter {
    /// Texels per side: 1 for [`ShadowFilter::Hard`].
    #[must_use]
    pub fn kernel(self) -> u32 {
        match self {
            ShadowFilter::Hard => 1,
            ShadowFilter::Pcf { kernel } => kernel,
        }
    }

    /// The filter over `kernel` texels per side: hard for 1.
    #[must_use]
    pub fn with_kernel(kernel: u32) -> Self {
        match kernel {
            1 => ShadowFilter::Hard,
            k => ShadowFilter::Pcf { kernel: k },
        }
    }

    /// The name scene files use: `hard` or `pcf`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            ShadowFilter::Hard => "hard",
            ShadowFilter::Pcf { .. } => "pcf",
        }
    }
}

/// Shadow-map settings of a scene (`[shadows]`).
///
/// **Bias rule.** A receiving point is moved along its normal, toward the light's side, by
/// `(r + 0.5 + bias)` texels before its depth is compared, where `r = (kernel − 1) / 2` is the
/// filter's reach and a texel is measured in world units at the point (`2 d tan(fov/2) / res`
/// for a perspective map at distance `d`, the map's width over `res` for a directional one). A
/// plane then never shadows itself at any light angle: the stored depth within `r + 0.5` texels
/// of the point differs from the plane's by at most `(r + 0.5) t tan θ`, and the offset brings
/// the point `(r + 0.5) t / cos θ` nearer the light (docs/shadows.md). `bias` (default 1)
/// covers depth quantisation and curved surfaces; the price is that shadows start up to
/// `(r + 0.5 + bias)` texels from a contact (peter-panning, measured in tests/shadows.rs).
#[non_exhaustive]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShadowSettings {
    /// Texels per side of each map, `1..=16384` (default 1024).
    pub resolution: u32,
    /// How maps are sampled (default PCF 3 × 3).
    pub filter: ShadowFilter,
    /// Extra normal offset in texels, `0..=16` (default 1): see the bias rule above.
    pub bias: f64,
    /// How far from the eye a directional light's map covers what the camera sees, in world
    /// units; `None` (the default): up to the camera's far plane or the scene's bounds, whichever
    /// is nearer. A huge ground plane needs it to keep the map's texels small.
    pub distance: Option<f64>,
}

impl Default for ShadowSettings {
    fn default() -> Self {
        Self {
            resolution: 1024,
            filter: ShadowFilter::default(),
            bias: 1.0,
            distance: None,
        }
    }
}

impl ShadowSettings {
    /// Checks the ranges the scene file reader applies: `shadows.resolution` in `1..=16384`,
    /// `shadows.kernel` odd in `1..=9`, `shadows.bias` in `0..=16`, `shadows.distance` finite
    /// and `> 0`.
    ///
    /// # Errors
    /// [`SceneError::Value`] naming the key and the allowed range.
    pub fn validate(&self) -> Result<(), SceneError> {
        use super::ranges::{PCF_KERNEL, POSITIVE, SHADOW_BIAS, SHADOW_RESOLUTION};
        let at = |key: &'static str| {
            move |message| SceneError::Value {
                key: key.into(),
                message,
            }
        };
        SHADOW_RESOLUTION
            .check(i64::from(self.resolution))
            .map_err(at("shadows.resolution"))?;
        PCF_KERNEL
            .check(i64::from(self.filter.kernel()))
            .map_err(at("shadows.kernel"))?;
        SHADOW_BIAS.check(self.bias).map_err(at("shadows.bias"))?;
        if let Some(d) = self.distance {
            POSITIVE.check(d).map_err(at("shadows.distance"))?;
        }
        Ok(())
    }

    /// The normal offset in texels: the filter's reach plus half a texel plus `bias`.
    #[must_use]
    pub fn normal_offset_texels(&self) -> f64 {
        f64::from(self.filter.kernel() - 1) / 2.0 + 0.5 + self.bias
    }
}
