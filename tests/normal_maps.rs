//! Normal maps (glTF `normalTexture`, scene-file `normal_map`): in Phong mode each pixel is lit
//! with the normal the map turns (MikkTSpace tangents, the map's scale), as the f64 oracle
//! `shade::lighting::normal_mapped` turns it from the same texel; flat and Gouraud shading leave
//! the map out. The check fails on bugs planted in the tangent frame and the scale.

mod common;

use std::sync::Arc;

use common::gltf_quads::{load, quads_doc, write};
use common::{base64, temp_dir};
use glam::{DVec2, DVec3};
use serde_json::json;
use shade::gpu::Program;
use shade::import::ImportOptions;
use shade::lighting::{normal_mapped, shade_clamped, Model};
use shade::scene::{Encoding, Light, Material, MeshSource, Object, Scene, ShadingMode};
use shade::texture::{ColorSpace, Filter, Sampler, TextureImage, TextureMap, Wrap};

/// Two texels of tangent-space normals, left and right, tilted in x and in y both (so a wrong
/// bitangent shows), as linear bytes.
const TEXELS: [[u8; 4]; 2] = [[166, 179, 230, 255], [77, 102, 222, 255]];

/// How the plane is placed and seen.
#[derive(Clone, Copy, Debug)]
struct View {
    /// The map's scale.
    scale: f64,
    /// Degrees the plane is turned about its normal (the tangent frame turns with it).
    turn: f64,
    /// Mirrored in its u direction (a negative scale: the bitangent's sign turns).
    mirror: bool,
    /// Seen from behind (a back face: the whole frame turns).
    behind: bool,
}

const STRAIGHT: View = View {
    scale: 1.0,
    turn: 0.0,
    mirror: false,
    behind: false,
};

/// A 2 × 2 plane facing +z (the built-in plane turned up: u along +x, v down) as `view` places
/// it, matte, lit by a directional light from the upper right and the viewer's side, with
/// `TEXELS` as its normal map, nearest-filtered; linear encoding.
fn scene(view: View) -> Scene {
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
    let side = if view.behind { -1.0 } else { 1.0 };
    let mut s = Scene::new()
        .size(96, 72)
        .looking_at(DVec3::new(0.0, 0.0, 3.0 * side), DVec3::ZERO)
        .shading_mode(ShadingMode::Phong)
        .light(Light::directional(DVec3::new(-0.5, -0.4, -0.75 * side)));
    s.image.encoding = Encoding::Linear;
    let t = s.add_texture(map);
    let m = s.add_material(
        "bumpy",
        Material::matte(DVec3::splat(0.9)).normal_map(t, view.scale),
    );
    let mut plane = Object::new(MeshSource::plane())
        .material(m)
        .rotate_deg(DVec3::new(90.0, 0.0, view.turn));
    if view.mirror {
        plane = plane.scale_xyz(DVec3::new(-1.0, 1.0, 1.0));
    }
    s.object(plane)
}

/// Every pixel of the plane away from its edges and the texels' border, against the oracle lit
/// with the normal `normal_mapped` turns from the texel there, in the plane's frame: the
/// tangent the direction of u, the bitangent's sign that of the image's up (−v), both through
/// the plane's transform; seen from behind, the front's normal negated (glTF's rule).
fn check(scene: &Scene, image: &image::RgbaImage) -> Result<usize, String> {
    let material = &scene.materials[1].1;
    let map = &scene.textures[material.maps.normal.unwrap()];
    let m = scene.objects[0].transform.matrix();
    let inverse = m.inverse();
    let front = (scene.objects[0].transform.normal_matrix() * DVec3::Y).normalize();
    let t = m.transform_vector3(DVec3::X).normalize();
    let up = m.transform_vector3(DVec3::NEG_Z);
    let sign = front.cross(t).dot(up).signum();
    let mut checked = 0;
    for (x, y, p) in image.enumerate_pixels() {
        let (o, d) = scene
            .camera
            .pixel_ray(x, y, scene.image.width, scene.image.height);
        let along = (-front.dot(o)) / front.dot(d);
        let hit = o + d * along;
        let local = inverse.transform_point3(hit);
        let uv = DVec2::new((local.x + 1.0) / 2.0, (local.z + 1.0) / 2.0);
        if uv.min_element() < 0.03 || uv.max_element() > 0.97 || (uv.x - 0.5).abs() < 0.03 {
            continue;
        }
        let texel = shade::texture::sample(map, uv, 0.0).truncate();
        let turned = normal_mapped(front, t.extend(sign), texel, material.normal_scale);
        let n = if front.dot(scene.camera.eye - hit) < 0.0 {
            -turned
        } else {
            turned
        };
        let want = shade_clamped(&Model::of(scene, material), hit, n, scene.camera.eye);
        let got = DVec3::new(p.0[0].into(), p.0[1].into(), p.0[2].into()) / 255.0;
        if (got - want).abs().max_element() > 2.0 / 255.0 {
            return Err(format!("pixel ({x}, {y}): {got}, the oracle {want}"));
        }
        checked += 1;
    }
    Ok(checked)
}

/// The views the checks run: straight, turned about the normal, mirrored, from behind.
fn views() -> [View; 5] {
    [
        STRAIGHT,
        View {
            scale: 0.5,
            ..STRAIGHT
        },
        View {
            turn: 30.0,
            ..STRAIGHT
        },
        View {
            mirror: true,
            ..STRAIGHT
        },
        View {
            behind: true,
            turn: -20.0,
            ..STRAIGHT
        },
    ]
}

#[test]
fn phong_lights_each_pixel_with_the_normal_its_map_turns() {
    for view in views() {
        let s = scene(view);
        let image = common::render(&s);
        let checked = check(&s, &image).unwrap_or_else(|e| panic!("{view:?}: {e}"));
        assert!(checked > 1500, "{view:?}: {checked}");
    }
    // The bumps show: the two texels' halves differ.
    let image = common::render(&scene(STRAIGHT));
    let (left, right) = (image.get_pixel(30, 36).0, image.get_pixel(66, 36).0);
    assert!(left[0].abs_diff(right[0]) > 20, "{left:?} {right:?}");
}

#[test]
fn flat_and_gouraud_leave_the_map_out() {
    for mode in [ShadingMode::Flat, ShadingMode::Gouraud] {
        let mut with = scene(STRAIGHT).shading_mode(mode);
        let a = common::render(&with);
        with.materials[1].1.maps.normal = None;
        assert_eq!(a, common::render(&with), "{mode:?}");
    }
}

#[test]
fn planted_bugs_in_the_tangent_frame_are_caught() {
    for (file, from, to) in [
        (
            "maps.wgsl",
            "cross(n, t) * select(",
            "cross(t, n) * select(",
        ),
        ("maps.wgsl", "texel.xy * object.alpha.z", "texel.xy"),
        ("maps.wgsl", "map_uv(4u, uv)", "map_uv(1u, uv).yx"),
        (
            "mesh.wgsl",
            "n = mapped_normal(n, in.tangent * frame_sign, in.uv);",
            "n = n;",
        ),
        ("mesh.wgsl", "in.tangent * frame_sign", "in.tangent"),
        ("mesh.wgsl", "tangent.w * object.facing.x", "tangent.w"),
        (
            "mesh.wgsl",
            "(object.model * vec4<f32>(tangent.xyz, 0.0)).xyz",
            "tangent.xyz",
        ),
    ] {
        let caught = views().into_iter().find_map(|view| {
            let s = scene(view);
            check(
                &s,
                &common::render_wgsl(&s, Program::Lit, common::planted(file, from, to)),
            )
            .err()
        });
        let why = caught.unwrap_or_else(|| panic!("`{from}` → `{to}` is not caught"));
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
