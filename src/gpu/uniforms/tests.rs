//! The Rust twins against the WGSL structs, read through naga.

use std::mem::{offset_of, size_of};

use super::*;
use crate::gpu::variants::{mesh_shader_source, validate_wgsl, variant_source};

fn wgsl_struct(module: &naga::Module, name: &str) -> (u32, Vec<(String, u32)>) {
    for (_, ty) in module.types.iter() {
        if ty.name.as_deref() == Some(name) {
            if let naga::TypeInner::Struct { members, span } = &ty.inner {
                let m = members
                    .iter()
                    .map(|m| (m.name.clone().unwrap_or_default(), m.offset))
                    .collect();
                return (*span, m);
            }
        }
    }
    panic!("struct {name} not found in WGSL");
}

fn check(name: &str, size: usize, fields: &[(&str, usize)]) {
    let (module, _) = validate_wgsl("composed", &mesh_shader_source()).unwrap();
    let (span, members) = wgsl_struct(&module, name);
    assert_eq!(span as usize, size, "size of {name}");
    let names: Vec<&str> = members.iter().map(|(n, _)| n.as_str()).collect();
    let rust: Vec<&str> = fields.iter().map(|(n, _)| *n).collect();
    assert_eq!(names, rust, "fields of {name}");
    for ((wn, wo), (rn, ro)) in members.iter().zip(fields) {
        assert_eq!(*wo as usize, *ro, "offset of {name}.{wn} vs {rn}");
    }
}

macro_rules! fields {
    ($t:ty: $($f:ident),*) => { &[$((stringify!($f), offset_of!($t, $f))),*] };
}

#[test]
fn frame_matches_wgsl() {
    check(
        "Frame",
        size_of::<FrameRaw>(),
        fields!(FrameRaw: view_proj, ambient, specular_form, viewport_width, viewport_height, tone_map, tile_x, tile_y, reserved),
    );
}

#[test]
fn light_table_head_matches_wgsl() {
    let (module, _) = validate_wgsl("composed", &mesh_shader_source()).unwrap();
    let (_, members) = wgsl_struct(&module, "LightTable");
    let names: Vec<&str> = members.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, ["counts", "more"]);
    assert_eq!(members[0].1, 0, "LightTable.counts");
    assert_eq!(
        members[1].1 as usize,
        size_of::<LightCountsRaw>(),
        "LightTable.more follows the counts"
    );
}

#[test]
fn light_matches_wgsl() {
    check(
        "Light",
        size_of::<LightRaw>(),
        fields!(LightRaw: position, kind, direction, cos_outer, radiance, cos_inner, attenuation, shadow),
    );
}

#[test]
fn shadow_view_matches_wgsl() {
    check(
        "ShadowView",
        size_of::<ShadowViewRaw>(),
        fields!(ShadowViewRaw: view_proj, texel, cube),
    );
}

#[test]
fn object_matches_wgsl() {
    check(
        "Object",
        size_of::<ObjectRaw>(),
        fields!(ObjectRaw: model, normal_matrix, ka, kd, ks, shininess, facing, ke, alpha, uv),
    );
}

#[test]
fn shared_constants_match_wgsl() {
    let (module, _) = validate_wgsl("composed", &mesh_shader_source()).unwrap();
    for (name, value) in SHARED_CONSTANTS {
        let (_, c) = module
            .constants
            .iter()
            .find(|(_, c)| c.name.as_deref() == Some(name))
            .unwrap_or_else(|| panic!("WGSL constant {name} missing"));
        match module.global_expressions[c.init] {
            naga::Expression::Literal(naga::Literal::U32(v)) => assert_eq!(v, value, "{name}"),
            ref e => panic!("{name} is not a u32 literal: {e:?}"),
        }
    }
}

#[test]
fn vertex_layouts_match_vertex_inputs() {
    use crate::gpu::variants::{FeatureKey, PipelineKind};
    use crate::scene::ShadingMode;
    let plain = FeatureKey::general(PipelineKind::Mode(ShadingMode::Phong));
    let source = variant_source(&plain);
    let (module, _) = validate_wgsl("general", &source).unwrap();
    let coloured = FeatureKey {
        vertex_color: true,
        ..plain
    };
    let (with_colors, _) = validate_wgsl("coloured", &variant_source(&coloured)).unwrap();
    let colored_inputs = with_colors
        .entry_points
        .iter()
        .find(|e| e.name == "vs_phong")
        .unwrap()
        .function
        .arguments
        .len();
    assert_eq!(colored_inputs, SmoothVertex::LAYOUT.attributes.len() + 1);
    let inputs = |entry: &str| {
        let ep = module
            .entry_points
            .iter()
            .find(|e| e.name == entry)
            .unwrap();
        ep.function.arguments.len()
    };
    assert_eq!(inputs("vs_flat"), FacetVertex::LAYOUT.attributes.len());
    assert_eq!(inputs("vs_gouraud"), SmoothVertex::LAYOUT.attributes.len());
    assert_eq!(inputs("vs_phong"), SmoothVertex::LAYOUT.attributes.len());
    assert_eq!(size_of::<FacetVertex>(), 36);
    assert_eq!(size_of::<SmoothVertex>(), 24);
}

#[test]
fn lights_are_camera_relative() {
    let l = Light::point(DVec3::new(1e7 + 1.0, 2.0, 3.0))
        .intensity(0.5)
        .attenuated_by(crate::scene::Attenuation::NONE);
    let raw = LightRaw::new(&l, DVec3::new(1e7, 0.0, 0.0));
    assert_eq!(raw.position, [1.0, 2.0, 3.0]);
    assert_eq!(raw.radiance, [0.5; 3]);
    assert_eq!(raw.kind, LIGHT_POINT);
}

#[test]
fn a_tile_sees_its_pixels_of_the_whole_image() {
    use glam::{DVec2, DVec4};
    let v = Viewport {
        image: (640, 480),
        origin: (128, 96),
        size: (200, 100),
    };
    // The centre of tile pixel (i, j) is the centre of image pixel (128 + i, 96 + j).
    for (i, j) in [(0.5, 0.5), (199.5, 99.5), (37.5, 61.5)] {
        let image_ndc = DVec2::new(
            (128.0 + i) / 640.0 * 2.0 - 1.0,
            1.0 - (96.0 + j) / 480.0 * 2.0,
        );
        let tile_ndc = DVec2::new(i / 200.0 * 2.0 - 1.0, 1.0 - j / 100.0 * 2.0);
        for w in [1.0, 3.5] {
            let clip = DVec4::new(image_ndc.x * w, image_ndc.y * w, 0.25 * w, w);
            let t = v.clip_transform() * clip;
            assert!(
                (t.truncate().truncate() / t.w - tile_ndc).length() < 1e-12,
                "{t}"
            );
            assert_eq!(t.z, clip.z, "depth is the image's");
        }
    }
    assert_eq!(
        Viewport::whole((640, 480)).clip_transform(),
        glam::DMat4::IDENTITY
    );
}

#[test]
fn lights_are_sorted_by_kind_keeping_scene_order() {
    let point = |x: f64| Light::point(DVec3::new(x, 0.0, 0.0));
    let directional = |y: f64| Light::directional(DVec3::new(0.0, -1.0, y));
    let spot = |z: f64| Light::spot(DVec3::new(0.0, 0.0, z), DVec3::NEG_Y, 30.0).inner_cone(20.0);
    let lights = [
        point(1.0),
        spot(1.0),
        directional(1.0),
        point(2.0),
        directional(2.0),
    ];
    let sorted: Vec<Light> = sorted_lights(&lights).copied().collect();
    assert_eq!(
        sorted,
        [
            directional(1.0),
            directional(2.0),
            point(1.0),
            point(2.0),
            spot(1.0)
        ]
    );
    assert_eq!(LightCountsRaw::new(&lights).counts, [2, 2, 1, 0]);
}

#[test]
fn objects_carry_their_factors_and_map_transforms() {
    use crate::texture::{ColorSpace, TextureImage, TextureMap, UvTransform};
    use glam::DVec2;
    let white = std::sync::Arc::new(TextureImage::solid([255; 4], ColorSpace::Srgb));
    let moved = TextureMap {
        transform: UvTransform {
            offset: DVec2::new(0.25, -0.5),
            rotation: 0.0,
            scale: DVec2::new(2.0, 3.0),
        },
        ..TextureMap::new(white.clone(), "moved")
    };
    let textures = [TextureMap::new(white, "plain"), moved];
    let mut material = Material {
        ka: DVec3::new(0.1, 0.2, 0.3),
        kd: DVec3::new(0.4, 0.5, 0.6),
        ks: DVec3::new(0.7, 0.8, 0.9),
        n: 12.0,
        ..Material::default()
    };
    material.maps.kd = Some(1);
    material.maps.ks = Some(0);
    let object = Object::new(crate::scene::MeshSource::cube());
    let raw = ObjectRaw::new(&object, &material, &textures, DVec3::ZERO, glam::Vec3::ZERO);
    assert_eq!(raw.ka, [0.1, 0.2, 0.3, 0.0]);
    assert_eq!(raw.kd, [0.4, 0.5, 0.6, 0.0]);
    assert_eq!(raw.ks, [0.7, 0.8, 0.9]);
    assert_eq!(raw.shininess, 12.0);
    let identity = [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]];
    // k_a: no map, identity; k_d: u' = 2u + 0.25, v' = 3v − 0.5; k_s: the plain map, identity.
    assert_eq!(raw.uv[0..2], identity);
    assert_eq!(raw.uv[2], [2.0, 0.0, 0.25, 0.0]);
    assert_eq!(raw.uv[3], [0.0, 3.0, -0.5, 0.0]);
    assert_eq!(raw.uv[4..6], identity);
    let mut scene = Scene::default();
    scene.ambient.color = DVec3::new(1.0, 0.5, 0.25);
    scene.ambient.intensity = 0.5;
    let frame = FrameRaw::new(
        &scene,
        &scene.camera,
        Viewport::whole((64, 48)),
        SpecularForm::Phong,
    );
    assert_eq!(frame.ambient, [0.5, 0.25, 0.125, 0.0]);
}
