//! A scene prepared for drawing: meshes uploaded once, and the frame, lights and objects in
//! buffers rewritten between frames, with the pipeline key of every draw. Built against a
//! [`PipelineCache`], which holds the pipelines the draws name.

use super::budget;
use super::error::RenderError;
use super::map_uploads::GpuTextures;
use super::mesh_buffers::{buffer_with, load_mesh, GpuMesh, MeshInfo};
use super::mesh_sources::{draws_faceted, maps_drawn, Built, Sources};
use super::pipeline_cache::PipelineCache;
use super::shadow_maps::{device_max, Caster, DeviceMax, ShadowMaps};
use super::shadow_views::Bounds;
use super::uniforms::{
    sorted_lights, FrameRaw, LightCountsRaw, LightRaw, ObjectRaw, Viewport, UNIFORM_LIGHTS,
};
use super::variants::{key_for, object_keys, Drawn, FeatureKey, PipelineKind, SceneFeatures};
use crate::scene::{MeshSource, NormalWeighting, Scene, ShadingMode};

/// A scene's buffers, bind groups and pipeline keys, ready to draw many times. Made by
/// [`Renderer::prepare`](super::Renderer::prepare), kept current by
/// [`Renderer::update`](super::Renderer::update).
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
    /// The source of each mesh, with the forms of it that were built.
    sources: Vec<Built<MeshSource>>,
    /// Texture maps and the objects' groups of them.
    textures: GpuTextures,
    /// Shadow maps, if a light casts shadows and the program draws them.
    shadows: Option<ShadowMaps>,
    /// How many times the shadow maps have been drawn.
    shadow_draws: u64,
    /// The device's largest map side and layer count, if the program draws shadows.
    shadow_limits: Option<DeviceMax>,
    normals: NormalWeighting,
    draws: Vec<Draw>,
    /// The draws that blend, back to front from the eye as last written (drawn after the
    /// others); kept between frames so that a frame allocates nothing.
    blend_order: Vec<(f64, usize)>,
    /// The objects' uniform bytes as last written (the shadow pass reads them too), kept
    /// between frames so that a frame allocates nothing.
    object_bytes: Vec<u8>,
    /// The lights' bytes, kept between frames likewise.
    light_bytes: Vec<u8>,
    /// The target the frame uniform was last written for.
    viewport: Viewport,
    background: wgpu::Color,
}

#[derive(Debug, Clone, Copy)]
struct Draw {
    mesh: usize,
    key: FeatureKey,
    object: usize,
}

impl PreparedScene {
    /// Uploads `scene` (already checked) against `cache`, builds the pipelines its draws need
    /// and writes the uniforms for a target of the scene's image size.
    pub(crate) fn new(
        cache: &mut PipelineCache,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &Scene,
    ) -> Result<Self, RenderError> {
        let drawing = cache.drawing();
        let sources = Sources::of(scene, drawing.drawn);
        // Built-in and in-memory meshes are counted against the budget before anything is
        // built; model files as they are read, before each upload.
        let mut counts: Vec<budget::Counts> = sources
            .list
            .iter()
            .map(|b| budget::known(b.source))
            .collect();
        budget::check(scene, &counts, &sources.of_object, &scene.limits)?;
        // Shadow maps too. They are the illumination model's: a user's shader and the floor
        // draw none.
        let shadow_limits = drawing.drawn.by_mode().then(|| device_max(device));
        if let Some(max) = shadow_limits {
            let (layers, resolution) = ShadowMaps::size_for(scene, max);
            budget::check_shadow_maps(layers, resolution, &scene.limits)?;
        }
        let mut meshes = Vec::with_capacity(sources.list.len());
        for (i, built) in sources.list.iter().enumerate() {
            let mesh = load_mesh(built.source, scene)?;
            if counts[i].is_none() {
                counts[i] = Some((mesh.vertex_count() as u64, mesh.triangle_count() as u64));
                budget::check(scene, &counts, &sources.of_object, &scene.limits)?;
            }
            meshes.push(GpuMesh::new(
                device,
                queue,
                &mesh,
                scene.shading.normals,
                built.forms,
                (sources.textured[i], sources.tangents[i]),
            )?);
        }
        let infos: Vec<MeshInfo> = sources.of_object.iter().map(|&m| meshes[m].info).collect();
        let wants_maps: Vec<bool> = scene
            .objects
            .iter()
            .map(|o| maps_drawn(scene, o, drawing.drawn))
            .collect();
        super::map_uploads::warn_without_coordinates(scene, &wants_maps, &infos);
        let textured: Vec<bool> = wants_maps
            .iter()
            .zip(&infos)
            .map(|(&wants, info)| wants && info.has_uvs)
            .collect();
        let layout = textured
            .iter()
            .any(|&t| t)
            .then(|| cache.texture_layout(device).clone());
        let textures = GpuTextures::new(device, queue, layout.as_ref(), scene, &textured);
        let draws: Vec<Draw> = object_keys(scene, &infos, drawing)
            .into_iter()
            .enumerate()
            .map(|(object, key)| Draw {
                mesh: sources.of_object[object],
                key,
                object,
            })
            .collect();
        let keys: Vec<FeatureKey> = draws.iter().map(|d| d.key).collect();
        cache.ensure_all(device, &keys);
        let format = cache.options().color_format;
        if draws.iter().any(|d| d.key.alpha_blend)
            && !super::pipeline_cache::can_blend(device, format)
        {
            log::warn!(
                "the target format {format:?} cannot blend on this device: the blended \
                 materials (alpha_mode = \"blend\") are drawn opaque"
            );
        }
        if drawing.drawn == Drawn::As(PipelineKind::Custom) {
            cache.ensure(device, cache.fullscreen_key());
        }

        let shadows = match shadow_limits {
            Some(max) if scene.lights.iter().any(crate::scene::Light::casts_shadows) => {
                let s = cache.shadowed(device);
                ShadowMaps::new(device, scene, max, (&s.maps, &s.pass))
            }
            _ => None,
        };

        let frame_buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("shade frame"),
            size: std::mem::size_of::<FrameRaw>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let light_size = std::mem::size_of::<LightRaw>();
        let in_uniform = UNIFORM_LIGHTS as usize;
        // The uniform array always holds UNIFORM_LIGHTS: lights can be added up to that without
        // new buffers; past it, the light table is sized for the scene's count.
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
        let (frame_layout, object_layout) = cache.layouts();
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
        let object_buffer = buffer_with(
            device,
            queue,
            "shade objects",
            &vec![0u8; (object_stride * scene.objects.len().max(1) as u64) as usize],
            wgpu::BufferUsages::UNIFORM,
        );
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
        let mut prepared = Self {
            frame_buffer,
            light_buffer,
            light_table,
            light_capacity,
            frame_group,
            object_buffer,
            object_group,
            object_stride,
            meshes,
            sources: sources
                .list
                .iter()
                .map(|b| Built {
                    source: b.source.clone(),
                    forms: b.forms,
                })
                .collect(),
            normals: scene.shading.normals,
            textures,
            shadows,
            shadow_draws: 0,
            shadow_limits,
            draws,
            blend_order: Vec::new(),
            object_bytes: Vec::new(),
            light_bytes: Vec::new(),
            viewport: Viewport::whole((scene.image.width, scene.image.height)),
            background: wgpu::Color::BLACK,
        };
        prepared.write(cache, device, queue, scene, prepared.viewport);
        Ok(prepared)
    }

    /// Whether `scene` can be drawn from these buffers: the same objects with the same meshes
    /// (built in the forms their shading modes need, with the same normal weighting) and no more
    /// lights than the buffers hold. Allocates nothing.
    pub(crate) fn fits(&self, scene: &Scene, drawn: Drawn) -> bool {
        scene.objects.len() == self.draws.len()
            && self.textures.fits(scene)
            && scene.lights.len() <= self.light_capacity
            && scene.shading.normals == self.normals
            && match self.shadow_limits {
                Some(limits) => ShadowMaps::fits(self.shadows.as_ref(), scene, limits),
                None => true,
            }
            && scene.objects.iter().zip(&self.draws).all(|(o, d)| {
                let b = &self.sources[d.mesh];
                let built = if draws_faceted(scene, o, drawn) {
                    b.forms.faceted
                } else {
                    b.forms.smooth
                };
                b.source == o.mesh && built
            })
    }

    /// Takes the keys `scene` now needs (it [`fits`](Self::fits)), building any pipeline that is
    /// new to `cache`.
    pub(crate) fn rekey(
        &mut self,
        cache: &mut PipelineCache,
        device: &wgpu::Device,
        scene: &Scene,
    ) {
        let features = SceneFeatures::of(scene);
        let drawing = cache.drawing();
        for draw in &mut self.draws {
            let info = &self.meshes[draw.mesh].info;
            let key = key_for(scene, features, &scene.objects[draw.object], info, drawing);
            if draw.key != key {
                cache.ensure(device, key);
                draw.key = key;
            }
        }
    }

    /// Whether every draw already has the key `scene` needs (it [`fits`](Self::fits)).
    #[cfg(feature = "report")]
    pub(crate) fn has_keys_of(&self, cache: &PipelineCache, scene: &Scene) -> bool {
        let features = SceneFeatures::of(scene);
        let drawing = cache.drawing();
        self.draws.iter().all(|d| {
            let info = &self.meshes[d.mesh].info;
            d.key == key_for(scene, features, &scene.objects[d.object], info, drawing)
        })
    }

    /// Writes the camera, lights and materials of `scene` into the buffers for the target
    /// `viewport` describes (the whole image or a tile of it), then draws the shadow maps if
    /// their views or the objects changed: buffer writes (and the shadow pass) only, from byte
    /// buffers kept between frames.
    pub(crate) fn write(
        &mut self,
        cache: &PipelineCache,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &Scene,
        viewport: Viewport,
    ) {
        self.write_buffers(queue, scene, viewport);
        self.draw_shadows(cache, device, queue);
    }

    /// The buffer writes of [`write`](Self::write).
    fn write_buffers(&mut self, queue: &wgpu::Queue, scene: &Scene, viewport: Viewport) {
        let eye = scene.camera.eye;
        let frame = FrameRaw::new(scene, &scene.camera, viewport, scene.shading.specular);
        queue.write_buffer(&self.frame_buffer, 0, bytemuck::bytes_of(&frame));
        if let Some(maps) = self.shadows.as_mut() {
            let bounds = self.draws.iter().fold(Bounds::EMPTY, |b, d| {
                let info = &self.meshes[d.mesh].info;
                let t = &scene.objects[d.object].transform;
                b.with_box(
                    t.matrix(),
                    info.center.as_dvec3(),
                    info.half_extent.as_dvec3(),
                )
            });
            maps.write(queue, scene, bounds);
        }
        let scratch = &mut self.light_bytes;
        scratch.clear();
        for (i, light) in sorted_lights(&scene.lights).enumerate() {
            let mut raw = LightRaw::new(light, eye);
            raw.shadow = self.shadows.as_ref().map_or(0, |m| m.code(i));
            scratch.extend_from_slice(bytemuck::bytes_of(&raw));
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
        let scratch = &mut self.object_bytes;
        scratch.clear();
        let stride = self.object_stride as usize;
        for (i, o) in scene.objects.iter().enumerate() {
            // One draw per object, in the objects' order.
            debug_assert_eq!(self.draws.get(i).map(|d| d.object), Some(i));
            let origin = self
                .draws
                .get(i)
                .map_or(glam::Vec3::ZERO, |d| self.meshes[d.mesh].info.origin);
            let raw = ObjectRaw::new(o, scene.material_of(o), &scene.textures, eye, origin);
            scratch.extend_from_slice(bytemuck::bytes_of(&raw));
            let padded = scratch.len().next_multiple_of(stride);
            scratch.resize(padded, 0);
        }
        if !scratch.is_empty() {
            queue.write_buffer(&self.object_buffer, 0, scratch);
        }
        // Blended objects back to front: by the distance of their bounds' centre from the eye.
        self.blend_order.clear();
        for (i, d) in self
            .draws
            .iter()
            .enumerate()
            .filter(|(_, d)| d.key.alpha_blend)
        {
            let info = &self.meshes[d.mesh].info;
            let t = &scene.objects[d.object].transform;
            let center = t.matrix().transform_point3(info.center.as_dvec3());
            self.blend_order.push((center.distance(eye), i));
        }
        self.blend_order
            .sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
        let bg = scene.image.background;
        self.background = wgpu::Color {
            r: bg.x,
            g: bg.y,
            b: bg.z,
            a: 1.0,
        };
        self.viewport = viewport;
    }

    /// Draws the shadow maps if the views or the objects (as [`write_buffers`](Self::write_buffers)
    /// left them in `object_bytes`) changed since they were last drawn.
    fn draw_shadows(&mut self, cache: &PipelineCache, device: &wgpu::Device, queue: &wgpu::Queue) {
        let (Some(maps), Some(pass)) = (self.shadows.as_mut(), cache.shadow_pass()) else {
            return;
        };
        let stride = self.object_stride as usize;
        if !maps.stale(&self.object_bytes, stride) {
            return;
        }
        let casters: Vec<Caster<'_>> = self
            .draws
            .iter()
            .filter_map(|d| {
                let mesh = &self.meshes[d.mesh];
                let faceted = matches!(d.key.kind, PipelineKind::Mode(ShadingMode::Flat));
                let b = if faceted {
                    mesh.faceted.as_ref()
                } else {
                    mesh.smooth.as_ref()
                }?;
                Some(Caster {
                    vertices: &b.vertices,
                    indices: &b.indices,
                    index_count: b.index_count,
                    faceted,
                    object_offset: (d.object as u64 * self.object_stride) as u32,
                })
            })
            .collect();
        let drew = maps.draw(
            device,
            queue,
            pass,
            &self.object_group,
            (&self.object_bytes, stride),
            &casters,
        );
        self.shadow_draws += u64::from(drew);
    }

    /// How many times the shadow maps have been drawn: once when prepared, then at each update
    /// whose views or objects changed (a still frame, another tile, a material or a light's
    /// colour reuses them). 0 without shadow maps.
    #[must_use]
    pub fn shadow_map_draws(&self) -> u64 {
        self.shadow_draws
    }

    /// Whether the scene has shadow maps (some light casts shadows).
    #[must_use]
    pub fn has_shadow_maps(&self) -> bool {
        self.shadows.is_some()
    }

    /// How many shadow-map layers the scene has: one per spotlight (of cone up to 60°) and
    /// directional light that casts shadows, six per point light or wider spot; 0 without.
    #[must_use]
    pub fn shadow_map_layers(&self) -> usize {
        self.shadows.as_ref().map_or(0, ShadowMaps::layer_count)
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

    /// The target size (width, height) the uniforms were last written for: a pass drawing the
    /// scene must target this size.
    #[must_use]
    pub fn size(&self) -> (u32, u32) {
        self.viewport.size
    }

    /// The clear colour of the scene's background (linear RGB).
    #[must_use]
    pub fn background(&self) -> wgpu::Color {
        self.background
    }

    pub(crate) fn record(&self, cache: &PipelineCache, pass: &mut wgpu::RenderPass<'_>) {
        pass.set_bind_group(0, &self.frame_group, &[]);
        // The opaque (and masked) objects in scene order, then the blended ones back to front.
        let opaque = self.draws.iter().filter(|d| !d.key.alpha_blend);
        let blended = self.blend_order.iter().map(|&(_, i)| &self.draws[i]);
        for draw in opaque.chain(blended) {
            let mesh = &self.meshes[draw.mesh];
            let buffers = match draw.key.kind {
                PipelineKind::Mode(ShadingMode::Flat) | PipelineKind::Floor { faceted: true } => {
                    mesh.faceted.as_ref()
                }
                _ => mesh.smooth.as_ref(),
            };
            let (Some(buffers), Some(pipeline)) = (buffers, cache.pipeline(&draw.key)) else {
                continue;
            };
            if draw.key.shadows {
                let Some(maps) = &self.shadows else {
                    continue;
                };
                pass.set_bind_group(3, maps.group(), &[]);
            }
            pass.set_pipeline(pipeline);
            let offset = (draw.object as u64 * self.object_stride) as u32;
            pass.set_bind_group(1, &self.object_group, &[offset]);
            pass.set_vertex_buffer(0, buffers.vertices.slice(..));
            if let (true, Some(colors)) = (draw.key.vertex_color, &buffers.colors) {
                pass.set_vertex_buffer(1, colors.slice(..));
            }
            if draw.key.textured() {
                let (Some(uvs), Some(group)) = (&buffers.uvs, self.textures.group(draw.object))
                else {
                    continue;
                };
                let slot = 1 + u32::from(draw.key.vertex_color);
                pass.set_vertex_buffer(slot, uvs.slice(..));
                if draw.key.normal_map {
                    let Some(tangents) = &buffers.tangents else {
                        continue;
                    };
                    pass.set_vertex_buffer(slot + 1, tangents.slice(..));
                }
                pass.set_bind_group(2, group, &[]);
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
