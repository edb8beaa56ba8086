//! One case of a folder run ([`case_of`]): a rendered image checked against its reference and
//! turned into the [`Case`] that `results.json`, the HTML report and JUnit show. `shade check`
//! and [`check_folder`](super::check_folder) (the Python wheel's `check`) both build their cases
//! here, so a case reads the same whoever ran it.

use std::path::Path;

use super::checker::Checker;
use super::error::GoldenError;
use super::results::{to_url, Case, Figures, Images, Status};
use super::rules::Rules;

/// Checks `image` as case `name` under `rules` (blessing as `checker`'s policy says) on
/// `backend`, and describes the outcome: status, message, figures, the artefacts' file names
/// (the reference is copied beside them, so the output folder stands on its own), and `fix`'s
/// hint for a missing (`true`) or failing (`false`) case.
///
/// # Errors
/// [`GoldenError`] when the reference cannot be copied or blessing is refused under CI; a
/// reference that cannot be read is a [`Status::Error`] case.
pub fn case_of(
    checker: &Checker,
    name: &str,
    image: &image::RgbaImage,
    rules: Option<&Rules>,
    backend: &str,
    fix: &dyn Fn(bool) -> String,
) -> Result<Case, GoldenError> {
    let out = checker.output_dir();
    let file = |suffix: &str| format!("{name}.{suffix}");
    let mut case = Case {
        reference: Some(checker.reference_path(name).display().to_string()),
        ..Case::new(name)
    };
    let existed = checker.bless_path(name).is_ok_and(|p| p.is_file());
    match checker.check_with(name, image, rules) {
        Ok(outcome) if outcome.skipped => {
            case.status = Status::Skipped;
            case.message = format!("its rules name other backends than {backend}");
        }
        Ok(outcome) => {
            let report = outcome.report;
            case.figures = Some(Figures::of(&report));
            if let Some(written) = outcome.blessed {
                case.status = Status::Blessed;
                case.message = if !existed {
                    format!("new reference {}", written.display())
                } else if report.passed {
                    format!(
                        "rewritten reference {} (it was within the tolerance)",
                        written.display()
                    )
                } else {
                    format!(
                        "changed reference {} (it differed: {})",
                        written.display(),
                        Figures::of(&report).summary()
                    )
                };
                case.reference = Some(written.display().to_string());
                case.images.actual = Some(copy_reference(checker, name, out, "actual.png")?);
            }
        }
        Err(GoldenError::MissingReference { path, .. }) => {
            case.status = Status::Missing;
            case.message = format!("no reference at {}", path.display());
            case.images.actual = Some(file("actual.png"));
            case.fix = Some(fix(true));
        }
        Err(GoldenError::Mismatch { report, .. }) => {
            case.status = Status::Fail;
            case.message = report.failures().join("\n");
            case.figures = Some(Figures::of(&report));
            case.images = Images {
                reference: Some(copy_reference(checker, name, out, "reference.png")?),
                actual: Some(file("actual.png")),
                diff: Some(file("diff.png")),
                flip: out
                    .join(file("flip.png"))
                    .is_file()
                    .then(|| file("flip.png")),
            };
            case.fix = Some(fix(false));
        }
        Err(e @ GoldenError::BlessInCi { .. }) => return Err(e),
        Err(e) => {
            case.status = Status::Error;
            case.message = e.to_string();
        }
    }
    Ok(case)
}

/// The case of `name` (scene file `path`) not run on `backend`, as its rules say: nothing is
/// rendered for it.
#[must_use]
pub fn skipped_case(name: &str, path: &Path, rules: &Rules, backend: &str) -> Case {
    Case {
        scene: path.display().to_string(),
        status: Status::Skipped,
        message: format!(
            "runs on {} only, not on {backend}",
            rules.backends.as_deref().unwrap_or_default().join(", ")
        ),
        ..Case::new(name)
    }
}

/// Copies the reference of `name` into `out` as `NAME.SUFFIX`, returning that file's URL.
fn copy_reference(
    checker: &Checker,
    name: &str,
    out: &Path,
    suffix: &str,
) -> Result<String, GoldenError> {
    let to = format!("{name}.{suffix}");
    let (from, copy) = (checker.reference_path(name), out.join(&to));
    std::fs::copy(&from, &copy).map_err(|e| GoldenError::io(&copy, e))?;
    Ok(to_url(Path::new(&to)))
}
