//! Property tests of the stability rules: the f64 reference and GPU probe renders with random
//! parameters drawn across the extremes stay finite, in range after clamping, and agree.

mod common;

use common::{plane_hit, plane_scene};
use glam::DVec3;
use proptest::prelude::*;
use proptest::test_runner::{FileFailurePersistence, RngSeed};
use shade::lighting::{shade as shade_f64, shade_clamped, Model};
use shade::scene::{
    Ambient, Attenuation, Light, Material, Scene, ShadingMode, SpecularForm, ToneMap,
};

fn exponent() -> impl Strategy<Value = f64> {
    prop_oneof![Just(0.0), 0.0..10.0, 10.0..300.0, 300.0..1e6]
}

fn magnitude() -> impl Strategy<Value = f64> {
    prop_oneof![1e-6..1e-3, 1e-3..10.0, 10.0..1e6]
}

fn unit() -> impl Strategy<Value = DVec3> {
    (-1.0..1.0, -1.0..1.0, -1.0..1.0f64)
        .prop_filter("non-zero", |(x, y, z)| x * x + y * y + z * z > 1e-6)
        .prop_map(|(x, y, z)| DVec3::new(x, y, z).normalize())
}

fn attenuation() -> impl Strategy<Value = Attenuation> {
    (0.0..2.0, 0.0..2.0, 0.0..1e3f64).prop_map(|(a, b, c)| Attenuation {
        constant: a,
        linear: b,
        quadratic: c,
    })
}

fn position() -> impl Strategy<Value = DVec3> {
    (unit(), prop_oneof![Just(0.0), 1e-9..1e-3, 1e-3..1e3f64]).prop_map(|(d, r)| d * r)
}

fn light() -> impl Strategy<Value = Light> {
    prop_oneof![
        (position(), magnitude(), attenuation()).prop_map(|(position, intensity, attenuation)| {
            Light::point(position)
                .color(DVec3::new(1.0, 0.5, 0.25))
                .intensity(intensity)
                .attenuated_by(attenuation)
        }),
        (
            position(),
            unit(),
            0.0..180.0f64,
            0.0..1.0f64,
            magnitude(),
            attenuation()
        )
            .prop_map(|(position, direction, cone, f, intensity, attenuation)| {
                Light::spot(position, direction, cone)
                    .inner_cone(cone * f)
                    .intensity(intensity)
                    .attenuated_by(attenuation)
            }),
        (unit(), magnitude())
            .prop_map(|(direction, intensity)| Light::directional(direction).intensity(intensity)),
    ]
}

fn material() -> impl Strategy<Value = Material> {
    (0.0..=1.0f64, 0.0..=1.0f64, 0.0..=1.0f64, exponent()).prop_map(|(ka, kd, ks, n)| Material {
        ka: DVec3::splat(ka),
        kd: DVec3::splat(kd),
        ks: DVec3::splat(ks),
        n,
        ..shade::scene::Material::default()
    })
}

proptest! {
    #![proptest_config(config(2000))]

    #[test]
    fn the_reference_is_finite_non_negative_and_clamps_into_range(
        lights in prop::collection::vec(light(), 0..6),
        m in material(),
        n in unit(),
        eye in (unit(), prop_oneof![Just(0.0), 1e-9..1e-3, 1e-3..1e7f64]).prop_map(|(d, r)| d * r),
        form in prop_oneof![Just(SpecularForm::Phong), Just(SpecularForm::BlinnPhong)],
    ) {
        let ambient = Ambient { color: DVec3::ONE, intensity: 0.1 };
        let model = Model { ambient: &ambient, lights: &lights, material: &m, form };
        let raw = shade_f64(&model, DVec3::ZERO, n, eye);
        prop_assert!(raw.is_finite() && raw.min_element() >= 0.0, "{raw}");
        let c = shade_clamped(&model, DVec3::ZERO, n, eye);
        prop_assert!(c.min_element() >= 0.0 && c.max_element() <= 1.0, "{c}");
    }
}

/// The error allowed in `log2` of the base `b` of `b^n` (R·V or N·H): WGSL lets `pow(b, n)` be
/// `exp2(n log2 b)` with `log2` off by 2^-21 absolute, which moves `b^n` by the factor
/// `e^(n δ ln 2)`: past n ≈ 1e5 no conforming GPU holds a highlight to a fixed relative bound.
/// (Lavapipe needs none of it: 3000 drawn cases passed with this term at 0.)
const BASE_ERROR: f64 = 1.0 / (1u32 << 21) as f64 * std::f64::consts::LN_2;

/// How far f32 positions (camera-relative, interpolated) may lie from the true ones, in units of
/// their distance from the eye.
const POSITION_ERROR: f64 = 8.0 * f32::EPSILON as f64;

/// Where the GPU render of `s` (a plane probe lit with one material) is off from the f64
/// reference computed with material `oracle`: the first pixel beyond the bound, which is
/// - 2e-3 + 1e-3 of the value, for the f32 sums;
/// - twice how far the reference moves when the point moves by [`POSITION_ERROR`] along any
///   axis: what f32 positions can do where the answer is ill-conditioned (a light grazing the
///   surface, the flank of a narrow highlight);
/// - on the specular part alone, the factor `e^(±n δ)` that the base's error δ turns into
///   ([`BASE_ERROR`]).
///
/// Every term is computed from the right answer's own sensitivity, so a wrong answer gets no
/// slack where the right one is well-conditioned. Skipped: pixels at a discontinuity (a hard spot
/// edge), where either side is right. Both tone maps only contract differences.
fn first_miss(image: &image::Rgba32FImage, s: &Scene, oracle: &Material) -> Option<String> {
    let form = s.shading.specular;
    let raw = |m: &Material, q: DVec3| {
        shade_f64(
            &Model {
                ambient: &s.ambient,
                lights: &s.lights,
                material: m,
                form,
            },
            q,
            DVec3::Y,
            s.camera.eye,
        )
    };
    let matte = Material {
        ks: DVec3::ZERO,
        ..*oracle
    };
    let tone = |c: DVec3| shade::lighting::tone_map(c, s.image.tone_map);
    let reach = s
        .lights
        .iter()
        .filter_map(Light::position)
        .map(|p| p.distance(s.camera.eye))
        .fold(0.0, f64::max);
    let axes = [
        DVec3::X,
        DVec3::Y,
        DVec3::Z,
        -DVec3::X,
        -DVec3::Y,
        -DVec3::Z,
    ];
    for (x, y, p) in image.enumerate_pixels() {
        for c in &p.0[..3] {
            if !(c.is_finite() && (0.0..=1.0).contains(c)) {
                return Some(format!("pixel {x},{y}: {c}"));
            }
        }
        let hit = plane_hit(s, x, y);
        let total = raw(oracle, hit);
        let r = tone(total);
        // A discontinuity within 2e-4 of the distance: far above the f32 error of a position
        // (1e-7 of it), far below a pixel (1e-2), so a highlight narrower than a pixel is still
        // compared.
        let step = 2e-4 * hit.distance(s.camera.eye);
        let smooth = axes[..].iter().filter(|d| d.y == 0.0).all(|d| {
            (tone(raw(oracle, hit + *d * step)) - r).abs().max_element()
                <= 0.02 + 0.05 * r.max_element()
        });
        if !smooth {
            continue;
        }
        let nudge = POSITION_ERROR * (hit.distance(s.camera.eye) + reach);
        let envelope = axes
            .iter()
            .map(|d| (tone(raw(oracle, hit + *d * nudge)) - r).abs())
            .fold(DVec3::ZERO, DVec3::max);
        let specular = total - raw(&matte, hit);
        for i in 0..3 {
            let err = (f64::from(p.0[i]) - r[i]).abs();
            let base = 2e-3 + 1e-3 * total[i] + 2.0 * envelope[i];
            // b^n · e^(±n δ): above the reference by at most e^(n δ) - 1 of its specular part,
            // below it by at most 1 - e^(-n δ).
            let spread = oracle.n * BASE_ERROR;
            let factor = if f64::from(p.0[i]) > r[i] {
                spread.exp() - 1.0
            } else {
                1.0 - (-spread).exp()
            };
            let bound = base + specular[i] * factor;
            if err > bound {
                return Some(format!(
                    "pixel {x},{y} channel {i}: {} vs {} (n = {}, allowed {bound:.2e})",
                    p.0[i], r[i], oracle.n
                ));
            }
        }
    }
    None
}

/// The plane probe under `light`, 32×24, with a little ambient light.
fn probe(light: Light, m: Material, form: SpecularForm, tone_map: ToneMap) -> Scene {
    let mut s = plane_scene(vec![light], m, form, ShadingMode::Phong);
    s.image.width = 32;
    s.image.height = 24;
    s.ambient = Ambient {
        color: DVec3::ONE,
        intensity: 0.05,
    };
    s.image.tone_map = tone_map;
    s
}

fn render_f32(s: &Scene) -> image::Rgba32FImage {
    let gpu = common::gpu();
    shade::gpu::render_image_f32(&gpu.device, &gpu.queue, s).unwrap()
}

/// Drawn cases are fixed by this seed, so CI and every machine test the same ones; a failure's
/// case is kept in [`REGRESSIONS`] (committed) and replayed first.
const SEED: u64 = 0x05ad_e020;

/// Where proptest keeps the cases that failed: beside the suite's other data, not in `tests/`.
const REGRESSIONS: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/data/proptest-regressions/stability_props.txt"
);

fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        rng_seed: RngSeed::Fixed(SEED),
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct(REGRESSIONS))),
        ..ProptestConfig::default()
    }
}

proptest! {
    #![proptest_config(config(std::env::var("SHADE_PROPTEST_CASES").ok().and_then(|c| c.parse().ok()).unwrap_or(24)))]

    /// GPU renders of the plane probe with a random light and material: every pixel finite and
    /// in range, and within [`allowed`] of the reference.
    #[test]
    fn gpu_probe_renders_match_the_reference(
        light in light(),
        m in material(),
        form in prop_oneof![Just(SpecularForm::Phong), Just(SpecularForm::BlinnPhong)],
        reinhard in any::<bool>(),
    ) {
        let s = probe(light, m, form, if reinhard { ToneMap::Reinhard } else { ToneMap::Clamp });
        let miss = first_miss(&render_f32(&s), &s, &m);
        prop_assert!(miss.is_none(), "{}", miss.unwrap_or_default());
    }
}

/// The tolerance cannot pass a wrong answer: renders that match the right reference are caught
/// against the references plausible bugs would give, even at n = 10^6 where the bound is loosest
/// (there a conforming `pow` may move the peak by a factor e^(±n δ) = 1.39 or 0.72, so a k_s 20 %
/// low is no longer an answer f32 can tell apart, and a halved n changes no pixel centre). The
/// peak is kept below 1 so that the clamp hides nothing.
#[test]
fn the_tolerance_catches_wrong_references() {
    let m = |n: f64| Material {
        ka: DVec3::splat(0.6),
        kd: DVec3::splat(0.3),
        ks: DVec3::splat(0.15),
        n,
        ..shade::scene::Material::default()
    };
    let wrong = |right: Material| {
        let mut list = vec![
            (
                "3× the specular term",
                Material {
                    ks: right.ks * 3.0,
                    ..right
                },
            ),
            (
                "half the specular term",
                Material {
                    ks: right.ks * 0.5,
                    ..right
                },
            ),
            (
                "k_a and k_d swapped",
                Material {
                    ka: right.kd,
                    kd: right.ka,
                    ..right
                },
            ),
            (
                "k_d 2 % high",
                Material {
                    kd: right.kd * 1.02,
                    ..right
                },
            ),
        ];
        if right.n < 1e3 {
            list.push((
                "k_s 5 % low",
                Material {
                    ks: right.ks * 0.95,
                    ..right
                },
            ));
            list.push((
                "n 10 % low",
                Material {
                    n: right.n * 0.9,
                    ..right
                },
            ));
        }
        list
    };
    for (n, form, light) in [
        (1e6, SpecularForm::Phong, None),
        (1e6, SpecularForm::BlinnPhong, None),
        (40.0, SpecularForm::Phong, None),
        (
            40.0,
            SpecularForm::BlinnPhong,
            Some(
                Light::point(DVec3::new(0.5, 2.0, 0.3))
                    .color(DVec3::new(1.0, 0.5, 0.25))
                    .intensity(2.0)
                    .attenuated_by(Attenuation {
                        constant: 1.0,
                        linear: 0.2,
                        quadratic: 0.1,
                    }),
            ),
        ),
    ] {
        let right = m(n);
        let mut s = probe(Light::directional(-DVec3::Y), right, form, ToneMap::Clamp);
        // A sun whose mirror image lies exactly on a pixel centre: the highlight's peak is
        // sampled even when it is narrower than a pixel.
        let (_, d) = s.camera.pixel_ray(11, 9, s.image.width, s.image.height);
        let v = -d;
        let to_light = 2.0 * v.dot(DVec3::Y) * DVec3::Y - v;
        s.lights = vec![light.unwrap_or(Light::directional(-to_light))];
        let image = render_f32(&s);
        assert_eq!(
            first_miss(&image, &s, &right),
            None,
            "n = {n}: the right reference"
        );
        for (what, oracle) in wrong(right) {
            assert!(
                first_miss(&image, &s, &oracle).is_some(),
                "{what} (n = {n}, {form:?}) passes the tolerance"
            );
        }
    }
}
