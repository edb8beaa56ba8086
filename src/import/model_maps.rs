//! Texture maps of model files: glTF images, samplers and `KHR_texture_transform`, and MTL
//! `map_Ka`/`map_Kd`/`map_Ks` statements with their options (see `docs/models.md`).
//!
//! A texture that cannot be used (missing, outside the root, over the byte or texel limits, not
//! a PNG or JPEG, corrupt) is a warning naming the file and the material; the material then keeps
//! its factor alone. A model never fails to load because of a texture.

// Shared by the glTF and the MTL readers: a build with one of them uses only its part.
#![cfg_attr(
    not(all(feature = "gltf", feature = "obj")),
    allow(dead_code, unused_imports)
)]

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::DVec2;

use super::buffers::{base64_decode, relative_file, split_data_uri, Buffer};
use super::{ImportError, Reader};
use crate::texture::{
    decode, ColorSpace, Filter, Sampler, TextureImage, TextureMap, UvTransform, Wrap,
};

/// Decoded images by source, so that materials sharing a file share its texels.
#[derive(Default)]
pub(super) struct Images {
    cache: HashMap<(String, ColorSpace), Option<Arc<TextureImage>>>,
}

impl Images {
    /// The texture file `file` (already resolved), read through the reader's byte budget.
    pub fn file(
        &mut self,
        reader: &mut Reader,
        file: &Path,
        color: ColorSpace,
        material: &str,
    ) -> Option<Arc<TextureImage>> {
        let name = file.display().to_string();
        self.cached(reader, name, color, material, |reader| {
            reader.read(file, "texture").map_err(|e| unwrapped(&e))
        })
    }

    #[cfg(feature = "gltf")]
    /// glTF image `image`: a buffer view, a `data:` URI or a file beside the model.
    pub fn gltf(
        &mut self,
        reader: &mut Reader,
        (image, color): (&gltf::Image, ColorSpace),
        buffers: &[Buffer],
        material: &str,
    ) -> Option<Arc<TextureImage>> {
        let what = format!("images[{}]", image.index());
        match image.source() {
            gltf::image::Source::Uri { uri, .. } if !uri.starts_with("data:") => {
                match relative_file(&reader.base(), uri) {
                    Ok(file) => self.file(reader, &file, color, material),
                    Err(e) => {
                        warn(reader, material, &what, &format!("uri: {e}"));
                        None
                    }
                }
            }
            gltf::image::Source::Uri { uri, .. } => {
                self.cached(reader, what, color, material, |_| data_uri_image(uri))
            }
            gltf::image::Source::View { view, .. } => {
                self.cached(reader, what, color, material, |_| {
                    view_bytes(&view, buffers)
                })
            }
        }
    }

    /// The image named `name` in `color`: from the cache, or read by `read` and decoded (a
    /// warning and `None` when either fails, remembered too).
    fn cached(
        &mut self,
        reader: &mut Reader,
        name: String,
        color: ColorSpace,
        material: &str,
        read: impl FnOnce(&mut Reader) -> Result<Vec<u8>, String>,
    ) -> Option<Arc<TextureImage>> {
        let key = (name, color);
        if let Some(hit) = self.cache.get(&key) {
            return hit.clone();
        }
        let image = match read(reader) {
            Ok(bytes) => decoded(reader, &bytes, color, &key.0, material),
            Err(e) => {
                warn(reader, material, &key.0, &e);
                None
            }
        };
        self.cache.insert(key, image.clone());
        image
    }
}

fn decoded(
    reader: &Reader,
    bytes: &[u8],
    color: ColorSpace,
    name: &str,
    material: &str,
) -> Option<Arc<TextureImage>> {
    match decode(bytes, color, reader.limits.max_texture_texels, name) {
        Ok(image) => Some(Arc::new(image)),
        Err(e) => {
            warn(reader, material, name, &e.to_string());
            None
        }
    }
}

fn warn(reader: &Reader, material: &str, texture: &str, why: &str) {
    log::warn!(
        "{}: material {material:?}: texture {texture} is not used ({why}); the factor is used alone",
        reader.path.display()
    );
}

fn unwrapped(e: &ImportError) -> String {
    match e {
        ImportError::Io { source, .. } => source.to_string(),
        other => other.to_string(),
    }
}

/// The bytes of an image `data:` URI (`image/png` or `image/jpeg`, base64).
fn data_uri_image(uri: &str) -> Result<Vec<u8>, String> {
    let (mime, base64, payload) = split_data_uri(uri.strip_prefix("data:").unwrap_or(uri))?;
    match (mime, base64) {
        ("image/png" | "image/jpeg", true) => base64_decode(payload),
        _ => Err(format!(
            "data: URI \"{mime}{}\" is not base64 image/png or image/jpeg",
            if base64 { ";base64" } else { "" }
        )),
    }
}

#[cfg(feature = "gltf")]
/// The bytes of an image stored in a buffer view.
fn view_bytes(view: &gltf::buffer::View, buffers: &[Buffer]) -> Result<Vec<u8>, String> {
    let b = view.buffer().index();
    let data = buffers
        .get(b)
        .ok_or_else(|| format!("bufferViews[{}] names a missing buffer", view.index()))?
        .as_ref()
        .map_err(Clone::clone)?;
    view.offset()
        .checked_add(view.length())
        .and_then(|end| data.get(view.offset()..end))
        .map(<[u8]>::to_vec)
        .ok_or_else(|| {
            format!(
                "bufferViews[{}] runs past the end of buffers[{b}] ({} bytes)",
                view.index(),
                data.len()
            )
        })
}

#[cfg(feature = "gltf")]
/// The texture-coordinate set a glTF texture reference reads: `KHR_texture_transform`'s
/// `texCoord` where given, else the reference's own.
pub(super) fn gltf_set(info: &gltf::texture::Info) -> u32 {
    info.texture_transform()
        .and_then(|t| t.tex_coord())
        .unwrap_or_else(|| info.tex_coord())
}

#[cfg(feature = "gltf")]
/// A map for glTF texture reference `info` whose image is `image`.
pub(super) fn gltf_map(
    info: &gltf::texture::Info,
    image: Arc<TextureImage>,
    source: String,
) -> TextureMap {
    let transform = info.texture_transform().map_or(UvTransform::IDENTITY, |t| {
        let finite = |v: [f32; 2], fallback: DVec2| {
            let v = DVec2::new(f64::from(v[0]), f64::from(v[1]));
            if v.is_finite() {
                v
            } else {
                fallback
            }
        };
        let rotation = f64::from(t.rotation());
        UvTransform {
            offset: finite(t.offset(), DVec2::ZERO),
            rotation: if rotation.is_finite() { rotation } else { 0.0 },
            scale: finite(t.scale(), DVec2::ONE),
        }
    });
    TextureMap {
        image,
        sampler: gltf_sampler(&info.texture().sampler()),
        transform,
        set: gltf_set(info),
        source,
    }
}

#[cfg(feature = "gltf")]
/// A map for glTF `normalTexture` `normal` whose image is `image` (linear values; its own
/// `KHR_texture_transform` is not read).
pub(super) fn gltf_normal_map(
    normal: &gltf::material::NormalTexture,
    image: Arc<TextureImage>,
    source: String,
) -> TextureMap {
    TextureMap {
        image,
        sampler: gltf_sampler(&normal.texture().sampler()),
        transform: UvTransform::IDENTITY,
        set: normal.tex_coord(),
        source,
    }
}

#[cfg(feature = "gltf")]
/// A glTF sampler; unset filters are trilinear, as most viewers choose.
pub(super) fn gltf_sampler(s: &gltf::texture::Sampler) -> Sampler {
    use gltf::texture::{MagFilter, MinFilter, WrappingMode};
    let wrap = |w: WrappingMode| match w {
        WrappingMode::ClampToEdge => Wrap::ClampToEdge,
        WrappingMode::MirroredRepeat => Wrap::MirroredRepeat,
        WrappingMode::Repeat => Wrap::Repeat,
    };
    let mag = match s.mag_filter() {
        Some(MagFilter::Nearest) => Filter::Nearest,
        _ => Filter::Linear,
    };
    let (min, mip) = match s.min_filter() {
        Some(MinFilter::Nearest) => (Filter::Nearest, None),
        Some(MinFilter::Linear) => (Filter::Linear, None),
        Some(MinFilter::NearestMipmapNearest) => (Filter::Nearest, Some(Filter::Nearest)),
        Some(MinFilter::LinearMipmapNearest) => (Filter::Linear, Some(Filter::Nearest)),
        Some(MinFilter::NearestMipmapLinear) => (Filter::Nearest, Some(Filter::Linear)),
        Some(MinFilter::LinearMipmapLinear) | None => (Filter::Linear, Some(Filter::Linear)),
    };
    Sampler {
        wrap_u: wrap(s.wrap_s()),
        wrap_v: wrap(s.wrap_t()),
        mag,
        min,
        mip,
    }
}

/// An MTL `map_*` statement's argument: options, then the file name.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct MtlMap {
    /// The file, relative to the MTL file's folder, with `\` read as `/`.
    pub file: PathBuf,
    /// `-s u v` and `-o u v` (w is ignored).
    pub transform: UvTransform,
    /// `-clamp on`.
    pub clamp: bool,
}

/// Parses the text after `map_Kd` (or `map_Ka`, `map_Ks`): `-s`, `-o` and `-clamp` are applied;
/// the other options of the MTL format (`-blendu`, `-blendv`, `-bm`, `-boost`, `-cc`, `-imfchan`,
/// `-mm`, `-t`, `-texres`) are skipped with their arguments. `None` when no file name is left.
pub(super) fn parse_mtl_map(text: &str) -> Option<MtlMap> {
    let words: Vec<&str> = text.split_whitespace().collect();
    let mut i = 0;
    let mut scale = DVec2::ONE;
    let mut offset = DVec2::ZERO;
    let mut clamp = false;
    // Up to `max` numbers after an option.
    let numbers = |i: &mut usize, max: usize| -> Vec<f64> {
        let mut out = Vec::new();
        while out.len() < max {
            match words.get(*i).and_then(|w| w.parse::<f64>().ok()) {
                Some(v) if v.is_finite() => {
                    out.push(v);
                    *i += 1;
                }
                _ => break,
            }
        }
        out
    };
    while let Some(&w) = words.get(i) {
        if !w.starts_with('-') || w.len() < 2 || w.parse::<f64>().is_ok() {
            break;
        }
        i += 1;
        match w {
            "-s" | "-o" => {
                let v = numbers(&mut i, 3);
                let uv = DVec2::new(
                    v.first()
                        .copied()
                        .unwrap_or(if w == "-s" { 1.0 } else { 0.0 }),
                    v.get(1)
                        .copied()
                        .unwrap_or(if w == "-s" { 1.0 } else { 0.0 }),
                );
                if w == "-s" {
                    scale = uv;
                } else {
                    offset = uv;
                }
            }
            "-clamp" => {
                clamp = words.get(i).is_some_and(|v| v.eq_ignore_ascii_case("on"));
                i += usize::from(words.get(i).is_some());
            }
            "-blendu" | "-blendv" | "-cc" | "-imfchan" | "-type" => {
                i += usize::from(words.get(i).is_some());
            }
            "-mm" => {
                numbers(&mut i, 2);
            }
            "-t" => {
                numbers(&mut i, 3);
            }
            _ => {
                // -bm, -boost, -texres and unknown options: one number at most.
                numbers(&mut i, 1);
            }
        }
    }
    let name = words.get(i..)?.join(" ");
    if name.is_empty() {
        return None;
    }
    let name = name.replace('\\', "/");
    let name = name.strip_prefix("./").unwrap_or(&name).to_string();
    Some(MtlMap {
        file: PathBuf::from(name),
        transform: UvTransform {
            offset,
            rotation: 0.0,
            scale,
        },
        clamp,
    })
}

/// The sampler of an MTL map: repeat (clamp with `-clamp on`), trilinear.
pub(super) fn mtl_sampler(clamp: bool) -> Sampler {
    let wrap = if clamp {
        Wrap::ClampToEdge
    } else {
        Wrap::Repeat
    };
    Sampler {
        wrap_u: wrap,
        wrap_v: wrap,
        ..Sampler::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mtl_options_and_windows_paths() {
        let m = parse_mtl_map("-s 2 3 1 -o 0.5 0.25 -clamp on .\\tex\\wood grain.jpg").unwrap();
        assert_eq!(m.file, PathBuf::from("tex/wood grain.jpg"));
        assert_eq!(m.transform.scale, DVec2::new(2.0, 3.0));
        assert_eq!(m.transform.offset, DVec2::new(0.5, 0.25));
        assert!(m.clamp);
        let plain = parse_mtl_map("brick.png").unwrap();
        assert_eq!(plain.file, PathBuf::from("brick.png"));
        assert_eq!(plain.transform, UvTransform::IDENTITY);
        assert!(!plain.clamp);
        let skipped = parse_mtl_map("-bm 0.5 -blendu off -mm 0 1 -t 0 0 0 -imfchan l b.png");
        assert_eq!(skipped.unwrap().file, PathBuf::from("b.png"));
        assert_eq!(parse_mtl_map("-clamp off"), None);
        assert_eq!(parse_mtl_map(""), None);
    }

    #[test]
    fn image_data_uris_need_an_image_type() {
        assert_eq!(
            data_uri_image("data:image/png;base64,AAEC"),
            Ok(vec![0, 1, 2])
        );
        assert!(data_uri_image("data:text/plain;base64,AAEC").is_err());
        assert!(data_uri_image("data:image/png,abc").is_err());
    }
}
