//! What a scene or model may read and build: size [`Limits`], and the folder reads can be
//! confined to ([`confine`]). Shared by the scene reader, the importers and the renderer.

use std::path::{Path, PathBuf};

/// Bounds on what one import may read and build, so that hostile or enormous files fail with
/// [`ImportError::TooLarge`](crate::import::ImportError::TooLarge) instead of exhausting memory or time.
#[non_exhaustive]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limits {
    /// Bytes read from disk in all, over the model file, its buffers and material libraries
    /// (default 1 GiB).
    pub max_bytes: u64,
    /// Vertices created in all (default 2²⁴ ≈ 16.8 million).
    pub max_vertices: usize,
    /// Triangles drawn in all, counting every instance of a shared mesh (default 2²⁶).
    pub max_triangles: usize,
    /// Objects (mesh instances) in the scene (default 100 000).
    pub max_objects: usize,
    /// Texels of one texture, from its header before it is decoded (default 2²⁶, 8192 × 8192).
    pub max_texture_texels: u64,
    /// Bytes of a scene's shadow maps: resolution² × 4 bytes a layer, a layer per directional
    /// light or spot of cone up to 60° and six per point light or wider spot that casts shadows,
    /// plus a spare layer where the count would be 1 or a multiple of 6 (docs/shadows.md). Default
    /// 4 GiB: one spot at 16384² takes 2 GiB with its spare, a point light at 8192² 1.75 GiB.
    /// Checked before anything is allocated.
    pub max_shadow_map_bytes: u64,
}

crate::chain::chained!(const Limits {
    /// Sets [`Limits::max_bytes`].
    max_bytes: u64,
    /// Sets [`Limits::max_vertices`].
    max_vertices: usize,
    /// Sets [`Limits::max_triangles`].
    max_triangles: usize,
    /// Sets [`Limits::max_objects`].
    max_objects: usize,
    /// Sets [`Limits::max_texture_texels`].
    max_texture_texels: u64,
    /// Sets [`Limits::max_shadow_map_bytes`].
    max_shadow_map_bytes: u64,
});

impl Default for Limits {
    fn default() -> Self {
        Self {
            max_bytes: 1 << 30,
            max_vertices: 1 << 24,
            max_triangles: 1 << 26,
            max_objects: 100_000,
            max_texture_texels: 1 << 26,
            max_shadow_map_bytes: 1 << 32,
        }
    }
}

/// Why a file may not be read under a root.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Outside {
    /// The file as it was named.
    pub file: PathBuf,
    /// Where it resolves to, if it exists.
    pub resolved: Option<PathBuf>,
    /// The root it must lie in.
    pub root: PathBuf,
}

impl std::fmt::Display for Outside {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.resolved {
            Some(r) if r.as_path() != self.file.as_path() => write!(
                f,
                "{} resolves to {}, outside the root {}",
                self.file.display(),
                r.display(),
                self.root.display()
            ),
            _ => write!(
                f,
                "{} is outside the root {}",
                self.file.display(),
                self.root.display()
            ),
        }
    }
}

/// `file` resolved (symbolic links and `..` followed) if it lies inside `root`, which is
/// resolved the same way. A file that does not exist is returned as named when its folder
/// resolves inside the root, so that reading it reports the missing file itself.
///
/// ```
/// use shade::files::confine;
/// let root = std::env::current_dir().unwrap();
/// assert!(confine(&root, &root.join("Cargo.toml")).is_ok());
/// assert!(confine(&root, &root.join("../x.obj")).is_err());
/// ```
///
/// # Errors
/// [`Outside`] naming the file, where it resolves and the root.
pub fn confine(root: &Path, file: &Path) -> Result<PathBuf, Outside> {
    let outside = |resolved: Option<PathBuf>| Outside {
        file: file.to_path_buf(),
        resolved,
        root: root.to_path_buf(),
    };
    let root = root.canonicalize().map_err(|_| outside(None))?;
    let resolved = match file.canonicalize() {
        Ok(r) => r,
        Err(_) => {
            // Not there (yet): its folder decides.
            let parent = file.parent().filter(|p| !p.as_os_str().is_empty());
            let folder = parent
                .unwrap_or(Path::new("."))
                .canonicalize()
                .map_err(|_| outside(None))?;
            match file.file_name() {
                Some(name) if name != ".." => folder.join(name),
                _ => return Err(outside(None)),
            }
        }
    };
    if resolved.starts_with(&root) {
        Ok(resolved)
    } else {
        Err(outside(Some(resolved)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dot_dot_and_absolute_paths_are_caught_and_files_inside_pass() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets");
        let inside = root.join("scenes/demo.toml");
        assert_eq!(
            confine(&root, &inside).unwrap(),
            inside.canonicalize().unwrap()
        );
        let escape = root.join("scenes/../../Cargo.toml");
        let err = confine(&root, &escape).unwrap_err();
        assert!(err.to_string().contains("outside the root"), "{err}");
        assert!(err.to_string().contains("Cargo.toml"), "{err}");
        assert!(confine(&root, Path::new("/etc/passwd")).is_err());
        // A missing file inside is allowed through (reading it reports it missing).
        assert!(confine(&root, &root.join("scenes/missing.obj")).is_ok());
        assert!(confine(&root, &root.join("../missing.obj")).is_err());
    }
}
