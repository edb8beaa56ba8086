//! One Mesa shader cache per llvmpipe SIMD width.
//!
//! Mesa 22.3's llvmpipe (the rasterizer behind lavapipe and behind GL's llvmpipe) keys its
//! on-disk shader cache without its vector width. A process run with
//! `LP_NATIVE_VECTOR_WIDTH=128` (llvmpipe's width on aarch64 and on x86 without AVX; forced here
//! on an AVX machine) then loads vertex code that an earlier run compiled 8 lanes wide, while it
//! sizes its own vertex buffers for 4 lanes: the code writes past them and corrupts the heap
//! (found with Electric Fence: the store of vertices 4 to 7 faults; with a fresh cache, or the
//! cache disabled, nothing does). A batch of textured probe scenes warmed at the default width
//! then aborted in 7 of 8 runs at 128 bits, and `shade report --quick` and `shade bench` in
//! every run.
//!
//! So when `LP_NATIVE_VECTOR_WIDTH` is set, shade gives Mesa a cache folder of that width's own:
//! `MESA_SHADER_CACHE_DIR` (or the cache Mesa would use: `$XDG_CACHE_HOME`, else `~/.cache`)
//! followed by `llvmpipe-width-N`. Without the variable nothing changes.

use std::path::PathBuf;

/// The cache folder for `width` under what Mesa would use, or `None` without a width.
#[must_use]
pub fn folder_for_width(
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

/// Points Mesa at the cache folder of the `LP_NATIVE_VECTOR_WIDTH` in force, if one is.
/// Called first thing in `main`, before any thread (and any driver) exists.
pub fn keep_widths_apart() {
    let var = |name: &str| std::env::var(name).ok();
    let folder = folder_for_width(
        var("LP_NATIVE_VECTOR_WIDTH").as_deref(),
        var("MESA_SHADER_CACHE_DIR").as_deref(),
        var("XDG_CACHE_HOME").as_deref(),
        var("HOME").as_deref(),
    );
    if let Some(folder) = folder {
        std::env::set_var("MESA_SHADER_CACHE_DIR", folder);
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
        // Nothing but the digits reaches the path.
        assert_eq!(
            f(Some("../128"), None, None, Some("/h")),
            Some(PathBuf::from("/h/.cache/llvmpipe-width-128"))
        );
    }
}
