//! The probes of the WGSL mutation test: planes under each kind of light, in every mode, with
//! vertex colours, bent normals, back faces, many lights, tone maps and texture maps.

use std::sync::Arc;

use glam::{DVec2, DVec3};
use shade::gpu::Program;
use shade::mesh::Mesh;
use shade::scene::{
    Ambient, BuiltinMesh, Interpolation, Light, LightKind, Material, MeshSource, Scene,
    ShadingMode, SharedMesh, SpecularForm, ToneMap,
};
use shade::texture::{ColorSpace, Filter, Sampler, TextureImage, TextureMap, UvTransform, Wrap};

use super::common::{material, plane_scene, point};
use super::Probe;

/// Side of the probe quad in world units (it fills the view of the 4-unit-high camera).
pub const HALF: f64 = 4.0;

fn quad(
    lights: Vec<Light>,
    m: Material,
    form: SpecularForm,
    mode: ShadingMode,
    segments: u32,
) -> Scene {
    let mut s = plane_scene(lights, m, form, mode);
    (s.image.width, s.image.height) = (64, 48);
    s.camera.fov_y_deg = 50.0;
    s.objects[0].mesh = MeshSource::Builtin {
        shape: BuiltinMesh::Plane,
        segments,
    };
    s.objects[0].transform.scale = DVec3::splat(HALF);
    s.ambient = Ambient {
        color: DVec3::new(1.0, 0.8, 0.6),
        intensity: 0.1,
    };
    s
}

fn lit(ka: f64, kd: f64, ks: f64, n: f64) -> Material {
    material(ka, kd, ks, n)
}

fn spot(position: DVec3, direction: DVec3, cone: f64, inner: f64, color: DVec3) -> Light {
    Light::spot(position, direction, cone)
        .inner_cone(inner)
        .color(color)
}

fn directional(direction: DVec3, color: DVec3) -> Light {
    Light::directional(direction).color(color)
}

/// The scene seen from below (the quad's back face), with its lights mirrored below too.
fn from_below(mut s: Scene) -> Scene {
    s.camera.eye.y = -s.camera.eye.y;
    for l in &mut s.lights {
        match &mut l.kind {
            LightKind::Point { position, .. } => position.y = -position.y,
            LightKind::Spot {
                position,
                direction,
                ..
            } => {
                position.y = -position.y;
                direction.y = -direction.y;
            }
            LightKind::Directional { direction } => direction.y = -direction.y,
            _ => unreachable!("a light kind the probes do not mirror"),
        }
    }
    s
}

/// With a quad whose every vertex has colour `tint` (a second vertex buffer).
fn tinted(mut s: Scene, tint: DVec3) -> Scene {
    let MeshSource::Builtin { shape, segments } = s.objects[0].mesh else {
        unreachable!()
    };
    let mut mesh = Mesh::builtin(shape, segments);
    mesh.colors = Some(vec![tint.as_vec3(); mesh.positions.len()]);
    s.objects[0].mesh = MeshSource::Shared(SharedMesh::new(mesh));
    s
}

/// Lengths and tilts of the vertex normals of [`bent`], by vertex.
const BENT: [(f32, f32, f32); 4] = [
    (0.5, 0.5, 0.2),
    (3.0, -0.4, 0.3),
    (1.0, 0.3, -0.5),
    (2.0, -0.2, -0.3),
];

/// With a quad whose vertex normals are tilted apart and of different lengths.
fn bent(mut s: Scene) -> Scene {
    let mut mesh = Mesh::builtin(BuiltinMesh::Plane, 1);
    assert_eq!(mesh.positions.len(), BENT.len());
    mesh.normals = Some(
        BENT.iter()
            .map(|(len, x, z)| glam::Vec3::new(*x, 1.0, *z).normalize() * *len)
            .collect(),
    );
    s.objects[0].mesh = MeshSource::Shared(SharedMesh::new(mesh));
    s
}

/// With a map on each of k_a, k_d and k_s: 4 × 4 linear textures, each with its own channel
/// pattern and its own transform, sampled bilinearly without mipmaps (the probe magnifies them).
fn textured(mut s: Scene) -> Scene {
    let image = |seed: u32| {
        let texels = (0..16u32)
            .map(|i| {
                let (x, y) = (i % 4, i / 4);
                let c = |k: u32| (40 + ((x * (k + seed) + y * (3 + k * seed)) % 5) * 45) as u8;
                [c(1), c(2), c(3), 255]
            })
            .collect();
        Arc::new(TextureImage::new(4, 4, texels, ColorSpace::Linear))
    };
    let sampler = Sampler::default()
        .wrap_u(Wrap::Repeat)
        .wrap_v(Wrap::MirroredRepeat)
        .mag(Filter::Linear)
        .min(Filter::Linear)
        .mip(None);
    for (seed, rotation, scale, offset) in [
        (1, 0.0, DVec2::new(1.0, 1.0), DVec2::ZERO),
        (2, 0.4, DVec2::new(1.3, 0.8), DVec2::new(0.1, -0.2)),
        (3, -0.7, DVec2::new(0.7, 1.6), DVec2::new(-0.3, 0.25)),
    ] {
        s.textures.push(TextureMap {
            sampler,
            transform: UvTransform {
                offset,
                rotation,
                scale,
            },
            ..TextureMap::new(image(seed), "probe map")
        });
    }
    let maps = &mut s.materials[0].1.maps;
    (maps.ka, maps.kd, maps.ks) = (Some(0), Some(1), Some(2));
    s
}

pub fn probes() -> Vec<Probe> {
    let white = DVec3::ONE;
    let phong = |s: Scene| Probe {
        name: "",
        scene: s,
        program: Program::Lit,
    };
    let p = |x, y, z| DVec3::new(x, y, z);
    let mut out = Vec::new();
    let mut add = |name: &'static str, probe: Probe| out.push(Probe { name, ..probe });
    let many_kinds = vec![
        directional(p(-0.3, -1.0, -0.2), p(0.3, 0.2, 0.1)),
        directional(p(0.4, -1.0, 0.3), p(0.1, 0.2, 0.3)),
        point(p(1.5, 2.0, 0.5), p(0.5, 0.4, 0.3), [1.0, 0.1, 0.05]),
        point(p(-1.5, 1.5, -1.0), p(0.3, 0.5, 0.2), [1.0, 0.0, 0.1]),
        spot(
            p(0.5, 3.0, 0.0),
            p(0.1, -1.0, 0.1),
            30.0,
            20.0,
            p(0.3, 0.3, 0.6),
        ),
        spot(
            p(-1.0, 3.0, 1.0),
            p(-0.2, -1.0, 0.2),
            25.0,
            25.0,
            p(0.4, 0.2, 0.2),
        ),
    ];
    add(
        "point light, Phong specular, attenuation, ambient",
        phong(quad(
            // c1 < 1: near the light the bound f_at <= 1 holds the light back.
            vec![point(p(1.0, 2.0, 0.5), white, [0.3, 0.1, 0.05])],
            lit(0.3, 0.6, 0.4, 20.0),
            SpecularForm::Phong,
            ShadingMode::Phong,
            1,
        )),
    );
    add(
        "directional light, Blinn-Phong",
        phong(quad(
            vec![directional(p(-0.3, -1.0, -0.2), white)],
            lit(0.2, 0.7, 0.5, 40.0),
            SpecularForm::BlinnPhong,
            ShadingMode::Phong,
            1,
        )),
    );
    add(
        "spotlight with a soft edge",
        phong(quad(
            vec![spot(p(0.0, 3.0, 0.0), p(0.2, -1.0, 0.1), 35.0, 20.0, white)],
            lit(0.3, 0.7, 0.3, 15.0),
            SpecularForm::Phong,
            ShadingMode::Phong,
            1,
        )),
    );
    add(
        "spotlight with a hard edge, n = 0",
        phong(quad(
            vec![spot(
                p(0.5, 3.0, -0.5),
                p(-0.1, -1.0, 0.2),
                30.0,
                30.0,
                white,
            )],
            lit(0.3, 0.6, 0.2, 0.0),
            SpecularForm::Phong,
            ShadingMode::Phong,
            1,
        )),
    );
    add(
        "two lights of each kind (the loops)",
        phong(quad(
            many_kinds.clone(),
            lit(0.3, 0.6, 0.4, 20.0),
            SpecularForm::Phong,
            ShadingMode::Phong,
            1,
        )),
    );
    // Exactly one of a kind beside several of another (the buckets' sum once overflowed and
    // dropped the specular term).
    add(
        "one directional light and two point lights",
        phong(quad(
            vec![many_kinds[0], many_kinds[2], many_kinds[3]],
            lit(0.3, 0.6, 0.4, 20.0),
            SpecularForm::Phong,
            ShadingMode::Phong,
            1,
        )),
    );
    // Where each kind starts in the sorted list: counts that differ per kind (2, 3, 1), exactly
    // one of a kind before another, and a kind missing from the general shader's list.
    add(
        "two directional, three point lights and a spotlight",
        phong(quad(
            vec![
                many_kinds[0],
                many_kinds[1],
                many_kinds[2],
                many_kinds[3],
                point(p(0.2, 1.2, 1.5), p(0.2, 0.3, 0.4), [1.0, 0.2, 0.0]),
                many_kinds[4],
            ],
            lit(0.3, 0.6, 0.4, 20.0),
            SpecularForm::Phong,
            ShadingMode::Phong,
            1,
        )),
    );
    add(
        "one point light and a spotlight",
        phong(quad(
            vec![many_kinds[2], many_kinds[4]],
            lit(0.3, 0.6, 0.4, 20.0),
            SpecularForm::Phong,
            ShadingMode::Phong,
            1,
        )),
    );
    let mut general_no_point = phong(quad(
        vec![many_kinds[0], many_kinds[4]],
        lit(0.3, 0.6, 0.4, 20.0),
        SpecularForm::Phong,
        ShadingMode::Phong,
        1,
    ));
    general_no_point.program = Program::General;
    add(
        "a directional light and a spotlight, general shader",
        general_no_point,
    );
    let mut general_spot = phong(quad(
        vec![many_kinds[4]],
        lit(0.3, 0.6, 0.4, 20.0),
        SpecularForm::Phong,
        ShadingMode::Phong,
        1,
    ));
    general_spot.program = Program::General;
    add("a spotlight alone, general shader", general_spot);
    let mut general = phong(quad(
        many_kinds.clone(),
        lit(0.3, 0.6, 0.4, 20.0),
        SpecularForm::Phong,
        ShadingMode::Phong,
        1,
    ));
    general.program = Program::General;
    add("two lights of each kind, general shader", general);
    let mut general_one = phong(quad(
        vec![
            directional(p(-0.3, -1.0, -0.2), p(0.5, 0.4, 0.3)),
            point(p(1.0, 2.0, 0.5), p(0.4, 0.4, 0.4), [1.0, 0.1, 0.0]),
            spot(
                p(0.0, 3.0, 0.0),
                p(0.2, -1.0, 0.1),
                35.0,
                20.0,
                p(0.3, 0.3, 0.5),
            ),
        ],
        lit(0.3, 0.6, 0.4, 20.0),
        SpecularForm::BlinnPhong,
        ShadingMode::Phong,
        1,
    ));
    general_one.program = Program::General;
    add(
        "one light of each kind, general shader, Blinn-Phong",
        general_one,
    );
    add(
        "a light behind the surface: ambient only",
        phong(quad(
            vec![point(p(0.5, -2.0, 0.0), white, [1.0, 0.0, 0.0])],
            lit(0.6, 0.6, 1.0, 1.0),
            SpecularForm::Phong,
            ShadingMode::Phong,
            1,
        )),
    );
    // Lights 255, 256 (the first past the uniform array) and 299 lit, the rest dark.
    let mut lights: Vec<Light> = (0..300)
        .map(|_| point(p(0.0, 5.0, 0.0), DVec3::ZERO, [1.0, 0.0, 0.0]))
        .collect();
    lights[255] = point(p(-1.5, 1.5, 0.0), p(0.5, 0.0, 0.0), [1.0, 0.0, 0.0]);
    lights[256] = point(p(1.5, 1.5, 0.0), p(0.0, 0.5, 0.0), [1.0, 0.0, 0.0]);
    lights[299] = point(p(0.0, 1.5, 1.5), p(0.0, 0.0, 0.5), [1.0, 0.0, 0.0]);
    add(
        "300 lights: 255, 256 and 299 lit",
        phong(quad(
            lights,
            lit(0.3, 0.8, 0.0, 1.0),
            SpecularForm::Phong,
            ShadingMode::Phong,
            1,
        )),
    );
    let mut reinhard = quad(
        vec![point(p(1.0, 1.5, 0.5), p(3.0, 3.0, 3.0), [1.0, 0.0, 0.0])],
        lit(0.3, 0.7, 0.4, 10.0),
        SpecularForm::Phong,
        ShadingMode::Phong,
        1,
    );
    reinhard.image.tone_map = ToneMap::Reinhard;
    add("Reinhard's tone map", phong(reinhard));
    let bright = quad(
        vec![point(p(1.0, 1.0, 0.5), p(2.0, 2.0, 2.0), [1.0, 0.0, 0.0])],
        lit(0.3, 0.7, 0.4, 10.0),
        SpecularForm::Phong,
        ShadingMode::Phong,
        1,
    );
    add("clamped highlights", phong(bright));
    let near = vec![point(p(1.0, 1.5, 0.5), white, [1.0, 0.0, 0.05])];
    for (name, mode, segments) in [
        ("flat, 2×2 quads", ShadingMode::Flat, 2),
        ("Gouraud, one quad", ShadingMode::Gouraud, 1),
    ] {
        add(
            name,
            phong(quad(
                near.clone(),
                lit(0.3, 0.7, 0.4, 5.0),
                SpecularForm::Phong,
                mode,
                segments,
            )),
        );
    }
    // `interpolation = "screen"` (shaders/screen_space.wgsl): on a plane facing the camera the
    // screen-linear values are the perspective-correct ones, so the oracle is the same; a
    // conversion that forgets to divide (or to multiply) by w is off by the factor w = 4.
    for (name, mode) in [
        ("screen-space interpolation, Gouraud", ShadingMode::Gouraud),
        ("screen-space interpolation, Phong", ShadingMode::Phong),
    ] {
        let mut s = quad(
            near.clone(),
            lit(0.3, 0.7, 0.4, 5.0),
            SpecularForm::Phong,
            mode,
            1,
        );
        s.shading.interpolation = Interpolation::Screen;
        add(name, phong(s));
    }
    // Vertex normals tilted apart and of lengths 0.5 to 3: the picture must be that of the unit
    // normals, interpolated and normalised again per pixel.
    for (name, mode) in [
        (
            "normals of any length, interpolated, Phong",
            ShadingMode::Phong,
        ),
        ("normals of any length, Gouraud", ShadingMode::Gouraud),
    ] {
        let s = quad(
            near.clone(),
            lit(0.3, 0.7, 0.5, 8.0),
            SpecularForm::Phong,
            mode,
            1,
        );
        add(name, phong(bent(s)));
    }
    let s = quad(
        near.clone(),
        lit(0.3, 0.7, 0.5, 8.0),
        SpecularForm::Phong,
        ShadingMode::Phong,
        1,
    );
    add(
        "back face, normals interpolated, Phong",
        phong(from_below(bent(s))),
    );
    let tint = p(1.0, 0.5, 0.25);
    for (name, mode) in [
        ("vertex colours under a light, Phong", ShadingMode::Phong),
        (
            "vertex colours under a light, Gouraud",
            ShadingMode::Gouraud,
        ),
        ("vertex colours under a light, flat", ShadingMode::Flat),
    ] {
        let s = quad(
            near.clone(),
            lit(0.4, 0.7, 0.3, 5.0),
            SpecularForm::Phong,
            mode,
            2,
        );
        add(name, phong(tinted(s, tint)));
    }
    for (name, mode) in [
        ("back face, Phong", ShadingMode::Phong),
        ("back face, Gouraud", ShadingMode::Gouraud),
        ("back face, flat", ShadingMode::Flat),
    ] {
        let s = quad(
            near.clone(),
            lit(0.3, 0.7, 0.4, 5.0),
            SpecularForm::Phong,
            mode,
            2,
        );
        add(name, phong(from_below(s)));
    }
    for (name, mode) in [
        ("texture maps, Phong", ShadingMode::Phong),
        ("texture maps, Gouraud", ShadingMode::Gouraud),
        ("texture maps, flat", ShadingMode::Flat),
    ] {
        let s = quad(
            near.clone(),
            lit(0.6, 0.8, 0.7, 6.0),
            SpecularForm::Phong,
            mode,
            2,
        );
        add(name, phong(textured(s)));
    }
    out
}
