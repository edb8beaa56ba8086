//! `shade check --accept RUN_DIR [NAME…]` and `--review RUN_DIR`: take the actual images of an
//! earlier run (a `shade check --out` folder, or the output folder of `cargo test` goldens, for
//! example downloaded from CI) as references.

use std::io::{BufRead, Write as _};
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use shade::golden::{BlessPolicy, Case, Checker, Results, Status};

use super::CheckArgs;
use crate::exit::BadInput;

/// A run's results, its reference folder, and a checker that writes there as the run's adapter.
struct Run {
    dir: PathBuf,
    results: Results,
    checker: Checker,
}

fn open(args: &CheckArgs, run_dir: &Path) -> Result<Run> {
    let results = Results::read(run_dir).map_err(|e| {
        BadInput(format!(
            "{e}; --accept and --review take the --out folder of a `shade check` run, or the \
             output folder of `cargo test` goldens"
        ))
    })?;
    // "unknown": the run's checker was told no adapter (a sidecar then records none).
    let adapter = (results.adapter != "unknown").then(|| results.adapter.clone());
    let refs = match &args.refs {
        Some(refs) => refs.clone(),
        None => references_of(&results, run_dir)?,
    };
    if !refs.is_dir() {
        // A folder named here (by --refs, or relative, as the run named it) is created: the
        // first accept of a new suite. An absolute one recorded elsewhere never is.
        if args.refs.is_some() || refs.is_relative() {
            std::fs::create_dir_all(&refs)
                .with_context(|| format!("cannot create {}", refs.display()))?;
        } else {
            bail!(BadInput(format!(
                "{}: no such folder of references here; name yours with --refs",
                refs.display()
            )));
        }
    }
    let mut checker = Checker::new(refs).bless(BlessPolicy::NEVER).record(false);
    if let Some(adapter) = adapter {
        checker = checker.adapter_info(adapter);
    }
    if let Some(backend) = &results.backend {
        checker = checker.backend(backend.clone());
    }
    Ok(Run {
        dir: run_dir.to_path_buf(),
        results,
        checker,
    })
}

/// The folder of references of a run, as seen from here: the folder of its cases' references as
/// the run named them (relative to where it ran, which for a CI checkout is where you are now),
/// else the absolute one it recorded, if either exists on this machine.
fn references_of(results: &Results, run_dir: &Path) -> Result<PathBuf> {
    let mut tried = Vec::new();
    let named: Vec<PathBuf> = results
        .cases
        .iter()
        .filter_map(|c| c.reference.as_deref())
        .filter_map(|r| Path::new(r).parent().map(Path::to_path_buf))
        .collect();
    let first = named.first().cloned();
    if let Some(dir) = &first {
        if named.iter().any(|d| d != dir) {
            bail!(BadInput(format!(
                "the run in {} compared with references in several folders; accept each with --refs",
                run_dir.display()
            )));
        }
    }
    for dir in first
        .into_iter()
        .chain(results.refs.as_deref().map(PathBuf::from))
    {
        let dir = if dir.as_os_str().is_empty() {
            PathBuf::from(".")
        } else {
            dir
        };
        if dir.is_dir() {
            return Ok(dir);
        }
        tried.push(dir.display().to_string());
    }
    bail!(BadInput(format!(
        "the references of the run in {} are not here (looked in {}); name them with --refs",
        run_dir.display(),
        if tried.is_empty() {
            "nothing".to_owned()
        } else {
            tried.join(" and ")
        }
    )))
}

impl Run {
    fn actual(&self, case: &Case) -> Result<image::RgbaImage> {
        let Some(actual) = &case.images.actual else {
            bail!(BadInput(format!(
                "`{}` {} in {}: the run kept no actual image of it; only failed and missing \
                 cases can be accepted",
                case.name,
                case.status.label(),
                self.dir.display()
            )));
        };
        let path = self.dir.join(actual);
        let bytes =
            std::fs::read(&path).with_context(|| format!("cannot read {}", path.display()))?;
        Ok(
            image::load_from_memory_with_format(&bytes, image::ImageFormat::Png)
                .with_context(|| format!("{}: not a PNG", path.display()))?
                .into_rgba8(),
        )
    }
}

/// Why a verified case is never accepted.
const NOTHING_TO_ACCEPT: &str = "verified against the f64 reference, with no stored image to \
     accept (its verdict names the term that is wrong: fix the renderer or the scene)";

/// For a run whose every case was verified (`shade verify --out`), says there is nothing to
/// accept and gives whether it passed; `None` for any other run (or one that cannot be read,
/// which [`open`] then reports).
fn verified_only(run_dir: &Path) -> Option<bool> {
    let results = Results::read(run_dir).ok()?;
    if results.cases.is_empty() || results.cases.iter().any(|c| c.verified.is_none()) {
        return None;
    }
    println!(
        "nothing to accept: every case of the run in {} was {NOTHING_TO_ACCEPT}",
        run_dir.display()
    );
    Some(!results.failed())
}

/// Accepts the named cases of the run in `run_dir`, or its failed and missing ones.
pub fn accept(args: &CheckArgs, run_dir: &Path) -> Result<bool> {
    if let Some(passed) = verified_only(run_dir) {
        return Ok(passed);
    }
    let run = open(args, run_dir)?;
    let names: Vec<String> = args
        .scenes
        .iter()
        .map(|p| p.to_string_lossy().into_owned())
        .collect();
    let decided = Decisions::read(run_dir);
    let cases: Vec<&Case> = if names.is_empty() {
        run.results
            .cases
            .iter()
            .filter(|c| matches!(c.status, Status::Fail | Status::Missing))
            .filter(|c| {
                if c.verified.is_some() {
                    println!("left `{}`: {NOTHING_TO_ACCEPT}", c.name);
                    return false;
                }
                let rejected = decided.get(&c.name) == Some(Decision::Rejected);
                if rejected {
                    println!(
                        "left `{}`: rejected in review (name it to accept it)",
                        c.name
                    );
                }
                !rejected
            })
            .collect()
    } else {
        let mut chosen = Vec::new();
        for name in &names {
            let Some(case) = run.results.cases.iter().find(|c| &c.name == name) else {
                let known: Vec<&str> = run.results.cases.iter().map(|c| c.name.as_str()).collect();
                bail!(BadInput(format!(
                    "no case `{name}` in the run in {} (it has: {})",
                    run_dir.display(),
                    known.join(", ")
                )));
            };
            if case.verified.is_some() {
                bail!(BadInput(format!("`{name}`: {NOTHING_TO_ACCEPT}")));
            }
            chosen.push(case);
        }
        chosen
    };
    if cases.is_empty() {
        println!(
            "nothing to accept: the run in {} has no failed or missing case",
            run_dir.display()
        );
        return Ok(true);
    }
    // Every case is vetted (image readable, reference replaceable) before any is written.
    let mut planned = Vec::new();
    for case in &cases {
        let image = run.actual(case)?;
        let target = run
            .checker
            .accept_target(&case.name, args.force)
            .map_err(|e| BadInput(format!("`{}`: {e}", case.name)))?;
        planned.push((case, image, target));
    }
    for (case, image, _) in &planned {
        let written = run.checker.accept(&case.name, image, args.force)?;
        println!("accepted `{}`: wrote {}", case.name, written.display());
    }
    Ok(true)
}

/// Steps through the failures of the run in `run_dir`: accept, reject or skip each. `Ok(true)`
/// when every failure was accepted.
pub fn review(args: &CheckArgs, run_dir: &Path) -> Result<bool> {
    if let Some(passed) = verified_only(run_dir) {
        return Ok(passed);
    }
    let run = open(args, run_dir)?;
    let mut decided = Decisions::read(run_dir);
    let failed = |c: &&Case| matches!(c.status, Status::Fail | Status::Missing);
    let verified_failures = run
        .results
        .cases
        .iter()
        .filter(failed)
        .filter(|c| c.verified.is_some())
        .inspect(|c| println!("left `{}`: {NOTHING_TO_ACCEPT}", c.name))
        .count();
    let all_failing = run
        .results
        .cases
        .iter()
        .filter(failed)
        .filter(|c| c.verified.is_none());
    let failing: Vec<&Case> = all_failing
        .clone()
        .filter(|c| decided.get(&c.name).is_none())
        .collect();
    let earlier = all_failing.count() - failing.len();
    if earlier > 0 {
        println!(
            "{earlier} case{} decided in an earlier review ({}) left out",
            if earlier == 1 { "" } else { "s" },
            Decisions::path(run_dir).display()
        );
    }
    if failing.is_empty() {
        println!(
            "nothing {}to review in the run in {}",
            if earlier > 0 { "more " } else { "" },
            run_dir.display()
        );
        return Ok(verified_failures == 0 && !decided.0.values().any(|d| *d == Decision::Rejected));
    }
    let absolute = |rel: &Option<String>| {
        rel.as_ref().map(|r| {
            let p = run.dir.join(r);
            p.canonicalize().unwrap_or(p).display().to_string()
        })
    };
    let stdin = std::io::stdin();
    let mut lines = stdin.lock().lines();
    let (mut accepted, mut rejected, mut skipped) = (0, 0, 0);
    'cases: for (i, case) in failing.iter().enumerate() {
        let mut out = std::io::stdout().lock();
        writeln!(
            out,
            "\n[{}/{}] {}: {}",
            i + 1,
            failing.len(),
            case.name,
            case.status.label()
        )?;
        if let Some(f) = &case.figures {
            writeln!(out, "  {}", f.summary())?;
        }
        for line in case.message.lines() {
            writeln!(out, "  {line}")?;
        }
        if let Some(reference) = &case.reference {
            writeln!(out, "  reference: {reference}")?;
        }
        for (label, image) in [
            ("actual:   ", &case.images.actual),
            ("heat map: ", &case.images.diff),
        ] {
            if let Some(path) = absolute(image) {
                writeln!(out, "  {label}{path}")?;
            }
        }
        drop(out);
        loop {
            print!("accept, reject, skip or quit? [a/r/s/q] ");
            std::io::stdout().flush()?;
            let Some(line) = lines.next().transpose()? else {
                println!();
                break 'cases;
            };
            match line.trim().to_ascii_lowercase().as_str() {
                "a" | "accept" => {
                    let written = run.actual(case).and_then(|image| {
                        Ok(run.checker.accept(&case.name, &image, args.force)?)
                    });
                    match written {
                        Ok(path) => {
                            println!("accepted `{}`: wrote {}", case.name, path.display());
                            decided.set(&case.name, Decision::Accepted, run_dir)?;
                            accepted += 1;
                        }
                        Err(e) => {
                            println!("not accepted: {e}");
                            skipped += 1;
                        }
                    }
                    break;
                }
                "r" | "reject" => {
                    println!(
                        "rejected `{}`: its reference stays; the render is wrong",
                        case.name
                    );
                    decided.set(&case.name, Decision::Rejected, run_dir)?;
                    rejected += 1;
                    break;
                }
                "s" | "skip" | "" => {
                    skipped += 1;
                    break;
                }
                "q" | "quit" => break 'cases,
                other => println!("`{other}`: answer a, r, s or q"),
            }
        }
    }
    let left = failing.len() - accepted - rejected - skipped;
    println!(
        "reviewed {} of {}: {accepted} accepted, {rejected} rejected, {skipped} skipped{}",
        accepted + rejected + skipped,
        failing.len(),
        if left > 0 {
            format!(", {left} left")
        } else {
            String::new()
        }
    );
    let any_rejected = decided.0.values().any(|d| *d == Decision::Rejected);
    Ok(verified_failures == 0 && accepted == failing.len() && !any_rejected)
}

/// What a review decided of a case.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
enum Decision {
    Accepted,
    Rejected,
}

/// The decisions of reviews of one run, kept in its folder (`review.json`): a second review
/// asks only about the rest, and `--accept` without names leaves the rejected ones.
#[derive(Debug, Default, serde::Serialize, serde::Deserialize)]
struct Decisions(std::collections::BTreeMap<String, Decision>);

impl Decisions {
    fn path(run_dir: &Path) -> PathBuf {
        run_dir.join("review.json")
    }

    fn read(run_dir: &Path) -> Decisions {
        std::fs::read_to_string(Self::path(run_dir))
            .ok()
            .and_then(|text| serde_json::from_str(&text).ok())
            .unwrap_or_default()
    }

    fn get(&self, name: &str) -> Option<Decision> {
        self.0.get(name).copied()
    }

    fn set(&mut self, name: &str, decision: Decision, run_dir: &Path) -> Result<()> {
        self.0.insert(name.to_owned(), decision);
        let path = Self::path(run_dir);
        let json = serde_json::to_vec_pretty(self)?;
        shade::output::write_atomically(&path, &json)
            .with_context(|| format!("cannot write {}", path.display()))
    }
}
