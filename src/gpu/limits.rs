//! What shade asks of a device: [`required_limits`], and [`check_device`] for an embedder's own
//! device, so that one too weak for shade is told which limit it lacks instead of failing deep
//! inside wgpu (where wgpu's default error handler panics).

use super::error::RenderError;

/// The limits shade draws with: WebGL 2's defaults (`wgpu::Limits::downlevel_webgl2_defaults`),
/// plus the storage buffers the light table and the shadow maps' table are read from (two in the
/// fragment stage) at the size `wgpu::Limits::downlevel_defaults` gives them.
/// `tests/device_limits.rs` draws and verifies a shadowed scene on a device with exactly these limits.
/// Larger images and scenes are checked against the device's own limits where they are made
/// ([`RenderError::TooLarge`], [`RenderError::OverBudget`]).
#[must_use]
pub fn required_limits() -> wgpu::Limits {
    wgpu::Limits {
        max_storage_buffers_per_shader_stage: 2,
        max_storage_buffer_binding_size: wgpu::Limits::downlevel_defaults()
            .max_storage_buffer_binding_size,
        ..wgpu::Limits::downlevel_webgl2_defaults()
    }
}

/// Whether `device` has every limit of [`required_limits`].
///
/// # Errors
/// [`RenderError::DeviceLimits`] naming each limit the device lacks, with what shade needs and
/// what the device has.
pub fn check_device(device: &wgpu::Device) -> Result<(), RenderError> {
    let mut lacking = Vec::new();
    required_limits().check_limits_with_fail_fn(&device.limits(), false, |name, need, has| {
        lacking.push(format!("{name}: needs {need}, the device has {has}"));
    });
    if lacking.is_empty() {
        Ok(())
    } else {
        Err(RenderError::DeviceLimits {
            lacking: lacking.join("; "),
        })
    }
}
