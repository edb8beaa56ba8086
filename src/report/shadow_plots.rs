//! The shadow rows' plot: `shadows-error-vs-time.png`, per light kind the wrongly shadowed
//! pixels (top) and the RMSE against the exact image (bottom) against the cost of a frame that
//! draws its maps again, one line per filter through the map resolutions.

use std::path::{Path, PathBuf};

use plotters::prelude::*;

use super::plots::{
    legend_at, log_range, plot_error, register_font, tick, titled, to_png, FONT_NAME,
};
use super::shadows::{ShadowRow, KINDS, WRONG_BUDGET};
use super::ReportError;

/// Colours of the filters, by name; others grey.
fn filter_color(filter: &str) -> RGBColor {
    match filter {
        "hard" => RGBColor(214, 39, 40),
        "pcf3" => RGBColor(31, 119, 180),
        "pcf5" => RGBColor(44, 160, 44),
        _ => RGBColor(120, 120, 120),
    }
}

/// Shown in place of 0 % on the log axis of wrongly shadowed pixels.
const NONE_WRONG: f64 = 1e-3;

/// Draws `shadows-error-vs-time.png` into `dir` (nothing without rows); returns the files
/// written.
///
/// # Errors
/// [`ReportError::Plot`] if drawing or encoding fails.
pub fn draw(dir: &Path, rows: &[ShadowRow], budget_db: f64) -> Result<Vec<PathBuf>, ReportError> {
    let kinds: Vec<&str> = KINDS
        .into_iter()
        .filter(|k| rows.iter().any(|r| r.light == *k))
        .collect();
    if kinds.is_empty() {
        return Ok(Vec::new());
    }
    register_font()?;
    let path = dir.join("shadows-error-vs-time.png");
    let name = path.display().to_string();
    let (w, h) = (rows[0].width, rows[0].height);
    let title = format!(
        "Shadow maps against exact visibility at {w}x{h}: top wrongly shadowed pixels, bottom \
         RMSE, against a frame that draws its maps again (labels: map resolution)"
    );
    to_png(&path, (440 * kinds.len() as u32, 800), |root| {
        let body = titled(root, &title, &name)?;
        let panels = body.split_evenly((2, kinds.len()));
        for (i, kind) in kinds.iter().enumerate() {
            let of_kind: Vec<&ShadowRow> = rows.iter().filter(|r| r.light == *kind).collect();
            panel(&panels[i], kind, &of_kind, Figure::Wrong, budget_db, &name)?;
            panel(
                &panels[kinds.len() + i],
                kind,
                &of_kind,
                Figure::Rmse,
                budget_db,
                &name,
            )?;
        }
        Ok(())
    })?;
    Ok(vec![path])
}

#[derive(Clone, Copy)]
enum Figure {
    Wrong,
    Rmse,
}

impl Figure {
    fn of(self, r: &ShadowRow) -> f64 {
        match self {
            Figure::Wrong => (100.0 * r.wrong).max(NONE_WRONG),
            Figure::Rmse => r.rmse,
        }
    }
}

fn panel(
    area: &DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>,
    kind: &str,
    rows: &[&ShadowRow],
    figure: Figure,
    budget_db: f64,
    name: &str,
) -> Result<(), ReportError> {
    let err = |e: &dyn std::fmt::Display| plot_error(name, e);
    let (budget, budget_label, y_desc) = match figure {
        Figure::Wrong => (
            100.0 * WRONG_BUDGET,
            format!("{} % budget", 100.0 * WRONG_BUDGET),
            "wrongly shadowed pixels, %",
        ),
        Figure::Rmse => (
            10f64.powf(-budget_db / 20.0),
            format!("{budget_db} dB budget"),
            "RMSE (linear)",
        ),
    };
    let x = log_range(rows.iter().map(|r| r.redrawn_ms));
    let y = log_range(rows.iter().map(|r| figure.of(r)).chain([budget]));
    let mut chart = ChartBuilder::on(area)
        .caption(format!("{kind} light"), (FONT_NAME, 18))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(62)
        .build_cartesian_2d(x.clone().log_scale(), y.log_scale())
        .map_err(|e| err(&e))?;
    chart
        .configure_mesh()
        .x_desc("wall ms per frame, maps drawn again")
        .y_desc(y_desc)
        .label_style((FONT_NAME, 13))
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .light_line_style(WHITE.mix(0.0))
        .draw()
        .map_err(|e| err(&e))?;
    let orange = RGBColor(230, 150, 0);
    chart
        .draw_series(LineSeries::new(
            vec![(x.start, budget), (x.end, budget)],
            orange.stroke_width(1),
        ))
        .map_err(|e| err(&e))?
        .label(budget_label)
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], orange));
    let mut filters: Vec<&str> = Vec::new();
    for r in rows {
        if !filters.contains(&r.filter.as_str()) {
            filters.push(&r.filter);
        }
    }
    for filter in filters {
        let color = filter_color(filter);
        let mut points: Vec<(f64, f64, u32)> = rows
            .iter()
            .filter(|r| r.filter == filter)
            .map(|r| (r.redrawn_ms, figure.of(r), r.resolution))
            .collect();
        points.sort_by_key(|p| p.2);
        let line: Vec<(f64, f64)> = points.iter().map(|p| (p.0, p.1)).collect();
        chart
            .draw_series(LineSeries::new(line.clone(), color.stroke_width(2)))
            .map_err(|e| err(&e))?
            .label(filter.to_string())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
            });
        chart
            .draw_series(line.iter().map(|p| Circle::new(*p, 3, color.filled())))
            .map_err(|e| err(&e))?;
        if filter == "hard" {
            chart
                .draw_series(points.iter().map(|p| {
                    Text::new(
                        p.2.to_string(),
                        (p.0, p.1),
                        (FONT_NAME, 12).into_font().color(&BLACK),
                    )
                }))
                .map_err(|e| err(&e))?;
        }
    }
    legend_at(&mut chart, SeriesLabelPosition::UpperRight, name)
}
