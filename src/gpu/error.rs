//! Errors of the GPU side: device creation, rendering, readback and image output.

use std::path::PathBuf;

/// What can go wrong creating a device, rendering or writing an image.
#[non_exhaustive]
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// No adapter was found.
    #[error(
        "no GPU adapter found (backends tried: {backends}). On Debian/Ubuntu install the software \
         Vulkan driver: `apt-get install mesa-vulkan-drivers`; or try `WGPU_BACKEND=gl` with Mesa's EGL"
    )]
    NoAdapter {
        /// The backends that were asked.
        backends: String,
    },
    /// `WGPU_BACKEND` names a backend wgpu does not know.
    #[error(
        "WGPU_BACKEND=`{value}`: `{name}` is not a backend; use vulkan, gl, metal or dx12 \
         (comma-separated), or leave it unset or empty for Vulkan, then GL"
    )]
    UnknownBackend {
        /// The variable's value.
        value: String,
        /// The name in it that is not a backend.
        name: String,
    },
    /// The adapter is not the one `SHADE_EXPECT_ADAPTER` asks for.
    #[error("adapter `{found}` does not match SHADE_EXPECT_ADAPTER=`{expected}`")]
    UnexpectedAdapter {
        /// What the variable asks for (a case-insensitive substring of the name).
        expected: String,
        /// The adapter's name and backend.
        found: String,
    },
    /// The device could not be created.
    #[error("cannot create a device on `{adapter}`: {source}")]
    RequestDevice {
        /// The adapter's name.
        adapter: String,
        /// The underlying error.
        source: wgpu::RequestDeviceError,
    },
    /// wgpu reported a validation or out-of-memory error.
    #[error("GPU error while {during}: {message}")]
    Gpu {
        /// What was being done.
        during: &'static str,
        /// The error text.
        message: String,
    },
    /// A WGSL shader does not validate.
    #[error("{name} does not validate:\n{message}")]
    Shader {
        /// Which shader.
        name: String,
        /// naga's message, with the source location.
        message: String,
    },
    /// Reading the rendered image back failed.
    #[error("reading the image back from the GPU failed: {message}")]
    Readback {
        /// What went wrong.
        message: String,
    },
    /// The caller's device lacks limits shade needs ([`required_limits`](super::required_limits)).
    #[error(
        "the device is too weak for shade: {lacking} (request `shade::gpu::required_limits()` \
         when creating it, or use `shade::HeadlessGpu`)"
    )]
    DeviceLimits {
        /// Each limit lacking, with what shade needs and what the device has.
        lacking: String,
    },
    /// An image is larger than the device allows.
    #[error("{field} = {value} exceeds the device limit {limit}")]
    TooLarge {
        /// The setting that is too large.
        field: &'static str,
        /// Its value.
        value: u64,
        /// The limit.
        limit: u64,
    },
    /// The scene breaks a rule of [`Scene::validate`](crate::Scene::validate): the key, its
    /// value and the allowed range.
    #[error(transparent)]
    Scene(#[from] crate::SceneError),
    /// A prepared scene was drawn into a target of another size than its uniforms were written
    /// for: call [`Renderer::update`](super::Renderer::update) with the target's size first.
    #[error("the scene was prepared for {}x{} but the target is {}x{}: update it with the target's size", prepared.0, prepared.1, target.0, target.1)]
    WrongSize {
        /// The size the prepared scene was written for.
        prepared: (u32, u32),
        /// The target's size.
        target: (u32, u32),
    },
    /// The scene is over its budget ([`Scene::limits`](crate::Scene::limits)): the triangles
    /// drawn or vertices built over all objects, or the bytes of its shadow maps, checked before
    /// anything is built.
    #[error("the scene is over its budget: {message}")]
    OverBudget {
        /// The budget, what the scene asks for, and the largest objects.
        message: String,
    },
    /// The device was lost (a driver reset, out of memory, or `Device::destroy`): nothing more
    /// can be drawn on it. Make a new device (and renderer) and go on.
    #[error("the GPU device was lost while {during}: {message}")]
    DeviceLost {
        /// What was being done.
        during: &'static str,
        /// What the driver said.
        message: String,
    },
    /// A mesh could not be built or read.
    #[error("mesh {source_name}: {message}")]
    Mesh {
        /// The mesh's name or path.
        source_name: String,
        /// What is wrong.
        message: String,
    },
    /// Writing the output image failed; any existing file at `path` is left as it was.
    #[error("cannot write {}: {message}", path.display())]
    Write {
        /// The output file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
}

impl From<crate::output::WriteError> for RenderError {
    fn from(e: crate::output::WriteError) -> Self {
        RenderError::Write {
            path: e.path,
            message: e.message,
        }
    }
}
