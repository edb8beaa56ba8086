//! The sentence that explains a verdict: for each guilty term, how many pixels are over their
//! bound, the worst and where, the bound there, the region and the kind of failure; then the
//! terms that are within.

use super::verdict::{PlaneFigures, ShadowFigures, Verdict};

/// `3 412`: a count with its thousands apart.
#[must_use]
pub fn count(n: u64) -> String {
    let digits = n.to_string();
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(' ');
        }
        out.push(c);
    }
    out
}

/// A figure in 1/255 units, as many decimals as it needs to be read.
fn figure(x: f64) -> String {
    let a = x.abs();
    if !x.is_finite() || a >= 1e6 {
        "∞".to_owned()
    } else if a >= 10.0 {
        format!("{x:.0}")
    } else if a >= 1.0 {
        format!("{x:.1}")
    } else if a >= 0.005 || a == 0.0 {
        format!("{x:.2}")
    } else {
        // A term's bound where the term is near zero: not "0.00", which reads as no bound.
        format!("{x:.1e}")
    }
}

fn signed(x: f64) -> String {
    if x >= 0.0 {
        format!("+{}", figure(x))
    } else {
        format!("−{}", figure(-x))
    }
}

fn region(r: Option<[u32; 4]>) -> String {
    r.map_or_else(String::new, |[x0, y0, x1, y1]| {
        if (x0, y0) == (x1, y1) {
            format!(", at ({x0}, {y0}) only")
        } else {
            format!(", in ({x0}, {y0})–({x1}, {y1})")
        }
    })
}

fn pixels(n: u64) -> String {
    format!("{} pixel{}", count(n), if n == 1 { "" } else { "s" })
}

/// `specular of light 1 (spot): 3 412 pixels over their bound, worst +37/255 at (104, 68),
/// bound 1.6, in (90, 50)–(130, 80), shading`.
#[must_use]
pub fn plane_part(f: &PlaneFigures) -> String {
    let their = if f.over == 1 { "its" } else { "their" };
    let mut s = format!("{}: {} over {their} bound", f.name, pixels(f.over));
    if let Some(w) = f.worst {
        s.push_str(&format!(
            ", worst {}/255 at ({}, {}), bound {}",
            signed(w.delta),
            w.x,
            w.y,
            figure(w.bound)
        ));
    }
    s.push_str(&region(f.region));
    if let Some(kind) = f.kind {
        s.push_str(", ");
        s.push_str(kind.word());
    }
    s
}

/// `shadow of light 1 (spot): 2.31 % of 17 900 pixels wrongly shadowed, over the limit 0.34 %
/// (shade report, …), in …, shadowing`.
#[must_use]
pub fn shadow_part(f: &ShadowFigures) -> String {
    format!(
        "{}: {:.3} % of {} wrongly shadowed ({}), over the limit {:.3} % ({}){}, shadowing",
        f.name,
        100.0 * f.fraction,
        pixels(f.judged),
        count(f.wrong),
        100.0 * f.limit,
        f.source,
        region(f.region)
    )
}

/// `a`, `a and b`, `a, b and c`.
fn list(names: &[&str]) -> String {
    match names {
        [] => String::new(),
        [one] => (*one).to_owned(),
        [rest @ .., last] => format!("{} and {last}", rest.join(", ")),
    }
}

/// The terms that fail where the composite fails, most such pixels first (then the worst
/// delta).
fn blamed(v: &Verdict) -> Vec<&PlaneFigures> {
    let mut bad: Vec<&PlaneFigures> = v
        .terms
        .iter()
        .filter(|f| f.over_where_composite_fails > 0)
        .collect();
    let worst = |f: &PlaneFigures| f.worst.map_or(0.0, |w| w.delta.abs());
    bad.sort_by(|a, b| {
        b.over_where_composite_fails
            .cmp(&a.over_where_composite_fails)
            .then(worst(b).total_cmp(&worst(a)))
    });
    bad
}

/// The terms to blame, worst first: each compared term over its bound where the composite is
/// too, and each shadow-mapped light over its limit; the composite alone when it fails and no
/// term does.
#[must_use]
pub fn guilty(v: &Verdict) -> Vec<String> {
    let bad = blamed(v);
    let mut out: Vec<String> = bad.iter().map(|f| f.term.clone()).collect();
    for s in v.shadows.iter().filter(|s| !s.passed()) {
        let stem = crate::lighting::Term::Shadow(s.light).file_stem();
        if !out.contains(&stem) {
            out.push(stem);
        }
    }
    if out.is_empty() && !v.composite.passed() {
        out.push(v.composite.term.clone());
    }
    out
}

/// The verdict's sentence.
#[must_use]
pub fn sentence(v: &Verdict) -> String {
    if v.passed {
        let mut s = format!(
            "passed: every pixel within its bound (typical {}/255, largest {})",
            figure(v.composite.typical_bound),
            figure(v.composite.max_bound)
        );
        for sh in &v.shadows {
            s.push_str(&format!(
                "; {} wrongly shadows {:.3} % (limit {:.3} %)",
                sh.name,
                100.0 * sh.fraction,
                100.0 * sh.limit
            ));
        }
        return s;
    }
    let mut parts = Vec::new();
    let bad = blamed(v);
    parts.extend(bad.iter().map(|f| plane_part(f)));
    parts.extend(v.shadows.iter().filter(|s| !s.passed()).map(shadow_part));
    if parts.is_empty() {
        let mut s = plane_part(&v.composite);
        if !v.terms.is_empty() {
            s.push_str(" (every term within: the sum, tone map or encoding)");
        }
        parts.push(s);
    } else if !v.composite.passed() && bad.is_empty() {
        parts.insert(0, plane_part(&v.composite));
    }
    let within: Vec<&str> = v
        .terms
        .iter()
        .filter(|f| f.passed())
        .map(|f| f.name.as_str())
        .collect();
    let mut s = parts.join("; ");
    if within.len() > WITHIN_BY_NAME {
        s.push_str(&format!("; {} within", by_kind(&within)));
    } else if !within.is_empty() {
        s.push_str(&format!("; {} within", list(&within)));
    }
    s
}

/// Terms named one by one in the "within" part of a sentence; more are counted by kind.
const WITHIN_BY_NAME: usize = 6;

/// `ambient, 300 diffuse terms and 298 specular terms`: the terms within, counted by kind.
fn by_kind(within: &[&str]) -> String {
    let mut kinds: Vec<(String, usize)> = Vec::new();
    for name in within {
        let kind = name.split(" of light").next().unwrap_or(name).to_owned();
        match kinds.iter_mut().find(|(k, _)| *k == kind) {
            Some((_, n)) => *n += 1,
            None => kinds.push((kind, 1)),
        }
    }
    let words: Vec<String> = kinds
        .into_iter()
        .map(|(kind, n)| match n {
            1 => kind,
            n => format!("{} {kind} terms", count(n as u64)),
        })
        .collect();
    list(&words.iter().map(String::as_str).collect::<Vec<_>>())
}

#[cfg(test)]
mod tests {
    use super::super::verdict::{FailureKind, Worst};
    use super::super::CoverageName;
    use super::*;

    #[test]
    fn many_terms_within_are_counted_by_kind() {
        let mut names = vec!["ambient".to_owned()];
        for i in 1..=300 {
            names.push(format!("diffuse of light {i} (point)"));
            names.push(format!("specular of light {i} (point)"));
        }
        let refs: Vec<&str> = names.iter().map(String::as_str).collect();
        assert_eq!(
            by_kind(&refs),
            "ambient, 300 diffuse terms and 300 specular terms"
        );
    }

    #[test]
    fn one_pixel_has_its_bound_and_a_tiny_bound_is_not_zero() {
        let mut f = PlaneFigures::new("diffuse_1", "diffuse of light 1 (point)");
        f.over = 1;
        f.worst = Some(Worst {
            x: 35,
            y: 11,
            delta: -0.4,
            bound: 5.7e-11,
            coverage: CoverageName::Interior,
        });
        assert_eq!(
            plane_part(&f),
            "diffuse of light 1 (point): 1 pixel over its bound, worst −0.40/255 at (35, 11), \
             bound 5.7e-11"
        );
        assert_eq!(figure(0.0), "0.00");
        assert_eq!(figure(0.006), "0.01");
    }

    #[test]
    fn counts_are_grouped_in_thousands() {
        assert_eq!(count(3412), "3 412");
        assert_eq!(count(999), "999");
        assert_eq!(count(1_000_000), "1 000 000");
    }

    #[test]
    fn the_sentence_names_the_guilty_term_and_those_within() {
        let mut spec = PlaneFigures::new("specular_1", "specular of light 1 (spot)");
        spec.over = 3412;
        spec.over_where_composite_fails = 3000;
        spec.compared = 10_000;
        spec.worst = Some(Worst {
            x: 104,
            y: 68,
            delta: 37.0,
            bound: 1.6,
            coverage: CoverageName::Interior,
        });
        spec.region = Some([90, 50, 130, 80]);
        spec.kind = Some(FailureKind::Shading);
        let mut composite = PlaneFigures::new("composite", "composite");
        composite.over = 3000;
        let v = Verdict {
            width: 160,
            height: 120,
            passed: false,
            composite,
            terms: vec![
                PlaneFigures::new("ambient", "ambient"),
                PlaneFigures::new("diffuse_1", "diffuse of light 1 (spot)"),
                spec,
            ],
            shadows: Vec::new(),
            guilty: Vec::new(),
            sentence: String::new(),
        };
        assert_eq!(
            sentence(&v),
            "specular of light 1 (spot): 3 412 pixels over their bound, worst +37/255 at \
             (104, 68), bound 1.6, in (90, 50)–(130, 80), shading; ambient and diffuse of light \
             1 (spot) within"
        );
        assert_eq!(guilty(&v), ["specular_1"]);
    }
}
