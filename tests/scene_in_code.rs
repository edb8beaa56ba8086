//! The README's scene built in code renders exactly as the same scene written in TOML, and the
//! README's block is what this test runs (read from the README, so the two cannot drift).

mod common;

use shade::glam::DVec3;
use shade::scene::{Light, LightKind, Material, MeshSource, Object, Scene};

const README: &str = include_str!("../README.md");

/// The README's "A scene in code" block, built the way it is written there.
#[rustfmt::skip]
#[allow(clippy::let_and_return)] // the README block, as written
fn from_code() -> Scene {
    let mut scene = Scene::new().size(320, 240).ambient(0.1).looking_at(DVec3::new(0.0, 2.0, 6.0), DVec3::ZERO);
    let red = scene.add_material("red", Material::of_color(DVec3::new(0.8, 0.1, 0.1)).shininess(40.0));
    let scene = scene
        .light(Light::point(DVec3::new(3.0, 4.0, 5.0)).intensity(0.8).attenuated(1.0, 0.05, 0.0))
        .light(Light::spot(DVec3::new(0.0, 5.0, 0.0), -DVec3::Y, 25.0).inner_cone(20.0).color(DVec3::new(0.2, 1.0, 0.2)))
        .object(Object::new(MeshSource::sphere(48)).material(red))
        .object(Object::new(MeshSource::cube()).translate(DVec3::new(2.0, 0.0, 0.0)).scale(0.5));
    scene
}

const TOML: &str = r#"
[image]
width = 320
height = 240
[camera]
eye = [0, 2, 6]
[ambient]
intensity = 0.1
[[light]]
kind = "point"
position = [3, 4, 5]
intensity = 0.8
attenuation = [1, 0.05, 0]
[[light]]
kind = "spot"
position = [0, 5, 0]
direction = [0, -1, 0]
cone_deg = 25
inner_cone_deg = 20
color = [0.2, 1, 0.2]
[material.red]
ka = [0.8, 0.1, 0.1]
kd = [0.8, 0.1, 0.1]
n = 40
[[object]]
mesh = "sphere"
segments = 48
material = "red"
[[object]]
mesh = "cube"
translate = [2, 0, 0]
scale = 0.5
"#;

/// The code lines of the README block that follows "### A scene in code".
fn readme_block() -> Vec<String> {
    let section = &README[README
        .find("### A scene in code")
        .expect("the README's section")..];
    let start = section.find("```rust").expect("a rust block") + "```rust".len();
    let end = start + section[start..].find("```").expect("the block's end");
    section[start..end]
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .map(str::to_owned)
        .collect()
}

#[test]
fn the_readme_block_is_the_code_here_and_at_most_25_lines() {
    let here = include_str!("scene_in_code.rs");
    let body = &here[here.find("fn from_code() -> Scene {").unwrap()..];
    let body = &body[..body.find("\n}\n").unwrap()];
    let block = readme_block();
    assert!(block.len() <= 25, "{} lines", block.len());
    for line in &block {
        if line.starts_with("use ") {
            continue;
        }
        assert!(
            body.contains(line.as_str()),
            "README line not in the test: {line}"
        );
    }
}

#[test]
fn the_scene_in_code_renders_as_its_toml() {
    let code = from_code();
    code.validate().unwrap();
    let file = shade::scene::parse_scene(TOML, std::path::Path::new("two-lights.toml")).unwrap();
    assert_eq!(code.lights, file.lights);
    assert_eq!(code.objects, file.objects);
    assert_eq!(common::render(&code), common::render(&file));
}

#[test]
fn a_bad_value_in_code_is_named_with_its_range() {
    let mut scene = from_code();
    if let LightKind::Spot { inner_cone_deg, .. } = &mut scene.lights[1].kind {
        *inner_cone_deg = 30.0;
    }
    let gpu = common::gpu();
    let err = shade::render_image(&gpu.device, &gpu.queue, &scene).unwrap_err();
    assert_eq!(
        err.to_string(),
        "`light[1].inner_cone_deg`: must be <= cone_deg (25), got 30"
    );
    let mut scene = from_code();
    scene.camera.target = scene.camera.eye;
    let err = shade::render_image(&gpu.device, &gpu.queue, &scene).unwrap_err();
    assert!(matches!(err, shade::RenderError::Scene(_)), "{err}");
}
