//! Writing images: encoded in memory, written to a temporary file beside the target and renamed
//! over it, so a failure never leaves a half-written or destroyed output.

use std::io::Write;
use std::path::{Path, PathBuf};

/// An output file that could not be written (encoding, writing or renaming failed); any existing
/// file at `path` is left as it was. With the `gpu` feature, `RenderError::Write` carries the
/// same two fields (`From` converts). This module names no other of shade's: the row writers
/// return the caller's error type.
#[non_exhaustive]
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("cannot write {}: {message}", path.display())]
pub struct WriteError {
    /// The output file.
    pub path: PathBuf,
    /// What went wrong.
    pub message: String,
}

/// Encodes `image` as PNG and writes it to `path` atomically.
///
/// # Errors
/// [`WriteError`] if encoding, writing or renaming fails; `path` is then untouched.
pub fn write_png(image: &image::RgbaImage, path: &Path) -> Result<(), WriteError> {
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
#[cfg(feature = "exr")]
///
/// # Errors
/// [`WriteError`] if encoding, writing or renaming fails; `path` is then untouched.
pub fn write_exr(image: &image::Rgba32FImage, path: &Path) -> Result<(), WriteError> {
    let mut bytes = Vec::new();
    image::DynamicImage::ImageRgba32F(image.clone())
        .write_to(
            &mut std::io::Cursor::new(&mut bytes),
            image::ImageFormat::OpenExr,
        )
        .map_err(|e| write_error(path, e))?;
    write_atomically(path, &bytes)
}

/// Writes `bytes` to `path` through a temporary file in the same folder and a rename: a reader
/// sees the old file or the whole new one, never a part.
///
/// # Errors
/// [`WriteError`]; `path` is then untouched.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), WriteError> {
    let mut file = AtomicFile::create(path)?;
    file.write_all(bytes).map_err(|e| write_error(path, e))?;
    file.commit()
}

/// A file written in full before it replaces `path` (a temporary file in the same folder,
/// renamed over it by [`AtomicFile::commit`]); dropped uncommitted, it is removed and `path` is
/// untouched. For outputs written in pieces (tiled renders, streamed PNGs).
#[derive(Debug)]
pub struct AtomicFile {
    path: PathBuf,
    temp: PathBuf,
    /// `None` once committed (nothing left to remove).
    file: Option<std::fs::File>,
}

impl AtomicFile {
    /// A temporary file beside `path`: `.NAME.PID.N.tmp`, created only if no such file exists,
    /// as an ordinary file (0644 under the usual umask).
    ///
    /// # Errors
    /// [`WriteError`] if the folder cannot hold it.
    pub fn create(path: &Path) -> Result<Self, WriteError> {
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let name = path
            .file_name()
            .ok_or_else(|| write_error(path, "the output path names no file"))?
            .to_string_lossy()
            .into_owned();
        // The first free `N`: `create_new` makes the claim atomic, so two writers (threads or
        // processes) never share a temporary, and no counter in process state is needed.
        for n in 0u64.. {
            let temp = dir.join(format!(".{name}.{}.{n}.tmp", std::process::id()));
            match std::fs::OpenOptions::new()
                .read(true)
                .write(true)
                .create_new(true)
                .open(&temp)
            {
                Ok(file) => {
                    return Ok(Self {
                        path: path.to_path_buf(),
                        temp,
                        file: Some(file),
                    })
                }
                // Another writer's, or left by a killed process of the same id: next name.
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {}
                Err(e) => return Err(write_error(path, e)),
            }
        }
        unreachable!("a u64 of temporary names runs out only after the disk")
    }

    /// Syncs the written bytes and renames the file over the target path.
    ///
    /// # Errors
    /// [`WriteError`]; the target is then untouched.
    pub fn commit(mut self) -> Result<(), WriteError> {
        // A failed sync leaves the file with `self`, whose drop removes it.
        self.file()
            .sync_all()
            .map_err(|e| write_error(&self.path, e))?;
        drop(self.file.take());
        if let Err(e) = std::fs::rename(&self.temp, &self.path) {
            let _ = std::fs::remove_file(&self.temp);
            return Err(write_error(&self.path, e));
        }
        Ok(())
    }

    fn file(&mut self) -> &mut std::fs::File {
        self.file.as_mut().expect("an uncommitted file")
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.file.take().is_some() {
            let _ = std::fs::remove_file(&self.temp);
        }
    }
}

impl std::io::Seek for AtomicFile {
    fn seek(&mut self, pos: std::io::SeekFrom) -> std::io::Result<u64> {
        self.file().seek(pos)
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.file().write(buf)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.file().flush()
    }
}

/// Where [`write_png_rows`] and `write_exr_rows` take the image's rows from: called once with a
/// sink that takes the next rows (tightly packed RGBA, any number of whole rows at a time, top to
/// bottom), it returns when it has given every row. `E` is the caller's error (the CLI's is
/// `RenderError`), which a [`WriteError`] converts into.
#[cfg(feature = "gpu")]
pub type RowSource<'a, T, E> =
    &'a mut dyn FnMut(&mut dyn FnMut(&[T]) -> Result<(), E>) -> Result<(), E>;

/// Writes a `width`×`height` RGBA8 PNG to `path` from rows given a band at a time by `rows`, with
/// the encoder settings of [`encode_png`]; only the current band is in memory. The file appears
/// complete or not at all.
///
/// # Errors
/// A [`WriteError`] (converted to `E`), or `rows`' own error, or too few or too many rows;
/// `path` is then untouched.
#[cfg(feature = "gpu")]
pub fn write_png_rows<E: From<WriteError>>(
    path: &Path,
    (width, height): (u32, u32),
    rows: RowSource<'_, u8, E>,
) -> Result<(), E> {
    let mut file = AtomicFile::create(path)?;
    {
        let fail = |e: &dyn std::fmt::Display| E::from(write_error(path, e));
        let mut encoder = png::Encoder::new(std::io::BufWriter::new(&mut file), width, height);
        encoder.set_color(png::ColorType::Rgba);
        encoder.set_depth(png::BitDepth::Eight);
        encoder.set_compression(png::Compression::Fast);
        let mut writer = encoder.write_header().map_err(|e| fail(&e))?;
        let mut stream = writer.stream_writer().map_err(|e| fail(&e))?;
        let expected = u64::from(width) * u64::from(height) * 4;
        let mut written = 0u64;
        rows(&mut |band: &[u8]| {
            written += band.len() as u64;
            if written > expected {
                return Err(fail(&"more rows than the image has"));
            }
            stream.write_all(band).map_err(|e| fail(&e))
        })?;
        if written != expected {
            return Err(fail(&format!(
                "{written} of {expected} bytes of rows were given"
            )));
        }
        stream.finish().map_err(|e| fail(&e))?;
        writer.finish().map_err(|e| fail(&e))?;
    }
    Ok(file.commit()?)
}

/// Writes a `width`×`height` linear RGBA f32 OpenEXR file to `path` from rows given a band at a
/// time by `rows` (ZIP compression in blocks of 16 scan lines, increasing line order); only the
/// current band and one block are in memory. The file appears complete or not at all.
///
/// # Errors
/// As [`write_png_rows`].
#[cfg(all(feature = "gpu", feature = "exr"))]
pub fn write_exr_rows<E: From<WriteError>>(
    path: &Path,
    (width, height): (u32, u32),
    rows: RowSource<'_, f32, E>,
) -> Result<(), E> {
    use exr::block::chunk::Chunk;
    use exr::block::writer::ChunksWriter;
    use exr::block::{BlockIndex, UncompressedBlock};
    use exr::math::Vec2;
    use exr::meta::attribute::{ChannelDescription, LineOrder, SampleType, Text};
    use exr::meta::header::Header;
    use exr::meta::BlockDescription;

    const LINES: usize = 16;
    let fail = |e: &dyn std::fmt::Display| E::from(write_error(path, e));
    let (w, h) = (width as usize, height as usize);
    // Channels sorted by name, as OpenEXR stores them: A, B, G, R.
    let channels = ["A", "B", "G", "R"]
        .map(|n| ChannelDescription::named(Text::from(n), SampleType::F32))
        .into_iter()
        .collect();
    let header = Header::new(Text::from("shade"), Vec2(w, h), channels).with_encoding(
        exr::compression::Compression::ZIP16,
        BlockDescription::ScanLines,
        LineOrder::Increasing,
    );
    let mut file = AtomicFile::create(path)?;
    let mut failure: Option<E> = None;
    let result = exr::block::write(
        std::io::BufWriter::new(&mut file),
        smallvec_of(header),
        true,
        |meta, writer| {
            let mut pending: Vec<f32> = Vec::with_capacity(w * 4 * LINES);
            let mut y = 0usize;
            let emit = |lines: &[f32],
                        y: &mut usize,
                        writer: &mut exr::block::writer::ChunkWriter<_>|
             -> exr::error::UnitResult {
                let count = lines.len() / (w * 4);
                let mut data = Vec::with_capacity(lines.len() * 4);
                for line in lines.chunks_exact(w * 4) {
                    // RGBA pixels to the A, B, G, R planes of one line.
                    for channel in [3usize, 2, 1, 0] {
                        for px in line.chunks_exact(4) {
                            data.extend_from_slice(&px[channel].to_le_bytes());
                        }
                    }
                }
                let block = UncompressedBlock {
                    index: BlockIndex {
                        layer: 0,
                        pixel_position: Vec2(0, *y),
                        pixel_size: Vec2(w, count),
                        level: Vec2(0, 0),
                    },
                    data,
                };
                let chunk: Chunk = block.compress_to_chunk(&meta.headers)?;
                writer.write_chunk(*y / LINES, chunk)?;
                *y += count;
                Ok(())
            };
            let given = rows(&mut |band: &[f32]| {
                pending.extend_from_slice(band);
                while pending.len() >= w * 4 * LINES {
                    let rest = pending.split_off(w * 4 * LINES);
                    if y + LINES > h {
                        return Err(fail(&"more rows than the image has"));
                    }
                    emit(&pending, &mut y, writer).map_err(|e| fail(&e))?;
                    pending = rest;
                }
                Ok(())
            });
            if let Err(e) = given {
                failure = Some(e);
                return Err(exr::error::Error::Aborted);
            }
            if !pending.is_empty() {
                emit(&pending, &mut y, writer)?;
            }
            if y != h {
                failure = Some(fail(&format!("{y} of {h} rows were given")));
                return Err(exr::error::Error::Aborted);
            }
            Ok(())
        },
    );
    if let Some(e) = failure {
        return Err(e);
    }
    result.map_err(|e| fail(&e))?;
    Ok(file.commit()?)
}

#[cfg(all(feature = "gpu", feature = "exr"))]
fn smallvec_of(header: exr::meta::header::Header) -> exr::meta::Headers {
    let mut headers = exr::meta::Headers::new();
    headers.push(header);
    headers
}

fn write_error(path: &Path, e: impl std::fmt::Display) -> WriteError {
    WriteError {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn failed_write_leaves_nothing_behind() {
        let scratch = tempfile::tempdir().unwrap();
        let dir = scratch.path();
        let target = dir.join("missing-folder").join("out.png");
        let img = image::RgbaImage::new(2, 2);
        assert!(matches!(write_png(&img, &target), Err(WriteError { .. })));
        let ok = dir.join("out.png");
        write_png(&img, &ok).unwrap();
        assert_eq!(image::open(&ok).unwrap().width(), 2);
        let leftovers: Vec<_> = std::fs::read_dir(dir)
            .unwrap()
            .filter_map(Result::ok)
            .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
            .collect();
        assert!(leftovers.is_empty());
    }
}
