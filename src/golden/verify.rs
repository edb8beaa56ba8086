//! Golden tests with no stored image: [`Checker::verify`] and
//! [`assert_verified!`](crate::assert_verified) compare a scene's render with the f64
//! reference ([`crate::verify`]), and record the case in the checker's output folder
//! (`<name>.case.json`, `results.json`) as [`Checker::check`] does, so `shade check --merge`
//! and the HTML report see it.

use std::path::{Path, PathBuf};

use super::checker::Checker;
use super::record::write_case;
use super::results::{Case, Figures, Images, Status, TermFiles, Verified};
use super::GoldenError;
use crate::scene::Scene;
use crate::verify::{verify_with, GpuImages, SceneImages, Verdict, VerifyError, VerifyOptions};

/// Why [`Checker::verify`] failed.
#[non_exhaustive]
#[derive(Debug, thiserror::Error)]
pub enum VerifyFailure {
    /// The render is not within the reference's bounds.
    #[error("verify `{name}` failed: {}\n  verdict: {}\n{}", verdict.sentence, verdict_path.display(), artefact_lines(.images))]
    Failed {
        /// The case's name.
        name: String,
        /// What was found.
        verdict: Box<Verdict>,
        /// `<out>/<name>.verdict.json`.
        verdict_path: PathBuf,
        /// The images written: the composite's, then each guilty term's.
        images: Vec<PathBuf>,
    },
    /// The scene could not be verified.
    #[error("verify `{name}`: {source}")]
    Error {
        /// The case's name.
        name: String,
        /// Why.
        #[source]
        source: Box<VerifyError>,
    },
}

fn artefact_lines(images: &[PathBuf]) -> String {
    images
        .iter()
        .map(|p| format!("  image: {}", p.display()))
        .collect::<Vec<_>>()
        .join("\n")
}

impl Checker {
    /// Verifies `scene`, drawn on the caller's device, against the f64 reference: no stored
    /// image. Writes the verdict (`NAME.verdict.json`) into the output folder, and on failure
    /// the images of the composite and of each guilty term too; either way records the case
    /// there, marked as verified (nothing of it can be accepted as a reference).
    ///
    /// # Errors
    /// [`VerifyFailure::Failed`] with the verdict's sentence and the artefacts' paths;
    /// [`VerifyFailure::Error`] when the scene cannot be verified (a custom shader among them).
    pub fn verify(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        name: &str,
        scene: &Scene,
    ) -> Result<Verdict, VerifyFailure> {
        self.verify_with(device, queue, name, scene, &VerifyOptions::default())
    }

    /// [`verify`](Self::verify) under `options`.
    ///
    /// # Errors
    /// As [`verify`](Self::verify).
    pub fn verify_with(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        name: &str,
        scene: &Scene,
        options: &VerifyOptions,
    ) -> Result<Verdict, VerifyFailure> {
        match SceneImages::new(device, queue, options.program.clone()) {
            Ok(mut images) => self.verify_using(name, scene, options, &mut images),
            Err(e) => {
                let e = VerifyError::from(e);
                let mut case = Case::new(name);
                case.status = Status::Error;
                case.message = e.to_string();
                if let Err(io) = self.record_verified(case) {
                    log::warn!("verify `{name}`: cannot record the case: {io}");
                }
                Err(VerifyFailure::Error {
                    name: name.to_owned(),
                    source: Box::new(e),
                })
            }
        }
    }

    /// [`verify_with`](Self::verify_with) over the GPU images `gpu` gives (e.g. a
    /// [`WgslImages`](crate::verify::WgslImages) with a planted bug).
    ///
    /// # Errors
    /// As [`verify`](Self::verify).
    pub fn verify_using(
        &self,
        name: &str,
        scene: &Scene,
        options: &VerifyOptions,
        gpu: &mut dyn GpuImages,
    ) -> Result<Verdict, VerifyFailure> {
        let start = std::time::Instant::now();
        let error = |source| VerifyFailure::Error {
            name: name.to_owned(),
            source: Box::new(source),
        };
        let outcome = verify_with(scene, options, gpu);
        let out = self.output_dir();
        let mut case = Case::new(name);
        let result = match outcome {
            Ok(v) => {
                case.message = v.verdict.sentence.clone();
                case.figures = Some(Figures::of_verdict(&v.verdict));
                let verdict_file = format!("{name}.verdict.json");
                let verdict_path = out.join(&verdict_file);
                let written = std::fs::create_dir_all(out)
                    .and_then(|()| std::fs::write(&verdict_path, v.verdict.to_json()));
                let mut verified = Verified {
                    verdict: Some(verdict_file),
                    terms: Vec::new(),
                };
                if let Err(e) = written {
                    log::warn!("cannot write {}: {e}", verdict_path.display());
                    verified.verdict = None;
                }
                if v.verdict.passed {
                    case.verified = Some(verified);
                    Ok(v.verdict)
                } else {
                    case.status = Status::Fail;
                    let (images, terms, paths) = write_images(out, name, &v);
                    case.images = images;
                    verified.terms = terms;
                    case.verified = Some(verified);
                    Err(VerifyFailure::Failed {
                        name: name.to_owned(),
                        verdict: Box::new(v.verdict),
                        verdict_path,
                        images: paths,
                    })
                }
            }
            Err(e) => {
                case.status = Status::Error;
                case.message = e.to_string();
                Err(error(e))
            }
        };
        case.seconds = start.elapsed().as_secs_f64();
        if let Err(e) = self.record_verified(case) {
            log::warn!("verify `{name}`: cannot record the case: {e}");
        }
        result
    }

    fn record_verified(&self, case: Case) -> Result<(), GoldenError> {
        match self.recording() {
            Some(context) => write_case(&context, case),
            None => Ok(()),
        }
    }
}

impl Figures {
    /// The figures of a verified scene's composite, in 8-bit levels, as the golden report
    /// shows a comparison's: pixels over their bound stand for the pixels beyond the tolerance.
    #[must_use]
    pub fn of_verdict(v: &Verdict) -> Figures {
        let c = &v.composite;
        Figures {
            size: (v.width, v.height),
            size_mismatch: None,
            max_delta: c
                .worst
                .map_or(0, |w| w.delta.abs().round().clamp(0.0, 255.0) as u8),
            bad_pixels: c.over,
            bad_fraction: if c.compared == 0 {
                0.0
            } else {
                c.over as f64 / c.compared as f64
            },
            bad_bbox: c.region,
            worst: c.worst.map(|w| (w.x, w.y)),
        }
    }
}

/// Writes a failing case's images (a failure to write is logged: the test fails on the verdict):
/// the composite's, each guilty term's whose three were written, and every path written.
fn write_images(
    out: &Path,
    name: &str,
    v: &crate::verify::Verification,
) -> (Images, Vec<TermFiles>, Vec<PathBuf>) {
    let artefacts = v.artefacts(name);
    let mut paths = Vec::new();
    let mut put = |a: &crate::verify::Artefact| -> Option<String> {
        let path = out.join(&a.file);
        match crate::output::write_png(&a.image, &path) {
            Ok(()) => {
                paths.push(path);
                Some(a.file.clone())
            }
            Err(e) => {
                log::warn!("cannot write {}: {e}", path.display());
                None
            }
        }
    };
    let images = Images {
        actual: put(&artefacts.actual),
        reference: put(&artefacts.reference),
        diff: put(&artefacts.diff),
        flip: None,
    };
    let terms = artefacts
        .terms
        .iter()
        .filter_map(|t| {
            let [gpu, reference, heat] = [&t.gpu, &t.reference, &t.heat].map(&mut put);
            Some(TermFiles {
                name: t.name.clone(),
                gpu: gpu?,
                reference: reference?,
                heat: heat?,
            })
        })
        .collect();
    (images, terms, paths)
}
