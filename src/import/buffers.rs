//! glTF buffers: the GLB binary chunk, `data:` URIs (base64) and files relative to the model,
//! read with bounded memory and checked against their declared `byteLength`.

// Shared by the glTF and the MTL readers: a build with one of them uses only its part.
#![cfg_attr(
    not(all(feature = "gltf", feature = "obj")),
    allow(dead_code, unused_imports)
)]

use std::path::{Component, Path, PathBuf};

use super::{ImportError, Reader};

/// A buffer's bytes, or why it has none: a buffer that cannot be read is an error only when an
/// accessor that is drawn reads from it.
pub(super) type Buffer = Result<Vec<u8>, String>;

#[cfg(feature = "gltf")]
/// Loads every buffer of `doc`. `blob` is the GLB binary chunk, if any. Limits and I/O errors
/// other than a missing file fail at once.
pub(super) fn load(
    reader: &mut Reader,
    doc: &gltf::Document,
    blob: Option<&[u8]>,
) -> Result<Vec<Buffer>, ImportError> {
    let mut blob = blob;
    let mut out = Vec::new();
    for buffer in doc.buffers() {
        let i = buffer.index();
        let data: Buffer = match buffer.source() {
            gltf::buffer::Source::Bin => blob.take().map(<[u8]>::to_vec).ok_or_else(|| {
                format!(
                    "buffers[{i}] has no uri and no GLB binary chunk to refer to (none in the \
                     file, or claimed by an earlier buffer)"
                )
            }),
            gltf::buffer::Source::Uri(uri) => {
                if let Some(rest) = uri.strip_prefix("data:") {
                    decode_data_uri(rest).map_err(|e| format!("buffers[{i}].uri: {e}"))
                } else {
                    match relative_file(&reader.base(), uri) {
                        Err(e) => Err(format!("buffers[{i}].uri: {e}")),
                        Ok(file) => match reader.read(&file, &format!("buffers[{i}]")) {
                            Ok(data) => Ok(data),
                            Err(ImportError::Io { source, .. })
                                if source.kind() == std::io::ErrorKind::NotFound =>
                            {
                                Err(format!("buffers[{i}]: file {uri:?} not found"))
                            }
                            Err(e) => return Err(e),
                        },
                    }
                }
            }
        };
        let declared = buffer.length();
        let data = data.and_then(|d| {
            if d.len() < declared {
                Err(format!(
                    "buffers[{i}] declares byteLength {declared} but its data has {} bytes",
                    d.len()
                ))
            } else {
                Ok(d)
            }
        });
        out.push(data);
    }
    Ok(out)
}

/// The file a relative URI names, resolved against `base`. Absolute paths and URIs with a scheme
/// (`http:`, `file:`, ...) are refused: a model refers to files beside it.
pub(super) fn relative_file(base: &Path, uri: &str) -> Result<PathBuf, String> {
    if uri.is_empty() {
        return Err("empty URI".into());
    }
    let first_segment = uri.split(['/', '?', '#']).next().unwrap_or("");
    if let Some(colon) = first_segment.find(':') {
        return Err(format!(
            "URI scheme \"{}:\" is not supported (only data: URIs and relative paths)",
            &uri[..colon]
        ));
    }
    let decoded = percent_decode(uri)?;
    let relative = Path::new(&decoded);
    if relative.is_absolute()
        || relative
            .components()
            .any(|c| matches!(c, Component::Prefix(_) | Component::RootDir))
    {
        return Err(format!(
            "\"{decoded}\" is an absolute path (only relative paths)"
        ));
    }
    Ok(base.join(relative))
}

/// Decodes `%XX` escapes; the result must be UTF-8.
fn percent_decode(s: &str) -> Result<String, String> {
    String::from_utf8(percent_decode_bytes(s)?)
        .map_err(|_| format!("\"{s}\" is not UTF-8 once unescaped"))
}

/// Decodes `%XX` escapes into bytes.
fn percent_decode_bytes(s: &str) -> Result<Vec<u8>, String> {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = bytes
                .get(i + 1..i + 3)
                .and_then(|h| std::str::from_utf8(h).ok())
                .and_then(|h| u8::from_str_radix(h, 16).ok())
                .ok_or_else(|| format!("bad percent escape at byte {i} of \"{s}\""))?;
            out.push(hex);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    Ok(out)
}

/// The media type, whether the data is base64 (`;base64`), and the data of the part of a
/// `data:` URI after `data:`.
pub(super) fn split_data_uri(rest: &str) -> Result<(&str, bool, &str), String> {
    let (header, payload) = rest
        .split_once(',')
        .ok_or_else(|| "data: URI without a ',' before its data".to_string())?;
    Ok(match header.strip_suffix(";base64") {
        Some(mime) => (mime, true, payload),
        None => (header, false, payload),
    })
}

/// Decodes the part of a `data:` URI after `data:`: a buffer's media type must be
/// `application/octet-stream` or `application/gltf-buffer`; the data is base64 after
/// `;base64,`, else percent-encoded bytes (RFC 2397).
pub(super) fn decode_data_uri(rest: &str) -> Result<Vec<u8>, String> {
    let (mime, base64, payload) = split_data_uri(rest)?;
    if !matches!(mime, "application/octet-stream" | "application/gltf-buffer") {
        return Err(format!(
            "data: URI media type \"{mime}\" is not application/octet-stream or \
             application/gltf-buffer"
        ));
    }
    if base64 {
        base64_decode(payload)
    } else {
        percent_decode_bytes(payload)
    }
}

/// Standard base64 (RFC 4648, `+/`), with or without `=` padding; whitespace is not allowed.
pub(super) fn base64_decode(text: &str) -> Result<Vec<u8>, String> {
    let trimmed = text.trim_end_matches('=');
    if text.len() - trimmed.len() > 2 {
        return Err("base64 data with more than two '=' of padding".into());
    }
    let mut out = Vec::with_capacity(trimmed.len() / 4 * 3 + 3);
    let mut acc = 0u32;
    let mut bits = 0u32;
    for (i, c) in trimmed.bytes().enumerate() {
        let v = match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' => 62,
            b'/' => 63,
            _ => return Err(format!("invalid base64 character {:?} at {i}", c as char)),
        };
        acc = (acc << 6) | u32::from(v);
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
            acc &= (1 << bits) - 1;
        }
    }
    if bits >= 6 {
        return Err("base64 data of impossible length".into());
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_round_trips() {
        assert_eq!(base64_decode("").unwrap(), b"");
        assert_eq!(base64_decode("Zg==").unwrap(), b"f");
        assert_eq!(base64_decode("Zm8=").unwrap(), b"fo");
        assert_eq!(base64_decode("Zm9v").unwrap(), b"foo");
        assert_eq!(base64_decode("Zm9vYg").unwrap(), b"foob");
        assert!(base64_decode("Zm9v!").is_err());
        assert!(base64_decode("Z").is_err());
        assert!(base64_decode("Zg===").is_err());
    }

    #[test]
    fn data_uris_need_a_buffer_media_type_and_base64() {
        assert_eq!(
            decode_data_uri("application/octet-stream;base64,Zm9v").unwrap(),
            b"foo"
        );
        assert_eq!(
            decode_data_uri("application/gltf-buffer;base64,Zm9v").unwrap(),
            b"foo"
        );
        assert!(decode_data_uri("image/png;base64,Zm9v").is_err());
        assert_eq!(
            decode_data_uri("application/gltf-buffer,a%00b").unwrap(),
            b"a\0b"
        );
        assert!(decode_data_uri("application/octet-stream;base64").is_err());
    }

    #[test]
    fn uris_resolve_relative_to_the_model_only() {
        let base = Path::new("models");
        assert_eq!(
            relative_file(base, "Box%20With%20Spaces.bin").unwrap(),
            Path::new("models/Box With Spaces.bin")
        );
        assert_eq!(
            relative_file(base, "sub/a.bin").unwrap(),
            Path::new("models/sub/a.bin")
        );
        assert!(relative_file(base, "http://example.com/a.bin").is_err());
        assert!(relative_file(base, "file:///etc/passwd").is_err());
        assert!(relative_file(base, "/etc/passwd").is_err());
        assert!(relative_file(base, "%2Fetc%2Fpasswd").is_err());
        assert!(relative_file(base, "a%zz.bin").is_err());
        assert!(relative_file(base, "a%ff.bin").is_err());
        assert!(relative_file(base, "").is_err());
        assert!(relative_file(base, "::").is_err());
        assert!(relative_file(base, "C:/x.bin").is_err());
        assert!(relative_file(base, "dir/a:b.bin").is_ok());
    }
}
