//! What `shade verify` writes for a scene: its verdict as JSON; for a failing one the GPU's and
//! the reference's composite and their heat map, and the same three images of each guilty term.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, Result};
use shade::golden::results::Images;
use shade::verify::{Artefact, Verdict, Verification};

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

fn png(out: &Path, a: &Artefact) -> Result<String> {
    let path = out.join(&a.file);
    shade::output::write_png(&a.image, &path)
        .with_context(|| format!("cannot write {}", path.display()))?;
    Ok(a.file.clone())
}

/// Writes a failing scene's images: its composite's (as the case's images) and each guilty
/// term's.
pub fn write_failure(
    out: &Path,
    name: &str,
    v: &Verification,
) -> Result<(Images, Vec<TermImages>)> {
    let artefacts = v.artefacts(name);
    let images = Images {
        actual: Some(png(out, &artefacts.actual)?),
        reference: Some(png(out, &artefacts.reference)?),
        diff: Some(png(out, &artefacts.diff)?),
        flip: None,
    };
    let terms = artefacts
        .terms
        .iter()
        .map(|t| {
            Ok(TermImages {
                name: t.name.clone(),
                gpu: png(out, &t.gpu)?,
                reference: png(out, &t.reference)?,
                heat: png(out, &t.heat)?,
            })
        })
        .collect::<Result<_>>()?;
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
