//! `[material.NAME]` in scene files: the factors and the emission, which sides are drawn, the
//! alpha mask, and the texture maps that multiply the factors (`ka_map`, `kd_map`, `ks_map`,
//! `ke_map`, paths relative to the scene file, with the `map_*` sampler
//! and transform keys shared by a material's maps, and `map_color_space`: how their bytes are
//! decoded).

use std::path::Path;
use std::sync::Arc;

use serde::Deserialize;
use toml::Spanned;

use super::file_reader::FileReader;
use super::ranges::{uv_ok, UV_RULE};
use super::values::{Coefficient, Fraction, NonNegative};
use super::{dvec3, AlphaMode, Maps, Material, SceneError};
use crate::texture::{ColorSpace, Filter, Sampler, TextureMap, UvTransform, Wrap};

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct MaterialFile {
    ka: Option<Coefficient>,
    kd: Option<Coefficient>,
    ks: Option<Coefficient>,
    n: Option<NonNegative>,
    ka_map: Option<Spanned<String>>,
    kd_map: Option<Spanned<String>>,
    ks_map: Option<Spanned<String>>,
    ke: Option<Coefficient>,
    ke_map: Option<Spanned<String>>,
    normal_map: Option<Spanned<String>>,
    normal_scale: Option<Spanned<f64>>,
    double_sided: Option<bool>,
    opacity: Option<Fraction>,
    alpha_mode: Option<AlphaModeName>,
    alpha_cutoff: Option<Spanned<Fraction>>,
    map_wrap: Option<WrapName>,
    map_filter: Option<FilterName>,
    map_mipmaps: Option<bool>,
    map_scale: Option<Spanned<[f64; 2]>>,
    map_offset: Option<Spanned<[f64; 2]>>,
    map_rotation_deg: Option<Spanned<f64>>,
    map_color_space: Option<ColorSpaceName>,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "kebab-case")]
enum AlphaModeName {
    Opaque,
    Mask,
    Blend,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "kebab-case")]
enum ColorSpaceName {
    Srgb,
    Linear,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "kebab-case")]
enum WrapName {
    Repeat,
    MirroredRepeat,
    Clamp,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "kebab-case")]
enum FilterName {
    Linear,
    Nearest,
}

impl FileReader<'_> {
    /// The material `name` of `f`; its maps are read and appended to `textures` (a file named
    /// twice is read once). A map that cannot be read is a warning naming the file and the
    /// material, and its factor is used alone; one outside the root is an error.
    pub(super) fn material(
        &self,
        name: &str,
        f: &MaterialFile,
        textures: &mut Vec<TextureMap>,
    ) -> Result<Material, SceneError> {
        let d = Material::default();
        let sampler = self.sampler(f);
        let transform = self.uv_transform(f)?;
        // Colour maps are sRGB-encoded (the default); "linear" reads the bytes as values.
        let color = match f.map_color_space {
            None | Some(ColorSpaceName::Srgb) => ColorSpace::Srgb,
            Some(ColorSpaceName::Linear) => ColorSpace::Linear,
        };
        let mut map = |file: &Option<Spanned<String>>,
                       color: ColorSpace|
         -> Result<Option<usize>, SceneError> {
            let Some(file) = file else { return Ok(None) };
            let full = self
                .path
                .parent()
                .unwrap_or(Path::new(""))
                .join(file.get_ref());
            if let Some(root) = self.root {
                if let Err(outside) = crate::files::confine(root, &full) {
                    return self.err(file.span(), outside.to_string());
                }
            }
            let source = full.display().to_string();
            if let Some(i) = textures.iter().position(|t| {
                t.source == source
                    && t.sampler == sampler
                    && t.transform == transform
                    && t.image.color == color
            }) {
                return Ok(Some(i));
            }
            let limits = crate::files::Limits::default();
            match crate::texture::read_file(&full, color, &limits, self.root) {
                Ok(image) => {
                    textures.push(TextureMap {
                        image: Arc::new(image),
                        sampler,
                        transform,
                        set: 0,
                        source,
                    });
                    Ok(Some(textures.len() - 1))
                }
                Err(e) => {
                    log::warn!("material `{name}`: {e}; the factor is used without the map");
                    Ok(None)
                }
            }
        };
        let maps = Maps {
            ka: map(&f.ka_map, color)?,
            kd: map(&f.kd_map, color)?,
            ks: map(&f.ks_map, color)?,
            ke: map(&f.ke_map, color)?,
            // A normal map holds directions, not colours: its bytes are values.
            normal: map(&f.normal_map, ColorSpace::Linear)?,
        };
        let normal_scale = match &f.normal_scale {
            None => d.normal_scale,
            Some(s) if s.get_ref().is_finite() => *s.get_ref(),
            Some(s) => return self.err(s.span(), "`normal_scale` must be a finite number"),
        };
        Ok(Material {
            ka: f.ka.map_or(d.ka, |v| dvec3(v.0)),
            kd: f.kd.map_or(d.kd, |v| dvec3(v.0)),
            ks: f.ks.map_or(d.ks, |v| dvec3(v.0)),
            n: f.n.map_or(d.n, |v| v.0),
            ke: f.ke.map_or(d.ke, |v| dvec3(v.0)),
            maps,
            double_sided: f.double_sided.unwrap_or(d.double_sided),
            opacity: f.opacity.map_or(d.opacity, |v| v.0),
            normal_scale,
            alpha_mode: match (f.alpha_mode, &f.alpha_cutoff) {
                (None | Some(AlphaModeName::Opaque), None) => AlphaMode::Opaque,
                (Some(AlphaModeName::Blend), None) => AlphaMode::Blend,
                (None | Some(AlphaModeName::Opaque | AlphaModeName::Blend), Some(c)) => {
                    return self.err(
                        c.span(),
                        "`alpha_cutoff` applies to `alpha_mode = \"mask\"` only",
                    )
                }
                (Some(AlphaModeName::Mask), c) => AlphaMode::Mask {
                    cutoff: c
                        .as_ref()
                        .map_or(AlphaMode::DEFAULT_CUTOFF, |c| c.get_ref().0),
                },
            },
        })
    }

    fn sampler(&self, f: &MaterialFile) -> Sampler {
        let wrap = match f.map_wrap {
            None | Some(WrapName::Repeat) => Wrap::Repeat,
            Some(WrapName::MirroredRepeat) => Wrap::MirroredRepeat,
            Some(WrapName::Clamp) => Wrap::ClampToEdge,
        };
        let filter = match f.map_filter {
            None | Some(FilterName::Linear) => Filter::Linear,
            Some(FilterName::Nearest) => Filter::Nearest,
        };
        Sampler {
            wrap_u: wrap,
            wrap_v: wrap,
            mag: filter,
            min: filter,
            mip: f.map_mipmaps.unwrap_or(true).then_some(filter),
        }
    }

    fn uv_transform(&self, f: &MaterialFile) -> Result<UvTransform, SceneError> {
        let pair = |v: &Option<Spanned<[f64; 2]>>, default: [f64; 2], key: &str| match v {
            None => Ok(glam::DVec2::from(default)),
            Some(s) if uv_ok(*s.get_ref()) => Ok(glam::DVec2::from(*s.get_ref())),
            Some(s) => self.err(s.span(), format!("`{key}` {UV_RULE}")),
        };
        let rotation = match &f.map_rotation_deg {
            None => 0.0,
            Some(r) if r.get_ref().is_finite() => r.get_ref().to_radians(),
            Some(r) => return self.err(r.span(), "`map_rotation_deg` must be finite"),
        };
        Ok(UvTransform {
            offset: pair(&f.map_offset, [0.0, 0.0], "map_offset")?,
            rotation,
            scale: pair(&f.map_scale, [1.0, 1.0], "map_scale")?,
        })
    }
}
