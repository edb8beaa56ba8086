//! Where a case's reference lives, and what rendered it.
//!
//! A reference is `<dir>/<name>.png`, or a per-backend variant `<dir>/<name>@<backend>.png`
//! (`cube@gl.png`) that a run on that backend uses instead when it exists. Beside each one a
//! sidecar `<name>.png.json` ([`Provenance`]) records the adapter and backend that rendered it,
//! so that a bless or an accept from another backend writes its own variant instead of
//! overwriting the reference of the first, and one from another adapter on the same backend is
//! refused unless forced.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::error::GoldenError;

/// What rendered a reference, as its sidecar `<reference>.json` records it.
#[non_exhaustive]
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Provenance {
    /// The adapter, as [`HeadlessGpu::describe`](crate::gpu::HeadlessGpu) gives it (name,
    /// backend, type and driver).
    pub adapter: Option<String>,
    /// The wgpu backend in lower case (`vulkan`, `gl`, …).
    pub backend: Option<String>,
    /// How it was written: `bless` or `accept`.
    pub written_by: String,
    /// The version of shade that wrote it.
    pub shade: String,
}

impl Provenance {
    /// A record for a reference written now by `written_by` from a render on `adapter`/`backend`.
    #[must_use]
    pub fn new(adapter: Option<String>, backend: Option<String>, written_by: &str) -> Provenance {
        Provenance {
            adapter,
            backend,
            written_by: written_by.to_owned(),
            shade: env!("CARGO_PKG_VERSION").to_owned(),
        }
    }

    /// The sidecar of `reference`: `<reference>.json`.
    #[must_use]
    pub fn path_of(reference: &Path) -> PathBuf {
        let mut name = reference.as_os_str().to_owned();
        name.push(".json");
        PathBuf::from(name)
    }

    /// The sidecar of `reference`, `None` when it has none.
    ///
    /// # Errors
    ///
    /// When it exists but cannot be read or is not a sidecar.
    pub fn read(reference: &Path) -> Result<Option<Provenance>, GoldenError> {
        let path = Self::path_of(reference);
        match std::fs::read_to_string(&path) {
            Ok(text) => serde_json::from_str(&text)
                .map(Some)
                .map_err(|e| GoldenError::Decode {
                    path,
                    message: format!("not a reference's sidecar: {e}"),
                }),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
            Err(e) => Err(GoldenError::io(&path, e)),
        }
    }

    /// Writes the sidecar of `reference`.
    pub(crate) fn write(&self, reference: &Path) -> Result<(), GoldenError> {
        let path = Self::path_of(reference);
        let mut json = serde_json::to_vec_pretty(self)
            .map_err(|e| GoldenError::io(&path, std::io::Error::other(e.to_string())))?;
        json.push(b'\n');
        crate::output::write_atomically(&path, &json)
            .map_err(|e| GoldenError::io(&path, std::io::Error::other(e.to_string())))
    }
}

/// The references of one folder, seen from a run on one backend.
#[derive(Debug, Clone)]
pub(crate) struct References<'a> {
    pub(crate) dir: &'a Path,
    pub(crate) backend: Option<&'a str>,
}

impl References<'_> {
    /// `<dir>/<name>.png`.
    pub(crate) fn base(&self, name: &str) -> PathBuf {
        self.dir.join(format!("{name}.png"))
    }

    /// `<dir>/<name>@<backend>.png`, where the run's backend is known.
    pub(crate) fn variant(&self, name: &str) -> Option<PathBuf> {
        self.backend
            .map(|b| self.dir.join(format!("{name}@{b}.png")))
    }

    /// The reference a check compares with: the run's variant where it exists, else the base.
    pub(crate) fn used(&self, name: &str) -> PathBuf {
        self.variant(name)
            .filter(|v| v.is_file())
            .unwrap_or_else(|| self.base(name))
    }

    /// Where a bless or accept writes: the variant where it exists; else the base, unless the
    /// base was rendered on another backend (its sidecar says so), when it is the variant.
    pub(crate) fn target(&self, name: &str) -> Result<PathBuf, GoldenError> {
        let (base, Some(variant)) = (self.base(name), self.variant(name)) else {
            return Ok(self.base(name));
        };
        if variant.is_file() || !base.is_file() {
            return Ok(if variant.is_file() { variant } else { base });
        }
        let other = Provenance::read(&base)?
            .and_then(|p| p.backend)
            .is_some_and(|b| Some(b.as_str()) != self.backend);
        Ok(if other { variant } else { base })
    }
}

/// Whether `file` (a name in a reference folder) belongs to the case `name`: its reference,
/// a variant, or a sidecar of either (`.png.json`, `.check.toml`).
#[must_use]
pub fn belongs_to(file: &str, name: &str) -> bool {
    let Some(rest) = file.strip_prefix(name) else {
        return false;
    };
    let rest = match rest.strip_prefix('@') {
        Some(variant) => match variant.find('.') {
            Some(dot) if dot > 0 => &variant[dot..],
            _ => return false,
        },
        None => rest,
    };
    matches!(rest, ".png" | ".png.json" | ".check.toml")
}

/// The case a reference folder's `file` belongs to, if it is one of a case's files.
#[must_use]
pub fn case_of(file: &str) -> Option<&str> {
    let stem = [".png.json", ".check.toml", ".png"]
        .iter()
        .find_map(|suffix| file.strip_suffix(suffix))?;
    let name = stem.split_once('@').map_or(stem, |(name, _)| name);
    (!name.is_empty()).then_some(name)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::golden::test_util::TempDir;

    #[test]
    fn files_are_told_apart_by_case() {
        assert!(belongs_to("cube.png", "cube"));
        assert!(belongs_to("cube@gl.png", "cube"));
        assert!(belongs_to("cube@gl.png.json", "cube"));
        assert!(belongs_to("cube.check.toml", "cube"));
        assert!(!belongs_to("cube-2.png", "cube"));
        assert!(!belongs_to("cube@.png", "cube"));
        assert!(!belongs_to("cube.jpg", "cube"));
        assert_eq!(case_of("cube@gl.png.json"), Some("cube"));
        assert_eq!(case_of("a.b.png"), Some("a.b"));
        assert_eq!(case_of("notes.txt"), None);
    }

    #[test]
    fn a_run_on_another_backend_writes_its_own_variant() {
        let dir = TempDir::new("refs");
        let gl = References {
            dir: &dir.0,
            backend: Some("gl"),
        };
        // No reference at all: the base.
        assert_eq!(gl.target("cube").unwrap(), dir.0.join("cube.png"));
        // A base from Vulkan: GL writes its variant, Vulkan the base.
        std::fs::write(dir.0.join("cube.png"), b"png").unwrap();
        Provenance::new(Some("lavapipe".into()), Some("vulkan".into()), "bless")
            .write(&dir.0.join("cube.png"))
            .unwrap();
        assert_eq!(gl.target("cube").unwrap(), dir.0.join("cube@gl.png"));
        assert_eq!(gl.used("cube"), dir.0.join("cube.png"));
        let vulkan = References {
            backend: Some("vulkan"),
            ..gl.clone()
        };
        assert_eq!(vulkan.target("cube").unwrap(), dir.0.join("cube.png"));
        // Once the variant exists, GL compares with it.
        std::fs::write(dir.0.join("cube@gl.png"), b"png").unwrap();
        assert_eq!(gl.used("cube"), dir.0.join("cube@gl.png"));
        assert_eq!(vulkan.used("cube"), dir.0.join("cube.png"));
    }
}
