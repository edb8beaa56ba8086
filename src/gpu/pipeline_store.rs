//! Compiled pipelines kept on disk across processes: [`PipelineStore`], wgpu's
//! [`wgpu::PipelineCache`] (a `VkPipelineCache` on Vulkan) loaded from and saved to a folder
//! the caller names.
//!
//! Two processes may share the folder. A save writes a file of its own in the folder and
//! renames it over the store's file, so a reader finds either the old store or the new one,
//! never a torn one; the last save wins (wgpu merges no caches). Each file carries a length and
//! a checksum of its data: a file that does not match them (cut short, edited, from another
//! program) is ignored, and the cache starts empty.

use std::path::{Path, PathBuf};

/// The first bytes of a store file.
const MAGIC: &[u8; 8] = b"SHADEPC1";
/// Magic, data length (u64 LE) and FNV-1a checksum of the data (u64 LE).
const HEADER: usize = 24;

/// A pipeline cache (wgpu's [`wgpu::PipelineCache`], a `VkPipelineCache` on Vulkan) backed by
/// a file in a folder the caller names, so compiled pipelines outlive the process.
///
/// Two processes may share the folder: a save writes a file of its own and renames it over the
/// store's file, so a reader finds a whole store or the old one, never a torn one, and the last
/// save wins (wgpu merges no caches). Each file carries a length and a checksum of its data; a
/// file that does not match them (cut short, edited, from another program) is ignored and the
/// cache starts empty. The checksum catches accidents, not forgery: name a folder only you can
/// write (not a shared temporary folder), as its bytes reach the driver. On lavapipe (Mesa 22.3)
/// the driver's cache holds nothing but its header: there Mesa's own shader cache keeps
/// compiled code across processes instead.
///
/// ```no_run
/// use shade::gpu::PipelineStore;
/// let gpu = shade::HeadlessGpu::new()?;
/// let info = gpu.adapter.get_info();
/// let store = PipelineStore::open(&gpu.device, &info, "target/shade-pipelines".as_ref())?;
/// let mut renderer = shade::Renderer::new(&gpu.device, shade::RendererOptions::default());
/// if let Some(store) = &store {
///     renderer.set_pipeline_cache(Some(store.cache().clone()));
/// }
/// // … render …
/// if let Some(store) = &store {
///     store.save()?;
/// }
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug)]
pub struct PipelineStore {
    cache: wgpu::PipelineCache,
    path: PathBuf,
    loaded: usize,
}

impl PipelineStore {
    /// Opens the store of `adapter`'s pipelines in `dir` (created if needed), loading what an
    /// earlier process saved there. `None` where there is nothing to store: a device without
    /// [`wgpu::Features::PIPELINE_CACHE`], or a backend wgpu keeps no cache for (only Vulkan
    /// has one, `wgpu::util::pipeline_cache_key`).
    ///
    /// # Errors
    /// When `dir` cannot be created, or its store file exists and cannot be read.
    pub fn open(
        device: &wgpu::Device,
        adapter: &wgpu::AdapterInfo,
        dir: &Path,
    ) -> std::io::Result<Option<PipelineStore>> {
        if !device.features().contains(wgpu::Features::PIPELINE_CACHE) {
            return Ok(None);
        }
        let Some(key) = wgpu::util::pipeline_cache_key(adapter) else {
            return Ok(None);
        };
        std::fs::create_dir_all(dir)?;
        let path = dir.join(format!("{key}.bin"));
        let file = match std::fs::read(&path) {
            Ok(bytes) => Some(bytes),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => None,
            Err(e) => return Err(e),
        };
        let data = file.as_deref().and_then(unwrap);
        // SAFETY: wgpu requires `data` to come from `PipelineCache::get_data`. The file is named
        // by the adapter's cache key and written only by `save` (atomically, framed by a length
        // and a checksum that catch torn or damaged files, not a forged one: the folder must be
        // trusted, as the docs say); wgpu then checks its own header (adapter, driver, version)
        // and with `fallback` starts empty where the data does not fit.
        let cache = unsafe {
            device.create_pipeline_cache(&wgpu::PipelineCacheDescriptor {
                label: Some("shade pipeline store"),
                data,
                fallback: true,
            })
        };
        Ok(Some(PipelineStore {
            cache,
            path,
            loaded: data.map_or(0, <[u8]>::len),
        }))
    }

    /// The cache, for [`Renderer::set_pipeline_cache`](super::Renderer::set_pipeline_cache).
    #[must_use]
    pub fn cache(&self) -> &wgpu::PipelineCache {
        &self.cache
    }

    /// The store's file.
    #[must_use]
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Bytes of cache data read from the store's file and handed to wgpu when the store was
    /// opened (0: no whole file). wgpu may still set them aside (another driver version): that
    /// is not seen here.
    #[must_use]
    pub fn loaded_bytes(&self) -> usize {
        self.loaded
    }

    /// Writes the cache's data over the store's file (atomically, see [`PipelineStore`]),
    /// returning the bytes of cache data written (0 where the driver gives none: nothing is
    /// written then).
    ///
    /// # Errors
    /// When the file cannot be written or renamed into place.
    pub fn save(&self) -> std::io::Result<usize> {
        let Some(data) = self.cache.get_data().filter(|d| !d.is_empty()) else {
            return Ok(0);
        };
        crate::output::write_atomically(&self.path, &wrap(&data))
            .map_err(|e| std::io::Error::other(e.message))?;
        Ok(data.len())
    }
}

/// FNV-1a, 64 bits.
fn checksum(data: &[u8]) -> u64 {
    data.iter().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(*b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

fn wrap(data: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(HEADER + data.len());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&(data.len() as u64).to_le_bytes());
    out.extend_from_slice(&checksum(data).to_le_bytes());
    out.extend_from_slice(data);
    out
}

/// The data of a store file, or `None` for one that is not whole and unaltered.
fn unwrap(file: &[u8]) -> Option<&[u8]> {
    let (header, data) = file.split_at_checked(HEADER)?;
    let len = u64::from_le_bytes(header[8..16].try_into().ok()?);
    let sum = u64::from_le_bytes(header[16..24].try_into().ok()?);
    (&header[..8] == MAGIC && len == data.len() as u64 && sum == checksum(data)).then_some(data)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_whole_unaltered_files_are_read() {
        let data: Vec<u8> = (0..1000u32).map(|i| (i * 7 % 251) as u8).collect();
        let file = wrap(&data);
        assert_eq!(unwrap(&file), Some(&data[..]));
        // Cut short anywhere, one bit flipped anywhere, or grown: ignored.
        for cut in [0, 7, HEADER, HEADER + 1, file.len() - 1] {
            assert_eq!(unwrap(&file[..cut]), None, "cut at {cut}");
        }
        for at in [0, 9, 17, HEADER, file.len() - 1] {
            let mut bad = file.clone();
            bad[at] ^= 1;
            assert_eq!(unwrap(&bad), None, "bit flipped at {at}");
        }
        let mut grown = file.clone();
        grown.push(0);
        assert_eq!(unwrap(&grown), None);
        assert_eq!(unwrap(&wrap(&[])), Some(&[][..]));
    }
}
