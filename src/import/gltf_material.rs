//! glTF materials as shade's (see `docs/models.md`): metallic-roughness factors, the base colour,
//! emissive and normal textures, `emissiveFactor`, `doubleSided`, `alphaMode` (`MASK` with its cutoff,
//! `BLEND`);
//! and every part of a file that is read but not drawn, named once per file
//! ([`Reader::dropped`]).

use glam::DVec3;

use super::buffers::Buffer;
use super::model_maps::{self, Images};
use super::{phong_from_metallic_roughness, Reader};
use crate::scene::{AlphaMode, Material, Scene};
use crate::texture::ColorSpace;

/// The texture-coordinate set a primitive with material `m` is read with: the base colour
/// texture's, else the emissive texture's, else the normal texture's (a mesh carries one set).
pub(super) fn uv_set(m: &gltf::Material) -> Option<u32> {
    m.pbr_metallic_roughness()
        .base_color_texture()
        .map(|info| model_maps::gltf_set(&info))
        .or_else(|| m.emissive_texture().map(|info| model_maps::gltf_set(&info)))
        .or_else(|| m.normal_texture().map(|n| n.tex_coord()))
}

/// shade's material for glTF material `m`, named `name`; its maps are added to `scene`'s
/// textures. What the material has that shade does not draw is noted in `reader`.
pub(super) fn material(
    reader: &mut Reader,
    images: &mut Images,
    scene: &mut Scene,
    m: &gltf::Material,
    buffers: &[Buffer],
    name: &str,
) -> Material {
    let pbr = m.pbr_metallic_roughness();
    let [r, g, b, a] = pbr.base_color_factor().map(f64::from);
    // The metallic-roughness texture is not sampled; it usually marks most of a surface
    // dielectric, so its presence makes the material dielectric.
    let metallic = if pbr.metallic_roughness_texture().is_some() {
        reader
            .dropped("metallicRoughnessTexture (metallic and roughness are read as factors only)");
        0.0
    } else {
        f64::from(pbr.metallic_factor())
    };
    let mut material = phong_from_metallic_roughness(
        DVec3::new(r, g, b),
        metallic,
        f64::from(pbr.roughness_factor()),
    );
    let mut image_of = |reader: &mut Reader, texture: gltf::Texture, color: ColorSpace| {
        texture.source().and_then(|image| {
            images
                .gltf(reader, (&image, color), buffers, name)
                .map(|texels| (texels, format!("images[{}]", image.index())))
        })
    };
    let mut map = |reader: &mut Reader, info: &gltf::texture::Info| {
        let image = image_of(reader, info.texture(), ColorSpace::Srgb)?;
        Some(scene.add_texture(model_maps::gltf_map(info, image.0, image.1)))
    };
    // baseColorTexture multiplies the base colour, so k_a and k_d (both are the base colour
    // times a constant), in sRGB; its alpha is the mask's.
    if let Some(info) = pbr.base_color_texture() {
        if let Some(t) = map(reader, &info) {
            material.maps.ka = Some(t);
            material.maps.kd = Some(t);
        }
    }
    let emissive = DVec3::from_array(m.emissive_factor().map(f64::from));
    material.ke = if emissive.is_finite() {
        emissive.clamp(DVec3::ZERO, DVec3::ONE)
    } else {
        DVec3::ZERO
    };
    // The emission is the factor times the texture: where the texture cannot be used, the
    // factor alone (often 1) would glow where the texture is dark, so k_e is left out instead.
    if let Some(info) = m.emissive_texture() {
        let base_set = pbr.base_color_texture().map(|b| model_maps::gltf_set(&b));
        if material.ke == DVec3::ZERO {
            // A zero factor: no emission whatever the texture holds.
        } else if base_set.is_some_and(|s| s != model_maps::gltf_set(&info)) {
            reader.dropped(format!(
                "the emission of {name}: its emissiveTexture reads another texture-coordinate \
                 set than its baseColorTexture (a mesh carries one)"
            ));
            material.ke = DVec3::ZERO;
        } else {
            material.maps.ke = map(reader, &info);
            if material.maps.ke.is_none() {
                reader.dropped(format!(
                    "the emission of {name}: its emissiveTexture cannot be used (the warning \
                     above says why)"
                ));
                material.ke = DVec3::ZERO;
            }
        }
    }
    material.double_sided = m.double_sided();
    material.opacity = if a.is_finite() {
        a.clamp(0.0, 1.0)
    } else {
        1.0
    };
    material.alpha_mode = match m.alpha_mode() {
        gltf::material::AlphaMode::Opaque => AlphaMode::Opaque,
        gltf::material::AlphaMode::Mask => AlphaMode::Mask {
            cutoff: m
                .alpha_cutoff()
                .map(f64::from)
                .filter(|c| c.is_finite())
                .map_or(AlphaMode::DEFAULT_CUTOFF, |c| c.clamp(0.0, 1.0)),
        },
        gltf::material::AlphaMode::Blend => AlphaMode::Blend,
    };
    if let Some(normal) = m.normal_texture() {
        let set = uv_set(m);
        if set.is_some_and(|s| s != normal.tex_coord()) {
            reader.dropped(format!(
                "the normalTexture of {name}: it reads another texture-coordinate set than the \
                 base colour or emissive texture (a mesh carries one)"
            ));
        } else if let Some((image, source)) = image_of(reader, normal.texture(), ColorSpace::Linear)
        {
            let scale = f64::from(normal.scale());
            material.normal_scale = if scale.is_finite() { scale } else { 1.0 };
            material.maps.normal =
                Some(scene.add_texture(model_maps::gltf_normal_map(&normal, image, source)));
        }
    }
    if m.occlusion_texture().is_some() {
        reader.dropped("occlusionTexture (ambient occlusion)");
    }
    material
}

/// What the document has beside its materials that shade reads but does not draw: skins and
/// animations (drawn at rest), and extensions other than the ones shade reads.
pub(super) fn note_document(reader: &mut Reader, doc: &gltf::Document) {
    let skins = doc.skins().len();
    if skins > 0 {
        reader.dropped(format!("skins ({skins}; drawn in the bind pose)"));
    }
    let animations = doc.animations().len();
    if animations > 0 {
        reader.dropped(format!(
            "animations ({animations}; not played: drawn at rest, morph targets at their default \
             weights)"
        ));
    }
    for ext in doc.extensions_used() {
        if !READ_EXTENSIONS.contains(&ext) {
            reader.dropped(format!("extension {ext}"));
        }
    }
}

/// The extensions shade reads.
const READ_EXTENSIONS: [&str; 2] = ["KHR_lights_punctual", "KHR_texture_transform"];
