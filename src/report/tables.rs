//! The report's text outputs: the table, `report.csv`, `report.json` and `findings.md`.

use std::fmt::Write as _;
use std::path::Path;

use super::analysis::{Findings, Setup, FLOOR_FACTOR, MISSED_HIGHLIGHT};
use super::metrics::QUANTISATION_RMSE;
use super::{ReportError, Row};

/// The CSV header, one column per [`Row`] field, in order (a test checks them against `Row`).
pub const CSV_HEADER: &str = "surface,mode,specular,n,ks,lights,segments,triangles,vertices,\
width,height,rmse,max,p99,psnr,rmse_interior,flip,covered,gross_px,silhouette_px,silhouette,highlight,gpu_ms,frame_ms,\
first_ms";

/// The whole CSV file: the header, then one line per row, written by the `csv` crate from
/// [`Row`]'s `Serialize` (a `None` figure is an empty field).
#[must_use]
pub fn csv(rows: &[Row]) -> String {
    let mut w = csv::WriterBuilder::new()
        .has_headers(false)
        .from_writer(Vec::new());
    w.write_record(CSV_HEADER.split(','))
        .and_then(|()| rows.iter().try_for_each(|r| w.serialize(r)))
        .expect("writing CSV into memory cannot fail");
    String::from_utf8(w.into_inner().expect("an in-memory writer flushes"))
        .expect("the CSV of rows is UTF-8")
}

/// The JSON document: adapter, rows and findings.
#[must_use]
pub fn json(rows: &[Row], findings: &Findings, adapter: &str) -> String {
    let doc = serde_json::json!({
        "adapter": adapter,
        "flip": cfg!(feature = "flip"),
        "quantisation_rmse": QUANTISATION_RMSE,
        "rows": rows,
        "findings": findings,
    });
    serde_json::to_string_pretty(&doc).unwrap_or_default()
}

fn ms(v: Option<f64>) -> String {
    v.map_or_else(|| "-".into(), |v| format!("{v:.3}"))
}

/// The table of every row, for stdout.
#[must_use]
pub fn table(rows: &[Row]) -> String {
    let mut out =
        format!(
        "{:<8}{:<8}{:<12}{:>6} {:<12}{:>8}{:>9}{:>10}{:>9}{:>9}{:>7}{:>7}{:>6}{:>9}{:>9}{:>9}\n",
        "surface", "mode", "specular", "n", "lights", "size", "tris", "rmse", "max", "p99",
        "psnr", "flip", "hl", "gpu_ms", "frame_ms", "first_ms"
    );
    for r in rows {
        let _ = writeln!(
            out,
            "{:<8}{:<8}{:<12}{:>6} {:<12}{:>8}{:>9}{:>10.5}{:>9.4}{:>9.4}{:>7.1}{:>7}{:>6}{:>9}{:>9.3}{:>9.1}",
            r.surface,
            r.mode,
            r.specular,
            r.n.map_or_else(|| "-".into(), |n| format!("{n}")),
            r.lights,
            format!("{}x{}", r.width, r.height),
            r.triangles,
            r.rmse,
            r.max,
            r.p99,
            r.psnr,
            r.flip.map_or_else(|| "-".into(), |f| format!("{f:.3}")),
            r.highlight.map_or_else(|| "-".into(), |h| format!("{h:.2}")),
            ms(r.gpu_ms),
            r.frame_ms,
            r.first_ms
        );
    }
    out
}

fn setup_cells(s: &Setup) -> String {
    let material = if s.is_diffuse() {
        "diffuse".to_string()
    } else {
        format!("{} n={}", s.specular, s.n)
    };
    format!(
        "{} | {} | {} | {}x{}",
        s.surface, s.lights, material, s.width, s.height
    )
}

/// The findings as Markdown: budget, lost highlights, slopes, precision.
#[must_use]
pub fn findings_markdown(f: &Findings, adapter: &str) -> String {
    let cost = if f.cost_is_gpu_time {
        "GPU time per frame (timestamp queries)"
    } else {
        "warm wall time per frame (render + readback)"
    };
    let mut md = format!("Measured on: {adapter}. Costs are {cost}.\n\n");
    let _ = writeln!(
        md,
        "### Cheapest setting with PSNR >= {} dB\n\n\
         Per mode: segments, triangles, cost in ms of its cheapest setting meeting the budget \
         (- where none does).\n\n\
         | surface | lights | material | size | cheapest | PSNR dB | flat | gouraud | phong |\n\
         |---|---|---|---|---|---|---|---|---|",
        f.psnr_budget
    );
    for c in &f.cheapest {
        let cell = |r: &Option<Row>| {
            r.as_ref().map_or_else(
                || "-".to_string(),
                |r| {
                    format!(
                        "{} / {} / {:.2}",
                        r.segments,
                        r.triangles,
                        super::analysis::cost_ms(r)
                    )
                },
            )
        };
        let (best, psnr) = match &c.row {
            Some(r) => (
                format!("**{}** {}", r.mode, cell(&c.row)),
                format!("{:.1}", r.psnr),
            ),
            None => ("none".to_string(), format!("best {:.1}", c.best_psnr)),
        };
        let modes: Vec<String> = c.per_mode.iter().map(|(_, r)| cell(r)).collect();
        let _ = writeln!(
            md,
            "| {} | {best} | {psnr} | {} |",
            setup_cells(&c.setup),
            modes.join(" | ")
        );
    }
    let _ = writeln!(
        md,
        "\n### Gouraud's lost highlights (less than {:.0} % of the peak drawn)\n\n\
         | surface | lights | material | size | missed at triangles | never missed from |\n\
         |---|---|---|---|---|---|",
        MISSED_HIGHLIGHT * 100.0
    );
    for h in &f.highlight_misses {
        let missed: Vec<String> = h.missed_at.iter().map(u64::to_string).collect();
        let _ = writeln!(
            md,
            "| {} | {} | {} |",
            setup_cells(&h.setup),
            if missed.is_empty() {
                "never".to_string()
            } else {
                missed.join(", ")
            },
            h.kept_from.map_or_else(|| "-".into(), |t| t.to_string())
        );
    }
    slopes_markdown(f, &mut md);
    precision_markdown(f, &mut md);
    md
}

fn slopes_markdown(f: &Findings, md: &mut String) {
    let _ = writeln!(
        md,
        "\n### Convergence slopes d log RMSE / d log T (points above {FLOOR_FACTOR} x the 8-bit \
         floor, their number in brackets; all covered pixels / interior only, where the exact \
         N·V >= 0.5; expected: flat -1/2, Gouraud and Phong -1 for diffuse shading)\n\n\
         | surface | lights | material | size | flat | gouraud | phong |\n|---|---|---|---|---|---|---|"
    );
    let mut i = 0;
    while i < f.slopes.len() {
        let setup = &f.slopes[i].setup;
        let mut cells = Vec::new();
        for mode in ["flat", "gouraud", "phong"] {
            let cell = f.slopes[i..]
                .iter()
                .take_while(|s| &s.setup == setup)
                .find(|s| s.mode == mode)
                .map_or_else(
                    || "-".to_string(),
                    |s| {
                        let f = |v: Option<f64>, n: usize| {
                            v.map_or_else(|| format!("- ({n})"), |v| format!("{v:.2} ({n})"))
                        };
                        format!(
                            "{} / {}",
                            f(s.slope, s.points),
                            f(s.interior, s.interior_points)
                        )
                    },
                );
            cells.push(cell);
        }
        let _ = writeln!(md, "| {} | {} |", setup_cells(setup), cells.join(" | "));
        while i < f.slopes.len() && &f.slopes[i].setup == setup {
            i += 1;
        }
    }
}

fn precision_markdown(f: &Findings, md: &mut String) {
    let _ = writeln!(
        md,
        "\n### Beyond tessellation\n\nPrecision probe (a flat square, Phong mode: exact normals \
         and positions, so only f32 arithmetic, `pow` and 8-bit rounding differ; the rounding \
         floor is RMSE {:.5}, PSNR {:.1} dB):\n\n\
         | lights | material | size | RMSE | max | p99 | PSNR dB |\n|---|---|---|---|---|---|---|",
        QUANTISATION_RMSE,
        super::metrics::psnr(QUANTISATION_RMSE)
    );
    for r in &f.precision {
        let s = Setup::of(r);
        let material = if s.is_diffuse() {
            "diffuse".to_string()
        } else {
            format!("{} n={}", s.specular, s.n)
        };
        let _ = writeln!(
            md,
            "| {} | {material} | {}x{} | {:.5} | {:.4} | {:.4} | {:.1} |",
            r.lights, r.width, r.height, r.rmse, r.max, r.p99, r.psnr
        );
    }
    let _ = writeln!(
        md,
        "\nPhong at the finest tessellation of each setup:\n\n\
         | surface | lights | material | size | triangles | RMSE | interior RMSE | max | p99 | PSNR dB | gross px | silhouette px |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for r in &f.finest_phong {
        let _ = writeln!(
            md,
            "| {} | {} | {:.5} | {:.5} | {:.4} | {:.4} | {:.1} | {} | {} |",
            setup_cells(&Setup::of(r)),
            r.triangles,
            r.rmse,
            r.rmse_interior,
            r.max,
            r.p99,
            r.psnr,
            r.gross_px,
            r.silhouette_px
        );
    }
    let _ = writeln!(
        md,
        "\nGross pixels (a channel error over {}) in converged renders (interior RMSE within {} x \
         the 8-bit floor):\n\n\
         | mode | rows | rows with gross pixels | most in one row |\n|---|---|---|---|",
        super::metrics::GROSS_ERROR,
        super::analysis::CONVERGED
    );
    for g in &f.gross {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} |",
            g.mode, g.rows, g.rows_with_gross, g.most
        );
    }
}

/// Writes `text` to `path` through a temporary file (never a partial file).
pub(super) fn write(path: &Path, text: &str) -> Result<(), ReportError> {
    crate::output::write_atomically(path, text.as_bytes()).map_err(|e| ReportError::Io {
        path: path.to_path_buf(),
        message: e.to_string(),
    })
}

/// Writes `NAME.csv` (`csv`) and `NAME.json` (`rows`) into `dir` (created if missing): the
/// texture and shadow rows.
pub(super) fn write_rows<T: serde::Serialize>(
    dir: &Path,
    name: &str,
    csv: &str,
    rows: &[T],
) -> Result<(), ReportError> {
    std::fs::create_dir_all(dir).map_err(|e| ReportError::Io {
        path: dir.to_path_buf(),
        message: e.to_string(),
    })?;
    write(&dir.join(format!("{name}.csv")), csv)?;
    let path = dir.join(format!("{name}.json"));
    let json = serde_json::to_string_pretty(rows).map_err(|e| ReportError::Io {
        path: path.clone(),
        message: e.to_string(),
    })?;
    write(&path, &json)
}

/// Writes `report.csv`, `report.json` and `findings.md` into `dir` (created if missing).
///
/// # Errors
/// [`ReportError::Io`] naming the file.
pub fn write_files(
    dir: &Path,
    rows: &[Row],
    findings: &Findings,
    adapter: &str,
) -> Result<(), ReportError> {
    std::fs::create_dir_all(dir).map_err(|e| ReportError::Io {
        path: dir.to_path_buf(),
        message: e.to_string(),
    })?;
    write(&dir.join("report.csv"), &csv(rows))?;
    write(&dir.join("report.json"), &json(rows, findings, adapter))?;
    write(
        &dir.join("findings.md"),
        &findings_markdown(findings, adapter),
    )
}

/// Reads the rows of a `report.json` written by [`write_files`].
///
/// # Errors
/// [`ReportError::Io`] if the file cannot be read or parsed.
pub fn read_rows(path: &Path) -> Result<(Vec<Row>, String), ReportError> {
    let fail = |message: String| ReportError::Io {
        path: path.to_path_buf(),
        message,
    };
    let text = std::fs::read_to_string(path).map_err(|e| fail(e.to_string()))?;
    let doc: serde_json::Value = serde_json::from_str(&text).map_err(|e| fail(e.to_string()))?;
    let adapter = doc["adapter"].as_str().unwrap_or("unknown").to_string();
    let mut rows: Vec<Row> =
        serde_json::from_value(doc["rows"].clone()).map_err(|e| fail(e.to_string()))?;
    // An infinite PSNR (identical images) was written as null.
    for r in &mut rows {
        r.psnr = super::metrics::psnr(r.rmse);
    }
    Ok((rows, adapter))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_header_names_rows_fields_in_order() {
        let row = super::super::analysis::tests::row("phong", 400, 0.01, 2.0, None);
        let mut w = csv::Writer::from_writer(Vec::new());
        w.serialize(&row).unwrap();
        let text = String::from_utf8(w.into_inner().unwrap()).unwrap();
        assert_eq!(text.lines().next(), Some(CSV_HEADER));
        let ours = csv(std::slice::from_ref(&row));
        assert_eq!(ours.lines().nth(1), text.lines().nth(1));
        assert_eq!(csv(&[]).trim_end(), CSV_HEADER);
    }
}
