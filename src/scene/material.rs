//! Phong materials.

use glam::DVec3;

/// Reflection coefficients of the illumination model, per RGB channel in 0..1, and the specular
/// exponent `n` (plastics about 5–10, metals about 100–200).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Material {
    /// Ambient reflection k_a.
    pub ka: DVec3,
    /// Diffuse reflection k_d.
    pub kd: DVec3,
    /// Specular reflection k_s.
    pub ks: DVec3,
    /// Specular exponent n (>= 0; 0 makes the specular term the constant k_s).
    pub n: f64,
    /// Texture maps multiplying k_a, k_d and k_s per channel (`k_d(u, v) = k_d · map(u, v)`).
    pub maps: Maps,
}

/// Which of the scene's textures ([`Scene::textures`](crate::Scene::textures)) multiply a
/// material's factors; `None` leaves a factor constant.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Maps {
    /// Multiplies k_a.
    pub ka: Option<usize>,
    /// Multiplies k_d.
    pub kd: Option<usize>,
    /// Multiplies k_s.
    pub ks: Option<usize>,
}

impl Maps {
    /// No maps.
    pub const NONE: Maps = Maps {
        ka: None,
        kd: None,
        ks: None,
    };

    /// Whether no factor has a map.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        *self == Self::NONE
    }

    /// The three slots: k_a, k_d, k_s.
    #[must_use]
    pub fn slots(&self) -> [Option<usize>; 3] {
        [self.ka, self.kd, self.ks]
    }
}

impl Default for Material {
    /// A grey plastic: k_a = k_d = 0.8, k_s = 0.2, n = 10.
    fn default() -> Self {
        Self {
            ka: DVec3::splat(0.8),
            kd: DVec3::splat(0.8),
            ks: DVec3::splat(0.2),
            n: 10.0,
            maps: Maps::NONE,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn maps_are_empty_only_without_a_map_in_any_slot() {
        assert!(Maps::NONE.is_empty() && Maps::default().is_empty());
        for slot in 0..3 {
            let mut maps = Maps::NONE;
            *[&mut maps.ka, &mut maps.kd, &mut maps.ks][slot] = Some(0);
            assert!(!maps.is_empty(), "slot {slot}");
            assert_eq!(maps.slots()[slot], Some(0));
        }
    }
}
