//! Texture maps of model files (see `docs/models.md`): glTF `baseColorTexture` with its
//! `texCoord` set (float and normalised integers), sampler and `KHR_texture_transform`; OBJ `vt`
//! and MTL `map_Ka`/`map_Kd`/`map_Ks` with `-s`, `-o`, `-clamp` and Windows paths; and the bad
//! textures that must only warn: missing, undecodable, a 100 000 × 100 000 header, over the
//! device's size limit.

mod common;

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use common::{base64, render, temp_dir};
use glam::{DVec2, Vec2};
use shade::import::{load_scene, load_scene_with, ImportOptions};
use shade::scene::{MeshSource, Scene};
use shade::texture::{ColorSpace, Filter, Wrap};

fn data(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(rel)
}

fn small(path: &Path) -> Scene {
    let options = ImportOptions::default().width(Some(96)).height(Some(72));
    load_scene_with(path, &options).unwrap_or_else(|e| panic!("{e}"))
}

fn uvs(scene: &Scene, object: usize) -> Vec<Vec2> {
    let MeshSource::Shared(m) = &scene.objects[object].mesh else {
        panic!("an imported mesh is shared")
    };
    m.0.uvs.clone().expect("texture coordinates")
}

/// The mean of the covered (non-background) pixels, in 0..255 per channel.
fn covered_mean(image: &image::RgbaImage) -> [f64; 3] {
    let bg = image.get_pixel(0, 0).0;
    let mut sum = [0.0; 3];
    let mut n = 0.0;
    for p in image.pixels().filter(|p| p.0 != bg) {
        for (total, &c) in sum.iter_mut().zip(&p.0[..3]) {
            *total += f64::from(c);
        }
        n += 1.0;
    }
    assert!(n > 100.0, "only {n} covered pixels");
    sum.map(|s| s / n)
}

fn png(width: u32, height: u32, texels: &[[u8; 3]]) -> Vec<u8> {
    let img = image::RgbImage::from_raw(width, height, texels.concat()).unwrap();
    let mut out = std::io::Cursor::new(Vec::new());
    img.write_to(&mut out, image::ImageFormat::Png).unwrap();
    out.into_inner()
}

/// A quad facing +Z with two texture-coordinate sets: TEXCOORD_0 (float) at (0.75, 0.75)
/// everywhere, TEXCOORD_1 (normalised u8) at 64/255 ≈ 0.25 everywhere, and a 2 × 2 image: red,
/// green / blue, white. The base colour texture is `texture` (its JSON).
fn two_set_quad(texture: serde_json::Value) -> serde_json::Value {
    let mut bytes: Vec<u8> = [
        -1.0f32, -1.0, 0.0, 1.0, -1.0, 0.0, 1.0, 1.0, 0.0, -1.0, 1.0, 0.0,
    ]
    .iter()
    .flat_map(|f| f.to_le_bytes())
    .collect();
    bytes.extend(
        [0.0f32, 0.0, 1.0]
            .repeat(4)
            .iter()
            .flat_map(|f| f.to_le_bytes()),
    );
    bytes.extend([0.75f32; 8].iter().flat_map(|f| f.to_le_bytes()));
    bytes.extend([64u8; 8]);
    bytes.extend([0u16, 1, 2, 0, 2, 3].iter().flat_map(|i| i.to_le_bytes()));
    let image = png(
        2,
        2,
        &[[255, 0, 0], [0, 255, 0], [0, 0, 255], [255, 255, 255]],
    );
    serde_json::json!({
        "asset": {"version": "2.0"},
        "extensionsUsed": ["KHR_texture_transform"],
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{
            "attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2, "TEXCOORD_1": 3},
            "indices": 4, "material": 0}]}],
        "materials": [{"pbrMetallicRoughness": {"baseColorTexture": texture,
                                                "metallicFactor": 0.0}}],
        "textures": [{"source": 0, "sampler": 0}],
        "samplers": [{"magFilter": 9728, "minFilter": 9728, "wrapS": 33071, "wrapT": 33648}],
        "images": [{"uri": format!("data:image/png;base64,{}", base64(&image))}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
             "min": [-1, -1, 0], "max": [1, 1, 0]},
            {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5126, "count": 4, "type": "VEC2"},
            {"bufferView": 3, "componentType": 5121, "normalized": true, "count": 4,
             "type": "VEC2"},
            {"bufferView": 4, "componentType": 5123, "count": 6, "type": "SCALAR"}
        ],
        "bufferViews": [
            {"buffer": 0, "byteLength": 48},
            {"buffer": 0, "byteOffset": 48, "byteLength": 48},
            {"buffer": 0, "byteOffset": 96, "byteLength": 32},
            {"buffer": 0, "byteOffset": 128, "byteLength": 8},
            {"buffer": 0, "byteOffset": 136, "byteLength": 12}
        ],
        "buffers": [{"byteLength": 148,
                     "uri": format!("data:application/octet-stream;base64,{}", base64(&bytes))}]
    })
}

fn load_doc(dir: &Path, name: &str, doc: &serde_json::Value) -> Scene {
    let path = dir.join(name);
    std::fs::write(&path, serde_json::to_vec(doc).unwrap()).unwrap();
    small(&path)
}

#[test]
fn gltf_texcoord_sets_samplers_and_transforms_are_read() {
    let dir = temp_dir("gltf-texcoord");
    // texCoord 1, normalised u8: the red texel.
    let scene = load_doc(
        &dir,
        "set1.gltf",
        &two_set_quad(serde_json::json!({"index": 0, "texCoord": 1})),
    );
    let m = scene.materials[scene.objects[0].material].1;
    assert_eq!((m.maps.ka, m.maps.kd, m.maps.ks), (Some(0), Some(0), None));
    let t = &scene.textures[0];
    assert_eq!(t.set, 1);
    assert_eq!(t.image.color, ColorSpace::Srgb);
    assert_eq!(
        (t.sampler.wrap_u, t.sampler.wrap_v),
        (Wrap::ClampToEdge, Wrap::MirroredRepeat)
    );
    assert_eq!(
        (t.sampler.mag, t.sampler.min, t.sampler.mip),
        (Filter::Nearest, Filter::Nearest, None)
    );
    assert!(uvs(&scene, 0)
        .iter()
        .all(|uv| (*uv - Vec2::splat(64.0 / 255.0)).abs().max_element() < 1e-6));
    let red = covered_mean(&render(&scene));
    // (Green and blue are the grey specular term.)
    assert!(
        red[0] > 1.8 * red[1] && (red[1] - red[2]).abs() < 3.0,
        "{red:?}"
    );
    // texCoord 0: the white texel. A renderer that ignored texCoord would draw one of the two
    // for both.
    let scene = load_doc(
        &dir,
        "set0.gltf",
        &two_set_quad(serde_json::json!({"index": 0})),
    );
    let white = covered_mean(&render(&scene));
    assert!(
        white[0] > 100.0 && (white[0] - white[1]).abs() < 3.0 && (white[1] - white[2]).abs() < 3.0,
        "{white:?}"
    );
    // KHR_texture_transform's texCoord overrides the reference's; its offset, rotation and scale
    // are kept.
    let scene = load_doc(
        &dir,
        "transform.gltf",
        &two_set_quad(
            serde_json::json!({"index": 0, "texCoord": 0, "extensions": {
            "KHR_texture_transform": {"texCoord": 1, "offset": [0.5, -0.25], "rotation": 0.3,
                                      "scale": [2, 3]}}}),
        ),
    );
    let t = &scene.textures[0];
    assert_eq!(t.set, 1);
    assert_eq!(t.transform.offset, DVec2::new(0.5, -0.25));
    assert!((t.transform.rotation - 0.3).abs() < 1e-7);
    assert_eq!(t.transform.scale, DVec2::new(2.0, 3.0));
    assert!(uvs(&scene, 0)[0].x < 0.3);
}

#[test]
fn khronos_textured_samples_keep_their_samplers() {
    let scene = small(&data(
        "khronos-sample-assets/BoxTextured/glTF/BoxTextured.gltf",
    ));
    let t = &scene.textures[0];
    // REPEAT, mag LINEAR, min NEAREST_MIPMAP_LINEAR.
    assert_eq!(
        (t.sampler.wrap_u, t.sampler.wrap_v),
        (Wrap::Repeat, Wrap::Repeat)
    );
    assert_eq!(
        (t.sampler.mag, t.sampler.min, t.sampler.mip),
        (Filter::Linear, Filter::Nearest, Some(Filter::Linear))
    );
    assert_eq!((t.image.width(), t.image.height()), (256, 256));
    assert!(t.image.levels.len() == 9, "mipmaps generated on upload");
    // The truck's one JPEG atlas is shared by its two textures: decoded once.
    let truck = small(&data(
        "khronos-sample-assets/CesiumMilkTruck/glTF/CesiumMilkTruck.gltf",
    ));
    assert!(truck.textures.len() >= 2);
    assert!(truck
        .textures
        .iter()
        .all(|t| std::sync::Arc::ptr_eq(&t.image, &truck.textures[0].image)));
    // TextureTransformTest: the 22.5° rotation and the 1.5 scale.
    let tt = small(&data(
        "khronos-sample-assets/TextureTransformTest/glTF/TextureTransformTest.gltf",
    ));
    assert!(tt
        .textures
        .iter()
        .any(|t| (t.transform.rotation - 22.5f64.to_radians()).abs() < 1e-6));
    assert!(tt
        .textures
        .iter()
        .any(|t| t.transform.scale == DVec2::splat(1.5)));
    // Every textured sample renders in colour, not as a white silhouette.
    for rel in [
        "khronos-sample-assets/BoxTextured/glTF/BoxTextured.gltf",
        "khronos-sample-assets/Cube/glTF/Cube.gltf",
        "khronos-sample-assets/Suzanne/glTF/Suzanne.gltf",
        "PyWavefront/examples/data/box/box-T2F_N3F_V3F.obj",
    ] {
        let scene = small(&data(rel));
        assert!(!scene.textures.is_empty(), "{rel}");
        let [r, g, b] = covered_mean(&render(&scene));
        let untextured = {
            let mut s = scene.clone();
            s.materials
                .iter_mut()
                .for_each(|(_, m)| m.maps = shade::scene::Maps::NONE);
            covered_mean(&render(&s))
        };
        let d = (r - untextured[0]).abs() + (g - untextured[1]).abs() + (b - untextured[2]).abs();
        assert!(
            d > 20.0,
            "{rel}: textured {:?} vs untextured {untextured:?}",
            [r, g, b]
        );
    }
}

#[test]
fn obj_vt_flips_v_and_mtl_options_are_read() {
    let dir = temp_dir("mtl-maps");
    std::fs::create_dir_all(dir.join("tex")).unwrap();
    // Top row red, bottom row blue.
    std::fs::write(
        dir.join("tex/rows.png"),
        png(1, 2, &[[255, 0, 0], [0, 0, 255]]),
    )
    .unwrap();
    std::fs::write(dir.join("spec.png"), png(1, 1, &[[0, 255, 0]])).unwrap();
    std::fs::write(
        dir.join("quad.mtl"),
        "newmtl m\nKa 1 1 1\nKd 1 1 1\nKs 0.5 0.5 0.5\nNs 20\n\
         map_Kd -s 2 3 1 -o 0.25 0.5 -clamp on .\\tex\\rows.png\n\
         map_Ks spec.png\nmap_Ka missing.png\n",
    )
    .unwrap();
    // A quad whose v runs 0 at the bottom, 1 at the top (OBJ's way): the image's top row (red)
    // must land at the top.
    std::fs::write(
        dir.join("quad.obj"),
        "mtllib quad.mtl\nv -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\n\
         vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nusemtl m\nf 1/1 2/2 3/3 4/4\n",
    )
    .unwrap();
    let scene = small(&dir.join("quad.obj"));
    let m = scene.materials[scene.objects[0].material].1;
    // map_Ka names a missing file: a warning, and k_a has no map (map_Kd does not stand in
    // for a map_Ka that is given).
    assert_eq!(
        (m.maps.ka, m.maps.kd.is_some(), m.maps.ks.is_some()),
        (None, true, true)
    );
    let kd = &scene.textures[m.maps.kd.unwrap()];
    assert_eq!(kd.sampler.wrap_u, Wrap::ClampToEdge);
    // -s 2 3 -o 0.25 0.5 in OBJ's v-up terms: v_img = 3 v + (1 − 3 − 0.5).
    assert_eq!(kd.transform.scale, DVec2::new(2.0, 3.0));
    assert_eq!(kd.transform.offset, DVec2::new(0.25, -2.5));
    let corner = uvs(&scene, 0);
    assert_eq!(corner[0], Vec2::new(0.0, 1.0), "v flipped");
    assert_eq!(corner[2], Vec2::new(1.0, 0.0));

    // Without options, the top of the picture is red and the bottom blue.
    std::fs::write(
        dir.join("quad.mtl"),
        "newmtl m\nKa 1 1 1\nKd 1 1 1\nKs 0 0 0\nmap_Kd tex/rows.png\n",
    )
    .unwrap();
    let scene = small(&dir.join("quad.obj"));
    let m = scene.materials[scene.objects[0].material].1;
    assert_eq!(m.maps.ka, m.maps.kd, "map_Kd stands for a missing map_Ka");
    let image = render(&scene);
    let column: Vec<[u8; 4]> = (0..image.height())
        .map(|y| image.get_pixel(image.width() / 2, y).0)
        .filter(|p| *p != image.get_pixel(0, 0).0)
        .collect();
    let (top, bottom) = (column[column.len() / 4], column[3 * column.len() / 4]);
    assert!(top[0] > 150 && top[0] > 3 * top[2], "top {top:?}");
    assert!(
        bottom[2] > 150 && bottom[2] > 3 * bottom[0],
        "bottom {bottom:?}"
    );
}

#[test]
fn bad_textures_only_warn_and_cost_nothing() {
    let dir = temp_dir("bad-textures");
    // A PNG header declaring 100 000 × 100 000 texels, a corrupt JPEG and a missing file.
    let mut huge = png(1, 1, &[[0, 0, 0]]);
    huge[16..20].copy_from_slice(&100_000u32.to_be_bytes());
    huge[20..24].copy_from_slice(&100_000u32.to_be_bytes());
    std::fs::write(dir.join("huge.png"), huge).unwrap();
    std::fs::write(dir.join("corrupt.jpg"), [0xFF, 0xD8, 0xFF, 0xE0, 1, 2, 3]).unwrap();
    for (name, map) in [
        ("huge", "huge.png"),
        ("corrupt", "corrupt.jpg"),
        ("missing", "nowhere.png"),
        ("outside", "../../etc/passwd"),
    ] {
        std::fs::write(
            dir.join("q.mtl"),
            format!("newmtl m\nKd 0.5 0.5 0.5\nmap_Kd {map}\n"),
        )
        .unwrap();
        std::fs::write(
            dir.join("q.obj"),
            "mtllib q.mtl\nv -1 -1 0\nv 1 -1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nusemtl m\nf 1/1 2/2 3/3\n",
        )
        .unwrap();
        let t = Instant::now();
        let scene = load_scene(&dir.join("q.obj")).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(
            t.elapsed() < Duration::from_secs(2),
            "{name}: {:?}",
            t.elapsed()
        );
        let m = scene.materials[scene.objects[0].material].1;
        assert!(m.maps.is_empty(), "{name}: the factor alone");
        assert_eq!(m.kd.x, 0.5);
        render(&scene);
    }
    // The warning names the file and the material, on the command line.
    let out = common::shade()
        .args([
            "render", "q.obj", "-o", "q.png", "--width", "32", "--height", "24",
        ])
        .current_dir(&*dir)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr.contains("passwd") && stderr.contains("\"m\""),
        "{stderr}"
    );
}

#[test]
fn a_texture_over_the_device_limit_is_downscaled() {
    let max = common::gpu().device.limits().max_texture_dimension_2d;
    let dir = temp_dir("wide-texture");
    // One row, twice the widest texture the device takes: left half red, right half green.
    let w = 2 * max;
    let texels: Vec<[u8; 3]> = (0..w)
        .map(|x| if x < max { [255, 0, 0] } else { [0, 255, 0] })
        .collect();
    std::fs::write(dir.join("wide.png"), png(w, 1, &texels)).unwrap();
    std::fs::write(
        dir.join("q.mtl"),
        "newmtl m\nKd 1 1 1\nKs 0 0 0\nmap_Kd wide.png\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("q.obj"),
        "mtllib q.mtl\nv -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nusemtl m\nf 1/1 2/2 3/3 4/4\n",
    )
    .unwrap();
    let scene = small(&dir.join("q.obj"));
    assert_eq!(scene.textures[0].image.width(), w);
    let image = render(&scene);
    let row: Vec<[u8; 4]> = (0..image.width())
        .map(|x| image.get_pixel(x, image.height() / 2).0)
        .filter(|p| *p != image.get_pixel(0, 0).0)
        .collect();
    let (left, right) = (row[2], row[row.len() - 3]);
    assert!(left[0] > 100 && left[1] < 30, "left {left:?}");
    assert!(right[1] > 100 && right[0] < 30, "right {right:?}");
}
