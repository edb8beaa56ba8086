//! `shade report`'s shadow rows: shadow maps against the exact visibility of the analytic
//! reference converge with the map resolution for every light kind; a reference without shadows
//! is far from every shadowed image (the comparison can fail); the files, plot and findings are
//! complete, and `shade report --from` redoes them.

use crate::report::analytic::reference_image;
use crate::report::metrics::LinearImage;
use crate::report::shadows::{self, ShadowRow, ShadowSpec, KINDS};
use crate::report::sweep::BACKGROUND_BYTES;
use crate::report::timing::Bench;
use crate::report::{analysis, shadow_plots};
use crate::scene::{ShadowFilter, ShadowSettings};
use crate::HeadlessGpu;

fn spec() -> ShadowSpec {
    ShadowSpec {
        width: 160,
        height: 120,
        resolutions: vec![256, 2048],
        filters: vec![ShadowFilter::Hard, ShadowFilter::Pcf { kernel: 3 }],
    }
}

fn row<'r>(rows: &'r [ShadowRow], light: &str, filter: &str, resolution: u32) -> &'r ShadowRow {
    rows.iter()
        .find(|r| r.light == light && r.filter == filter && r.resolution == resolution)
        .unwrap_or_else(|| panic!("no row {light} {filter} {resolution}"))
}

#[test]
fn shadow_maps_converge_to_the_exact_visibility() {
    let gpu = HeadlessGpu::with_timestamps().unwrap_or_else(|e| panic!("{e}"));
    let bench = Bench::new(&gpu).unwrap_or_else(|e| panic!("{e}"));
    let spec = spec();
    let rows = shadows::run(&bench, &spec, 1, &mut |_| {}).unwrap_or_else(|e| panic!("{e}"));
    println!("{}", shadows::table(&rows));
    assert_eq!(rows.len(), spec.row_count());
    let pixels = u64::from(spec.width * spec.height);
    for r in &rows {
        assert!(
            r.rmse.is_finite() && r.psnr.is_finite() && r.redrawn_ms > 0.0 && r.frame_ms > 0.0,
            "{r:?}"
        );
        // The floor (shadows off against the exact unshadowed image) is the tessellated
        // silhouette and 8-bit rounding: high, and most pixels are judged.
        assert!(r.floor_psnr > 38.0 && r.judged_px > pixels / 2, "{r:?}");
        let layers = if r.light == "point" { 6 } else { 1 };
        assert_eq!(r.layers, layers, "{r:?}");
    }
    for kind in KINDS {
        for filter in ["hard", "pcf3"] {
            let (coarse, fine) = (
                row(&rows, kind, filter, 256),
                row(&rows, kind, filter, 2048),
            );
            assert!(
                fine.wrong < 0.6 * coarse.wrong && fine.rmse < coarse.rmse,
                "{kind} {filter}: 2048² is not nearer the exact visibility than 256²: \
                 {fine:?} {coarse:?}"
            );
        }
        // Measured at 160x120 on lavapipe: hard 2048² leaves 0.02–0.09 % of the pixels wrongly
        // shadowed, PCF 3 × 3 0.13–0.22 %.
        let hard = row(&rows, kind, "hard", 2048);
        assert!(hard.wrong < 1.5e-3, "{hard:?}");
        assert!(row(&rows, kind, "pcf3", 2048).wrong < 4e-3);
    }
    let finding = shadows::finding(&rows, analysis::PSNR_BUDGET);
    for kind in KINDS {
        assert!(finding.contains(&format!("{kind} light")), "{finding}");
    }

    let scratch = tempfile::tempdir().unwrap();
    let dir = scratch.path();
    shadows::write_files(dir, &rows).unwrap();
    let csv = std::fs::read_to_string(dir.join("shadows.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    for column in [
        "light",
        "filter",
        "resolution",
        "rmse",
        "psnr",
        "wrong",
        "redrawn_ms",
        "pass_ms",
        "unshadowed_ms",
    ] {
        assert!(header.contains(&column), "shadows.csv lacks {column}");
    }
    assert_eq!(csv.lines().count(), rows.len() + 1);
    assert!(csv
        .lines()
        .skip(1)
        .all(|l| l.split(',').count() == header.len()));
    let back: Vec<ShadowRow> =
        serde_json::from_str(&std::fs::read_to_string(dir.join("shadows.json")).unwrap()).unwrap();
    // serde_json reads floats back to within an ulp or so.
    assert_eq!(back.len(), rows.len());
    for (b, r) in back.iter().zip(&rows) {
        assert_eq!(
            (&b.light, &b.filter, b.resolution, b.wrong_px),
            (&r.light, &r.filter, r.resolution, r.wrong_px)
        );
        assert!((b.rmse - r.rmse).abs() < 1e-12 && (b.redrawn_ms - r.redrawn_ms).abs() < 1e-9);
    }
    let pngs = shadow_plots::draw(dir, &rows, analysis::PSNR_BUDGET).unwrap();
    assert_eq!(pngs.len(), 1);
    let img = image::open(&pngs[0]).unwrap();
    assert!(img.width() > 1000 && img.height() > 600);
    assert!(shadow_plots::draw(dir, &[], 40.0).unwrap().is_empty());
}

/// The comparison can fail: against the exact image of the same scene without shadows, a
/// shadowed frame (hard, 2048²) is wrong over its whole shadow, for every light kind.
#[test]
fn a_reference_without_shadows_is_caught() {
    let gpu = HeadlessGpu::new().unwrap_or_else(|e| panic!("{e}"));
    let (w, h) = (160, 120);
    let settings = ShadowSettings {
        resolution: 2048,
        filter: ShadowFilter::Hard,
        ..ShadowSettings::default()
    };
    for kind in KINDS {
        let lit = shadows::scene(shadows::light(kind, true), settings, w, h);
        let open = shadows::scene(shadows::light(kind, false), settings, w, h);
        let image = |s: &crate::scene::Scene| {
            let image = crate::render_image(&gpu.device, &gpu.queue, s).unwrap();
            LinearImage::from_linear_rgba8(&image, BACKGROUND_BYTES)
        };
        let (actual, floor) = (image(&lit), image(&open));
        let exact_open = reference_image(&open).unwrap();
        let exact = reference_image(&lit).unwrap();
        let (right, judged) = shadows::wrongly_shadowed(&exact, &actual, &exact_open, &floor);
        let (wrong, _) = shadows::wrongly_shadowed(&exact_open, &actual, &exact_open, &floor);
        let (right, wrong) = (right as f64 / judged as f64, wrong as f64 / judged as f64);
        assert!(
            right < 1.5e-3 && wrong > 0.02 && wrong > 20.0 * right,
            "{kind}: {right} wrong with the right reference, {wrong} with the unshadowed one"
        );
    }
}
