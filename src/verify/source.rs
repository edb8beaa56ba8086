//! Where verify's GPU images come from: [`GpuImages`], with the renderer as shipped
//! ([`SceneImages`]) and one whose shaders are composed from other WGSL ([`WgslImages`]).

use std::collections::HashMap;

use crate::gpu::low_level::{renderer_with_wgsl, WgslFiles};
use crate::gpu::{
    term_scene, FloatTarget, ImageRenderer, Program, RenderError, Renderer, RendererOptions,
    TermRenderer,
};
use crate::lighting::Term;
use crate::scene::Scene;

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
/// [`ImageRenderer`] per encoding, the terms through a [`TermRenderer`] (both kept between
/// scenes, with their pipelines).
pub struct SceneImages<'d> {
    device: &'d wgpu::Device,
    queue: &'d wgpu::Queue,
    program: Program,
    renderers: HashMap<RendererOptions, ImageRenderer>,
    terms: Option<TermRenderer>,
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
            terms: None,
        })
    }
}

impl GpuImages for SceneImages<'_> {
    fn composite(&mut self, scene: &Scene) -> Result<image::RgbaImage, RenderError> {
        let (device, program) = (self.device, self.program.clone());
        composite_of(&mut self.renderers, device, self.queue, scene, |options| {
            Renderer::with_program(device, options, program)
        })
    }

    fn terms(
        &mut self,
        scene: &Scene,
        terms: &[Term],
    ) -> Result<Vec<(Term, image::Rgba32FImage)>, RenderError> {
        if terms.is_empty() {
            return Ok(Vec::new());
        }
        if self.terms.is_none() {
            self.terms = Some(TermRenderer::new(self.device, self.queue)?);
        }
        let Some(renderer) = self.terms.as_mut() else {
            return Ok(Vec::new());
        };
        terms
            .iter()
            .map(|t| Ok((*t, renderer.render(self.device, self.queue, scene, *t)?)))
            .collect()
    }
}

/// A renderer whose shaders are composed from `wgsl` (the WGSL mutation tests' planted bugs):
/// the composite, and each term as [`render_terms`](crate::gpu::render_terms) draws it (the
/// derived scene of [`term_scene`], visibility through [`Program::Visibility`]), with the same
/// shaders, so a bug planted in one term shows in that term's image.
pub struct WgslImages<'d> {
    device: &'d wgpu::Device,
    queue: &'d wgpu::Queue,
    composite: HashMap<RendererOptions, ImageRenderer>,
    float: ImageRenderer,
    float_options: RendererOptions,
    visibility: Option<ImageRenderer>,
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
            float_options: options,
            visibility: None,
            program,
            wgsl,
        })
    }
}

impl GpuImages for WgslImages<'_> {
    fn composite(&mut self, scene: &Scene) -> Result<image::RgbaImage, RenderError> {
        let (device, program, wgsl) = (self.device, self.program.clone(), self.wgsl.clone());
        composite_of(&mut self.composite, device, self.queue, scene, |options| {
            renderer_with_wgsl(device, options, program, wgsl)
        })
    }

    fn terms(
        &mut self,
        scene: &Scene,
        terms: &[Term],
    ) -> Result<Vec<(Term, image::Rgba32FImage)>, RenderError> {
        let mut out = Vec::new();
        for t in terms {
            let derived = term_scene(scene, *t)?;
            let images = if matches!(t, Term::Shadow(_)) {
                if self.visibility.is_none() {
                    let r = renderer_with_wgsl(
                        self.device,
                        self.float_options,
                        Program::Visibility,
                        self.wgsl.clone(),
                    )?;
                    self.visibility = Some(ImageRenderer::new(self.device, self.queue, r));
                }
                self.visibility.as_mut().unwrap_or(&mut self.float)
            } else {
                &mut self.float
            };
            out.push((*t, images.render_f32(self.device, self.queue, &derived)?));
        }
        Ok(out)
    }
}

/// `scene`'s composite drawn by the renderer of its encoding in `renderers`, made by `make` on
/// first use and kept for later scenes.
fn composite_of(
    renderers: &mut HashMap<RendererOptions, ImageRenderer>,
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    scene: &Scene,
    make: impl FnOnce(RendererOptions) -> Result<Renderer, RenderError>,
) -> Result<image::RgbaImage, RenderError> {
    let options = RendererOptions::for_encoding(scene.image.encoding);
    let images = match renderers.entry(options) {
        std::collections::hash_map::Entry::Occupied(e) => e.into_mut(),
        std::collections::hash_map::Entry::Vacant(e) => {
            e.insert(ImageRenderer::new(device, queue, make(options)?))
        }
    };
    images.render(device, queue, scene)
}
