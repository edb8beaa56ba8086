//! One Mesa shader cache per llvmpipe SIMD width (see `shade::gpu::llvmpipe_cache_folder`: Mesa
//! 22.3 keys its cache without the width, and a 128-bit process loading 256-bit code corrupts
//! its heap).

/// Points Mesa at the cache folder of the `LP_NATIVE_VECTOR_WIDTH` in force, if one is.
/// Called first thing in `main`, before any thread (and any driver) exists.
pub fn keep_widths_apart() {
    if let Some(folder) = shade::gpu::llvmpipe_cache_folder() {
        std::env::set_var("MESA_SHADER_CACHE_DIR", folder);
    }
}
