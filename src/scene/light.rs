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

/// A light source with a position or a direction: what every light has (its colour,
/// intensity and whether it casts shadows) beside what its [`LightKind`] adds. Its intensity per
/// channel is `I_p = color * intensity`.
///
/// Made with [`Light::point`], [`Light::spot`] or [`Light::directional`] and the chained setters
/// ([`Light::color`], [`Light::intensity`], …); the fields are public to read and change.
#[non_exhaustive]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Light {
    /// RGB colour.
    pub color: DVec3,
    /// Scalar intensity.
    pub intensity: f64,
    /// Whether surfaces between the light and a point block its direct term (a shadow map;
    /// `[[light]] shadows` in scene files). Default false.
    pub shadows: bool,
    /// Where the light is and how it spreads.
    pub kind: LightKind,
}

/// What kind of light a [`Light`] is, with the fields of that kind.
#[non_exhaustive]
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LightKind {
    /// Emits equally in all directions from a point.
    Point {
        /// Position in world space.
        position: DVec3,
        /// Distance attenuation.
        attenuation: Attenuation,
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
        /// Distance attenuation.
        attenuation: Attenuation,
    },
    /// A light at infinity: parallel rays, never attenuated.
    Directional {
        /// Unit direction the light travels in.
        direction: DVec3,
    },
}

impl Light {
    /// A white light of intensity 1 of `kind`, casting no shadows.
    #[must_use]
    pub fn new(kind: LightKind) -> Self {
        Self {
            color: DVec3::ONE,
            intensity: 1.0,
            shadows: false,
            kind,
        }
    }

    /// `I_p = color * intensity` per channel.
    #[must_use]
    pub fn radiance(&self) -> DVec3 {
        self.color * self.intensity
    }

    /// The light's attenuation; directional lights have none.
    #[must_use]
    pub fn attenuation(&self) -> Attenuation {
        match self.kind {
            LightKind::Point { attenuation, .. } | LightKind::Spot { attenuation, .. } => {
                attenuation
            }
            LightKind::Directional { .. } => Attenuation::NONE,
        }
    }

    /// The light's position; `None` for a directional light.
    #[must_use]
    pub fn position(&self) -> Option<DVec3> {
        match self.kind {
            LightKind::Point { position, .. } | LightKind::Spot { position, .. } => Some(position),
            LightKind::Directional { .. } => None,
        }
    }

    /// The way the light travels; `None` for a point light.
    #[must_use]
    pub fn direction(&self) -> Option<DVec3> {
        match self.kind {
            LightKind::Spot { direction, .. } | LightKind::Directional { direction } => {
                Some(direction)
            }
            LightKind::Point { .. } => None,
        }
    }

    /// Whether the light casts shadows.
    #[must_use]
    pub fn casts_shadows(&self) -> bool {
        self.shadows
    }

    /// A short name of the kind: "point", "spot" or "directional".
    #[must_use]
    pub fn kind_name(&self) -> &'static str {
        match self.kind {
            LightKind::Point { .. } => "point",
            LightKind::Spot { .. } => "spot",
            LightKind::Directional { .. } => "directional",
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
