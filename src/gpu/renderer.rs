//! The renderer: layouts, shader variants and pipelines built from the caller's device (and
//! cached by [`FeatureKey`]), and draws recorded into the caller's render pass.

use std::collections::HashMap;

use super::features::{Drawing, FeatureKey, TargetWrite};
use super::pipelines::{self, PipelineKind};
use super::prepared::PreparedScene;
use super::shader::{custom_shader_source, user_variant_source, validate_wgsl, variant_source};
use super::RenderError;
use crate::scene::Scene;

/// What the renderer draws into.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct RendererOptions {
    /// Format of the colour target. An `*Srgb` format encodes on write; any other stores linear
    /// values.
    pub color_format: wgpu::TextureFormat,
    /// Samples per pixel of the colour and depth targets (1 or 4).
    pub sample_count: u32,
}

impl RendererOptions {
    /// What the headless path renders `encoding` into: [`format_for`](super::format_for)`(encoding)`,
    /// one sample per pixel.
    #[must_use]
    pub fn for_encoding(encoding: crate::scene::Encoding) -> Self {
        Self {
            color_format: super::format_for(encoding),
            sample_count: 1,
        }
    }
}

impl Default for RendererOptions {
    fn default() -> Self {
        Self {
            color_format: wgpu::TextureFormat::Rgba8UnormSrgb,
            sample_count: 1,
        }
    }
}

/// Pipelines and layouts for one target configuration. Holds no device: every method that
/// creates GPU objects borrows the caller's.
///
/// Each object is drawn with a pipeline specialised to its [`FeatureKey`] (the shading mode,
/// the kinds of light present, whether attenuation, soft spot edges, ambient and specular are
/// needed, ...): code a scene does not need is not in its shaders. Pipelines are cached by key,
/// so re-preparing a scene whose lights only moved or changed colour reuses them, while adding a
/// new kind of light builds new ones. [`Renderer::general_shader`] turns specialisation off.
#[derive(Debug)]
pub struct Renderer {
    options: RendererOptions,
    frame_layout: wgpu::BindGroupLayout,
    object_layout: wgpu::BindGroupLayout,
    pipeline_layout: wgpu::PipelineLayout,
    user_wgsl: Option<String>,
    floor: bool,
    uber: bool,
    modules: HashMap<FeatureKey, wgpu::ShaderModule>,
    pipelines: HashMap<FeatureKey, wgpu::RenderPipeline>,
}

fn uniform_entry(binding: u32, dynamic: bool) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: dynamic,
            min_binding_size: None,
        },
        count: None,
    }
}

impl Renderer {
    /// Creates the layouts on `device`; shaders and pipelines are built by [`Renderer::prepare`]
    /// for the scenes it is given.
    #[must_use]
    pub fn new(device: &wgpu::Device, options: RendererOptions) -> Self {
        let frame_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("shade frame"),
            entries: &[
                uniform_entry(0, false),
                // The first UNIFORM_LIGHTS lights, then the rest (shaders/mesh.wgsl).
                uniform_entry(1, false),
                wgpu::BindGroupLayoutEntry {
                    binding: 2,
                    visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Storage { read_only: true },
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                    count: None,
                },
            ],
        });
        let object_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("shade object"),
            entries: &[uniform_entry(0, true)],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("shade"),
            bind_group_layouts: &[Some(&frame_layout), Some(&object_layout)],
            immediate_size: 0,
        });
        Self {
            options,
            frame_layout,
            object_layout,
            pipeline_layout,
            user_wgsl: None,
            floor: false,
            uber: false,
            modules: HashMap::new(),
            pipelines: HashMap::new(),
        }
    }

    /// A renderer that draws every object with the caller's WGSL function
    /// `fn user_shade(s: Surface) -> vec3<f32>` instead of the built-in shading modes (see
    /// `shaders/custom.wgsl` for `Surface` and what the function may use), and that can fill the
    /// whole target with it ([`Renderer::render_fullscreen`]).
    ///
    /// # Errors
    /// [`RenderError::Shader`] with naga's message if the composed WGSL does not validate.
    pub fn with_custom_shader(
        device: &wgpu::Device,
        options: RendererOptions,
        user_wgsl: &str,
    ) -> Result<Self, RenderError> {
        validate_wgsl("user shader", &custom_shader_source(user_wgsl)).map_err(|message| {
            RenderError::Shader {
                name: "user shader".into(),
                message,
            }
        })?;
        let mut renderer = Self::new(device, options);
        renderer.user_wgsl = Some(user_wgsl.to_string());
        Ok(renderer)
    }

    /// The benchmark floor: draws every object's geometry with the same vertex buffers,
    /// transforms, culling and depth test as the shading modes, and a fragment stage that writes
    /// one constant colour (`shaders/floor.wgsl`). What a frame costs without the illumination
    /// model: `shade bench` reports each scene's time as a ratio to it.
    #[must_use]
    pub fn floor(device: &wgpu::Device, options: RendererOptions) -> Self {
        let mut renderer = Self::new(device, options);
        renderer.floor = true;
        renderer
    }

    /// Every object's pipeline kind when it does not follow the object's shading mode.
    pub(crate) fn drawn_as(&self) -> Option<PipelineKind> {
        if self.user_wgsl.is_some() {
            Some(PipelineKind::Custom)
        } else if self.floor {
            Some(PipelineKind::Floor { faceted: false })
        } else {
            None
        }
    }

    /// How this renderer draws every object (the kind, specialisation, target write).
    pub(crate) fn drawing(&self) -> Drawing {
        Drawing {
            drawn_as: self.drawn_as(),
            uber: self.uber,
            target: TargetWrite::of(self.options.color_format),
        }
    }

    /// The key of the full-image pipeline of a custom-shader renderer.
    pub(crate) fn fullscreen_key(&self) -> FeatureKey {
        FeatureKey {
            target: TargetWrite::of(self.options.color_format),
            ..FeatureKey::general(PipelineKind::Fullscreen)
        }
    }

    /// With `true`, every object is drawn with the general shader that holds every feature and
    /// chooses at run time (for comparison with the specialised variants).
    #[must_use]
    pub fn general_shader(mut self, on: bool) -> Self {
        self.uber = on;
        self
    }

    /// Whether this renderer runs a user's shader.
    #[must_use]
    pub fn is_custom(&self) -> bool {
        self.user_wgsl.is_some()
    }

    /// Whether specialisation is off.
    #[must_use]
    pub fn is_general(&self) -> bool {
        self.uber
    }

    /// The options the renderer was made for.
    #[must_use]
    pub fn options(&self) -> RendererOptions {
        self.options
    }

    /// How many pipelines have been built so far (they are cached by key).
    #[must_use]
    pub fn pipeline_count(&self) -> usize {
        self.pipelines.len()
    }

    /// Builds (or finds) the pipeline of `key`.
    pub(crate) fn ensure_pipeline(&mut self, device: &wgpu::Device, key: FeatureKey) {
        if self.pipelines.contains_key(&key) {
            return;
        }
        let source_key = key.source_key();
        let user = self.user_wgsl.as_deref();
        let module = self.modules.entry(source_key).or_insert_with(|| {
            let source = match user {
                Some(user) => user_variant_source(&source_key, user),
                None => variant_source(&source_key),
            };
            device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("shade shader variant"),
                source: wgpu::ShaderSource::Wgsl(source.into()),
            })
        });
        let pipeline = pipelines::create(device, &self.pipeline_layout, module, self.options, key);
        self.pipelines.insert(key, pipeline);
    }

    pub(crate) fn pipeline(&self, key: &FeatureKey) -> Option<&wgpu::RenderPipeline> {
        self.pipelines.get(key)
    }

    pub(crate) fn layouts(&self) -> (&wgpu::BindGroupLayout, &wgpu::BindGroupLayout) {
        (&self.frame_layout, &self.object_layout)
    }

    /// Uploads `scene`'s meshes, lights and materials, loading mesh files as needed, and builds
    /// the pipelines its objects use. Call [`PreparedScene::update`] before the first render.
    ///
    /// # Errors
    /// [`RenderError::Mesh`] if a mesh cannot be built or loaded; [`RenderError::InvalidScene`]
    /// if an object names a material the scene does not have.
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        scene: &Scene,
    ) -> Result<PreparedScene, RenderError> {
        PreparedScene::new(self, device, scene)
    }

    /// Records the draws of `prepared` into `pass`. The pass must target this renderer's colour
    /// format and sample count, with a [`super::DEPTH_FORMAT`] depth attachment cleared to 0.
    pub fn render(&self, pass: &mut wgpu::RenderPass<'_>, prepared: &PreparedScene) {
        prepared.record(self, pass);
    }

    /// Fills the whole target with the user's function (a renderer made by
    /// [`Renderer::with_custom_shader`]; otherwise nothing is drawn). `prepared` supplies the
    /// frame, lights and material (its first object's, if any).
    pub fn render_fullscreen(&self, pass: &mut wgpu::RenderPass<'_>, prepared: &PreparedScene) {
        if let Some(pipeline) = self.pipelines.get(&self.fullscreen_key()) {
            prepared.record_fullscreen(pipeline, pass);
        }
    }
}
