//! CPU-side costs of the renderer, measured with criterion (no GPU is touched):
//!
//! - `parse_scene`: TOML scene text to a [`shade::Scene`] (the demo scene, the 720p sphere
//!   benchmark scene and a generated scene with 256 lights); throughput in bytes of text.
//! - `mesh_builtin`: tessellating the built-in sphere and torus; throughput in triangles.
//! - `vertex_normals`: averaging face normals into vertex normals with each
//!   [`NormalWeighting`], on a 256-segment sphere and the Stanford bunny (~70k triangles).
//! - `gpu_vertices`: building the smooth and faceted vertex/index data that is uploaded.
//! - `png_encode`: a 1280×720 RGBA8 render-like image (a shaded disc on a flat background)
//!   encoded to PNG in memory per compression/filter setting; throughput in raw image bytes.
//!   `shade-encode_png` is the crate's own [`shade::output::encode_png`]. The encoded size of
//!   each setting is printed once to stderr before it is timed.
//!
//! Run with `cargo bench --bench cpu` (about 80 s on 2 cores; add e.g. `-- png` to filter by name, or
//! `-- --warm-up-time 1 --measurement-time 2` to change the timing). Criterion writes its
//! machine-readable estimates under `target/criterion/<group>/<bench>/new/estimates.json`.

use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

use criterion::{
    criterion_group, criterion_main, BenchmarkId, Criterion, SamplingMode, Throughput,
};
use image::codecs::png::{CompressionType, FilterType, PngEncoder};
use image::{ImageEncoder, RgbaImage};
use shade::mesh::Mesh;
use shade::scene::{BuiltinMesh, NormalWeighting};

const DEMO_SCENE: &str = include_str!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/assets/scenes/demo.toml"
));
const SPHERE_720P: &str = include_str!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/assets/bench/sphere-720p.toml"
));
const BUNNY: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/data/common-3d-test-models/stanford-bunny.obj"
);

/// A scene with one sphere and `count` lights cycling through point, spot and directional.
fn many_lights_scene(count: usize) -> String {
    let mut text = String::from(
        "[camera]\neye = [0, 2, 6]\n[ambient]\nintensity = 0.1\n[material.m]\nks = 0.5\n\
         n = 30\n[[object]]\nmesh = \"sphere\"\nsegments = 32\nmaterial = \"m\"\n",
    );
    for i in 0..count {
        let (x, z) = ((i % 16) as f64 - 7.5, (i / 16) as f64 - 7.5);
        text.push_str(&match i % 3 {
            0 => format!(
                "[[light]]\nkind = \"point\"\nposition = [{x}, 3.0, {z}]\n\
                 color = [1.0, 0.9, 0.8]\nintensity = 0.01\nattenuation = [1, 0.1, 0.02]\n"
            ),
            1 => format!(
                "[[light]]\nkind = \"spot\"\nposition = [{x}, 4.0, {z}]\n\
                 direction = [0, -1, 0]\ncone_deg = 25\ninner_cone_deg = 20\nintensity = 0.01\n"
            ),
            _ => format!(
                "[[light]]\nkind = \"directional\"\ndirection = [{x}, -2.0, {z}]\n\
                 intensity = 0.01\n"
            ),
        });
    }
    text
}

fn parse(c: &mut Criterion) {
    let generated = many_lights_scene(256);
    let mut group = c.benchmark_group("parse_scene");
    for (name, text) in [
        ("demo", DEMO_SCENE),
        ("sphere-720p", SPHERE_720P),
        ("256-lights", generated.as_str()),
    ] {
        shade::scene::parse_scene(text, Path::new("x.toml")).expect("scene parses");
        group.throughput(Throughput::Bytes(text.len() as u64));
        group.bench_with_input(BenchmarkId::from_parameter(name), text, |b, text| {
            b.iter(|| shade::scene::parse_scene(black_box(text), Path::new("x.toml")))
        });
    }
    group.finish();
}

fn meshes(c: &mut Criterion) {
    let mut group = c.benchmark_group("mesh_builtin");
    group.sampling_mode(SamplingMode::Flat);
    group.sample_size(20);
    for (shape, segments) in [
        (BuiltinMesh::Sphere, 64),
        (BuiltinMesh::Sphere, 256),
        (BuiltinMesh::Sphere, 1024),
        (BuiltinMesh::Torus, 256),
    ] {
        let triangles = Mesh::builtin(shape, segments).triangle_count();
        group.throughput(Throughput::Elements(triangles as u64));
        let id = BenchmarkId::new(shape.name(), segments);
        group.bench_with_input(id, &segments, |b, &segments| {
            b.iter(|| Mesh::builtin(black_box(shape), black_box(segments)))
        });
    }
    group.finish();
}

fn normals(c: &mut Criterion) {
    let sphere = Mesh::builtin(BuiltinMesh::Sphere, 256);
    let bunny = shade::import::load_file(Path::new(BUNNY)).expect("the bunny loads");
    let mut group = c.benchmark_group("vertex_normals");
    group.sampling_mode(SamplingMode::Flat);
    group.sample_size(20);
    for (name, mesh) in [("sphere-256", &sphere), ("bunny", &bunny)] {
        group.throughput(Throughput::Elements(mesh.triangle_count() as u64));
        for weighting in NormalWeighting::ALL {
            let id = BenchmarkId::new(name, weighting.name());
            group.bench_with_input(id, mesh, |b, mesh| {
                b.iter(|| shade::mesh::normals::vertex_normals(black_box(mesh), weighting))
            });
        }
    }
    group.finish();
}

fn gpu_vertices(c: &mut Criterion) {
    let sphere = Mesh::builtin(BuiltinMesh::Sphere, 256);
    let mut group = c.benchmark_group("gpu_vertices");
    group.sample_size(20);
    group.throughput(Throughput::Elements(sphere.triangle_count() as u64));
    group.bench_function("smooth/sphere-256", |b| {
        b.iter(|| {
            shade::gpu::low_level::smooth_vertices(black_box(&sphere), NormalWeighting::Average)
        })
    });
    group.bench_function("facet/sphere-256", |b| {
        b.iter(|| shade::gpu::low_level::facet_vertices(black_box(&sphere)))
    });
    group.finish();
}

/// A 1280×720 image that looks like a render: a Phong-shaded disc with an anti-aliased rim
/// on a flat dark background, sRGB-encoded.
fn render_like_image() -> RgbaImage {
    let (w, h) = (1280u32, 720u32);
    let radius = 0.4 * h as f32;
    let light = glam::Vec3::new(2.0, 3.0, 4.0).normalize();
    let srgb = |linear: f32| (255.0 * linear.clamp(0.0, 1.0).powf(1.0 / 2.2) + 0.5) as u8;
    let background = [0.02f32, 0.02, 0.03];
    RgbaImage::from_fn(w, h, |x, y| {
        let px = (x as f32 + 0.5 - w as f32 / 2.0) / radius;
        let py = (h as f32 / 2.0 - y as f32 - 0.5) / radius;
        let r2 = px * px + py * py;
        let coverage = ((1.0 - r2.sqrt()) * radius + 0.5).clamp(0.0, 1.0);
        let n = glam::Vec3::new(px, py, (1.0 - r2.min(1.0)).sqrt());
        let diffuse = n.dot(light).max(0.0);
        let reflect = 2.0 * n.dot(light) * n - light;
        let specular = if diffuse > 0.0 {
            reflect.z.max(0.0).powf(32.0)
        } else {
            0.0
        };
        let mut rgba = [0u8, 0, 0, 255];
        for (i, k) in [0.8f32, 0.3, 0.2].into_iter().enumerate() {
            let lit = 0.1 * k + k * diffuse + 0.5 * specular;
            rgba[i] = srgb(coverage * lit + (1.0 - coverage) * background[i]);
        }
        image::Rgba(rgba)
    })
}

fn encode(image: &RgbaImage, compression: CompressionType, filter: FilterType) -> Vec<u8> {
    let mut bytes = Vec::new();
    PngEncoder::new_with_quality(&mut bytes, compression, filter)
        .write_image(
            image.as_raw(),
            image.width(),
            image.height(),
            image::ExtendedColorType::Rgba8,
        )
        .expect("PNG encodes");
    bytes
}

fn png(c: &mut Criterion) {
    let image = render_like_image();
    let settings = [
        ("fast-adaptive", CompressionType::Fast, FilterType::Adaptive),
        ("fast-nofilter", CompressionType::Fast, FilterType::NoFilter),
        ("fast-sub", CompressionType::Fast, FilterType::Sub),
        (
            "default-adaptive",
            CompressionType::Default,
            FilterType::Adaptive,
        ),
        ("best-adaptive", CompressionType::Best, FilterType::Adaptive),
    ];
    eprintln!("png_encode: raw RGBA8 1280x720 = {} bytes", image.len());
    for (name, compression, filter) in settings {
        let size = encode(&image, compression, filter).len();
        eprintln!("png_encode: {name:<17} {size:>9} bytes");
    }
    let size = shade::output::encode_png(&image)
        .expect("PNG encodes")
        .len();
    eprintln!("png_encode: {:<17} {size:>9} bytes", "shade-encode_png");
    let mut group = c.benchmark_group("png_encode");
    group.sampling_mode(SamplingMode::Flat);
    group.sample_size(10);
    group.throughput(Throughput::Bytes(image.len() as u64));
    for (name, compression, filter) in settings {
        group.bench_function(name, |b| {
            b.iter(|| encode(black_box(&image), compression, filter))
        });
    }
    group.bench_function("shade-encode_png", |b| {
        b.iter(|| shade::output::encode_png(black_box(&image)))
    });
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(2));
    targets = parse, meshes, normals, gpu_vertices, png
}
criterion_main!(benches);
