//! A scene prepared for drawing: meshes uploaded once, lights and materials in buffers that
//! [`PreparedScene::update`] rewrites between frames.

use wgpu::util::DeviceExt;

use super::features::{keys_of, object_keys, Drawing, FeatureKey};
use super::mesh_buffers::{GpuMesh, MeshInfo};
use super::pipelines::PipelineKind;
use super::renderer::Renderer;
use super::uniforms::{
    sorted_lights, FrameRaw, LightCountsRaw, LightRaw, ObjectRaw, UNIFORM_LIGHTS,
};
use super::{budget, RenderError};
use crate::mesh::Mesh;
use crate::scene::{MeshSource, Scene, ShadingMode};

/// A scene's buffers, bind groups and pipeline keys, ready to draw many times.
#[derive(Debug)]
pub struct PreparedScene {
    frame_buffer: wgpu::Buffer,
    light_buffer: wgpu::Buffer,
    /// WGSL `LightTable`: the counts per kind, then the lights past the uniform array.
    light_table: wgpu::Buffer,
    light_capacity: usize,
    frame_group: wgpu::BindGroup,
    object_buffer: wgpu::Buffer,
    object_group: wgpu::BindGroup,
    object_stride: u64,
    meshes: Vec<GpuMesh>,
    draws: Vec<Draw>,
    drawing: Drawing,
    scratch: std::sync::Mutex<Vec<u8>>,
    /// Clear colour (linear RGB) of the scene's background.
    pub background: wgpu::Color,
}

#[derive(Debug, Clone, Copy)]
struct Draw {
    mesh: usize,
    key: FeatureKey,
    object: usize,
}

/// One upload per distinct mesh source, in the forms its objects use.
struct Sources<'a> {
    list: Vec<(&'a MeshSource, bool, bool)>,
    of_object: Vec<usize>,
}

impl<'a> Sources<'a> {
    fn of(scene: &'a Scene, drawn_as: Option<PipelineKind>) -> Self {
        let mut list: Vec<(&MeshSource, bool, bool)> = Vec::new();
        let mut of_object = Vec::with_capacity(scene.objects.len());
        for o in &scene.objects {
            let i = match list.iter().position(|(s, _, _)| *s == &o.mesh) {
                Some(i) => i,
                None => {
                    list.push((&o.mesh, false, false));
                    list.len() - 1
                }
            };
            // The floor draws each object from the buffers its shading mode uses.
            let follows_mode = matches!(drawn_as, None | Some(PipelineKind::Floor { .. }));
            let flat = follows_mode && scene.mode_of(o) == ShadingMode::Flat;
            list[i].1 |= !flat;
            list[i].2 |= flat;
            of_object.push(i);
        }
        Self { list, of_object }
    }
}

/// The mesh of `source`; model files are read within `scene`'s limits and root.
pub(crate) fn load_mesh<'a>(
    source: &'a MeshSource,
    scene: &Scene,
) -> Result<std::borrow::Cow<'a, Mesh>, RenderError> {
    use std::borrow::Cow;
    match source {
        MeshSource::Builtin { shape, segments } => Ok(Cow::Owned(Mesh::builtin(*shape, *segments))),
        MeshSource::Shared(mesh) => {
            mesh.0.validate().map_err(|e| RenderError::Mesh {
                source_name: "in-memory mesh".into(),
                message: e.to_string(),
            })?;
            if mesh.0.polygon_count() == 0 {
                return Err(RenderError::Mesh {
                    source_name: "in-memory mesh".into(),
                    message: "the mesh has no polygons".into(),
                });
            }
            Ok(Cow::Borrowed(&*mesh.0))
        }
        MeshSource::File(path) => {
            let options = crate::import::ImportOptions {
                limits: scene.limits,
                root: scene.root.clone(),
                ..Default::default()
            };
            crate::import::load_file_with(path, &options)
                .map(Cow::Owned)
                .map_err(|e| RenderError::Mesh {
                    source_name: path.display().to_string(),
                    message: e.to_string(),
                })
        }
    }
}

fn check_materials(scene: &Scene) -> Result<(), RenderError> {
    for (i, o) in scene.objects.iter().enumerate() {
        if o.material >= scene.materials.len() {
            return Err(RenderError::InvalidScene {
                message: format!(
                    "object {i} uses material {} but the scene has {}",
                    o.material,
                    scene.materials.len()
                ),
            });
        }
    }
    Ok(())
}

impl PreparedScene {
    pub(crate) fn new(
        renderer: &mut Renderer,
        device: &wgpu::Device,
        scene: &Scene,
    ) -> Result<Self, RenderError> {
        check_materials(scene)?;
        let drawing = renderer.drawing();
        let sources = Sources::of(scene, drawing.drawn_as);
        // Built-in and in-memory meshes are counted against the budget before anything is
        // built; model files as they are read, before each upload.
        let mut counts: Vec<budget::Counts> = sources
            .list
            .iter()
            .map(|(s, _, _)| budget::known(s))
            .collect();
        budget::check(scene, &counts, &sources.of_object, &scene.limits)?;
        let mut meshes = Vec::with_capacity(sources.list.len());
        for (i, (source, smooth, faceted)) in sources.list.iter().enumerate() {
            let mesh = load_mesh(source, scene)?;
            if counts[i].is_none() {
                counts[i] = Some((mesh.vertex_count() as u64, mesh.triangle_count() as u64));
                budget::check(scene, &counts, &sources.of_object, &scene.limits)?;
            }
            meshes.push(GpuMesh::new(
                device,
                &mesh,
                scene.shading.normals,
                *smooth,
                *faceted,
            )?);
        }
        let infos: Vec<MeshInfo> = sources.of_object.iter().map(|&m| meshes[m].info).collect();
        let keys = object_keys(scene, &infos, drawing);
        let draws: Vec<Draw> = keys
            .iter()
            .enumerate()
            .map(|(object, key)| Draw {
                mesh: sources.of_object[object],
                key: *key,
                object,
            })
            .collect();
        for d in &draws {
            renderer.ensure_pipeline(device, d.key);
        }
        if drawing.drawn_as == Some(PipelineKind::Custom) {
            renderer.ensure_pipeline(device, renderer.fullscreen_key());
        }

        let frame_buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("shade frame"),
            size: std::mem::size_of::<FrameRaw>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let light_size = std::mem::size_of::<LightRaw>();
        let in_uniform = UNIFORM_LIGHTS as usize;
        // The uniform array always holds UNIFORM_LIGHTS: lights can be added up to that without
        // new buffers; past it, the storage array is sized for the scene's count.
        let light_capacity = scene.lights.len().max(in_uniform);
        let light_buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("shade lights"),
            size: (in_uniform * light_size) as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let light_table = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("shade light table"),
            size: (std::mem::size_of::<LightCountsRaw>()
                + light_capacity.saturating_sub(in_uniform).max(1) * light_size)
                as u64,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let (frame_layout, object_layout) = renderer.layouts();
        let frame_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("shade frame"),
            layout: frame_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: frame_buffer.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: light_buffer.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: light_table.as_entire_binding(),
                },
            ],
        });
        let align = u64::from(device.limits().min_uniform_buffer_offset_alignment);
        let object_stride = (std::mem::size_of::<ObjectRaw>() as u64).div_ceil(align) * align;
        let object_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("shade objects"),
            contents: &vec![0u8; (object_stride * scene.objects.len().max(1) as u64) as usize],
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        });
        let object_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("shade object"),
            layout: object_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                    buffer: &object_buffer,
                    offset: 0,
                    size: wgpu::BufferSize::new(std::mem::size_of::<ObjectRaw>() as u64),
                }),
            }],
        });
        let bg = scene.image.background;
        Ok(Self {
            frame_buffer,
            light_buffer,
            light_table,
            light_capacity,
            frame_group,
            object_buffer,
            object_group,
            object_stride,
            meshes,
            draws,
            drawing,
            scratch: std::sync::Mutex::new(Vec::new()),
            background: wgpu::Color {
                r: bg.x,
                g: bg.y,
                b: bg.z,
                a: 1.0,
            },
        })
    }

    /// Writes the camera, lights and materials of `scene` (the scene it was prepared from, with
    /// any of those changed) into the buffers for a `target_size` (width, height) target: buffer
    /// writes only, no pipeline rebuild.
    ///
    /// # Errors
    /// [`RenderError::FeaturesChanged`] if the change needs other shader variants (a new kind of
    /// light, a light count leaving its bucket, attenuation or a soft spot edge appearing, a
    /// material gaining k_s, the eye entering a closed mesh, ...), or the scene now has more
    /// lights or other objects than it was prepared with: prepare it again (pipelines already
    /// built are reused).
    pub fn update(
        &self,
        queue: &wgpu::Queue,
        scene: &Scene,
        target_size: (u32, u32),
    ) -> Result<(), RenderError> {
        if scene.lights.len() > self.light_capacity || scene.objects.len() != self.draws.len() {
            return Err(RenderError::FeaturesChanged {
                what: format!(
                    "prepared with {} lights and {} objects, now {} and {}",
                    self.light_capacity,
                    self.draws.len(),
                    scene.lights.len(),
                    scene.objects.len()
                ),
            });
        }
        check_materials(scene)?;
        let infos = self.draws.iter().map(|d| &self.meshes[d.mesh].info);
        let keys = keys_of(scene, infos, self.drawing);
        if let Some((d, k)) = self.draws.iter().zip(keys).find(|(d, k)| d.key != *k) {
            return Err(RenderError::FeaturesChanged {
                what: format!(
                    "object {}: prepared as [{}], now needs [{}]",
                    d.object, d.key, k
                ),
            });
        }
        let eye = scene.camera.eye;
        let frame = FrameRaw::new(scene, &scene.camera, target_size, scene.shading.specular);
        queue.write_buffer(&self.frame_buffer, 0, bytemuck::bytes_of(&frame));
        // One scratch buffer, kept between frames, for the light array and the object uniforms.
        let mut scratch = self
            .scratch
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        scratch.clear();
        for light in sorted_lights(&scene.lights) {
            scratch.extend_from_slice(bytemuck::bytes_of(&LightRaw::new(light, eye)));
        }
        let split = scratch
            .len()
            .min(UNIFORM_LIGHTS as usize * std::mem::size_of::<LightRaw>());
        let (first, rest) = scratch.split_at(split);
        if !first.is_empty() {
            queue.write_buffer(&self.light_buffer, 0, first);
        }
        let counts = LightCountsRaw::new(&scene.lights);
        queue.write_buffer(&self.light_table, 0, bytemuck::bytes_of(&counts));
        if !rest.is_empty() {
            let at = std::mem::size_of::<LightCountsRaw>() as u64;
            queue.write_buffer(&self.light_table, at, rest);
        }
        scratch.clear();
        let stride = self.object_stride as usize;
        for o in &scene.objects {
            let raw = ObjectRaw::new(o, scene.material_of(o), eye);
            scratch.extend_from_slice(bytemuck::bytes_of(&raw));
            let padded = scratch.len().next_multiple_of(stride);
            scratch.resize(padded, 0);
        }
        if !scratch.is_empty() {
            queue.write_buffer(&self.object_buffer, 0, &scratch);
        }
        Ok(())
    }

    /// Triangles drawn per frame.
    #[must_use]
    pub fn triangle_count(&self) -> u64 {
        self.draws
            .iter()
            .map(|d| u64::from(self.meshes[d.mesh].info.triangles))
            .sum()
    }

    /// The feature key of each object's pipeline, in object order.
    #[must_use]
    pub fn keys(&self) -> Vec<FeatureKey> {
        self.draws.iter().map(|d| d.key).collect()
    }

    pub(crate) fn record(&self, renderer: &Renderer, pass: &mut wgpu::RenderPass<'_>) {
        pass.set_bind_group(0, &self.frame_group, &[]);
        for draw in &self.draws {
            let mesh = &self.meshes[draw.mesh];
            let buffers = match draw.key.kind {
                PipelineKind::Mode(ShadingMode::Flat) | PipelineKind::Floor { faceted: true } => {
                    mesh.faceted.as_ref()
                }
                _ => mesh.smooth.as_ref(),
            };
            let (Some(buffers), Some(pipeline)) = (buffers, renderer.pipeline(&draw.key)) else {
                continue;
            };
            pass.set_pipeline(pipeline);
            let offset = (draw.object as u64 * self.object_stride) as u32;
            pass.set_bind_group(1, &self.object_group, &[offset]);
            pass.set_vertex_buffer(0, buffers.vertices.slice(..));
            if let (true, Some(colors)) = (draw.key.vertex_color, &buffers.colors) {
                pass.set_vertex_buffer(1, colors.slice(..));
            }
            pass.set_index_buffer(buffers.indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..buffers.index_count, 0, 0..1);
        }
    }

    pub(crate) fn record_fullscreen(
        &self,
        pipeline: &wgpu::RenderPipeline,
        pass: &mut wgpu::RenderPass<'_>,
    ) {
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, &self.frame_group, &[]);
        pass.set_bind_group(1, &self.object_group, &[0]);
        pass.draw(0..3, 0..1);
    }
}
