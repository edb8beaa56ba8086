//! A [`Checker`]'s record of its checks: `<output_dir>/<name>.case.json` for each, and the
//! folder's `results.json` made from all of them, as `shade check` writes it.
//!
//! Tests run on many threads, so the folder's `results.json` is rebuilt under one lock per
//! process from the case files, which each check writes on its own; checks from several test
//! binaries sharing one output folder all land in it.

use std::path::Path;
use std::sync::Mutex;

use super::checker::{Checker, Verdict};
use super::error::GoldenError;
use super::report::Report;
use super::results::{to_url, Case, Figures, Images, Results, Status};

/// The suffix of a case's record in the output folder.
pub(crate) const CASE_SUFFIX: &str = "case.json";

static RESULTS_LOCK: Mutex<()> = Mutex::new(());

/// Records the outcome of checking `name` (`Ok((report, blessed))`); a failure to write the
/// record is logged, never the test's failure.
pub(crate) fn record(
    checker: &Checker,
    name: &str,
    outcome: &Result<(Report, Verdict), GoldenError>,
    seconds: f64,
) {
    if let Err(e) = write(checker, name, outcome, seconds) {
        log::warn!("golden `{name}`: cannot record the check: {e}");
    }
}

fn write(
    checker: &Checker,
    name: &str,
    outcome: &Result<(Report, Verdict), GoldenError>,
    seconds: f64,
) -> Result<(), GoldenError> {
    let out = checker.output_dir();
    std::fs::create_dir_all(out).map_err(|e| GoldenError::io(out, e))?;
    let reference = checker.reference_path(name);
    let file = |path: &Path| {
        path.file_name()
            .map(|n| to_url(Path::new(n)))
            .unwrap_or_default()
    };
    let mut case = Case {
        name: name.to_owned(),
        scene: String::new(),
        status: Status::Pass,
        message: String::new(),
        figures: None,
        images: Images::default(),
        seconds,
        reference: Some(reference.display().to_string()),
        fix: None,
    };
    match outcome {
        Ok((_, Verdict::Skipped)) => {
            case.status = Status::Skipped;
            case.message = format!(
                "its rules name other backends than {}",
                checker.backend_name().unwrap_or("this one")
            );
        }
        Ok((report, verdict)) => {
            case.figures = Some(Figures::of(report));
            if *verdict == Verdict::Blessed {
                case.status = Status::Blessed;
                let target = checker.bless_path(name).unwrap_or(reference);
                case.message = format!("wrote {}", target.display());
                case.reference = Some(target.display().to_string());
            }
        }
        Err(GoldenError::MissingReference { hint, .. }) => {
            case.status = Status::Missing;
            case.message = format!("no reference at {}", reference.display());
            case.images.actual = Some(format!("{name}.actual.png"));
            case.fix = Some(hint.clone());
        }
        Err(GoldenError::Mismatch {
            report,
            actual,
            diff,
            ..
        }) => {
            case.status = Status::Fail;
            case.message = report.failures().join("\n");
            case.figures = Some(Figures::of(report));
            case.images.actual = Some(file(actual));
            case.images.diff = Some(file(diff));
            let flip = format!("{name}.flip.png");
            if out.join(&flip).is_file() {
                case.images.flip = Some(flip);
            }
            let copy = format!("{name}.reference.png");
            if std::fs::copy(&reference, out.join(&copy)).is_ok() {
                case.images.reference = Some(copy);
            }
            case.fix = Some(checker.fix(name, false));
        }
        Err(e) => {
            case.status = Status::Error;
            case.message = e.to_string();
        }
    }
    let path = out.join(format!("{name}.{CASE_SUFFIX}"));
    let json = serde_json::to_vec_pretty(&case)
        .map_err(|e| GoldenError::io(&path, std::io::Error::other(e.to_string())))?;
    crate::output::write_atomically(&path, &json)
        .map_err(|e| GoldenError::io(&path, std::io::Error::other(e.to_string())))?;
    let _guard = RESULTS_LOCK
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    results_of(checker)?.write(out)
}

/// The results of every case recorded in the checker's output folder, in name order.
fn results_of(checker: &Checker) -> Result<Results, GoldenError> {
    let out = checker.output_dir();
    let mut cases = Vec::new();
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
        match serde_json::from_str::<Case>(&text) {
            Ok(case) => cases.push(case),
            Err(e) => log::warn!("{}: not a case record: {e}", entry.path().display()),
        }
    }
    cases.sort_by(|a, b| a.name.cmp(&b.name));
    let dir = checker.reference_dir();
    let refs = dir
        .canonicalize()
        .or_else(|_| std::path::absolute(dir))
        .unwrap_or_else(|_| dir.to_path_buf());
    Ok(Results {
        adapter: checker.adapter().unwrap_or("unknown").to_owned(),
        backend: checker.backend_name().map(str::to_owned),
        refs: Some(refs.display().to_string()),
        tolerance: *checker.tolerance_ref(),
        shard: None,
        cases,
    })
}
