//! The headless path: render into an offscreen target and read it back as an image.

use super::{FloatTarget, ImageRenderer, RenderError, Renderer, RendererOptions};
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
/// # Errors
/// Any [`RenderError`]: a mesh that cannot be loaded, an image over the device limits, a GPU
/// validation error or a failed readback.
pub fn render_image(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    scene: &Scene,
) -> Result<image::RgbaImage, RenderError> {
    render_image_with(
        device,
        queue,
        scene,
        RendererOptions::for_encoding(scene.image.encoding),
    )
}

/// Renders `scene` at its image size as [`render_image`] does, into a target of
/// `options.color_format` with `options.sample_count` samples per pixel (1 or 4; a
/// multisampled colour and depth target resolved into a single-sample one), read back as RGBA8.
///
/// The image holds what the target stores, converted by
/// [`texels_to_rgba8`](super::texels_to_rgba8): for the 8-bit formats the format decides the
/// encoding (`*Srgb` formats are sRGB-encoded by the GPU, `Rgba8Unorm`/`Bgra8Unorm` hold linear
/// values) and BGRA comes back as RGBA; `Rgba16Float` holds linear values, encoded here as the
/// scene's `image.encoding` says. [`render_image`] is this with the format
/// [`format_for`](super::format_for)`(scene.image.encoding)` and one sample.
///
/// ```no_run
/// let gpu = shade::HeadlessGpu::new()?;
/// let options = shade::RendererOptions {
///     color_format: wgpu::TextureFormat::Bgra8UnormSrgb,
///     sample_count: 4,
/// };
/// let image = shade::gpu::render_image_with(&gpu.device, &gpu.queue, &shade::Scene::demo(), options)?;
/// # Ok::<(), shade::RenderError>(())
/// ```
///
/// # Errors
/// As [`render_image`]; [`RenderError::Readback`] for a format other than
/// [`READBACK_FORMATS`](super::READBACK_FORMATS).
pub fn render_image_with(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    scene: &Scene,
    options: RendererOptions,
) -> Result<image::RgbaImage, RenderError> {
    let renderer = Renderer::new(device, options);
    render_with(device, queue, scene, renderer, false)
}

/// Renders `scene`'s meshes with the caller's WGSL function
/// `fn user_shade(s: Surface) -> vec3<f32>` per pixel (see `shaders/custom.wgsl`), with the scene's
/// camera, lights and materials: a golden test of a user's own shader without wgpu boilerplate.
///
/// ```no_run
/// let gpu = shade::HeadlessGpu::new()?;
/// let normals = "fn user_shade(s: Surface) -> vec3<f32> { return s.normal * 0.5 + 0.5; }";
/// let image = shade::gpu::render_custom_image(&gpu.device, &gpu.queue, &shade::Scene::demo(), normals)?;
/// # Ok::<(), shade::RenderError>(())
/// ```
///
/// # Errors
/// [`RenderError::Shader`] if the WGSL does not validate; otherwise as [`render_image`].
pub fn render_custom_image(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    scene: &Scene,
    user_wgsl: &str,
) -> Result<image::RgbaImage, RenderError> {
    let renderer = Renderer::with_custom_shader(
        device,
        RendererOptions::for_encoding(scene.image.encoding),
        user_wgsl,
    )?;
    render_with(device, queue, scene, renderer, false)
}

/// Fills a `width`×`height` image with the caller's `user_shade` function, once per pixel
/// (`Surface::uv` runs from (0,0) at the top left to (1,1)); `scene` supplies lights, material and
/// encoding, and may be `Scene::default()`.
///
/// ```no_run
/// let gpu = shade::HeadlessGpu::new()?;
/// let gradient = "fn user_shade(s: Surface) -> vec3<f32> { return vec3<f32>(s.uv, 0.0); }";
/// let mut scene = shade::Scene::default();
/// (scene.image.width, scene.image.height) = (64, 32);
/// let image = shade::gpu::render_fullscreen_image(&gpu.device, &gpu.queue, &scene, gradient)?;
/// # Ok::<(), shade::RenderError>(())
/// ```
///
/// # Errors
/// As [`render_custom_image`].
pub fn render_fullscreen_image(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    scene: &Scene,
    user_wgsl: &str,
) -> Result<image::RgbaImage, RenderError> {
    let renderer = Renderer::with_custom_shader(
        device,
        RendererOptions::for_encoding(scene.image.encoding),
        user_wgsl,
    )?;
    render_with(device, queue, scene, renderer, true)
}

/// Renders `scene` with a renderer the caller configured (e.g. `.general_shader(true)`), at the
/// scene's image size, into an RGBA8 image.
///
/// # Errors
/// As [`render_image_with`].
pub fn render_with_renderer(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    scene: &Scene,
    renderer: Renderer,
) -> Result<image::RgbaImage, RenderError> {
    render_with(device, queue, scene, renderer, false)
}

/// Renders `scene` into a float target and returns the linear values as computed, after the
/// scene's tone map (`tone_map = "none"` keeps values above 1: HDR). For tests that must see NaN
/// or infinity (an 8-bit target turns them into 0 or 255) and for float image output. The target
/// is [`FloatTarget::best`] for the device: f32 exactly on Vulkan and on GL (see [`FloatTarget`]).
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
    render_image_f32_with(device, queue, scene, FloatTarget::best(device)?)
}

/// [`render_image_f32`] into the float target the caller chose (one the device renders into:
/// [`FloatTarget::supported`]).
///
/// # Errors
/// As [`render_image`].
pub fn render_image_f32_with(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    scene: &Scene,
    target: FloatTarget,
) -> Result<image::Rgba32FImage, RenderError> {
    let renderer = Renderer::new(
        device,
        RendererOptions {
            color_format: target.format(),
            sample_count: 1,
        },
    );
    let (w, h) = (scene.image.width, scene.image.height);
    let (bytes, _) = render_raw(device, queue, scene, renderer, false)?;
    image::Rgba32FImage::from_raw(w, h, target.decode(&bytes)).ok_or_else(|| {
        RenderError::Readback {
            message: "readback size does not match the image".into(),
        }
    })
}

fn render_with(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    scene: &Scene,
    renderer: Renderer,
    fullscreen: bool,
) -> Result<image::RgbaImage, RenderError> {
    ImageRenderer::new(device, queue, renderer)
        .fullscreen(fullscreen)
        .render(device, queue, scene)
}

/// Renders and reads back the texels as the target stores them, with the target's format.
fn render_raw(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    scene: &Scene,
    renderer: Renderer,
    fullscreen: bool,
) -> Result<(Vec<u8>, wgpu::TextureFormat), RenderError> {
    ImageRenderer::new(device, queue, renderer)
        .fullscreen(fullscreen)
        .render_texels(device, queue, scene)
}
