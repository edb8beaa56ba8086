//! The GPU's term images (`shade::gpu::render_terms`): the terms add up to the composite, a
//! light's diffuse term is that light alone, visibility is 0 in a known shadow and 1 in the
//! light, a missing light is a typed error, and `shade render --terms` writes every term.

mod common;

use std::sync::Arc;

use common::*;
use glam::DVec3;
use shade::gpu::render_terms;
use shade::lighting::Term;
use shade::scene::{
    AlphaMode, Ambient, BuiltinMesh, Light, MeshSource, Object, ShadingMode, SpecularForm, ToneMap,
    Transform,
};
use shade::texture::{ColorSpace, TextureImage, TextureMap};
use shade::{RenderError, Scene, SceneError};

#[path = "terms/figure.rs"]
mod figure;
/// The terms of `scene`, rendered.
fn terms_of(scene: &Scene, terms: &[Term]) -> Vec<image::Rgba32FImage> {
    let gpu = gpu();
    render_terms(&gpu.device, &gpu.queue, scene, terms).unwrap_or_else(|e| panic!("{e}"))
}

/// A scene `name` of assets/scenes at `width`×`height`.
fn shipped(name: &str, width: u32, height: u32) -> Scene {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets/scenes")
        .join(format!("{name}.toml"));
    let mut scene = Scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
    scene.image.width = width;
    scene.image.height = height;
    scene
}

/// The f32 rounding the sum of the terms may differ from the composite by: the interpolants of
/// a triangle seen nearly edge on (a silhouette) round relative to its vertex values, not the
/// pixel's; measured at most 1.04e-5 at the demo's Gouraud sphere on lavapipe (a 400th of an
/// 8-bit level).
const INTERPOLATION_ROUNDING: f64 = 1.0 / 65536.0;

/// The largest excess over all pixels and RGB channels of the difference between the sum of
/// the terms and the composite of `scene` rendered with tone map none and a black background,
/// as a multiple of its bound: f32 rounding, 8 ulps of the sum of the terms' magnitudes (each
/// term and the composite are sums of a handful of f32 products, added in another order), plus
/// [`INTERPOLATION_ROUNDING`]. With where, the sum and the composite.
fn worst_sum_error(scene: &Scene) -> (f64, (u32, u32), f64, f64) {
    let mut untoned = scene.clone();
    untoned.image.tone_map = ToneMap::None;
    untoned.image.background = DVec3::ZERO;
    let terms: Vec<Term> = Term::of_scene(&untoned)
        .into_iter()
        .filter(|t| !matches!(t, Term::Shadow(_)))
        .collect();
    assert_eq!(terms[0], Term::Composite);
    let images = terms_of(&untoned, &terms);
    let (composite, parts) = images.split_first().unwrap();
    let mut worst = (0.0f64, (0, 0), 0.0, 0.0);
    for (x, y, c) in composite.enumerate_pixels() {
        for ch in 0..3 {
            let sum: f64 = parts.iter().map(|p| f64::from(p.get_pixel(x, y)[ch])).sum();
            let size: f64 = parts
                .iter()
                .map(|p| f64::from(p.get_pixel(x, y)[ch]).abs())
                .sum();
            let bound = 8.0 * f64::from(f32::EPSILON) * size.max(f64::from(c[ch]).abs())
                + INTERPOLATION_ROUNDING;
            let excess = (sum - f64::from(c[ch])).abs() / bound;
            if excess > worst.0 {
                worst = (excess, (x, y), sum, f64::from(c[ch]));
            }
        }
    }
    worst
}

fn assert_terms_add_up(name: &str, scene: &Scene) {
    let (excess, at, sum, composite) = worst_sum_error(scene);
    assert!(
        excess <= 1.0,
        "{name}: the terms' sum {sum} differs from the composite {composite} by {excess:.1}× its \
         f32 bound at {at:?}"
    );
}

/// A `n`×`n` checker whose dark cells have alpha `dark_alpha`.
fn checker(n: u32, dark_alpha: u8) -> TextureMap {
    let texels = (0..n * n)
        .map(|i| {
            if (i % n + i / n).is_multiple_of(2) {
                [230, 60, 30, 255]
            } else {
                [40, 200, 90, dark_alpha]
            }
        })
        .collect();
    TextureMap::new(
        Arc::new(TextureImage::new(n, n, texels, ColorSpace::Srgb)),
        "checker",
    )
}

/// The probe plane under a directional, a point and a spot light, with specular, ambient and
/// emission.
fn three_lights(mode: ShadingMode) -> Scene {
    let lights = vec![
        Light::directional(DVec3::new(0.3, -1.0, 0.2)),
        point(
            DVec3::new(-1.0, 2.0, 0.5),
            DVec3::new(1.0, 0.8, 0.6),
            [1.0, 0.1, 0.05],
        ),
        Light::spot(DVec3::new(1.0, 3.0, -0.5), DVec3::NEG_Y, 30.0).inner_cone(22.0),
    ];
    let mut m = material(0.4, 0.6, 0.5, 12.0);
    m.ke = DVec3::new(0.05, 0.0, 0.1);
    let mut scene = plane_scene(lights, m, SpecularForm::Phong, mode);
    // Segments so that Gouraud and flat vary across the plane.
    scene.objects[0].mesh = MeshSource::Builtin {
        shape: BuiltinMesh::Plane,
        segments: 8,
    };
    scene.objects[0].transform.scale = DVec3::splat(4.0);
    scene.ambient = Ambient {
        color: DVec3::ONE,
        intensity: 0.2,
    };
    scene
}

/// [`three_lights`] with a checker on k_a, k_d, k_s and k_e.
fn textured(mode: ShadingMode) -> Scene {
    let mut scene = three_lights(mode);
    scene.textures = vec![checker(8, 255)];
    let maps = &mut scene.materials[0].1.maps;
    (maps.ka, maps.kd, maps.ks, maps.ke) = (Some(0), Some(0), Some(0), Some(0));
    scene
}

/// [`textured`] whose k_d map's dark cells have alpha 0, masked at 0.5: half the plane is not
/// drawn in any term (the specular term zeroes k_d but keeps its map's alpha).
fn masked(mode: ShadingMode) -> Scene {
    let mut scene = textured(mode);
    scene.textures = vec![checker(8, 0)];
    scene.materials[0].1.alpha_mode = AlphaMode::Mask { cutoff: 0.5 };
    scene
}

#[test]
fn the_terms_add_up_to_the_composite_without_tone_map() {
    assert_terms_add_up("demo", &shipped("demo", 160, 120));
    assert_terms_add_up("demo-shadows", &shipped("demo-shadows", 160, 120));
    for mode in ShadingMode::ALL {
        assert_terms_add_up(&format!("three lights {mode:?}"), &three_lights(mode));
        assert_terms_add_up(&format!("textured {mode:?}"), &textured(mode));
        assert_terms_add_up(&format!("masked {mode:?}"), &masked(mode));
    }
    let mut shadowed = three_lights(ShadingMode::Phong);
    shadowed.objects.push(cube_above());
    for l in &mut shadowed.lights {
        l.shadows = true;
    }
    assert_terms_add_up("three shadowed lights", &shadowed);
}

#[test]
fn a_masked_material_drops_the_same_pixels_in_every_term() {
    for mode in ShadingMode::ALL {
        let scene = masked(mode);
        let terms = Term::of_scene(&scene);
        let images = terms_of(&scene, &terms);
        // The composite's background where the mask drops the plane: alpha 1, RGB the scene's
        // background (black), and so in every term.
        let dropped: Vec<(u32, u32)> = images[0]
            .enumerate_pixels()
            .filter(|(_, _, p)| p[0] == 0.0 && p[1] == 0.0 && p[2] == 0.0)
            .map(|(x, y, _)| (x, y))
            .collect();
        let n = (scene.image.width * scene.image.height) as usize;
        assert!(
            dropped.len() > n / 4 && dropped.len() < 3 * n / 4,
            "{mode:?}: {} of {n} pixels dropped",
            dropped.len()
        );
        for (term, image) in terms.iter().zip(&images).skip(1) {
            let drawn = dropped
                .iter()
                .filter(|&&(x, y)| image.get_pixel(x, y).0[..3] != [0.0; 3])
                .count();
            assert_eq!(drawn, 0, "{mode:?}: {term} draws {drawn} masked pixels");
        }
    }
}

#[test]
fn a_lights_diffuse_term_is_that_light_alone_without_specular() {
    let mut scene = shipped("demo", 160, 120);
    for (_, m) in &mut scene.materials {
        m.ks = DVec3::ZERO;
    }
    for i in 0..scene.lights.len() {
        let mut alone = scene.clone();
        alone.lights = vec![scene.lights[i]];
        alone.ambient.intensity = 0.0;
        alone.image.tone_map = ToneMap::None;
        alone.image.background = DVec3::ZERO;
        let gpu = gpu();
        let expected = shade::gpu::render_image_f32(&gpu.device, &gpu.queue, &alone).unwrap();
        let diffuse = terms_of(&scene, &[Term::Diffuse(i)]).remove(0);
        assert!(
            diffuse.pixels().any(|p| p[1] > 0.05),
            "light {i} lights nothing"
        );
        let differ = expected
            .pixels()
            .zip(diffuse.pixels())
            .filter(|(a, b)| a.0[..3] != b.0[..3])
            .count();
        assert_eq!(
            differ,
            0,
            "diffuse of light {}: {differ} pixels differ",
            i + 1
        );
    }
}

/// A cube of half-size 0.3 at height 1.5 above the probe plane's centre.
fn cube_above() -> Object {
    Object {
        mesh: MeshSource::Builtin {
            shape: BuiltinMesh::Cube,
            segments: 1,
        },
        material: 0,
        transform: Transform {
            translate: DVec3::new(0.0, 1.5, 0.0),
            scale: DVec3::splat(0.3),
            ..Transform::default()
        },
        shading: Some(ShadingMode::Phong),
    }
}

/// The probe plane (one quad) under a directional light along (1, −1, 0) that casts the
/// shadow of [`cube_above`] onto (1.5, 0, 0), pixel (67, 36); (−1.5, 0, 0), pixel (29, 36),
/// is in the light.
fn shadow_probe(mode: ShadingMode) -> Scene {
    let light = Light::directional(DVec3::new(1.0, -1.0, 0.0)).shadowed(true);
    let mut scene = plane_scene(
        vec![light],
        material(0.2, 0.8, 0.0, 1.0),
        SpecularForm::Phong,
        mode,
    );
    scene.objects.push(cube_above());
    scene
}

#[test]
fn visibility_is_zero_in_a_known_shadow_and_one_in_the_light() {
    let (shadow, light) = ((67, 36), (29, 36));
    let scene = shadow_probe(ShadingMode::Phong);
    assert!(Term::of_scene(&scene).contains(&Term::Shadow(0)));
    let images = terms_of(&scene, &[Term::Shadow(0), Term::Diffuse(0)]);
    let v = &images[0];
    assert_eq!(v.get_pixel(shadow.0, shadow.1)[0], 0.0, "in the shadow");
    assert_eq!(v.get_pixel(light.0, light.1)[0], 1.0, "in the light");
    // V is a grey value, and the diffuse term is dark exactly where V is 0.
    let p = v.get_pixel(shadow.0, shadow.1).0;
    assert!(p[0] == p[1] && p[1] == p[2]);
    assert_eq!(images[1].get_pixel(shadow.0, shadow.1)[0], 0.0);
    assert!(images[1].get_pixel(light.0, light.1)[0] > 0.1);
    // Flat (at the plane's centroid) and Gouraud (at its four corners) evaluate V where they
    // evaluate the model: all in the light.
    for mode in [ShadingMode::Flat, ShadingMode::Gouraud] {
        let v = terms_of(&shadow_probe(mode), &[Term::Shadow(0)]).remove(0);
        assert_eq!(v.get_pixel(shadow.0, shadow.1)[0], 1.0, "{mode:?}");
    }
    // A light without shadows: 1 on every surface.
    let mut unshadowed = scene.clone();
    unshadowed.lights[0].shadows = false;
    let v = terms_of(&unshadowed, &[Term::Shadow(0)]).remove(0);
    assert_eq!(v.get_pixel(shadow.0, shadow.1)[0], 1.0);
}

#[test]
fn a_term_naming_a_missing_light_is_a_typed_error() {
    let scene = Scene::demo();
    let gpu = gpu();
    for term in [Term::Diffuse(2), Term::Specular(7), Term::Shadow(2)] {
        let Err(e) = render_terms(&gpu.device, &gpu.queue, &scene, &[Term::Ambient, term]) else {
            panic!("{term} of a scene with 2 lights rendered");
        };
        assert!(
            matches!(&e, RenderError::Scene(SceneError::Value { key, .. }) if key == "lights"),
            "{e:?}"
        );
        let text = e.to_string();
        assert!(
            text.contains(&term.file_stem()) && text.contains("2 lights"),
            "{text}"
        );
    }
}

#[test]
fn render_terms_writes_every_term_of_the_scene() {
    let dir = temp_dir("terms");
    let scene = dir.join("demo.toml");
    let text = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/demo-shadows.toml"),
    )
    .unwrap()
    .replace("width = 640", "width = 80")
    .replace("height = 480", "height = 60");
    std::fs::write(&scene, text).unwrap();
    let out = dir.join("terms");
    let plain = dir.join("plain.png");
    let run = |args: &[&std::ffi::OsStr]| {
        let o = shade().arg("render").args(args).output().unwrap();
        assert!(o.status.success(), "{}", output_text(&o));
        output_text(&o)
    };
    run(&[scene.as_os_str(), "-o".as_ref(), plain.as_os_str()]);
    let said = run(&[scene.as_os_str(), "--terms".as_ref(), out.as_os_str()]);
    let parsed = Scene::load(&scene).unwrap();
    let mut names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let mut expected: Vec<String> = Term::of_scene(&parsed)
        .iter()
        .map(|t| format!("{}.png", t.file_stem()))
        .collect();
    expected.sort();
    assert_eq!(names, expected);
    assert!(names.contains(&"shadow_2.png".to_owned()));
    for name in &names {
        assert!(said.contains(name.as_str()), "{name} not named: {said}");
    }
    assert_eq!(
        std::fs::read(out.join("composite.png")).unwrap(),
        std::fs::read(&plain).unwrap(),
        "composite.png differs from shade render's image"
    );
    // EXR: the raw linear values of the terms, as render_terms gives them.
    let exr = dir.join("exr");
    run(&[
        scene.as_os_str(),
        "--terms".as_ref(),
        exr.as_os_str(),
        "--format".as_ref(),
        "exr".as_ref(),
        "--term".as_ref(),
        "specular_1".as_ref(),
    ]);
    let written = image::open(exr.join("specular_1.exr"))
        .unwrap()
        .to_rgba32f();
    let expected = terms_of(&parsed, &[Term::Specular(0)]).remove(0);
    assert!(written.pixels().any(|p| p[0] > 0.0));
    assert_eq!(written.as_raw(), expected.as_raw(), "specular_1.exr");
    assert_eq!(std::fs::read_dir(&exr).unwrap().count(), 1);
    // A bad term list leaves nothing behind.
    let bad = dir.join("bad");
    let o = shade()
        .arg("render")
        .arg(&scene)
        .arg("--terms")
        .arg(&bad)
        .arg("--term")
        .arg("diffuse_9")
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(output_text(&o).contains("diffuse_9"), "{}", output_text(&o));
    assert!(!bad.exists(), "a failed --terms made {}", bad.display());
}

/// Levels (of 255) a figure pixel may differ by: GL and Vulkan differ by about one.
const FIGURE_LEVELS: u8 = 2;

/// Figure pixels that may differ by more (edges that GL and Vulkan rasterise apart): a
/// thousandth of the figure's 307 200.
const FIGURE_EDGE_PIXELS: usize = 307;

/// The README's figure is what the terms of the demo render now: every channel of every pixel
/// within [`FIGURE_LEVELS`] of docs/terms.png, but for [`FIGURE_EDGE_PIXELS`] pixels (edges
/// that Vulkan and GL rasterise apart). `TERMS_FIGURE_UPDATE=1` writes it anew.
#[test]
fn the_readme_figure_shows_the_demo_as_its_terms() {
    let (scene, terms) = figure::scene();
    let images = terms_of(&scene, &terms);
    let now = figure::compose(&terms, &images, &render(&scene));
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/terms.png");
    if std::env::var_os("TERMS_FIGURE_UPDATE").is_some_and(|v| v == "1") {
        shade::output::write_png(&now, &path).unwrap();
        eprintln!("wrote {}", path.display());
        return;
    }
    let stored = image::open(&path)
        .unwrap_or_else(|e| {
            panic!(
                "{}: {e} (TERMS_FIGURE_UPDATE=1 cargo test --release --test terms writes it)",
                path.display()
            )
        })
        .to_rgba8();
    assert_eq!(
        stored.dimensions(),
        now.dimensions(),
        "docs/terms.png is stale"
    );
    let mut off = 0;
    let mut worst = 0u8;
    for (a, b) in stored.pixels().zip(now.pixels()) {
        let d = (0..3).map(|c| a[c].abs_diff(b[c])).max().unwrap_or(0);
        worst = worst.max(d);
        if d > FIGURE_LEVELS {
            off += 1;
        }
    }
    eprintln!("figure: {off} pixels over {FIGURE_LEVELS} levels, worst {worst}");
    assert!(
        off <= FIGURE_EDGE_PIXELS,
        "docs/terms.png is stale: {off} pixels differ by more than {FIGURE_LEVELS} levels \
         (worst {worst}); TERMS_FIGURE_UPDATE=1 cargo test --release --test terms writes it"
    );
}

/// The features of every variant that draws `term` of `scene`, and their sources.
fn term_variants(
    scene: &Scene,
    term: Term,
) -> Vec<(std::collections::BTreeSet<&'static str>, String)> {
    use shade::gpu::low_level::scene_variants;
    use shade::gpu::{term_scene, Program};
    let program = match term {
        Term::Shadow(_) => Program::Visibility,
        _ => Program::Lit,
    };
    let derived = term_scene(scene, term).unwrap();
    scene_variants(&derived, &program)
        .unwrap()
        .into_iter()
        .map(|(key, source)| {
            eprintln!("{term}: {key}");
            (key.features(), source)
        })
        .collect()
}

#[test]
fn a_terms_shaders_hold_that_term_only() {
    let mut scene = shipped("demo-shadows", 80, 60);
    let cube = scene.objects[0].material;
    scene.materials[cube].1.ke = DVec3::splat(0.1);
    let every = [
        "ambient",
        "emissive",
        "diffuse",
        "specular",
        "shadows",
        "term_visibility",
        "tone_clamp",
        "tone_reinhard",
        "directional",
        "point",
        "spot",
    ];
    // Each variant holds no feature of the list but `on` (an object may lack one of them: the
    // emission of a material without k_e), and some variant holds each of `on`.
    let expect = |term: Term, on: &[&str]| {
        let variants = term_variants(&scene, term);
        for (features, source) in &variants {
            for f in every {
                assert!(
                    !features.contains(f) || on.contains(&f),
                    "{term}: feature {f} in {features:?}"
                );
            }
            // The code itself: functions of a left-out part are not in the source.
            for (f, code) in [
                ("specular", "fn specular_term"),
                ("point", "fn positional_contribution"),
                ("directional", "fn directional_contribution"),
                ("diffuse", "var term = obj.kd.rgb * n_dot_l;"),
                ("ambient", "color = frame.ambient.rgb * obj.ka.rgb;"),
                ("emissive", "color = color + obj.ke.rgb;"),
            ] {
                let kept = features.contains(f) || (f == "point" && features.contains("spot"));
                assert_eq!(source.contains(code), kept, "{term}: `{code}`");
            }
        }
        for f in on {
            assert!(
                variants.iter().any(|(features, _)| features.contains(f)),
                "{term}: no variant has {f}"
            );
        }
    };
    // The point light is light 1, the spot light 2.
    let all = [
        "ambient",
        "emissive",
        "diffuse",
        "specular",
        "shadows",
        "tone_clamp",
        "point",
        "spot",
    ];
    expect(Term::Composite, &all);
    expect(Term::Ambient, &["ambient"]);
    expect(Term::Emission, &["emissive"]);
    expect(Term::Diffuse(0), &["diffuse", "shadows", "point"]);
    expect(Term::Specular(1), &["specular", "shadows", "spot"]);
    expect(Term::Shadow(1), &["shadows", "term_visibility", "spot"]);
}
