//! A headless device for the CLI and tests. Library types never create one: they borrow the
//! caller's.

use super::error::RenderError;

/// A device and queue created by shade itself, with the adapter they run on.
pub struct HeadlessGpu {
    /// The adapter.
    pub adapter: wgpu::Adapter,
    /// The device.
    pub device: wgpu::Device,
    /// The queue.
    pub queue: wgpu::Queue,
}

impl std::fmt::Debug for HeadlessGpu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("HeadlessGpu")
            .field("adapter", &self.adapter.get_info())
            .finish_non_exhaustive()
    }
}

impl HeadlessGpu {
    /// Creates a device without a window: Vulkan first (lavapipe where there is no GPU), then GL
    /// (llvmpipe through EGL). `WGPU_BACKEND` (e.g. `gl`, `vulkan`) restricts the choice and
    /// `WGPU_ADAPTER_NAME` picks an adapter by name. When `SHADE_EXPECT_ADAPTER` is set, the
    /// adapter's name must contain it (case-insensitive), so CI cannot silently test on another.
    ///
    /// # Errors
    /// [`RenderError::NoAdapter`] (with a hint to install `mesa-vulkan-drivers`),
    /// [`RenderError::UnknownBackend`] (a `WGPU_BACKEND` name wgpu does not know),
    /// [`RenderError::UnexpectedAdapter`] or [`RenderError::RequestDevice`].
    pub fn new() -> Result<Self, RenderError> {
        Self::with_features(wgpu::Features::empty())
    }

    /// [`HeadlessGpu::new`] with `TIMESTAMP_QUERY` requested when the adapter offers it, so an
    /// [`ImageRenderer`](super::ImageRenderer) times each pass on the GPU (benchmarks, reports).
    /// [`HeadlessGpu::has_timestamps`] says whether it was granted.
    ///
    /// # Errors
    /// As [`HeadlessGpu::new`].
    pub fn with_timestamps() -> Result<Self, RenderError> {
        Self::with_features(wgpu::Features::TIMESTAMP_QUERY)
    }

    /// Whether the device has timestamp queries.
    #[must_use]
    pub fn has_timestamps(&self) -> bool {
        self.device
            .features()
            .contains(wgpu::Features::TIMESTAMP_QUERY)
    }

    /// A device with those of `wanted` the adapter has.
    fn with_features(wanted: wgpu::Features) -> Result<Self, RenderError> {
        #[cfg(test)]
        super::environment::set_shader_cache_for_unit_tests();
        let backends = backends_from_env()?;
        let adapter =
            pollster::block_on(pick_adapter(backends)).ok_or_else(|| RenderError::NoAdapter {
                backends: format!("{backends:?}"),
            })?;
        let info = adapter.get_info();
        log::info!(
            "adapter: {} ({:?}, driver {} {})",
            info.name,
            info.backend,
            info.driver,
            info.driver_info
        );
        super::environment::warn_if_shared(&info);
        if let Ok(expected) = std::env::var("SHADE_EXPECT_ADAPTER") {
            if !expected.is_empty() && !info.name.to_lowercase().contains(&expected.to_lowercase())
            {
                return Err(RenderError::UnexpectedAdapter {
                    expected,
                    found: format!("{} ({:?})", info.name, info.backend),
                });
            }
        }
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("shade headless device"),
            // Blending into 32-bit float targets (blended materials in float renders) and
            // pipeline caches (`PipelineStore`) wherever the adapter has them.
            required_features: (wanted
                | wgpu::Features::FLOAT32_BLENDABLE
                | wgpu::Features::PIPELINE_CACHE)
                & adapter.features(),
            required_limits: adapter.limits(),
            ..Default::default()
        }))
        .map_err(|source| RenderError::RequestDevice {
            adapter: info.name.clone(),
            source,
        })?;
        // Lost devices and errors outside shade's error scopes are reported, not panics: the
        // render paths capture their own errors and return them as `RenderError::Gpu`.
        device.set_device_lost_callback(|reason, message| {
            log::error!(
                "GPU device lost ({reason:?}): {message}; create a new HeadlessGpu (and check \
                 the driver: `shade info`)"
            );
        });
        device.on_uncaptured_error(std::sync::Arc::new(|e: wgpu::Error| {
            log::error!("GPU error outside a render: {e}");
        }));
        Ok(Self {
            adapter,
            device,
            queue,
        })
    }

    /// The wgpu backend in lower case (`vulkan`, `gl`, `metal`, `dx12`): the tag of per-backend
    /// golden references (`NAME@gl.png`, [`Checker::backend`](crate::golden::Checker::backend)).
    #[must_use]
    pub fn backend(&self) -> &'static str {
        self.adapter.get_info().backend.to_str()
    }

    /// One line naming the adapter, backend and driver.
    #[must_use]
    pub fn describe(&self) -> String {
        let i = self.adapter.get_info();
        format!(
            "{} ({:?}, {:?}, driver: {} {})",
            i.name, i.backend, i.device_type, i.driver, i.driver_info
        )
    }
}

/// Whether `device` is lost (destroyed, or reset by the driver): on a lost device wgpu creates
/// buffers without complaint but every one is invalid, so a 4-byte write to a new buffer, which
/// cannot fail on a working device, fails. Cheap enough for the error paths, where it tells a
/// lost device from an ordinary error.
pub(crate) fn device_is_lost(device: &wgpu::Device, queue: &wgpu::Queue) -> bool {
    let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let probe = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("shade device probe"),
        size: 4,
        usage: wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    queue.write_buffer(&probe, 0, &[0; 4]);
    pollster::block_on(scope.pop()).is_some()
}

/// `error` as [`RenderError::DeviceLost`] when `device` turns out to be lost, else unchanged.
pub(crate) fn lost_or(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    during: &'static str,
    error: RenderError,
) -> RenderError {
    match error {
        RenderError::DeviceLost { .. } => error,
        RenderError::Gpu { .. } | RenderError::Readback { .. } if device_is_lost(device, queue) => {
            RenderError::DeviceLost {
                during,
                message: error.to_string(),
            }
        }
        other => other,
    }
}

/// `WGPU_BACKEND` as backends. Unset or naming none (empty, as a CI matrix leaves it, or only
/// commas) means Vulkan, then GL;
/// otherwise every comma-separated name must be one wgpu reads (`vulkan`/`vk`, `gl`/`gles`/
/// `opengl`, `metal`/`mtl`, `dx12`/`d3d12`), or the error names it.
fn backends_from_env() -> Result<wgpu::Backends, RenderError> {
    let default = wgpu::Backends::VULKAN | wgpu::Backends::GL;
    match std::env::var("WGPU_BACKEND") {
        Ok(value) => parse_backends(&value).map(|b| if b.is_empty() { default } else { b }),
        Err(_) => Ok(default),
    }
}

/// [`backends_from_env`] of a non-empty value.
fn parse_backends(value: &str) -> Result<wgpu::Backends, RenderError> {
    let mut backends = wgpu::Backends::empty();
    for name in value.split(',').map(str::trim).filter(|n| !n.is_empty()) {
        backends |= match name.to_lowercase().as_str() {
            "vulkan" | "vk" => wgpu::Backends::VULKAN,
            "gl" | "gles" | "opengl" => wgpu::Backends::GL,
            "metal" | "mtl" => wgpu::Backends::METAL,
            "dx12" | "d3d12" => wgpu::Backends::DX12,
            _ => {
                return Err(RenderError::UnknownBackend {
                    value: value.to_owned(),
                    name: name.to_owned(),
                })
            }
        };
    }
    Ok(backends)
}

fn instance(backends: wgpu::Backends) -> wgpu::Instance {
    // Flags and backend options from the environment; the backends are ours (WGPU_BACKEND is
    // read by `backends_from_env`, where an empty value is no warning).
    let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
    desc.flags = desc.flags.with_env();
    desc.backend_options = desc.backend_options.with_env();
    desc.backends = backends;
    wgpu::Instance::new(desc)
}

/// Vulkan before GL, each asked in an instance of its own so that GL (and EGL's start-up
/// messages) is only touched when Vulkan has no adapter.
async fn pick_adapter(backends: wgpu::Backends) -> Option<wgpu::Adapter> {
    let wanted = std::env::var("WGPU_ADAPTER_NAME")
        .ok()
        .map(|n| n.to_lowercase());
    for b in [wgpu::Backends::VULKAN, wgpu::Backends::GL] {
        if !backends.contains(b) {
            continue;
        }
        let mut list = instance(b).enumerate_adapters(b).await;
        if let Some(name) = &wanted {
            list.retain(|a| a.get_info().name.to_lowercase().contains(name));
        }
        // Prefer real GPUs to CPU rasterisers when both exist.
        list.sort_by_key(|a| matches!(a.get_info().device_type, wgpu::DeviceType::Cpu));
        if let Some(a) = list.into_iter().next() {
            return Some(a);
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn backend_names_are_wgpus_and_an_unknown_one_is_named() {
        assert_eq!(parse_backends("vulkan").unwrap(), wgpu::Backends::VULKAN);
        assert_eq!(
            parse_backends(" GL , vk,").unwrap(),
            wgpu::Backends::GL | wgpu::Backends::VULKAN
        );
        assert_eq!(parse_backends(" , ").unwrap(), wgpu::Backends::empty());
        let e = parse_backends("vulkan,opngl").unwrap_err().to_string();
        assert!(e.contains("`opngl`") && e.contains("vulkan, gl"), "{e}");
    }
}
