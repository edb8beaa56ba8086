//! The suite catches plausible shader bugs: every mutation in `shaders/mutations.txt` is planted
//! into the WGSL (through shade's hidden source override, no rebuild), a set of fast probes is
//! rendered with the mutated shaders, and at least one must differ from the f64 oracle beyond
//! 2/255. A mutation no probe catches survives, and this test fails naming it.
//!
//! The probes are planes (one quad, or 2×2 quads) seen from above or from below, under each kind
//! of light, in every shading mode, with vertex colours, lights behind the surface, 300 lights,
//! tone maps, and the general shader; the oracle of each is `shade::lighting` in f64: per pixel
//! (Phong), at each polygon's centroid (flat), or interpolated from the vertices (Gouraud).

mod common;

use common::{material, plane_hit, plane_scene, point};
use glam::{DVec3, Vec3Swizzles};
use shade::gpu::low_level::override_wgsl;
use shade::gpu::Program;
use shade::lighting::{shade as shade_f64, tone_map};
use shade::mesh::Mesh;
use shade::scene::{
    Ambient, Attenuation, BuiltinMesh, Light, Material, MeshSource, Scene, ShadingMode, SharedMesh,
    SpecularForm, ToneMap,
};

const MUTATIONS: &str = include_str!("../shaders/mutations.txt");
const TOLERANCE: f64 = 2.0;

/// One probe: a scene, the program it is drawn with, and the vertex colour of its quad.
struct Probe {
    name: &'static str,
    scene: Scene,
    program: Program,
    tint: DVec3,
}

/// Side of the probe quad in world units (it fills the view of the 4-unit-high camera).
const HALF: f64 = 4.0;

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
    Light::Spot {
        position,
        direction,
        cone_deg: cone,
        inner_cone_deg: inner,
        color,
        intensity: 1.0,
        attenuation: Attenuation::NONE,
    }
}

fn directional(direction: DVec3, color: DVec3) -> Light {
    Light::Directional {
        direction,
        color,
        intensity: 1.0,
    }
}

/// The scene seen from below (the quad's back face), with its lights mirrored below too.
fn from_below(mut s: Scene) -> Scene {
    s.camera.eye.y = -s.camera.eye.y;
    for l in &mut s.lights {
        match l {
            Light::Point { position, .. } => position.y = -position.y,
            Light::Spot {
                position,
                direction,
                ..
            } => {
                position.y = -position.y;
                direction.y = -direction.y;
            }
            Light::Directional { direction, .. } => direction.y = -direction.y,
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

fn probes() -> Vec<Probe> {
    let white = DVec3::ONE;
    let phong = |s: Scene| Probe {
        name: "",
        scene: s,
        program: Program::Lit,
        tint: DVec3::ONE,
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
        add(
            name,
            Probe {
                tint,
                ..phong(tinted(s, tint))
            },
        );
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
    out
}

/// The f64 value of `probe` at world point `at` with normal `n`.
fn model_at(probe: &Probe, at: DVec3, n: DVec3) -> DVec3 {
    let s = &probe.scene;
    let m = s.materials[0].1;
    let m = Material {
        ka: m.ka * probe.tint,
        kd: m.kd * probe.tint,
        ..m
    };
    let c = shade_f64(
        &s.ambient,
        &s.lights,
        &m,
        s.shading.specular,
        at,
        n,
        s.camera.eye,
    );
    tone_map(c, s.image.tone_map)
}

/// The quad mesh of `probe` in world units.
fn probe_mesh(probe: &Probe) -> Mesh {
    match &probe.scene.objects[0].mesh {
        MeshSource::Builtin { shape, segments } => Mesh::builtin(*shape, *segments),
        MeshSource::Shared(m) => (*m.0).clone(),
        MeshSource::File(_) => unreachable!("probes are built in code"),
    }
}

/// The oracle of every pixel of `probe`, `None` where a pixel lies within reach of a polygon or
/// triangle edge (either side may own it).
fn oracle(probe: &Probe) -> Vec<Option<DVec3>> {
    let s = &probe.scene;
    let mesh = probe_mesh(probe);
    let n = if s.camera.eye.y > 0.0 {
        DVec3::Y
    } else {
        -DVec3::Y
    };
    let corners: Vec<DVec3> = mesh.positions.iter().map(|p| p.as_dvec3() * HALF).collect();
    // Unit vertex normals: the mesh's own where it has them (seen from below, turned over).
    let normals: Vec<DVec3> = match &mesh.normals {
        Some(given) => given
            .iter()
            .map(|g| g.as_dvec3().normalize() * n.y)
            .collect(),
        None => vec![n; corners.len()],
    };
    let colours: Vec<DVec3> = corners
        .iter()
        .zip(&normals)
        .map(|(p, n)| model_at(probe, *p, *n))
        .collect();
    // Polygons are quads of side `cell`; flat shading evaluates the model at their centres.
    let segments = f64::from(u32::try_from(mesh.polygon_count()).unwrap()).sqrt();
    let cell = 2.0 * HALF / segments;
    let margin = 0.02;
    let (w, h) = (s.image.width, s.image.height);
    let mut out = Vec::with_capacity((w * h) as usize);
    for y in 0..h {
        for x in 0..w {
            let hit = plane_hit(s, x, y);
            // The triangle that holds the pixel well inside it, with its barycentric weights.
            let inside = mesh.triangles().find_map(|[a, b, c]| {
                let [pa, pb, pc] = [a, b, c].map(|i| corners[i as usize].xz());
                let p = hit.xz();
                let area = (pb - pa).perp_dot(pc - pa);
                let wa = (pb - p).perp_dot(pc - p) / area;
                let wb = (pc - p).perp_dot(pa - p) / area;
                let wc = 1.0 - wa - wb;
                (wa > margin && wb > margin && wc > margin).then_some(([a, b, c], [wa, wb, wc]))
            });
            let value = inside.map(|(ids, weights)| match s.shading.mode {
                ShadingMode::Phong => {
                    let interpolated: DVec3 = ids
                        .iter()
                        .zip(weights)
                        .map(|(i, w)| normals[*i as usize] * w)
                        .sum();
                    model_at(probe, hit, interpolated.normalize())
                }
                ShadingMode::Gouraud => ids
                    .iter()
                    .zip(weights)
                    .map(|(i, w)| colours[*i as usize] * w)
                    .sum(),
                ShadingMode::Flat => {
                    let centre =
                        |v: f64| ((v + HALF) / cell).floor().mul_add(cell, cell / 2.0) - HALF;
                    model_at(probe, DVec3::new(centre(hit.x), 0.0, centre(hit.z)), n)
                }
            });
            out.push(value);
        }
    }
    out
}

/// Pixels of `image` beyond [`TOLERANCE`] from the oracle (of those it defines), and how many it
/// compared.
fn misses(image: &image::RgbaImage, oracle: &[Option<DVec3>]) -> (usize, usize) {
    let mut over = 0;
    let mut compared = 0;
    for (p, want) in image.pixels().zip(oracle) {
        let Some(want) = want else { continue };
        compared += 1;
        let delta = (0..3)
            .map(|i| (f64::from(p[i]) - want[i].clamp(0.0, 1.0) * 255.0).abs())
            .fold(0.0, f64::max);
        if delta > TOLERANCE {
            over += 1;
        }
    }
    (over, compared)
}

/// Renders `probe`; `Err` names what went wrong (an invalid shader, a GPU error).
fn render(probe: &Probe) -> Result<image::RgbaImage, String> {
    let gpu = common::gpu();
    let options = shade::RendererOptions::for_encoding(probe.scene.image.encoding);
    let renderer = shade::Renderer::with_program(&gpu.device, options, probe.program.clone())
        .map_err(|e| e.to_string())?;
    shade::gpu::ImageRenderer::new(&gpu.device, &gpu.queue, renderer)
        .render(&gpu.device, &gpu.queue, &probe.scene)
        .map_err(|e| e.to_string())
}

/// The first probe the current shaders fail, with why.
fn first_failure(probes: &[(Probe, Vec<Option<DVec3>>)]) -> Option<String> {
    for (probe, oracle) in probes {
        match render(probe) {
            Err(e) => {
                return Some(format!(
                    "{}: {}",
                    probe.name,
                    e.lines().next().unwrap_or("")
                ))
            }
            Ok(image) => {
                let (over, compared) = misses(&image, oracle);
                if over > 0 {
                    return Some(format!("{}: {over} of {compared} pixels off", probe.name));
                }
            }
        }
    }
    None
}

struct Mutation {
    line: usize,
    file: String,
    from: String,
    to: String,
    what: String,
    equivalent: Option<String>,
}

fn mutations() -> Vec<Mutation> {
    MUTATIONS
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'))
        .map(|(i, l)| {
            let parts: Vec<&str> = l.split(" | ").map(str::trim).collect();
            assert!(
                parts.len() == 4 || parts.len() == 5,
                "shaders/mutations.txt:{}: FILE | TEXT | MUTATED | WHAT [| equivalent: WHY]",
                i + 1
            );
            Mutation {
                line: i + 1,
                file: parts[0].to_owned(),
                from: parts[1].to_owned(),
                to: parts[2].to_owned(),
                what: parts[3].to_owned(),
                equivalent: parts.get(4).map(|e| {
                    e.strip_prefix("equivalent:")
                        .expect("`equivalent: WHY`")
                        .trim()
                        .to_owned()
                }),
            }
        })
        .collect()
}

fn file_text(name: &str) -> &'static str {
    shade::gpu::low_level::WGSL_FILES
        .iter()
        .find(|(n, _)| *n == name)
        .unwrap_or_else(|| panic!("no WGSL file {name}"))
        .1
}

#[test]
fn every_planted_shader_bug_is_caught() {
    let start = std::time::Instant::now();
    let probes: Vec<(Probe, Vec<Option<DVec3>>)> = probes()
        .into_iter()
        .map(|p| {
            let o = oracle(&p);
            (p, o)
        })
        .collect();
    // The probes pass on the real shaders, and each compares enough pixels.
    for (probe, oracle) in &probes {
        let image = render(probe).unwrap_or_else(|e| panic!("{}: {e}", probe.name));
        let (over, compared) = misses(&image, oracle);
        assert!(
            compared > 800,
            "{}: only {compared} pixels compared",
            probe.name
        );
        assert_eq!(over, 0, "{}: the real shaders miss the oracle", probe.name);
    }
    let list = mutations();
    assert!(list.len() >= 25, "only {} mutations", list.len());
    let mut survivors = Vec::new();
    for m in &list {
        let original = file_text(&m.file);
        assert_eq!(
            original.matches(m.from.as_str()).count(),
            1,
            "shaders/mutations.txt:{}: `{}` must occur exactly once in {}",
            m.line,
            m.from,
            m.file
        );
        override_wgsl(&m.file, Some(original.replacen(&m.from, &m.to, 1)));
        let caught = first_failure(&probes);
        override_wgsl(&m.file, None);
        match (&caught, &m.equivalent) {
            (None, None) => survivors.push(format!(
                "shaders/mutations.txt:{}: {} ({}: `{}` → `{}`) survived every probe",
                m.line, m.what, m.file, m.from, m.to
            )),
            (Some(by), Some(why)) => survivors.push(format!(
                "shaders/mutations.txt:{}: marked equivalent ({why}) but {by}",
                m.line
            )),
            _ => {}
        }
        eprintln!(
            "{:>3}: {:<64} {}",
            m.line,
            m.what,
            caught.as_deref().unwrap_or("(survived)")
        );
    }
    eprintln!(
        "{} mutations, {} probes, {:.1} s",
        list.len(),
        probes.len(),
        start.elapsed().as_secs_f64()
    );
    assert!(survivors.is_empty(), "{}", survivors.join("\n"));
}
