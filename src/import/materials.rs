//! Materials of model files mapped to shade's Phong coefficients (see `docs/models.md`).

use glam::DVec3;

use crate::scene::Material;

/// The largest specular exponent a glTF roughness maps to (roughness 0, a mirror).
pub const MAX_EXPONENT: f64 = 1000.0;

/// The specular exponent `n` of shade's `(R·V)^n` lobe for a glTF `roughness` in 0..1:
/// `n = clamp(1 / (2 r⁴) − 1/2, 1, 1000)`.
///
/// With `α = r²` the GGX/Beckmann width, `2/α² − 2` is the Blinn-Phong exponent of the same lobe
/// (Walter et al. 2007), and the Phong `(R·V)` lobe is about 4 times wider in exponent, hence
/// `(2/α² − 2) / 4`. The clamp keeps the lobe finite for `r = 0` and at least linear for `r = 1`.
///
/// ```
/// use shade::import::exponent_from_roughness;
/// assert_eq!(exponent_from_roughness(0.5), 7.5);
/// assert_eq!(exponent_from_roughness(1.0), 1.0);
/// assert_eq!(exponent_from_roughness(0.0), 1000.0);
/// ```
#[must_use]
pub fn exponent_from_roughness(roughness: f64) -> f64 {
    let r = if roughness.is_finite() {
        roughness.clamp(0.0, 1.0)
    } else {
        1.0
    };
    let r4 = r * r * r * r;
    if r4 <= 0.0 {
        return MAX_EXPONENT;
    }
    (0.5 / r4 - 0.5).clamp(1.0, MAX_EXPONENT)
}

/// shade's Phong material for glTF metallic-roughness factors (`base` linear RGB, `metallic`
/// and `roughness` in 0..1):
///
/// * `k_d = base · (1 − metallic)`: metals have no diffuse term;
/// * `k_a = base`: the ambient light stands for the environment, reflected diffusely by
///   dielectrics and specularly by metals, in the base colour either way;
/// * `F0 = 0.04 · (1 − metallic) + base · metallic` (the reflectance at normal incidence);
/// * `n =` [`exponent_from_roughness`]`(roughness)`;
/// * `k_s = F0 · min((n + 2) / 2, 1 / max(F0))`: the energy-normalised Phong lobe's peak
///   `(n + 2) / 2π` relative to the Lambert term `1/π`, scaled down as a whole (keeping its hue)
///   where its largest channel would pass 1.
///
/// Vertex colours (glTF `COLOR_0`) multiply k_a and k_d on the GPU, as they multiply the base
/// colour in glTF.
///
/// ```
/// use glam::DVec3;
/// let plastic = shade::import::phong_from_metallic_roughness(DVec3::new(0.8, 0.1, 0.1), 0.0, 0.5);
/// assert_eq!(plastic.kd, DVec3::new(0.8, 0.1, 0.1));
/// assert_eq!(plastic.n, 7.5);
/// assert!((plastic.ks.x - 0.04 * 4.75).abs() < 1e-12);
/// let gold = shade::import::phong_from_metallic_roughness(DVec3::new(1.0, 0.78, 0.34), 1.0, 0.2);
/// assert_eq!(gold.kd, DVec3::ZERO);
/// assert_eq!(gold.ks, DVec3::new(1.0, 0.78, 0.34));
/// ```
#[must_use]
pub fn phong_from_metallic_roughness(base: DVec3, metallic: f64, roughness: f64) -> Material {
    let base = unit(base, DVec3::ONE);
    let m = if metallic.is_finite() {
        metallic.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let n = exponent_from_roughness(roughness);
    let f0 = DVec3::splat(0.04) * (1.0 - m) + base * m;
    let peak = f0.max_element();
    let scale = if peak > 0.0 {
        ((n + 2.0) / 2.0).min(1.0 / peak)
    } else {
        0.0
    };
    Material {
        ka: base,
        kd: base * (1.0 - m),
        ks: (f0 * scale).clamp(DVec3::ZERO, DVec3::ONE),
        n,
        ..Material::default()
    }
}

/// shade's Phong material for an MTL material: `Ka`, `Kd`, `Ks`, `Ns` and the `illum` model.
///
/// Missing values: `Kd` 0.8, `Ka` = `Kd`, `Ks` 0, `Ns` 10. Colours are clamped to 0..1, `Ns`
/// to 0..1000. `illum 0` (a constant colour) gives `k_a = Kd`, `k_d = k_s = 0`: the colour
/// scaled by the ambient light only; `illum 1` (no highlight) drops `Ks`; `illum 2` and no
/// `illum` keep all terms; higher models (reflection, refraction) are drawn as `illum 2`.
///
/// ```
/// use glam::DVec3;
/// let kd = [0.5, 0.25, 0.125];
/// let m = shade::import::phong_from_mtl(None, Some(kd), Some([0.5; 3]), Some(96.0), Some(1));
/// assert_eq!(m.ka, DVec3::new(0.5, 0.25, 0.125));
/// assert_eq!(m.ks, DVec3::ZERO);
/// assert_eq!(m.n, 96.0);
/// ```
#[must_use]
pub fn phong_from_mtl(
    ka: Option<[f32; 3]>,
    kd: Option<[f32; 3]>,
    ks: Option<[f32; 3]>,
    ns: Option<f32>,
    illum: Option<u8>,
) -> Material {
    let v = |c: Option<[f32; 3]>| c.map(|c| DVec3::from_array(c.map(f64::from)));
    let kd = unit(v(kd).unwrap_or(DVec3::splat(0.8)), DVec3::splat(0.8));
    let ka = v(ka).map_or(kd, |a| unit(a, kd));
    let ks = v(ks).map_or(DVec3::ZERO, |s| unit(s, DVec3::ZERO));
    let n = ns
        .map(f64::from)
        .filter(|n| n.is_finite())
        .map_or(10.0, |n| n.clamp(0.0, 1000.0));
    match illum {
        Some(0) => Material {
            ka: kd,
            kd: DVec3::ZERO,
            ks: DVec3::ZERO,
            n,
            ..Material::default()
        },
        Some(1) => Material {
            ka,
            kd,
            ks: DVec3::ZERO,
            n,
            ..Material::default()
        },
        _ => Material {
            ka,
            kd,
            ks,
            n,
            ..Material::default()
        },
    }
}

/// `c` clamped to 0..1 per channel, or `fallback` if any channel is not finite.
fn unit(c: DVec3, fallback: DVec3) -> DVec3 {
    if c.is_finite() {
        c.clamp(DVec3::ZERO, DVec3::ONE)
    } else {
        fallback
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exponent_falls_with_roughness() {
        let mut last = f64::INFINITY;
        for i in 0..=20 {
            let n = exponent_from_roughness(f64::from(i) / 20.0);
            assert!(n <= last && (1.0..=MAX_EXPONENT).contains(&n), "{i}: {n}");
            last = n;
        }
        assert_eq!(exponent_from_roughness(f64::NAN), 1.0);
        assert_eq!(exponent_from_roughness(-3.0), MAX_EXPONENT);
    }

    #[test]
    fn metallic_roughness_mapping() {
        let d = phong_from_metallic_roughness(DVec3::ONE, 0.0, 1.0);
        assert_eq!(d.kd, DVec3::ONE);
        assert_eq!(d.n, 1.0);
        assert!((d.ks - DVec3::splat(0.06)).length() < 1e-12, "{}", d.ks);
        // A smooth dielectric's highlight is capped at 1, hue kept.
        let s = phong_from_metallic_roughness(DVec3::new(0.2, 0.4, 0.6), 0.0, 0.1);
        assert_eq!(s.ks, DVec3::ONE);
        // Half metal.
        let h = phong_from_metallic_roughness(DVec3::new(1.0, 0.5, 0.0), 0.5, 0.5);
        assert!((h.kd - DVec3::new(0.5, 0.25, 0.0)).length() < 1e-12);
        assert!(
            (h.ks - DVec3::new(0.52, 0.27, 0.02) / 0.52).length() < 1e-9,
            "{}",
            h.ks
        );
        // Out-of-range and non-finite inputs are clamped or replaced.
        let w = phong_from_metallic_roughness(DVec3::new(2.0, f64::NAN, 0.0), 7.0, 0.5);
        assert_eq!(w.ka, DVec3::ONE);
        assert_eq!(w.kd, DVec3::ZERO);
    }

    #[test]
    fn mtl_mapping() {
        let d = phong_from_mtl(None, None, None, None, None);
        assert_eq!(
            (d.ka, d.kd, d.ks, d.n),
            (DVec3::splat(0.8), DVec3::splat(0.8), DVec3::ZERO, 10.0)
        );
        let c = phong_from_mtl(
            Some([0.1; 3]),
            Some([0.5, 0.2, 0.1]),
            Some([1.0; 3]),
            Some(50.0),
            Some(0),
        );
        assert_eq!(
            (c.ka, c.kd, c.ks),
            (
                DVec3::from_array([0.5f32, 0.2, 0.1].map(f64::from)),
                DVec3::ZERO,
                DVec3::ZERO
            )
        );
        let lamp = phong_from_mtl(
            Some([20.0; 3]),
            Some([1.0; 3]),
            Some([0.0; 3]),
            Some(5000.0),
            Some(2),
        );
        assert_eq!((lamp.ka, lamp.n), (DVec3::ONE, 1000.0));
        let p = phong_from_mtl(
            Some([0.0; 3]),
            Some([0.64, 0.48, 0.32]),
            Some([0.5; 3]),
            Some(96.0),
            Some(2),
        );
        assert_eq!((p.ka, p.ks, p.n), (DVec3::ZERO, DVec3::splat(0.5), 96.0));
    }
}
