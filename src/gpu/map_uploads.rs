//! Texture maps on the GPU: every texture of a scene uploaded once with the mip levels the CPU
//! built ([`TextureImage`](crate::texture::TextureImage): the reference samples the very same
//! levels), its sampler, and for each object whose material has maps a bind group (group 2) of
//! them; the slots a material leaves empty hold a 1×1 white texture. Scenes without maps build
//! none of this.

use std::sync::Arc;

use crate::scene::{Maps, Scene};
use crate::texture::{ColorSpace, Filter, Sampler, TextureImage, Wrap};

/// Warns of every object whose material has maps to draw (`wants_maps`) but whose mesh has no
/// texture coordinates: the object, its mesh, its material and each map it cannot draw are
/// named, and the factors are used alone. A map is never dropped in silence.
pub(crate) fn warn_without_coordinates(
    scene: &Scene,
    wants_maps: &[bool],
    infos: &[super::mesh_buffers::MeshInfo],
) {
    for (i, ((object, &wants), info)) in scene.objects.iter().zip(wants_maps).zip(infos).enumerate()
    {
        if !wants || info.has_uvs {
            continue;
        }
        let (material, m) = &scene.materials[object.material];
        let maps: Vec<String> = Maps::KEYS
            .into_iter()
            .zip(m.maps.slots())
            .filter_map(|(key, slot)| {
                let source = &scene.textures.get(slot?)?.source;
                Some(format!("{key} {source}"))
            })
            .collect();
        let mesh = super::budget::describe(&object.mesh);
        let emission = if m.maps.ke.is_some() {
            " (and the emission, which its ke_map shapes, is left out)"
        } else {
            ""
        };
        log::warn!(
            "object {i} ({mesh}, material `{material}`): the mesh has no texture coordinates, so \
             {} cannot be drawn; the factors are used without the maps{emission}",
            maps.join(" and ")
        );
    }
}

/// Group 2: k_a, k_d, k_s, k_e and normal maps, each a texture and its sampler
/// (shaders/maps.wgsl).
pub(crate) fn texture_layout(device: &wgpu::Device) -> wgpu::BindGroupLayout {
    let entry = |binding: u32| wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: if binding.is_multiple_of(2) {
            wgpu::BindingType::Texture {
                sample_type: wgpu::TextureSampleType::Float { filterable: true },
                view_dimension: wgpu::TextureViewDimension::D2,
                multisampled: false,
            }
        } else {
            wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering)
        },
        count: None,
    };
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("shade texture maps"),
        entries: &(0..10).map(entry).collect::<Vec<_>>(),
    })
}

/// The textures of one prepared scene and the bind groups of its textured objects.
#[derive(Debug, Default)]
pub(crate) struct GpuTextures {
    /// What was uploaded, to tell whether a scene still fits.
    uploaded: Vec<(Arc<TextureImage>, Sampler)>,
    /// Each object's maps when the groups were made.
    maps: Vec<Maps>,
    /// Each object's group, if its material has maps.
    groups: Vec<Option<wgpu::BindGroup>>,
}

fn address(w: Wrap) -> wgpu::AddressMode {
    match w {
        Wrap::Repeat => wgpu::AddressMode::Repeat,
        Wrap::MirroredRepeat => wgpu::AddressMode::MirrorRepeat,
        Wrap::ClampToEdge => wgpu::AddressMode::ClampToEdge,
    }
}

fn filter(f: Filter) -> wgpu::FilterMode {
    match f {
        Filter::Nearest => wgpu::FilterMode::Nearest,
        Filter::Linear => wgpu::FilterMode::Linear,
    }
}

/// `image` uploaded with all its levels, reduced first to the device's largest texture (a
/// warning names it), and viewed with level 0 only when `sampler` has no mipmapping.
fn upload(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    image: &TextureImage,
    sampler: &Sampler,
    source: &str,
) -> wgpu::TextureView {
    let max = device.limits().max_texture_dimension_2d;
    let fitted;
    let image = if image.width() > max || image.height() > max {
        fitted = image.fitted(max);
        log::warn!(
            "{source}: {}×{} texels exceed the device's limit of {max}: reduced to {}×{}",
            image.width(),
            image.height(),
            fitted.width(),
            fitted.height()
        );
        &fitted
    } else {
        image
    };
    let format = match image.color {
        ColorSpace::Srgb => wgpu::TextureFormat::Rgba8UnormSrgb,
        ColorSpace::Linear => wgpu::TextureFormat::Rgba8Unorm,
    };
    let texture = device.create_texture(&wgpu::TextureDescriptor {
        label: Some("shade texture map"),
        size: wgpu::Extent3d {
            width: image.width(),
            height: image.height(),
            depth_or_array_layers: 1,
        },
        mip_level_count: image.levels.len() as u32,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
        texture_binding_view_dimension: None,
    });
    for (level, l) in image.levels.iter().enumerate() {
        queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture: &texture,
                mip_level: level as u32,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            bytemuck::cast_slice(&l.texels),
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(4 * l.width),
                rows_per_image: Some(l.height),
            },
            wgpu::Extent3d {
                width: l.width,
                height: l.height,
                depth_or_array_layers: 1,
            },
        );
    }
    texture.create_view(&wgpu::TextureViewDescriptor {
        mip_level_count: if sampler.mip.is_none() { Some(1) } else { None },
        ..Default::default()
    })
}

fn sampler_of(device: &wgpu::Device, s: &Sampler) -> wgpu::Sampler {
    device.create_sampler(&wgpu::SamplerDescriptor {
        label: Some("shade texture map"),
        address_mode_u: address(s.wrap_u),
        address_mode_v: address(s.wrap_v),
        address_mode_w: wgpu::AddressMode::Repeat,
        mag_filter: filter(s.mag),
        min_filter: filter(s.min),
        mipmap_filter: match s.mip {
            Some(Filter::Linear) => wgpu::MipmapFilterMode::Linear,
            _ => wgpu::MipmapFilterMode::Nearest,
        },
        ..Default::default()
    })
}

impl GpuTextures {
    /// Uploads the textures of `scene` that `textured` objects (by index) use, and makes their
    /// bind groups against `layout` (given when some object is textured).
    pub(crate) fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        layout: Option<&wgpu::BindGroupLayout>,
        scene: &Scene,
        textured: &[bool],
    ) -> Self {
        let maps: Vec<Maps> = scene
            .objects
            .iter()
            .map(|o| scene.material_of(o).maps)
            .collect();
        let uploaded = scene
            .textures
            .iter()
            .map(|t| (t.image.clone(), t.sampler))
            .collect();
        let Some(layout) = layout.filter(|_| textured.iter().any(|&t| t)) else {
            return Self {
                uploaded,
                maps,
                groups: Vec::new(),
            };
        };
        let mut used = vec![false; scene.textures.len()];
        for (m, _) in maps.iter().zip(textured).filter(|(_, &t)| t) {
            for t in m.slots().into_iter().flatten() {
                used[t] = true;
            }
        }
        let views: Vec<Option<(wgpu::TextureView, wgpu::Sampler)>> = scene
            .textures
            .iter()
            .zip(&used)
            .map(|(t, &u)| {
                u.then(|| {
                    (
                        upload(device, queue, &t.image, &t.sampler, &t.source),
                        sampler_of(device, &t.sampler),
                    )
                })
            })
            .collect();
        let white = TextureImage::solid([255; 4], ColorSpace::Linear);
        let white = (
            upload(device, queue, &white, &Sampler::default(), "white"),
            sampler_of(device, &Sampler::default()),
        );
        let groups = maps
            .iter()
            .zip(textured)
            .map(|(m, &t)| {
                t.then(|| {
                    let pick = |slot: Option<usize>| {
                        slot.and_then(|i| views[i].as_ref()).unwrap_or(&white)
                    };
                    let mut entries = Vec::with_capacity(10);
                    for (k, (view, sampler)) in m.slots().map(pick).into_iter().enumerate() {
                        entries.push(wgpu::BindGroupEntry {
                            binding: 2 * k as u32,
                            resource: wgpu::BindingResource::TextureView(view),
                        });
                        entries.push(wgpu::BindGroupEntry {
                            binding: 2 * k as u32 + 1,
                            resource: wgpu::BindingResource::Sampler(sampler),
                        });
                    }
                    device.create_bind_group(&wgpu::BindGroupDescriptor {
                        label: Some("shade texture maps"),
                        layout,
                        entries: &entries,
                    })
                })
            })
            .collect();
        Self {
            uploaded,
            maps,
            groups,
        }
    }

    /// Whether `scene` has the textures and maps these groups were made for.
    pub(crate) fn fits(&self, scene: &Scene) -> bool {
        self.uploaded.len() == scene.textures.len()
            && self
                .uploaded
                .iter()
                .zip(&scene.textures)
                .all(|((image, sampler), t)| Arc::ptr_eq(image, &t.image) && *sampler == t.sampler)
            && self.maps.len() == scene.objects.len()
            && self
                .maps
                .iter()
                .zip(&scene.objects)
                .all(|(m, o)| *m == scene.material_of(o).maps)
    }

    /// The group of object `i`, if it has maps.
    pub(crate) fn group(&self, i: usize) -> Option<&wgpu::BindGroup> {
        self.groups.get(i).and_then(Option::as_ref)
    }
}
