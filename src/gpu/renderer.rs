//! The renderer: a thin facade over the pipeline cache and the prepared scenes drawn with it.
//! It borrows the caller's device and queue and records into the caller's render pass.

use super::attachments::RendererOptions;
use super::error::RenderError;
use super::pipeline_cache::PipelineCache;
use super::prepared::PreparedScene;
use super::uniforms::Viewport;
use super::variants::{Program, WgslFiles};
use crate::scene::Scene;

/// Draws scenes with one [`Program`] into targets of one [`RendererOptions`], on the caller's
/// device. Holds no device: every method that creates GPU objects borrows the caller's.
///
/// Each object is drawn with a pipeline specialised to its
/// [`FeatureKey`](super::low_level::FeatureKey) (the shading mode, the kinds of light present,
/// whether attenuation, soft spot edges, ambient and specular are needed, ...): code a scene does
/// not need is not in its shaders. Pipelines are cached by key, so a scene whose lights only
/// moved or changed colour reuses them, and [`Renderer::update`] builds any new one a changed
/// scene needs.
///
/// ```no_run
/// # let gpu = shade::HeadlessGpu::new()?;
/// # let (device, queue) = (&gpu.device, &gpu.queue);
/// let mut scene = shade::Scene::demo();
/// let mut renderer = shade::Renderer::new(device, shade::RendererOptions::default());
/// let mut prepared = renderer.prepare(device, queue, &scene)?; // meshes, buffers, pipelines
/// scene.camera.eye.x += 1.0;
/// renderer.update(device, queue, &mut prepared, &scene, (640, 480))?; // buffer writes
/// // renderer.render(&mut pass, &prepared) inside the application's render pass
/// # Ok::<(), shade::RenderError>(())
/// ```
#[derive(Debug)]
pub struct Renderer {
    cache: PipelineCache,
}

impl Renderer {
    /// A renderer of the illumination model ([`Program::Lit`]) into targets of `options`.
    ///
    /// # Panics
    /// On a device without shade's [`required_limits`](super::required_limits) (an
    /// embedder's own device), naming the limits it lacks. [`check_device`](super::check_device)
    /// tells beforehand, and [`with_program`](Self::with_program) returns the error instead.
    #[must_use]
    pub fn new(device: &wgpu::Device, options: RendererOptions) -> Self {
        match Self::with_program(device, options, Program::Lit) {
            Ok(renderer) => renderer,
            Err(e) => panic!("{e}"),
        }
    }

    /// A renderer of `program` into targets of `options`.
    ///
    /// # Errors
    /// [`RenderError::Shader`] with naga's message (naming the user's own lines) if a
    /// [`Program::Custom`] function does not validate.
    pub fn with_program(
        device: &wgpu::Device,
        options: RendererOptions,
        program: Program,
    ) -> Result<Self, RenderError> {
        Self::with_wgsl(device, options, program, WgslFiles::default())
    }

    /// A renderer of `program` whose shaders are composed from `wgsl` rather than the built-in
    /// files ([`low_level::renderer_with_wgsl`](super::low_level::renderer_with_wgsl)).
    pub(crate) fn with_wgsl(
        device: &wgpu::Device,
        options: RendererOptions,
        program: Program,
        wgsl: WgslFiles,
    ) -> Result<Self, RenderError> {
        Ok(Self {
            cache: PipelineCache::new(device, options, program, wgsl)?,
        })
    }

    /// The options the renderer was made for.
    #[must_use]
    pub fn options(&self) -> RendererOptions {
        self.cache.options()
    }

    /// The program every object is drawn with.
    #[must_use]
    pub fn program(&self) -> &Program {
        self.cache.program()
    }

    /// How many pipelines have been built so far (they are cached by key).
    #[must_use]
    pub fn pipeline_count(&self) -> usize {
        self.cache.len()
    }

    /// Seconds spent building pipelines so far: WGSL through naga to the driver's pipeline
    /// creation. On lavapipe, llvmpipe generates each pipeline's code at its first draw, which
    /// counts as drawing, not here.
    #[must_use]
    pub fn compile_seconds(&self) -> f64 {
        self.cache.compile_time().as_secs_f64()
    }

    /// Builds later pipelines through `cache` (a [`PipelineStore`](super::PipelineStore)'s,
    /// kept on disk across processes), or through none.
    pub fn set_pipeline_cache(&mut self, cache: Option<wgpu::PipelineCache>) {
        self.cache.set_driver_cache(cache);
    }

    /// Checks `scene` ([`Scene::validate`]), uploads its meshes (reading model files), builds
    /// the pipelines its objects need and writes its uniforms for a target of the scene's image
    /// size: a draw right after it is correct. With lights that cast shadows it also draws their
    /// shadow maps, in a submission of its own on `queue` (docs/shadows.md).
    ///
    /// # Errors
    /// [`RenderError::Scene`] for a value out of range; [`RenderError::OverBudget`] for meshes
    /// or shadow maps over [`Scene::limits`]; [`RenderError::Mesh`] if a mesh cannot be built or read;
    /// [`RenderError::TooLarge`] for a buffer over the device's limits.
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &Scene,
    ) -> Result<PreparedScene, RenderError> {
        scene.validate()?;
        PreparedScene::new(&mut self.cache, device, queue, scene)
    }

    /// Brings `prepared` up to `scene` (the scene it was prepared from, changed in any way) for
    /// a target of `size` (width, height). Moving the camera, lights and materials is buffer
    /// writes only; a change that needs other shader variants (a new kind of light, ambient
    /// appearing, the eye entering a closed mesh, ...) builds those pipelines; other objects or
    /// meshes, or more lights than the buffers hold, prepare the scene again. The caller never
    /// has to. Shadow maps are drawn again (a submission of its own on `queue`, ahead of the
    /// caller's) only when a shadowed light's view or an object moved.
    ///
    /// # Errors
    /// As [`Renderer::prepare`]; [`RenderError::TooLarge`] for a size with a zero side.
    pub fn update(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        prepared: &mut PreparedScene,
        scene: &Scene,
        size: (u32, u32),
    ) -> Result<(), RenderError> {
        self.update_viewport(device, queue, prepared, scene, Viewport::whole(size))
    }

    /// [`Renderer::update`] for a target holding `viewport` (a tile of the image).
    pub(crate) fn update_viewport(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        prepared: &mut PreparedScene,
        scene: &Scene,
        viewport: Viewport,
    ) -> Result<(), RenderError> {
        for (field, value) in [("width", viewport.size.0), ("height", viewport.size.1)] {
            if value == 0 {
                return Err(RenderError::TooLarge {
                    field,
                    value: 0,
                    limit: u64::from(device.limits().max_texture_dimension_2d),
                });
            }
        }
        scene.validate()?;
        if prepared.fits(scene, self.cache.drawing().drawn) {
            prepared.rekey(&mut self.cache, device, scene);
        } else {
            *prepared = PreparedScene::new(&mut self.cache, device, queue, scene)?;
        }
        prepared.write(&self.cache, device, queue, scene, viewport);
        Ok(())
    }

    /// Whether `scene` is drawn by `prepared` as it stands: the same buffers and pipeline keys,
    /// so [`Renderer::update`] would only write buffers.
    #[cfg(feature = "report")]
    pub(crate) fn draws_as_prepared(&self, prepared: &PreparedScene, scene: &Scene) -> bool {
        prepared.fits(scene, self.cache.drawing().drawn) && prepared.has_keys_of(&self.cache, scene)
    }

    /// Records the draws of `prepared` into `pass`. The pass must target this renderer's colour
    /// format and sample count, at [`PreparedScene::size`], with a
    /// [`DEPTH_FORMAT`](super::DEPTH_FORMAT) depth attachment cleared to 0
    /// ([`FrameAttachments`](super::FrameAttachments) makes one).
    pub fn render(&self, pass: &mut wgpu::RenderPass<'_>, prepared: &PreparedScene) {
        prepared.record(&self.cache, pass);
    }

    /// Fills the whole target with the user's function (a [`Program::Custom`] renderer;
    /// otherwise nothing is drawn). `prepared` supplies the frame, lights and material (its first
    /// object's, if any).
    pub fn render_fullscreen(&self, pass: &mut wgpu::RenderPass<'_>, prepared: &PreparedScene) {
        if let Some(pipeline) = self.cache.pipeline(&self.cache.fullscreen_key()) {
            prepared.record_fullscreen(pipeline, pass);
        }
    }
}
