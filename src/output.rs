//! Writing images: encoded in memory, written to a temporary file beside the target and renamed
//! over it, so a failure never leaves a half-written or destroyed output.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::gpu::RenderError;

/// Encodes `image` as PNG and writes it to `path` atomically.
///
/// # Errors
/// [`RenderError::Write`] if encoding, writing or renaming fails; `path` is then untouched.
pub fn write_png(image: &image::RgbaImage, path: &Path) -> Result<(), RenderError> {
    let bytes = encode_png(image).map_err(|e| write_error(path, e))?;
    write_atomically(path, &bytes)
}

/// Encodes `image` as an 8-bit RGBA PNG in memory, with the encoder's fast setting (fdeflate
/// with the adaptive row filter). Measured on a 1280×720 render (`cargo bench --bench cpu`):
/// 3 ms and 187 KB, against 45 ms and 114 KB for the default setting and 126 ms and 103 KB for
/// the best. Encoding would otherwise be the largest part of a cold render; files are larger by
/// about 1.6×, which golden suites of small images hardly notice.
///
/// ```
/// let image = image::RgbaImage::from_pixel(64, 32, image::Rgba([10, 20, 30, 255]));
/// let png = shade::output::encode_png(&image)?;
/// assert_eq!(image::load_from_memory(&png).unwrap().to_rgba8(), image);
/// # Ok::<(), image::ImageError>(())
/// ```
///
/// # Errors
/// The encoder's error (it fails only for images over PNG's size limits).
pub fn encode_png(image: &image::RgbaImage) -> Result<Vec<u8>, image::ImageError> {
    use image::codecs::png::{CompressionType, FilterType, PngEncoder};
    use image::ImageEncoder;
    let mut bytes = Vec::with_capacity(image.as_raw().len() / 8);
    PngEncoder::new_with_quality(&mut bytes, CompressionType::Fast, FilterType::Adaptive)
        .write_image(
            image.as_raw(),
            image.width(),
            image.height(),
            image::ExtendedColorType::Rgba8,
        )?;
    Ok(bytes)
}

/// Encodes a linear float image as OpenEXR (32-bit float RGBA) and writes it to `path`
/// atomically.
///
/// # Errors
/// [`RenderError::Write`] if encoding, writing or renaming fails; `path` is then untouched.
pub fn write_exr(image: &image::Rgba32FImage, path: &Path) -> Result<(), RenderError> {
    let mut bytes = Vec::new();
    image::DynamicImage::ImageRgba32F(image.clone())
        .write_to(
            &mut std::io::Cursor::new(&mut bytes),
            image::ImageFormat::OpenExr,
        )
        .map_err(|e| write_error(path, e))?;
    write_atomically(path, &bytes)
}

/// Writes `bytes` to `path` through a temporary file in the same folder and a rename.
///
/// # Errors
/// [`RenderError::Write`]; `path` is then untouched.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), RenderError> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = path
        .file_name()
        .ok_or_else(|| write_error(path, "the output path names no file"))?;
    let tmp = dir.join(format!(
        ".{}.{}.tmp",
        name.to_string_lossy(),
        std::process::id()
    ));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    result.map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        write_error(path, e)
    })
}

fn write_error(path: &Path, e: impl std::fmt::Display) -> RenderError {
    RenderError::Write {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn failed_write_leaves_nothing_behind() {
        let dir = std::env::temp_dir().join(format!("shade-output-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let target = dir.join("missing-folder").join("out.png");
        let img = image::RgbaImage::new(2, 2);
        assert!(matches!(
            write_png(&img, &target),
            Err(RenderError::Write { .. })
        ));
        let ok = dir.join("out.png");
        write_png(&img, &ok).unwrap();
        assert_eq!(image::open(&ok).unwrap().width(), 2);
        let leftovers: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .filter_map(Result::ok)
            .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
            .collect();
        assert!(leftovers.is_empty());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
