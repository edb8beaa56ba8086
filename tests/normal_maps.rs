//! Normal maps (glTF `normalTexture`, scene-file `normal_map`): in Phong mode each pixel is lit
//! with the normal the map turns (MikkTSpace tangents, the map's scale), as the f64 oracle
//! `shade::lighting::normal_mapped` turns it from the same texel; flat and Gouraud shading leave
//! the map out. The check fails on bugs planted in the tangent frame and the scale.

mod common;

use std::sync::Arc;

use common::gltf_quads::{load, quads_doc, write};
use common::{base64, temp_dir};
use glam::{DVec2, DVec3, DVec4};
use serde_json::json;
use shade::gpu::low_level::{renderer_with_wgsl, WgslFiles};
use shade::gpu::Program;
use shade::import::ImportOptions;
use shade::lighting::{normal_mapped, shade_clamped, Model};
use shade::scene::{Encoding, Light, Material, MeshSource, Object, Scene, ShadingMode};
use shade::texture::{ColorSpace, Filter, Sampler, TextureImage, TextureMap, Wrap};

/// Two texels of tangent-space normals, left and right, tilted in x and in y both (so a wrong
/// bitangent shows), as linear bytes.
const TEXELS: [[u8; 4]; 2] = [[166, 179, 230, 255], [77, 102, 222, 255]];

/// A 2 × 2 plane facing +z (the built-in plane turned up: u along +x, v down), matte, lit by a
/// directional light from the upper right and the front, with `TEXELS` as its normal map at
/// `scale`, nearest-filtered; seen straight on, linear encoding.
fn scene(scale: f64) -> Scene {
    let map = TextureMap {
        sampler: Sampler::default()
            .wrap_u(Wrap::ClampToEdge)
            .wrap_v(Wrap::ClampToEdge)
            .mag(Filter::Nearest)
            .min(Filter::Nearest)
            .mip(None),
        ..TextureMap::new(
            Arc::new(TextureImage::new(2, 1, TEXELS.to_vec(), ColorSpace::Linear)),
            "bumps",
        )
    };
    let mut s = Scene::new()
        .size(96, 72)
        .looking_at(DVec3::new(0.0, 0.0, 3.0), DVec3::ZERO)
        .shading_mode(ShadingMode::Phong)
        .light(Light::directional(DVec3::new(-0.5, -0.4, -0.75)));
    s.image.encoding = Encoding::Linear;
    let t = s.add_texture(map);
    let m = s.add_material(
        "bumpy",
        Material::matte(DVec3::splat(0.9)).normal_map(t, scale),
    );
    s.object(
        Object::new(MeshSource::plane())
            .material(m)
            .rotate_deg(DVec3::new(90.0, 0.0, 0.0)),
    )
}

/// Every pixel of the plane away from its edges and the texels' border, against the oracle lit
/// with the normal `normal_mapped` turns from the texel there (tangent +x, bitangent +y).
fn check(scene: &Scene, image: &image::RgbaImage) -> Result<usize, String> {
    let material = &scene.materials[1].1;
    let map = &scene.textures[material.maps.normal.unwrap()];
    let mut checked = 0;
    for (x, y, p) in image.enumerate_pixels() {
        let (o, d) = scene
            .camera
            .pixel_ray(x, y, scene.image.width, scene.image.height);
        let hit = o + d * (-o.z / d.z);
        let uv = DVec2::new((hit.x + 1.0) / 2.0, (1.0 - hit.y) / 2.0);
        if uv.min_element() < 0.02 || uv.max_element() > 0.98 || (uv.x - 0.5).abs() < 0.02 {
            continue;
        }
        let texel = shade::texture::sample(map, uv, 0.0).truncate();
        let n = normal_mapped(
            DVec3::Z,
            DVec4::new(1.0, 0.0, 0.0, 1.0),
            texel,
            material.normal_scale,
        );
        let want = shade_clamped(&Model::of(scene, material), hit, n, scene.camera.eye);
        let got = DVec3::new(p.0[0].into(), p.0[1].into(), p.0[2].into()) / 255.0;
        if (got - want).abs().max_element() > 2.0 / 255.0 {
            return Err(format!("pixel ({x}, {y}): {got}, the oracle {want}"));
        }
        checked += 1;
    }
    Ok(checked)
}

fn draw(scene: &Scene, planted: Option<(&str, &str)>) -> image::RgbaImage {
    let mut wgsl = WgslFiles::default();
    if let Some((from, to)) = planted {
        let text = common::wgsl_file("maps.wgsl");
        assert_eq!(text.matches(from).count(), 1, "`{from}` once in maps.wgsl");
        wgsl = wgsl
            .replace("maps.wgsl", text.replacen(from, to, 1))
            .unwrap();
    }
    let gpu = common::gpu();
    let options = shade::RendererOptions::for_encoding(scene.image.encoding);
    let renderer = renderer_with_wgsl(&gpu.device, options, Program::Lit, wgsl)
        .unwrap_or_else(|e| panic!("{e}"));
    shade::gpu::ImageRenderer::new(&gpu.device, &gpu.queue, renderer)
        .render(&gpu.device, &gpu.queue, scene)
        .unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn phong_lights_each_pixel_with_the_normal_its_map_turns() {
    for scale in [1.0, 0.5] {
        let s = scene(scale);
        let image = draw(&s, None);
        let checked = check(&s, &image).unwrap_or_else(|e| panic!("scale {scale}: {e}"));
        assert!(checked > 2000, "{checked}");
        // The bumps show: the two texels' halves differ.
        let (left, right) = (image.get_pixel(30, 36).0, image.get_pixel(66, 36).0);
        assert!(left[0].abs_diff(right[0]) > 20, "{left:?} {right:?}");
    }
}

#[test]
fn flat_and_gouraud_leave_the_map_out() {
    for mode in [ShadingMode::Flat, ShadingMode::Gouraud] {
        let mut with = scene(1.0).shading_mode(mode);
        let a = common::render(&with);
        with.materials[1].1.maps.normal = None;
        assert_eq!(a, common::render(&with), "{mode:?}");
    }
}

#[test]
fn planted_bugs_in_the_tangent_frame_are_caught() {
    let s = scene(0.5);
    for (from, to) in [
        ("cross(n, t) * select(", "cross(t, n) * select("),
        ("texel.xy * object.alpha.z", "texel.xy"),
        ("map_uv(4u, uv)", "map_uv(1u, uv).yx"),
        ("n = mapped_normal(n, in.tangent, in.uv);", "n = n;"),
    ] {
        let planted = if from.starts_with("n = mapped") {
            // In mesh.wgsl: drawn by a renderer made with that file replaced.
            let text = common::wgsl_file("mesh.wgsl");
            let wgsl = WgslFiles::default()
                .replace("mesh.wgsl", text.replacen(from, to, 1))
                .unwrap();
            let gpu = common::gpu();
            let options = shade::RendererOptions::for_encoding(s.image.encoding);
            let r = renderer_with_wgsl(&gpu.device, options, Program::Lit, wgsl).unwrap();
            shade::gpu::ImageRenderer::new(&gpu.device, &gpu.queue, r)
                .render(&gpu.device, &gpu.queue, &s)
                .unwrap()
        } else {
            draw(&s, Some((from, to)))
        };
        let why = check(&s, &planted).expect_err(&format!("`{from}` → `{to}` is not caught"));
        eprintln!("caught `{to}`: {why}");
    }
}

#[test]
fn gltf_normal_textures_are_read_with_their_scale() {
    let dir = temp_dir("normal-texture");
    let img = image::RgbaImage::from_raw(2, 1, TEXELS.concat()).unwrap();
    let mut png = std::io::Cursor::new(Vec::new());
    img.write_to(&mut png, image::ImageFormat::Png).unwrap();
    let more = json!({
        "textures": [{"source": 0}],
        "images": [{"uri": format!("data:image/png;base64,{}", base64(&png.into_inner()))}]
    });
    let material = json!({"normalTexture": {"index": 0, "scale": 0.75}});
    let doc = quads_doc(material, &[json!({})], more);
    let scene = load(&write(&dir, "bumps.gltf", &doc), ImportOptions::default());
    let m = scene.materials[1].1;
    assert_eq!(m.normal_scale, 0.75);
    let map = &scene.textures[m.maps.normal.expect("the normal map is read")];
    assert_eq!(
        map.image.color,
        ColorSpace::Linear,
        "normals are values, not colours"
    );
}
