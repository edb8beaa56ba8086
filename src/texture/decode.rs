//! Reading PNG and JPEG files into [`TextureImage`]s, bounded before any texel is decoded.

use std::path::Path;

use super::{ColorSpace, TextureImage};
use crate::files::Limits;

impl TextureError {
    /// The file (or glTF image) the error is about.
    #[must_use]
    pub fn file(&self) -> &str {
        match self {
            TextureError::Format { file }
            | TextureError::TooLarge { file, .. }
            | TextureError::Io { file, .. }
            | TextureError::Decode { file, .. } => file,
        }
    }
}

/// Reads and decodes the texture file `path` in `color`, within `limits` (bytes and texels), and
/// inside `root` when there is one.
///
/// # Errors
/// [`TextureError`] naming the file.
pub fn read_file(
    path: &Path,
    color: ColorSpace,
    limits: &Limits,
    root: Option<&Path>,
) -> Result<TextureImage, TextureError> {
    let name = path.display().to_string();
    let io = |message: String| TextureError::Io {
        file: name.clone(),
        message,
    };
    let path = match root {
        Some(root) => crate::files::confine(root, path).map_err(|o| io(o.to_string()))?,
        None => path.to_path_buf(),
    };
    let size = std::fs::metadata(&path)
        .map_err(|e| io(e.to_string()))?
        .len();
    if size > limits.max_bytes {
        return Err(io(format!(
            "{size} bytes exceed the limit of {} bytes",
            limits.max_bytes
        )));
    }
    let bytes = std::fs::read(&path).map_err(|e| io(e.to_string()))?;
    decode(&bytes, color, limits.max_texture_texels, &name)
}

/// Why a texture could not be read.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum TextureError {
    /// Neither PNG nor JPEG.
    #[error("{file}: not a PNG or JPEG image")]
    Format {
        /// The file (or glTF image) concerned.
        file: String,
    },
    /// The header declares more texels than allowed.
    #[error("{file}: {width}×{height} texels exceed the limit of {limit} texels per texture")]
    TooLarge {
        /// The file concerned.
        file: String,
        /// Declared width.
        width: u32,
        /// Declared height.
        height: u32,
        /// The limit (`Limits::max_texture_texels`).
        limit: u64,
    },
    /// The file could not be read (missing, unreadable, over the byte limit, or outside the
    /// root reads are confined to).
    #[error("{file}: {message}")]
    Io {
        /// The file concerned.
        file: String,
        /// What went wrong.
        message: String,
    },
    /// The decoder failed.
    #[error("{file}: cannot decode the image: {message}")]
    Decode {
        /// The file concerned.
        file: String,
        /// What the decoder said.
        message: String,
    },
}

/// Decodes `bytes` (PNG or JPEG; grey, grey-alpha, RGB or RGBA; 8 or 16 bits per channel) into
/// a texture in `color`, refusing images of more than `max_texels` texels from their header,
/// before decoding. 16-bit channels are rounded to 8 bits; alpha is kept (and ignored when
/// shading). `source` names the file in errors.
///
/// # Errors
/// [`TextureError`] naming `source`.
pub fn decode(
    bytes: &[u8],
    color: ColorSpace,
    max_texels: u64,
    source: &str,
) -> Result<TextureImage, TextureError> {
    let format = match ::image::guess_format(bytes) {
        Ok(f @ (::image::ImageFormat::Png | ::image::ImageFormat::Jpeg)) => f,
        _ => {
            return Err(TextureError::Format {
                file: source.to_owned(),
            })
        }
    };
    #[cfg(not(feature = "jpeg"))]
    if format == ::image::ImageFormat::Jpeg {
        return Err(TextureError::Decode {
            file: source.to_owned(),
            message: "this build of shade reads no JPEG images (enable the cargo feature `jpeg`)"
                .to_owned(),
        });
    }
    let decode_error = |e: ::image::ImageError| TextureError::Decode {
        file: source.to_owned(),
        message: e.to_string(),
    };
    let reader = || ::image::ImageReader::with_format(std::io::Cursor::new(bytes), format);
    let (width, height) = reader().into_dimensions().map_err(decode_error)?;
    if u64::from(width) * u64::from(height) > max_texels {
        return Err(TextureError::TooLarge {
            file: source.to_owned(),
            width,
            height,
            limit: max_texels,
        });
    }
    let mut limits = ::image::Limits::default();
    limits.max_image_width = Some(width);
    limits.max_image_height = Some(height);
    // RGBA16 of the declared size, and the decoder's own buffers beside it.
    limits.max_alloc = Some((u64::from(width) * u64::from(height) * 8).max(1 << 20) * 2);
    let mut full = reader();
    full.limits(limits);
    let image = full.decode().map_err(decode_error)?.into_rgba8();
    let (w, h) = image.dimensions();
    if w == 0 || h == 0 {
        return Err(TextureError::Decode {
            file: source.to_owned(),
            message: "the image has no texels".to_owned(),
        });
    }
    let texels = image.pixels().map(|p| p.0).collect();
    Ok(TextureImage::new(w, h, texels, color))
}

/// Without the `jpeg` feature a JPEG is an error that names the feature (run by CI's no-feature
/// unit tests).
#[cfg(all(test, not(feature = "jpeg")))]
mod without_jpeg {
    #[test]
    fn a_jpeg_names_the_feature_that_reads_it() {
        let jpeg_start = [0xFF, 0xD8, 0xFF, 0xE0, 0, 16, b'J', b'F', b'I', b'F', 0];
        let err = super::decode(&jpeg_start, super::ColorSpace::Srgb, 1 << 20, "wood.jpg")
            .unwrap_err()
            .to_string();
        assert!(
            err.starts_with("wood.jpg") && err.contains("`jpeg`"),
            "{err}"
        );
    }
}
