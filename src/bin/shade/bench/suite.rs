//! `shade bench --suite DIR`: what a golden suite costs. `shade check` over the whole folder in
//! one process against one `shade check` process per scene (in turn, run by run), with the split of the one process's
//! time (`shade check --stats`) and the compile-or-run choice: the folder drawn with the
//! specialised pipelines (a compile per feature key) and with the general one (one compile for
//! every scene, slower frames).

use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

use anyhow::{bail, Context, Result};
use serde::Serialize;

use super::summary::Summary;

/// The results of `shade bench --suite` (its `--json` object).
#[derive(Debug, Serialize)]
pub struct Suite {
    folder: String,
    /// Copies of the folder side by side (1: the folder itself).
    copies: usize,
    scenes: usize,
    runs: usize,
    /// `shade check FOLDER` in one process, s.
    together_s: Summary,
    /// One `shade check SCENE` process per scene, summed, s (each run right after a run
    /// together, so both see the same machine).
    apart_s: Summary,
    scenes_per_s: f64,
    /// The median over runs of apart / together (each pair measured back to back).
    speedup: f64,
    /// The split of the median run (`shade check --stats`), s; drawing and comparing overlap.
    split: serde_json::Value,
    /// Whether every scene passed against the references.
    passed: bool,
    /// The folder drawn in one process with the specialised pipelines and with the general
    /// one (`shade render FOLDER [--general]`), s, medians.
    specialised_s: Summary,
    general_s: Summary,
    /// The pipelines the measurement favours for this suite.
    choice: &'static str,
}

/// Runs a child `shade` with `args`, returning its wall-clock seconds, exit code and stderr.
fn shade(args: &[OsString]) -> Result<(f64, i32, String)> {
    let exe = std::env::current_exe().context("cannot find the shade executable")?;
    let start = Instant::now();
    let out = Command::new(exe)
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .output()
        .context("cannot run shade")?;
    let wall = start.elapsed().as_secs_f64();
    let code = out.status.code().unwrap_or(-1);
    Ok((
        wall,
        code,
        String::from_utf8_lossy(&out.stderr).into_owned(),
    ))
}

fn os(parts: &[&dyn AsRef<std::ffi::OsStr>]) -> Vec<OsString> {
    parts.iter().map(|p| p.as_ref().to_os_string()).collect()
}

/// Copies the tree `from` to `to`, its scenes (`scenes`, at its top) renamed `NAME-SUFFIX`, so
/// that copies side by side have names of their own and keep their relative references. A
/// linked folder is linked again (to where it leads), not copied.
fn copy_tree(from: &Path, to: &Path, scenes: &[(String, PathBuf)], suffix: &str) -> Result<()> {
    std::fs::create_dir_all(to).with_context(|| format!("cannot create {}", to.display()))?;
    let entries =
        std::fs::read_dir(from).with_context(|| format!("cannot read {}", from.display()))?;
    for entry in entries {
        let entry = entry?;
        let path = entry.path();
        let name = entry.file_name().to_string_lossy().into_owned();
        let kind = entry.file_type()?;
        if kind.is_dir() {
            copy_tree(&path, &to.join(&name), &[], suffix)?;
            continue;
        }
        if kind.is_symlink() && path.is_dir() {
            #[cfg(unix)]
            std::os::unix::fs::symlink(path.canonicalize()?, to.join(&name))?;
            continue;
        }
        let renamed = match scenes
            .iter()
            .find(|(_, p)| p.file_name() == path.file_name())
        {
            Some((stem, _)) => {
                let ext = path.extension().unwrap_or_default().to_string_lossy();
                format!("{stem}-{suffix}.{ext}")
            }
            None => name,
        };
        std::fs::copy(&path, to.join(&renamed))
            .with_context(|| format!("cannot copy {}", path.display()))?;
    }
    Ok(())
}

/// Times the suite in `folder`, or `copies` copies of it side by side (in a scratch folder,
/// scenes renamed `NAME-01`, …), against `refs` (`None`: blessed into a scratch folder first):
/// `runs` times in one process and one process per scene, in turn.
pub fn run(
    folder: &Path,
    copies: usize,
    refs: Option<&Path>,
    runs: usize,
    progress: &dyn Fn(&str),
) -> Result<Suite> {
    let originals = crate::check::scene_files(&[folder.to_path_buf()], None, "check")?;
    if originals.is_empty() {
        bail!(crate::exit::BadInput(format!(
            "{}: no scenes to time",
            folder.display()
        )));
    }
    let tmp = tempfile::Builder::new()
        .prefix("shade-bench-suite-")
        .tempdir()
        .context("cannot create a scratch folder")?;
    // Copies rename every scene; a model file renamed would no longer be found by a scene file
    // that names it.
    if let Some((_, model)) = originals
        .iter()
        .find(|(_, p)| copies > 1 && crate::render::is_model(p))
    {
        bail!(crate::exit::BadInput(format!(
            "--copies {copies}: {} is a model file, which the folder's scene files may name; \
             copies rename their scenes, so time a folder of scene files (.toml)",
            model.display()
        )));
    }
    let folders: Vec<PathBuf> = if copies <= 1 {
        vec![folder.to_path_buf()]
    } else {
        let width = copies.to_string().len();
        (1..=copies)
            .map(|k| {
                let suffix = format!("{k:0width$}");
                let to = tmp.path().join(format!("copy-{suffix}"));
                copy_tree(folder, &to, &originals, &suffix).map(|()| to)
            })
            .collect::<Result<_>>()?
    };
    let scenes = crate::check::scene_files(&folders, None, "check")?;
    let out = tmp.path().join("out");
    let refs: PathBuf = match refs {
        Some(r) => r.to_path_buf(),
        None => {
            progress("blessing references into a scratch folder");
            let r = tmp.path().join("refs");
            let mut bless = os(&[&"check"]);
            bless.extend(folders.iter().map(|f| f.as_os_str().to_owned()));
            bless.extend(os(&[
                &"--refs",
                &r,
                &"--out",
                &out,
                &"--bless=all",
                &"--force",
            ]));
            let (_, code, err) = shade(&bless)?;
            if code != 0 {
                bail!("blessing the references failed ({code}): {err}");
            }
            r
        }
    };
    // One untimed run first, so Mesa's shader cache holds the suite's code for both sides.
    let mut check = os(&[&"check"]);
    check.extend(folders.iter().map(|f| f.as_os_str().to_owned()));
    check.extend(os(&[&"--refs", &refs, &"--out", &out, &"--stats"]));
    shade(&check)?;
    progress("the suite in one process, then one process per scene, in turn");
    let mut walls = Vec::new();
    let mut aparts = Vec::new();
    let mut ratios = Vec::new();
    let mut splits = Vec::new();
    let mut passed = true;
    for _ in 0..runs {
        let (wall, code, err) = shade(&check)?;
        passed &= code == 0;
        if code > 1 {
            bail!("shade check failed ({code}): {err}");
        }
        walls.push(wall);
        let line = err.lines().rev().find(|l| l.starts_with('{'));
        splits.push(line.and_then(|l| serde_json::from_str(l).ok()));
        let mut apart = 0.0;
        for (_, path) in &scenes {
            let (wall, code, err) =
                shade(&os(&[&"check", path, &"--refs", &refs, &"--out", &out]))?;
            if code > 1 {
                bail!("shade check {} failed ({code}): {err}", path.display());
            }
            apart += wall;
        }
        aparts.push(apart);
        ratios.push(apart / wall);
    }
    let together = Summary::of(&walls).context("no runs")?;
    let median_run = walls
        .iter()
        .enumerate()
        .min_by(|a, b| {
            (a.1 - together.median)
                .abs()
                .total_cmp(&(b.1 - together.median).abs())
        })
        .map_or(0, |(i, _)| i);
    let split = splits[median_run].clone().unwrap_or_default();
    progress("specialised against general pipelines");
    let drawn = tmp.path().join("drawn");
    let (mut specialised, mut general) = (Vec::new(), Vec::new());
    let render = |general: bool| {
        let mut args = os(&[&"render"]);
        args.extend(folders.iter().map(|f| f.as_os_str().to_owned()));
        args.extend(os(&[&"-o", &drawn]));
        if general {
            args.push("--general".into());
        }
        shade(&args).map(|(wall, _, _)| wall)
    };
    for _ in 0..runs {
        specialised.push(render(false)?);
        general.push(render(true)?);
    }
    let (specialised_s, general_s) = (
        Summary::of(&specialised).context("no runs")?,
        Summary::of(&general).context("no runs")?,
    );
    Ok(Suite {
        folder: folder.display().to_string(),
        copies,
        scenes: scenes.len(),
        runs,
        scenes_per_s: scenes.len() as f64 / together.median,
        speedup: Summary::of(&ratios).context("no runs")?.median,
        together_s: together,
        apart_s: Summary::of(&aparts).context("no runs")?,
        split,
        passed,
        choice: if specialised_s.median <= general_s.median {
            "specialised"
        } else {
            "general"
        },
        specialised_s,
        general_s,
    })
}

/// Prints `suite` as a table.
pub fn print(suite: &Suite) {
    println!(
        "suite {} ({} {}): {} scenes, {} runs, {}",
        suite.folder,
        suite.copies,
        if suite.copies == 1 { "copy" } else { "copies" },
        suite.scenes,
        suite.runs,
        if suite.passed {
            "every scene passed"
        } else {
            "some scenes FAILED against the references"
        }
    );
    println!(
        "  one process:          {:.3} s (±{:.3}), {:.1} scenes/s",
        suite.together_s.median,
        (suite.together_s.p75 - suite.together_s.p25) / 2.0,
        suite.scenes_per_s
    );
    println!(
        "  a process per scene:  {:.3} s (±{:.3}); one process is {:.1}× faster (the median \
         of the runs' ratios)",
        suite.apart_s.median,
        (suite.apart_s.p75 - suite.apart_s.p25) / 2.0,
        suite.speedup
    );
    let s = &suite.split;
    let f = |k: &str| {
        s.get(k)
            .and_then(serde_json::Value::as_f64)
            .unwrap_or(f64::NAN)
    };
    println!(
        "  split of one run (s): load {:.3}, compile {:.3} ({} pipelines), prepare {:.3}, \
         draw {:.3}, readback {:.3}, compare {:.3} (beside the drawing), report {:.3}; \
         peak {:.0} MB",
        f("load_s"),
        f("compile_s"),
        s.get("pipelines")
            .and_then(serde_json::Value::as_u64)
            .unwrap_or(0),
        f("prepare_s"),
        f("draw_s"),
        f("readback_s"),
        f("compare_s"),
        f("report_s"),
        f("peak_mb"),
    );
    println!(
        "  compile or run: specialised pipelines {:.3} s, the general one {:.3} s → {}",
        suite.specialised_s.median, suite.general_s.median, suite.choice
    );
}
