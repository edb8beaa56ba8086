//! The report's plots (PNG, drawn with plotters): error against cost with the Pareto front, and
//! error against triangle count with fitted convergence slopes.
//!
//! Text is drawn with a subset of DejaVu Sans compiled into the binary (`src/report/font/`, with
//! its licence), through plotters' `ab_glyph` feature: no system fonts or fontconfig needed.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use super::analysis::{cost_ms, fit_line, fit_points_by, group, pareto_front, Setup};
use super::metrics::QUANTISATION_RMSE;
use super::{ReportError, Row};

static FONT: &[u8] = include_bytes!("font/DejaVuSans-subset.ttf");
pub(super) const FONT_NAME: &str = "sans-serif";

/// Colours of flat, Gouraud and Phong.
const MODES: [(&str, RGBColor); 3] = [
    ("flat", RGBColor(214, 39, 40)),
    ("gouraud", RGBColor(31, 119, 180)),
    ("phong", RGBColor(44, 160, 44)),
];

/// Registers the built-in font with plotters (its registry is plotters' own; registering again
/// replaces the entry with the same font, so no once-flag of ours is needed).
pub(super) fn register_font() -> Result<(), ReportError> {
    plotters::style::register_font(FONT_NAME, FontStyle::Normal, FONT).map_err(|_| {
        ReportError::Plot {
            name: "font".into(),
            message: "the built-in font does not parse".into(),
        }
    })
}

pub(super) fn plot_error(name: &str, e: impl std::fmt::Display) -> ReportError {
    ReportError::Plot {
        name: name.to_string(),
        message: e.to_string(),
    }
}

/// The specular setup the plots show: Phong n = 32 if present, else the first specular one.
fn plotted_specular(rows: &[&Row]) -> Option<(String, Option<f64>)> {
    let specular: Vec<&&Row> = rows.iter().filter(|r| r.specular != "none").collect();
    specular
        .iter()
        .find(|r| r.specular == "phong" && r.n == Some(32.0))
        .or(specular.first())
        .map(|r| (r.specular.clone(), r.n))
}

/// Draws, for each tessellated surface at the most common image size,
/// `error-vs-time-<surface>.png` and `error-vs-triangles-<surface>.png` into `dir`; returns
/// the files written.
///
/// # Errors
/// [`ReportError::Plot`] if drawing or encoding fails.
pub fn draw_all(
    dir: &Path,
    rows: &[Row],
    findings: &super::analysis::Findings,
) -> Result<Vec<PathBuf>, ReportError> {
    let budget = findings.psnr_budget;
    register_font()?;
    let mut written = Vec::new();
    let mut surfaces: Vec<&str> = rows
        .iter()
        .map(|r| r.surface.as_str())
        .filter(|s| *s != "plane")
        .collect();
    surfaces.dedup();
    surfaces.sort_unstable();
    surfaces.dedup();
    for surface in surfaces {
        let of_surface: Vec<&Row> = rows.iter().filter(|r| r.surface == surface).collect();
        let Some(size) = most_common_size(&of_surface) else {
            continue;
        };
        let at_size: Vec<&Row> = of_surface
            .into_iter()
            .filter(|r| (r.width, r.height) == size)
            .collect();
        let Some(spec) = plotted_specular(&at_size) else {
            continue;
        };
        let path = dir.join(format!("error-vs-time-{surface}.png"));
        error_vs_time(&path, surface, &at_size, &spec, budget)?;
        written.push(path);
        let path = dir.join(format!("error-vs-triangles-{surface}.png"));
        error_vs_triangles(&path, surface, &at_size, &spec, budget)?;
        written.push(path);
    }
    Ok(written)
}

/// Encodes RGB `pixels` as PNG with the best compression, posterised to 32 levels a channel
/// (anti-aliased edges otherwise make thousands of colours), and writes it atomically.
fn write_png(path: &Path, size: (u32, u32), mut pixels: Vec<u8>) -> Result<(), ReportError> {
    use image::ImageEncoder as _;
    let name = path.display().to_string();
    for v in &mut pixels {
        *v = ((u16::from(*v) + 4) / 8 * 8).min(255) as u8;
    }
    let mut bytes = Vec::new();
    image::codecs::png::PngEncoder::new_with_quality(
        &mut bytes,
        image::codecs::png::CompressionType::Best,
        image::codecs::png::FilterType::Adaptive,
    )
    .write_image(&pixels, size.0, size.1, image::ExtendedColorType::Rgb8)
    .map_err(|e| plot_error(&name, e))?;
    crate::output::write_atomically(path, &bytes).map_err(|e| plot_error(&name, e))
}

/// Tick labels: 0.001, 0.5, 20, 5k, 1M.
pub(super) fn tick(v: &f64) -> String {
    let v = *v;
    if v >= 1e6 {
        format!("{}M", round_sig(v / 1e6))
    } else if v >= 1e3 {
        format!("{}k", round_sig(v / 1e3))
    } else {
        round_sig(v)
    }
}

fn round_sig(v: f64) -> String {
    let s = format!("{v:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_string()
}

fn most_common_size(rows: &[&Row]) -> Option<(u32, u32)> {
    let mut counts: Vec<((u32, u32), usize)> = Vec::new();
    for r in rows {
        match counts.iter_mut().find(|(s, _)| *s == (r.width, r.height)) {
            Some((_, c)) => *c += 1,
            None => counts.push(((r.width, r.height), 1)),
        }
    }
    counts.into_iter().max_by_key(|(_, c)| *c).map(|(s, _)| s)
}

fn light_setups(rows: &[&Row]) -> Vec<String> {
    let mut lights: Vec<String> = Vec::new();
    for r in rows {
        if !lights.contains(&r.lights) {
            lights.push(r.lights.clone());
        }
    }
    lights
}

fn material_label(spec: &(String, Option<f64>)) -> String {
    match spec.1 {
        Some(n) => format!("{} specular, n = {n}", spec.0),
        None => "diffuse".into(),
    }
}

fn error_vs_time(
    path: &Path,
    surface: &str,
    rows: &[&Row],
    spec: &(String, Option<f64>),
    budget: f64,
) -> Result<(), ReportError> {
    let name = path.display().to_string();
    let with_spec: Vec<&Row> = rows
        .iter()
        .copied()
        .filter(|r| r.specular == spec.0 && r.n == spec.1)
        .collect();
    let lights = light_setups(&with_spec);
    let (w, h) = (rows[0].width, rows[0].height);
    let title = format!(
        "RMSE against cost per frame, {surface}, {} at {w}x{h} (rings: Pareto front)",
        material_label(spec)
    );
    to_png(path, (440 * lights.len() as u32, 440), |root| {
        let body = titled(root, &title, &name)?;
        for (area, light) in body.split_evenly((1, lights.len())).iter().zip(&lights) {
            let setup: Vec<&Row> = rows
                .iter()
                .copied()
                .filter(|r| &r.lights == light && r.specular == spec.0 && r.n == spec.1)
                .collect();
            time_panel(area, light, &setup, budget, &name)?;
        }
        Ok(())
    })
}

/// Draws with `draw` into a white `size` bitmap and writes it to `path` ([`write_png`]).
pub(super) fn to_png(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(&DrawingArea<BitMapBackend<'_>, Shift>) -> Result<(), ReportError>,
) -> Result<(), ReportError> {
    let mut pixels = vec![255u8; size.0 as usize * size.1 as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut pixels, size).into_drawing_area();
        draw(&root)?;
        root.present()
            .map_err(|e| plot_error(&path.display().to_string(), e))?;
    }
    write_png(path, size, pixels)
}

pub(super) fn titled<'b>(
    root: &DrawingArea<BitMapBackend<'b>, Shift>,
    title: &str,
    name: &str,
) -> Result<DrawingArea<BitMapBackend<'b>, Shift>, ReportError> {
    let (top, body) = root.split_vertically(34);
    top.draw(&Text::new(
        title.to_string(),
        (12, 8),
        (FONT_NAME, 17).into_font().color(&BLACK),
    ))
    .map_err(|e| plot_error(name, e))?;
    Ok(body)
}

/// Logarithmic axis bounds around `values`, padded.
pub(super) fn log_range(values: impl Iterator<Item = f64>) -> std::ops::Range<f64> {
    let (lo, hi) = values
        .filter(|v| v.is_finite() && *v > 0.0)
        .fold((f64::INFINITY, 0.0_f64), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if !lo.is_finite() {
        return 0.1..1.0;
    }
    lo / 1.5..hi * 1.5
}

fn time_panel(
    area: &DrawingArea<BitMapBackend<'_>, Shift>,
    light: &str,
    rows: &[&Row],
    budget: f64,
    name: &str,
) -> Result<(), ReportError> {
    let err = |e: &dyn std::fmt::Display| plot_error(name, e);
    let x = log_range(rows.iter().map(|r| cost_ms(r)));
    let y = log_range(
        rows.iter()
            .map(|r| r.rmse)
            .chain([QUANTISATION_RMSE, 10f64.powf(-budget / 20.0)]),
    );
    let mut chart = ChartBuilder::on(area)
        .caption(light, (FONT_NAME, 18))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(62)
        .build_cartesian_2d(x.clone().log_scale(), y.log_scale())
        .map_err(|e| err(&e))?;
    let cost = if rows.iter().all(|r| r.gpu_ms.is_some()) {
        "GPU ms per frame"
    } else {
        "wall ms per frame"
    };
    chart
        .configure_mesh()
        .x_desc(cost)
        .y_desc("RMSE (linear)")
        .label_style((FONT_NAME, 13))
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .light_line_style(WHITE.mix(0.0))
        .draw()
        .map_err(|e| err(&e))?;
    reference_lines(&mut chart, x, budget, name)?;
    for (mode, color) in MODES {
        let mut points: Vec<(f64, f64, u64)> = rows
            .iter()
            .filter(|r| r.mode == mode)
            .map(|r| (cost_ms(r), r.rmse, r.triangles))
            .collect();
        points.sort_by_key(|p| p.2);
        let line: Vec<(f64, f64)> = points.iter().map(|p| (p.0, p.1)).collect();
        chart
            .draw_series(LineSeries::new(line.clone(), color.stroke_width(2)))
            .map_err(|e| err(&e))?
            .label(mode)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
            });
        chart
            .draw_series(line.iter().map(|p| Circle::new(*p, 3, color.filled())))
            .map_err(|e| err(&e))?;
    }
    let front: Vec<(f64, f64)> = pareto_front(rows)
        .iter()
        .map(|r| (cost_ms(r), r.rmse))
        .collect();
    chart
        .draw_series(LineSeries::new(
            front.clone(),
            BLACK.mix(0.5).stroke_width(1),
        ))
        .map_err(|e| err(&e))?;
    chart
        .draw_series(
            front
                .iter()
                .map(|p| Circle::new(*p, 7, BLACK.stroke_width(1))),
        )
        .map_err(|e| err(&e))?
        .label("Pareto front")
        .legend(|(x, y)| Circle::new((x + 10, y), 6, BLACK.stroke_width(1)));
    legend(&mut chart, name)
}

pub(super) type LogChart<'a, 'b> =
    ChartContext<'a, BitMapBackend<'b>, Cartesian2d<LogCoord<f64>, LogCoord<f64>>>;

/// The 8-bit floor and the PSNR budget as horizontal lines.
fn reference_lines(
    chart: &mut LogChart<'_, '_>,
    x: std::ops::Range<f64>,
    budget_db: f64,
    name: &str,
) -> Result<(), ReportError> {
    let budget = 10f64.powf(-budget_db / 20.0);
    let budget_label = format!("{budget_db} dB budget");
    for (level, label, color) in [
        (
            QUANTISATION_RMSE,
            "8-bit floor".to_string(),
            RGBColor(120, 120, 120),
        ),
        (budget, budget_label, RGBColor(230, 150, 0)),
    ] {
        chart
            .draw_series(LineSeries::new(
                vec![(x.start, level), (x.end, level)],
                color.stroke_width(1),
            ))
            .map_err(|e| plot_error(name, e))?
            .label(label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color));
    }
    Ok(())
}

/// The chart's legend, lower left.
fn legend<'a, 'b: 'a>(chart: &mut LogChart<'a, 'b>, name: &str) -> Result<(), ReportError> {
    legend_at(chart, SeriesLabelPosition::LowerLeft, name)
}

/// The chart's legend at `position`.
pub(super) fn legend_at<'a, 'b: 'a>(
    chart: &mut LogChart<'a, 'b>,
    position: SeriesLabelPosition,
    name: &str,
) -> Result<(), ReportError> {
    chart
        .configure_series_labels()
        .position(position)
        .label_font((FONT_NAME, 13))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.4))
        .draw()
        .map_err(|e| plot_error(name, e))
}

fn error_vs_triangles(
    path: &Path,
    surface: &str,
    rows: &[&Row],
    spec: &(String, Option<f64>),
    budget: f64,
) -> Result<(), ReportError> {
    let name = path.display().to_string();
    let lights = light_setups(rows);
    let (w, h) = (rows[0].width, rows[0].height);
    let title = format!(
        "RMSE against triangles, {surface} at {w}x{h}, top diffuse, bottom {}: lines the \
         interior (exact N.V >= 0.5), rings all covered pixels, dashed the fits",
        material_label(spec)
    );
    let groups = group(rows);
    to_png(path, (440 * lights.len() as u32, 800), |root| {
        let body = titled(root, &title, &name)?;
        let panels = body.split_evenly((2, lights.len()));
        for (row, material) in [("none".to_string(), None), spec.clone()]
            .iter()
            .enumerate()
        {
            for (col, light) in lights.iter().enumerate() {
                let setup = groups.iter().find(|(s, _)| {
                    &s.lights == light && s.specular == material.0 && s.n == n_label(material.1)
                });
                if let Some((s, g)) = setup {
                    let area = &panels[row * lights.len() + col];
                    triangles_panel(area, s, g, budget, &name)?;
                }
            }
        }
        Ok(())
    })
}

/// The exponent as [`Setup::n`] writes it.
fn n_label(n: Option<f64>) -> String {
    n.map_or_else(|| "-".to_string(), |n| format!("{n}"))
}

fn triangles_panel(
    area: &DrawingArea<BitMapBackend<'_>, Shift>,
    setup: &Setup,
    rows: &[&Row],
    budget: f64,
    name: &str,
) -> Result<(), ReportError> {
    let err = |e: &dyn std::fmt::Display| plot_error(name, e);
    let x = log_range(rows.iter().map(|r| r.triangles as f64));
    let y = log_range(
        rows.iter()
            .flat_map(|r| [r.rmse, r.rmse_interior])
            .chain([QUANTISATION_RMSE, 10f64.powf(-budget / 20.0)]),
    );
    let caption = if setup.is_diffuse() {
        format!("{}, diffuse", setup.lights)
    } else {
        format!("{}, {} n={}", setup.lights, setup.specular, setup.n)
    };
    let mut chart = ChartBuilder::on(area)
        .caption(caption, (FONT_NAME, 17))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(62)
        .build_cartesian_2d(x.clone().log_scale(), y.log_scale())
        .map_err(|e| err(&e))?;
    chart
        .configure_mesh()
        .x_desc("triangles")
        .y_desc("RMSE (linear)")
        .label_style((FONT_NAME, 13))
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .light_line_style(WHITE.mix(0.0))
        .draw()
        .map_err(|e| err(&e))?;
    reference_lines(&mut chart, x, budget, name)?;
    for (mode, color) in MODES {
        let series = |error: fn(&Row) -> f64| {
            let mut points: Vec<(f64, f64)> = rows
                .iter()
                .filter(|r| r.mode == mode)
                .map(|r| (r.triangles as f64, error(r)))
                .collect();
            points.sort_by(|a, b| a.0.total_cmp(&b.0));
            points
        };
        let interior = series(|r| r.rmse_interior);
        let fitted = fit_points_by(rows, mode, |r| r.rmse_interior);
        let fit = fit_line(&fitted);
        let label = match fit {
            Some((slope, _)) => format!("{mode}: slope {slope:.2}"),
            None => format!("{mode}: too few points"),
        };
        chart
            .draw_series(LineSeries::new(interior.clone(), color.stroke_width(2)))
            .map_err(|e| err(&e))?
            .label(label)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
            });
        chart
            .draw_series(interior.iter().map(|p| Circle::new(*p, 3, color.filled())))
            .map_err(|e| err(&e))?;
        chart
            .draw_series(
                series(|r| r.rmse)
                    .into_iter()
                    .map(|p| Circle::new(p, 4, color.stroke_width(1))),
            )
            .map_err(|e| err(&e))?;
        if let (Some((slope, intercept)), Some(first), Some(last)) =
            (fit, fitted.first(), fitted.last())
        {
            let at = |t: f64| (t, (slope * t.ln() + intercept).exp());
            chart
                .draw_series(DashedLineSeries::new(
                    vec![at(first.0), at(last.0)],
                    6,
                    4,
                    BLACK.mix(0.7).stroke_width(1),
                ))
                .map_err(|e| err(&e))?;
        }
    }
    legend(&mut chart, name)
}
