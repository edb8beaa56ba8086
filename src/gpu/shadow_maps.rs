//! Shadow maps on the GPU: one `Depth32Float` 2-D array texture holding a layer per view of
//! every light that casts shadows (a spot's one, a point light's six), the views as a storage
//! array for the lit shaders (bind group 3, shaders/mesh.wgsl) and as dynamic-offset uniforms
//! for the shadow pass (shaders/shadow.wgsl), which draws every object's depth into each layer.
//! A scene without shadowed lights builds none of this, and its shaders sample nothing.
//!
//! The pass runs when [`Renderer::prepare`](super::Renderer::prepare) or
//! [`Renderer::update`](super::Renderer::update) write a scene whose views or objects changed
//! (its own submission on the caller's queue, ahead of the caller's frame); an update that
//! changes neither (the next tile of a tiled image, a light's colour) draws nothing.

use super::shadow_views::{light_views, shadow_code, Bounds, MAX_SINGLE_MAP_CONE_DEG};
use super::uniforms::{
    sorted_lights, FacetVertex, ShadowViewRaw, SmoothVertex, MAX_SHADOW_VIEWS, SHADOW_CUBE_CODE,
};
use crate::scene::{Light, LightKind, Scene};

/// The normal offset's allowance for f32 rounding, in units in the last place of the scene's
/// largest camera-relative coordinate: positions (and the depths rasterised from them) of
/// triangles that reach that far are only that exact. Nothing for ordinary scenes (1e-6 units
/// at 10); 0.12 units for a plane 1e6 wide, which then matches the reference 5 pixels from
/// shadow edges (stability matrix, "huge plane"). One ulp sufficed on Vulkan; wgpu's GL backend
/// maps depth through `2z − w`, and needed two (measured: one left half the plane speckled).
const SLACK_ULPS: f64 = 2.0;

/// The depth format of the maps.
pub const SHADOW_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// The leading bytes of an object uniform that the shadow pass reads: `ObjectRaw::model`.
const MODEL_BYTES: usize = std::mem::size_of::<[[f32; 4]; 4]>();
const _: () = assert!(std::mem::offset_of!(super::uniforms::ObjectRaw, model) == 0);

/// How many map layers `light` needs: 1 (a spot of cone up to 60°, a directional light), 6 (a
/// cube: a point light or a wider spot), 0 without shadows.
#[must_use]
pub fn views_of(light: &Light) -> usize {
    match light.kind {
        _ if !light.casts_shadows() => 0,
        LightKind::Spot { cone_deg, .. } if cone_deg <= MAX_SINGLE_MAP_CONE_DEG => 1,
        LightKind::Directional { .. } => 1,
        LightKind::Spot { .. } | LightKind::Point { .. } => 6,
    }
}

/// Group 3 of the lit shaders: the maps, their comparison sampler and the views.
pub(crate) fn shadow_layout(device: &wgpu::Device) -> wgpu::BindGroupLayout {
    let stages = wgpu::ShaderStages::VERTEX_FRAGMENT;
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("shade shadow maps"),
        entries: &[
            wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: stages,
                ty: wgpu::BindingType::Texture {
                    sample_type: wgpu::TextureSampleType::Depth,
                    view_dimension: wgpu::TextureViewDimension::D2Array,
                    multisampled: false,
                },
                count: None,
            },
            wgpu::BindGroupLayoutEntry {
                binding: 1,
                visibility: stages,
                ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Comparison),
                count: None,
            },
            wgpu::BindGroupLayoutEntry {
                binding: 2,
                visibility: stages,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            },
            wgpu::BindGroupLayoutEntry {
                binding: 3,
                visibility: stages,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Storage { read_only: true },
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            },
        ],
    })
}

/// The shadow pass's pipelines: depth only, both faces, over the smooth and the faceted vertex
/// buffers (position at location 0 in both).
#[derive(Debug)]
pub(crate) struct ShadowPass {
    view_layout: wgpu::BindGroupLayout,
    smooth: wgpu::RenderPipeline,
    faceted: wgpu::RenderPipeline,
}

impl ShadowPass {
    pub(crate) fn new(
        device: &wgpu::Device,
        object_layout: &wgpu::BindGroupLayout,
        wgsl: &super::variants::WgslFiles,
    ) -> Self {
        let view_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("shade shadow view"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: true,
                    min_binding_size: None,
                },
                count: None,
            }],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("shade shadow pass"),
            bind_group_layouts: &[Some(&view_layout), Some(object_layout)],
            immediate_size: 0,
        });
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("shade shadow pass"),
            source: wgpu::ShaderSource::Wgsl(wgsl.shadow_pass_source().into()),
        });
        let position = wgpu::vertex_attr_array![0 => Float32x3];
        let pipeline = |stride: u64| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some("shade shadow pass"),
                layout: Some(&layout),
                vertex: wgpu::VertexState {
                    module: &module,
                    entry_point: Some("vs_shadow"),
                    compilation_options: wgpu::PipelineCompilationOptions::default(),
                    buffers: &[Some(wgpu::VertexBufferLayout {
                        array_stride: stride,
                        step_mode: wgpu::VertexStepMode::Vertex,
                        attributes: &position,
                    })],
                },
                primitive: wgpu::PrimitiveState::default(),
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: SHADOW_FORMAT,
                    depth_write_enabled: Some(true),
                    depth_compare: Some(wgpu::CompareFunction::Greater),
                    stencil: wgpu::StencilState::default(),
                    bias: wgpu::DepthBiasState::default(),
                }),
                multisample: wgpu::MultisampleState::default(),
                fragment: None,
                multiview_mask: None,
                cache: None,
            })
        };
        Self {
            smooth: pipeline(std::mem::size_of::<SmoothVertex>() as u64),
            faceted: pipeline(std::mem::size_of::<FacetVertex>() as u64),
            view_layout,
        }
    }
}

/// One mesh draw of the shadow pass: its vertex and index buffers, and its object's offset.
pub(crate) struct Caster<'a> {
    pub vertices: &'a wgpu::Buffer,
    pub indices: &'a wgpu::Buffer,
    pub index_count: u32,
    pub faceted: bool,
    pub object_offset: u32,
}

/// The maps of one prepared scene.
#[derive(Debug)]
pub(crate) struct ShadowMaps {
    resolution: u32,
    /// The sampler filters (PCF) or takes the nearest texel (hard).
    filtered: bool,
    /// Views each shadowed light needs, in sorted-light order (0 for the others).
    counts: Vec<usize>,
    layers: Vec<wgpu::TextureView>,
    /// The lit shaders' views (one per shadowed light) and each sorted light's code.
    views_buffer: wgpu::Buffer,
    codes_buffer: wgpu::Buffer,
    /// The shadow pass's views, one per layer.
    pass_buffer: wgpu::Buffer,
    pass_stride: u64,
    pass_group: wgpu::BindGroup,
    group: wgpu::BindGroup,
    /// The lit shaders' views and the pass's views as last written, and each sorted light's
    /// `LightRaw::shadow` code, and what the shaders branch on: 0 no map, 1 one, 2 a cube.
    lit: Vec<ShadowViewRaw>,
    raw: Vec<ShadowViewRaw>,
    codes: Vec<u32>,
    kinds: Vec<u32>,
    /// What the maps were last drawn from (views and object uniforms): drawn again only when
    /// it changes.
    drawn_from: Vec<u8>,
    scratch: Vec<u8>,
}

/// The layer counts of `scene`'s sorted lights, cut to the device's `max_layers` and to
/// [`MAX_SHADOW_VIEWS`] shadowed lights (lights past them cast no shadow; a warning says so).
fn layer_counts(scene: &Scene, max_layers: usize) -> Vec<usize> {
    counts_of(scene, max_layers, true).collect()
}

/// [`layer_counts`] as an iterator that allocates nothing (for [`ShadowMaps::fits`], every
/// update); `warn` logs the lights left without a shadow.
fn counts_of(scene: &Scene, max_layers: usize, warn: bool) -> impl Iterator<Item = usize> + '_ {
    let (mut total, mut lights) = (0, 0);
    sorted_lights(&scene.lights).map(move |l| {
        let n = views_of(l);
        if n > 0 && lights == MAX_SHADOW_VIEWS as usize {
            if warn {
                log::warn!(
                    "more than {MAX_SHADOW_VIEWS} lights cast shadows: a {} light casts none",
                    l.kind_name()
                );
            }
            return 0;
        }
        lights += usize::from(n > 0);
        if total + n > max_layers {
            if warn && n > 0 {
                log::warn!(
                    "a {} light's shadow needs {n} more map layers than the device's {max_layers}: it casts none",
                    l.kind_name()
                );
            }
            return 0;
        }
        total += n;
        n
    })
}

/// The device's largest map side and layer count (`max_texture_dimension_2d`,
/// `max_texture_array_layers`).
pub(crate) type DeviceMax = (u32, usize);

/// [`DeviceMax`] of `device`.
pub(crate) fn device_max(device: &wgpu::Device) -> DeviceMax {
    let l = device.limits();
    (
        l.max_texture_dimension_2d,
        l.max_texture_array_layers as usize,
    )
}

/// The side of `scene`'s maps on a device whose largest 2-D texture is `max_side`.
fn map_resolution(scene: &Scene, max_side: u32) -> u32 {
    scene.shadows.resolution.clamp(1, max_side)
}

/// Whether `scene`'s maps are sampled with filtering (PCF) rather than nearest (hard).
fn filtered(scene: &Scene) -> bool {
    scene.shadows.filter.kernel() > 1
}

/// The layers to allocate for `needed`: wgpu's GL backend guesses a texture's kind from its
/// shape (wgpu-hal 30 `get_info_from_desc`): one layer makes a plain 2-D texture and a multiple
/// of six (square) a cube map, neither of which can be sampled as a 2-D array (every comparison
/// then fails: all in shadow, measured). A spare layer avoids both.
fn gl_safe_layers(needed: usize) -> u32 {
    let n = needed.max(2);
    (if n.is_multiple_of(6) { n + 1 } else { n }) as u32
}

impl ShadowMaps {
    /// The layers (spare layer included) and the resolution [`ShadowMaps::new`] allocates for
    /// `scene` on a device of `max`; no layers if no light casts shadows.
    pub(crate) fn size_for(scene: &Scene, max: DeviceMax) -> (u64, u32) {
        let total: usize = counts_of(scene, max.1, false).sum();
        let layers = if total == 0 { 0 } else { gl_safe_layers(total) };
        (u64::from(layers), map_resolution(scene, max.0))
    }

    /// The maps `scene` needs on `device` (of `max`), or `None` if no light casts shadows. The
    /// resolution is `scene.shadows.resolution` within the device's largest 2-D texture.
    pub(crate) fn new(
        device: &wgpu::Device,
        scene: &Scene,
        max: DeviceMax,
        (layout, pass): (&wgpu::BindGroupLayout, &ShadowPass),
    ) -> Option<Self> {
        let counts = layer_counts(scene, max.1);
        let total: usize = counts.iter().sum();
        if total == 0 {
            return None;
        }
        let resolution = map_resolution(scene, max.0);
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("shade shadow maps"),
            size: wgpu::Extent3d {
                width: resolution,
                height: resolution,
                depth_or_array_layers: gl_safe_layers(total),
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: SHADOW_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
            // A layered binding on every backend, whatever the layer count (GL infers it otherwise).
            texture_binding_view_dimension: Some(wgpu::TextureViewDimension::D2Array),
        });
        let layers = (0..total as u32)
            .map(|layer| {
                texture.create_view(&wgpu::TextureViewDescriptor {
                    label: Some("shade shadow layer"),
                    dimension: Some(wgpu::TextureViewDimension::D2),
                    base_array_layer: layer,
                    array_layer_count: Some(1),
                    ..Default::default()
                })
            })
            .collect();
        let all = texture.create_view(&wgpu::TextureViewDescriptor {
            label: Some("shade shadow maps"),
            dimension: Some(wgpu::TextureViewDimension::D2Array),
            ..Default::default()
        });
        let filter = if filtered(scene) {
            wgpu::FilterMode::Linear
        } else {
            wgpu::FilterMode::Nearest
        };
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("shade shadow compare"),
            address_mode_u: wgpu::AddressMode::ClampToEdge,
            address_mode_v: wgpu::AddressMode::ClampToEdge,
            // PCF filters linearly between texels (mesh.wgsl `visibility`); hard takes one.
            mag_filter: filter,
            min_filter: filter,
            // Reversed depth: lit where the point is at least as near the light as the map.
            compare: Some(wgpu::CompareFunction::GreaterEqual),
            ..Default::default()
        });
        let view_size = std::mem::size_of::<ShadowViewRaw>() as u64;
        let views_buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("shade shadow views"),
            size: view_size * u64::from(MAX_SHADOW_VIEWS),
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let codes_buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("shade shadow codes"),
            size: 4 * counts.len().max(1) as u64,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let align = u64::from(device.limits().min_uniform_buffer_offset_alignment);
        let pass_stride = view_size.div_ceil(align) * align;
        let pass_buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("shade shadow pass views"),
            size: pass_stride * total as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let pass_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("shade shadow pass view"),
            layout: &pass.view_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                    buffer: &pass_buffer,
                    offset: 0,
                    size: wgpu::BufferSize::new(view_size),
                }),
            }],
        });
        let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("shade shadow maps"),
            layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(&all),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::Sampler(&sampler),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: views_buffer.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: codes_buffer.as_entire_binding(),
                },
            ],
        });
        Some(Self {
            resolution,
            filtered: filter == wgpu::FilterMode::Linear,
            codes: vec![0; counts.len()],
            kinds: vec![0; counts.len()],
            counts,
            layers,
            views_buffer,
            codes_buffer,
            pass_buffer,
            pass_stride,
            pass_group,
            group,
            lit: Vec::with_capacity(total),
            raw: Vec::with_capacity(total),
            drawn_from: Vec::new(),
            scratch: Vec::new(),
        })
    }

    /// Whether these maps hold `scene`'s shadowed lights: the same layers and resolution.
    /// Allocates nothing (it runs on every update).
    pub(crate) fn fits(maps: Option<&Self>, scene: &Scene, max: DeviceMax) -> bool {
        let mut counts = counts_of(scene, max.1, false);
        match maps {
            None => counts.all(|n| n == 0),
            Some(m) => {
                m.counts.iter().copied().eq(counts)
                    && m.resolution == map_resolution(scene, max.0)
                    && m.filtered == filtered(scene)
            }
        }
    }

    /// How many layers (views) the maps hold.
    pub(crate) fn layer_count(&self) -> usize {
        self.layers.len()
    }

    /// The lit shaders' group 3.
    pub(crate) fn group(&self) -> &wgpu::BindGroup {
        &self.group
    }

    /// The `LightRaw::shadow` code of sorted light `i`.
    pub(crate) fn code(&self, i: usize) -> u32 {
        self.codes.get(i).copied().unwrap_or(0)
    }

    /// Computes and writes the views of `scene` (casters within `bounds`) for `aspect`, and
    /// the light codes.
    pub(crate) fn write(&mut self, queue: &wgpu::Queue, scene: &Scene, bounds: Bounds) {
        let aspect = scene.aspect();
        let eye = scene.camera.eye;
        let offset = (
            scene.shadows.normal_offset_texels(),
            bounds.f32_slack(eye, SLACK_ULPS),
        );
        self.raw.clear();
        self.lit.clear();
        for (i, light) in sorted_lights(&scene.lights).enumerate() {
            self.kinds[i] = 0;
            if self.counts[i] == 0 {
                self.codes[i] = 0;
                continue;
            }
            let first_layer = self.raw.len();
            let (views, cube) = light_views(
                light,
                &scene.shadows,
                self.resolution,
                bounds,
                &scene.camera,
                aspect,
            );
            let Some(first) = views.first() else {
                self.codes[i] = 0;
                continue;
            };
            self.codes[i] = shadow_code(Some(self.lit.len()));
            self.kinds[i] = if cube.is_some() { SHADOW_CUBE_CODE } else { 1 };
            self.lit
                .push(first.raw(eye, offset, self.resolution, (cube, first_layer)));
            self.raw.extend(
                views
                    .iter()
                    .map(|v| v.raw(eye, offset, self.resolution, (None, first_layer))),
            );
        }
        if !self.lit.is_empty() {
            queue.write_buffer(&self.views_buffer, 0, bytemuck::cast_slice(&self.lit));
        }
        queue.write_buffer(&self.codes_buffer, 0, bytemuck::cast_slice(&self.kinds));
        self.scratch.clear();
        for v in &self.raw {
            self.scratch.extend_from_slice(bytemuck::bytes_of(v));
            let padded = self
                .scratch
                .len()
                .next_multiple_of(self.pass_stride as usize);
            self.scratch.resize(padded, 0);
        }
        queue.write_buffer(&self.pass_buffer, 0, &self.scratch);
    }

    /// Whether the maps were drawn from other views or object placements than now: `objects`
    /// holds the object uniforms, one per `stride` bytes, and only their model matrices (what
    /// shadow.wgsl reads) count — a material or a map transform changes no map.
    pub(crate) fn stale(&self, objects: &[u8], stride: usize) -> bool {
        let views = bytemuck::cast_slice::<ShadowViewRaw, u8>(&self.raw);
        let models = objects.chunks(stride).map(|o| &o[..MODEL_BYTES]);
        !(self.drawn_from.len() == views.len() + models.len() * MODEL_BYTES
            && self.drawn_from[..views.len()] == *views
            && self.drawn_from[views.len()..]
                .chunks(MODEL_BYTES)
                .zip(models)
                .all(|(drawn, now)| drawn == now))
    }

    /// Draws every layer from `casters` if the views or the objects' model matrices (in
    /// `objects`, the object uniforms, one per `stride` bytes) changed since the last drawing;
    /// returns whether it drew.
    pub(crate) fn draw(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        pass: &ShadowPass,
        object_group: &wgpu::BindGroup,
        (objects, stride): (&[u8], usize),
        casters: &[Caster<'_>],
    ) -> bool {
        if !self.stale(objects, stride) {
            return false;
        }
        let views = bytemuck::cast_slice::<ShadowViewRaw, u8>(&self.raw);
        self.drawn_from.clear();
        self.drawn_from.extend_from_slice(views);
        for o in objects.chunks(stride) {
            self.drawn_from.extend_from_slice(&o[..MODEL_BYTES]);
        }
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("shade shadow pass"),
        });
        for (layer, target) in self.layers.iter().enumerate().take(self.raw.len()) {
            let mut rp = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("shade shadow pass"),
                color_attachments: &[],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: target,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(0.0),
                        store: wgpu::StoreOp::Store,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            let offset = (layer as u64 * self.pass_stride) as u32;
            rp.set_bind_group(0, &self.pass_group, &[offset]);
            for c in casters {
                rp.set_pipeline(if c.faceted {
                    &pass.faceted
                } else {
                    &pass.smooth
                });
                rp.set_bind_group(1, object_group, &[c.object_offset]);
                rp.set_vertex_buffer(0, c.vertices.slice(..));
                rp.set_index_buffer(c.indices.slice(..), wgpu::IndexFormat::Uint32);
                rp.draw_indexed(0..c.index_count, 0, 0..1);
            }
        }
        queue.submit([encoder.finish()]);
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layer_counts_avoid_the_shapes_gl_takes_for_other_kinds() {
        assert_eq!(
            [1, 2, 5, 6, 7, 12, 13].map(gl_safe_layers),
            [2, 2, 5, 7, 7, 13, 13]
        );
    }

    #[test]
    fn views_per_light() {
        use glam::DVec3;
        assert_eq!(views_of(&Light::point(DVec3::ZERO)), 0);
        assert_eq!(views_of(&Light::point(DVec3::ZERO).shadowed(true)), 6);
        let spot = |cone| Light::spot(DVec3::ZERO, -DVec3::Y, cone).shadowed(true);
        assert_eq!((views_of(&spot(60.0)), views_of(&spot(60.5))), (1, 6));
        assert_eq!(views_of(&Light::directional(-DVec3::Y).shadowed(true)), 1);
    }
}
