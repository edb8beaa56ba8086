//! The suite catches plausible shader bugs: every mutation in `shaders/mutations.txt` is planted
//! into the WGSL (a [`WgslFiles`] value each renderer is made with, no rebuild), a set of fast probes is
//! rendered with the mutated shaders, and at least one must differ from the f64 oracle beyond
//! 2/255. A mutation no probe catches survives, and this test fails naming it.
//!
//! The probes are planes (one quad, or 2×2 quads) seen from above or from below, under each kind
//! of light, in every shading mode, with vertex colours, lights behind the surface, 300 lights,
//! tone maps, the general shader, and texture maps on k_a, k_d and k_s (each its own texture and
//! transform); the oracle of each is `shade::lighting` in f64: per pixel (Phong), at each
//! polygon's centroid (flat), or interpolated from the vertices (Gouraud), the maps sampled per
//! pixel by `shade::texture::sample` and multiplying the ambient, diffuse and specular terms.

mod common;
#[path = "mutations/probes.rs"]
mod probes;

use common::plane_hit;
use glam::{DVec2, DVec3, Vec3Swizzles};
use probes::{probes, HALF};
use shade::gpu::low_level::WgslFiles;
use shade::gpu::Program;
use shade::lighting::{shade as shade_f64, tone_map};
use shade::mesh::Mesh;
use shade::scene::{Ambient, Material, MeshSource, Scene, ShadingMode};
use shade::texture::sample;

const MUTATIONS: &str = include_str!("../shaders/mutations.txt");
const TOLERANCE: f64 = 2.0;

/// One probe: a scene, the program it is drawn with, and the vertex colour of its quad.
pub struct Probe {
    pub name: &'static str,
    pub scene: Scene,
    pub program: Program,
    pub tint: DVec3,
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
        &shade::lighting::Model {
            ambient: &s.ambient,
            lights: &s.lights,
            material: &m,
            form: s.shading.specular,
        },
        at,
        n,
        s.camera.eye,
    );
    tone_map(c, s.image.tone_map)
}

/// The maps' values at world point `at` of the probe plane (the built-in plane's texture
/// coordinates), 1 for a factor without a map: k_a, k_d, k_s.
fn map_values(s: &Scene, at: DVec3) -> [DVec3; 3] {
    let m = s.materials[0].1;
    let uv = DVec2::new(at.x / HALF + 1.0, at.z / HALF + 1.0) * 0.5;
    [m.maps.ka, m.maps.kd, m.maps.ks]
        .map(|slot| slot.map_or(DVec3::ONE, |t| sample(&s.textures[t], uv, 0.0).truncate()))
}

/// The ambient, diffuse and specular terms of `probe` at `at` with normal `n`, without maps.
fn parts_at(probe: &Probe, at: DVec3, n: DVec3) -> [DVec3; 3] {
    let s = &probe.scene;
    let m = s.materials[0].1;
    let m = Material {
        ka: m.ka * probe.tint,
        kd: m.kd * probe.tint,
        ..m
    };
    let dark = Ambient {
        color: DVec3::ZERO,
        intensity: 0.0,
    };
    let only = |kd: DVec3, ks: DVec3| {
        let m = Material {
            ka: DVec3::ZERO,
            kd,
            ks,
            ..m
        };
        shade_f64(
            &shade::lighting::Model {
                ambient: &dark,
                lights: &s.lights,
                material: &m,
                form: s.shading.specular,
            },
            at,
            n,
            s.camera.eye,
        )
    };
    [
        s.ambient.radiance() * m.ka,
        only(m.kd, DVec3::ZERO),
        only(DVec3::ZERO, m.ks),
    ]
}

/// The terms multiplied by the maps at `at`, summed and tone mapped, as the fragment does.
fn combined(s: &Scene, parts: [DVec3; 3], at: DVec3) -> DVec3 {
    let maps = map_values(s, at);
    let c = parts[0] * maps[0] + parts[1] * maps[1] + parts[2] * maps[2];
    tone_map(c, s.image.tone_map)
}

/// The quad mesh of `probe` in world units.
fn probe_mesh(probe: &Probe) -> Mesh {
    match &probe.scene.objects[0].mesh {
        MeshSource::Builtin { shape, segments } => Mesh::builtin(*shape, *segments),
        MeshSource::Shared(m) => (*m.0).clone(),
        _ => unreachable!("probes are built in code"),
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
    let textured = !s.materials[0].1.maps.is_empty();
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
            let value = inside.map(|(ids, weights)| {
                let interpolated = || {
                    ids.iter()
                        .zip(weights)
                        .map(|(i, w)| normals[*i as usize] * w)
                        .sum::<DVec3>()
                        .normalize()
                };
                let centre = || {
                    let c = |v: f64| ((v + HALF) / cell).floor().mul_add(cell, cell / 2.0) - HALF;
                    DVec3::new(c(hit.x), 0.0, c(hit.z))
                };
                // Textured: the light where the mode evaluates it, the maps at the pixel.
                match (s.shading.mode, textured) {
                    (ShadingMode::Phong, false) => model_at(probe, hit, interpolated()),
                    (ShadingMode::Phong, true) => {
                        combined(s, parts_at(probe, hit, interpolated()), hit)
                    }
                    (ShadingMode::Gouraud, false) => ids
                        .iter()
                        .zip(weights)
                        .map(|(i, w)| colours[*i as usize] * w)
                        .sum(),
                    (ShadingMode::Gouraud, true) => {
                        let mut sum = [DVec3::ZERO; 3];
                        for (i, w) in ids.iter().zip(weights) {
                            let i = *i as usize;
                            let at = parts_at(probe, corners[i], normals[i]);
                            (0..3).for_each(|k| sum[k] += at[k] * w);
                        }
                        combined(s, sum, hit)
                    }
                    (ShadingMode::Flat, false) => model_at(probe, centre(), n),
                    (ShadingMode::Flat, true) => combined(s, parts_at(probe, centre(), n), hit),
                    (mode, _) => unreachable!("a mode the probes do not know: {mode:?}"),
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
fn render(wgsl: &WgslFiles, probe: &Probe) -> Result<image::RgbaImage, String> {
    let gpu = common::gpu();
    let options = shade::RendererOptions::for_encoding(probe.scene.image.encoding);
    let renderer = shade::gpu::low_level::renderer_with_wgsl(
        &gpu.device,
        options,
        probe.program.clone(),
        wgsl.clone(),
    )
    .map_err(|e| e.to_string())?;
    shade::gpu::ImageRenderer::new(&gpu.device, &gpu.queue, renderer)
        .render(&gpu.device, &gpu.queue, &probe.scene)
        .map_err(|e| e.to_string())
}

/// The first probe the current shaders fail, with why.
fn first_failure(wgsl: &WgslFiles, probes: &[(Probe, Vec<Option<DVec3>>)]) -> Option<String> {
    for (probe, oracle) in probes {
        match render(wgsl, probe) {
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
        let image =
            render(&WgslFiles::default(), probe).unwrap_or_else(|e| panic!("{}: {e}", probe.name));
        let (over, compared) = misses(&image, oracle);
        assert!(
            compared > 800,
            "{}: only {compared} pixels compared",
            probe.name
        );
        assert_eq!(over, 0, "{}: the real shaders miss the oracle", probe.name);
    }
    let list = common::parse_mutations(MUTATIONS, "shaders/mutations.txt");
    assert!(list.len() >= 25, "only {} mutations", list.len());
    let mut survivors = Vec::new();
    for m in &list {
        let original = common::wgsl_file(&m.file);
        assert_eq!(
            original.matches(m.from.as_str()).count(),
            1,
            "shaders/mutations.txt:{}: `{}` must occur exactly once in {}",
            m.line,
            m.from,
            m.file
        );
        let mutated = WgslFiles::default()
            .replace(&m.file, original.replacen(&m.from, &m.to, 1))
            .unwrap_or_else(|e| panic!("shaders/mutations.txt:{}: {e}", m.line));
        let caught = first_failure(&mutated, &probes);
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
