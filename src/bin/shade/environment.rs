//! The drivers' environment, set before any thread or driver exists (see
//! `shade::gpu::headless_environment`: one Mesa shader cache per llvmpipe width, since Mesa 22.3
//! keys its cache without it and a 128-bit process loading 256-bit code corrupts its heap; and
//! Mesa's device-select layer left out where its Wayland probe can only print errors).

/// Sets each variable `shade::gpu::headless_environment` names. Called first thing in `main`.
pub fn prepare() {
    for (name, value) in shade::gpu::headless_environment() {
        std::env::set_var(name, value);
    }
}
