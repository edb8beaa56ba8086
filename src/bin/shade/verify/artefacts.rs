//! What `shade verify` writes for a scene: its verdict as JSON; for a failing one the GPU's and
//! the reference's composite and their heat map, and the same three images of each guilty term.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, Result};
use shade::golden::results::Images;
use shade::lighting::Term;
use shade::verify::{heat_map, levels, linear, term_png, Verdict, Verification};

use crate::check::junit::escape;

/// The images of one guilty term, as file names in the output folder.
pub struct TermImages {
    /// The term in words.
    pub name: String,
    /// The GPU's image.
    pub gpu: String,
    /// The reference's.
    pub reference: String,
    /// The heat map.
    pub heat: String,
}

/// Writes `NAME.verdict.json`.
pub fn write_verdict(out: &Path, name: &str, verdict: &Verdict) -> Result<()> {
    let path = out.join(format!("{name}.verdict.json"));
    shade::output::write_atomically(&path, verdict.to_json().as_bytes())
        .with_context(|| format!("cannot write {}", path.display()))
}

fn png(out: &Path, file: &str, image: &image::RgbaImage) -> Result<String> {
    let path = out.join(file);
    shade::output::write_png(image, &path)
        .with_context(|| format!("cannot write {}", path.display()))?;
    Ok(file.to_owned())
}

/// Writes a failing scene's images: its composite's (as the case's images) and each guilty
/// term's.
pub fn write_failure(
    out: &Path,
    name: &str,
    v: &Verification,
) -> Result<(Images, Vec<TermImages>)> {
    let r = &v.reference;
    let (w, h) = (r.width, r.height);
    let gpu = levels(&v.rendered.composite);
    let images = Images {
        actual: Some(png(
            out,
            &format!("{name}.actual.png"),
            &v.rendered.composite,
        )?),
        reference: Some(png(
            out,
            &format!("{name}.reference.png"),
            &term_png(&r.composite.value, w, h, 1.0 / 255.0),
        )?),
        diff: Some(png(
            out,
            &format!("{name}.diff.png"),
            &heat_map(&gpu, &r.composite, w, h, 1.0),
        )?),
        flip: None,
    };
    let mut terms = Vec::new();
    for stem in &v.verdict.guilty {
        let Ok(term) = stem.parse::<Term>() else {
            continue;
        };
        let (Some(image), Some((_, plane))) = (
            v.rendered.term(term),
            r.terms.iter().find(|(t, _)| *t == term),
        ) else {
            continue;
        };
        let values = linear(image);
        let name_of = |what: &str| format!("{name}.{stem}.{what}.png");
        terms.push(TermImages {
            name: v
                .verdict
                .figures(term)
                .map_or_else(|| term.to_string(), |f| f.name.clone()),
            gpu: png(out, &name_of("gpu"), &term_png(&values, w, h, 1.0))?,
            reference: png(
                out,
                &name_of("reference"),
                &term_png(&plane.value, w, h, 1.0),
            )?,
            heat: png(
                out,
                &name_of("heat"),
                &heat_map(&values, plane, w, h, 255.0),
            )?,
        });
    }
    Ok((images, terms))
}

/// The HTML of a case's guilty terms' images.
pub fn html(terms: &[TermImages]) -> String {
    let mut h = String::new();
    for t in terms {
        let name = escape(&t.name);
        let _ = writeln!(
            h,
            "<h3 class=\"term\">{name}</h3>\n<div class=\"row term-images\">"
        );
        for (label, src) in [
            ("GPU", &t.gpu),
            ("reference", &t.reference),
            ("heat map", &t.heat),
        ] {
            let _ = writeln!(
                h,
                "<figure><figcaption>{label}</figcaption><img src=\"{}\" alt=\"{label} of {name}\"></figure>",
                escape(src)
            );
        }
        h.push_str("</div>\n");
    }
    h
}
