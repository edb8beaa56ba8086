//! The pipeline cache: for one target configuration ([`RendererOptions`]) and one [`Program`],
//! the bind group layouts, the shader modules and the render pipelines, built on first use from
//! the caller's device and kept by [`FeatureKey`].

use std::collections::HashMap;

use super::attachments::{RendererOptions, DEPTH_FORMAT};
use super::error::RenderError;
use super::uniforms::{FacetVertex, SmoothVertex};
use super::variants::{
    check_user_wgsl, Drawing, FeatureKey, PipelineKind, Program, TargetWrite, WgslFiles,
};
use crate::scene::ShadingMode;

/// The vertex-colour buffer (slot 1, `@location(3)`).
const COLOR_LAYOUT: wgpu::VertexBufferLayout<'static> = wgpu::VertexBufferLayout {
    array_stride: 12,
    step_mode: wgpu::VertexStepMode::Vertex,
    attributes: &wgpu::vertex_attr_array![3 => Float32x3],
};

/// The texture-coordinate buffer (the slot after the colours, `@location(4)`).
const UV_LAYOUT: wgpu::VertexBufferLayout<'static> = wgpu::VertexBufferLayout {
    array_stride: 8,
    step_mode: wgpu::VertexStepMode::Vertex,
    attributes: &wgpu::vertex_attr_array![4 => Float32x2],
};

/// The tangent buffer (the slot after the coordinates, `@location(5)`; normal maps).
const TANGENT_LAYOUT: wgpu::VertexBufferLayout<'static> = wgpu::VertexBufferLayout {
    array_stride: 16,
    step_mode: wgpu::VertexStepMode::Vertex,
    attributes: &wgpu::vertex_attr_array![5 => Float32x4],
};

/// Layouts, modules and pipelines of one renderer. Holds no device: every method that creates
/// GPU objects borrows the caller's.
#[derive(Debug)]
pub(crate) struct PipelineCache {
    options: RendererOptions,
    program: Program,
    /// The WGSL files its shaders are composed from.
    wgsl: WgslFiles,
    frame_layout: wgpu::BindGroupLayout,
    object_layout: wgpu::BindGroupLayout,
    pipeline_layout: wgpu::PipelineLayout,
    /// Group 2 (texture maps) and the layout with it, made when a textured key first needs them.
    textured: Option<(wgpu::BindGroupLayout, wgpu::PipelineLayout)>,
    /// Group 3 (shadow maps), the shadow pass and the layouts with group 3 (untextured,
    /// textured), made when a scene first has a light that casts shadows.
    shadowed: Option<Shadowed>,
    modules: HashMap<FeatureKey, wgpu::ShaderModule>,
    pipelines: HashMap<FeatureKey, wgpu::RenderPipeline>,
    /// The driver's cache new pipelines are built through (a [`PipelineStore`]'s), if any.
    ///
    /// [`PipelineStore`]: super::PipelineStore
    driver_cache: Option<wgpu::PipelineCache>,
    /// Time spent building pipelines (and their modules) so far.
    compile: std::time::Duration,
}

/// What drawing with shadows adds to a cache.
#[derive(Debug)]
pub(crate) struct Shadowed {
    pub(crate) maps: wgpu::BindGroupLayout,
    pub(crate) pass: super::shadow_maps::ShadowPass,
    plain: wgpu::PipelineLayout,
    textured: Option<wgpu::PipelineLayout>,
}

fn buffer_entry(
    binding: u32,
    ty: wgpu::BufferBindingType,
    dynamic: bool,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
        ty: wgpu::BindingType::Buffer {
            ty,
            has_dynamic_offset: dynamic,
            min_binding_size: None,
        },
        count: None,
    }
}

impl PipelineCache {
    /// The layouts for `program` drawing into targets of `options`; nothing else is built yet.
    ///
    /// # Errors
    /// [`RenderError::Shader`] with naga's message if a [`Program::Custom`] function does not
    /// validate (its errors name the user's own lines).
    pub(crate) fn new(
        device: &wgpu::Device,
        options: RendererOptions,
        program: Program,
        wgsl: WgslFiles,
    ) -> Result<Self, RenderError> {
        super::limits::check_device(device)?;
        if let Program::Custom(user) = &program {
            check_user_wgsl(&wgsl, "user shader", user).map_err(|message| RenderError::Shader {
                name: "user shader".into(),
                message,
            })?;
        }
        let uniform = wgpu::BufferBindingType::Uniform;
        let storage = wgpu::BufferBindingType::Storage { read_only: true };
        let frame_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("shade frame"),
            // The frame, the first UNIFORM_LIGHTS lights, the light table (shaders/mesh.wgsl).
            entries: &[
                buffer_entry(0, uniform, false),
                buffer_entry(1, uniform, false),
                buffer_entry(2, storage, false),
            ],
        });
        let object_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("shade object"),
            entries: &[buffer_entry(0, uniform, true)],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("shade"),
            bind_group_layouts: &[Some(&frame_layout), Some(&object_layout)],
            immediate_size: 0,
        });
        Ok(Self {
            options,
            program,
            wgsl,
            frame_layout,
            object_layout,
            pipeline_layout,
            textured: None,
            shadowed: None,
            modules: HashMap::new(),
            pipelines: HashMap::new(),
            driver_cache: None,
            compile: std::time::Duration::ZERO,
        })
    }

    pub(crate) fn options(&self) -> RendererOptions {
        self.options
    }

    pub(crate) fn program(&self) -> &Program {
        &self.program
    }

    /// How this cache's program draws every object.
    pub(crate) fn drawing(&self) -> Drawing {
        Drawing::of(&self.program, self.options.color_format)
    }

    /// The key of the full-image pipeline of a [`Program::Custom`] cache.
    pub(crate) fn fullscreen_key(&self) -> FeatureKey {
        FeatureKey {
            target: TargetWrite::of(self.options.color_format),
            ..FeatureKey::general(PipelineKind::Fullscreen)
        }
    }

    pub(crate) fn layouts(&self) -> (&wgpu::BindGroupLayout, &wgpu::BindGroupLayout) {
        (&self.frame_layout, &self.object_layout)
    }

    /// The layout of group 2 (texture maps), made on first use.
    pub(crate) fn texture_layout(&mut self, device: &wgpu::Device) -> &wgpu::BindGroupLayout {
        let (frame, object) = (&self.frame_layout, &self.object_layout);
        &self
            .textured
            .get_or_insert_with(|| {
                let maps = super::map_uploads::texture_layout(device);
                let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                    label: Some("shade textured"),
                    bind_group_layouts: &[Some(frame), Some(object), Some(&maps)],
                    immediate_size: 0,
                });
                (maps, layout)
            })
            .0
    }

    /// The shadow maps' group layout and the shadow pass, made on first use.
    pub(crate) fn shadowed(&mut self, device: &wgpu::Device) -> &Shadowed {
        let (frame, object, wgsl) = (&self.frame_layout, &self.object_layout, &self.wgsl);
        self.shadowed.get_or_insert_with(|| {
            let maps = super::shadow_maps::shadow_layout(device);
            let plain = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("shade shadowed"),
                bind_group_layouts: &[Some(frame), Some(object), None, Some(&maps)],
                immediate_size: 0,
            });
            Shadowed {
                pass: super::shadow_maps::ShadowPass::new(device, object, wgsl),
                maps,
                plain,
                textured: None,
            }
        })
    }

    /// The shadow pass, if a shadowed scene made it.
    pub(crate) fn shadow_pass(&self) -> Option<&super::shadow_maps::ShadowPass> {
        self.shadowed.as_ref().map(|s| &s.pass)
    }

    pub(crate) fn len(&self) -> usize {
        self.pipelines.len()
    }

    /// Time spent building pipelines so far: WGSL through naga and the driver's pipeline
    /// creation (llvmpipe generates its code later, at the first draw).
    pub(crate) fn compile_time(&self) -> std::time::Duration {
        self.compile
    }

    pub(crate) fn set_driver_cache(&mut self, cache: Option<wgpu::PipelineCache>) {
        self.driver_cache = cache;
    }

    pub(crate) fn pipeline(&self, key: &FeatureKey) -> Option<&wgpu::RenderPipeline> {
        self.pipelines.get(key)
    }

    /// Builds (or finds) the pipeline of `key`.
    pub(crate) fn ensure(&mut self, device: &wgpu::Device, key: FeatureKey) {
        self.ensure_all(device, &[key]);
    }

    /// Builds (or finds) the pipelines of `keys`. New ones are built on up to one thread per
    /// core, each thread taking the keys of one shader module at a time: naga's translation and
    /// the driver's pipeline creation are the whole cost of a scene with features not seen
    /// before, and threads let a scene's pipelines build side by side.
    ///
    /// wgpu's error scopes belong to a thread, so a group that fails on a helper thread is built
    /// again on this one: its errors then reach the caller's scopes (e.g. `ImageRenderer`'s,
    /// which return them as [`RenderError`]s), as they did when everything was built here.
    pub(crate) fn ensure_all(&mut self, device: &wgpu::Device, keys: &[FeatureKey]) {
        let mut new: Vec<FeatureKey> = Vec::new();
        for key in keys {
            if !self.pipelines.contains_key(key) && !new.contains(key) {
                new.push(*key);
            }
        }
        if new.is_empty() {
            return;
        }
        let start = std::time::Instant::now();
        for key in &new {
            self.make_layouts(device, *key);
        }
        // One group per shader module, so no module is made twice.
        let mut groups: Vec<(FeatureKey, Vec<FeatureKey>)> = Vec::new();
        for key in new {
            let source = key.source_key();
            match groups.iter_mut().find(|(s, _)| *s == source) {
                Some((_, keys)) => keys.push(key),
                None => groups.push((source, vec![key])),
            }
        }
        let threads = std::thread::available_parallelism()
            .map_or(1, usize::from)
            .min(groups.len());
        let this = &*self;
        let built: Vec<Built> = if threads <= 1 {
            groups.iter().map(|g| this.build(device, g)).collect()
        } else {
            let next = std::sync::atomic::AtomicUsize::new(0);
            // Groups taken in turn; on a helper thread (`scoped`), a group whose building raised
            // an error is handed back by index instead.
            let take = |scoped: bool| {
                let (mut out, mut failed) = (Vec::new(), Vec::new());
                loop {
                    let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    let Some(group) = groups.get(i) else {
                        return (out, failed);
                    };
                    if !scoped {
                        out.push(this.build(device, group));
                        continue;
                    }
                    let internal = device.push_error_scope(wgpu::ErrorFilter::Internal);
                    let memory = device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
                    let validation = device.push_error_scope(wgpu::ErrorFilter::Validation);
                    let built = this.build(device, group);
                    let invalid = pollster::block_on(validation.pop()).is_some();
                    let oom = pollster::block_on(memory.pop()).is_some();
                    let broken = pollster::block_on(internal.pop()).is_some();
                    if invalid || oom || broken {
                        failed.push(i);
                    } else {
                        out.push(built);
                    }
                }
            };
            std::thread::scope(|s| {
                let helpers: Vec<_> = (1..threads).map(|_| s.spawn(|| take(true))).collect();
                let (mut all, _) = take(false);
                for helper in helpers {
                    match helper.join() {
                        Ok((built, failed)) => {
                            all.extend(built);
                            all.extend(failed.iter().map(|&i| this.build(device, &groups[i])));
                        }
                        Err(panic) => std::panic::resume_unwind(panic),
                    }
                }
                all
            })
        };
        for (source, module, pipelines) in built {
            if let Some(module) = module {
                self.modules.insert(source, module);
            }
            self.pipelines.extend(pipelines);
        }
        self.compile += start.elapsed();
    }

    /// Makes the group layouts `key`'s pipeline layout needs.
    fn make_layouts(&mut self, device: &wgpu::Device, key: FeatureKey) {
        if key.textured() {
            self.texture_layout(device);
        }
        if key.shadows {
            self.shadowed(device);
            if key.textured() {
                let (frame, object) = (&self.frame_layout, &self.object_layout);
                let maps = self.textured.as_ref().map(|t| &t.0);
                if let Some(s) = self.shadowed.as_mut() {
                    s.textured.get_or_insert_with(|| {
                        device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                            label: Some("shade textured shadowed"),
                            bind_group_layouts: &[Some(frame), Some(object), maps, Some(&s.maps)],
                            immediate_size: 0,
                        })
                    });
                }
            }
        }
    }

    /// The pipeline layout of `key` (its group layouts made: [`Self::make_layouts`]).
    fn layout_for(&self, key: FeatureKey) -> &wgpu::PipelineLayout {
        match (&self.textured, &self.shadowed, key.textured(), key.shadows) {
            (_, Some(s), false, true) => &s.plain,
            (
                _,
                Some(Shadowed {
                    textured: Some(l), ..
                }),
                true,
                true,
            ) => l,
            (Some((_, textured)), _, true, _) => textured,
            _ => &self.pipeline_layout,
        }
    }

    /// Builds the pipelines of one group (a module's source key and its keys), and the module
    /// where the cache has none yet.
    fn build(
        &self,
        device: &wgpu::Device,
        (source, keys): &(FeatureKey, Vec<FeatureKey>),
    ) -> Built {
        let made = (!self.modules.contains_key(source)).then(|| {
            let wgsl = match &self.program {
                Program::Custom(user) => self.wgsl.user_variant_source(source, user),
                _ => self.wgsl.variant_source(source),
            };
            device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("shade shader variant"),
                source: wgpu::ShaderSource::Wgsl(wgsl.into()),
            })
        });
        let module = made.as_ref().unwrap_or_else(|| &self.modules[source]);
        let cache = self.driver_cache.as_ref();
        let pipelines = keys
            .iter()
            .map(|&key| {
                let layout = self.layout_for(key);
                (
                    key,
                    create(device, layout, module, (self.options, cache), key),
                )
            })
            .collect();
        (*source, made, pipelines)
    }
}

/// What [`PipelineCache::build`] made: the source key, its module if new, and the pipelines.
type Built = (
    FeatureKey,
    Option<wgpu::ShaderModule>,
    Vec<(FeatureKey, wgpu::RenderPipeline)>,
);

/// Entry points and vertex layout of `kind`.
fn stages(
    kind: PipelineKind,
) -> (
    &'static str,
    &'static str,
    Option<wgpu::VertexBufferLayout<'static>>,
) {
    match kind {
        PipelineKind::Mode(ShadingMode::Flat) => ("vs_flat", "fs_flat", Some(FacetVertex::LAYOUT)),
        PipelineKind::Mode(ShadingMode::Gouraud) => {
            ("vs_gouraud", "fs_gouraud", Some(SmoothVertex::LAYOUT))
        }
        PipelineKind::Mode(ShadingMode::Phong) => {
            ("vs_phong", "fs_phong", Some(SmoothVertex::LAYOUT))
        }
        PipelineKind::Custom => ("vs_phong", "fs_custom", Some(SmoothVertex::LAYOUT)),
        PipelineKind::Fullscreen => ("vs_fullscreen", "fs_fullscreen", None),
        // The floor reads positions alone: its pipelines declare no other attribute.
        PipelineKind::Floor { faceted: false } => {
            ("vs_floor", "fs_floor", Some(SmoothVertex::POSITION_LAYOUT))
        }
        PipelineKind::Floor { faceted: true } => {
            ("vs_floor", "fs_floor", Some(FacetVertex::POSITION_LAYOUT))
        }
    }
}

/// Whether the device blends into `format` (8-bit and half-float targets always do; a 32-bit
/// float target only with `FLOAT32_BLENDABLE`, and the `Rgba32Uint` bits target never). Where it
/// does not, blended materials are drawn opaque, and `Renderer::prepare` warns.
pub(crate) fn can_blend(device: &wgpu::Device, format: wgpu::TextureFormat) -> bool {
    format
        .guaranteed_format_features(device.features())
        .flags
        .contains(wgpu::TextureFormatFeatureFlags::BLENDABLE)
}

/// Builds the pipeline of `key` from `module`.
fn create(
    device: &wgpu::Device,
    layout: &wgpu::PipelineLayout,
    module: &wgpu::ShaderModule,
    (options, cache): (RendererOptions, Option<&wgpu::PipelineCache>),
    key: FeatureKey,
) -> wgpu::RenderPipeline {
    let (vs, fs, buffers) = stages(key.kind);
    let blends = key.alpha_blend && can_blend(device, options.color_format);
    let fs = if key.target == TargetWrite::F32Bits {
        format!("{fs}_bits")
    } else {
        fs.to_owned()
    };
    let compilation_options = wgpu::PipelineCompilationOptions::default();
    let mut buffers: Vec<Option<wgpu::VertexBufferLayout<'static>>> =
        buffers.into_iter().map(Some).collect();
    let floor = matches!(key.kind, PipelineKind::Floor { .. });
    if key.vertex_color && !buffers.is_empty() && !floor {
        buffers.push(Some(COLOR_LAYOUT));
    }
    if key.textured() && !buffers.is_empty() {
        buffers.push(Some(UV_LAYOUT));
    }
    if key.normal_map && !buffers.is_empty() {
        buffers.push(Some(TANGENT_LAYOUT));
    }
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(&fs),
        layout: Some(layout),
        vertex: wgpu::VertexState {
            module,
            entry_point: Some(vs),
            compilation_options: compilation_options.clone(),
            buffers: &buffers,
        },
        primitive: wgpu::PrimitiveState {
            topology: wgpu::PrimitiveTopology::TriangleList,
            front_face: wgpu::FrontFace::Ccw,
            // Closed meshes seen from outside cull their back faces (see `FeatureKey::cull_back`):
            // counter-clockwise on screen for a mirroring model matrix. Open meshes keep both
            // sides, lit two-sided.
            cull_mode: key.cull_back.then_some(if key.mirrored {
                wgpu::Face::Front
            } else {
                wgpu::Face::Back
            }),
            ..Default::default()
        },
        depth_stencil: Some(wgpu::DepthStencilState {
            format: DEPTH_FORMAT,
            // Blended surfaces are tested against the depth of the opaque ones but write none:
            // each shows the blended surfaces behind it, drawn before it (back to front).
            depth_write_enabled: Some(!blends),
            depth_compare: Some(wgpu::CompareFunction::Greater),
            stencil: wgpu::StencilState::default(),
            bias: wgpu::DepthBiasState::default(),
        }),
        multisample: wgpu::MultisampleState {
            count: options.sample_count,
            ..Default::default()
        },
        fragment: Some(wgpu::FragmentState {
            module,
            entry_point: Some(&fs),
            compilation_options,
            targets: &[Some(wgpu::ColorTargetState {
                format: options.color_format,
                blend: blends.then_some(wgpu::BlendState::ALPHA_BLENDING),
                write_mask: wgpu::ColorWrites::ALL,
            })],
        }),
        multiview_mask: None,
        cache,
    })
}
