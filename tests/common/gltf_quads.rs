//! glTF documents of quads, written in the tests (no files committed): one quad mesh, placed by
//! nodes, seen by a camera on +Z, with a material and textures of the test's own.

use std::path::Path;

use serde_json::{json, Value};
use shade::import::{load_scene_with, ImportOptions};
use shade::Scene;

use super::base64;

/// A unit quad's buffer: corners (±1, ±1, 0) facing +Z (counter-clockwise seen from +Z), normals
/// +Z, texture coordinates with (0, 0) at the top left corner (−1, 1), two triangles.
pub fn quad_buffer() -> Value {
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
    bytes.extend(
        [0.0f32, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0]
            .iter()
            .flat_map(|f| f.to_le_bytes()),
    );
    bytes.extend([0u16, 1, 2, 0, 2, 3].iter().flat_map(|i| i.to_le_bytes()));
    json!({"byteLength": 140,
           "uri": format!("data:application/octet-stream;base64,{}", base64(&bytes))})
}

/// A document drawing the quad at each of `quads` (node JSON without `mesh`) with `material`,
/// seen by a camera at (0, 0, 6) looking down −Z; `more` is merged into the top level.
pub fn quads_doc(material: Value, quads: &[Value], more: Value) -> Value {
    let mut nodes = vec![json!({"camera": 0, "translation": [0.0, 0.0, 6.0]})];
    for q in quads {
        let mut node = q.clone();
        node["mesh"] = json!(0);
        nodes.push(node);
    }
    let mut doc = json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": (0..nodes.len()).collect::<Vec<_>>()}],
        "nodes": nodes,
        "cameras": [{"type": "perspective", "perspective": {"yfov": 0.9, "znear": 0.1}}],
        "meshes": [{"primitives": [{
            "attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2},
            "indices": 3, "material": 0}]}],
        "materials": [material],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
             "min": [-1, -1, 0], "max": [1, 1, 0]},
            {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5126, "count": 4, "type": "VEC2"},
            {"bufferView": 3, "componentType": 5123, "count": 6, "type": "SCALAR"}
        ],
        "bufferViews": [
            {"buffer": 0, "byteLength": 48},
            {"buffer": 0, "byteOffset": 48, "byteLength": 48},
            {"buffer": 0, "byteOffset": 96, "byteLength": 32},
            {"buffer": 0, "byteOffset": 128, "byteLength": 12}
        ],
        "buffers": [quad_buffer()]
    });
    if let (Some(top), Value::Object(extra)) = (doc.as_object_mut(), more) {
        for (k, v) in extra {
            top.insert(k, v);
        }
    }
    doc
}

/// An RGBA PNG as a glTF image with a nearest, unmipmapped sampler.
pub fn texture_parts(width: u32, height: u32, texels: &[[u8; 4]]) -> Value {
    let img = image::RgbaImage::from_raw(width, height, texels.concat()).unwrap();
    let mut png = std::io::Cursor::new(Vec::new());
    img.write_to(&mut png, image::ImageFormat::Png).unwrap();
    json!({
        "textures": [{"source": 0, "sampler": 0}],
        "samplers": [{"magFilter": 9728, "minFilter": 9728}],
        "images": [{"uri": format!("data:image/png;base64,{}", base64(&png.into_inner()))}]
    })
}

pub fn write(dir: &Path, name: &str, doc: &Value) -> std::path::PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, serde_json::to_vec(doc).unwrap()).unwrap();
    path
}

pub fn load(path: &Path, options: ImportOptions) -> Scene {
    load_scene_with(path, &options.width(Some(96)).height(Some(64)))
        .unwrap_or_else(|e| panic!("{e}"))
}

/// Whether any pixel of columns `xs` differs from the background (black).
pub fn covered(image: &image::RgbaImage, xs: std::ops::Range<u32>) -> usize {
    xs.flat_map(|x| (0..image.height()).map(move |y| (x, y)))
        .filter(|&(x, y)| image.get_pixel(x, y).0[..3] != [0, 0, 0])
        .count()
}

/// Whether any pixel of the image's border is covered.
pub fn border_covered(image: &image::RgbaImage) -> bool {
    let (w, h) = image.dimensions();
    image
        .enumerate_pixels()
        .any(|(x, y, p)| (x == 0 || y == 0 || x == w - 1 || y == h - 1) && p.0[..3] != [0, 0, 0])
}
