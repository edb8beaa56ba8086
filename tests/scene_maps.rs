//! How scene files read texture maps (`src/scene/material_file.rs`), without a GPU: the
//! sampler and UV-transform keys land in the texture they name, maps with the same file, sampler
//! and transform share one texture, and each bad value is an error naming the key and its range.
//! (cargo-mutants found these untested; docs/testing.md.)

use glam::DVec2;
use shade::texture::{ColorSpace, Filter, Sampler, UvTransform, Wrap};
use shade::Scene;

const SCENE: &str = r#"
[[light]]
kind = "directional"
direction = [0, -1, 0]

[material.a]
ka_map = "t.png"
kd_map = "t.png"
ks_map = "t.png"

[material.b]
kd_map = "t.png"
map_wrap = "clamp"
map_filter = "nearest"
map_mipmaps = false
map_offset = [0.25, 0.5]
map_scale = [2, 3]
map_rotation_deg = 90

[material.c]
kd_map = "t.png"
map_wrap = "mirrored-repeat"
map_scale = [MAX, -MAX]

[material.d]
kd_map = "t.png"
map_filter = "nearest"

[material.e]
kd_map = "u.png"

[material.f]
kd_map = "t.png"
map_color_space = "linear"

[material.g]
ks_map = "t.png"
map_color_space = "srgb"

[[object]]
mesh = "plane"
material = "a"
"#;

/// Loads `text` (with `MAX` replaced by 1e6) from a folder holding 4 × 4 `t.png` and `u.png`.
fn load(text: &str) -> Result<Scene, String> {
    let dir = tempfile::tempdir().unwrap();
    image::RgbaImage::from_pixel(4, 4, image::Rgba([200, 100, 50, 255]))
        .save(dir.path().join("t.png"))
        .unwrap();
    image::RgbaImage::from_pixel(4, 4, image::Rgba([10, 20, 30, 255]))
        .save(dir.path().join("u.png"))
        .unwrap();
    let path = dir.path().join("scene.toml");
    std::fs::write(&path, text.replace("MAX", "1e6")).unwrap();
    Scene::load(&path).map_err(|e| e.to_string())
}

/// The k_a, k_d and k_s slots of material `name` (none of these scenes has a k_e map).
fn maps(scene: &Scene, name: &str) -> [Option<usize>; 3] {
    let m = scene.materials.iter().find(|(n, _)| n == name).unwrap();
    let [a, d, s, e, n] = m.1.maps.slots();
    assert_eq!((e, n), (None, None));
    [a, d, s]
}

#[test]
fn map_keys_reach_the_texture_and_equal_maps_share_one() {
    let scene = load(SCENE).unwrap_or_else(|e| panic!("{e}"));
    // a's three maps are one texture; b and c differ from it in sampler and transform, d in
    // its sampler alone, e in its file alone, f in its colour space alone; g names a's.
    assert_eq!(scene.textures.len(), 6);
    assert_eq!(maps(&scene, "f"), [None, Some(5), None]);
    assert_eq!(maps(&scene, "g"), [None, None, Some(0)]);
    assert_eq!(scene.textures[0].image.color, ColorSpace::Srgb);
    assert_eq!(scene.textures[5].image.color, ColorSpace::Linear);
    // The same bytes, decoded two ways.
    assert_eq!(
        scene.textures[5].image.levels[0],
        scene.textures[0].image.levels[0]
    );
    assert_eq!(maps(&scene, "a"), [Some(0); 3]);
    assert_eq!(maps(&scene, "b"), [None, Some(1), None]);
    assert_eq!(maps(&scene, "c"), [None, Some(2), None]);
    assert_eq!(maps(&scene, "d"), [None, Some(3), None]);
    assert_eq!(maps(&scene, "e"), [None, Some(4), None]);
    assert_eq!(scene.textures[3].sampler.mag, Filter::Nearest);
    assert_eq!(scene.textures[4].transform, UvTransform::IDENTITY);
    let (a, b, c) = (&scene.textures[0], &scene.textures[1], &scene.textures[2]);
    assert_eq!(a.sampler, Sampler::default());
    assert_eq!(a.transform, UvTransform::IDENTITY);
    assert_eq!(
        b.sampler,
        Sampler::default()
            .wrap_u(Wrap::ClampToEdge)
            .wrap_v(Wrap::ClampToEdge)
            .mag(Filter::Nearest)
            .min(Filter::Nearest)
            .mip(None)
    );
    assert_eq!(b.transform.offset, DVec2::new(0.25, 0.5));
    assert_eq!(b.transform.scale, DVec2::new(2.0, 3.0));
    assert!((b.transform.rotation - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
    assert_eq!(
        (c.sampler.wrap_u, c.sampler.wrap_v),
        (Wrap::MirroredRepeat, Wrap::MirroredRepeat)
    );
    assert_eq!(c.transform.scale, DVec2::new(1e6, -1e6));
    assert_eq!(*a.image, *b.image);
}

#[test]
fn a_bad_colour_space_names_its_key_and_the_choices() {
    let e = load(&SCENE.replace("map_color_space = \"linear\"", "map_color_space = \"raw\""))
        .unwrap_err();
    assert!(
        e.contains("scene.toml")
            && e.contains("map_color_space")
            && e.contains("srgb")
            && e.contains("linear"),
        "{e}"
    );
}

#[test]
fn bad_map_transforms_name_their_key_and_range() {
    for (from, to, key, rule) in [
        (
            "map_scale = [MAX, -MAX]",
            "map_scale = [1.000001e6, 1]",
            "map_scale",
            "±1e6",
        ),
        (
            "map_scale = [MAX, -MAX]",
            "map_scale = [1, -1.000001e6]",
            "map_scale",
            "±1e6",
        ),
        (
            "map_offset = [0.25, 0.5]",
            "map_offset = [nan, 0]",
            "map_offset",
            "finite",
        ),
        (
            "map_offset = [0.25, 0.5]",
            "map_offset = [0, inf]",
            "map_offset",
            "finite",
        ),
        (
            "map_rotation_deg = 90",
            "map_rotation_deg = inf",
            "map_rotation_deg",
            "finite",
        ),
        (
            "map_rotation_deg = 90",
            "map_rotation_deg = nan",
            "map_rotation_deg",
            "finite",
        ),
    ] {
        assert!(SCENE.contains(from));
        let e = load(&SCENE.replace(from, to)).unwrap_err();
        assert!(
            e.contains("scene.toml") && e.contains(key) && e.contains(rule),
            "{to}: {e}"
        );
    }
}
