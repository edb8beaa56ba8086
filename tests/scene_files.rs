//! Scene files: every key read with its meaning, and every malformed file rejected with an error
//! that names the file, the line and the key (never a panic).

use std::path::Path;

use glam::DVec3;
use shade::scene::{
    parse_scene, BuiltinMesh, Encoding, LightKind, MeshSource, ShadingMode, SpecularForm,
};
use shade::{Scene, SceneError};

fn parse(text: &str) -> Result<Scene, SceneError> {
    parse_scene(text, Path::new("test.toml"))
}

/// Asserts that `text` is rejected at `line` with `key` and a message containing `needle`.
fn rejects(text: &str, line: usize, key: &str, needle: &str) {
    let err = parse(text).expect_err("accepted a bad scene");
    let shown = err.to_string();
    assert!(shown.starts_with("test.toml:"), "no file name: {shown}");
    assert!(shown.contains(needle), "`{needle}` not in: {shown}");
    match err {
        SceneError::Invalid {
            line: l, key: k, ..
        } => {
            assert_eq!(l, line, "line of: {shown}");
            assert_eq!(k, key, "key of: {shown}");
        }
        SceneError::Syntax { line: l, .. } => {
            assert_eq!(l, line, "line of: {shown}");
            assert_eq!(key, "", "syntax errors have no key: {shown}");
        }
        other => panic!("unexpected error: {other}"),
    }
}

#[test]
fn every_key_is_read() {
    let s = parse(
        r#"
[image]
width = 320
height = 200
background = [0.1, 0.2, 0.3]
encoding = "linear"
tone_map = "reinhard"

[camera]
eye = [1.0, 2.0, 3.0]
target = [0.0, 1.0, 0.0]
up = [0.0, 0.0, 1.0]
fov_y_deg = 50.0
near = 0.5
far = 50

[shading]
mode = "gouraud"
specular = "blinn-phong"
normals = "angle"
interpolation = "screen"

[ambient]
color = [1.0, 0.5, 0.5]
intensity = 0.2

[[light]]
kind = "point"
position = [1, 2, 3]
color = [1.0, 0.9, 0.8]
intensity = 2.0
attenuation = [1.0, 0.5, 0.25]

[[light]]
kind = "spot"
position = [0, 5, 0]
direction = [0, -2, 0]
cone_deg = 30
inner_cone_deg = 20
color = [0.1, 1.0, 0.4]

[[light]]
kind = "directional"
direction = [0, 0, -1]
intensity = 0.5

[material.red]
ka = 0.1
kd = [0.9, 0.1, 0.1]
ks = 1
n = 120

[[object]]
mesh = "torus"
material = "red"
segments = 12
translate = [1, 2, 3]
rotate_deg = [0, 90, 0]
scale = [1, 2, 3]
shading = "flat"

[[object]]
mesh = "cube"
scale = 2
"#,
    )
    .unwrap();
    assert_eq!((s.image.width, s.image.height), (320, 200));
    assert_eq!(s.image.background, DVec3::new(0.1, 0.2, 0.3));
    assert_eq!(s.image.encoding, Encoding::Linear);
    assert_eq!(s.image.tone_map, shade::scene::ToneMap::Reinhard);
    assert_eq!(s.shading.interpolation, shade::scene::Interpolation::Screen);
    assert_eq!(s.camera.eye, DVec3::new(1.0, 2.0, 3.0));
    assert_eq!(s.camera.up, DVec3::Z);
    assert_eq!(
        (s.camera.fov_y_deg, s.camera.near, s.camera.far),
        (50.0, 0.5, 50.0)
    );
    assert_eq!(s.shading.mode, ShadingMode::Gouraud);
    assert_eq!(s.shading.specular, SpecularForm::BlinnPhong);
    assert_eq!(s.ambient.radiance(), DVec3::new(0.2, 0.1, 0.1));
    assert_eq!(s.lights.len(), 3);
    assert_eq!(s.lights[0].radiance(), DVec3::new(2.0, 1.8, 1.6));
    assert_eq!(s.lights[0].attenuation().to_array(), [1.0, 0.5, 0.25]);
    match s.lights[1].kind {
        LightKind::Spot {
            direction,
            cone_deg,
            inner_cone_deg,
            ..
        } => {
            assert_eq!(direction, -DVec3::Y, "directions are normalised");
            assert_eq!((cone_deg, inner_cone_deg), (30.0, 20.0));
        }
        ref l => panic!("{l:?}"),
    }
    assert!(matches!(s.lights[2].kind, LightKind::Directional { .. }));
    assert_eq!(s.lights[2].intensity, 0.5);
    let red = s.material_of(&s.objects[0]);
    assert_eq!(red.kd, DVec3::new(0.9, 0.1, 0.1));
    assert_eq!((red.ks, red.n), (DVec3::ONE, 120.0));
    assert_eq!(
        s.objects[0].mesh,
        MeshSource::Builtin {
            shape: BuiltinMesh::Torus,
            segments: 12
        }
    );
    assert_eq!(s.objects[0].transform.scale, DVec3::new(1.0, 2.0, 3.0));
    assert_eq!(s.mode_of(&s.objects[0]), ShadingMode::Flat);
    assert_eq!(s.mode_of(&s.objects[1]), ShadingMode::Gouraud);
    assert_eq!(s.objects[1].transform.scale, DVec3::splat(2.0));
    assert_eq!(
        s.material_of(&s.objects[1]),
        &shade::scene::Material::default()
    );
}

#[test]
fn defaults_of_an_almost_empty_file() {
    let s = parse("[[object]]\nmesh = \"sphere\"\n").unwrap();
    assert_eq!((s.image.width, s.image.height), (640, 480));
    assert_eq!(s.image.encoding, Encoding::Srgb);
    assert_eq!(s.shading.mode, ShadingMode::Phong);
    assert_eq!(s.ambient.radiance(), DVec3::ZERO);
    assert!(s.lights.is_empty());
    assert_eq!(
        s.objects[0].mesh,
        MeshSource::Builtin {
            shape: BuiltinMesh::Sphere,
            segments: 32
        }
    );
    // A spot without inner cone has a hard edge; a point light has no attenuation.
    let s = parse("[[light]]\nkind = \"spot\"\nposition = [0,1,0]\ndirection = [0,-1,0]\ncone_deg = 12\n[[light]]\nkind = \"point\"\nposition = [0,1,0]\n").unwrap();
    assert!(matches!(
        s.lights[0].kind,
        LightKind::Spot {
            cone_deg: 12.0,
            inner_cone_deg: 12.0,
            ..
        }
    ));
    assert!(s.lights[1].attenuation().is_none());
}

#[test]
fn unknown_keys_are_named() {
    rejects(
        "[camera]\neye = [0,0,5]\nfov = 40\n",
        3,
        "camera.fov",
        "unknown field `fov`",
    );
    rejects(
        "[[light]]\nkind = \"point\"\nposition = [0,1,0]\ncolour = [1,1,1]\n",
        4,
        "light[0].colour",
        "unknown field `colour`",
    );
    rejects(
        "[imagee]\nwidth = 3\n",
        1,
        "imagee",
        "unknown field `imagee`",
    );
}

#[test]
fn syntax_errors_give_line_and_column() {
    rejects(
        "[image]\nwidth = 640\nheight = = 3\n",
        3,
        "",
        "TOML syntax error",
    );
    rejects("[camera\neye = [0,0,1]\n", 1, "", "TOML syntax error");
}

#[test]
fn wrong_types_are_named() {
    rejects(
        "[image]\nwidth = \"wide\"\n",
        2,
        "image.width",
        "invalid type",
    );
    rejects(
        "[material.m]\nkd = [1, 0]\n",
        2,
        "material.m.kd",
        "invalid length",
    );
    rejects(
        "[shading]\nmode = \"smooth\"\n",
        2,
        "shading.mode",
        "unknown variant `smooth`",
    );
    rejects(
        "[[light]]\nkind = \"area\"\n",
        2,
        "light[0].kind",
        "unknown variant `area`",
    );
}

#[test]
fn out_of_range_values_state_the_rule() {
    rejects("[image]\nwidth = 0\n", 2, "image.width", "1..=65536");
    rejects("[image]\nheight = 100000\n", 2, "image.height", "1..=65536");
    rejects("[material.m]\nkd = 1.5\n", 2, "material.m.kd", "0..1");
    rejects(
        "[material.m]\nks = [0.5, -0.1, 0.5]\n",
        2,
        "material.m.ks",
        "0..1",
    );
    rejects("[material.m]\nn = -1\n", 2, "material.m.n", ">= 0");
    rejects(
        "[camera]\nfov_y_deg = 180\n",
        2,
        "camera.fov_y_deg",
        "(0, 180)",
    );
    rejects("[camera]\nnear = 0\n", 2, "camera.near", "> 0");
    rejects(
        "[camera]\nnear = 10.0\nfar = 5.0\n",
        1,
        "camera",
        "near (10) must be less than far (5)",
    );
    rejects(
        "[camera]\neye = [0,5,0]\ntarget = [0,0,0]\n",
        1,
        "camera",
        "up must not be parallel",
    );
    rejects("[camera]\nup = [0,0,0]\n", 2, "camera.up", "non-zero");
    rejects(
        "[camera]\neye = [1,1,1]\ntarget = [1,1,1]\n",
        1,
        "camera",
        "eye and target must differ",
    );
    rejects(
        "[ambient]\nintensity = -0.1\n",
        2,
        "ambient.intensity",
        ">= 0",
    );
    rejects(
        "[[light]]\nkind = \"spot\"\nposition = [0,1,0]\ndirection = [0,-1,0]\ncone_deg = 200\n",
        5,
        "light[0].cone_deg",
        "[0, 180]",
    );
    rejects("[[light]]\nkind = \"spot\"\nposition = [0,1,0]\ndirection = [0,-1,0]\ncone_deg = 20\ninner_cone_deg = 30\n", 6, "light[0].inner_cone_deg", "<= cone_deg");
    // The inner cone may equal the cone (a hard edge).
    parse("[[light]]\nkind = \"spot\"\nposition = [0,1,0]\ndirection = [0,-1,0]\ncone_deg = 20\ninner_cone_deg = 20\n")
        .unwrap_or_else(|e| panic!("{e}"));
    // A value of the wrong type says what the key takes: a colour may be one number.
    for (text, expected) in [
        (
            "[material.m]\nka = \"red\"\n",
            "a number or an array of 3 numbers",
        ),
        ("[camera]\neye = 1\n", "an array of 3 numbers"),
    ] {
        let e = parse(text).unwrap_err().to_string();
        assert!(e.contains(expected), "{text}: {e}");
    }
    rejects(
        "[[light]]\nkind = \"directional\"\ndirection = [0,0,0]\n",
        3,
        "light[0].direction",
        "non-zero",
    );
    rejects(
        "[[light]]\nkind = \"point\"\nposition = [0,1,0]\nattenuation = [1, -1, 0]\n",
        4,
        "light[0].attenuation",
        ">= 0",
    );
    rejects(
        "[[object]]\nmesh = \"sphere\"\nsegments = 2\n",
        2,
        "object[0].mesh",
        "segments >= 3",
    );
    rejects(
        "[[object]]\nmesh = \"sphere\"\nsegments = 0\n",
        3,
        "object[0].segments",
        "1..=4096",
    );
}

#[test]
fn non_finite_numbers_are_rejected() {
    rejects("[camera]\neye = [nan, 0, 5]\n", 2, "camera.eye", "finite");
    rejects(
        "[[light]]\nkind = \"point\"\nposition = [0,1,0]\nintensity = inf\n",
        4,
        "light[0].intensity",
        "finite",
    );
}

#[test]
fn inconsistent_lights_and_objects_are_rejected() {
    rejects(
        "[[light]]\nkind = \"point\"\n",
        1,
        "light[0]",
        "missing field `position`",
    );
    rejects(
        "[[light]]\nkind = \"spot\"\nposition = [0,1,0]\n",
        1,
        "light[0]",
        "missing field `direction`",
    );
    rejects(
        "[[light]]\nkind = \"point\"\nposition = [0,1,0]\ndirection = [0,1,0]\n",
        4,
        "light[0].direction",
        "does not apply to a point light",
    );
    rejects(
        "[[light]]\nkind = \"directional\"\ndirection = [0,-1,0]\nposition = [0,1,0]\n",
        4,
        "light[0].position",
        "does not apply to a directional light",
    );
    rejects(
        "[[object]]\nmesh = \"sphere\"\n[[object]]\nmesh = \"cube\"\nmaterial = \"gold\"\n",
        5,
        "object[1].material",
        "unknown material `gold`",
    );
    rejects(
        "[[object]]\nmesh = \"teapot\"\n",
        2,
        "object[0].mesh",
        "neither a built-in mesh",
    );
    rejects(
        "[[object]]\nmesh = \"missing.obj\"\n",
        2,
        "object[0].mesh",
        "does not exist",
    );
    rejects(
        "[[object]]\nmaterial = \"default\"\n",
        1,
        "object[0]",
        "missing field `mesh`",
    );
}

#[test]
fn a_missing_file_is_an_io_error_naming_it() {
    let err = Scene::load(Path::new("/nonexistent/scene.toml")).unwrap_err();
    assert!(matches!(err, SceneError::Io { .. }));
    assert!(err.to_string().contains("/nonexistent/scene.toml"), "{err}");
}

#[test]
fn every_shipped_scene_parses() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes");
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        Scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
    }
    let demo = Scene::demo();
    assert_eq!(demo.objects.len(), 5);
    assert_eq!(demo.lights.len(), 2);
}

#[test]
fn arbitrary_garbage_never_panics() {
    // A cheap, deterministic sweep of truncations and byte flips of a valid scene.
    let base = shade::scene::DEMO_SCENE;
    for cut in (0..base.len()).step_by(7) {
        if base.is_char_boundary(cut) {
            let _ = parse(&base[..cut]);
        }
    }
    let bytes = base.as_bytes();
    for i in (0..bytes.len()).step_by(5) {
        for b in [b'[', b'"', b'=', b'-', b'9', b'\n'] {
            let mut v = bytes.to_vec();
            v[i] = b;
            if let Ok(t) = String::from_utf8(v) {
                let _ = parse(&t);
            }
        }
    }
}
