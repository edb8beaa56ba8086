//! The suite catches plausible shader bugs: every mutation in `shaders/mutations.txt` is planted
//! into the WGSL (a [`WgslFiles`] value each renderer is made with, no rebuild), a set of fast probes is
//! rendered with the mutated shaders, and at least one must leave the bound of the f64 reference
//! (`shade::reference`) somewhere. A mutation no probe catches survives, and this test fails
//! naming it.
//!
//! The probes are planes (one quad, or 2×2 quads) seen from above or from below, under each kind
//! of light, in every shading mode, with vertex colours, lights behind the surface, 300 lights,
//! tone maps, the general shader, and texture maps on k_a, k_d and k_s (each its own texture and
//! transform). A probe's pixel is caught beyond the reference's derived bound, or, on an
//! interior pixel, beyond [`TOLERANCE`] of its value: the 2/255 the probes were held to when they
//! had an oracle of their own (where the bound is looser, as texture filtering's may be).

mod common;
#[path = "mutations/probes.rs"]
mod probes;

use probes::probes;
use shade::gpu::low_level::WgslFiles;
use shade::gpu::Program;
use shade::reference::Reference;
use shade::scene::Scene;

const MUTATIONS: &str = include_str!("../shaders/mutations.txt");
/// The tolerance (1/255) the probes' own oracle held pixels to.
const TOLERANCE: f64 = 2.0;

/// One probe: a scene and the program it is drawn with (the type `probes.rs` builds).
pub struct Probe {
    pub name: &'static str,
    pub scene: Scene,
    pub program: Program,
}

/// Pixels of `image` beyond the reference's bound, or beyond [`TOLERANCE`] of its value on an
/// interior pixel ([`common::Matched`]), and how many were compared.
fn misses(image: &image::RgbaImage, reference: &Reference) -> (usize, u64) {
    let m = common::Matched::of(image, reference, TOLERANCE);
    (m.over(), m.bound.compared)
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
fn first_failure(wgsl: &WgslFiles, probes: &[(Probe, Reference)]) -> Option<String> {
    for (probe, reference) in probes {
        match render(wgsl, probe) {
            Err(e) => {
                return Some(format!(
                    "{}: {}",
                    probe.name,
                    e.lines().next().unwrap_or("")
                ))
            }
            Ok(image) => {
                let (over, compared) = misses(&image, reference);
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
    let probes: Vec<(Probe, Reference)> = probes()
        .into_iter()
        .map(|p| {
            let r = common::reference_of(&p.scene);
            (p, r)
        })
        .collect();
    // The probes pass on the real shaders, and each compares enough interior pixels.
    for (probe, reference) in &probes {
        let image =
            render(&WgslFiles::default(), probe).unwrap_or_else(|e| panic!("{}: {e}", probe.name));
        let m = common::Matched::of(&image, reference, TOLERANCE);
        assert!(
            m.tolerance.compared > 800,
            "{}: only {} interior pixels compared",
            probe.name,
            m.tolerance.compared
        );
        assert_eq!(
            m.over(),
            0,
            "{}: the real shaders miss the reference: {}",
            probe.name,
            m.describe()
        );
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
