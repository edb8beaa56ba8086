//! The limit on wrongly shadowed pixels of a shadow-mapped light: what `shade report` measured
//! for its kind, map resolution and filter (docs/report.md, "Shadow maps"; the sphere on a square
//! of `src/report/shadows.rs`, judged against exact shadow rays). The figures are lifted from
//! that table as they stand; a test reads the table back from docs/report.md and checks that
//! they match, so a new measurement that changes them fails until they are lifted again.

use crate::scene::{Light, ShadowFilter, ShadowSettings};

/// The map resolutions `shade report` measured, texels per side.
pub const RESOLUTIONS: [u32; 5] = [256, 512, 1024, 2048, 4096];

/// Wrongly shadowed fractions measured per light kind and filter, at [`RESOLUTIONS`]
/// (docs/report.md: one run of December 2026, percent turned into fractions).
pub const MEASURED: [(&str, &str, [f64; 5]); 9] = [
    (
        "spot",
        "hard",
        [0.00345, 0.00170, 0.00092, 0.00049, 0.00033],
    ),
    ("spot", "pcf3", [0.0132, 0.0068, 0.0034, 0.0017, 0.00088]),
    ("spot", "pcf5", [0.0246, 0.0120, 0.0062, 0.0031, 0.00150]),
    (
        "point",
        "hard",
        [0.00446, 0.00227, 0.00117, 0.00076, 0.00051],
    ),
    ("point", "pcf3", [0.0152, 0.0078, 0.0040, 0.0020, 0.00113]),
    ("point", "pcf5", [0.0260, 0.0132, 0.0067, 0.0035, 0.00176]),
    (
        "directional",
        "hard",
        [0.00180, 0.00105, 0.00045, 0.00024, 0.00010],
    ),
    (
        "directional",
        "pcf3",
        [0.0088, 0.0043, 0.0023, 0.0011, 0.00055],
    ),
    (
        "directional",
        "pcf5",
        [0.0171, 0.0085, 0.0041, 0.0021, 0.00107],
    ),
];

/// The limit that applies to one light, and where it comes from.
#[derive(Debug, Clone, PartialEq)]
pub struct ShadowLimit {
    /// The largest fraction of judged pixels that may be wrongly shadowed.
    pub fraction: f64,
    /// Where the figure comes from, in words: `shade report, spot light, PCF 3 × 3 at 1024²`.
    pub source: String,
}

/// The limit of `light` under `settings`: the measured figure of its kind and filter at its
/// resolution. Between measured resolutions the next lower one's figure (the larger) applies;
/// below 256² the 256² figure scaled up by 256/resolution (the report finds the error about
/// halves with each doubling); above 4096² the 4096² figure. A PCF kernel wider than 5 takes
/// the 5 × 5 figure scaled by (kernel − 1)/4 (its soft edge is kernel − 1 texels wide).
#[must_use]
pub fn shadow_limit(light: &Light, settings: &ShadowSettings) -> ShadowLimit {
    let kind = light.kind_name();
    let (filter, scale, words) = match settings.filter {
        ShadowFilter::Hard => ("hard", 1.0, "hard filter".to_owned()),
        ShadowFilter::Pcf { kernel } if kernel <= 3 => ("pcf3", 1.0, "PCF 3 × 3".to_owned()),
        ShadowFilter::Pcf { kernel } if kernel <= 5 => ("pcf5", 1.0, "PCF 5 × 5".to_owned()),
        ShadowFilter::Pcf { kernel } => (
            "pcf5",
            f64::from(kernel - 1) / 4.0,
            format!(
                "PCF {kernel} × {kernel}, from 5 × 5 scaled by {}/4",
                kernel - 1
            ),
        ),
    };
    let row = MEASURED
        .iter()
        .find(|(k, f, _)| *k == kind && *f == filter)
        .map_or(MEASURED[0].2, |r| r.2);
    let r = settings.resolution.max(1);
    let (figure, at) = match RESOLUTIONS.iter().rposition(|m| *m <= r) {
        Some(i) => (row[i], RESOLUTIONS[i]),
        None => (row[0] * 256.0 / f64::from(r), 256),
    };
    let fraction = (figure * scale).min(1.0);
    let shown = if at == r || r < 256 {
        format!("{r}²")
    } else {
        format!("{r}², measured at {at}²")
    };
    ShadowLimit {
        fraction,
        source: format!("shade report, {kind} light, {words} at {shown}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::LightKind;

    /// The rows of docs/report.md's shadow table: (kind, filter, percentages).
    fn documented() -> Vec<(String, String, Vec<f64>)> {
        let text = include_str!("../../docs/report.md");
        let start = text
            .find("| light | filter | 256² | 512² | 1024² | 2048² | 4096² |")
            .expect("the shadow table of docs/report.md");
        text[start..]
            .lines()
            .skip(2)
            .take_while(|l| l.starts_with('|'))
            .map(|l| {
                let cells: Vec<&str> = l.split('|').map(str::trim).collect();
                let filter = match cells[2] {
                    "hard" => "hard",
                    "PCF 3" => "pcf3",
                    "PCF 5" => "pcf5",
                    other => panic!("unknown filter {other}"),
                };
                let figures = cells[3..8]
                    .iter()
                    .map(|c| {
                        let pct = c.split('%').next().unwrap().replace('*', "");
                        pct.trim().parse::<f64>().unwrap()
                    })
                    .collect();
                (cells[1].to_owned(), filter.to_owned(), figures)
            })
            .collect()
    }

    #[test]
    fn the_limits_are_the_reports_figures() {
        let rows = documented();
        assert_eq!(rows.len(), MEASURED.len());
        for (kind, filter, figures) in rows {
            let ours = MEASURED
                .iter()
                .find(|(k, f, _)| *k == kind && *f == filter)
                .unwrap_or_else(|| panic!("{kind} {filter} not lifted"));
            for (a, b) in ours.2.iter().zip(&figures) {
                assert!(
                    (a * 100.0 - b).abs() < 1e-9,
                    "{kind} {filter}: {a} vs {b} %"
                );
            }
        }
    }

    #[test]
    fn a_limit_follows_resolution_filter_and_kind() {
        let spot = Light {
            shadows: true,
            ..Light::new(LightKind::Spot {
                position: glam::DVec3::Y,
                direction: -glam::DVec3::Y,
                cone_deg: 30.0,
                inner_cone_deg: 20.0,
                attenuation: Default::default(),
            })
        };
        let at = |resolution, filter| ShadowSettings {
            resolution,
            filter,
            ..ShadowSettings::default()
        };
        let default = shadow_limit(&spot, &ShadowSettings::default());
        assert_eq!(default.fraction, 0.0034);
        assert!(
            default.source.contains("PCF 3 × 3 at 1024²"),
            "{}",
            default.source
        );
        assert_eq!(
            shadow_limit(&spot, &at(1500, ShadowFilter::Hard)).fraction,
            0.00092
        );
        assert_eq!(
            shadow_limit(&spot, &at(128, ShadowFilter::Hard)).fraction,
            0.0069
        );
        assert_eq!(
            shadow_limit(&spot, &at(16384, ShadowFilter::Hard)).fraction,
            0.00033
        );
        let wide = shadow_limit(&spot, &at(1024, ShadowFilter::Pcf { kernel: 9 }));
        assert!((wide.fraction - 0.0124).abs() < 1e-12);
        assert!(shadow_limit(&spot, &at(1, ShadowFilter::Hard)).fraction <= 1.0);
    }
}
