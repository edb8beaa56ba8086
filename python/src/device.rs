//! The process-wide headless device, created on first use and kept to the end of the process
//! (never torn down, as the CLI keeps its own: no driver teardown while its threads live), and
//! the renderers drawn on it, reused from call to call. Two threads that render at once each
//! take a renderer of their own: a renderer is taken out of the pool for a render and put back
//! after it.

use std::sync::{Mutex, MutexGuard, PoisonError};

use pyo3::PyErr;
use shade::gpu::{FloatTarget, ImageRenderer, Program};
use shade::{HeadlessGpu, RenderError, Renderer, RendererOptions, Scene};

use crate::GpuError;

/// The device, once made.
static GPU: Mutex<Option<&'static HeadlessGpu>> = Mutex::new(None);
/// Renderers not in use, with the device (its address: [`id`]) and options they were made for.
static POOL: Mutex<Vec<(usize, RendererOptions, ImageRenderer)>> = Mutex::new(Vec::new());

/// Which device `gpu` is: its address, which no other device takes while it lives (devices
/// are never freed).
fn id(gpu: &'static HeadlessGpu) -> usize {
    std::ptr::from_ref(gpu) as usize
}

/// Locks `m`, through a panic of an earlier holder (what it guards stays usable).
fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(PoisonError::into_inner)
}

/// The headless device, made on first use (`HeadlessGpu::new`).
pub(crate) fn gpu() -> Result<&'static HeadlessGpu, RenderError> {
    let mut slot = lock(&GPU);
    if let Some(gpu) = *slot {
        return Ok(gpu);
    }
    let gpu: &'static HeadlessGpu = Box::leak(Box::new(HeadlessGpu::new()?));
    *slot = Some(gpu);
    Ok(gpu)
}

/// The device, where one was made already.
pub(crate) fn existing() -> Option<&'static HeadlessGpu> {
    *lock(&GPU)
}

/// Whether this process has made its device (the fork guard of the Python package asks).
#[pyo3::pyfunction]
pub(crate) fn device_made() -> bool {
    existing().is_some()
}

/// A device error as an exception.
pub(crate) fn gpu_error(e: RenderError) -> PyErr {
    GpuError::new_err(e.to_string())
}

/// Runs `f` with a renderer of `options` on the device: one from the pool, else a new one.
/// After a lost device the next call makes a new device and new renderers.
fn with_renderer<T>(
    options: RendererOptions,
    f: impl FnOnce(&HeadlessGpu, &mut ImageRenderer) -> Result<T, RenderError>,
) -> Result<T, RenderError> {
    let gpu = gpu()?;
    let pooled = {
        let mut pool = lock(&POOL);
        let found = pool
            .iter()
            .position(|(d, o, _)| *d == id(gpu) && *o == options);
        found.map(|i| pool.swap_remove(i).2)
    };
    let mut images = match pooled {
        Some(images) => images,
        None => {
            let renderer = Renderer::with_program(&gpu.device, options, Program::Lit)?;
            ImageRenderer::new(&gpu.device, &gpu.queue, renderer)
        }
    };
    let result = f(gpu, &mut images);
    let lost = matches!(&result, Err(RenderError::DeviceLost { .. }));
    let mut slot = lock(&GPU);
    let current = slot.is_some_and(|g| id(g) == id(gpu));
    if lost && current {
        // The lost device and its renderers are left as they are, never torn down; the next
        // call makes a new device. (Another thread may have replaced it already: then only
        // this renderer, of the old device, is left.)
        *slot = None;
        let mut pool = lock(&POOL);
        let (stale, kept): (Vec<_>, Vec<_>) = std::mem::take(&mut *pool)
            .into_iter()
            .partition(|(d, _, _)| *d == id(gpu));
        *pool = kept;
        std::mem::forget(stale);
    }
    if current && !lost {
        lock(&POOL).push((id(gpu), options, images));
    } else {
        std::mem::forget(images);
    }
    result
}

/// `scene` as RGBA8, encoded as the scene says: what `shade render SCENE -o X.png` writes for a
/// scene file (`RendererOptions::for_encoding`, one sample, the specialised program).
pub(crate) fn render(scene: &Scene) -> Result<shade::image::RgbaImage, RenderError> {
    let options = RendererOptions::for_encoding(scene.image.encoding);
    with_renderer(options, |gpu, images| {
        images.render(&gpu.device, &gpu.queue, scene)
    })
}

/// `scene` in the device's best float target (`shade::gpu::render_image_f32`'s).
pub(crate) fn render_f32(scene: &Scene) -> Result<shade::image::Rgba32FImage, RenderError> {
    let options = FloatTarget::best(&gpu()?.device)?.options();
    with_renderer(options, |gpu, images| {
        images.render_f32(&gpu.device, &gpu.queue, scene)
    })
}
