//! Every variant of the key layer validates; buckets say none, one or several.

use super::*;
use crate::gpu::variants::{validate_wgsl, variant_source};

#[test]
fn buckets_say_none_one_or_several() {
    assert_eq!(LightBucket::of(0).0, 0);
    assert_eq!(LightBucket::of(1).0, 1);
    assert!(LightBucket::of(1).holds(1) && !LightBucket::of(1).holds(2));
    for n in [2, 17, 256] {
        assert_eq!(LightBucket::of(n), LightBucket::UNBOUNDED);
        assert!(LightBucket::of(n).holds(1000));
    }
    assert!(!LightBucket::of(0).holds(1));
}

/// Every combination of structural features gives WGSL that naga validates.
#[test]
fn every_variant_validates() {
    let mut checked = 0;
    for kind in ShadingMode::ALL.map(PipelineKind::Mode) {
        for specular in [
            None,
            Some(SpecularForm::Phong),
            Some(SpecularForm::BlinnPhong),
        ] {
            for bits in 0u32..256 {
                let on = |i: u32| bits & (1 << i) != 0;
                // One light of a kind in half the variants, several in the other half.
                let b = |i: u32| match (on(i), bits % 2 == 0) {
                    (false, _) => LightBucket(0),
                    (true, true) => LightBucket(1),
                    (true, false) => LightBucket::UNBOUNDED,
                };
                let key = FeatureKey {
                    kind,
                    specular,
                    directional: b(0),
                    point: b(1),
                    spot: b(2),
                    // Light counts over the uniform array in a third of the variants.
                    lights_overflow: bits % 3 == 1 && (on(0) || on(1) || on(2)),
                    attenuation: on(3),
                    spot_smooth: on(4),
                    ambient: on(5),
                    // Shadows, hard and PCF 5 × 5, in a quarter of the variants each.
                    shadows: bits % 4 == 2 || bits % 8 == 1,
                    shadow_kernel: if bits % 4 == 2 { 1 } else { 5 },
                    two_sided: on(6),
                    cull_back: on(1),
                    mirrored: on(2),
                    geometric_normal: bits % 4 != 3,
                    vertex_color: on(7),
                    // Maps and screen interpolation in varied combinations with the rest.
                    map_ka: bits % 5 == 1 || bits % 11 == 0,
                    map_kd: bits % 4 == 1 || bits % 7 == 0,
                    map_ks: bits % 6 == 2 || bits % 13 == 0,
                    map_ke: bits % 7 == 3 || bits % 17 == 0,
                    emissive: bits % 3 == 2 || bits % 7 == 3,
                    alpha_mask: bits % 5 == 2 || bits % 19 == 0,
                    alpha_blend: bits % 6 == 5 || bits % 23 == 0,
                    normal_map: kind == PipelineKind::Mode(ShadingMode::Phong)
                        && (bits % 4 == 3 || bits % 29 == 0),
                    screen: bits % 5 == 3 || bits % 9 == 0,
                    tone: [ToneMap::Clamp, ToneMap::Reinhard, ToneMap::None][(bits % 3) as usize],
                    target: [
                        TargetWrite::Value,
                        TargetWrite::HalfClamped,
                        TargetWrite::F32Bits,
                    ][(bits / 3 % 3) as usize],
                    general: false,
                    // The visibility term in a seventh of the variants, with or without maps
                    // and shadows.
                    term_visibility: bits % 7 == 1 || bits % 31 == 0,
                    diffuse: bits % 11 != 4,
                };
                validate_wgsl(&key.to_string(), &variant_source(&key))
                    .unwrap_or_else(|e| panic!("{key}: {e}"));
                checked += 1;
            }
        }
    }
    for kind in ShadingMode::ALL.map(PipelineKind::Mode) {
        for target in [TargetWrite::Value, TargetWrite::F32Bits] {
            for (textured, alpha) in [(false, false), (true, true)] {
                let key = FeatureKey {
                    target,
                    map_kd: textured,
                    map_ke: textured,
                    alpha_mask: alpha,
                    alpha_blend: alpha,
                    normal_map: textured && kind == PipelineKind::Mode(ShadingMode::Phong),
                    ..FeatureKey::general(kind)
                };
                validate_wgsl("general", &variant_source(&key)).unwrap();
            }
        }
    }
    assert_eq!(checked, 3 * 3 * 256);
}
