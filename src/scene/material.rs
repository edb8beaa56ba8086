//! Phong materials.

use glam::DVec3;

/// Reflection coefficients of the illumination model, per RGB channel in 0..1, and the specular
/// exponent `n` (plastics about 5–10, metals about 100–200); the emission `k_e`; which sides are
/// drawn and how the base colour's alpha is used.
///
/// Build one with [`Material::default`], [`Material::of_color`] or [`Material::matte`] and the
/// setters, or with `..Material::default()` after the fields you set.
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
    /// Emitted light k_e per channel in 0..1: added to the sum before the tone map, with no light
    /// at all (glTF `emissiveFactor`). Zero by default.
    pub ke: DVec3,
    /// Texture maps multiplying k_a, k_d, k_s and k_e per channel (`k_d(u, v) = k_d · map(u, v)`).
    pub maps: Maps,
    /// Whether both sides of each polygon are drawn (the default, and the lecture's rule: a back
    /// face is lit with its normal turned to the eye). `false` culls the faces whose vertices are
    /// clockwise on screen, as glTF's `doubleSided: false` defines it.
    pub double_sided: bool,
    /// The base colour's alpha factor in 0..1; the k_d map's alpha multiplies it (glTF
    /// `baseColorFactor[3]` × the base colour texture's alpha). Used by [`AlphaMode::Mask`] and
    /// [`AlphaMode::Blend`].
    pub opacity: f64,
    /// What the alpha does: nothing (opaque, the default), keep and drop pixels by a cutoff, or
    /// blend the surface over what is behind it.
    pub alpha_mode: AlphaMode,
    /// The normal map's scale (glTF `normalTexture.scale`): its tangent-space x and y are
    /// multiplied by it before the normal is renormalised. 1 by default.
    pub normal_scale: f64,
}

/// What a material's alpha (its [`Material::opacity`] × the k_d map's alpha) does to a pixel.
#[non_exhaustive]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum AlphaMode {
    /// The alpha is ignored: the surface is opaque (the lecture's model).
    #[default]
    Opaque,
    /// A pixel is drawn where the alpha is `>= cutoff` and dropped (not drawn at all, the
    /// surfaces behind it show) where it is below; `cutoff` in 0..1 (glTF `MASK`,
    /// `alphaCutoff`, 0.5 by default).
    Mask {
        /// The smallest alpha that is drawn.
        cutoff: f64,
    },
    /// The surface is composited over what lies behind it: `c = α c_surface + (1 − α) c_behind`
    /// (glTF `BLEND`). Blended surfaces are drawn after the opaque ones, each object whole,
    /// back to front by the distance of its bounds' centre from the eye, without writing depth:
    /// exact where the objects do not interleave in depth (`shade report` measures the error
    /// where they do).
    Blend,
}

impl AlphaMode {
    /// glTF's default cutoff for `MASK`.
    pub const DEFAULT_CUTOFF: f64 = 0.5;

    /// The cutoff of a mask, `None` for other modes.
    #[must_use]
    pub fn cutoff(self) -> Option<f64> {
        match self {
            AlphaMode::Mask { cutoff } => Some(cutoff),
            AlphaMode::Opaque | AlphaMode::Blend => None,
        }
    }

    /// Whether the surface is blended over what lies behind it.
    #[must_use]
    pub fn blends(self) -> bool {
        self == AlphaMode::Blend
    }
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
    /// Multiplies k_e (sRGB-encoded, as glTF's `emissiveTexture`).
    pub ke: Option<usize>,
    /// A tangent-space normal map (linear values, glTF's `normalTexture`): turns the normal per
    /// pixel in Phong mode, scaled by [`Material::normal_scale`]; left out in flat and Gouraud
    /// modes, which do not evaluate the model per pixel.
    pub normal: Option<usize>,
}

impl Maps {
    /// No maps.
    pub const NONE: Maps = Maps {
        ka: None,
        kd: None,
        ks: None,
        ke: None,
        normal: None,
    };

    /// The scene-file keys of the slots, in [`Maps::slots`] order.
    pub const KEYS: [&'static str; 5] = ["ka_map", "kd_map", "ks_map", "ke_map", "normal_map"];

    /// Whether no factor has a map.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        *self == Self::NONE
    }

    /// The five slots: k_a, k_d, k_s, k_e and the normal map.
    #[must_use]
    pub fn slots(&self) -> [Option<usize>; 5] {
        [self.ka, self.kd, self.ks, self.ke, self.normal]
    }
}

impl Default for Material {
    /// A grey plastic: k_a = k_d = 0.8, k_s = 0.2, n = 10; no emission, two-sided, opaque.
    fn default() -> Self {
        Self {
            ka: DVec3::splat(0.8),
            kd: DVec3::splat(0.8),
            ks: DVec3::splat(0.2),
            n: 10.0,
            ke: DVec3::ZERO,
            maps: Maps::NONE,
            double_sided: true,
            opacity: 1.0,
            alpha_mode: AlphaMode::Opaque,
            normal_scale: 1.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn maps_are_empty_only_without_a_map_in_any_slot() {
        assert!(Maps::NONE.is_empty() && Maps::default().is_empty());
        for slot in 0..5 {
            let mut maps = Maps::NONE;
            *[
                &mut maps.ka,
                &mut maps.kd,
                &mut maps.ks,
                &mut maps.ke,
                &mut maps.normal,
            ][slot] = Some(0);
            assert!(!maps.is_empty(), "slot {slot}");
            assert_eq!(maps.slots()[slot], Some(0));
        }
    }
}
