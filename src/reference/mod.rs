//! The f64 reference renderer: any scene shade renders, by casting rays through pixel centres
//! against the same triangles the GPU draws, with a derived per-pixel bound on how far the GPU's
//! f32 image may lie from it (`docs/verify.md`). `shade verify` compares GPU renders with it.
//!
//! CONTRACT (the stub the parallel work builds on; the implementation replaces the bodies):
//! - [`render`] gives the composite (what `shade render` writes, encoded, in 8-bit levels
//!   0..=255 as f64 before rounding) and each requested term's image (linear, unclamped, as
//!   the GPU's float term render gives it), each with a per-pixel bound in the same units.
//! - Per pixel, what the ray hit ([`Hit`]) and how the pixel is compared ([`Coverage`]).

use glam::DVec4;

use crate::lighting::Term;

mod bound;
mod context;
mod coverage;
mod geometry;
mod maps;
mod normal_map;
mod pixel;
mod raster;
mod shading;

pub use bound::{encode_level, encoder_tolerance, QUANTISATION, SNAP_PX};
pub use pixel::render;

/// What the ray through a pixel's centre hit first (after depth test, culling and alpha mask).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    /// The object's index in `Scene::objects`.
    pub object: u32,
    /// The polygon's index in the object's mesh.
    pub polygon: u32,
    /// The triangle's index in the object's mesh (in `Mesh::triangles` order).
    pub triangle: u32,
    /// Distance along the ray from the eye, in world units.
    pub depth: f64,
    /// Whether the front face (counter-clockwise seen from the eye) was hit.
    pub front: bool,
}

/// How a pixel is compared.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Coverage {
    /// The pixel's footprint (the pixel and its 8 neighbours' centres) shows one surface with
    /// continuous shading: compared by value.
    #[default]
    Interior,
    /// A silhouette, a depth discontinuity or a shading discontinuity (a flat polygon's edge)
    /// lies in the footprint, but farther than the rasteriser's snapping from the centre: the
    /// surface is known, and the value bound is built from one-sided differences.
    Footprint,
    /// The centre lies within the rasteriser's snapping (1/256 px, and f32 rounding) of such an
    /// edge: the pixel passes when it matches any one of [`Plane::alternatives`].
    Edge,
}

/// One image of the reference: values and their bounds per pixel, row-major from the top left.
#[derive(Debug, Clone, Default)]
pub struct Plane {
    /// The value of each pixel (RGBA).
    pub value: Vec<DVec4>,
    /// How far the GPU may lie from `value` per channel (≥ 0).
    pub bound: Vec<DVec4>,
    /// For an [`Coverage::Edge`] pixel, the value and bound of each other surface that may own
    /// it; empty elsewhere.
    pub alternatives: Vec<Vec<(DVec4, DVec4)>>,
}

/// The reference of one scene.
#[non_exhaustive]
#[derive(Debug, Clone)]
pub struct Reference {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Per pixel: what was hit (`None`: the background).
    pub hits: Vec<Option<Hit>>,
    /// Per pixel: how it is compared.
    pub coverage: Vec<Coverage>,
    /// The composite in 8-bit levels (0..=255, f64, before rounding), as `shade render`
    /// encodes it; the bound includes the half level of quantisation.
    pub composite: Plane,
    /// The requested terms, linear and unclamped, in the order asked.
    pub terms: Vec<(Term, Plane)>,
    /// Per pixel: bit `i` set where light `i` (the first 64) is visible from the surface point
    /// the mode evaluates (exact shadow rays; 1 for lights without shadows), for judging
    /// shadow-mapped lights by the fraction of wrongly shadowed pixels. 0 on the background.
    pub visible: Vec<u64>,
    /// Per pixel: bit `i` set where light `i`'s exact shadow ray (the first 64 lights with
    /// shadows) first meets the same object's facets next to the evaluated point: the mesh
    /// shadowing itself at the scale of its facets (the shadow terminator of a smooth-shaded
    /// mesh, a non-planar polygon's centroid). Exact rays and the shadow map's normal offset
    /// read visibility there differently by design; verify leaves these pixels out of the
    /// shadow rule's count (`docs/verify.md`).
    pub terminator: Vec<u64>,
}

/// Why a scene has no reference.
#[non_exhaustive]
#[derive(Debug, thiserror::Error)]
pub enum ReferenceError {
    /// The scene draws with a user's `user_shade` function: the reference knows only the
    /// illumination model. Stored references (`shade check`) are the tool for it.
    #[error(
        "the scene is drawn with a custom `user_shade` shader, which the reference cannot \
         evaluate: compare it with a stored reference (`shade check`) instead"
    )]
    CustomShader,
    /// A mesh could not be loaded (the message names the file).
    #[error("{0}")]
    Mesh(String),
    /// A term names a light the scene does not have.
    #[error("{term} names light {light}, but the scene has {count} light(s)")]
    NoSuchLight {
        /// The term.
        term: Term,
        /// The light's number, from 1.
        light: usize,
        /// How many lights the scene has.
        count: usize,
    },
}
