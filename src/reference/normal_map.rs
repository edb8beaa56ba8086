//! A Phong pixel's normal turned by its normal map, as the GPU turns it (shaders/mesh.wgsl
//! `phong_color`, maps.wgsl `mapped_normal`): the interpolated MikkTSpace tangent frame, turned
//! with the whole frame on a back face, and the map's texel through
//! `crate::lighting::normal_mapped`; with how far the GPU's normal may lie from it (the
//! normal's uncertainty `δN`, a length in the unit sphere), which `shading::light_error` carries
//! into the diffuse and specular bounds (`docs/verify.md`, rules (b) and (d)).
//!
//! Derivation of `δN`. The GPU builds `v = t m'ₓ + b m'ᵧ + n m'_z` from the orthonormal frame
//! (t, b, n) and `m' = (s mₓ, s mᵧ, m_z)`, `m = 2 texel − 1`, s the map's scale, and lights with
//! `N = v / |v|`. The GPU's v is the reference's plus some δ; where `r = |δ| / |v| < 1` the two
//! make an angle θ with `sin θ ≤ r` (the distance from v to the GPU's direction is at most |δ|)
//! and θ < 90°, so their unit vectors lie `2 sin(θ/2) ≤ 2 sin(asin(r) / 2)` apart; where
//! `r ≥ 1` nothing is known but that (2). That bounds `δN`, whatever makes δ:
//! - filtering: each texel channel lies within its spread σ (rule (d), `maps::sampled`), so
//!   `m'` within `2 (s σₓ, s σᵧ, σ_z)` per component; the frame being orthonormal,
//!   `|δv| ≤ 2 √(s² σₓ² + s² σᵧ² + σ_z²)`;
//! - the frame's f32 arithmetic (rule (b)), in ULPs of values of size ≤ 1 (the tangents and
//!   normals are unit, |t₀| ≤ 1 interpolated): the vertex stage's `M t` (M rounded to f32, 3
//!   products and 2 sums: 6, for a well-conditioned M as the normal's own bound assumes) and
//!   its normalize (8), the interpolation (4; 2 more where it is screen-linear: `× w`, `/ w`):
//!   t₀ within 20. Gram–Schmidt `t₀ − n (n·t₀)`: the dot's 5 roundings and t₀'s and n's errors
//!   (20 + δn), the product and difference 2 more, and n's error again: absolute
//!   `e⊥ = 47 ULP + 2 δn`; its normalize amplifies that by `2 / |t₀⊥|` (the rule above) and
//!   adds 8: `δt`. The bitangent `n × t` (2 products, 1 sum): `δb ≤ δn + δt + 3 ULP`. Then `m'`
//!   (2 t − 1 and × s: 2) and the sum (3 products, 2 sums: 5) relative to `Σ|m'|`:
//!   `|δv| ≤ Σ|m'| (δb + 7 ULP)` (δb ≥ δt, δn bounds each vector's error). δn is the
//!   interpolated normal's normalize, 16 ULP (`light_error`'s `en`), which also bounds N's own
//!   normalize.
//! - the bitangent's sign: w is ±1 at every corner MikkTSpace writes; interpolated within 6 ULP
//!   of 0 its sign is the GPU's rounding's to choose, and `b m'ᵧ` may turn: `|δv| += 2 |m'ᵧ|`.

use glam::{DVec2, DVec3, DVec4};

use super::geometry::{Surface, Tri};
use super::maps;
use crate::scene::Scene;

/// One ULP of a value in [1/2, 1) (2^-23, `shading::ULP`, which depends on this module).
const ULP: f64 = 1.0 / 8_388_608.0;

/// The normal the GPU lights a Phong pixel with where surface `s` draws a normal map, and its
/// uncertainty δN: `n` (the interpolated normal, turned to the visible side as `phong_normal`
/// turns it) turned by the texel at `uv` in the frame of the tangents interpolated with
/// weights `w`; `shows_front` says whether the front face is seen (a back face turns the
/// frame). `None` where no normal map is drawn.
pub(crate) fn turned(
    scene: &Scene,
    s: &Surface,
    tri: &Tri,
    (w, uv, duv): (DVec3, Option<DVec2>, &[(DVec2, DVec2); 2]),
    n: DVec3,
    shows_front: bool,
) -> Option<(DVec3, f64)> {
    let tangents = s.tangents.as_ref()?;
    let (texel, spread) = maps::normal_texel(scene, s, uv, duv)?;
    let corner = |k: usize| tangents[tri.index as usize * 3 + k];
    let frame_sign = if shows_front { 1.0 } else { -1.0 };
    let tangent: DVec4 = (corner(0) * w.x + corner(1) * w.y + corner(2) * w.z) * frame_sign;
    let scale = s.material.normal_scale;
    let turned = crate::lighting::normal_mapped(n, tangent, texel, scale);
    // The terms of the derivation in the module's comment.
    let m = (texel * 2.0 - DVec3::ONE) * DVec3::new(scale, scale, 1.0);
    let t0 = tangent.truncate();
    let t_perp = t0 - n * n.dot(t0);
    let v = if t_perp.length() > 0.0 {
        let t = t_perp.normalize();
        let b = n.cross(t) * if tangent.w >= 0.0 { 1.0 } else { -1.0 };
        t * m.x + b * m.y + n * m.z
    } else {
        n * m.z
    };
    let filter = 2.0 * (spread * DVec3::new(scale, scale, 1.0)).length();
    let screen = scene.shading.interpolation == crate::scene::Interpolation::Screen;
    let dn = 16.0 * ULP;
    let e_perp = (47.0 + if screen { 2.0 } else { 0.0 }) * ULP + 2.0 * dn;
    let dt = 2.0 * e_perp / t_perp.length().max(1e-300) + 8.0 * ULP;
    let db = dn + dt + 3.0 * ULP;
    let arithmetic = m.abs().element_sum() * (db + 7.0 * ULP);
    let sign = if tangent.w.abs() <= 6.0 * ULP {
        2.0 * m.y.abs()
    } else {
        0.0
    };
    let dv = filter + arithmetic + sign;
    let r = dv / v.length().max(1e-300);
    let uncertainty = if r < 1.0 {
        2.0 * (r.asin() / 2.0).sin()
    } else {
        2.0
    };
    Some((turned, uncertainty))
}
