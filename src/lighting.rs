//! The illumination equation in f64: the oracle that GPU output is compared with.
//!
//! Per RGB channel,
//! `I = I_a k_a + k_e + Σ_i I_pi f_at,i S_i [k_d (L_i·N) + k_s (R_i·V)^n]`
//! with `f_at = min(1 / (c1 + c2 d + c3 d²), 1)` for positional lights (1 for directional ones),
//! `S_i` the spotlight cone factor (1 for other lights), and `(N·H)^n`, `H = (L+V)/|L+V|`, in
//! place of `(R·V)^n` for Blinn-Phong. A light contributes nothing where `L·N <= 0`. `k_e` is
//! the material's emission (zero unless it is set): light of its own, with no light at all.
//!
//! Shadows: [`shade_visible`] multiplies each light's term by its visibility `V_i` from the
//! point, found by a shadow ray against every triangle of the scene ([`Occluders`]).
//!
//! This module is deliberately plain: no GPU types, no shared code with the shaders, every rule
//! written once and in the order of the equation.

use glam::DVec3;

mod bvh;
mod term;
mod visibility;

pub use bvh::{hit as ray_triangle, Bvh};
pub use term::{Term, TermParseError};
pub use visibility::{shade_visible, Occluders};

use crate::scene::{Ambient, Attenuation, Light, LightKind, Material, SpecularForm, ToneMap};

/// Below this distance a positional light is "on the surface": its direction is undefined and it
/// contributes nothing (the limit of `L·N` for a light approaching a surface along it is 0).
pub const MIN_LIGHT_DISTANCE: f64 = 1e-12;

/// `f_at = min(1 / (c1 + c2 d + c3 d²), 1)`, written as `1 / max(c1 + c2 d + c3 d², 1)` so that
/// zero coefficients never divide by zero.
#[must_use]
pub fn attenuation_factor(att: Attenuation, distance: f64) -> f64 {
    let denom = att.constant + att.linear * distance + att.quadratic * distance * distance;
    1.0 / denom.max(1.0)
}

/// The spotlight factor for a point whose direction from the light makes cosine `cos_angle` with
/// the cone axis: 1 inside the inner cone, 0 outside the outer cone, a smoothstep in the cosine
/// between them; a hard edge (0 or 1) when the two cones are equal.
#[must_use]
pub fn spot_factor(cone_deg: f64, inner_cone_deg: f64, cos_angle: f64) -> f64 {
    let cos_outer = cone_deg.to_radians().cos();
    let cos_inner = inner_cone_deg.to_radians().cos();
    if cos_outer >= 1.0 {
        // A cone of 0° lights nothing, not even its own axis.
        return 0.0;
    }
    if cos_inner - cos_outer <= 1e-6 {
        // Hard edge. A point exactly on the edge is lit.
        if cos_angle >= cos_outer {
            1.0
        } else {
            0.0
        }
    } else {
        let t = ((cos_angle - cos_outer) / (cos_inner - cos_outer)).clamp(0.0, 1.0);
        t * t * (3.0 - 2.0 * t)
    }
}

/// The specular highlight term `(R·V)^n` or `(N·H)^n` for unit `l`, `n_`, `v` with `L·N > 0`.
/// `n = 0` gives 1 (the term is the constant k_s), and a negative base gives 0.
#[must_use]
pub fn specular_term(form: SpecularForm, l: DVec3, normal: DVec3, v: DVec3, n: f64) -> f64 {
    let base = match form {
        SpecularForm::Phong => {
            let r = 2.0 * l.dot(normal) * normal - l;
            r.dot(v)
        }
        SpecularForm::BlinnPhong => match (l + v).try_normalize() {
            Some(h) => normal.dot(h),
            None => 0.0,
        },
    };
    if n == 0.0 {
        1.0
    } else if base <= 0.0 {
        0.0
    } else if base >= 1.0 {
        1.0
    } else {
        base.powf(n)
    }
}

/// The unit vector from `p` to a light at `position`, and the distance; `None` closer than
/// [`MIN_LIGHT_DISTANCE`].
fn toward(position: DVec3, p: DVec3) -> Option<(DVec3, f64)> {
    let to_light = position - p;
    let d = to_light.length();
    (d >= MIN_LIGHT_DISTANCE).then(|| (to_light / d, d))
}

/// The contribution of one light at surface point `p` with unit normal `normal`, seen from `eye`.
#[must_use]
pub fn light_contribution(
    light: &Light,
    material: &Material,
    form: SpecularForm,
    p: DVec3,
    normal: DVec3,
    eye: DVec3,
) -> DVec3 {
    let Some(v) = (eye - p).try_normalize() else {
        return DVec3::ZERO;
    };
    // L, f_at and the spot factor; a positional light on the surface point contributes nothing.
    let (l, f_at, spot) = match light.kind {
        LightKind::Directional { direction, .. } => (-direction.normalize(), 1.0, 1.0),
        LightKind::Point {
            position,
            attenuation,
            ..
        } => {
            let Some((l, d)) = toward(position, p) else {
                return DVec3::ZERO;
            };
            (l, attenuation_factor(attenuation, d), 1.0)
        }
        LightKind::Spot {
            position,
            direction,
            cone_deg,
            inner_cone_deg,
            attenuation,
            ..
        } => {
            let Some((l, d)) = toward(position, p) else {
                return DVec3::ZERO;
            };
            let cos_angle = (-l).dot(direction.normalize());
            (
                l,
                attenuation_factor(attenuation, d),
                spot_factor(cone_deg, inner_cone_deg, cos_angle),
            )
        }
    };
    let n_dot_l = normal.dot(l);
    if n_dot_l <= 0.0 || spot == 0.0 {
        return DVec3::ZERO;
    }
    let diffuse = material.kd * n_dot_l;
    let specular = material.ks * specular_term(form, l, normal, v, material.n);
    light.radiance() * f_at * spot * (diffuse + specular)
}

/// What the equation is evaluated with at a surface: the ambient light, the lights, the
/// surface's material and the specular form. The arguments [`shade`], [`shade_clamped`] and
/// [`shade_visible`] share, in one place.
#[derive(Debug, Clone, Copy)]
pub struct Model<'a> {
    /// `I_a`.
    pub ambient: &'a Ambient,
    /// The lights, summed over.
    pub lights: &'a [Light],
    /// `k_a`, `k_d`, `k_s` and `n`.
    pub material: &'a Material,
    /// `(R·V)^n` or `(N·H)^n`.
    pub form: SpecularForm,
}

impl<'a> Model<'a> {
    /// `scene`'s ambient light, lights and specular form, with `material`.
    #[must_use]
    pub fn of(scene: &'a crate::scene::Scene, material: &'a Material) -> Self {
        Self {
            ambient: &scene.ambient,
            lights: &scene.lights,
            material,
            form: scene.shading.specular,
        }
    }

    /// The same model with other lights.
    #[must_use]
    pub fn with_lights(self, lights: &'a [Light]) -> Self {
        Self { lights, ..self }
    }
}

/// The whole equation, unclamped: ambient plus emission plus the sum over the model's lights at
/// surface point `p` with unit normal `normal`, seen from `eye`.
#[must_use]
pub fn shade(model: &Model<'_>, p: DVec3, normal: DVec3, eye: DVec3) -> DVec3 {
    model.lights.iter().fold(
        model.ambient.radiance() * model.material.ka + model.material.ke,
        |acc, light| acc + light_contribution(light, model.material, model.form, p, normal, eye),
    )
}

/// [`shade`] clamped to `[0, 1]` per channel, as the renderer stores it before encoding.
#[must_use]
pub fn shade_clamped(model: &Model<'_>, p: DVec3, normal: DVec3, eye: DVec3) -> DVec3 {
    shade(model, p, normal, eye).clamp(DVec3::ZERO, DVec3::ONE)
}

/// The normal `n` (unit) turned by a tangent-space normal map whose texel there is `texel`
/// (linear, 0..1 per channel), with the map's `scale`, in the frame of `tangent` (xyz, made
/// orthogonal to `n`; w the sign of the bitangent `n × t`): `normalize(t m.x + b m.y + n m.z)`
/// with `m = 2 texel − 1` and its x, y times `scale` (glTF's `normalTexture`). A degenerate
/// result keeps `n`.
#[must_use]
pub fn normal_mapped(n: DVec3, tangent: glam::DVec4, texel: DVec3, scale: f64) -> DVec3 {
    let Some(t) = (tangent.truncate() - n * n.dot(tangent.truncate())).try_normalize() else {
        return n;
    };
    let b = n.cross(t) * if tangent.w >= 0.0 { 1.0 } else { -1.0 };
    let m = texel * 2.0 - DVec3::ONE;
    (t * (m.x * scale) + b * (m.y * scale) + n * m.z)
        .try_normalize()
        .unwrap_or(n)
}

/// Whether a pixel of a surface of `material` is drawn, where the k_d map's alpha there is
/// `map_alpha` (1 without a map): always for an opaque material; for a mask where
/// `opacity × map_alpha >= cutoff`. A dropped pixel shows what lies behind it.
#[must_use]
pub fn alpha_kept(material: &Material, map_alpha: f64) -> bool {
    material
        .alpha_mode
        .cutoff()
        .is_none_or(|cutoff| material.opacity * map_alpha >= cutoff)
}

/// The colour of a pixel where the ray meets `layers` (each the colour and alpha of a surface
/// there, in any order of `depth`, the distance along the ray) in front of `behind`: composited
/// exactly, back to front, `c = α c_layer + (1 − α) c` for each layer from the farthest. An
/// opaque layer (α = 1) hides everything behind it.
#[must_use]
pub fn composite(layers: &[(f64, DVec3, f64)], behind: DVec3) -> DVec3 {
    let mut sorted = layers.to_vec();
    sorted.sort_by(|a, b| b.0.total_cmp(&a.0));
    sorted.iter().fold(behind, |c, &(_, color, alpha)| {
        color * alpha + c * (1.0 - alpha)
    })
}

/// Applies a tone map to a lit value: clamp to [0, 1], Reinhard `c / (1 + c)`, or nothing.
#[must_use]
pub fn tone_map(c: DVec3, map: ToneMap) -> DVec3 {
    match map {
        ToneMap::Clamp => c.clamp(DVec3::ZERO, DVec3::ONE),
        ToneMap::Reinhard => c / (DVec3::ONE + c),
        ToneMap::None => c,
    }
}

#[cfg(test)]
mod tests;
