//! Term images on the GPU: any single term of the equation rendered with the rest left out by
//! the specialiser (`shade render --terms`, `shade verify`).
//!
//! Each image is linear and unclamped (no tone map), read back from a float target, the same
//! size as the scene's image; [`Term::Composite`] is the scene's own render, tone mapped, in the
//! same linear float form (before encoding), as [`render_image_f32`](super::render_image_f32)
//! gives it.
//!
//! A term is the render of a derived scene ([`term_scene`]): the scene's camera, objects,
//! shading modes, culling, depth test, masks, vertex colours, normal maps and texture maps, with
//! only the term's part of the equation left in it. Its feature keys then leave every other
//! part's code out of its shaders (`src/gpu/variants/key.rs`):
//!
//! | term          | lights    | ambient | k_d  | k_s  | k_e  | program                         |
//! |---------------|-----------|---------|------|------|------|---------------------------------|
//! | `ambient`     | none      | kept    | —    | —    | 0    | [`Program::Lit`]                |
//! | `emission`    | none      | 0       | —    | —    | kept | [`Program::Lit`]                |
//! | `diffuse_i`   | light i   | 0       | kept | 0    | 0    | [`Program::Lit`]                |
//! | `specular_i`  | light i   | 0       | 0    | kept | 0    | [`Program::Lit`]                |
//! | `shadow_i`    | light i   | 0       | 0    | 0    | 0    | [`Program::Visibility`]         |
//!
//! and in every one the tone map is none and the background black. A zeroed k_s leaves the
//! specular code out (key `specular`), a zeroed k_d the diffuse code (key `diffuse`), no light
//! every light's code, zero ambient or emission theirs (keys `ambient`, `emissive`), and tone
//! map none the tone map's. A zeroed k_d keeps its map bound where the material masks or blends
//! (the map's alpha decides which fragments are drawn).
//! Light i keeps its shadows, so its diffuse and specular terms carry V_i; `shadow_i` is V_i
//! itself, where the mode evaluates the model (per polygon, vertex or pixel), 1 on every surface
//! for a light without shadows. Drawn pixels have alpha 1 (a blended material: its alpha);
//! background pixels are RGB 0 with alpha 1 (the target is cleared to opaque black). On GL the
//! float target is `Rgba32Uint` holding f32 bit patterns, and its clear colour is not converted
//! to bits (a bug of the float target's clear, outside this module): there the background's
//! alpha reads 1.4e-45 (the bits of the integer 1), and the composite's background RGB reads 0
//! whatever the scene's background.

use crate::lighting::Term;
use crate::scene::{Scene, ToneMap};
use crate::SceneError;

use super::error::RenderError;
use super::float_target::FloatTarget;
use super::image_renderer::ImageRenderer;
use super::renderer::Renderer;
use super::variants::Program;

/// Renders each of `terms` of `scene` on the caller's device, in order (one [`TermRenderer`]:
/// terms with equal feature keys share pipelines).
///
/// # Errors
/// As [`render_image_f32`](super::render_image_f32); [`RenderError::Scene`] (a
/// [`SceneError::Value`] naming `lights`) for a term that names a light the scene does not have,
/// before anything is drawn.
pub fn render_terms(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    scene: &Scene,
    terms: &[Term],
) -> Result<Vec<image::Rgba32FImage>, RenderError> {
    for &term in terms {
        check_term(scene, term)?;
    }
    let mut renderer = TermRenderer::new(device, queue)?;
    terms
        .iter()
        .map(|&term| renderer.render(device, queue, scene, term))
        .collect()
}

/// Term images of many scenes, or many terms, one after another: an [`ImageRenderer`] with a
/// float target for the terms of the illumination model, and one of [`Program::Visibility`] for
/// the shadow terms (made on first use). Pipelines are kept across terms and scenes.
#[derive(Debug)]
pub struct TermRenderer {
    target: FloatTarget,
    lit: ImageRenderer,
    visibility: Option<ImageRenderer>,
}

impl TermRenderer {
    /// A term renderer into the best float target of `device` ([`FloatTarget::best`]).
    ///
    /// # Errors
    /// As [`FloatTarget::best`].
    pub fn new(device: &wgpu::Device, queue: &wgpu::Queue) -> Result<Self, RenderError> {
        let target = FloatTarget::best(device)?;
        let lit = ImageRenderer::new(device, queue, Renderer::new(device, target.options()));
        Ok(Self {
            target,
            lit,
            visibility: None,
        })
    }

    /// Renders `term` of `scene`.
    ///
    /// # Errors
    /// As [`render_terms`].
    pub fn render(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &Scene,
        term: Term,
    ) -> Result<image::Rgba32FImage, RenderError> {
        let derived = term_scene(scene, term)?;
        let images = if matches!(term, Term::Shadow(_)) {
            if self.visibility.is_none() {
                let renderer =
                    Renderer::with_program(device, self.target.options(), Program::Visibility)?;
                self.visibility = Some(ImageRenderer::new(device, queue, renderer));
            }
            match self.visibility.as_mut() {
                Some(v) => v,
                None => &mut self.lit,
            }
        } else {
            &mut self.lit
        };
        images.render_f32(device, queue, &derived)
    }

    /// Pipelines built so far, over both renderers.
    #[must_use]
    pub fn pipeline_count(&self) -> usize {
        self.lit.renderer().pipeline_count()
            + self
                .visibility
                .as_ref()
                .map_or(0, |v| v.renderer().pipeline_count())
    }
}

/// The scene whose render is `term` of `scene` (see the module's table; [`Term::Composite`]:
/// the scene itself). Draw a [`Term::Shadow`] scene with [`Program::Visibility`], every other
/// one with [`Program::Lit`].
///
/// # Errors
/// [`RenderError::Scene`] for a term naming a light `scene` does not have.
pub fn term_scene(scene: &Scene, term: Term) -> Result<Scene, RenderError> {
    check_term(scene, term)?;
    let mut s = scene.clone();
    if term == Term::Composite {
        return Ok(s);
    }
    s.image.tone_map = ToneMap::None;
    s.image.background = glam::DVec3::ZERO;
    if term != Term::Ambient {
        s.ambient.intensity = 0.0;
    }
    s.lights = term
        .light()
        .and_then(|i| scene.lights.get(i))
        .map(|l| vec![*l])
        .unwrap_or_default();
    for (_, m) in &mut s.materials {
        if term != Term::Emission {
            m.ke = glam::DVec3::ZERO;
        }
        match term {
            Term::Diffuse(_) => m.ks = glam::DVec3::ZERO,
            Term::Specular(_) => m.kd = glam::DVec3::ZERO,
            Term::Shadow(_) => (m.kd, m.ks) = (glam::DVec3::ZERO, glam::DVec3::ZERO),
            _ => {}
        }
    }
    Ok(s)
}

/// A typed error for a term naming a light `scene` does not have.
fn check_term(scene: &Scene, term: Term) -> Result<(), RenderError> {
    match term.light() {
        Some(i) if i >= scene.lights.len() => Err(RenderError::Scene(SceneError::Value {
            key: "lights".into(),
            message: format!(
                "the term `{}` names light {}, but the scene has {} light{}",
                term.file_stem(),
                i + 1,
                scene.lights.len(),
                if scene.lights.len() == 1 { "" } else { "s" }
            ),
        })),
        _ => Ok(()),
    }
}
