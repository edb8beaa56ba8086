//! What the rows say: convergence slopes, Pareto fronts, the cheapest setting that meets a PSNR
//! budget, the tessellations at which Gouraud loses a highlight, and the precision probe.

use std::collections::BTreeMap;

use serde::Serialize;

use super::metrics::QUANTISATION_RMSE;
use super::Row;

/// The error budget of the findings: PSNR 40 dB (RMSE 0.01).
pub const PSNR_BUDGET: f64 = 40.0;
/// Slopes are fitted to points whose RMSE is above this many times the 8-bit floor
/// ([`QUANTISATION_RMSE`]): below it the error stops falling with tessellation.
pub const FLOOR_FACTOR: f64 = 3.0;
/// A render has converged when its interior RMSE is within this many times the 8-bit floor.
pub const CONVERGED: f64 = 1.5;
/// A highlight counts as missed when less than this fraction of its peak is drawn.
pub const MISSED_HIGHLIGHT: f64 = 0.1;

/// The configuration of a row apart from mode and tessellation.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Serialize)]
pub struct Setup {
    /// Surface name.
    pub surface: String,
    /// Light setup name.
    pub lights: String,
    /// Specular form (`none` for the diffuse material).
    pub specular: String,
    /// Exponent as written in the tables (`-` for the diffuse material).
    pub n: String,
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
}

impl Setup {
    /// The setup of `row`.
    #[must_use]
    pub fn of(row: &Row) -> Setup {
        Setup {
            surface: row.surface.clone(),
            lights: row.lights.clone(),
            specular: row.specular.clone(),
            n: row.n.map_or_else(|| "-".to_string(), |n| format!("{n}")),
            width: row.width,
            height: row.height,
        }
    }

    /// Whether the material is diffuse.
    #[must_use]
    pub fn is_diffuse(&self) -> bool {
        self.specular == "none"
    }
}

/// The cost a row is ranked by: GPU time where measured, otherwise warm frame time.
#[must_use]
pub fn cost_ms(row: &Row) -> f64 {
    row.gpu_ms.unwrap_or(row.frame_ms)
}

/// A fitted convergence slope of one mode under one setup.
#[derive(Debug, Clone, Serialize)]
pub struct Slope {
    /// The setup.
    pub setup: Setup,
    /// The mode.
    pub mode: String,
    /// d log(RMSE) / d log(triangles), least squares.
    pub slope: Option<f64>,
    /// The same slope of the interior RMSE (away from the silhouette), over its points above
    /// the floor.
    pub interior: Option<f64>,
    /// Points of the interior fit.
    pub interior_points: usize,
    /// Points used (RMSE above [`FLOOR_FACTOR`] × the 8-bit floor).
    pub points: usize,
    /// Triangle counts of the first and last points used.
    pub triangles: (u64, u64),
}

/// The cheapest row of a setup that meets the budget.
#[derive(Debug, Clone, Serialize)]
pub struct Cheapest {
    /// The setup.
    pub setup: Setup,
    /// The row, if any meets the budget.
    pub row: Option<Row>,
    /// Per mode (flat, Gouraud, Phong) its cheapest row meeting the budget: costs closer than
    /// the machine's run-to-run noise make the overall choice a near tie.
    pub per_mode: Vec<(String, Option<Row>)>,
    /// The best PSNR of any row of the setup.
    pub best_psnr: f64,
}

/// Where Gouraud shading loses the highlight of a setup.
#[derive(Debug, Clone, Serialize)]
pub struct HighlightMiss {
    /// The setup.
    pub setup: Setup,
    /// Triangle counts at which less than [`MISSED_HIGHLIGHT`] of the peak is drawn.
    pub missed_at: Vec<u64>,
    /// The smallest triangle count from which on the highlight is never missed.
    pub kept_from: Option<u64>,
}

/// How often a mode's renders of fine meshes have gross pixels (a channel error over 0.1).
#[derive(Debug, Clone, Serialize)]
pub struct GrossCount {
    /// The mode.
    pub mode: String,
    /// Rows of tessellated surfaces whose interior RMSE is within [`CONVERGED`] times the 8-bit
    /// floor: meshes fine enough that tessellation no longer shows.
    pub rows: usize,
    /// Of those, rows with gross pixels.
    pub rows_with_gross: usize,
    /// The most gross pixels in one row.
    pub most: u64,
}

/// Everything the report concludes.
#[derive(Debug, Clone, Serialize)]
pub struct Findings {
    /// The budget, in dB.
    pub psnr_budget: f64,
    /// Whether costs are GPU times (all rows have them) or warm frame times.
    pub cost_is_gpu_time: bool,
    /// Per setup of the tessellated surfaces, the cheapest row meeting the budget.
    pub cheapest: Vec<Cheapest>,
    /// Convergence slopes per setup and mode.
    pub slopes: Vec<Slope>,
    /// Gouraud's lost highlights per specular setup.
    pub highlight_misses: Vec<HighlightMiss>,
    /// The rows of the precision probe (a flat square: no tessellation error).
    pub precision: Vec<Row>,
    /// For each specular setup, the Phong row at the finest tessellation: its error left over.
    pub finest_phong: Vec<Row>,
    /// Gross pixels per mode on fine meshes.
    pub gross: Vec<GrossCount>,
}

impl Findings {
    /// Analyses `rows` against a PSNR budget in dB.
    #[must_use]
    pub fn new(rows: &[Row], psnr_budget: f64) -> Findings {
        let (precision, tessellated): (Vec<&Row>, Vec<&Row>) =
            rows.iter().partition(|r| r.surface == "plane");
        let groups = group(&tessellated);
        Findings {
            psnr_budget,
            cost_is_gpu_time: rows.iter().all(|r| r.gpu_ms.is_some()),
            cheapest: groups
                .iter()
                .map(|(s, g)| cheapest(s, g, psnr_budget))
                .collect(),
            slopes: groups.iter().flat_map(|(s, g)| slopes(s, g)).collect(),
            highlight_misses: groups
                .iter()
                .filter(|(s, _)| !s.is_diffuse())
                .map(|(s, g)| highlight_miss(s, g))
                .collect(),
            gross: ["flat", "gouraud", "phong"]
                .into_iter()
                .map(|m| gross_count(&tessellated, m))
                .collect(),
            precision: precision.into_iter().cloned().collect(),
            finest_phong: groups
                .values()
                .filter_map(|g| {
                    g.iter()
                        .filter(|r| r.mode == "phong")
                        .max_by_key(|r| r.triangles)
                        .map(|r| (*r).clone())
                })
                .collect(),
        }
    }
}

fn gross_count(rows: &[&Row], mode: &str) -> GrossCount {
    let fine: Vec<&&Row> = rows
        .iter()
        .filter(|r| r.mode == mode && r.rmse_interior <= CONVERGED * QUANTISATION_RMSE)
        .collect();
    GrossCount {
        mode: mode.to_string(),
        rows: fine.len(),
        rows_with_gross: fine.iter().filter(|r| r.gross_px > 0).count(),
        most: fine.iter().map(|r| r.gross_px).max().unwrap_or(0),
    }
}

/// Rows grouped by setup, in a stable order.
#[must_use]
pub fn group<'a>(rows: &[&'a Row]) -> BTreeMap<Setup, Vec<&'a Row>> {
    let mut groups: BTreeMap<Setup, Vec<&Row>> = BTreeMap::new();
    for r in rows {
        groups.entry(Setup::of(r)).or_default().push(r);
    }
    groups
}

fn cheapest(setup: &Setup, rows: &[&Row], budget: f64) -> Cheapest {
    let best_of = |mode: Option<&str>| {
        rows.iter()
            .filter(|r| r.psnr >= budget && mode.is_none_or(|m| r.mode == m))
            .min_by(|a, b| cost_ms(a).total_cmp(&cost_ms(b)))
            .map(|r| (*r).clone())
    };
    Cheapest {
        setup: setup.clone(),
        row: best_of(None),
        per_mode: ["flat", "gouraud", "phong"]
            .into_iter()
            .map(|m| (m.to_string(), best_of(Some(m))))
            .collect(),
        best_psnr: rows.iter().map(|r| r.psnr).fold(f64::NAN, f64::max),
    }
}

fn slopes(setup: &Setup, rows: &[&Row]) -> Vec<Slope> {
    ["flat", "gouraud", "phong"]
        .into_iter()
        .filter_map(|mode| {
            if !rows.iter().any(|r| r.mode == mode) {
                return None;
            }
            let points = fit_points(rows, mode);
            let interior = fit_points_by(rows, mode, |r| r.rmse_interior);
            Some(Slope {
                setup: setup.clone(),
                mode: mode.to_string(),
                slope: fit_slope(&points),
                interior: fit_slope(&interior),
                interior_points: interior.len(),
                points: points.len(),
                triangles: (
                    points.first().map_or(0, |p| p.0 as u64),
                    points.last().map_or(0, |p| p.0 as u64),
                ),
            })
        })
        .collect()
}

/// The least-squares slope of log(error) against log(triangles) over `(triangles, error)`
/// points; `None` with fewer than three points.
#[must_use]
pub fn fit_slope(points: &[(f64, f64)]) -> Option<f64> {
    fit_line(points).map(|(slope, _)| slope)
}

/// The least-squares line `ln(error) = slope · ln(triangles) + intercept` over
/// `(triangles, error)` points: `(slope, intercept)`; `None` with fewer than three points.
#[must_use]
pub fn fit_line(points: &[(f64, f64)]) -> Option<(f64, f64)> {
    if points.len() < 3 {
        return None;
    }
    let logs: Vec<(f64, f64)> = points.iter().map(|(t, e)| (t.ln(), e.ln())).collect();
    least_squares(&logs)
}

/// The least-squares line `y = slope · x + intercept` through `(x, y)` points:
/// `(slope, intercept)`; `None` with fewer than two points or a single x.
#[must_use]
pub fn least_squares(points: &[(f64, f64)]) -> Option<(f64, f64)> {
    if points.len() < 2 {
        return None;
    }
    let n = points.len() as f64;
    let mx = points.iter().map(|p| p.0).sum::<f64>() / n;
    let my = points.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = points.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    (sxx > 0.0).then(|| {
        let slope = sxy / sxx;
        (slope, my - slope * mx)
    })
}

/// The points of `rows` of `mode` that slopes are fitted to: `(triangles, rmse)` above
/// [`FLOOR_FACTOR`] × the 8-bit floor, by triangle count.
#[must_use]
pub fn fit_points(rows: &[&Row], mode: &str) -> Vec<(f64, f64)> {
    fit_points_by(rows, mode, |r| r.rmse)
}

/// [`fit_points`] of another error figure.
#[must_use]
pub fn fit_points_by(rows: &[&Row], mode: &str, error: fn(&Row) -> f64) -> Vec<(f64, f64)> {
    let mut points: Vec<(f64, f64)> = rows
        .iter()
        .filter(|r| r.mode == mode && error(r) > FLOOR_FACTOR * QUANTISATION_RMSE)
        .map(|r| (r.triangles as f64, error(r)))
        .collect();
    points.sort_by(|a, b| a.0.total_cmp(&b.0));
    points
}

fn highlight_miss(setup: &Setup, rows: &[&Row]) -> HighlightMiss {
    let mut gouraud: Vec<&&Row> = rows.iter().filter(|r| r.mode == "gouraud").collect();
    gouraud.sort_by_key(|r| r.triangles);
    let missed = |r: &Row| r.highlight.is_some_and(|h| h < MISSED_HIGHLIGHT);
    let missed_at: Vec<u64> = gouraud
        .iter()
        .filter(|r| missed(r))
        .map(|r| r.triangles)
        .collect();
    let kept_from = gouraud.iter().rposition(|r| missed(r)).map_or(0, |i| i + 1);
    HighlightMiss {
        setup: setup.clone(),
        missed_at,
        kept_from: gouraud.get(kept_from).map(|r| r.triangles),
    }
}

/// The rows of `rows` on the Pareto front of cost against RMSE: none is both cheaper and more
/// accurate. Sorted by cost.
#[must_use]
pub fn pareto_front<'a>(rows: &[&'a Row]) -> Vec<&'a Row> {
    let mut sorted: Vec<&Row> = rows.to_vec();
    sorted.sort_by(|a, b| {
        cost_ms(a)
            .total_cmp(&cost_ms(b))
            .then(a.rmse.total_cmp(&b.rmse))
    });
    let mut front = Vec::new();
    let mut best = f64::INFINITY;
    for r in sorted {
        if r.rmse < best {
            best = r.rmse;
            front.push(r);
        }
    }
    front
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;

    #[test]
    fn error_halving_with_each_doubling_is_slope_minus_one() {
        let points = [(100.0, 0.08), (200.0, 0.04), (400.0, 0.02)];
        assert!((fit_slope(&points).unwrap() + 1.0).abs() < 1e-12);
    }

    pub(crate) fn row(
        mode: &str,
        triangles: u64,
        rmse: f64,
        ms: f64,
        highlight: Option<f64>,
    ) -> Row {
        Row {
            surface: "sphere".into(),
            mode: mode.into(),
            specular: "phong".into(),
            n: Some(32.0),
            ks: 0.4,
            lights: "directional".into(),
            segments: 0,
            triangles,
            vertices: 0,
            width: 64,
            height: 64,
            rmse,
            max: rmse,
            p99: rmse,
            psnr: -20.0 * rmse.log10(),
            rmse_interior: rmse,
            flip: None,
            covered: 1,
            gross_px: 0,
            silhouette_px: 0,
            silhouette: 0.0,
            highlight,
            gpu_ms: None,
            frame_ms: ms,
            first_ms: ms,
        }
    }

    #[test]
    fn front_budget_and_misses() {
        let rows = [
            row("flat", 100, 0.1, 1.0, Some(0.5)),
            row("gouraud", 100, 0.05, 1.2, Some(0.05)),
            row("gouraud", 400, 0.02, 2.0, Some(0.5)),
            row("gouraud", 1600, 0.01, 5.0, Some(0.02)),
            row("gouraud", 6400, 0.002, 9.0, Some(0.9)),
            row("phong", 400, 0.008, 3.0, Some(1.0)),
        ];
        let refs: Vec<&Row> = rows.iter().collect();
        let front: Vec<u64> = pareto_front(&refs).iter().map(|r| r.triangles).collect();
        assert_eq!(front, [100, 100, 400, 400, 6400]);
        let f = Findings::new(&rows, 40.0);
        let c = f.cheapest[0].row.as_ref().unwrap();
        assert_eq!((c.mode.as_str(), c.triangles), ("phong", 400));
        assert_eq!(f.highlight_misses[0].missed_at, [100, 1600]);
        assert_eq!(f.highlight_misses[0].kept_from, Some(6400));
        assert!(f
            .slopes
            .iter()
            .any(|s| s.mode == "gouraud" && s.points == 3));
    }
}
