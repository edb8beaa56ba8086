//! Texture maps: `k_a`, `k_d` and `k_s` varying over a surface as `k(u, v)`.
//!
//! - [`TextureImage`]: decoded texels (8 bits per channel; 16-bit files are reduced to 8) in a
//!   [`ColorSpace`], with their mip chain built on the CPU, so that the GPU and the f64
//!   reference sample exactly the same levels.
//! - [`Sampler`]: wrap modes and filters, as glTF names them.
//! - [`UvTransform`]: `KHR_texture_transform`'s offset, rotation and scale.
//! - [`TextureMap`]: an image, its sampler, its transform and the texture-coordinate set it reads.
//! - [`sample`] and [`lod`]: the reference sampler in f64, filtering the way GPUs do (see
//!   [`sample`]).
//!
//! A material's map multiplies its factor: `k_d(u, v) = k_d · map(u, v).rgb`. Alpha is read but
//! ignored: shade draws opaque surfaces.

mod decode;
mod image;
mod sample;

use std::sync::Arc;

use glam::{DMat3, DVec2};

pub use self::image::{ColorSpace, Level, TextureImage};
pub use decode::{decode, read_file, TextureError};
pub use sample::{lod, sample, sample_level};

/// What happens to texture coordinates outside 0..1, per axis.
#[non_exhaustive]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Wrap {
    /// The texture tiles the plane (glTF's default).
    #[default]
    Repeat,
    /// Tiles alternate with their mirror image.
    MirroredRepeat,
    /// The edge texels extend outward.
    ClampToEdge,
}

impl Wrap {
    /// All wrap modes.
    pub const ALL: [Wrap; 3] = [Wrap::Repeat, Wrap::MirroredRepeat, Wrap::ClampToEdge];

    /// The texel index `i` of a row or column of `n` texels, wrapped into 0..n.
    #[must_use]
    pub fn texel(self, i: i64, n: u32) -> u32 {
        let n = i64::from(n.max(1));
        let wrapped = match self {
            Wrap::Repeat => i.rem_euclid(n),
            Wrap::MirroredRepeat => {
                let m = i.rem_euclid(2 * n);
                if m >= n {
                    2 * n - 1 - m
                } else {
                    m
                }
            }
            Wrap::ClampToEdge => i.clamp(0, n - 1),
        };
        wrapped as u32
    }

    /// The name glTF and scene files use.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Wrap::Repeat => "repeat",
            Wrap::MirroredRepeat => "mirrored-repeat",
            Wrap::ClampToEdge => "clamp",
        }
    }
}

/// A texture filter.
#[non_exhaustive]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Filter {
    /// The nearest texel (or level).
    Nearest,
    /// Bilinear between the four nearest texels (or linear between two levels).
    #[default]
    Linear,
}

/// How a map is sampled: wrap modes, and the filters for magnification, minification and between
/// mip levels (`None`: level 0 only, no mipmaps).
#[non_exhaustive]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Sampler {
    /// Along u.
    pub wrap_u: Wrap,
    /// Along v.
    pub wrap_v: Wrap,
    /// Where a texel covers more than a pixel.
    pub mag: Filter,
    /// Where a pixel covers more than a texel.
    pub min: Filter,
    /// Between mip levels; `None` samples level 0 only.
    pub mip: Option<Filter>,
}

crate::chain::chained!(const Sampler {
    /// Sets [`Sampler::wrap_u`].
    wrap_u: Wrap,
    /// Sets [`Sampler::wrap_v`].
    wrap_v: Wrap,
    /// Sets [`Sampler::mag`].
    mag: Filter,
    /// Sets [`Sampler::min`].
    min: Filter,
    /// Sets [`Sampler::mip`].
    mip: Option<Filter>,
});

impl Default for Sampler {
    /// Repeat, bilinear, trilinear across mip levels.
    fn default() -> Self {
        Self {
            wrap_u: Wrap::Repeat,
            wrap_v: Wrap::Repeat,
            mag: Filter::Linear,
            min: Filter::Linear,
            mip: Some(Filter::Linear),
        }
    }
}

/// `KHR_texture_transform`: texture coordinates are scaled, then rotated (radians,
/// counter-clockwise in uv as the extension defines it), then offset.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UvTransform {
    /// Added last.
    pub offset: DVec2,
    /// Radians.
    pub rotation: f64,
    /// Applied first.
    pub scale: DVec2,
}

impl Default for UvTransform {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl UvTransform {
    /// No change.
    pub const IDENTITY: UvTransform = UvTransform {
        offset: DVec2::ZERO,
        rotation: 0.0,
        scale: DVec2::ONE,
    };

    /// The 3×3 matrix `T · R · S` of the extension, acting on `(u, v, 1)`.
    #[must_use]
    pub fn matrix(&self) -> DMat3 {
        let (s, c) = self.rotation.sin_cos();
        let t = DMat3::from_cols(
            glam::DVec3::X,
            glam::DVec3::Y,
            glam::DVec3::new(self.offset.x, self.offset.y, 1.0),
        );
        let r = DMat3::from_cols(
            glam::DVec3::new(c, -s, 0.0),
            glam::DVec3::new(s, c, 0.0),
            glam::DVec3::Z,
        );
        let sc = DMat3::from_diagonal(glam::DVec3::new(self.scale.x, self.scale.y, 1.0));
        t * r * sc
    }

    /// `uv` transformed.
    #[must_use]
    pub fn apply(&self, uv: DVec2) -> DVec2 {
        let m = self.matrix();
        (m * uv.extend(1.0)).truncate()
    }

    /// Whether it changes nothing.
    #[must_use]
    pub fn is_identity(&self) -> bool {
        *self == Self::IDENTITY
    }
}

/// A texture as one material slot uses it.
#[derive(Debug, Clone, PartialEq)]
pub struct TextureMap {
    /// The texels (shared between the maps that use one file).
    pub image: Arc<TextureImage>,
    /// How it is sampled.
    pub sampler: Sampler,
    /// Applied to the texture coordinates before sampling.
    pub transform: UvTransform,
    /// Which texture-coordinate set of the mesh it reads (glTF `texCoord`; 0 for OBJ and
    /// built-in meshes).
    pub set: u32,
    /// Where it came from, for messages.
    pub source: String,
}

impl TextureMap {
    /// `image` sampled with the default sampler, no transform, set 0.
    #[must_use]
    pub fn new(image: Arc<TextureImage>, source: impl Into<String>) -> Self {
        Self {
            image,
            sampler: Sampler::default(),
            transform: UvTransform::IDENTITY,
            set: 0,
            source: source.into(),
        }
    }
}

#[cfg(test)]
mod tests;
