//! The f64 reference (`shade::reference`) with normal maps: a normal-mapped glTF quad, turned
//! and mirrored, drawn in Phong mode, passes `shade::verify` against the reference, which turns
//! each pixel's normal in the MikkTSpace frame the GPU uses; and the check is sharp: the GPU's
//! image against the reference of the scene without its normal map fails, and so does a GPU
//! whose bitangent's sign is flipped or whose back faces keep the front's frame.

mod common;

use common::gltf_quads::{load, quads_doc, write};
use common::{base64, gpu, planted, temp_dir};
use glam::DVec3;
use serde_json::json;
use shade::import::ImportOptions;
use shade::lighting::Term;
use shade::scene::{Light, Scene, ShadingMode};
use shade::verify::{verify_with, verify_with_wgsl, GpuImages, SceneImages, VerifyOptions};

/// A 4 × 4 normal map of normals tilted up to about 35° every way (linear bytes, `2 t − 1`
/// per channel), so that a wrong tangent, bitangent or sign shows somewhere.
fn texels() -> Vec<[u8; 4]> {
    (0..16)
        .map(|i| {
            let a = f64::from(i) * 2.4;
            let tilt = 0.15 + 0.45 * f64::from(i % 4) / 3.0;
            let n = DVec3::new(a.cos() * tilt, a.sin() * tilt, 1.0).normalize();
            let byte = |c: f64| ((c * 0.5 + 0.5) * 255.0).round() as u8;
            [byte(n.x), byte(n.y), byte(n.z), 255]
        })
        .collect()
}

/// Three quads with the normal map (scale 0.8, linear filtering with mipmaps, double-sided):
/// the left one turned 35° about y, the middle one turned 155° (its back face seen: the whole
/// frame turns), the right one mirrored in x (its bitangent's sign turns); a directional light
/// from the upper left; Phong mode, 192 × 128 pixels.
fn scene() -> (Scene, common::Scratch) {
    let dir = temp_dir("reference-normal-maps");
    let img = image::RgbaImage::from_raw(4, 4, texels().concat()).unwrap();
    let mut png = std::io::Cursor::new(Vec::new());
    img.write_to(&mut png, image::ImageFormat::Png).unwrap();
    let more = json!({
        "textures": [{"source": 0, "sampler": 0}],
        "samplers": [{"magFilter": 9729, "minFilter": 9987}],
        "images": [{"uri": format!("data:image/png;base64,{}", base64(&png.into_inner()))}]
    });
    let material = json!({
        "doubleSided": true,
        "normalTexture": {"index": 0, "scale": 0.8},
        "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.7, 0.6, 1.0], "metallicFactor": 0.0,
                                 "roughnessFactor": 0.4}
    });
    let about_y = |deg: f64| {
        let half = deg.to_radians() / 2.0;
        [0.0, half.sin(), 0.0, half.cos()]
    };
    let quads = [
        json!({"translation": [-2.5, 0.0, 0.0], "rotation": about_y(35.0)}),
        json!({"translation": [0.0, 0.0, 0.0], "rotation": about_y(155.0)}),
        json!({"translation": [2.5, 0.0, 0.0], "scale": [-1.0, 1.0, 1.0]}),
    ];
    let doc = quads_doc(material, &quads, more);
    let mut scene = load(
        &write(&dir, "normal-mapped.gltf", &doc),
        ImportOptions::default(),
    )
    .shading_mode(ShadingMode::Phong);
    (scene.image.width, scene.image.height) = (192, 128);
    scene.lights = vec![Light::directional(DVec3::new(0.6, -0.4, -1.0))];
    for o in &mut scene.objects {
        o.shading = None;
    }
    (scene, dir)
}

/// The GPU's images of `drawn`, whatever scene verify asks for: verify judges them against the
/// reference of its own scene.
struct Drawn<'d> {
    images: SceneImages<'d>,
    drawn: Scene,
}

impl GpuImages for Drawn<'_> {
    fn composite(&mut self, _scene: &Scene) -> Result<image::RgbaImage, shade::RenderError> {
        self.images.composite(&self.drawn)
    }

    fn terms(
        &mut self,
        _scene: &Scene,
        terms: &[Term],
    ) -> Result<Vec<(Term, image::Rgba32FImage)>, shade::RenderError> {
        self.images.terms(&self.drawn, terms)
    }
}

#[test]
fn a_normal_mapped_quad_passes_verify_in_phong() {
    let (scene, _dir) = scene();
    assert!(scene.materials.iter().any(|(_, m)| m.maps.normal.is_some()));
    let gpu = gpu();
    let options = VerifyOptions {
        all_terms: true,
        ..VerifyOptions::default()
    };
    let mut images = SceneImages::new(&gpu.device, &gpu.queue, options.program.clone()).unwrap();
    let v = verify_with(&scene, &options, &mut images).unwrap_or_else(|e| panic!("{e}"));
    eprintln!("{}", v.verdict.sentence);
    assert!(v.verdict.passed, "{}", v.verdict.sentence);
    // The map shows: the mapped image is not the unmapped one's.
    let mut flat = scene.clone();
    for (_, m) in &mut flat.materials {
        m.maps.normal = None;
    }
    let (a, b) = (common::render(&scene), common::render(&flat));
    let differ = a.pixels().zip(b.pixels()).filter(|(p, q)| p != q).count();
    assert!(differ > 1000, "{differ} pixels differ");
}

#[test]
fn the_reference_without_the_map_fails_the_mapped_image() {
    let (scene, _dir) = scene();
    let mut unmapped = scene.clone();
    for (_, m) in &mut unmapped.materials {
        m.maps.normal = None;
    }
    let gpu = gpu();
    let options = VerifyOptions::default();
    let images = SceneImages::new(&gpu.device, &gpu.queue, options.program.clone()).unwrap();
    let mut drawn = Drawn {
        images,
        drawn: scene,
    };
    let v = verify_with(&unmapped, &options, &mut drawn).unwrap_or_else(|e| panic!("{e}"));
    eprintln!("{}", v.verdict.sentence);
    assert!(!v.verdict.passed, "{}", v.verdict.sentence);
    assert!(v.verdict.composite.over > 500, "{}", v.verdict.sentence);
}

#[test]
fn a_flipped_bitangent_sign_or_frame_fails_verify() {
    let (scene, _dir) = scene();
    let gpu = gpu();
    for (file, from, to) in [
        (
            "maps.wgsl",
            "select(-1.0, 1.0, tangent.w >= 0.0)",
            "select(1.0, -1.0, tangent.w >= 0.0)",
        ),
        ("mesh.wgsl", "tangent.w * object.facing.x", "tangent.w"),
        ("mesh.wgsl", "in.tangent * frame_sign", "in.tangent"),
    ] {
        let v = verify_with_wgsl(
            &gpu.device,
            &gpu.queue,
            &scene,
            planted(file, from, to),
            &VerifyOptions::default(),
        )
        .unwrap_or_else(|e| panic!("{e}"))
        .verdict;
        eprintln!("`{to}`: {}", v.sentence);
        assert!(!v.passed, "`{from}` → `{to}` passes: {}", v.sentence);
    }
}
