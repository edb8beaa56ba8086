//! Light sources: ambient, point, spot and directional.

use glam::DVec3;

/// Distance attenuation `f_at = min(1 / (c1 + c2 d + c3 d²), 1)` of a positional light.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Attenuation {
    /// Constant term c1.
    pub constant: f64,
    /// Linear term c2.
    pub linear: f64,
    /// Quadratic term c3.
    pub quadratic: f64,
}

impl Attenuation {
    /// No attenuation: (1, 0, 0).
    pub const NONE: Self = Self {
        constant: 1.0,
        linear: 0.0,
        quadratic: 0.0,
    };

    /// Whether this is (1, 0, 0), i.e. f_at is identically 1.
    #[must_use]
    pub fn is_none(&self) -> bool {
        *self == Self::NONE
    }

    /// The coefficients as an array `[c1, c2, c3]`.
    #[must_use]
    pub fn to_array(self) -> [f64; 3] {
        [self.constant, self.linear, self.quadratic]
    }
}

impl Default for Attenuation {
    fn default() -> Self {
        Self::NONE
    }
}

/// The ambient light `I_a = color * intensity`: no position, never attenuated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ambient {
    /// RGB colour.
    pub color: DVec3,
    /// Scalar intensity.
    pub intensity: f64,
}

impl Ambient {
    /// No ambient light.
    pub const NONE: Self = Self {
        color: DVec3::ONE,
        intensity: 0.0,
    };

    /// `I_a` per channel.
    #[must_use]
    pub fn radiance(&self) -> DVec3 {
        self.color * self.intensity
    }
}

impl Default for Ambient {
    fn default() -> Self {
        Self::NONE
    }
}

/// A light source with a position or a direction. Its intensity per channel is
/// `I_p = color * intensity`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Light {
    /// Emits equally in all directions from a point.
    Point {
        /// Position in world space.
        position: DVec3,
        /// RGB colour.
        color: DVec3,
        /// Scalar intensity.
        intensity: f64,
        /// Distance attenuation.
        attenuation: Attenuation,
        /// Whether surfaces between the light and a point block its direct term (a shadow map;
        /// `[[light]] shadows` in scene files). Default false.
        shadows: bool,
    },
    /// A cone of light with its apex at `position`.
    Spot {
        /// Position of the apex in world space.
        position: DVec3,
        /// Unit axis of the cone: the way the light travels.
        direction: DVec3,
        /// Half-aperture of the cone in degrees: outside it the light contributes nothing.
        cone_deg: f64,
        /// Half-aperture of the fully lit core, `<= cone_deg`. Between the two the light falls off
        /// smoothly (a smoothstep in the cosine); equal to `cone_deg` gives a hard edge.
        inner_cone_deg: f64,
        /// RGB colour.
        color: DVec3,
        /// Scalar intensity.
        intensity: f64,
        /// Distance attenuation.
        attenuation: Attenuation,
        /// Whether surfaces between the light and a point block its direct term (a shadow map;
        /// `[[light]] shadows` in scene files). Default false.
        shadows: bool,
    },
    /// A light at infinity: parallel rays, never attenuated.
    Directional {
        /// Unit direction the light travels in.
        direction: DVec3,
        /// RGB colour.
        color: DVec3,
        /// Scalar intensity.
        intensity: f64,
        /// Whether surfaces between the light and a point block its direct term (a shadow map).
        /// Default false.
        shadows: bool,
    },
}

impl Light {
    /// `I_p = color * intensity` per channel.
    #[must_use]
    pub fn radiance(&self) -> DVec3 {
        match *self {
            Light::Point {
                color, intensity, ..
            }
            | Light::Spot {
                color, intensity, ..
            }
            | Light::Directional {
                color, intensity, ..
            } => color * intensity,
        }
    }

    /// The light's attenuation; directional lights have none.
    #[must_use]
    pub fn attenuation(&self) -> Attenuation {
        match *self {
            Light::Point { attenuation, .. } | Light::Spot { attenuation, .. } => attenuation,
            Light::Directional { .. } => Attenuation::NONE,
        }
    }

    /// Whether the light casts shadows.
    #[must_use]
    pub fn casts_shadows(&self) -> bool {
        match *self {
            Light::Point { shadows, .. }
            | Light::Spot { shadows, .. }
            | Light::Directional { shadows, .. } => shadows,
        }
    }

    /// A short name of the kind: "point", "spot" or "directional".
    #[must_use]
    pub fn kind_name(&self) -> &'static str {
        match self {
            Light::Point { .. } => "point",
            Light::Spot { .. } => "spot",
            Light::Directional { .. } => "directional",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn attenuation_none_is_one_zero_zero_and_each_kind_has_its_name() {
        assert!(Attenuation::NONE.is_none() && Attenuation::default().is_none());
        let a = Attenuation {
            constant: 1.0,
            linear: 0.5,
            quadratic: 0.25,
        };
        assert!(!a.is_none());
        assert_eq!(a.to_array(), [1.0, 0.5, 0.25]);
        let names = [
            Light::point(DVec3::Y),
            Light::spot(DVec3::Y, -DVec3::Y, 30.0),
            Light::directional(-DVec3::Y),
        ]
        .map(|l| l.kind_name());
        assert_eq!(names, ["point", "spot", "directional"]);
    }
}
