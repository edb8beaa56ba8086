//! Hand-computed values of the equation.

use super::*;

fn close(a: DVec3, b: DVec3) {
    assert!((a - b).abs().max_element() < 1e-12, "{a} != {b}");
}

fn mat(ka: f64, kd: f64, ks: f64, n: f64) -> Material {
    Material {
        ka: DVec3::splat(ka),
        kd: DVec3::splat(kd),
        ks: DVec3::splat(ks),
        n,
        ..Material::default()
    }
}

fn point(position: DVec3, color: DVec3, attenuation: Attenuation) -> Light {
    Light::point(position)
        .color(color)
        .attenuated_by(attenuation)
}

const EYE: DVec3 = DVec3::new(0.0, 10.0, 0.0);

#[test]
fn ambient_only() {
    let amb = Ambient {
        color: DVec3::new(1.0, 0.5, 0.25),
        intensity: 0.4,
    };
    let m = Material {
        ka: DVec3::new(0.5, 1.0, 1.0),
        ..mat(0.0, 0.7, 0.7, 10.0)
    };
    let c = shade(
        &Model {
            ambient: &amb,
            lights: &[],
            material: &m,
            form: SpecularForm::Phong,
        },
        DVec3::ZERO,
        DVec3::Y,
        EYE,
    );
    close(c, DVec3::new(0.2, 0.2, 0.1));
}

#[test]
fn lambert_at_sixty_degrees() {
    // Light at 60° from the normal, far away as a directional light: L·N = 0.5.
    let dir = -DVec3::new(60f64.to_radians().sin(), 60f64.to_radians().cos(), 0.0);
    let light = Light::directional(dir)
        .color(DVec3::new(1.0, 0.0, 0.5))
        .intensity(2.0);
    let c = light_contribution(
        &light,
        &mat(0.0, 0.6, 0.0, 1.0),
        SpecularForm::Phong,
        DVec3::ZERO,
        DVec3::Y,
        EYE,
    );
    close(c, DVec3::new(0.6, 0.0, 0.3));
}

#[test]
fn phong_specular_mirror_direction() {
    // Light at 45° in +x, viewer at 45° in -x: R = V exactly, (R·V)^n = 1.
    let s = 2f64.sqrt() / 2.0;
    let light = point(DVec3::new(1.0, 1.0, 0.0), DVec3::ONE, Attenuation::NONE);
    let eye = DVec3::new(-3.0, 3.0, 0.0);
    let c = light_contribution(
        &light,
        &mat(0.0, 0.5, 0.25, 50.0),
        SpecularForm::Phong,
        DVec3::ZERO,
        DVec3::Y,
        eye,
    );
    close(c, DVec3::splat(0.5 * s + 0.25));
}

#[test]
fn phong_and_blinn_differ_off_mirror() {
    // L straight above, V at 60° from N: R = N, R·V = cos 60° = 0.5; H at 30°, N·H = cos 30°.
    let light = Light::directional(-DVec3::Y);
    let v = DVec3::new(60f64.to_radians().sin(), 60f64.to_radians().cos(), 0.0);
    let m = mat(0.0, 0.0, 1.0, 2.0);
    let phong = light_contribution(
        &light,
        &m,
        SpecularForm::Phong,
        DVec3::ZERO,
        DVec3::Y,
        v * 5.0,
    );
    let blinn = light_contribution(
        &light,
        &m,
        SpecularForm::BlinnPhong,
        DVec3::ZERO,
        DVec3::Y,
        v * 5.0,
    );
    close(phong, DVec3::splat(0.25));
    close(blinn, DVec3::splat(0.75));
}

#[test]
fn attenuation_quadratic_and_clamped() {
    let att = Attenuation {
        constant: 0.0,
        linear: 0.5,
        quadratic: 0.25,
    };
    // d = 4: 0 + 2 + 4 = 6.
    assert!((attenuation_factor(att, 4.0) - 1.0 / 6.0).abs() < 1e-15);
    // d = 1: 0.75 < 1, clamped: f_at = 1.
    assert_eq!(attenuation_factor(att, 1.0), 1.0);
    // All zero: no division by zero.
    let zero = Attenuation {
        constant: 0.0,
        linear: 0.0,
        quadratic: 0.0,
    };
    assert_eq!(attenuation_factor(zero, 0.0), 1.0);
    let light = point(DVec3::new(0.0, 4.0, 0.0), DVec3::ONE, att);
    let c = light_contribution(
        &light,
        &mat(0.0, 0.6, 0.0, 1.0),
        SpecularForm::Phong,
        DVec3::ZERO,
        DVec3::Y,
        EYE,
    );
    close(c, DVec3::splat(0.1));
}

#[test]
fn spot_cone_hard_and_smooth() {
    assert_eq!(spot_factor(30.0, 30.0, 31f64.to_radians().cos()), 0.0);
    assert_eq!(spot_factor(30.0, 30.0, 29f64.to_radians().cos()), 1.0);
    assert_eq!(spot_factor(30.0, 20.0, 19f64.to_radians().cos()), 1.0);
    let mid = (20f64.to_radians().cos() + 30f64.to_radians().cos()) / 2.0;
    assert!((spot_factor(30.0, 20.0, mid) - 0.5).abs() < 1e-12);
    // 180° is a point light; 0° lights only the axis.
    assert_eq!(spot_factor(180.0, 180.0, -1.0), 1.0);
    assert_eq!(spot_factor(0.0, 0.0, 0.999), 0.0);
    // A hard edge lights a point exactly on it (1, not a 0/0 of the smooth formula), and a
    // nearly hard one (1e-7 apart in cosine) is taken as hard.
    assert_eq!(spot_factor(30.0, 30.0, 30f64.to_radians().cos()), 1.0);
    let nearly = (30f64.to_radians().cos() + 5e-8).acos().to_degrees();
    assert_eq!(spot_factor(30.0, nearly, 30f64.to_radians().cos()), 1.0);
}

#[test]
fn spot_light_lights_inside_only() {
    let spot = |x: f64| {
        Light::spot(DVec3::new(x, 1.0, 0.0), -DVec3::Y, 30.0)
            .inner_cone(30.0)
            .color(DVec3::new(0.1, 1.0, 0.4))
    };
    let m = mat(0.0, 1.0, 0.0, 1.0);
    // Directly below: lit with L·N = 1, per channel.
    close(
        light_contribution(
            &spot(0.0),
            &m,
            SpecularForm::Phong,
            DVec3::ZERO,
            DVec3::Y,
            EYE,
        ),
        DVec3::new(0.1, 1.0, 0.4),
    );
    // 45° off axis: outside a 30° cone.
    close(
        light_contribution(
            &spot(1.0),
            &m,
            SpecularForm::Phong,
            DVec3::ZERO,
            DVec3::Y,
            EYE,
        ),
        DVec3::ZERO,
    );
}

#[test]
fn light_behind_surface_contributes_nothing() {
    let light = point(DVec3::new(0.0, -1.0, 0.0), DVec3::ONE, Attenuation::NONE);
    // n = 10, not 0: with n = 0 the constant k_s would cancel the negative diffuse term of a
    // renderer that forgot the L·N test (cargo-mutants found that blind spot).
    let c = light_contribution(
        &light,
        &mat(1.0, 1.0, 1.0, 10.0),
        SpecularForm::Phong,
        DVec3::ZERO,
        DVec3::Y,
        EYE,
    );
    close(c, DVec3::ZERO);
}

#[test]
fn exponent_zero_is_constant_ks() {
    let light = point(DVec3::new(5.0, 1.0, 0.0), DVec3::ONE, Attenuation::NONE);
    let m = mat(0.0, 0.0, 0.3, 0.0);
    // R·V is negative here, yet n = 0 gives the constant k_s (not pow(0, 0)).
    let c = light_contribution(
        &light,
        &m,
        SpecularForm::Phong,
        DVec3::ZERO,
        DVec3::Y,
        DVec3::new(5.0, 1.0, 0.0),
    );
    close(c, DVec3::splat(0.3));
}

#[test]
fn huge_exponent_and_light_on_surface_stay_finite() {
    let light = point(DVec3::ZERO, DVec3::ONE, Attenuation::NONE);
    let c = light_contribution(
        &light,
        &mat(0.0, 1.0, 1.0, 1e6),
        SpecularForm::Phong,
        DVec3::ZERO,
        DVec3::Y,
        EYE,
    );
    close(c, DVec3::ZERO);
    let light = point(DVec3::new(0.0, 1.0, 0.0), DVec3::ONE, Attenuation::NONE);
    let c = light_contribution(
        &light,
        &mat(0.0, 0.0, 1.0, 1e6),
        SpecularForm::BlinnPhong,
        DVec3::ZERO,
        DVec3::Y,
        EYE,
    );
    close(c, DVec3::ONE);
}

#[test]
fn clamped_sum_of_lights() {
    let a = Light::directional(-DVec3::Y).color(DVec3::new(0.7, 0.2, 0.0));
    let m = mat(0.0, 1.0, 0.0, 1.0);
    let c = shade_clamped(
        &Model {
            ambient: &Ambient::NONE,
            lights: &[a, a],
            material: &m,
            form: SpecularForm::Phong,
        },
        DVec3::ZERO,
        DVec3::Y,
        EYE,
    );
    close(c, DVec3::new(1.0, 0.4, 0.0));
}

#[test]
fn off_origin_tilted_normal() {
    // Everything away from the origin and off the axes, so that `position - p`, `eye - p` and
    // the reflection `2 (L·N) N - L` are each exercised in all three components.
    // N = (1, 2, 2)/3, L = (0, 0, 1): L·N = 2/3, R = (4/3) N - L = (4, 8, -1)/9 (unit).
    // V = (0, 1, 0): R·V = 8/9; H = (0, 1, 1)/√2: N·H = (4/3)/√2.
    let p = DVec3::new(5.0, -2.0, 3.0);
    let normal = DVec3::new(1.0, 2.0, 2.0) / 3.0;
    let light = point(p + DVec3::new(0.0, 0.0, 4.0), DVec3::ONE, Attenuation::NONE);
    let eye = p + DVec3::new(0.0, 7.0, 0.0);
    let m = mat(0.0, 0.5, 0.25, 1.0);
    let phong = light_contribution(&light, &m, SpecularForm::Phong, p, normal, eye);
    close(phong, DVec3::splat(0.5 * 2.0 / 3.0 + 0.25 * 8.0 / 9.0));
    let blinn = light_contribution(&light, &m, SpecularForm::BlinnPhong, p, normal, eye);
    let n_dot_h = (4.0 / 3.0) / 2f64.sqrt();
    close(blinn, DVec3::splat(0.5 * 2.0 / 3.0 + 0.25 * n_dot_h));
}

#[test]
fn spot_edge_and_attenuation_multiply() {
    // A spot at (0, 1, 0) pointing down, cones 0° and 60°: at cos 0.75 the smoothstep is at its
    // midpoint, 0.5. c1 = 2 halves the light. L·N = 0.75.
    let x = (1.0 - 0.75f64 * 0.75).sqrt() / 0.75;
    let light = Light::spot(DVec3::Y, -DVec3::Y, 60.0)
        .inner_cone(0.0)
        .attenuated_by(Attenuation {
            constant: 2.0,
            linear: 0.0,
            quadratic: 0.0,
        });
    let c = light_contribution(
        &light,
        &mat(0.0, 1.0, 0.0, 1.0),
        SpecularForm::Phong,
        DVec3::new(x, 0.0, 0.0),
        DVec3::Y,
        EYE,
    );
    close(c, DVec3::splat(0.5 * 0.5 * 0.75));
}

#[test]
fn tone_maps() {
    let c = DVec3::new(-0.5, 1.0, 3.0);
    close(tone_map(c, ToneMap::Clamp), DVec3::new(0.0, 1.0, 1.0));
    close(
        tone_map(DVec3::new(0.0, 1.0, 3.0), ToneMap::Reinhard),
        DVec3::new(0.0, 0.5, 0.75),
    );
    close(tone_map(c, ToneMap::None), c);
}
