//! Term images on the GPU: any single term of the equation rendered with the rest left out by
//! the specialiser (`shade render --terms`, `shade verify`).
//!
//! CONTRACT (the stub the parallel work builds on; the implementation replaces the body): each
//! image is linear and unclamped (no tone map), read back from a float target, the same size as
//! the scene's image; [`Term::Composite`] is the scene's own render, tone mapped, in the same
//! linear float form (before encoding).

use crate::lighting::Term;
use crate::scene::Scene;

use super::error::RenderError;

/// Renders each of `terms` of `scene` on the caller's device, in order.
///
/// # Errors
/// As [`render_image_f32`](super::render_image_f32), and [`RenderError::Scene`]-like errors for
/// a term that names a light the scene does not have.
pub fn render_terms(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    scene: &Scene,
    terms: &[Term],
) -> Result<Vec<image::Rgba32FImage>, RenderError> {
    let _ = (device, queue, scene, terms);
    unimplemented!("stub: GPU term images are being written")
}
