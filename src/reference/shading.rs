//! The value of a surface at a pixel, as the GPU's shading modes compute it (shaders/mesh.wgsl,
//! maps.wgsl), in f64 through `crate::lighting`: flat once per polygon at its centroid with its
//! normal turned to the eye; Gouraud per vertex (front and back colours, tone mapped per vertex)
//! interpolated; Phong per pixel with the interpolated normal renormalised. Each light's
//! diffuse and specular parts are the oracle's `light_contribution` with the other factor zero
//! (the model is linear in k_d and k_s, as `light_parts` uses), times the exact visibility.
//!
//! Besides the value, [`Shaded`] carries the f32 evaluation error the GPU's arithmetic may add
//! (`docs/verify.md`, rule (b)).

use glam::{DVec2, DVec3};

use super::geometry::{safe_normalize, Surface, Tri};
use super::maps::{self, MapValues};
use super::normal_map;
use crate::lighting::{light_contribution, tone_map, Occluders};
use crate::scene::{LightKind, Material, Scene, ShadingMode};

/// One ULP of a value in [1/2, 1): the unit of WGSL's accuracy table for values of size ≤ 1.
pub(crate) const ULP: f64 = 1.0 / 8_388_608.0; // 2^-23

/// Where on a triangle a value is wanted: the 3-D (perspective-correct) barycentrics, the
/// screen-linear ones, and the texture-coordinate derivatives for the LOD.
#[derive(Debug, Clone, Copy)]
pub(crate) struct At {
    pub bary: DVec3,
    pub screen: DVec3,
    pub shows_front: bool,
    /// The triangle's geometric normal turned to the eye (unit, or zero).
    pub geometric: DVec3,
    /// Texture-coordinate derivatives along x and y per pixel: the candidates the GPU's quad
    /// derivatives may give (fine: this row/column; coarse: the quad's first).
    pub duv: [(DVec2, DVec2); 2],
}

/// Per light: its diffuse part, specular part and visibility; the other terms; the value.
#[derive(Debug, Clone, Default)]
pub(crate) struct Shaded {
    /// Linear value before the tone map (what `light_sum`/`combine` give).
    pub sum: DVec3,
    /// The tone-mapped value (before encoding).
    pub mapped: DVec3,
    pub ambient: DVec3,
    pub emission: DVec3,
    pub diffuse: Vec<DVec3>,
    pub specular: Vec<DVec3>,
    pub visibility: Vec<f64>,
    /// f32 evaluation error of `sum`, per channel (absolute, linear units).
    pub error: DVec3,
    /// Per light: f32 error of its diffuse and specular parts.
    pub light_error: Vec<(DVec3, DVec3)>,
    /// Texture-filtering spread of each part (ambient, emission, per light diffuse and
    /// specular): the unmapped part times its map's spread (absolute, linear).
    pub texture: TexError,
    /// The fragment's alpha (opacity × the k_d map's alpha).
    pub alpha: f64,
}

/// The texture-filtering error of each part of the equation.
#[derive(Debug, Clone, Default)]
pub(crate) struct TexError {
    pub ambient: DVec3,
    pub emission: DVec3,
    pub diffuse: Vec<DVec3>,
    pub specular: Vec<DVec3>,
}

impl TexError {
    fn of(u: &Unmapped, ke: DVec3, maps: Option<&MapValues>) -> Self {
        let Some(m) = maps else {
            return Self {
                diffuse: vec![DVec3::ZERO; u.diffuse.len()],
                specular: vec![DVec3::ZERO; u.diffuse.len()],
                ..Self::default()
            };
        };
        Self {
            ambient: u.ambient.abs() * m.spread[0],
            emission: ke.abs() * m.spread[3],
            diffuse: u.diffuse.iter().map(|d| d.abs() * m.spread[1]).collect(),
            specular: u.specular.iter().map(|d| d.abs() * m.spread[2]).collect(),
        }
    }

    /// The whole sum's.
    pub fn total(&self) -> DVec3 {
        self.ambient
            + self.emission
            + self.diffuse.iter().sum::<DVec3>()
            + self.specular.iter().sum::<DVec3>()
    }
}

/// One light's parts at a point: diffuse, specular (each with f_at, S, V), V, and their f32
/// errors.
struct LightParts {
    diffuse: DVec3,
    specular: DVec3,
    visibility: f64,
    error: (DVec3, DVec3),
}

/// The f32 error of one light's parts at `p` with normal `n`, as rule (b) of docs/verify.md
/// derives it: relative errors of the diffuse chain, and the specular power's sensitivity
/// `n·b^(n−1)·δb` plus `pow = exp2(n·log2 b)`'s own table entries. `dn` is how far the GPU's
/// unit normal may lie from `n` beyond its own normalize (a normal map's, `normal_map::turned`;
/// 0 without one): L·N moves by at most `dn` (L unit), Blinn–Phong's N·H too; Phong's
/// R = 2(L·N)N − L is L mirrored in N, which turns by twice N's angle θ (`dn = 2 sin(θ/2)`), so
/// R moves by `2 sin θ ≤ 2 dn`, and R·V by as much (V unit).
fn light_error(
    scene: &Scene,
    light: &crate::scene::Light,
    m: &Material,
    (p, n, dn): (DVec3, DVec3, f64),
    parts: (DVec3, DVec3),
) -> (DVec3, DVec3) {
    let eye = scene.camera.eye;
    // The position's own f32 error: camera-relative coordinates interpolated in f32.
    let dp = (p - eye).length() * 4.0 * ULP;
    let (l, d) = match light.kind {
        LightKind::Directional { direction, .. } => (-direction.normalize(), f64::INFINITY),
        LightKind::Point { position, .. } | LightKind::Spot { position, .. } => {
            let to = position - p;
            (safe_normalize(to), to.length())
        }
    };
    let v = safe_normalize(eye - p);
    let dist_v = (eye - p).length().max(1e-300);
    // normalize = x · inverseSqrt(dot(x, x)): dot 5 roundings, inverseSqrt 2 ULP, product 1.
    let unit = 8.0 * ULP;
    let el = unit
        + if d.is_finite() {
            dp / d.max(1e-300)
        } else {
            0.0
        };
    let ev = unit + dp / dist_v;
    let en = 2.0 * unit;
    // Diffuse: L·N (3 products, 2 sums), × k_d, × radiance, × f_at (division: 2.5 ULP,
    // its polynomial 4 roundings), × spot (smoothstep: 8 roundings), × V.
    let rel_d = 25.0 * ULP;
    // I_p f_at S: the light's term with k_d = 1 and L·N = 1 (the oracle's own factors).
    let unit_material = Material {
        kd: DVec3::ONE,
        ks: DVec3::ZERO,
        ..*m
    };
    let scale = light_contribution(light, &unit_material, scene.shading.specular, p, l, eye);
    // L·N's absolute error el + en, where the term is lit or within that error of it.
    let dot_error = el + en + dn + 3.0 * ULP;
    let lit = l.dot(n) > -dot_error;
    let diffuse_error = parts.0.abs() * rel_d
        + if lit {
            scale * m.kd * dot_error
        } else {
            DVec3::ZERO
        };
    let shininess = m.n;
    let base = match scene.shading.specular {
        crate::scene::SpecularForm::Phong => (2.0 * l.dot(n) * n - l).dot(v),
        crate::scene::SpecularForm::BlinnPhong => n.dot(safe_normalize(l + v)),
    };
    let specular_error = if shininess == 0.0 || m.ks == DVec3::ZERO {
        parts.1.abs() * rel_d
    } else {
        // δb: R = 2(L·N)N − L and R·V from unit vectors with errors el, en, ev.
        let turned = match scene.shading.specular {
            crate::scene::SpecularForm::Phong => 2.0 * dn,
            crate::scene::SpecularForm::BlinnPhong => dn,
        };
        let db = 3.0 * en + 3.0 * el + ev + 8.0 * ULP + turned;
        let b = base.clamp(1e-30, 1.0);
        let x = shininess * b.log2();
        // log2: absolute 2^-21 on [0.5, 2], else 3 ULP; the product n·log2 b: 1 ULP;
        // exp2: 3 + 2|x| ULP (relative).
        let dlog = if b >= 0.5 {
            4.0 * ULP
        } else {
            3.0 * ULP * b.log2().abs()
        };
        let dx = shininess * dlog + x.abs() * ULP;
        // A relative error beyond 1 says only that the value lies between 0 and twice itself.
        let rel_pow = (std::f64::consts::LN_2 * dx + (3.0 + 2.0 * x.abs()) * ULP).min(1.0);
        // The base's error through the power: n b^(n−1) δb, relative n δb / b; at b within δb
        // of 0 or 1 the clamp bounds it by the value at b ± δb.
        let s = b.powf(shininess);
        let hi = (b + db).min(1.0).powf(shininess);
        let relative = shininess * db / b * s;
        let sensitivity = if relative.is_finite() {
            (hi - s).max(relative)
        } else {
            1.0
        };
        // The specular part at full size is bounded by radiance × f_at × S × k_s; its
        // sensitivity scales the part's own factors (parts.1 / s where s > 0).
        let factors = if s > 0.0 {
            parts.1.abs() / s
        } else if lit {
            scale * m.ks
        } else {
            DVec3::ZERO
        };
        parts.1.abs() * (rel_d + rel_pow) + factors * sensitivity.min(1.0)
    };
    // Where L·N lies within its own error of 0, the GPU may drop the light's term (`n_dot_l >
    // 0.0`): the specular part jumps there (the diffuse part is 0 at the threshold itself).
    let flip_spec = if l.dot(n).abs() <= dot_error {
        parts.1.abs()
    } else {
        DVec3::ZERO
    };
    // A hard spot edge: the whole term flips where the cosine lies within its error of the cone.
    let flip_all = match light.kind {
        LightKind::Spot {
            cone_deg,
            inner_cone_deg,
            direction,
            ..
        } => {
            let cos_outer = cone_deg.to_radians().cos();
            let hard = inner_cone_deg.to_radians().cos() - cos_outer <= 1e-6;
            let cos_angle = (-l).dot(direction.normalize());
            if hard && (cos_angle - cos_outer).abs() <= el + 4.0 * ULP {
                parts.0.abs() + parts.1.abs()
            } else {
                DVec3::ZERO
            }
        }
        _ => DVec3::ZERO,
    };
    (
        diffuse_error + flip_all,
        specular_error + flip_spec + flip_all,
    )
}

fn parts_at(
    scene: &Scene,
    occluders: &Occluders,
    m: &Material,
    (p, n, dn): (DVec3, DVec3, f64),
) -> Vec<LightParts> {
    let eye = scene.camera.eye;
    let form = scene.shading.specular;
    let diffuse_only = Material {
        ks: DVec3::ZERO,
        ..*m
    };
    let specular_only = Material {
        kd: DVec3::ZERO,
        ..*m
    };
    scene
        .lights
        .iter()
        .map(|light| {
            let visibility = occluders.visibility(light, p);
            let d = light_contribution(light, &diffuse_only, form, p, n, eye) * visibility;
            let s = if m.ks == DVec3::ZERO {
                DVec3::ZERO
            } else {
                light_contribution(light, &specular_only, form, p, n, eye) * visibility
            };
            let error = light_error(scene, light, m, (p, n, dn), (d, s));
            LightParts {
                diffuse: d,
                specular: s,
                visibility,
                error: (error.0 * visibility, error.1 * visibility),
            }
        })
        .collect()
}

/// Everything evaluated where the mode evaluates the model (a vertex, a centroid, a pixel),
/// before any map: the tint multiplies k_a and k_d.
#[derive(Debug, Clone, Default)]
struct Unmapped {
    ambient: DVec3,
    diffuse: Vec<DVec3>,
    specular: Vec<DVec3>,
    visibility: Vec<f64>,
    light_error: Vec<(DVec3, DVec3)>,
}

/// `pn`: the point, its unit normal and the normal's uncertainty (`light_error`'s `dn`).
fn unmapped(
    scene: &Scene,
    occluders: &Occluders,
    m: &Material,
    tint: DVec3,
    pn: (DVec3, DVec3, f64),
) -> Unmapped {
    let tinted = Material {
        ka: m.ka * tint,
        kd: m.kd * tint,
        ..*m
    };
    let parts = parts_at(scene, occluders, &tinted, pn);
    Unmapped {
        ambient: scene.ambient.radiance() * tinted.ka,
        diffuse: parts.iter().map(|l| l.diffuse).collect(),
        specular: parts.iter().map(|l| l.specular).collect(),
        visibility: parts.iter().map(|l| l.visibility).collect(),
        light_error: parts.iter().map(|l| l.error).collect(),
    }
}

impl Unmapped {
    /// The weighted sum of three (Gouraud: interpolation of per-vertex values).
    fn mix(items: [&Unmapped; 3], w: DVec3) -> Unmapped {
        let lights = items[0].diffuse.len();
        let lerp3 = |f: &dyn Fn(&Unmapped) -> DVec3| -> DVec3 {
            f(items[0]) * w.x + f(items[1]) * w.y + f(items[2]) * w.z
        };
        Unmapped {
            ambient: lerp3(&|u| u.ambient),
            diffuse: (0..lights).map(|i| lerp3(&|u| u.diffuse[i])).collect(),
            specular: (0..lights).map(|i| lerp3(&|u| u.specular[i])).collect(),
            visibility: (0..lights)
                .map(|i| lerp3(&|u| DVec3::splat(u.visibility[i])).x)
                .collect(),
            light_error: (0..lights)
                .map(|i| {
                    // Errors add with the weights' sizes (a helper point's may exceed 1).
                    let a = w.abs();
                    let e = |k: usize| items[k].light_error[i];
                    (
                        e(0).0 * a.x + e(1).0 * a.y + e(2).0 * a.z,
                        e(0).1 * a.x + e(1).1 * a.y + e(2).1 * a.z,
                    )
                })
                .collect(),
        }
    }
}

/// Whether the k_e term is drawn: a material emits, and its map (if any) can be drawn.
fn emits(s: &Surface) -> bool {
    s.material.ke.max_element() > 0.0 && (s.material.maps.ke.is_none() || s.uvs.is_some())
}

/// The value of surface `s`'s triangle `tri` at `at`.
pub(crate) fn shade(
    scene: &Scene,
    occluders: &Occluders,
    s: &Surface,
    tri: &Tri,
    at: &At,
) -> Shaded {
    let w = if scene.shading.interpolation == crate::scene::Interpolation::Screen {
        at.screen
    } else {
        at.bary
    };
    let lerp = |f: &dyn Fn(u32) -> DVec3| -> DVec3 {
        f(tri.v[0]) * w.x + f(tri.v[1]) * w.y + f(tri.v[2]) * w.z
    };
    let uv = s.uvs.as_ref().map(|uvs| {
        let c = tri.corners.map(|c| uvs[c as usize]);
        c[0] * w.x + c[1] * w.y + c[2] * w.z
    });
    let maps = maps::values(scene, s, uv, &at.duv);
    let m = &s.material;
    let tone = scene.image.tone_map;
    let ke = if emits(s) { m.ke } else { DVec3::ZERO };
    let (u, maps_apply) = match s.mode {
        ShadingMode::Flat => {
            let c = s.poly_center[tri.polygon as usize];
            let mut n = s.poly_normal[tri.polygon as usize];
            if n.dot(scene.camera.eye - c) < 0.0 {
                n = -n;
            }
            let tint = if s.colors.is_some() {
                s.poly_color[tri.polygon as usize]
            } else {
                DVec3::ONE
            };
            (unmapped(scene, occluders, m, tint, (c, n, 0.0)), true)
        }
        ShadingMode::Gouraud => {
            let vertex = |v: u32, sign: f64| {
                let tint = s.colors.as_ref().map_or(DVec3::ONE, |c| c[v as usize]);
                let n = s.normals[v as usize] * sign;
                unmapped(scene, occluders, m, tint, (s.positions[v as usize], n, 0.0))
            };
            let sign = if at.shows_front || !s.two_sided {
                1.0
            } else {
                -1.0
            };
            let per = tri.v.map(|v| vertex(v, sign));
            let mut mixed = Unmapped::mix([&per[0], &per[1], &per[2]], w);
            if sign < 0.0 {
                // Ambient is the front's on both sides (`out.back = front.ambient`).
                mixed.ambient = Unmapped::mix([&per[0], &per[1], &per[2]], w).ambient;
            }
            if maps.is_none() {
                // Untextured Gouraud tone maps each vertex's colour, then interpolates.
                let colour = |u: &Unmapped| {
                    tone_map(
                        u.ambient
                            + ke
                            + u.diffuse.iter().sum::<DVec3>()
                            + u.specular.iter().sum::<DVec3>(),
                        tone,
                    )
                };
                let mapped = colour(&per[0]) * w.x + colour(&per[1]) * w.y + colour(&per[2]) * w.z;
                let tex = TexError::of(&mixed, ke, None);
                return finish(mixed, ke, None, mapped, m, tex);
            }
            (mixed, true)
        }
        ShadingMode::Phong => {
            let p = lerp(&|v| s.positions[v as usize]);
            let interp = lerp(&|v| s.normals[v as usize]);
            let len = interp.length();
            let mut n = interp / len.max(1e-30);
            if len <= 1e-6 {
                n = at.geometric;
            } else {
                if !at.shows_front {
                    n = -n;
                }
                if n.dot(at.geometric) < 0.0 {
                    n = at.geometric;
                }
            }
            // A normal map turns whichever normal that is (`mapped_normal` after
            // `phong_normal`), with its uncertainty.
            let pn = normal_map::turned(scene, s, tri, (w, uv, &at.duv), n, at.shows_front)
                .map_or((p, n, 0.0), |(n, dn)| (p, n, dn));
            let tint = s
                .colors
                .as_ref()
                .map_or(DVec3::ONE, |c| lerp(&|v| c[v as usize]));
            let tex = match &maps {
                Some(mv) => TexError::of(&unmapped(scene, occluders, m, tint, pn), ke, Some(mv)),
                None => TexError::of(&Unmapped::default(), ke, None),
            };
            let mut mapped_material = *m;
            if let Some(mv) = &maps {
                mapped_material.ka *= mv.ka;
                mapped_material.kd *= mv.kd;
                mapped_material.ks *= mv.ks;
            }
            let u = unmapped(scene, occluders, &mapped_material, tint, pn);
            let ke = ke * maps.as_ref().map_or(DVec3::ONE, |mv| mv.ke);
            let sum =
                u.ambient + ke + u.diffuse.iter().sum::<DVec3>() + u.specular.iter().sum::<DVec3>();
            let tex = if maps.is_some() {
                tex
            } else {
                TexError::of(&u, ke, None)
            };
            return finish(u, ke, maps, tone_map(sum, tone), m, tex);
        }
    };
    // Flat and textured Gouraud: each part times its map per pixel (`combine`).
    let mut u = u;
    let mut ke = ke;
    let tex = TexError::of(&u, ke, maps.as_ref());
    if maps_apply {
        if let Some(mv) = &maps {
            u.ambient *= mv.ka;
            for d in &mut u.diffuse {
                *d *= mv.kd;
            }
            for sp in &mut u.specular {
                *sp *= mv.ks;
            }
            ke *= mv.ke;
        }
    }
    let sum = u.ambient + ke + u.diffuse.iter().sum::<DVec3>() + u.specular.iter().sum::<DVec3>();
    finish(u, ke, maps, tone_map(sum, tone), m, tex)
}

fn finish(
    u: Unmapped,
    ke: DVec3,
    maps: Option<MapValues>,
    mapped: DVec3,
    m: &Material,
    texture: TexError,
) -> Shaded {
    let sum = u.ambient + ke + u.diffuse.iter().sum::<DVec3>() + u.specular.iter().sum::<DVec3>();
    let mut error = (u.ambient.abs() + ke.abs()) * (4.0 * ULP);
    for (d, s) in &u.light_error {
        error += *d + *s;
    }
    // Sums of the lights: one rounding each, relative to the running sum.
    error += sum.abs() * (u.diffuse.len() as f64 * 2.0 + 2.0) * ULP;
    let alpha = m.opacity * maps.as_ref().map_or(1.0, |mv| mv.alpha);
    Shaded {
        sum,
        mapped,
        ambient: u.ambient,
        emission: ke,
        diffuse: u.diffuse,
        specular: u.specular,
        visibility: u.visibility,
        error,
        light_error: u.light_error,
        texture,
        alpha,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{Light, SpecularForm};

    /// The specular part's f32 bound at a point whose `(R·V)` is `base`, for exponent `n`.
    fn bound_at(n: f64, base: f64) -> (f64, f64) {
        let mut scene = Scene::new().object(crate::scene::Object::new(
            crate::scene::MeshSource::sphere(8),
        ));
        scene.shading.specular = SpecularForm::Phong;
        scene.camera.eye = DVec3::new(0.0, 0.0, 10.0);
        // L at 0.3 rad from the normal +z; the eye turned from its mirror R so that R·V = base.
        let (a, theta) = (0.3f64, base.acos());
        let light = Light::new(LightKind::Directional {
            direction: -DVec3::new(a.sin(), 0.0, a.cos()),
        });
        scene.camera.eye = DVec3::new(-(a + theta).sin(), 0.0, (a + theta).cos()) * 10.0;
        let m = Material {
            kd: DVec3::ZERO,
            ks: DVec3::ONE,
            n,
            ..scene.materials[0].1
        };
        let (p, normal) = (DVec3::ZERO, DVec3::Z);
        let s = light_contribution(&light, &m, SpecularForm::Phong, p, normal, scene.camera.eye);
        let (_, e) = light_error(&scene, &light, &m, (p, normal, 0.0), (DVec3::ZERO, s));
        (s.x, e.x)
    }

    #[test]
    fn the_specular_bound_follows_the_exponent() {
        let (s10, e10) = bound_at(10.0, 0.9999);
        let (s4, e4) = bound_at(1e4, 0.9999);
        assert!(
            s10 > 0.99 && (s4 - (-1.0f64).exp()).abs() < 0.01,
            "{s10} {s4}"
        );
        // n b^(n−1) δb: a thousand times the exponent, some hundreds of times the bound.
        assert!(e4 > 100.0 * e10, "{e10:e} {e4:e}");
        for n in [0.0, 1e30, f64::MAX] {
            let (s, e) = bound_at(n, 0.5);
            assert!(s.is_finite() && e.is_finite(), "{n}: {s} {e}");
        }
    }
}
