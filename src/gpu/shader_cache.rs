//! One Mesa shader cache per llvmpipe SIMD width.
//!
//! Mesa 22.3's llvmpipe (the rasterizer behind lavapipe and behind GL's llvmpipe) keys its
//! on-disk shader cache without its vector width. A process run with `LP_NATIVE_VECTOR_WIDTH=128`
//! (llvmpipe's width on aarch64 and on x86 without AVX, forced on an AVX machine) then loads
//! vertex code that an earlier run compiled 8 lanes wide, while it sizes its own vertex buffers
//! for 4 lanes: the code writes past them and corrupts the heap. Found with Electric Fence (the
//! store of vertices 4 to 7 faults; with a fresh cache, or the cache disabled, nothing does): a
//! batch of textured probe scenes warmed at the default width then aborted in 7 of 8 runs at 128
//! bits, `shade report --quick` and `shade bench --quick` in every run, the viewer example in 9
//! of 10.
//!
//! The remedy is a cache folder per forced width. A library must not change its process's
//! environment (other threads may be reading it), so shade computes the folder and an
//! application sets it, first thing in `main`; the `shade` binary and the viewer example do.

use std::path::PathBuf;

/// The Mesa shader cache folder for the `LP_NATIVE_VECTOR_WIDTH` in force:
/// `MESA_SHADER_CACHE_DIR` (or the folder Mesa would use, `$XDG_CACHE_HOME`, else `~/.cache`)
/// followed by `llvmpipe-width-N`; `None` when the width is not forced. Set it as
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

/// [`llvmpipe_cache_folder`] from the variables' values.
fn folder_for_width(
    width: Option<&str>,
    mesa_dir: Option<&str>,
    xdg_cache: Option<&str>,
    home: Option<&str>,
) -> Option<PathBuf> {
    let width: String = width?.chars().filter(char::is_ascii_alphanumeric).collect();
    if width.is_empty() {
        return None;
    }
    let non_empty = |v: Option<&str>| v.filter(|v| !v.is_empty()).map(PathBuf::from);
    let base = non_empty(mesa_dir)
        .or_else(|| non_empty(xdg_cache))
        .or_else(|| non_empty(home).map(|h| h.join(".cache")))
        .unwrap_or_else(std::env::temp_dir);
    Some(base.join(format!("llvmpipe-width-{width}")))
}

/// Warns a process that forces llvmpipe's width on `adapter` while sharing Mesa's default
/// cache folder (see the module docs).
pub(crate) fn warn_if_shared(adapter: &wgpu::AdapterInfo) {
    let set = |name: &str| std::env::var(name).is_ok_and(|v| !v.is_empty());
    let disabled =
        std::env::var("MESA_SHADER_CACHE_DISABLE").is_ok_and(|v| v == "true" || v == "1");
    if set("LP_NATIVE_VECTOR_WIDTH")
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

#[cfg(test)]
mod tests {
    use super::*;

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
    }
}
