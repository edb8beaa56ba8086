//! A [`Checker`](super::Checker)'s record of its checks: `<output_dir>/<name>.case.json` for
//! each, and the folder's `results.json` made from all of them, as `shade check` writes it.
//!
//! Tests run on many threads and test binaries may share one output folder, so each check writes
//! its own case file, then rebuilds `results.json` from all of them until a fresh scan finds
//! nothing newer than what it wrote. With no lock, the last check to write has seen every case:
//! a case written after its final scan would belong to a check that writes later still.
//!
//! Each case file is stamped with its run: the process that ran the test binary (`cargo test`
//! runs every test binary of one invocation as its child; on Unix). `results.json` holds the
//! cases of the newest run only, so a renamed or removed test leaves no stale failure behind.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::error::GoldenError;
use super::report::Report;
use super::results::{to_url, Case, Figures, Results, Status};
use super::tolerance::Tolerance;

/// The suffix of a case's record in the output folder.
pub(crate) const CASE_SUFFIX: &str = "case.json";

/// Rebuilds of `results.json` one check makes at most before it gives up (others keep
/// rebuilding it; each case file is intact whatever happens).
const REBUILDS: usize = 64;

/// What a check did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Verdict {
    Compared,
    Blessed,
    Skipped,
}

/// What the record of one check needs to know of its checker.
#[derive(Debug)]
pub(crate) struct Context<'a> {
    pub(crate) out: &'a Path,
    pub(crate) refs: &'a Path,
    pub(crate) adapter: Option<&'a str>,
    pub(crate) backend: Option<&'a str>,
    pub(crate) tolerance: Tolerance,
    /// The reference compared with, or written when blessing.
    pub(crate) reference: PathBuf,
    /// How to act on a mismatch.
    pub(crate) fix: String,
}

/// A case file: the case and the run it belongs to.
#[derive(Debug, Serialize, Deserialize)]
struct Record {
    run: Option<u32>,
    adapter: Option<String>,
    backend: Option<String>,
    refs: String,
    case: Case,
}

/// This process's run: its parent's id on Unix (cargo, for `cargo test`).
fn run_id() -> Option<u32> {
    #[cfg(unix)]
    {
        Some(std::os::unix::process::parent_id())
    }
    #[cfg(not(unix))]
    {
        None
    }
}

/// Records the outcome of checking `name`; a failure to write the record is logged, never the
/// test's failure.
pub(crate) fn record(
    context: &Context<'_>,
    name: &str,
    outcome: &Result<(Report, Verdict), GoldenError>,
    seconds: f64,
) {
    if let Err(e) = write(context, name, outcome, seconds) {
        log::warn!("golden `{name}`: cannot record the check: {e}");
    }
}

fn write(
    context: &Context<'_>,
    name: &str,
    outcome: &Result<(Report, Verdict), GoldenError>,
    seconds: f64,
) -> Result<(), GoldenError> {
    let out = context.out;
    std::fs::create_dir_all(out).map_err(|e| GoldenError::io(out, e))?;
    let file = |path: &Path| {
        path.file_name()
            .map(|n| to_url(Path::new(n)))
            .unwrap_or_default()
    };
    let kept = |suffix: &str| {
        let f = format!("{name}.{suffix}");
        out.join(&f).is_file().then_some(f)
    };
    let mut case = Case {
        seconds,
        reference: Some(context.reference.display().to_string()),
        ..Case::new(name)
    };
    match outcome {
        Ok((_, Verdict::Skipped)) => {
            case.status = Status::Skipped;
            case.message = format!(
                "its rules name other backends than {}",
                context.backend.unwrap_or("this one")
            );
        }
        Ok((report, verdict)) => {
            case.figures = Some(Figures::of(report));
            if *verdict == Verdict::Blessed {
                case.status = Status::Blessed;
                case.message = format!("wrote {}", context.reference.display());
            }
        }
        Err(GoldenError::MissingReference { hint, .. }) => {
            case.status = Status::Missing;
            case.message = format!("no reference at {}", context.reference.display());
            case.images.actual = Some(format!("{name}.actual.png"));
            case.fix = Some(hint.clone());
        }
        Err(GoldenError::Mismatch {
            report,
            reference,
            actual,
            diff,
            ..
        }) => {
            case.status = Status::Fail;
            case.message = report.failures().join("\n");
            case.figures = Some(Figures::of(report));
            case.images.actual = Some(file(actual));
            case.images.diff = Some(file(diff));
            case.images.flip = kept("flip.png");
            let copy = format!("{name}.reference.png");
            if std::fs::copy(reference, out.join(&copy)).is_ok() {
                case.images.reference = Some(copy);
            }
            case.fix = Some(context.fix.clone());
        }
        Err(e) => {
            case.status = Status::Error;
            case.message = e.to_string();
            // A bless refused under CI still leaves the image to accept.
            case.images.actual = kept("actual.png");
        }
    }
    write_case(context, case)
}

/// Writes `case` as a case file of this run in the context's output folder, and rebuilds
/// `results.json` from the run's case files (the check's, and [`Checker::verify`]'s).
///
/// [`Checker::verify`]: super::Checker::verify
pub(crate) fn write_case(context: &Context<'_>, case: Case) -> Result<(), GoldenError> {
    let out = context.out;
    std::fs::create_dir_all(out).map_err(|e| GoldenError::io(out, e))?;
    let refs = absolute(context.refs);
    let record = Record {
        run: run_id(),
        adapter: context.adapter.map(str::to_owned),
        backend: context.backend.map(str::to_owned),
        refs: refs.display().to_string(),
        case,
    };
    let path = out.join(format!("{}.{CASE_SUFFIX}", record.case.name));
    let json = serde_json::to_vec_pretty(&record)
        .map_err(|e| GoldenError::io(&path, std::io::Error::other(e.to_string())))?;
    crate::output::write_atomically(&path, &json)
        .map_err(|e| GoldenError::io(&path, std::io::Error::other(e.to_string())))?;
    for _ in 0..REBUILDS {
        let results = results_of(context)?;
        results.write(out)?;
        if results_of(context)? == results {
            return Ok(());
        }
    }
    log::warn!(
        "{}: still changing after {REBUILDS} rebuilds",
        out.display()
    );
    Ok(())
}

fn absolute(dir: &Path) -> PathBuf {
    dir.canonicalize()
        .or_else(|_| std::path::absolute(dir))
        .unwrap_or_else(|_| dir.to_path_buf())
}

/// The results of the newest run's cases recorded in the output folder, in name order.
fn results_of(context: &Context<'_>) -> Result<Results, GoldenError> {
    let out = context.out;
    let mut records = Vec::new();
    for entry in std::fs::read_dir(out).map_err(|e| GoldenError::io(out, e))? {
        let entry = entry.map_err(|e| GoldenError::io(out, e))?;
        let file = entry.file_name().to_string_lossy().into_owned();
        if !file.ends_with(&format!(".{CASE_SUFFIX}")) {
            continue;
        }
        let text = match std::fs::read_to_string(entry.path()) {
            Ok(text) => text,
            Err(e) => {
                log::warn!("cannot read {}: {e}", entry.path().display());
                continue;
            }
        };
        match serde_json::from_str::<Record>(&text) {
            Ok(record) => records.push(record),
            Err(e) => log::warn!("{}: not a case record: {e}", entry.path().display()),
        }
    }
    let run = run_id();
    records.retain(|r| r.run == run);
    records.sort_by(|a, b| a.case.name.cmp(&b.case.name));
    // The run's adapter, backend and references: this checker's, or each case's own where one
    // output folder serves checkers of several.
    let one = |values: Vec<Option<String>>| {
        let mut values: Vec<String> = values.into_iter().flatten().collect();
        values.sort();
        values.dedup();
        (!values.is_empty()).then(|| values.join("; "))
    };
    let adapter = one(records.iter().map(|r| r.adapter.clone()).collect())
        .or_else(|| context.adapter.map(str::to_owned));
    let backend = one(records.iter().map(|r| r.backend.clone()).collect())
        .or_else(|| context.backend.map(str::to_owned));
    let refs = one(records.iter().map(|r| Some(r.refs.clone())).collect())
        .unwrap_or_else(|| absolute(context.refs).display().to_string());
    Ok(Results {
        adapter: adapter.unwrap_or_else(|| "unknown".to_owned()),
        backend,
        refs: Some(refs),
        tolerance: context.tolerance,
        shard: None,
        cases: records.into_iter().map(|r| r.case).collect(),
    })
}
