//! The environment a headless process gives the GPU drivers before they load: one Mesa shader
//! cache per llvmpipe SIMD width, and Mesa's device-select layer left out where no Wayland
//! session can be reached. A library must not change its process's environment (other threads
//! may be reading it), so shade computes the variables ([`headless_environment`]) and an
//! application sets them, first thing in `main`; the `shade` binary does.
//!
//! **The shader cache.** Mesa 22.3's llvmpipe (the rasterizer behind lavapipe and behind GL's llvmpipe) keys its
//! on-disk shader cache without its vector width. A process run with `LP_NATIVE_VECTOR_WIDTH=128`
//! (llvmpipe's width on aarch64 and on x86 without AVX, forced on an AVX machine) then loads
//! vertex code that an earlier run compiled 8 lanes wide, while it sizes its own vertex buffers
//! for 4 lanes: the code writes past them and corrupts the heap. Found with Electric Fence (the
//! store of vertices 4 to 7 faults; with a fresh cache, or the cache disabled, nothing does): a
//! batch of textured probe scenes warmed at the default width then aborted in 7 of 8 runs at 128
//! bits, `shade report --quick` and `shade bench --quick` in every run, the viewer example in 9
//! of 10.
//!
//! The remedy is a cache folder per forced width; the viewer and embed examples set it too.
//!
//! **The device-select layer.** Mesa's implicit Vulkan layer `VK_LAYER_MESA_device_select` asks
//! Wayland for the default GPU while adapters are enumerated. Without `XDG_RUNTIME_DIR` (most CI
//! containers, ssh sessions) libwayland prints `error: XDG_RUNTIME_DIR is invalid or not set in
//! the environment.` twice, on every successful run, where no compositor could be reached
//! anyway. `NODEVICE_SELECT=1`, the layer's own switch, leaves it out there; shade then orders
//! adapters itself (real GPUs before CPU rasterisers, `WGPU_ADAPTER_NAME` to choose).

use std::path::PathBuf;

/// The Mesa shader cache folder for the `LP_NATIVE_VECTOR_WIDTH` in force:
/// `MESA_SHADER_CACHE_DIR` (else `$XDG_CACHE_HOME`, else `~/.cache`) followed by
/// `llvmpipe-width-N` (kept as it is when it already ends so); `None` when the width is not
/// forced, or when there is no such base (then disable the cache:
/// `MESA_SHADER_CACHE_DISABLE=true`, as [`headless_environment`] does). Set it as
/// `MESA_SHADER_CACHE_DIR` before any GPU instance exists (and before other threads start):
///
/// ```
/// // First thing in `main`:
/// if let Some(folder) = shade::gpu::llvmpipe_cache_folder() {
///     std::env::set_var("MESA_SHADER_CACHE_DIR", folder);
/// }
/// // … then create the device and render.
/// ```
#[must_use]
pub fn llvmpipe_cache_folder() -> Option<PathBuf> {
    let var = |name: &str| std::env::var(name).ok();
    folder_for_width(
        var("LP_NATIVE_VECTOR_WIDTH").as_deref(),
        var("MESA_SHADER_CACHE_DIR").as_deref(),
        var("XDG_CACHE_HOME").as_deref(),
        var("HOME").as_deref(),
    )
}

/// The variables a headless application should set before any GPU instance exists (and before
/// other threads start), each one it has not set itself: `MESA_SHADER_CACHE_DIR` for a forced
/// llvmpipe width ([`llvmpipe_cache_folder`]; `MESA_SHADER_CACHE_DISABLE=true` where there is no
/// folder for it), and `NODEVICE_SELECT=1` where `XDG_RUNTIME_DIR`
/// is unset and nothing asks Mesa's device-select layer for a device (`MESA_VK_DEVICE_SELECT`,
/// `DRI_PRIME`).
///
/// ```
/// // First thing in `main`:
/// for (name, value) in shade::gpu::headless_environment() {
///     std::env::set_var(name, value);
/// }
/// ```
#[must_use]
pub fn headless_environment() -> Vec<(&'static str, std::ffi::OsString)> {
    let var = |name: &str| std::env::var(name).ok();
    let mut out = Vec::new();
    match llvmpipe_cache_folder() {
        Some(folder) => out.push(("MESA_SHADER_CACHE_DIR", folder.into_os_string())),
        None if width_forced() => out.push(("MESA_SHADER_CACHE_DISABLE", "true".into())),
        None => {}
    }
    if device_select_unreachable(
        var("XDG_RUNTIME_DIR").as_deref(),
        [
            var("NODEVICE_SELECT").as_deref(),
            var("MESA_VK_DEVICE_SELECT").as_deref(),
            var("DRI_PRIME").as_deref(),
        ],
    ) {
        out.push(("NODEVICE_SELECT", "1".into()));
    }
    out
}

/// Whether the device-select layer can only fail (no `XDG_RUNTIME_DIR`) and nothing asks it for
/// a device (`asked`: `NODEVICE_SELECT`, `MESA_VK_DEVICE_SELECT`, `DRI_PRIME`).
fn device_select_unreachable(xdg_runtime_dir: Option<&str>, asked: [Option<&str>; 3]) -> bool {
    xdg_runtime_dir.is_none_or(str::is_empty) && asked.iter().all(Option::is_none)
}

/// [`llvmpipe_cache_folder`] from the variables' values.
fn folder_for_width(
    width: Option<&str>,
    mesa_dir: Option<&str>,
    xdg_cache: Option<&str>,
    home: Option<&str>,
) -> Option<PathBuf> {
    let folder = format!("llvmpipe-width-{}", forced_width(width)?);
    let non_empty = |v: Option<&str>| v.filter(|v| !v.is_empty()).map(PathBuf::from);
    if let Some(dir) = non_empty(mesa_dir) {
        // Already this width's own (a `shade` started by `shade` inherits it): keep it.
        if dir.file_name().is_some_and(|n| n == folder.as_str()) {
            return Some(dir);
        }
        return Some(dir.join(folder));
    }
    // No shared, predictable fallback (Mesa runs the code it loads from there): without a home
    // there is no folder, and the caller disables the cache.
    let base = non_empty(xdg_cache).or_else(|| non_empty(home).map(|h| h.join(".cache")))?;
    Some(base.join(folder))
}

/// The width a value of `LP_NATIVE_VECTOR_WIDTH` forces, as it may stand in a path (its letters
/// and digits); `None` when it forces none.
fn forced_width(value: Option<&str>) -> Option<String> {
    let width: String = value?.chars().filter(char::is_ascii_alphanumeric).collect();
    (!width.is_empty()).then_some(width)
}

/// Whether `LP_NATIVE_VECTOR_WIDTH` forces a width.
fn width_forced() -> bool {
    forced_width(std::env::var("LP_NATIVE_VECTOR_WIDTH").ok().as_deref()).is_some()
}

/// Warns a process that forces llvmpipe's width on `adapter` while sharing Mesa's default
/// cache folder (see the module docs).
pub(crate) fn warn_if_shared(adapter: &wgpu::AdapterInfo) {
    let set = |name: &str| std::env::var(name).is_ok_and(|v| !v.is_empty());
    let disabled =
        std::env::var("MESA_SHADER_CACHE_DISABLE").is_ok_and(|v| v == "true" || v == "1");
    if width_forced()
        && !set("MESA_SHADER_CACHE_DIR")
        && !disabled
        && adapter.name.contains("llvmpipe")
    {
        log::warn!(
            "LP_NATIVE_VECTOR_WIDTH is set but MESA_SHADER_CACHE_DIR is not: Mesa's llvmpipe may \
             load shaders that another width compiled into the shared cache, and corrupt memory; \
             give this width a folder of its own (shade::gpu::llvmpipe_cache_folder), as the \
             shade binary does"
        );
    }
}

/// Sets [`headless_environment`]'s shader cache variables once, before the first device of the
/// crate's own unit tests (src/report's): a test binary is a process of its own, and at a forced
/// width it must not load the default width's cached code either (`tests/common` does the same
/// for the integration tests). Every device of the crate comes from `HeadlessGpu`, which calls
/// this first, so no driver thread reads the environment while it is written.
#[cfg(test)]
pub(crate) fn set_shader_cache_for_unit_tests() {
    static SET: std::sync::Once = std::sync::Once::new();
    SET.call_once(|| {
        for (name, value) in headless_environment() {
            if name.starts_with("MESA_SHADER_CACHE") {
                std::env::set_var(name, value);
            }
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_device_select_layer_is_left_out_only_where_it_can_only_fail() {
        let none = [None; 3];
        assert!(device_select_unreachable(None, none));
        assert!(device_select_unreachable(Some(""), none));
        assert!(!device_select_unreachable(Some("/run/user/0"), none));
        // A user who asks the layer for something keeps it.
        assert!(!device_select_unreachable(None, [Some("0"), None, None]));
        assert!(!device_select_unreachable(
            None,
            [None, Some("1002:73bf"), None]
        ));
        assert!(!device_select_unreachable(None, [None, None, Some("1")]));
    }

    #[test]
    fn each_width_gets_its_own_folder_under_mesas() {
        let f = |w, m, x, h| folder_for_width(w, m, x, h);
        assert_eq!(f(None, Some("/m"), None, Some("/h")), None);
        assert_eq!(f(Some(""), Some("/m"), None, Some("/h")), None);
        assert_eq!(
            f(Some("128"), Some("/m"), Some("/x"), Some("/h")),
            Some(PathBuf::from("/m/llvmpipe-width-128"))
        );
        assert_eq!(
            f(Some("128"), None, Some("/x"), Some("/h")),
            Some(PathBuf::from("/x/llvmpipe-width-128"))
        );
        assert_eq!(
            f(Some("256"), Some(""), None, Some("/h")),
            Some(PathBuf::from("/h/.cache/llvmpipe-width-256"))
        );
        // Nothing but letters and digits reaches the path.
        assert_eq!(
            f(Some("../128"), None, None, Some("/h")),
            Some(PathBuf::from("/h/.cache/llvmpipe-width-128"))
        );
        // Set once, kept: a child process does not nest a second folder.
        assert_eq!(
            f(Some("128"), Some("/m/llvmpipe-width-128"), None, None),
            Some(PathBuf::from("/m/llvmpipe-width-128"))
        );
        // No base: no shared folder in /tmp.
        assert_eq!(f(Some("128"), None, None, None), None);
    }
}
