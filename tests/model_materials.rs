//! glTF materials as people's files have them (see `docs/models.md`): `doubleSided: false`
//! culls the faces turned away, `alphaMode: MASK` drops exactly the pixels under the cutoff,
//! `emissiveFactor` × `emissiveTexture` glows with no light; and the same keys in scene files.
//! Each check is shown to fail on a bug planted in its term.

mod common;

use std::path::Path;

use common::gltf_quads::{covered, load, quads_doc, texture_parts, write};
use common::{render, temp_dir};
use glam::{DVec2, DVec3};
use serde_json::json;
use shade::gpu::low_level::WgslFiles;
use shade::gpu::Program;
use shade::import::ImportOptions;
use shade::scene::{
    parse_scene, AlphaMode, BuiltinMesh, Encoding, Material, MeshSource, Object, Scene, ShadingMode,
};

#[test]
fn a_single_sided_quad_turned_away_draws_nothing() {
    let dir = temp_dir("single-sided");
    // Left: facing the camera. Right: turned away (half a turn about Y). Middle, above: facing
    // the camera under a mirroring scale, whose front faces are clockwise (glTF's rule).
    let quads = [
        json!({"translation": [-2.2, -0.6, 0.0], "scale": [0.9, 0.9, 1.0]}),
        json!({"translation": [2.2, -0.6, 0.0], "scale": [0.9, 0.9, 1.0],
               "rotation": [0.0, 1.0, 0.0, 0.0]}),
        json!({"translation": [0.0, 1.3, 0.0], "scale": [-0.6, 0.6, 1.0]}),
    ];
    for double_sided in [false, true] {
        let material = json!({"doubleSided": double_sided,
                              "pbrMetallicRoughness": {"metallicFactor": 0.0}});
        let path = write(&dir, "quads.gltf", &quads_doc(material, &quads, json!({})));
        let mut scene = load(&path, ImportOptions::default());
        assert_eq!(scene.materials[1].1.double_sided, double_sided);
        for mode in ShadingMode::ALL {
            scene.shading.mode = mode;
            let image = render(&scene);
            let (left, right) = (covered(&image, 0..32), covered(&image, 64..96));
            let top = covered(&image, 40..56);
            assert!(
                left > 200 && top > 50,
                "{mode:?}: the facing quads are drawn"
            );
            if double_sided {
                assert!(right > 200, "{mode:?}: a double-sided back face is drawn");
            } else {
                assert_eq!(
                    right, 0,
                    "{mode:?}: a single-sided quad turned away is drawn"
                );
            }
        }
    }
}

#[test]
fn scene_files_read_the_material_keys_and_check_their_ranges() {
    let base = r#"
[[object]]
mesh = "sphere"
material = "m"
[material.m]
"#;
    let parse = |keys: &str| parse_scene(&format!("{base}{keys}"), Path::new("t.toml"));
    let s = parse("double_sided = false\nke = [0.5, 0.25, 0.0]\nalpha_mode = \"mask\"\nopacity = 0.5\nalpha_cutoff = 0.25\n").unwrap();
    let m = &s.materials.iter().find(|(n, _)| n == "m").unwrap().1;
    assert!(!m.double_sided);
    assert_eq!(m.ke, DVec3::new(0.5, 0.25, 0.0));
    assert_eq!(m.opacity, 0.5);
    assert_eq!(m.alpha_mode, AlphaMode::Mask { cutoff: 0.25 });
    let d = parse("alpha_mode = \"mask\"\n").unwrap();
    assert_eq!(
        d.materials[1].1.alpha_mode.cutoff(),
        Some(0.5),
        "glTF's default cutoff"
    );
    assert!(d.materials[1].1.double_sided, "two-sided by default");
    for (keys, needle) in [
        (
            "alpha_cutoff = 1.5\nalpha_mode = \"mask\"\n",
            "must be in 0..1",
        ),
        (
            "alpha_cutoff = 0.5\n",
            "`alpha_cutoff` applies to `alpha_mode = \"mask\"` only",
        ),
        ("ke = [2.0, 0.0, 0.0]\n", "each channel must be in 0..1"),
        ("opacity = -0.1\n", "must be in 0..1"),
        ("alpha_mode = \"blend-ish\"\n", "unknown variant"),
    ] {
        let e = parse(keys).expect_err(keys).to_string();
        assert!(e.contains("t.toml:") && e.contains(needle), "{keys}: {e}");
    }
    // The same ranges for a scene built in code.
    for (m, key) in [
        (
            Material::default().emission(DVec3::new(0.0, 1.5, 0.0)),
            "material.x.ke",
        ),
        (Material::default().opacity(2.0), "material.x.opacity"),
        (
            Material::default().alpha_mask(-1.0),
            "material.x.alpha_cutoff",
        ),
    ] {
        let mut scene = Scene::new();
        scene.add_material("x", m);
        let e = scene.validate().expect_err(key).to_string();
        assert!(e.contains(key), "{key}: {e}");
    }
}

/// A quad filling most of a 64 × 48 image, facing the camera, with `material`, no lights.
fn facing_quad(material: Material) -> Scene {
    let mut scene = Scene::new()
        .size(64, 48)
        .looking_at(DVec3::new(0.0, 0.0, 3.0), DVec3::ZERO);
    scene.image.encoding = Encoding::Linear;
    let m = scene.add_material("glow", material);
    scene.object(
        Object::new(MeshSource::Builtin {
            shape: BuiltinMesh::Plane,
            segments: 2,
        })
        .material(m)
        .rotate_deg(DVec3::new(90.0, 0.0, 0.0)),
    )
}

/// Draws a scene: shade's shaders with a program, or planted bugs.
type Draw<'a> = &'a dyn Fn(&Scene) -> image::RgbaImage;

/// Renders with `program`, and with `from` replaced by `to` where given, in the one file of
/// `mesh.wgsl` and `maps.wgsl` that holds it once (a planted bug, as `shaders/mutations.txt`
/// plants them).
fn draw(scene: &Scene, program: Program, planted: Option<(&str, &str)>) -> image::RgbaImage {
    let wgsl = match planted {
        Some((from, to)) => {
            let file = ["mesh.wgsl", "maps.wgsl"]
                .into_iter()
                .find(|f| common::wgsl_file(f).matches(from).count() == 1)
                .unwrap_or_else(|| panic!("`{from}` once in mesh.wgsl or maps.wgsl"));
            common::planted(file, from, to)
        }
        None => WgslFiles::default(),
    };
    common::render_wgsl(scene, program, wgsl)
}

/// The glow of a black quad with emission k_e and no light, in every mode: k_e, as the oracle
/// says; and black without the emission.
fn emission_check(draw: Draw<'_>) -> Result<(), String> {
    // Channels whose bytes are not near a rounding tie (0.6 · 255 = 153, 0.25 · 255 = 63.75).
    let ke = DVec3::new(0.6, 0.25, 0.125);
    let scene = facing_quad(Material::matte(DVec3::ZERO).emission(ke));
    assert!(scene.lights.is_empty() && scene.ambient.radiance() == DVec3::ZERO);
    let reference = shade::lighting::shade_clamped(
        &shade::lighting::Model::of(&scene, &scene.materials[1].1),
        DVec3::ZERO,
        DVec3::Z,
        scene.camera.eye,
    );
    assert_eq!(reference, ke, "the oracle adds k_e");
    let want = (reference * 255.0).round().to_array().map(|c| c as u8);
    for mode in ShadingMode::ALL {
        let mut s = scene.clone();
        s.shading.mode = mode;
        let got = draw(&s).get_pixel(32, 24).0;
        if got[..3] != want {
            return Err(format!("{mode:?}: {got:?}, not k_e {want:?}"));
        }
        // Without the emission the quad is black: the glow is k_e's.
        s.materials[1].1.ke = DVec3::ZERO;
        let dark = draw(&s).get_pixel(32, 24).0;
        if dark[..3] != [0, 0, 0] {
            return Err(format!("{mode:?}: {dark:?} without emission"));
        }
    }
    Ok(())
}

/// A glTF quad whose glow, `emissiveFactor` × `emissiveTexture` (red above, sRGB grey 128
/// below), is all there is, in every mode.
fn gltf_emission_check(dir: &Path, draw: Draw<'_>) -> Result<(), String> {
    // A black metal: no diffuse, no highlight.
    let material = json!({
        "emissiveFactor": [1.0, 0.5, 0.25],
        "emissiveTexture": {"index": 0},
        "pbrMetallicRoughness": {"baseColorFactor": [0.0, 0.0, 0.0, 1.0], "metallicFactor": 1.0}
    });
    let more = texture_parts(1, 2, &[[255, 0, 0, 255], [128, 128, 128, 255]]);
    let doc = quads_doc(material, &[json!({"scale": [2.0, 2.0, 1.0]})], more);
    let mut scene = load(&write(dir, "glow.gltf", &doc), ImportOptions::default());
    scene.image.encoding = Encoding::Linear;
    let m = scene.materials[1].1;
    assert_eq!(m.ke, DVec3::new(1.0, 0.5, 0.25));
    assert!(m.maps.ke.is_some() && m.maps.kd.is_none());
    let grey = shade::texture::ColorSpace::Srgb.decode(128);
    let lin = |c: f64| (c * 255.0).round() as u8;
    for mode in ShadingMode::ALL {
        scene.shading.mode = mode;
        let image = draw(&scene);
        let (top, bottom) = (image.get_pixel(48, 16).0, image.get_pixel(48, 48).0);
        let want = [lin(grey), lin(0.5 * grey), lin(0.25 * grey)];
        if top[..3] != [255, 0, 0] || bottom[..3] != want {
            return Err(format!(
                "{mode:?}: {top:?} and {bottom:?}, not red and {want:?}"
            ));
        }
    }
    Ok(())
}

/// A masked glTF quad (8 × 8 texels whose alphas straddle the cutoff 0.5: 0, 100, 140, 255;
/// opacity 1 and 0.6) drawn in every mode: each pixel is drawn exactly where
/// `shade::lighting::alpha_kept` says, for the texel the f64 sampler finds there.
fn mask_check(dir: &Path, draw: Draw<'_>) -> Result<(), String> {
    let alphas = [0u8, 100, 140, 255];
    let texels: Vec<[u8; 4]> = (0..64)
        .map(|i: usize| [255, 255, 255, alphas[(i * 7 + i / 8) % 4]])
        .collect();
    for opacity in [1.0f32, 0.6] {
        let material = json!({
            "alphaMode": "MASK",
            "doubleSided": true,
            "pbrMetallicRoughness": {"baseColorTexture": {"index": 0},
                                     "baseColorFactor": [1.0, 1.0, 1.0, opacity],
                                     "metallicFactor": 0.0}
        });
        let more = texture_parts(8, 8, &texels);
        let doc = quads_doc(material, &[json!({"scale": [2.2, 2.2, 1.0]})], more);
        let scene = load(&write(dir, "mask.gltf", &doc), ImportOptions::default());
        let m = scene.materials[1].1;
        assert_eq!(
            (m.alpha_mode.cutoff(), m.opacity),
            (Some(0.5), f64::from(opacity))
        );
        let map = &scene.textures[m.maps.kd.unwrap()];
        for mode in ShadingMode::ALL {
            let mut s = scene.clone();
            s.shading.mode = mode;
            let image = draw(&s);
            let (mut checked, mut kept) = (0, 0);
            for (x, y, p) in image.enumerate_pixels() {
                let (o, d) = s.camera.pixel_ray(x, y, s.image.width, s.image.height);
                let hit = o + d * (-o.z / d.z);
                // Quad coordinates (2.2 units per half side) to texture coordinates.
                let uv = DVec2::new(hit.x / 4.4 + 0.5, 0.5 - hit.y / 4.4);
                let texel = uv * 8.0;
                let margin = (texel - texel.round()).abs().min_element();
                let inside =
                    uv.cmpgt(DVec2::splat(0.01)).all() && uv.cmplt(DVec2::splat(0.99)).all();
                if !inside || margin < 0.02 {
                    continue; // an edge of the quad or of a texel: rounding decides
                }
                let alpha = shade::texture::sample(map, uv, 0.0).w;
                let want = shade::lighting::alpha_kept(&m, alpha);
                if (p.0[..3] != [0, 0, 0]) != want {
                    return Err(format!(
                        "{mode:?}, opacity {opacity}: pixel ({x}, {y}) of alpha {alpha} is {}",
                        if want { "dropped" } else { "drawn" }
                    ));
                }
                checked += 1;
                kept += usize::from(want);
            }
            assert!(
                checked > 2000 && kept > 500 && kept < checked - 500,
                "{checked} {kept}"
            );
        }
    }
    Ok(())
}

/// Three panels, each in front of the one before, seen straight on with no light, each its
/// emission alone: an opaque red one at the back, then blended green (α 0.5) and blue (α 0.25),
/// given in the scene front to back. Where they overlap the pixel is the exact compositing of
/// `shade::lighting::composite`, within the 8-bit target's rounding of each blend (1/255 a
/// layer); where only the back one is, it is red, whatever is drawn first.
fn blend_check(draw: Draw<'_>) -> Result<(), String> {
    let panel = |z: f64, m: usize| {
        Object::new(MeshSource::Builtin {
            shape: BuiltinMesh::Plane,
            segments: 1,
        })
        .material(m)
        .rotate_deg(DVec3::new(90.0, 0.0, 0.0))
        .translate(DVec3::new(0.0, 0.0, z))
    };
    let mut scene = Scene::new()
        .size(64, 48)
        .looking_at(DVec3::new(0.0, 0.0, 4.0), DVec3::ZERO);
    scene.image.encoding = Encoding::Linear;
    let glow = |c: DVec3| Material::matte(DVec3::ZERO).emission(c);
    let red = scene.add_material("red", glow(DVec3::X));
    let green = scene.add_material("green", glow(DVec3::Y).opacity(0.5).alpha_blend());
    let blue = scene.add_material("blue", glow(DVec3::Z).opacity(0.25).alpha_blend());
    let mut scene = scene.object(panel(0.5, blue)).object(panel(0.0, green));
    scene.objects.push(panel(-0.5, red).scale(3.0));
    // Only the back panel reaches the corner; all three the centre.
    let layers = [
        (3.5, DVec3::Z, 0.25),
        (4.0, DVec3::Y, 0.5),
        (4.5, DVec3::X, 1.0),
    ];
    let want = shade::lighting::composite(&layers, DVec3::ZERO);
    assert!((want - DVec3::new(0.375, 0.375, 0.25)).length() < 1e-12);
    for mode in ShadingMode::ALL {
        scene.shading.mode = mode;
        let image = draw(&scene);
        let centre = image.get_pixel(32, 24).0;
        let got = DVec3::new(centre[0].into(), centre[1].into(), centre[2].into()) / 255.0;
        if (got - want).abs().max_element() > 3.0 / 255.0 {
            return Err(format!(
                "{mode:?}: centre {centre:?}, not the composite {want}"
            ));
        }
        // A pixel whose ray passes beside both blended panels but meets the back one.
        let beside = (0..32u32)
            .find(|&x| {
                let (o, d) = scene.camera.pixel_ray(x, 24, 64, 48);
                let at = |z: f64| (o + d * ((z - o.z) / d.z)).x.abs();
                at(0.5) > 1.05 && at(0.0) > 1.05 && at(-0.5) < 2.9
            })
            .expect("a pixel beside the front panels");
        let p = image.get_pixel(beside, 24).0;
        if p[..3] != [255, 0, 0] {
            return Err(format!(
                "{mode:?}: {p:?} beside the front panels, not the back's red"
            ));
        }
    }
    Ok(())
}

#[test]
fn blended_panels_show_what_is_behind_them() {
    for program in [Program::Lit, Program::General] {
        blend_check(&|s| draw(s, program.clone(), None)).unwrap();
    }
    // glTF's BLEND is the same mode, its alpha the base colour's.
    let dir = temp_dir("blend");
    let material = json!({"alphaMode": "BLEND",
                          "pbrMetallicRoughness": {"baseColorFactor": [1.0, 1.0, 1.0, 0.3]}});
    let doc = quads_doc(material, &[json!({})], json!({}));
    let scene = load(&write(&dir, "blend.gltf", &doc), ImportOptions::default());
    let m = scene.materials[1].1;
    assert_eq!(
        (m.alpha_mode, m.opacity),
        (AlphaMode::Blend, f64::from(0.3f32))
    );
}

#[test]
fn an_emissive_quad_glows_with_no_light() {
    for program in [Program::Lit, Program::General] {
        emission_check(&|s| draw(s, program.clone(), None)).unwrap();
    }
}

#[test]
fn gltf_emission_is_its_factor_times_its_texture() {
    let dir = temp_dir("emissive");
    for program in [Program::Lit, Program::General] {
        gltf_emission_check(&dir, &|s| draw(s, program.clone(), None)).unwrap();
    }
}

#[test]
fn a_mask_drops_exactly_the_pixels_under_the_cutoff() {
    let dir = temp_dir("mask");
    for program in [Program::Lit, Program::General] {
        mask_check(&dir, &|s| draw(s, program.clone(), None)).unwrap();
    }
}

/// Each check fails on the bug planted in its term: the checks above can fail.
#[test]
fn planted_bugs_in_emission_masks_and_blending_are_caught() {
    let dir = temp_dir("planted");
    let lit = |planted: (&'static str, &'static str)| {
        move |s: &Scene| draw(s, Program::Lit, Some(planted))
    };
    let bugs: [(&str, &str, u8); 8] = [
        ("color = color + obj.ke.rgb;", "color = color;", 0),
        (
            "sum = sum + object.ke.rgb * m.ke;",
            "sum = sum + object.ke.rgb;",
            1,
        ),
        (
            "o.ke = vec4<f32>(o.ke.rgb * m.ke, o.ke.a);",
            "o.ke = o.ke;",
            1,
        ),
        (
            "let alpha = object.alpha.x * map_alpha;",
            "let alpha = map_alpha;",
            2,
        ),
        ("m.alpha = kd.a;", "m.alpha = kd.r;", 2),
        (
            "    out.a = blend_alpha;
",
            "",
            3,
        ),
        ("blend_alpha = alpha;", "blend_alpha = 1.0 - alpha;", 3),
        (
            "use_alpha(m.alpha);\n    //#endif\n    return tone_map(light_sum(in.world, n, mapped",
            "//#endif\n    return tone_map(light_sum(in.world, n, mapped",
            2,
        ),
    ];
    for (from, to, check) in bugs {
        let draw = lit((from, to));
        let caught = match check {
            0 => emission_check(&draw),
            1 => gltf_emission_check(&dir, &draw),
            2 => mask_check(&dir, &draw),
            _ => blend_check(&draw),
        };
        let why = caught.expect_err(&format!("`{from}` → `{to}` is not caught"));
        eprintln!("caught `{to}`: {why}");
    }
}
