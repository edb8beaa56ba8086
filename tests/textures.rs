//! Texture maps against the f64 reference (`shade::reference`): a textured plane (a checker and
//! a gradient) under light, for every wrap mode, filter, map slot, shading mode and both
//! interpolations; and the wrong references a renderer could match instead (a wrong texture
//! coordinate, a swapped map, a missing sRGB decode) are shown not to match.

mod common;

use std::sync::Arc;

use common::*;
use glam::{DVec2, DVec3};
use shade::scene::{Ambient, Interpolation, Light, ShadingMode, SpecularForm};
use shade::texture::{ColorSpace, Filter, Sampler, TextureImage, TextureMap, UvTransform, Wrap};
use shade::Scene;

/// The tolerance (1/255) this file's own oracle held interior pixels to, kept beside the
/// reference's bound (texture filtering's derived bound is looser than it in places).
const TOLERANCE: f64 = 2.0;

/// `n`×`n` texels, cells of one texel alternating between two colours.
fn checker(n: u32) -> TextureImage {
    let texels = (0..n * n)
        .map(|i| {
            if (i % n + i / n).is_multiple_of(2) {
                [230, 40, 30, 255]
            } else {
                [40, 200, 90, 255]
            }
        })
        .collect();
    TextureImage::new(n, n, texels, ColorSpace::Srgb)
}

/// Red grows along u, green along v, blue constant.
fn gradient(n: u32) -> TextureImage {
    let texels = (0..n * n)
        .map(|i| {
            let (x, y) = (i % n, i / n);
            [
                (x * 255 / (n - 1)) as u8,
                (y * 255 / (n - 1)) as u8,
                128,
                255,
            ]
        })
        .collect();
    TextureImage::new(n, n, texels, ColorSpace::Srgb)
}

fn map(image: TextureImage, sampler: Sampler, scale: f64) -> TextureMap {
    TextureMap {
        sampler,
        transform: UvTransform {
            offset: DVec2::new(-0.37, -0.21),
            rotation: 0.0,
            scale: DVec2::splat(scale),
        },
        ..TextureMap::new(Arc::new(image), "probe texture")
    }
}

fn sampler(wrap: Wrap, filter: Filter, mip: Option<Filter>) -> Sampler {
    Sampler::default()
        .wrap_u(wrap)
        .wrap_v(wrap)
        .mag(filter)
        .min(filter)
        .mip(mip)
}

#[derive(Clone, Copy, PartialEq, Debug)]
enum Slot {
    Ka,
    Kd,
    Ks,
}

/// The probe plane with `map` on `slot`. Lit so that the light is the same at every point for
/// k_a and k_d (ambient, and a directional light straight down: all three modes evaluate the
/// same light), or, for k_s, a point light with a Phong highlight (Phong mode).
fn textured(map: TextureMap, slot: Slot, mode: ShadingMode) -> Scene {
    let (lights, m) = match slot {
        Slot::Ks => (
            vec![point(
                DVec3::new(0.4, 3.0, -0.3),
                DVec3::ONE,
                [1.0, 0.0, 0.0],
            )],
            material(0.0, 0.3, 0.9, 6.0),
        ),
        _ => (
            vec![Light::directional(DVec3::NEG_Y).intensity(0.7)],
            material(0.9, 0.9, 0.0, 1.0),
        ),
    };
    let mut scene = plane_scene(lights, m, SpecularForm::Phong, mode);
    scene.ambient = Ambient {
        color: DVec3::ONE,
        intensity: 0.3,
    };
    scene.textures = vec![map];
    let maps = &mut scene.materials[0].1.maps;
    match slot {
        Slot::Ka => maps.ka = Some(0),
        Slot::Kd => maps.kd = Some(0),
        Slot::Ks => maps.ks = Some(0),
    }
    scene
}

/// `image` against the reference of `want` (the scene drawn, or one made otherwise: in code
/// for a scene file, or deliberately wrong), with the tolerance.
fn matched(image: &image::RgbaImage, want: &Scene) -> Matched {
    Matched::of(image, &reference_of(want), TOLERANCE)
}

/// The GPU matches the reference: within its bound everywhere, within [`TOLERANCE`] of its
/// value on more than 2000 interior pixels.
fn assert_matches(name: &str, scene: &Scene) {
    assert_matched(name, &render(scene), scene, TOLERANCE, 2000);
}

/// The GPU's image of `scene` lies beyond the bound of the reference of `wrong` on more than
/// 100 pixels.
fn assert_differs(name: &str, scene: &Scene, wrong: &Scene) {
    let f = against(&render(scene), &reference_of(wrong));
    assert!(
        f.over > 100,
        "{name}: a wrong reference was not detected: {}",
        figures(&f)
    );
}

#[test]
fn every_wrap_mode_and_filter_in_every_mode_and_interpolation() {
    for mode in ShadingMode::ALL {
        for wrap in Wrap::ALL {
            for filter in [Filter::Nearest, Filter::Linear] {
                for interpolation in [Interpolation::Perspective, Interpolation::Screen] {
                    let name = format!("{mode:?} {wrap:?} {filter:?} {interpolation:?}");
                    let t = map(checker(8), sampler(wrap, filter, Some(filter)), 20.0);
                    let mut scene = textured(t, Slot::Kd, mode);
                    scene.shading.interpolation = interpolation;
                    assert_matches(&name, &scene);
                }
            }
        }
    }
}

#[test]
fn minified_gradients_choose_mip_levels() {
    for mip in [None, Some(Filter::Nearest), Some(Filter::Linear)] {
        // About 2.6 texels per pixel: level of detail near 1.4.
        let t = map(
            gradient(64),
            sampler(Wrap::Repeat, Filter::Linear, mip),
            3.3,
        );
        assert_matches(
            &format!("mip {mip:?}"),
            &textured(t, Slot::Kd, ShadingMode::Phong),
        );
    }
}

#[test]
fn each_factor_has_its_map() {
    for (slot, mode) in [
        (Slot::Ka, ShadingMode::Phong),
        (Slot::Ka, ShadingMode::Gouraud),
        (Slot::Ka, ShadingMode::Flat),
        (Slot::Ks, ShadingMode::Phong),
    ] {
        let t = map(gradient(16), Sampler::default(), 30.0);
        assert_matches(&format!("{slot:?} {mode:?}"), &textured(t, slot, mode));
    }
}

#[test]
fn wrong_coordinates_swapped_maps_and_a_missing_srgb_decode_are_caught() {
    let t = map(gradient(16), Sampler::default(), 30.0);
    let scene = textured(t.clone(), Slot::Kd, ShadingMode::Phong);
    // A wrong texture coordinate: v mirrored.
    let mut flipped = scene.clone();
    flipped.textures[0].transform.scale.y = -30.0;
    assert_differs("v mirrored", &scene, &flipped);
    // A swapped map: the texture on k_a instead of k_d.
    let mut swapped = scene.clone();
    swapped.materials[0].1.maps.kd = None;
    swapped.materials[0].1.maps.ka = Some(0);
    assert_differs("k_a for k_d", &scene, &swapped);
    // No sRGB decode: the bytes read as linear values.
    let mut raw = scene.clone();
    let mut image = (*t.image).clone();
    image.color = ColorSpace::Linear;
    raw.textures[0].image = Arc::new(image);
    assert_differs("sRGB not decoded", &scene, &raw);
    // And the scene without the map is far from it.
    let mut plain = scene.clone();
    plain.materials[0].1.maps.kd = None;
    assert_differs("map dropped", &scene, &plain);
}

/// A plane receding in depth seen at a grazing angle: screen-space interpolation bends the
/// checker (affine texture mapping), perspective-correct interpolation matches the reference.
fn receding(interpolation: Interpolation) -> Scene {
    let t = map(
        checker(8),
        sampler(Wrap::Repeat, Filter::Nearest, None),
        6.0,
    );
    receding_with(t, interpolation)
}

/// [`receding`] with map `t`.
fn receding_with(t: TextureMap, interpolation: Interpolation) -> Scene {
    let mut scene = textured(t, Slot::Kd, ShadingMode::Phong);
    // Looking down at about 40°: the top rows meet the plane some 30 units away.
    scene.camera.eye = DVec3::new(0.0, 2.5, 2.5);
    scene.camera.target = DVec3::new(0.0, 0.0, -0.5);
    scene.camera.up = DVec3::Y;
    scene.shading.interpolation = interpolation;
    scene
}

#[test]
fn screen_interpolation_differs_on_a_receding_plane_and_agrees_facing_the_camera() {
    let perspective = receding(Interpolation::Perspective);
    assert_matches("receding, perspective", &perspective);
    // The plane reaches behind the eye: the near plane clips it, and screen-linear values on
    // the clipped polygon are the affine function of image position of the unclipped corners
    // (a corner behind the eye projected through it). Drawn screen-linearly the checker aliases
    // into texel noise, so the reference is held to a smooth, mipmapped map here.
    let smooth = map(gradient(16), Sampler::default(), 1.0);
    let screen = receding_with(smooth, Interpolation::Screen);
    assert_matched(
        "receding, screen",
        &render(&screen),
        &screen,
        TOLERANCE,
        1000,
    );
    let f = against(
        &render(&receding(Interpolation::Screen)),
        &reference_of(&perspective),
    );
    assert!(
        f.over > 500,
        "screen interpolation matched perspective: {}",
        figures(&f)
    );

    // Facing the camera, screen space is linear in the plane: the two agree.
    let facing = |i: Interpolation| {
        let t = map(checker(8), Sampler::default(), 40.0);
        let mut s = textured(t, Slot::Kd, ShadingMode::Gouraud);
        s.shading.interpolation = i;
        render(&s)
    };
    let (a, b) = (
        facing(Interpolation::Perspective),
        facing(Interpolation::Screen),
    );
    let worst = a
        .pixels()
        .zip(b.pixels())
        .flat_map(|(p, q)| (0..3).map(move |i| p[i].abs_diff(q[i])))
        .max()
        .unwrap_or(0);
    assert!(
        worst <= 1,
        "facing plane: interpolations differ by {worst}/255"
    );
}

#[test]
fn untextured_variants_sample_nothing() {
    let scene = shade::Scene::demo();
    let listing = shade::gpu::low_level::scene_variants(&scene, &shade::gpu::Program::Lit).unwrap();
    assert!(!listing.is_empty());
    for (key, source) in &listing {
        assert!(!source.contains("textureSample"), "{key}");
        assert!(!source.contains("@group(2)"), "{key}");
    }
    let t = map(checker(8), Sampler::default(), 40.0);
    let textured = textured(t, Slot::Kd, ShadingMode::Phong);
    let listing =
        shade::gpu::low_level::scene_variants(&textured, &shade::gpu::Program::Lit).unwrap();
    assert!(listing
        .iter()
        .any(|(_, s)| s.contains("textureSample(kd_map")));
    assert!(listing.iter().all(|(_, s)| !s.contains("var ka_map")));
}

#[test]
fn scene_files_name_maps_relative_to_themselves() {
    let dir = temp_dir("texture-scene");
    let image = gradient(16);
    let l = &image.levels[0];
    let png = image::RgbaImage::from_raw(l.width, l.height, l.texels.concat()).unwrap();
    std::fs::create_dir_all(dir.join("maps")).unwrap();
    png.save(dir.join("maps/gradient.png")).unwrap();
    let text = probe_scene_text(
        "plane",
        ShadingMode::Phong,
        "kd_map = \"maps/gradient.png\"\nka_map = \"maps/missing.png\"",
    );
    let path = dir.join("scene.toml");
    std::fs::write(&path, &text).unwrap();
    let scene = Scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let m = scene
        .materials
        .iter()
        .find(|(n, _)| n == "probe")
        .unwrap()
        .1;
    // The missing k_a map is a warning: the factor is used alone.
    assert_eq!((m.maps.ka, m.maps.kd), (None, Some(0)));
    assert_eq!(*scene.textures[0].image, image);
    let mut probe = textured(
        map(gradient(16), Sampler::default(), 30.0),
        Slot::Kd,
        ShadingMode::Phong,
    );
    probe.materials[0].1.ka = DVec3::splat(0.9);
    let m = matched(&render(&scene), &probe);
    assert!(
        m.over() == 0 && m.tolerance.compared > 2000,
        "{}",
        m.describe()
    );

    // `map_color_space = "linear"` reads the bytes as values, on the GPU as in the reference;
    // the sRGB reference does not match it.
    let linear = text.replace("ks = 0\n", "ks = 0\n        map_color_space = \"linear\"\n");
    std::fs::write(&path, &linear).unwrap();
    let scene = Scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let mut raw = probe.clone();
    let mut image = (*raw.textures[0].image).clone();
    image.color = ColorSpace::Linear;
    raw.textures[0].image = Arc::new(image);
    let drawn = render(&scene);
    let m = matched(&drawn, &raw);
    assert!(
        m.over() == 0 && m.tolerance.compared > 2000,
        "linear: {}",
        m.describe()
    );
    let f = against(&drawn, &reference_of(&probe));
    assert!(f.over > 100, "linear drawn as sRGB: {}", figures(&f));

    // A bad sampler name is an error naming the key and the choices.
    let bad = text.replace("ks = 0\n", "ks = 0\n        map_wrap = \"tile\"\n");
    std::fs::write(&path, bad).unwrap();
    let err = Scene::load(&path).unwrap_err().to_string();
    assert!(
        err.contains("scene.toml") && err.contains("map_wrap") && err.contains("mirrored-repeat"),
        "{err}"
    );
}

/// The probe plane's unit quad (x and z in −1..1, y = 0, facing +y) as a model file: an OBJ
/// with `vt` (v up the image, so 1 − v) or a glTF with `TEXCOORD_0`, both giving each corner
/// the built-in plane's coordinates; `textured = false` writes neither.
fn quad_file(dir: &std::path::Path, kind: &str, textured: bool) -> String {
    let corners = [[-1.0f32, 1.0], [1.0, 1.0], [1.0, -1.0], [-1.0, -1.0]];
    let uv = |[x, z]: [f32; 2]| [(x + 1.0) / 2.0, (z + 1.0) / 2.0];
    let name = format!("quad-{}.{kind}", if textured { "uv" } else { "bare" });
    let text = if kind == "obj" {
        let mut t = String::new();
        for [x, z] in corners {
            t += &format!("v {x} 0 {z}\n");
        }
        if textured {
            for c in corners {
                let [u, v] = uv(c);
                t += &format!("vt {u} {}\n", 1.0 - v);
            }
            t + "f 1/1 2/2 3/3 4/4\n"
        } else {
            t + "f 1 2 3 4\n"
        }
    } else {
        let mut bin: Vec<u8> = Vec::new();
        for [x, z] in corners {
            bin.extend([x, 0.0, z].iter().flat_map(|f| f.to_le_bytes()));
        }
        for c in corners {
            bin.extend(uv(c).iter().flat_map(|f| f.to_le_bytes()));
        }
        bin.extend([0u16, 1, 2, 0, 2, 3].iter().flat_map(|i| i.to_le_bytes()));
        let attributes = if textured {
            r#"{"POSITION": 0, "TEXCOORD_0": 1}"#
        } else {
            r#"{"POSITION": 0}"#
        };
        format!(
            r#"{{"asset": {{"version": "2.0"}}, "scene": 0, "scenes": [{{"nodes": [0]}}],
            "nodes": [{{"mesh": 0}}],
            "meshes": [{{"primitives": [{{"attributes": {attributes}, "indices": 2}}]}}],
            "buffers": [{{"byteLength": {len}, "uri": "data:application/octet-stream;base64,{data}"}}],
            "bufferViews": [{{"buffer": 0, "byteOffset": 0, "byteLength": 48}},
                            {{"buffer": 0, "byteOffset": 48, "byteLength": 32}},
                            {{"buffer": 0, "byteOffset": 80, "byteLength": 12}}],
            "accessors": [
                {{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
                  "min": [-1, 0, -1], "max": [1, 0, 1]}},
                {{"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC2"}},
                {{"bufferView": 2, "componentType": 5123, "count": 6, "type": "SCALAR"}}]}}"#,
            len = bin.len(),
            data = base64(&bin),
        )
    };
    std::fs::write(dir.join(&name), text).unwrap();
    name
}

/// The textured probe as a scene file: the probe plane's camera and light over `mesh` scaled
/// to it, in `mode`, material `probe` with the map scale and offset of [`map`] and `maps` (its
/// map keys, relative to the scene file).
fn probe_scene_text(mesh: &str, mode: ShadingMode, maps: &str) -> String {
    let mode = format!("{mode:?}").to_lowercase();
    format!(
        "[image]\nwidth = 96\nheight = 72\nencoding = \"linear\"\n\
         [camera]\neye = [0, 4, 0]\ntarget = [0, 0, 0]\nup = [0, 0, -1]\nfov_y_deg = 70\n\
         [shading]\nmode = \"{mode}\"\n[ambient]\nintensity = 0.3\n\
         [[light]]\nkind = \"directional\"\ndirection = [0, -1, 0]\nintensity = 0.7\n\
         [material.probe]\nka = 0.9\nkd = 0.9\nks = 0\n{maps}\n\
         map_scale = [30, 30]\nmap_offset = [-0.37, -0.21]\n\
         [[object]]\nmesh = \"{mesh}\"\nmaterial = \"probe\"\nscale = 50\n"
    )
}

/// A scene file placing `mesh` (scaled to the probe plane) with a k_d map, in `mode`.
fn scene_file_around(dir: &std::path::Path, mesh: &str, mode: ShadingMode) -> std::path::PathBuf {
    let image = gradient(16);
    let l = &image.levels[0];
    image::RgbaImage::from_raw(l.width, l.height, l.texels.concat())
        .unwrap()
        .save(dir.join("gradient.png"))
        .unwrap();
    let path = dir.join(format!("scene-{mesh}-{mode:?}.toml"));
    std::fs::write(
        &path,
        probe_scene_text(mesh, mode, "kd_map = \"gradient.png\""),
    )
    .unwrap();
    path
}

#[test]
fn maps_on_model_files_placed_by_a_scene_file_are_drawn_in_every_mode() {
    let dir = temp_dir("model-maps");
    for kind in ["obj", "gltf"] {
        let mesh = quad_file(&dir, kind, true);
        for mode in ShadingMode::ALL {
            let scene = Scene::load(&scene_file_around(&dir, &mesh, mode))
                .unwrap_or_else(|e| panic!("{e}"));
            let mut probe = textured(map(gradient(16), Sampler::default(), 30.0), Slot::Kd, mode);
            probe.materials[0].1.ka = DVec3::splat(0.9);
            let image = render(&scene);
            let m = matched(&image, &probe);
            assert!(
                m.over() == 0 && m.tolerance.compared > 2000,
                "{kind} {mode:?}: {}",
                m.describe()
            );
            // The reference without the map is far from it: a dropped map fails here.
            let mut plain = probe.clone();
            plain.materials[0].1.maps.kd = None;
            let f = against(&image, &reference_of(&plain));
            assert!(
                f.over > 1000,
                "{kind} {mode:?}: the map is not drawn: {}",
                figures(&f)
            );
        }
    }
}

#[test]
fn a_map_on_a_mesh_without_coordinates_is_named_in_a_warning() {
    let dir = temp_dir("bare-maps");
    for kind in ["obj", "gltf"] {
        let mesh = quad_file(&dir, kind, false);
        let scene = scene_file_around(&dir, &mesh, ShadingMode::Phong);
        let out = shade()
            .env("RUST_LOG", "warn")
            .arg("render")
            .arg(&scene)
            .arg("-o")
            .arg(dir.join("out.png"))
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "{stderr}");
        let warning = stderr
            .lines()
            .find(|l| l.contains("no texture coordinates"))
            .unwrap_or_else(|| panic!("{kind}: no warning: {stderr}"));
        for word in ["object 0", mesh.as_str(), "probe", "kd_map", "gradient.png"] {
            assert!(warning.contains(word), "{kind}: {word} missing: {warning}");
        }
        // With coordinates there is nothing to say.
        let mesh = quad_file(&dir, kind, true);
        let scene = scene_file_around(&dir, &mesh, ShadingMode::Phong);
        let out = shade()
            .args(["render", "-o"])
            .arg(dir.join("out.png"))
            .arg(&scene)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(
            out.status.success() && !stderr.contains("texture coordinates"),
            "{stderr}"
        );
    }
}
