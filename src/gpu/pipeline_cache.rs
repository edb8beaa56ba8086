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

    pub(crate) fn pipeline(&self, key: &FeatureKey) -> Option<&wgpu::RenderPipeline> {
        self.pipelines.get(key)
    }

    /// Builds (or finds) the pipeline of `key`.
    pub(crate) fn ensure(&mut self, device: &wgpu::Device, key: FeatureKey) {
        if self.pipelines.contains_key(&key) {
            return;
        }
        let source_key = key.source_key();
        let (program, wgsl) = (&self.program, &self.wgsl);
        self.modules.entry(source_key).or_insert_with(|| {
            let source = match program {
                Program::Custom(user) => wgsl.user_variant_source(&source_key, user),
                _ => wgsl.variant_source(&source_key),
            };
            device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("shade shader variant"),
                source: wgpu::ShaderSource::Wgsl(source.into()),
            })
        });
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
        let module = &self.modules[&source_key];
        let layout = match (&self.textured, &self.shadowed, key.textured(), key.shadows) {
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
        };
        let pipeline = create(device, layout, module, self.options, key);
        self.pipelines.insert(key, pipeline);
    }
}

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
    options: RendererOptions,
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
        cache: None,
    })
}
