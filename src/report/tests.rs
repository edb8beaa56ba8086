//! `shade report`'s measurements (unit tests: they reach the report's private parts): on a small sweep, error falls with tessellation and the modes
//! rank as they should; the exact f64 reference agrees with the GPU's Phong shading on a finely
//! tessellated sphere and on the precision probe within the tolerances stated in
//! docs/report.md; and the outputs are complete.

use std::sync::OnceLock;

use crate::report::analytic::reference_image;
use crate::report::metrics::{error_figures, ErrorFigures, LinearImage, QUANTISATION_RMSE};
use crate::report::sweep::{scene, Case, LightSetup, Pass, SweepSpec, BACKGROUND_BYTES};
use crate::report::timing::Bench;
use crate::report::{analysis, plots, run_sweep, tables, Row};
use crate::scene::{BuiltinMesh, ShadingMode, SpecularForm};
use crate::HeadlessGpu;

/// Tolerance of the GPU's Phong mode against the exact reference where tessellation error is
/// negligible (docs/report.md states the same numbers): RMSE within 1.5 times the 8-bit rounding
/// floor, 99 % of pixels within 1/255, all but 0.1 % of them (isolated pixels on the rim) within
/// 4/255, silhouettes differing on at most 0.5 % of the pixels.
const RMSE_TOLERANCE: f64 = 1.5 * QUANTISATION_RMSE;
const P99_TOLERANCE: f64 = 1.0 / 255.0;
const MAX_TOLERANCE: f64 = 4.0 / 255.0;
const OVER_MAX_TOLERANCE: f64 = 0.001;
const SILHOUETTE_TOLERANCE: f64 = 0.005;

fn gpu() -> &'static HeadlessGpu {
    static GPU: OnceLock<HeadlessGpu> = OnceLock::new();
    GPU.get_or_init(|| HeadlessGpu::with_timestamps().unwrap_or_else(|e| panic!("{e}")))
}

/// The small sweep: the sphere at 8, 16 and 32 segments, every mode, diffuse and Phong n = 32,
/// directional and point+spot lights, 96×96.
fn small_sweep() -> &'static [Row] {
    static ROWS: OnceLock<Vec<Row>> = OnceLock::new();
    ROWS.get_or_init(|| {
        let spec = SweepSpec {
            passes: vec![Pass {
                surfaces: vec![BuiltinMesh::Sphere],
                segments: vec![8, 16, 32],
                modes: ShadingMode::ALL.to_vec(),
                speculars: vec![SpecularForm::Phong],
                exponents: vec![32.0],
                lights: vec![LightSetup::Directional, LightSetup::PointSpot],
                width: 96,
                height: 96,
            }],
            warm_frames: 1,
        };
        let bench = Bench::new(gpu()).unwrap_or_else(|e| panic!("{e}"));
        let rows = run_sweep(&spec, &bench, &mut |_| {}).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(rows.len() as u64, spec.row_count());
        rows
    })
}

fn rmse_of(rows: &[Row], lights: &str, specular: &str, mode: &str, segments: u32) -> f64 {
    rows.iter()
        .find(|r| {
            r.lights == lights && r.specular == specular && r.mode == mode && r.segments == segments
        })
        .unwrap_or_else(|| panic!("no row {lights} {specular} {mode} {segments}"))
        .rmse
}

#[test]
fn error_falls_with_tessellation_and_phong_beats_gouraud_beats_flat() {
    let rows = small_sweep();
    for lights in ["directional", "point+spot"] {
        for specular in ["none", "phong"] {
            for mode in ["gouraud", "phong", "flat"] {
                let e: Vec<f64> = [8, 16, 32]
                    .iter()
                    .map(|&s| rmse_of(rows, lights, specular, mode, s))
                    .collect();
                assert!(
                    e[0] > e[1] && e[1] > e[2],
                    "{lights} {specular} {mode}: RMSE does not fall with tessellation: {e:?}"
                );
            }
        }
        for segments in [8, 16, 32] {
            let [flat, gouraud, phong] =
                ["flat", "gouraud", "phong"].map(|m| rmse_of(rows, lights, "phong", m, segments));
            assert!(
                phong <= gouraud && gouraud <= flat,
                "{lights}, {segments} segments: want phong {phong} <= gouraud {gouraud} <= flat {flat}"
            );
        }
    }
    // Specular rows know how much highlight they show; the sphere's highlight at 8 segments is
    // lost by Gouraud shading and kept by Phong.
    let at8 = |mode: &str| {
        rows.iter()
            .find(|r| r.mode == mode && r.segments == 8 && r.specular == "phong")
            .and_then(|r| r.highlight)
            .unwrap()
    };
    assert!(at8("phong") > 0.8, "phong keeps {}", at8("phong"));
    assert!(at8("gouraud") < at8("phong"));
}

/// The GPU's Phong render of `case` on `surface` with `segments` against the exact reference,
/// and the reference itself.
fn gpu_against_reference(
    surface: BuiltinMesh,
    segments: u32,
    case: &Case,
    size: u32,
) -> (ErrorFigures, LinearImage, LinearImage) {
    let s = scene(surface, segments, ShadingMode::Phong, case, size, size);
    let gpu = gpu();
    let image = crate::render_image(&gpu.device, &gpu.queue, &s).unwrap_or_else(|e| panic!("{e}"));
    let actual = LinearImage::from_linear_rgba8(&image, BACKGROUND_BYTES);
    let reference = reference_image(&s).unwrap_or_else(|e| panic!("{e}"));
    (error_figures(&reference, &actual), reference, actual)
}

/// The fraction of the pixels covered in both images with a channel error over
/// [`MAX_TOLERANCE`].
fn over_max(reference: &LinearImage, actual: &LinearImage) -> f64 {
    let both =
        || (0..reference.pixels.len()).filter(|&i| reference.covered[i] && actual.covered[i]);
    let over = both()
        .filter(|&i| (reference.pixels[i] - actual.pixels[i]).abs().max_element() > MAX_TOLERANCE)
        .count();
    over as f64 / both().count().max(1) as f64
}

fn within_tolerance(reference: &LinearImage, actual: &LinearImage) -> Result<(), String> {
    let e = error_figures(reference, actual);
    let fails: Vec<String> = [
        (e.rmse, RMSE_TOLERANCE, "rmse"),
        (e.p99, P99_TOLERANCE, "p99"),
        (
            over_max(reference, actual),
            OVER_MAX_TOLERANCE,
            "over 4/255",
        ),
        (e.silhouette_fraction, SILHOUETTE_TOLERANCE, "silhouette"),
    ]
    .iter()
    .filter(|(v, limit, _)| v.is_nan() || v > limit)
    .map(|(v, limit, name)| format!("{name} {v:.5} > {limit:.5}"))
    .collect();
    if fails.is_empty() {
        Ok(())
    } else {
        Err(fails.join(", "))
    }
}

#[test]
fn reference_agrees_with_gpu_phong_on_a_fine_sphere() {
    for case in [
        Case {
            lights: LightSetup::PointSpot,
            specular: Some((SpecularForm::Phong, 32.0)),
        },
        Case {
            lights: LightSetup::Grazing,
            specular: Some((SpecularForm::BlinnPhong, 200.0)),
        },
    ] {
        let (e, reference, actual) = gpu_against_reference(BuiltinMesh::Sphere, 256, &case, 128);
        within_tolerance(&reference, &actual).unwrap_or_else(|m| panic!("{case:?}: {m} ({e:?})"));
        assert!(e.covered > 4000, "the sphere covers {} pixels", e.covered);
        // The check can fail: a reference with the exponent off by 25 % is out of tolerance.
        let mut wrong = scene(
            BuiltinMesh::Sphere,
            256,
            ShadingMode::Phong,
            &case,
            128,
            128,
        );
        wrong.materials[0].1.n *= 1.25;
        let wrong = reference_image(&wrong).unwrap();
        assert!(
            within_tolerance(&wrong, &actual).is_err(),
            "{case:?}: a wrong exponent went unnoticed"
        );
        assert_eq!(reference.width, 128);
    }
}

#[test]
fn precision_probe_is_within_rounding_at_large_exponents() {
    for form in SpecularForm::ALL {
        for lights in [LightSetup::Directional, LightSetup::PointSpot] {
            let case = Case {
                lights,
                specular: Some((form, 1000.0)),
            };
            let (e, reference, actual) = gpu_against_reference(BuiltinMesh::Plane, 1, &case, 96);
            within_tolerance(&reference, &actual)
                .unwrap_or_else(|m| panic!("{case:?}: {m} ({e:?})"));
            assert!(e.max <= 1.0 / 255.0, "{case:?}: max {}", e.max);
        }
    }
}

#[test]
fn findings_and_files_are_complete() {
    let rows = small_sweep();
    let findings = analysis::Findings::new(rows, analysis::PSNR_BUDGET);
    assert_eq!(
        findings.cheapest.len(),
        4,
        "one per light setup and material"
    );
    assert_eq!(findings.highlight_misses.len(), 2);
    let flat = findings
        .slopes
        .iter()
        .find(|s| s.mode == "flat" && s.setup.lights == "directional" && s.setup.is_diffuse())
        .and_then(|s| s.slope)
        .expect("a flat slope");
    assert!((-0.8..-0.3).contains(&flat), "flat slope {flat}");

    let scratch = tempfile::tempdir().unwrap();
    let dir = scratch.path();
    tables::write_files(dir, rows, &findings, "test adapter").unwrap();
    let csv = std::fs::read_to_string(dir.join("report.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    for column in [
        "surface",
        "mode",
        "specular",
        "n",
        "lights",
        "triangles",
        "width",
        "height",
        "rmse",
        "max",
        "p99",
        "psnr",
        "flip",
        "gpu_ms",
        "frame_ms",
    ] {
        assert!(header.contains(&column), "report.csv lacks {column}");
    }
    assert_eq!(csv.lines().count(), rows.len() + 1);
    assert!(csv
        .lines()
        .skip(1)
        .all(|l| l.split(',').count() == header.len()));
    let (back, adapter) = tables::read_rows(&dir.join("report.json")).unwrap();
    assert_eq!((back.len(), adapter.as_str()), (rows.len(), "test adapter"));
    assert_eq!(back[3].triangles, rows[3].triangles);
    let pngs = plots::draw_all(dir, rows, &findings).unwrap();
    assert_eq!(pngs.len(), 2);
    for p in &pngs {
        let img = image::open(p).unwrap();
        assert!(img.width() > 400 && img.height() > 300);
        assert!(std::fs::metadata(p).unwrap().len() < 150_000);
    }
    let md = std::fs::read_to_string(dir.join("findings.md")).unwrap();
    assert!(md.contains("Cheapest setting with PSNR >= 40 dB") && md.contains("test adapter"));
}

/// Texture rows: every filter is measured with finite figures; mipmapping beats the unfiltered
/// lookups where the checker is minified; and a reference with mirrored texture coordinates is
/// far from every filter's image (the comparison can fail).
#[test]
fn texture_filters_against_the_supersampled_reference() {
    use crate::report::filtering as texture;
    let bench = Bench::new(gpu()).unwrap_or_else(|e| panic!("{e}"));
    let rows = texture::run(&bench, 128, 96, 1).unwrap_or_else(|e| panic!("{e}"));
    println!("{}", texture::table(&rows));
    let by = |name: &str| rows.iter().find(|r| r.filter == name).unwrap();
    for r in &rows {
        assert!(
            r.rmse.is_finite() && r.psnr.is_finite() && r.frame_ms > 0.0,
            "{r:?}"
        );
    }
    assert!(by("trilinear").rmse_far < 0.5 * by("nearest").rmse_far);
    assert!(by("trilinear").rmse_far < 0.8 * by("bilinear").rmse_far);
    // Magnified, bilinear filtering is the reference's own reconstruction: within 8-bit
    // rounding; nearest shows its texel blocks.
    assert!(by("bilinear").rmse_near < 2.0 / 255.0);
    assert!(by("nearest").rmse_near > 10.0 * by("bilinear").rmse_near);
    // The reference converges: its own error is under half the best filter's.
    assert!(by("trilinear").reference_rmse < 0.5 * by("trilinear").rmse);
    // A reference with mirrored coordinates is caught.
    let (_, trilinear) = texture::filters().remove(3);
    let s = texture::scene(128, 96, trilinear, std::sync::Arc::new(texture::checker()));
    let image = crate::render_image(&gpu().device, &gpu().queue, &s).unwrap();
    let actual = LinearImage::from_linear_rgba8(&image, [0, 0, 0]);
    let right = error_figures(
        &texture::reference(&s, texture::SUPERSAMPLE, false),
        &actual,
    );
    let wrong = error_figures(&texture::reference(&s, texture::SUPERSAMPLE, true), &actual);
    assert!(
        (right.rmse - by("trilinear").rmse).abs() < 1e-3,
        "{}",
        right.rmse
    );
    assert!(
        wrong.rmse > 4.0 * right.rmse,
        "{} vs {}",
        wrong.rmse,
        right.rmse
    );
}

/// A [`Measurement`](crate::report::Measurement) written and read back is the same, and its
/// text holds the tables only when asked.
#[test]
fn a_measurement_survives_its_files() {
    let report = crate::report::Measurement {
        rows: small_sweep().to_vec(),
        adapter: "test adapter".into(),
        texture: Vec::new(),
        shadows: Vec::new(),
        blending: Vec::new(),
    };
    let scratch = tempfile::tempdir().unwrap();
    let written = report.write(scratch.path(), 35.0).unwrap();
    assert_eq!(written.len(), 5, "{written:?}");
    assert!(written.iter().all(|p| p.is_file()));
    let back = crate::report::Measurement::read(&scratch.path().join("report.json")).unwrap();
    assert_eq!(back.adapter, "test adapter");
    assert_eq!(back.rows.len(), report.rows.len());
    assert!(back.texture.is_empty() && back.shadows.is_empty());
    let (with, without) = (report.text(35.0, true), report.text(35.0, false));
    assert!(with.contains("frame_ms") && !without.contains("frame_ms"));
    assert!(without.contains("PSNR >= 35 dB"), "{without}");
}
