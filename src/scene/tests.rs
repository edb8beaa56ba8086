//! The scene's own vocabulary and bookkeeping: names as scene files write them, the mode and
//! material an object is drawn with, the indices `add_material` and `add_texture` return, and
//! `load` returning what the file says.

use std::sync::Arc;

use super::*;
use crate::texture::{ColorSpace, TextureImage, TextureMap};

#[test]
fn names_are_the_scene_file_words_and_parse_back() {
    let modes: Vec<&str> = ShadingMode::ALL.iter().map(|m| m.name()).collect();
    assert_eq!(modes, ["flat", "gouraud", "phong"]);
    for m in ShadingMode::ALL {
        assert_eq!(ShadingMode::from_name(m.name()), Some(m));
    }
    assert_eq!(ShadingMode::from_name("smooth"), None);
    let forms: Vec<&str> = SpecularForm::ALL.iter().map(|f| f.name()).collect();
    assert_eq!(forms, ["phong", "blinn-phong"]);
    for f in SpecularForm::ALL {
        assert_eq!(SpecularForm::from_name(f.name()), Some(f));
    }
    assert_eq!(SpecularForm::from_name("blinn"), None);
    assert_eq!(
        [ToneMap::Clamp, ToneMap::Reinhard, ToneMap::None].map(ToneMap::name),
        ["clamp", "reinhard", "none"]
    );
    assert_eq!(
        [Interpolation::Perspective, Interpolation::Screen].map(Interpolation::name),
        ["perspective", "screen"]
    );
}

#[test]
fn objects_take_their_own_mode_and_their_material() {
    let mut scene = Scene::default();
    scene.shading.mode = ShadingMode::Gouraud;
    let red = Material {
        kd: DVec3::new(0.9, 0.1, 0.1),
        ..Material::default()
    };
    let blue = Material {
        kd: DVec3::new(0.1, 0.1, 0.9),
        ..Material::default()
    };
    // Index 0 is the default material; the next ones count up.
    assert_eq!(scene.add_material("red", red), 1);
    assert_eq!(scene.add_material("blue", blue), 2);
    let mut object = Object::new(MeshSource::cube()).material(2);
    assert_eq!(scene.mode_of(&object), ShadingMode::Gouraud);
    object.shading = Some(ShadingMode::Flat);
    assert_eq!(scene.mode_of(&object), ShadingMode::Flat);
    assert_eq!(scene.material_of(&object).kd, blue.kd);
    assert_eq!(scene.material_of(&object.clone().material(1)).kd, red.kd);

    let white = Arc::new(TextureImage::solid([255; 4], ColorSpace::Srgb));
    assert_eq!(scene.add_texture(TextureMap::new(white.clone(), "a")), 0);
    assert_eq!(scene.add_texture(TextureMap::new(white.clone(), "b")), 1);
    assert_eq!(scene.add_texture(TextureMap::new(white, "c")), 2);
    assert_eq!(scene.textures[1].source, "b");
}

#[test]
fn load_reads_the_file_and_load_within_confines_it() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("s.toml");
    std::fs::write(
        &path,
        "[image]\nwidth = 123\nheight = 45\n[[object]]\nmesh = \"cube\"\n",
    )
    .unwrap();
    let scene = Scene::load(&path).unwrap();
    assert_eq!((scene.image.width, scene.image.height), (123, 45));
    assert_eq!(scene.objects.len(), 1);
    let within = Scene::load_within(&path, Some(dir.path())).unwrap();
    assert_eq!(within.image.width, 123);
    let elsewhere = tempfile::tempdir().unwrap();
    assert!(matches!(
        Scene::load_within(&path, Some(elsewhere.path())),
        Err(SceneError::OutsideRoot { .. })
    ));
    assert!(matches!(
        Scene::load(&dir.path().join("missing.toml")),
        Err(SceneError::Io { .. })
    ));
}

#[test]
fn builders_set_what_they_name() {
    let eye = DVec3::new(1.0, 2.0, 3.0);
    let at = DVec3::new(0.0, 0.5, 0.0);
    let scene = Scene::new()
        .size(320, 200)
        .ambient(0.25)
        .looking_at(eye, at)
        .shading_mode(ShadingMode::Flat)
        .light(Light::point(DVec3::X))
        .object(Object::new(MeshSource::sphere(12)));
    assert_eq!((scene.image.width, scene.image.height), (320, 200));
    assert_eq!(scene.ambient.radiance(), DVec3::splat(0.25));
    assert_eq!((scene.camera.eye, scene.camera.target), (eye, at));
    assert_eq!(scene.shading.mode, ShadingMode::Flat);
    assert_eq!(scene.lights.len(), 1);
    assert_eq!(scene.objects.len(), 1);
    let camera = Camera::new(eye, at).fov(55.0);
    assert_eq!(
        (camera.eye, camera.target, camera.fov_y_deg),
        (eye, at, 55.0)
    );
    assert_eq!(scene.camera(camera).camera.fov_y_deg, 55.0);

    let spot = Light::spot(DVec3::Y, -DVec3::Y, 30.0)
        .inner_cone(20.0)
        .color(DVec3::new(1.0, 0.5, 0.0))
        .intensity(2.0)
        .attenuated(1.0, 0.5, 0.25)
        .shadowed(true);
    assert!(spot.casts_shadows());
    assert!(!spot.shadowed(false).casts_shadows());
    assert!(Light::point(DVec3::ZERO).shadowed(true).casts_shadows());
    assert!(Light::directional(-DVec3::Y).shadowed(true).casts_shadows());
    assert!(!Light::directional(-DVec3::Y).casts_shadows());
    let Light {
        color,
        intensity,
        shadows: true,
        kind:
            LightKind::Spot {
                position,
                direction,
                cone_deg,
                inner_cone_deg,
                attenuation,
            },
    } = spot
    else {
        panic!("a spot")
    };
    assert_eq!((position, direction), (DVec3::Y, -DVec3::Y));
    assert_eq!((cone_deg, inner_cone_deg), (30.0, 20.0));
    assert_eq!((color, intensity), (DVec3::new(1.0, 0.5, 0.0), 2.0));
    assert_eq!(
        (
            attenuation.constant,
            attenuation.linear,
            attenuation.quadratic
        ),
        (1.0, 0.5, 0.25)
    );
    assert_eq!(
        Light::directional(-DVec3::Y).radiance(),
        DVec3::ONE,
        "white, intensity 1"
    );

    let m = Material::of_color(DVec3::splat(0.5))
        .ambient(DVec3::splat(0.1))
        .diffuse(DVec3::splat(0.2))
        .specular(DVec3::splat(0.3))
        .shininess(7.0)
        .ka_map(1)
        .kd_map(2)
        .ks_map(3);
    assert_eq!(
        (m.ka, m.kd, m.ks, m.n),
        (DVec3::splat(0.1), DVec3::splat(0.2), DVec3::splat(0.3), 7.0)
    );
    assert_eq!(m.maps.slots(), [Some(1), Some(2), Some(3), None, None]);
    let matte = Material::matte(DVec3::splat(0.4));
    assert_eq!(
        (matte.ka, matte.kd, matte.ks),
        (DVec3::splat(0.4), DVec3::splat(0.4), DVec3::ZERO)
    );
    let c = Material::of_color(DVec3::splat(0.6));
    assert_eq!((c.ka, c.kd), (DVec3::splat(0.6), DVec3::splat(0.6)));

    let o = Object::new(MeshSource::torus(9))
        .material(4)
        .translate(DVec3::X)
        .rotate_deg(DVec3::new(0.0, 90.0, 0.0))
        .scale(2.0)
        .shading(ShadingMode::Phong);
    assert_eq!(
        o.mesh,
        MeshSource::Builtin {
            shape: BuiltinMesh::Torus,
            segments: 9
        }
    );
    assert_eq!((o.material, o.shading), (4, Some(ShadingMode::Phong)));
    assert_eq!(o.transform.translate, DVec3::X);
    assert_eq!(o.transform.rotate_deg, DVec3::new(0.0, 90.0, 0.0));
    assert_eq!(o.transform.scale, DVec3::splat(2.0));
    assert_eq!(
        o.scale_xyz(DVec3::new(1.0, 2.0, 3.0)).transform.scale,
        DVec3::new(1.0, 2.0, 3.0)
    );
    for (source, shape, segments) in [
        (MeshSource::cube(), BuiltinMesh::Cube, 1),
        (MeshSource::sphere(7), BuiltinMesh::Sphere, 7),
        (MeshSource::plane(), BuiltinMesh::Plane, 1),
    ] {
        assert_eq!(source, MeshSource::Builtin { shape, segments });
    }
    assert!(
        matches!(MeshSource::file("a.obj"), MeshSource::File(p) if p == std::path::Path::new("a.obj"))
    );
}
