//! What `shade verify` writes for a scene: its verdict as JSON; for a failing one the GPU's and
//! the reference's composite and their heat map, and the same three images of each guilty term.

use std::path::Path;

use anyhow::{Context, Result};
use shade::golden::results::{Images, TermFiles};
use shade::verify::{Artefact, Verdict, Verification};

/// Writes `NAME.verdict.json`, and gives its file name.
pub fn write_verdict(out: &Path, name: &str, verdict: &Verdict) -> Result<String> {
    let file = format!("{name}.verdict.json");
    let path = out.join(&file);
    shade::output::write_atomically(&path, verdict.to_json().as_bytes())
        .with_context(|| format!("cannot write {}", path.display()))?;
    Ok(file)
}

fn png(out: &Path, a: &Artefact) -> Result<String> {
    let path = out.join(&a.file);
    shade::output::write_png(&a.image, &path)
        .with_context(|| format!("cannot write {}", path.display()))?;
    Ok(a.file.clone())
}

/// Writes a failing scene's images: its composite's (as the case's images) and each guilty
/// term's.
pub fn write_failure(out: &Path, name: &str, v: &Verification) -> Result<(Images, Vec<TermFiles>)> {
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
            Ok(TermFiles {
                name: t.name.clone(),
                gpu: png(out, &t.gpu)?,
                reference: png(out, &t.reference)?,
                heat: png(out, &t.heat)?,
            })
        })
        .collect::<Result<_>>()?;
    Ok((images, terms))
}
