//! `shade check` over a folder as a library call: [`check_folder`] renders every scene file of
//! a folder on the caller's device and compares each with its reference, as the CLI does, for
//! bindings (the Python wheel) that must not carry a renderer loop of their own.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use super::bless::BlessPolicy;
use super::case::case_of;
use super::checker::Checker;
use super::error::GoldenError;
use super::overlap::{check_overlapped, Drawn};
use super::results::Results;
use super::rules::Rules;
use super::tolerance::Tolerance;
use crate::gpu::{HeadlessGpu, ImageRenderer, RenderError, Renderer, RendererOptions};
use crate::scene::{Scene, SceneError};

/// What [`check_folder`] is told: where references are, where artefacts go, the tolerance and
/// what to bless.
#[derive(Debug, Clone)]
pub struct FolderCheck {
    /// The folder of reference PNGs (`<refs>/<name>.png`, or `<name>@<backend>.png`).
    pub refs: PathBuf,
    /// Where artefacts (`<name>.actual.png`, `.diff.png`, `.report.json`, `.reference.png`) and
    /// `results.json` go.
    pub out: PathBuf,
    /// The run's tolerance; a scene's `[check]` table or a `<name>.check.toml` sidecar
    /// overrides it for its case.
    pub tolerance: Tolerance,
    /// What to bless (refused under CI: [`BlessPolicy::ci`]).
    pub bless: BlessPolicy,
    /// Where to write the run's JUnit XML, as `shade check --junit` does (`None`: none).
    pub junit: Option<PathBuf>,
}

/// Why [`check_folder`] could not run (a scene that differs is a [`Status::Fail`](super::results::Status::Fail) case, not an
/// error).
#[non_exhaustive]
#[derive(Debug, thiserror::Error)]
pub enum FolderError {
    /// The folder holds no scene file, or cannot be read.
    #[error("{}: {message}", path.display())]
    Folder {
        /// The folder.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A scene file is bad: the message names the file, line, column, key and range.
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// A scene could not be rendered.
    #[error("{}: cannot render the scene: {source}", path.display())]
    Render {
        /// The scene file.
        path: PathBuf,
        /// Why (boxed, to keep the error small).
        source: Box<RenderError>,
    },
    /// A case's rules are bad, or results could not be written.
    #[error(transparent)]
    Golden(#[from] GoldenError),
}

/// The scene files (`*.toml`) of `folder`, by name, in name order.
fn scene_files(folder: &Path) -> Result<Vec<(String, PathBuf)>, FolderError> {
    let error = |message: String| FolderError::Folder {
        path: folder.to_path_buf(),
        message,
    };
    let entries = std::fs::read_dir(folder).map_err(|e| error(format!("cannot read: {e}")))?;
    let mut out: Vec<(String, PathBuf)> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_file() && p.extension().is_some_and(|e| e == "toml"))
        .map(|p| {
            let stem = p.file_stem().unwrap_or_default().to_string_lossy();
            (stem.into_owned(), p)
        })
        .collect();
    out.sort();
    if out.is_empty() {
        return Err(error("the folder holds no scene (.toml) file".to_owned()));
    }
    Ok(out)
}

/// Renders every scene file (`*.toml`) of `folder` on `gpu` and compares each with its
/// reference under its rules (a scene's `[check]` table, a `<name>.check.toml` sidecar, or the
/// run's tolerance), blessing as `check.bless` says; writes the artefacts and `results.json`
/// (what `shade check --accept` and `--merge` read), the report page `index.html` and, where
/// asked, JUnit XML into `check.out`, as `shade check` does. Every scene and its rules
/// are read before anything is rendered: a bad one stops the run.
///
/// # Errors
/// [`FolderError`] for a folder without scenes, a bad scene or rules, a render that fails, or
/// results that cannot be written.
pub fn check_folder(
    gpu: &HeadlessGpu,
    folder: &Path,
    check: &FolderCheck,
) -> Result<Results, FolderError> {
    let scenes = scene_files(folder)?;
    let mut rules = HashMap::new();
    for (name, path) in &scenes {
        Scene::load(path)?;
        let text = std::fs::read_to_string(path).map_err(|source| SceneError::Io {
            path: path.clone(),
            source,
        })?;
        let given = Rules::from_scene_toml_over(&text, path, check.tolerance)
            .map_err(|e| GoldenError::Rules(e.to_string()))?;
        if let Some(r) = given {
            rules.insert(name.clone(), r);
        }
    }
    std::fs::create_dir_all(&check.out).map_err(|e| GoldenError::io(&check.out, e))?;
    let checker = Checker::new(&check.refs)
        .output(&check.out)
        .tolerance(check.tolerance)
        .adapter_info(gpu.describe())
        .backend(gpu.backend())
        .bless(check.bless.clone())
        .record(false);
    for (name, _) in &scenes {
        checker.rules_for(name, rules.get(name))?;
    }
    // One lane, as `shade check` by default (docs/performance.md measures a second).
    let lanes: Vec<HashMap<RendererOptions, ImageRenderer>> = vec![HashMap::new()];
    let draw = |renderers: &mut HashMap<RendererOptions, ImageRenderer>,
                name: &str,
                path: &Path|
     -> Result<Drawn, FolderError> {
        // Rules that name other backends skip the case before anything is drawn, as the CLI.
        if let Some(r) = rules.get(name).filter(|r| !r.runs_on(gpu.backend())) {
            return Ok(Drawn::Case(Box::new(super::case::skipped_case(
                name,
                path,
                r,
                gpu.backend(),
            ))));
        }
        let scene = Scene::load(path)?;
        let options = RendererOptions::for_encoding(scene.image.encoding);
        let images = renderers.entry(options).or_insert_with(|| {
            let mut images =
                ImageRenderer::new(&gpu.device, &gpu.queue, Renderer::new(&gpu.device, options));
            images.time_on_gpu(false);
            images
        });
        let image = images
            .render(&gpu.device, &gpu.queue, &scene)
            .map_err(|source| FolderError::Render {
                path: path.to_path_buf(),
                source: Box::new(source),
            })?;
        Ok(Drawn::Image(image))
    };
    let check_one = |name: &str, image: &image::RgbaImage| -> Result<_, FolderError> {
        let fix = |missing| checker.fix(name, missing);
        Ok(case_of(
            &checker,
            name,
            image,
            rules.get(name),
            gpu.backend(),
            &fix,
        )?)
    };
    let (cases, _) = check_overlapped(&scenes, lanes, draw, check_one)?;
    let results = Results {
        adapter: gpu.describe(),
        backend: Some(gpu.backend().to_owned()),
        refs: Some(
            check
                .refs
                .canonicalize()
                .unwrap_or(check.refs.clone())
                .display()
                .to_string(),
        ),
        tolerance: check.tolerance,
        shard: None,
        cases,
    };
    results.write(&check.out)?;
    // The report page and JUnit of `shade check`, from the same results.
    let index = check.out.join("index.html");
    let page = super::html::html(&results, &check.out);
    let written = |path: &Path, text: String| {
        crate::output::write_atomically(path, text.as_bytes())
            .map_err(|e| GoldenError::io(path, std::io::Error::other(e.message)))
    };
    written(&index, page)?;
    if let Some(path) = &check.junit {
        written(path, super::junit::junit(&results, &check.out))?;
    }
    Ok(results)
}
