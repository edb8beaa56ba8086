//! The headless conveniences: one call from a scene to an image, through [`ImageRenderer`].

use super::attachments::RendererOptions;
use super::error::RenderError;
use super::float_target::FloatTarget;
use super::image_renderer::ImageRenderer;
use super::renderer::Renderer;
use super::variants::Program;
use crate::scene::Scene;

/// Renders `scene` at its image size into an RGBA8 image, encoded as the scene asks.
///
/// ```no_run
/// let gpu = shade::HeadlessGpu::new()?;
/// let image = shade::render_image(&gpu.device, &gpu.queue, &shade::Scene::demo())?;
/// assert_eq!(image.width(), 640);
/// # Ok::<(), shade::RenderError>(())
/// ```
///
/// Other targets (formats, MSAA), programs and warm frames: [`ImageRenderer`].
///
/// # Errors
/// Any [`RenderError`]: a scene value out of range, a mesh that cannot be loaded, an image over
/// the device limits, a GPU validation error or a failed readback.
pub fn render_image(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    scene: &Scene,
) -> Result<image::RgbaImage, RenderError> {
    let options = RendererOptions::for_encoding(scene.image.encoding);
    let renderer = Renderer::with_program(device, options, Program::Lit)?;
    ImageRenderer::new(device, queue, renderer).render(device, queue, scene)
}

/// Renders `scene`'s meshes with the caller's WGSL function
/// `fn user_shade(s: Surface) -> vec3<f32>` per pixel ([`Program::Custom`], `docs/wgsl.md`), with
/// the scene's camera, lights and materials: a golden test of a user's own shader without wgpu
/// boilerplate. For the function over the whole image, see [`ImageRenderer::draw_fullscreen`].
///
/// ```no_run
/// let gpu = shade::HeadlessGpu::new()?;
/// let normals = "fn user_shade(s: Surface) -> vec3<f32> { return s.normal * 0.5 + 0.5; }";
/// let image = shade::gpu::render_custom_image(&gpu.device, &gpu.queue, &shade::Scene::demo(), normals)?;
/// # Ok::<(), shade::RenderError>(())
/// ```
///
/// # Errors
/// [`RenderError::Shader`] if the WGSL does not validate (naming the user's own lines);
/// otherwise as [`render_image`].
pub fn render_custom_image(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    scene: &Scene,
    user_wgsl: &str,
) -> Result<image::RgbaImage, RenderError> {
    let renderer = Renderer::with_program(
        device,
        RendererOptions::for_encoding(scene.image.encoding),
        Program::Custom(user_wgsl.to_owned()),
    )?;
    ImageRenderer::new(device, queue, renderer).render(device, queue, scene)
}

/// Renders `scene` into a float target and returns the linear values as computed, after the
/// scene's tone map (`tone_map = "none"` keeps values above 1: HDR). For tests that must see NaN
/// or infinity (an 8-bit target turns them into 0 or 255) and for float image output. The target
/// is [`FloatTarget::best`] for the device: f32 exactly on Vulkan and on GL (see [`FloatTarget`];
/// another one: [`ImageRenderer::render_f32`] with a renderer of its format).
///
/// ```no_run
/// let gpu = shade::HeadlessGpu::new()?;
/// let mut scene = shade::Scene::demo();
/// scene.image.tone_map = shade::scene::ToneMap::None;
/// let hdr = shade::gpu::render_image_f32(&gpu.device, &gpu.queue, &scene)?;
/// assert!(hdr.pixels().all(|p| p.0.iter().all(|c| c.is_finite())));
/// # Ok::<(), shade::RenderError>(())
/// ```
///
/// # Errors
/// As [`render_image`].
pub fn render_image_f32(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    scene: &Scene,
) -> Result<image::Rgba32FImage, RenderError> {
    let renderer =
        Renderer::with_program(device, FloatTarget::best(device)?.options(), Program::Lit)?;
    ImageRenderer::new(device, queue, renderer).render_f32(device, queue, scene)
}
