//! Where verify's GPU images come from: [`GpuImages`], with the renderer as shipped
//! ([`SceneImages`]) and one whose shaders are composed from other WGSL ([`WgslImages`]).

use std::collections::HashMap;

use glam::DVec3;

use crate::gpu::low_level::{renderer_with_wgsl, WgslFiles};
use crate::gpu::{FloatTarget, ImageRenderer, Program, RenderError, Renderer, RendererOptions};
use crate::lighting::Term;
use crate::scene::{Ambient, Encoding, Scene, ToneMap};

/// A source of the GPU's images of a scene.
pub trait GpuImages {
    /// The composite, as `shade render` writes it.
    ///
    /// # Errors
    /// The renderer's.
    fn composite(&mut self, scene: &Scene) -> Result<image::RgbaImage, RenderError>;
    /// The images of `terms` (none of them [`Term::Composite`]), linear, in order; a term the
    /// source cannot draw is left out.
    ///
    /// # Errors
    /// The renderer's.
    fn terms(
        &mut self,
        scene: &Scene,
        terms: &[Term],
    ) -> Result<Vec<(Term, image::Rgba32FImage)>, RenderError>;
}

/// The renderer as shipped, on the caller's device: the composite through an
/// [`ImageRenderer`] per encoding (kept between scenes), the terms through
/// [`render_terms`](crate::gpu::render_terms).
pub struct SceneImages<'d> {
    device: &'d wgpu::Device,
    queue: &'d wgpu::Queue,
    program: Program,
    renderers: HashMap<RendererOptions, ImageRenderer>,
}

impl<'d> SceneImages<'d> {
    /// Images drawn with `program` on `device`.
    ///
    /// # Errors
    /// [`RenderError`] when `program` cannot be made.
    pub fn new(
        device: &'d wgpu::Device,
        queue: &'d wgpu::Queue,
        program: Program,
    ) -> Result<Self, RenderError> {
        Renderer::with_program(device, RendererOptions::default(), program.clone())?;
        Ok(Self {
            device,
            queue,
            program,
            renderers: HashMap::new(),
        })
    }
}

impl GpuImages for SceneImages<'_> {
    fn composite(&mut self, scene: &Scene) -> Result<image::RgbaImage, RenderError> {
        let options = RendererOptions::for_encoding(scene.image.encoding);
        let images = match self.renderers.entry(options) {
            std::collections::hash_map::Entry::Occupied(e) => e.into_mut(),
            std::collections::hash_map::Entry::Vacant(e) => {
                let r = Renderer::with_program(self.device, options, self.program.clone())?;
                e.insert(ImageRenderer::new(self.device, self.queue, r))
            }
        };
        images.render(self.device, self.queue, scene)
    }

    fn terms(
        &mut self,
        scene: &Scene,
        terms: &[Term],
    ) -> Result<Vec<(Term, image::Rgba32FImage)>, RenderError> {
        if terms.is_empty() {
            return Ok(Vec::new());
        }
        let images = crate::gpu::render_terms(self.device, self.queue, scene, terms)?;
        Ok(terms.iter().copied().zip(images).collect())
    }
}

/// A renderer whose shaders are composed from `wgsl` (the WGSL mutation tests' planted bugs).
/// Its term images are the scene with the rest of the equation taken out of the scene itself
/// (the other lights removed, the other factors zeroed, no tone map), drawn with the same
/// shaders into a float target, so a bug planted in one term shows in that term's image. It
/// has no visibility images: the shadow rule is not judged with it.
pub struct WgslImages<'d> {
    device: &'d wgpu::Device,
    queue: &'d wgpu::Queue,
    composite: HashMap<RendererOptions, ImageRenderer>,
    float: ImageRenderer,
    program: Program,
    wgsl: WgslFiles,
}

impl<'d> WgslImages<'d> {
    /// Images drawn with `program` composed from `wgsl` on `device`.
    ///
    /// # Errors
    /// [`RenderError`] when the shaders cannot be made (e.g. a mutation that does not compile).
    pub fn new(
        device: &'d wgpu::Device,
        queue: &'d wgpu::Queue,
        program: Program,
        wgsl: WgslFiles,
    ) -> Result<Self, RenderError> {
        let options = FloatTarget::best(device)?.options();
        let float = renderer_with_wgsl(device, options, program.clone(), wgsl.clone())?;
        Ok(Self {
            device,
            queue,
            composite: HashMap::new(),
            float: ImageRenderer::new(device, queue, float),
            program,
            wgsl,
        })
    }
}

/// `scene` with only `term` left of the equation, untone-mapped and linear; `None` for a term
/// this cannot isolate (visibility).
#[must_use]
pub fn isolated(scene: &Scene, term: Term) -> Option<Scene> {
    let mut s = scene.clone();
    s.image.tone_map = ToneMap::None;
    s.image.encoding = Encoding::Linear;
    s.image.background = DVec3::ZERO;
    let keep_ambient = term == Term::Ambient;
    if !keep_ambient {
        s.ambient = Ambient {
            color: DVec3::ZERO,
            intensity: 0.0,
        };
    }
    match term {
        Term::Ambient | Term::Emission => s.lights.clear(),
        Term::Diffuse(i) | Term::Specular(i) => {
            let light = scene.lights.get(i)?.clone();
            s.lights = vec![light];
        }
        _ => return None,
    }
    for (_, m) in &mut s.materials {
        if term != Term::Emission {
            m.ke = DVec3::ZERO;
            m.maps.ke = None;
        }
        if !matches!(term, Term::Diffuse(_)) {
            m.kd = DVec3::ZERO;
            m.maps.kd = None;
        }
        if !matches!(term, Term::Specular(_)) {
            m.ks = DVec3::ZERO;
            m.maps.ks = None;
        }
        if term != Term::Ambient {
            m.ka = DVec3::ZERO;
            m.maps.ka = None;
        }
    }
    Some(s)
}

impl GpuImages for WgslImages<'_> {
    fn composite(&mut self, scene: &Scene) -> Result<image::RgbaImage, RenderError> {
        let options = RendererOptions::for_encoding(scene.image.encoding);
        let images = match self.composite.entry(options) {
            std::collections::hash_map::Entry::Occupied(e) => e.into_mut(),
            std::collections::hash_map::Entry::Vacant(e) => {
                let r = renderer_with_wgsl(
                    self.device,
                    options,
                    self.program.clone(),
                    self.wgsl.clone(),
                )?;
                e.insert(ImageRenderer::new(self.device, self.queue, r))
            }
        };
        images.render(self.device, self.queue, scene)
    }

    fn terms(
        &mut self,
        scene: &Scene,
        terms: &[Term],
    ) -> Result<Vec<(Term, image::Rgba32FImage)>, RenderError> {
        let mut out = Vec::new();
        for t in terms {
            let Some(s) = isolated(scene, *t) else {
                // No isolated image (visibility): left out, never a black image to blame.
                continue;
            };
            out.push((*t, self.float.render_f32(self.device, self.queue, &s)?));
        }
        Ok(out)
    }
}
