//! What imports produce: transforms, normals, primitives, materials, lights, cameras, framing.

use super::*;
use shade::scene::LightKind;

fn world_triangles(scene: &Scene) -> Vec<([DVec3; 3], [DVec3; 3])> {
    let mut out = Vec::new();
    for o in &scene.objects {
        let MeshSource::Shared(m) = &o.mesh else {
            panic!("imports make shared meshes")
        };
        let (mat, nm) = (o.transform.matrix(), o.transform.normal_matrix());
        let normals =
            m.0.normals
                .clone()
                .unwrap_or_else(|| m.0.smooth_normals(Default::default()));
        let mirror = mat.determinant() < 0.0;
        for t in m.0.triangles() {
            let mut p = t.map(|i| mat.transform_point3(m.0.positions[i as usize].as_dvec3()));
            let n = t.map(|i| (nm * normals[i as usize].as_dvec3()).normalize());
            if mirror {
                // The renderer reverses the winding of mirrored objects, as `bake` does.
                p.swap(1, 2);
            }
            out.push((p, n));
        }
    }
    out
}

/// The share of non-degenerate triangles whose winding (counter-clockwise = front) agrees with
/// their vertex normals.
fn outward_share(scene: &Scene) -> f64 {
    let (mut agree, mut total) = (0usize, 0usize);
    for (p, n) in world_triangles(scene) {
        let face = (p[1] - p[0]).cross(p[2] - p[0]);
        if face.length() < 1e-12 {
            continue;
        }
        total += 1;
        if face.dot(n[0] + n[1] + n[2]) > 0.0 {
            agree += 1;
        }
    }
    agree as f64 / total.max(1) as f64
}

#[test]
fn node_transforms_keep_normals_outward_and_match_the_merged_mesh() {
    for rel in [
        "khronos-sample-assets/NegativeScaleTest/glTF-Binary/NegativeScaleTest.glb",
        "khronos-sample-assets/OrientationTest/glTF-Binary/OrientationTest.glb",
        "khronos-sample-assets/SimpleMeshes/glTF-Embedded/SimpleMeshes.gltf",
        "khronos-sample-assets/Box/glTF-Binary/Box.glb",
        "bevy/assets/models/cubes/Cubes.glb",
    ] {
        let scene = load_scene(&asset(rel)).unwrap();
        let share = outward_share(&scene);
        assert!(
            share > 0.99,
            "{rel}: only {share} of triangles face along their normals"
        );
        // load_file bakes the same transforms into one mesh.
        let merged = load_file(&asset(rel)).unwrap();
        let expected: usize = world_triangles(&scene).len();
        assert_eq!(merged.triangle_count(), expected, "{rel}");
        let normals = merged.normals.as_ref().unwrap();
        let mut agree = 0;
        let mut total = 0;
        for t in merged.triangles() {
            let p = t.map(|i| merged.positions[i as usize].as_dvec3());
            let face = (p[1] - p[0]).cross(p[2] - p[0]);
            if face.length() < 1e-12 {
                continue;
            }
            total += 1;
            let n: Vec3 = t.iter().map(|&i| normals[i as usize]).sum();
            agree += usize::from(face.dot(n.as_dvec3()) > 0.0);
        }
        assert!(
            agree as f64 > 0.99 * total as f64,
            "{rel}: merged {agree}/{total}"
        );
    }
    // NegativeScaleTest mirrors some nodes: those objects have a negative determinant.
    let scene = load_scene(&asset(
        "khronos-sample-assets/NegativeScaleTest/glTF-Binary/NegativeScaleTest.glb",
    ))
    .unwrap();
    assert!(scene
        .objects
        .iter()
        .any(|o| o.transform.matrix().determinant() < 0.0));
    // SimpleMeshes draws one mesh twice: both objects share it.
    let scene = load_scene(&asset(
        "khronos-sample-assets/SimpleMeshes/glTF-Embedded/SimpleMeshes.gltf",
    ))
    .unwrap();
    assert_eq!(scene.objects.len(), 2);
    assert_eq!(scene.objects[0].mesh, scene.objects[1].mesh);
    assert_ne!(scene.objects[0].transform, scene.objects[1].transform);
}

fn only_mesh(scene: &Scene) -> &shade::mesh::Mesh {
    assert_eq!(scene.objects.len(), 1);
    let MeshSource::Shared(m) = &scene.objects[0].mesh else {
        panic!()
    };
    &m.0
}

#[test]
fn primitives_interleaved_sparse_unindexed_without_normals_and_coloured() {
    let load = |rel: &str| load_scene(&asset(rel)).unwrap();
    let boxed = load("khronos-sample-assets/Box/glTF-Binary/Box.glb");
    let interleaved = load("khronos-sample-assets/BoxInterleaved/glTF-Binary/BoxInterleaved.glb");
    let (a, b) = (only_mesh(&boxed), only_mesh(&interleaved));
    let sorted = |m: &shade::mesh::Mesh| {
        let mut v: Vec<[i64; 6]> = (0..m.vertex_count())
            .map(|i| {
                let (p, n) = (m.positions[i], m.normals.as_ref().unwrap()[i]);
                [p.x, p.y, p.z, n.x, n.y, n.z].map(|c| (c * 1e4).round() as i64)
            })
            .collect();
        v.sort();
        v
    };
    assert_eq!(
        sorted(a),
        sorted(b),
        "interleaved and separate buffers give the same box"
    );
    // Sparse: three vertices raised to y = 2..4 over a base grid of y <= 1.
    let sparse =
        load("khronos-sample-assets/SimpleSparseAccessor/glTF-Embedded/SimpleSparseAccessor.gltf");
    let top = only_mesh(&sparse)
        .positions
        .iter()
        .map(|p| p.y)
        .fold(f32::MIN, f32::max);
    assert_eq!(top, 4.0);
    // No indices and no normals: the same triangle, with flat normals along +z.
    for rel in [
        "khronos-sample-assets/Triangle/glTF-Embedded/Triangle.gltf",
        "khronos-sample-assets/TriangleWithoutIndices/glTF-Embedded/TriangleWithoutIndices.gltf",
    ] {
        let s = load(rel);
        let m = only_mesh(&s);
        assert_eq!(m.polygon_count(), 1, "{rel}");
        assert!(
            m.normals.as_ref().unwrap().iter().all(|n| *n == Vec3::Z),
            "{rel}"
        );
    }
    // Flat normals unweld: every triangle has its own vertices.
    let modes =
        load("khronos-sample-assets/MeshPrimitiveModes/glTF-Embedded/MeshPrimitiveModes.gltf");
    assert_eq!(
        modes.objects.len(),
        3,
        "triangles, strip and fan; points and lines skipped"
    );
    for o in &modes.objects {
        let MeshSource::Shared(m) = &o.mesh else {
            panic!()
        };
        assert_eq!(m.0.vertex_count(), 3 * m.0.polygon_count());
    }
    let colours = load("khronos-sample-assets/BoxVertexColors/glTF-Binary/BoxVertexColors.glb");
    let c = only_mesh(&colours)
        .colors
        .as_ref()
        .expect("COLOR_0 is read");
    assert!(c.iter().any(|c| (*c - Vec3::ONE).length() > 0.1));
    assert!(c
        .iter()
        .all(|c| c.min_element() >= 0.0 && c.max_element() <= 1.0));
}

#[test]
fn glb_textures_and_files_beside_it_need_not_exist() {
    // Textures are not sampled, so the copied assets leave big texture images out.
    let scene = load_scene(&asset(
        "khronos-sample-assets/LightsPunctualLamp/glTF/LightsPunctualLamp.gltf",
    ))
    .unwrap();
    assert_eq!(scene.objects.len(), 3);
    let scene = load_scene(&asset(
        "khronos-sample-assets/Box With Spaces/glTF/Box With Spaces.gltf",
    ))
    .unwrap();
    assert_eq!(scene.objects.len(), 1);
}

#[test]
fn punctual_lights_keep_their_ratios_and_the_inverse_square_law() {
    let path = asset("khronos-sample-assets/LightsPunctualLamp/glTF/LightsPunctualLamp.gltf");
    let scene = load_scene(&path).unwrap();
    let file: serde_json::Value = serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
    let lights = file["extensions"]["KHR_lights_punctual"]["lights"]
        .as_array()
        .unwrap();
    assert_eq!(scene.lights.len(), 5);
    assert_eq!(scene.ambient.intensity, shade::import::FILE_LIGHTS_AMBIENT);
    // Nodes 3.. carry lights 0, 1, 2, 3, 4 in that order.
    let intensity = |l: &serde_json::Value| l["intensity"].as_f64().unwrap_or(1.0);
    let ratio = |l: &Light| l.intensity;
    for (k, light) in scene.lights.iter().enumerate() {
        let LightKind::Point { attenuation, .. } = light.kind else {
            panic!("{light:?}")
        };
        assert_eq!((attenuation.constant, attenuation.linear), (0.0, 0.0));
        let (a, b) = (
            ratio(light) / ratio(&scene.lights[0]),
            intensity(&lights[k]) / intensity(&lights[0]),
        );
        assert!((a - b).abs() < 1e-9 * b, "light {k}: {a} vs {b}");
    }
    // I_p · f_at falls as 1/d² beyond d0.
    let l = scene.lights[0];
    let f = |d: f64| l.radiance().x * shade::lighting::attenuation_factor(l.attenuation(), d);
    assert!((f(0.2) / f(0.4) - 4.0).abs() < 1e-9);
}

#[test]
fn spot_directional_camera_and_material_mappings() {
    let dir = temp_dir("mapping");
    let mut doc = triangle();
    doc["extensionsUsed"] = serde_json::json!(["KHR_lights_punctual"]);
    doc["extensions"] = serde_json::json!({"KHR_lights_punctual": {"lights": [
        {"type": "spot", "color": [1, 0.5, 0.25], "intensity": 10, "range": 3,
         "spot": {"innerConeAngle": 0.2, "outerConeAngle": 0.5}},
        {"type": "directional", "intensity": 2}
    ]}});
    doc["cameras"] = serde_json::json!([{"type": "perspective",
        "perspective": {"yfov": 0.8, "znear": 0.05, "zfar": 50, "aspectRatio": 2.0}}]);
    doc["materials"] = serde_json::json!([{"pbrMetallicRoughness":
        {"baseColorFactor": [0.8, 0.2, 0.1, 1], "metallicFactor": 0.25, "roughnessFactor": 0.4}}]);
    doc["meshes"][0]["primitives"][0]["material"] = 0.into();
    // The spot light 2 above the triangle pointing down (-Z rotated to -Y), the sun the same way,
    // the camera at z = 3 looking at -z.
    let down = [
        -std::f64::consts::FRAC_1_SQRT_2,
        0.0,
        0.0,
        std::f64::consts::FRAC_1_SQRT_2,
    ];
    doc["nodes"] = serde_json::json!([
        {"mesh": 0, "children": [1, 2, 3]},
        {"translation": [0, 2, 0], "rotation": down, "extensions": {"KHR_lights_punctual": {"light": 0}}},
        {"rotation": down, "extensions": {"KHR_lights_punctual": {"light": 1}}},
        {"translation": [0.2, 0.3, 3], "camera": 0}
    ]);
    let path = write(&dir, "lit.gltf", serde_json::to_vec(&doc).unwrap());
    let scene = load_scene(&path).unwrap();
    assert_eq!(scene.lights.len(), 2);
    let color = scene.lights[0].color;
    let LightKind::Spot {
        position,
        direction,
        cone_deg,
        inner_cone_deg,
        ..
    } = scene.lights[0].kind
    else {
        panic!("{:?}", scene.lights[0])
    };
    assert!((position - DVec3::new(0.0, 2.0, 0.0)).length() < 1e-6);
    assert!((direction - DVec3::NEG_Y).length() < 1e-6, "{direction}");
    assert!(
        (cone_deg - 0.5f64.to_degrees()).abs() < 1e-4
            && (inner_cone_deg - 0.2f64.to_degrees()).abs() < 1e-4
    );
    assert_eq!(color, DVec3::new(1.0, 0.5, 0.25));
    let intensity = scene.lights[1].intensity;
    let LightKind::Directional { direction, .. } = scene.lights[1].kind else {
        panic!()
    };
    assert!((direction - DVec3::NEG_Y).length() < 1e-6);
    // Exposure is shared: the sun's I_p over its 2 lux equals the spot's I_p·f_at over 10/d².
    let spot = scene.lights[0];
    let at_1m = spot.radiance().x * shade::lighting::attenuation_factor(spot.attenuation(), 1.0);
    assert!(
        (at_1m / 10.0 - intensity / 2.0).abs() < 1e-9 * at_1m,
        "{at_1m} {intensity}"
    );
    let cam = scene.camera;
    assert!((cam.eye - DVec3::new(0.2, 0.3, 3.0)).length() < 1e-6);
    assert!(((cam.target - cam.eye).normalize() - DVec3::NEG_Z).length() < 1e-9);
    assert!((cam.fov_y_deg - 0.8f64.to_degrees()).abs() < 1e-6);
    assert_eq!((cam.near, cam.far), (0.05f32 as f64, 50.0));
    assert_eq!(
        (scene.image.width, scene.image.height),
        (960, 480),
        "aspectRatio 2 at height 480"
    );
    let m = scene.material_of(&scene.objects[0]);
    let expected = shade::import::phong_from_metallic_roughness(
        DVec3::new(0.8f32 as f64, 0.2f32 as f64, 0.1f32 as f64),
        0.25,
        0.4f32 as f64,
    );
    // glTF's default `doubleSided` is false: single-sided.
    assert_eq!(*m, expected.double_sided(false));
    // Renders with its own lights and camera.
    let mut small = scene.clone();
    small.image.width = 96;
    small.image.height = 48;
    common::render(&small);
    // A bad spot cone is a broken file.
    doc["extensions"]["KHR_lights_punctual"]["lights"][0]["spot"]["innerConeAngle"] = 0.7.into();
    refused(&dir, "cone.gltf", &doc, "innerConeAngle");
}

#[test]
fn obj_groups_materials_and_polygons() {
    let scene = load_scene(&asset("three-d/examples/assets/suzanne.obj")).unwrap();
    let m = scene.material_of(&scene.objects[0]);
    assert_eq!(m.kd, DVec3::new(0.64, 0.48, 0.32).as_vec3().as_dvec3());
    assert_eq!(m.ka, DVec3::ZERO);
    assert_eq!(m.ks, DVec3::splat(0.5));
    assert!((m.n - 96.078431).abs() < 1e-4);
    assert!(only_mesh(&scene).normals.is_some(), "vn normals are kept");
    // The cube of tinyobjloader: a material per usemtl run, quads kept as quads.
    let cube = load_scene(&asset("tinyobjloader/models/cube.obj")).unwrap();
    assert_eq!(cube.objects.len(), 6);
    let red = cube
        .objects
        .iter()
        .filter(|o| cube.material_of(o).kd == DVec3::new(1.0, 0.0, 0.0))
        .count();
    assert_eq!(red, 1);
    for o in &cube.objects {
        let MeshSource::Shared(m) = &o.mesh else {
            panic!()
        };
        assert!(m.0.polygons().all(|p| p.len() == 4));
    }
    // A 10-gon stays one polygon; the teapot has no normals and is left to averaging.
    let ngon = load_scene(&asset("tinyobjloader/models/issue-319-003.obj")).unwrap();
    assert_eq!(only_mesh(&ngon).polygon(0).len(), 10);
    let teapot = load_scene(&asset("common-3d-test-models/teapot.obj")).unwrap();
    assert!(only_mesh(&teapot).normals.is_none());
    // illum 0 and 1, and an MTL light's Ka 20 clamped to 1.
    let dir = temp_dir("mtl");
    write(&dir, "m.mtl", "newmtl flat\nKd 0.5 0.4 0.3\nKs 1 1 1\nillum 0\nnewmtl matte\nKa 20 20 20\nKd 0.2 0.2 0.2\nKs 1 1 1\nNs 50\nillum 1\n");
    let obj =
        "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl flat\nf 1 2 3\nusemtl matte\nf 1 3 2\n";
    let scene = load_scene(&write(&dir, "m.obj", obj)).unwrap();
    let mats: Vec<_> = scene
        .objects
        .iter()
        .map(|o| *scene.material_of(o))
        .collect();
    assert_eq!(
        mats[0].ka,
        DVec3::new(0.5f32 as f64, 0.4f32 as f64, 0.3f32 as f64)
    );
    assert_eq!((mats[0].kd, mats[0].ks), (DVec3::ZERO, DVec3::ZERO));
    assert_eq!(
        (mats[1].ka, mats[1].ks, mats[1].n),
        (DVec3::ONE, DVec3::ZERO, 50.0)
    );
}

#[test]
fn files_without_camera_or_lights_are_framed_and_lit_by_the_rig() {
    for rel in [
        "common-3d-test-models/teapot.obj",
        "common-3d-test-models/stanford-bunny.obj",
        "khronos-sample-assets/OrientationTest/glTF-Binary/OrientationTest.glb",
        "tinyobjloader/models/cornell_box.obj",
    ] {
        for (w, h) in [(640, 480), (100, 400), (400, 100)] {
            let options = ImportOptions::default().width(Some(w)).height(Some(h));
            let scene = load_scene_with(&asset(rel), &options).unwrap();
            assert_eq!((scene.image.width, scene.image.height), (w, h));
            assert_eq!(
                scene.lights,
                shade::import::default_light_rig(&scene.camera)
            );
            assert_eq!(scene.ambient.intensity, shade::import::DEFAULT_AMBIENT);
            // Every vertex projects inside the image and between the clip planes.
            let vp = scene.camera.view_projection(scene.aspect());
            let mut extent: f64 = 0.0;
            for o in &scene.objects {
                let MeshSource::Shared(m) = &o.mesh else {
                    panic!()
                };
                let mat = o.transform.matrix();
                for p in &m.0.positions {
                    let rel_p = mat.transform_point3(p.as_dvec3()) - scene.camera.eye;
                    let c = vp * rel_p.extend(1.0);
                    let ndc = c.truncate() / c.w;
                    assert!(
                        ndc.x.abs() <= 1.0 && ndc.y.abs() <= 1.0,
                        "{rel} {w}x{h}: {ndc}"
                    );
                    assert!(ndc.z > 0.0 && ndc.z < 1.0, "{rel}: depth {}", ndc.z);
                    extent = extent.max(ndc.x.abs()).max(ndc.y.abs());
                }
            }
            assert!(
                extent > 0.45,
                "{rel} {w}x{h}: the model fills only {extent} of the frame"
            );
        }
    }
}
