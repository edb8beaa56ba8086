//! `shade verify`: compare a scene's GPU render with the f64 reference ([`crate::reference`])
//! pixel by pixel within the reference's derived bounds, with no stored image; when it fails,
//! compare every term of the equation and say which is wrong, where and how
//! (`docs/verify.md`).
//!
//! - [`verify`]: one scene on the caller's device, giving a [`Verdict`] (figures per term,
//!   the shadow rule per shadow-mapped light, and a [`Verdict::sentence`]).
//! - [`verify_with`]: the same over any [`GpuImages`] source, e.g. [`WgslImages`], a renderer
//!   with planted shader bugs ([`WgslFiles`]), as the mutation tests use it.
//! - [`judge`]: the pure comparison of a [`Reference`] with GPU images.
//!
//! ```no_run
//! let gpu = shade::HeadlessGpu::new()?;
//! let scene = shade::Scene::demo();
//! let verdict = shade::verify::verify(&gpu.device, &gpu.queue, &scene, &Default::default())?;
//! assert!(verdict.passed, "{}", verdict.sentence);
//! # Ok::<(), shade::verify::VerifyError>(())
//! ```

mod artefacts;
mod compare;
mod explain;
mod images;
mod judge;
#[cfg(test)]
mod judge_tests;
mod shadow_band;
mod shadow_limits;
mod source;
mod verdict;

pub use artefacts::{Artefact, Artefacts, TermArtefacts};
pub use compare::{compare_plane, levels, linear, Pixels};
pub use explain::{count, plane_part, shadow_part};
pub use images::{heat_map, term_png};
pub use judge::{judge, Rendered, WRONG_VISIBILITY};
pub use shadow_limits::{shadow_limit, ShadowLimit, MEASURED, RESOLUTIONS};
pub use source::{GpuImages, SceneImages, WgslImages};
pub use verdict::{CoverageName, FailureKind, PlaneFigures, ShadowFigures, Verdict, Worst};

use crate::gpu::low_level::WgslFiles;
use crate::gpu::{Program, RenderError};
use crate::lighting::Term;
use crate::reference::{Reference, ReferenceError};
use crate::scene::Scene;

/// How to verify.
#[derive(Debug, Clone, Default)]
pub struct VerifyOptions {
    /// The program the scene is drawn with: [`Program::Lit`] (the default) or
    /// [`Program::General`]; a [`Program::Custom`] cannot be verified.
    pub program: Program,
    /// Compare every term even when the composite passes (slower: one GPU render per term).
    pub all_terms: bool,
}

/// Why a scene could not be verified.
#[non_exhaustive]
#[derive(Debug, thiserror::Error)]
pub enum VerifyError {
    /// The scene is drawn with a custom `user_shade` function.
    #[error(
        "cannot verify a scene drawn with a custom `user_shade` shader: the reference knows only \
         the illumination model; compare it with a stored reference (`shade check`, \
         `shade::golden::Checker::check`) instead"
    )]
    CustomShader,
    /// The reference could not be made.
    #[error("no reference: {0}")]
    Reference(#[source] ReferenceError),
    /// The GPU could not render.
    #[error("cannot render: {0}")]
    Render(#[from] RenderError),
    /// A GPU image is not the reference's size.
    #[error("the GPU's {what} is {got:?}, the reference {want:?}")]
    Size {
        /// Which image.
        what: String,
        /// Its size.
        got: (u32, u32),
        /// The reference's.
        want: (u32, u32),
    },
}

impl From<ReferenceError> for VerifyError {
    fn from(e: ReferenceError) -> Self {
        match e {
            ReferenceError::CustomShader => VerifyError::CustomShader,
            e => VerifyError::Reference(e),
        }
    }
}

/// A verification with everything it compared: the verdict, the reference and the GPU's images
/// (for artefacts).
#[derive(Debug)]
pub struct Verification {
    /// What was found.
    pub verdict: Verdict,
    /// The reference.
    pub reference: Reference,
    /// The GPU's images.
    pub rendered: Rendered,
}

/// Verifies `scene` drawn on the caller's device.
///
/// # Errors
/// [`VerifyError::CustomShader`] for [`Program::Custom`]; the reference's or the GPU's errors.
pub fn verify(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    scene: &Scene,
    options: &VerifyOptions,
) -> Result<Verdict, VerifyError> {
    verify_detailed(device, queue, scene, options).map(|v| v.verdict)
}

/// [`verify`], keeping the reference and the GPU's images.
///
/// # Errors
/// As [`verify`].
pub fn verify_detailed(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    scene: &Scene,
    options: &VerifyOptions,
) -> Result<Verification, VerifyError> {
    if matches!(options.program, Program::Custom(_)) {
        return Err(VerifyError::CustomShader);
    }
    let mut gpu = SceneImages::new(device, queue, options.program.clone())?;
    verify_with(scene, options, &mut gpu)
}

/// [`verify`] with shaders composed from `wgsl` (planted bugs: `shaders/mutations.txt`).
///
/// # Errors
/// As [`verify`].
pub fn verify_with_wgsl(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    scene: &Scene,
    wgsl: WgslFiles,
    options: &VerifyOptions,
) -> Result<Verification, VerifyError> {
    if matches!(options.program, Program::Custom(_)) {
        return Err(VerifyError::CustomShader);
    }
    let mut gpu = WgslImages::new(device, queue, options.program.clone(), wgsl)?;
    verify_with(scene, options, &mut gpu)
}

/// Verifies `scene` with the GPU images `gpu` gives: the composite and the shadow-mapped
/// lights' terms first, every other term when the composite or a shadow rule fails (or
/// [`VerifyOptions::all_terms`]).
///
/// # Errors
/// As [`verify`].
pub fn verify_with(
    scene: &Scene,
    options: &VerifyOptions,
    gpu: &mut dyn GpuImages,
) -> Result<Verification, VerifyError> {
    if matches!(options.program, Program::Custom(_)) {
        return Err(VerifyError::CustomShader);
    }
    let all = Term::of_scene(scene);
    let terms: Vec<Term> = all
        .iter()
        .copied()
        .filter(|t| *t != Term::Composite)
        .collect();
    let reference = crate::reference::render(scene, &terms)?;
    let composite = gpu.composite(scene)?;
    // The shadow rule needs each shadowed light's visibility, diffuse and specular.
    let first: Vec<Term> = terms
        .iter()
        .copied()
        .filter(|t| t.light().is_some_and(|i| scene.lights[i].shadows))
        .collect();
    let mut rendered = Rendered {
        composite,
        terms: gpu.terms(scene, &first)?,
    };
    let mut verdict = judge(scene, &reference, &rendered)?;
    if !verdict.passed || options.all_terms {
        let rest: Vec<Term> = terms
            .iter()
            .copied()
            .filter(|t| !first.contains(t))
            .collect();
        rendered.terms.extend(gpu.terms(scene, &rest)?);
        rendered.terms.sort_by_key(|(t, _)| *t);
        verdict = judge(scene, &reference, &rendered)?;
    }
    Ok(Verification {
        verdict,
        reference,
        rendered,
    })
}
