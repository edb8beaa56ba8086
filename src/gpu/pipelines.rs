//! Render pipelines, one per kind of draw, built on first use and cached.

use super::features::FeatureKey;
use super::renderer::RendererOptions;
use super::target::DEPTH_FORMAT;
use super::uniforms::{FacetVertex, SmoothVertex};
use crate::scene::ShadingMode;

/// The vertex-colour buffer (slot 1, `@location(3)`).
const COLOR_LAYOUT: wgpu::VertexBufferLayout<'static> = wgpu::VertexBufferLayout {
    array_stride: 12,
    step_mode: wgpu::VertexStepMode::Vertex,
    attributes: &wgpu::vertex_attr_array![3 => Float32x3],
};

/// What a pipeline draws.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PipelineKind {
    /// One of the three shading modes of the illumination model.
    Mode(ShadingMode),
    /// A user's `user_shade` function per pixel over the scene's meshes.
    Custom,
    /// A user's `user_shade` function over one triangle covering the image.
    Fullscreen,
    /// The benchmark floor: the scene's geometry, transform and depth test with a constant-colour
    /// fragment stage (`shaders/floor.wgsl`), over the buffers the object's shading mode draws:
    /// the faceted ones (one vertex per polygon corner) for a flat object, else the smooth ones.
    Floor {
        /// Drawn from the faceted buffers (the object is shaded flat).
        faceted: bool,
    },
}

impl PipelineKind {
    /// Entry points and vertex layout.
    fn stages(
        self,
    ) -> (
        &'static str,
        &'static str,
        Option<wgpu::VertexBufferLayout<'static>>,
    ) {
        match self {
            PipelineKind::Mode(ShadingMode::Flat) => {
                ("vs_flat", "fs_flat", Some(FacetVertex::LAYOUT))
            }
            PipelineKind::Mode(ShadingMode::Gouraud) => {
                ("vs_gouraud", "fs_gouraud", Some(SmoothVertex::LAYOUT))
            }
            PipelineKind::Mode(ShadingMode::Phong) => {
                ("vs_phong", "fs_phong", Some(SmoothVertex::LAYOUT))
            }
            PipelineKind::Custom => ("vs_phong", "fs_custom", Some(SmoothVertex::LAYOUT)),
            PipelineKind::Fullscreen => ("vs_fullscreen", "fs_fullscreen", None),
            PipelineKind::Floor { faceted: false } => {
                ("vs_floor", "fs_floor", Some(SmoothVertex::LAYOUT))
            }
            PipelineKind::Floor { faceted: true } => {
                ("vs_floor", "fs_floor", Some(FacetVertex::LAYOUT))
            }
        }
    }
}

/// Builds the pipeline of `kind` from `module`.
pub(crate) fn create(
    device: &wgpu::Device,
    layout: &wgpu::PipelineLayout,
    module: &wgpu::ShaderModule,
    options: RendererOptions,
    key: FeatureKey,
) -> wgpu::RenderPipeline {
    let (vs, fs, buffers) = key.kind.stages();
    let fs = if key.target == super::features::TargetWrite::F32Bits {
        format!("{fs}_bits")
    } else {
        fs.to_owned()
    };
    let compilation_options = wgpu::PipelineCompilationOptions::default();
    let mut buffers: Vec<Option<wgpu::VertexBufferLayout<'static>>> =
        buffers.into_iter().map(Some).collect();
    if key.vertex_color && !buffers.is_empty() {
        buffers.push(Some(COLOR_LAYOUT));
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
            depth_write_enabled: Some(true),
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
            compilation_options: compilation_options.clone(),
            targets: &[Some(wgpu::ColorTargetState {
                format: options.color_format,
                blend: None,
                write_mask: wgpu::ColorWrites::ALL,
            })],
        }),
        multiview_mask: None,
        cache: None,
    })
}
