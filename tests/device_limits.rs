//! What shade asks of a caller's device (`shade::gpu::required_limits`): a device with exactly
//! those limits draws and verifies a shadowed scene; one with WebGL 2's limits is told which
//! limit it lacks by every way in, and nothing reaches wgpu's panicking error handler.
//!
//! A binary of its own, one test: on GL a second device of the same adapter shares its context,
//! so these devices must not live beside another test's.

mod common;

#[allow(dead_code)]
#[path = "../examples/embed.rs"]
mod embed_example;

use std::path::Path;

use shade::{Renderer, RendererOptions, Scene};

/// A device with exactly `limits` on the application's kind of adapter (as the embed example
/// finds it), with wgpu's own handler of uncaptured errors (which panics), as an application
/// that sets none has.
fn device_with(adapter: &wgpu::Adapter, limits: wgpu::Limits) -> (wgpu::Device, wgpu::Queue) {
    pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
        required_limits: limits,
        ..Default::default()
    }))
    .expect("a device within the adapter's limits")
}

#[test]
fn the_required_limits_suffice_and_a_weaker_device_is_told_what_it_lacks() {
    let (adapter, device, queue) =
        embed_example::create_device().unwrap_or_else(|e| panic!("{e:#}"));
    drop((device, queue));

    // Exactly the required limits: shadow maps too (their table is the second storage buffer of
    // the fragment stage).
    {
        let (device, queue) = device_with(&adapter, shade::gpu::required_limits());
        shade::gpu::check_device(&device).unwrap();
        let mut scene = Scene::load(Path::new("assets/scenes/demo-shadows.toml")).unwrap();
        scene.image.width = 160;
        scene.image.height = 120;
        let v = shade::verify::verify(&device, &queue, &scene, &Default::default()).unwrap();
        assert!(v.passed, "{}", v.sentence);
    }

    // WebGL 2's limits: no storage buffers.
    let (device, queue) = device_with(&adapter, wgpu::Limits::downlevel_webgl2_defaults());
    let lacking = "max_storage_buffers_per_shader_stage: needs 2, the device has 0";
    let e = shade::gpu::check_device(&device).unwrap_err().to_string();
    assert!(
        e.contains(lacking) && e.contains("required_limits()"),
        "{e}"
    );
    // Every fallible way in returns the error; none reaches wgpu's panicking handler.
    let mut scene = Scene::demo();
    scene.image.width = 64;
    scene.image.height = 48;
    let e = shade::render_image(&device, &queue, &scene).unwrap_err();
    assert!(matches!(e, shade::RenderError::DeviceLimits { .. }), "{e}");
    let e = shade::verify::verify(&device, &queue, &scene, &Default::default()).unwrap_err();
    assert!(e.to_string().contains(lacking), "{e}");
    let e = Renderer::with_program(
        &device,
        RendererOptions::default(),
        shade::gpu::Program::Lit,
    )
    .unwrap_err();
    assert!(e.to_string().contains(lacking), "{e}");
    // The infallible constructor panics with the same words (its documented panic).
    let panic = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        Renderer::new(&device, RendererOptions::default())
    }))
    .expect_err("Renderer::new panics on a device too weak");
    let said = panic.downcast_ref::<String>().cloned().unwrap_or_default();
    assert!(said.contains(lacking), "{said}");
}
