//! `--unreferenced=report|fail|delete`: references whose scene is gone.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use clap::ValueEnum;
use shade::golden::references::case_of;
use shade::golden::Results;

/// What to do with references no scene of the run uses.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Unreferenced {
    /// Name them.
    Report,
    /// Name them and fail the run.
    Fail,
    /// Remove them, naming each.
    Delete,
}

/// The files of `refs` (references, variants, sidecars) whose case is not in `results`, by case.
pub fn orphans(refs: &Path, results: &Results) -> Result<BTreeMap<String, Vec<PathBuf>>> {
    let mut out: BTreeMap<String, Vec<PathBuf>> = BTreeMap::new();
    let entries = match std::fs::read_dir(refs) {
        Ok(entries) => entries,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(out),
        Err(e) => return Err(e).with_context(|| format!("cannot list {}", refs.display())),
    };
    for entry in entries {
        let entry = entry.with_context(|| format!("cannot list {}", refs.display()))?;
        let file = entry.file_name().to_string_lossy().into_owned();
        let Some(name) = case_of(&file) else { continue };
        if !results.cases.iter().any(|c| c.name == name) {
            out.entry(name.to_owned()).or_default().push(entry.path());
        }
    }
    for files in out.values_mut() {
        files.sort();
    }
    Ok(out)
}

/// Reports, or deletes, the orphans of `refs`; `Ok(true)` when they fail the run.
pub fn handle(what: Unreferenced, refs: &Path, results: &Results) -> Result<bool> {
    let orphans = orphans(refs, results)?;
    for (name, files) in &orphans {
        for file in files {
            if what == Unreferenced::Delete {
                std::fs::remove_file(file)
                    .with_context(|| format!("cannot delete {}", file.display()))?;
                println!("deleted {} (no scene `{name}`)", file.display());
            } else {
                eprintln!(
                    "unreferenced: {} (no scene `{name}` in this run)",
                    file.display()
                );
            }
        }
    }
    if orphans.is_empty() {
        println!("no unreferenced references in {}", refs.display());
    } else if what != Unreferenced::Delete {
        eprintln!(
            "{} unreferenced case{} in {}; --unreferenced=delete removes them",
            orphans.len(),
            if orphans.len() == 1 { "" } else { "s" },
            refs.display()
        );
    }
    Ok(what == Unreferenced::Fail && !orphans.is_empty())
}
