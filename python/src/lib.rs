//! `shade_render._shade`: the Rust module of the `shade-render` wheel, a thin binding over the
//! `shade` library. It holds no rendering logic of its own: it turns Python values into a
//! [`shade::Scene`], calls the library (one process-wide headless device, reused renderers) and
//! hands back bytes and JSON, which the pure-Python package `shade_render` turns into numpy
//! arrays and dicts. Every function runs its Rust work under [`guarded`], so a Rust panic
//! becomes `shade_render.InternalError` instead of crossing the boundary, and releases the GIL
//! while the GPU works.
#![warn(missing_docs)]

mod device;
mod golden;
mod scene_input;

use std::panic::{catch_unwind, AssertUnwindSafe};

use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::types::{PyByteArray, PyBytes};

use scene_input::Source;

create_exception!(
    shade_render,
    ShadeError,
    PyException,
    "Base class of every error shade_render raises."
);
create_exception!(
    shade_render,
    SceneError,
    ShadeError,
    "A bad scene: the message names the file, line, column, key and allowed range, as the CLI \
     says it."
);
create_exception!(
    shade_render,
    GpuError,
    ShadeError,
    "No adapter, a device error, a GPU limit or a failed readback."
);
create_exception!(
    shade_render,
    GoldenError,
    ShadeError,
    "A golden check that failed or could not be made."
);
create_exception!(
    shade_render,
    MismatchError,
    GoldenError,
    "An image differs from its reference beyond the tolerance (figures and artefact paths in \
     the message)."
);
create_exception!(
    shade_render,
    MissingReferenceError,
    GoldenError,
    "There is no reference image yet; the message says how to create one."
);
create_exception!(
    shade_render,
    BlessRefusedError,
    GoldenError,
    "Blessing was asked for while CI is set."
);
create_exception!(
    shade_render,
    InternalError,
    ShadeError,
    "A Rust panic inside shade, caught at the boundary (a bug: please report it)."
);

/// Runs `f`, turning a Rust panic into [`InternalError`] (its message, and where it arose).
pub(crate) fn guarded<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(result) => result,
        Err(payload) => {
            let message = payload
                .downcast_ref::<&str>()
                .map(|s| (*s).to_owned())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "a panic with no message".to_owned());
            Err(InternalError::new_err(format!(
                "a Rust panic inside shade: {message}"
            )))
        }
    }
}

/// The variables a headless process should set before any GPU driver loads (each it has not
/// set itself), as `(name, value)` pairs: `shade::gpu::headless_environment`.
#[pyfunction]
fn headless_environment() -> Vec<(String, String)> {
    shade::gpu::headless_environment()
        .into_iter()
        .map(|(name, value)| (name.to_owned(), value.to_string_lossy().into_owned()))
        .collect()
}

/// Reads the scene (with the options applied) and draws it with `draw`, the GIL released and
/// both under [`guarded`].
fn drawn<T: Send>(
    py: Python<'_>,
    (kind, source): (&str, &Bound<'_, PyAny>),
    (width, height, mode): (Option<u32>, Option<u32>, Option<&str>),
    draw: impl FnOnce(&shade::Scene) -> Result<T, shade::RenderError> + Send,
) -> PyResult<T> {
    let source = guarded(|| Source::new(kind, source))?;
    py.detach(|| {
        guarded(|| {
            let scene = source.scene(width, height, mode)?;
            draw(&scene).map_err(|e| source.error(e))
        })
    })
}

/// Renders a scene to RGBA8, encoded as the scene says: `(bytearray, height, width)`.
/// `kind` is `path`, `toml` or `table` (a dict); `mode` a shading mode name.
#[pyfunction]
#[pyo3(signature = (kind, source, width=None, height=None, mode=None))]
fn render(
    py: Python<'_>,
    kind: &str,
    source: &Bound<'_, PyAny>,
    width: Option<u32>,
    height: Option<u32>,
    mode: Option<&str>,
) -> PyResult<(Py<PyByteArray>, u32, u32)> {
    let image = drawn(py, (kind, source), (width, height, mode), device::render)?;
    let (w, h) = image.dimensions();
    Ok((PyByteArray::new(py, image.as_raw()).unbind(), h, w))
}

/// Renders a scene into a float target: the linear values after its tone map, as native
/// float32 bytes, `(bytearray, height, width)`.
#[pyfunction]
#[pyo3(signature = (kind, source, width=None, height=None, mode=None))]
fn render_f32(
    py: Python<'_>,
    kind: &str,
    source: &Bound<'_, PyAny>,
    width: Option<u32>,
    height: Option<u32>,
    mode: Option<&str>,
) -> PyResult<(Py<PyByteArray>, u32, u32)> {
    let image = drawn(
        py,
        (kind, source),
        (width, height, mode),
        device::render_f32,
    )?;
    let (w, h) = image.dimensions();
    // The f32 values' native bytes, copied once, into the bytearray.
    let bytes: &[u8] = bytemuck::cast_slice(image.as_raw());
    Ok((PyByteArray::new(py, bytes).unbind(), h, w))
}

/// The adapter shade renders on, in one line (creating the device if need be).
#[pyfunction]
fn adapter(py: Python<'_>) -> PyResult<String> {
    py.detach(|| guarded(|| Ok(device::gpu().map_err(device::gpu_error)?.describe())))
}

/// The wgpu backend shade renders on, in lower case (`vulkan`, `gl`, ...).
#[pyfunction]
fn backend(py: Python<'_>) -> PyResult<&'static str> {
    py.detach(|| guarded(|| Ok(device::gpu().map_err(device::gpu_error)?.backend())))
}

/// Encodes RGBA8 pixels (`width` × `height`) as PNG, as `shade render` writes it.
#[pyfunction]
fn encode_png(py: Python<'_>, pixels: &[u8], width: u32, height: u32) -> PyResult<Py<PyBytes>> {
    let png = py.detach(|| {
        guarded(|| {
            let image = golden::image_of(pixels, width, height)?;
            shade::output::encode_png(&image).map_err(|e| ShadeError::new_err(e.to_string()))
        })
    })?;
    Ok(PyBytes::new(py, &png).unbind())
}

/// Internal, for the test that shows a Rust panic becomes `InternalError`: panics inside the
/// boundary's guard. Not an interface.
#[pyfunction]
fn _test_panic() -> PyResult<()> {
    guarded(|| panic!("the test hook _test_panic was called"))
}

/// The module `shade_render._shade`.
#[pymodule]
fn _shade(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("ShadeError", py.get_type::<ShadeError>())?;
    m.add("SceneError", py.get_type::<SceneError>())?;
    m.add("GpuError", py.get_type::<GpuError>())?;
    m.add("GoldenError", py.get_type::<GoldenError>())?;
    m.add("MismatchError", py.get_type::<MismatchError>())?;
    m.add(
        "MissingReferenceError",
        py.get_type::<MissingReferenceError>(),
    )?;
    m.add("BlessRefusedError", py.get_type::<BlessRefusedError>())?;
    m.add("InternalError", py.get_type::<InternalError>())?;
    m.add("MAX_IMAGE_SIDE", shade::scene::MAX_IMAGE_SIDE)?;
    m.add_function(wrap_pyfunction!(device::device_made, m)?)?;
    m.add_function(wrap_pyfunction!(headless_environment, m)?)?;
    m.add_function(wrap_pyfunction!(render, m)?)?;
    m.add_function(wrap_pyfunction!(render_f32, m)?)?;
    m.add_function(wrap_pyfunction!(adapter, m)?)?;
    m.add_function(wrap_pyfunction!(backend, m)?)?;
    m.add_function(wrap_pyfunction!(encode_png, m)?)?;
    m.add_function(wrap_pyfunction!(_test_panic, m)?)?;
    golden::add(m)?;
    Ok(())
}
