//! Samples summarised (median and spread) and straight-line fits on log-log axes.

use serde::Serialize;
use shade::report::least_squares;

/// Median and spread of repeated measurements.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Summary {
    /// Middle value.
    pub median: f64,
    /// Smallest value.
    pub min: f64,
    /// First quartile.
    pub p25: f64,
    /// Third quartile.
    pub p75: f64,
    /// Largest value.
    pub max: f64,
    /// How many samples.
    pub runs: usize,
}

impl Summary {
    /// The summary of `samples` (`None` when empty or when a sample is not finite).
    pub fn of(samples: &[f64]) -> Option<Summary> {
        if samples.is_empty() || samples.iter().any(|v| !v.is_finite()) {
            return None;
        }
        let mut v = samples.to_vec();
        v.sort_by(f64::total_cmp);
        let at = |q: f64| {
            let i = q * (v.len() - 1) as f64;
            let (lo, hi) = (i.floor() as usize, i.ceil() as usize);
            v[lo] + (v[hi] - v[lo]) * (i - lo as f64)
        };
        Some(Summary {
            median: at(0.5),
            min: v[0],
            p25: at(0.25),
            p75: at(0.75),
            max: v[v.len() - 1],
            runs: v.len(),
        })
    }

    /// Interquartile range relative to the median, in per cent.
    pub fn spread_percent(&self) -> f64 {
        if self.median > 0.0 {
            (self.p75 - self.p25) / self.median * 100.0
        } else {
            0.0
        }
    }
}

/// The least-squares fit `y = a·x^b` through `points` (x, y > 0): returns `(a, b)`, or `None`
/// for fewer than two usable points or a single x.
pub fn power_fit(points: &[(f64, f64)]) -> Option<(f64, f64)> {
    let logs: Vec<(f64, f64)> = points
        .iter()
        .filter(|(x, y)| *x > 0.0 && *y > 0.0)
        .map(|(x, y)| (x.ln(), y.ln()))
        .collect();
    let (slope, intercept) = least_squares(&logs)?;
    Some((intercept.exp(), slope))
}

/// The coefficient of determination of the line `y = slope·x + intercept` through `points`:
/// 1 when every point lies on it.
pub fn r_squared(points: &[(f64, f64)], (slope, intercept): (f64, f64)) -> f64 {
    let n = points.len() as f64;
    let my = points.iter().map(|p| p.1).sum::<f64>() / n;
    let total: f64 = points.iter().map(|p| (p.1 - my).powi(2)).sum();
    let residual: f64 = points
        .iter()
        .map(|p| (p.1 - (slope * p.0 + intercept)).powi(2))
        .sum();
    if total > 0.0 {
        1.0 - residual / total
    } else {
        1.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summary_of_known_samples() {
        let s = Summary::of(&[5.0, 1.0, 3.0, 2.0, 4.0]).unwrap();
        assert_eq!((s.median, s.min, s.max, s.runs), (3.0, 1.0, 5.0, 5));
        assert_eq!((s.p25, s.p75), (2.0, 4.0));
        assert!((s.spread_percent() - 200.0 / 3.0).abs() < 1e-9);
        assert_eq!(Summary::of(&[2.0, 4.0]).unwrap().median, 3.0);
        assert!(Summary::of(&[]).is_none());
        assert!(Summary::of(&[1.0, f64::NAN]).is_none());
    }

    #[test]
    fn power_fit_recovers_exponents() {
        let quadratic: Vec<(f64, f64)> = (1..6)
            .map(|i| (f64::from(i), 3.0 * f64::from(i * i)))
            .collect();
        let (a, b) = power_fit(&quadratic).unwrap();
        assert!((a - 3.0).abs() < 1e-9 && (b - 2.0).abs() < 1e-9, "{a} {b}");
        let linear: Vec<(f64, f64)> = [1e3, 1e4, 1e5, 1e6]
            .iter()
            .map(|&x| (x, 0.002 * x))
            .collect();
        let (_, b) = power_fit(&linear).unwrap();
        assert!((b - 1.0).abs() < 1e-9, "{b}");
        assert!(power_fit(&[(1.0, 1.0)]).is_none());
        assert!(power_fit(&[(2.0, 1.0), (2.0, 3.0)]).is_none());
        let line: Vec<(f64, f64)> = (0..5)
            .map(|i| (f64::from(i), 2.0 * f64::from(i) + 1.0))
            .collect();
        let fit = least_squares(&line).unwrap();
        assert!((fit.0 - 2.0).abs() < 1e-12 && (fit.1 - 1.0).abs() < 1e-12);
        assert!((r_squared(&line, fit) - 1.0).abs() < 1e-12);
        let bent: Vec<(f64, f64)> = (0..5)
            .map(|i| (f64::from(i), f64::from(i * i * i)))
            .collect();
        assert!(r_squared(&bent, least_squares(&bent).unwrap()) < 0.95);
    }
}
