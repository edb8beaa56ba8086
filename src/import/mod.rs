//! Model files (.obj with .mtl, .gltf, .glb) read into whole [`Scene`]s ([`load_scene`]) or into
//! one merged [`Mesh`] ([`load_file`], what `[[object]] mesh = "file"` in scene files uses).
//!
//! The mappings from the files' materials, lights and cameras to shade's model are written down
//! in `docs/models.md`; the functions that implement them are public here
//! ([`phong_from_metallic_roughness`], [`phong_from_mtl`], [`exponent_from_roughness`]).
//!
//! Every file is untrusted: reading is bounded in bytes, vertices, triangles and objects by
//! [`Limits`], every index and byte range is checked before it is used, node graphs are walked
//! without recursion and refused when cyclic, and a panic inside a dependency (or in this module)
//! is caught and returned as [`ImportError::Panicked`]. Every error names the file.
//!
//! ```
//! let err = shade::import::load_scene("no/such/model.glb".as_ref()).unwrap_err();
//! assert!(err.to_string().contains("model.glb"));
//! ```

#[cfg(feature = "gltf")]
mod accessor;
#[cfg(any(feature = "gltf", feature = "obj"))]
mod buffers;
mod framing;
#[cfg(feature = "gltf")]
mod glb;
#[cfg(feature = "gltf")]
mod gltf_file;
#[cfg(feature = "gltf")]
mod gltf_material;
#[cfg(feature = "gltf")]
mod gltf_nodes;
#[cfg(feature = "gltf")]
mod gltf_primitive;
mod materials;
mod merge;
#[cfg(any(feature = "gltf", feature = "obj"))]
mod model_maps;
#[cfg(feature = "obj")]
mod obj;
mod options;

use std::io::Read;
use std::path::{Path, PathBuf};

use crate::mesh::Mesh;
use crate::scene::Scene;

pub use crate::files::{confine, Limits, Outside};
pub use framing::{
    default_light_rig, frame_camera, DEFAULT_AMBIENT, FILE_LIGHTS_AMBIENT, RIG_WHITE_PEAK,
};
pub use materials::{exponent_from_roughness, phong_from_metallic_roughness, phong_from_mtl};
pub use merge::merge_scene;
pub use options::{CameraChoice, ImportOptions};

/// What can go wrong reading a model file. Every message starts with the file's path.
#[non_exhaustive]
#[derive(Debug, thiserror::Error)]
pub enum ImportError {
    /// The file's extension is not one shade reads.
    #[error("{}: unsupported model format (expected .obj, .gltf or .glb)", path.display())]
    Unsupported {
        /// The file.
        path: PathBuf,
    },
    /// The file's format is one shade reads, but this build leaves its reader out: the crate
    /// was built without the named cargo feature (`gltf` for .gltf and .glb, `obj` for .obj).
    #[error("{}: this build of shade reads no {format} files (enable the cargo feature `{feature}`)", path.display())]
    FeatureOff {
        /// The file.
        path: PathBuf,
        /// The format's name.
        format: &'static str,
        /// The cargo feature that reads it.
        feature: &'static str,
    },
    /// The file (or a file it refers to) could not be read.
    #[error("{}: {what}: {source}", path.display())]
    Io {
        /// The model file.
        path: PathBuf,
        /// What was being read (the file itself, or a buffer or material library it names).
        what: String,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// The file could not be parsed (not JSON, not GLB, not OBJ, truncated, ...).
    #[error("{}: {message}", path.display())]
    Parse {
        /// The file.
        path: PathBuf,
        /// What the reader said.
        message: String,
    },
    /// The file parsed but its contents are invalid (index out of range, cyclic nodes, an
    /// accessor past the end of its buffer, nothing to draw, ...).
    #[error("{}: {message}", path.display())]
    Invalid {
        /// The file.
        path: PathBuf,
        /// What is wrong, with the glTF JSON path or OBJ element where there is one.
        message: String,
    },
    /// The file is larger than [`Limits`] allow (bytes, vertices, triangles or objects).
    #[error("{}: {message}", path.display())]
    TooLarge {
        /// The file.
        path: PathBuf,
        /// Which limit, its value and what the file asks for.
        message: String,
    },
    /// A file the model names (or the model itself) lies outside the root reads are confined
    /// to ([`ImportOptions::root`]).
    #[error("{}: {outside}", path.display())]
    OutsideRoot {
        /// The model file.
        path: PathBuf,
        /// The file, where it resolves, and the root.
        outside: Outside,
    },
    /// The file has parts that shade reads but does not draw (occlusion maps, skins,
    /// animations, `KHR_materials_*` extensions, ...), and the import was
    /// [strict](ImportOptions::strict). Without `strict` each is a warning.
    #[error("{}: read but not drawn (strict): {}", path.display(), features.join("; "))]
    Dropped {
        /// The file.
        path: PathBuf,
        /// Each part, as the warning says it.
        features: Vec<String>,
    },
    /// A reader panicked on the file; the panic was caught.
    #[error("{}: the model reader failed on this file (a bug in it, caught): {message}", path.display())]
    Panicked {
        /// The file.
        path: PathBuf,
        /// The panic's message.
        message: String,
    },
}

impl ImportError {
    /// The model file the error is about.
    #[must_use]
    pub fn path(&self) -> &Path {
        match self {
            ImportError::Unsupported { path }
            | ImportError::FeatureOff { path, .. }
            | ImportError::Io { path, .. }
            | ImportError::Parse { path, .. }
            | ImportError::Invalid { path, .. }
            | ImportError::TooLarge { path, .. }
            | ImportError::OutsideRoot { path, .. }
            | ImportError::Dropped { path, .. }
            | ImportError::Panicked { path, .. } => path,
        }
    }
}

/// Reads a model file into a whole scene: one object per glTF primitive instance or OBJ
/// group/material, its materials, its lights (or a default rig), its camera (or one framing the
/// model) and image size defaults. See `docs/models.md` for the mappings.
///
/// # Errors
/// [`ImportError`] naming the file and the problem.
pub fn load_scene(path: &Path) -> Result<Scene, ImportError> {
    load_scene_with(path, &ImportOptions::default())
}

/// [`load_scene`] with explicit limits and image size.
///
/// ```
/// use shade::import::{load_scene_with, ImportOptions, Limits};
/// let options = ImportOptions::default().limits(Limits::default().max_bytes(10));
/// let path = std::path::Path::new("tests/data/khronos-sample-assets/Box/glTF-Binary/Box.glb");
/// let err = load_scene_with(path, &options).unwrap_err();
/// assert!(matches!(err, shade::import::ImportError::TooLarge { .. }), "{err}");
/// ```
///
/// # Errors
/// [`ImportError`] naming the file and the problem.
// With no reader built in, `Format` has no value and the body after it cannot run.
#[cfg_attr(
    not(any(feature = "gltf", feature = "obj")),
    allow(unreachable_code, unused_mut, unused_variables)
)]
pub fn load_scene_with(path: &Path, options: &ImportOptions) -> Result<Scene, ImportError> {
    let format = Format::of(path)?;
    guarded(path, || {
        let mut reader = Reader::new(path, options);
        let imported = match format {
            #[cfg(feature = "obj")]
            Format::Obj => obj::load(&mut reader)?,
            #[cfg(feature = "gltf")]
            Format::Gltf => gltf_file::load(&mut reader)?,
        };
        std::mem::take(&mut reader.dropped).report(path, options.strict)?;
        let mut scene = framing::finish(&reader, imported, options)?;
        if options.shadows {
            scene.lights = scene.lights.iter().map(|l| l.shadowed(true)).collect();
        }
        Ok(scene)
    })
}

/// The mesh of `source` as `scene` holds it: a built-in shape built, an in-memory mesh borrowed
/// (unchecked), a model file read within the scene's limits and root. The renderer and
/// [`occluders`] both load meshes through it.
///
/// # Errors
/// [`ImportError`] for a model file that cannot be read.
pub(crate) fn mesh_of<'a>(
    source: &'a crate::scene::MeshSource,
    scene: &Scene,
) -> Result<std::borrow::Cow<'a, Mesh>, ImportError> {
    use crate::scene::MeshSource;
    use std::borrow::Cow;
    Ok(match source {
        MeshSource::Builtin { shape, segments } => Cow::Owned(Mesh::builtin(*shape, *segments)),
        MeshSource::Shared(m) => Cow::Borrowed(&*m.0),
        MeshSource::File(path) => {
            let options = ImportOptions::default()
                .limits(scene.limits)
                .root(scene.root.clone());
            Cow::Owned(load_file_with(path, &options)?)
        }
    })
}

/// The triangles of every object of `scene` (built-in, in-memory and model-file meshes), for
/// the reference's shadow rays ([`Occluders`](crate::lighting::Occluders)); model files are read
/// within the scene's limits and root.
///
/// # Errors
/// [`ImportError`] for a model file that cannot be read.
pub fn occluders(scene: &Scene) -> Result<crate::lighting::Occluders, ImportError> {
    let mut meshes = Vec::with_capacity(scene.objects.len());
    for o in &scene.objects {
        meshes.push((mesh_of(&o.mesh, scene)?, o.transform.matrix()));
    }
    Ok(crate::lighting::Occluders::new(
        meshes.iter().map(|(m, t)| (&**m, *t)),
    ))
}

/// Reads every polygon of a model file into one mesh in the file's world space (node transforms
/// baked in, normals carried by the cofactor matrix, winding flipped under mirroring transforms).
/// Vertex colours are kept (white where a part has none); materials, lights and cameras are not.
///
/// # Errors
/// [`ImportError`] naming the file and the problem.
pub fn load_file(path: &Path) -> Result<Mesh, ImportError> {
    load_file_with(path, &ImportOptions::default())
}

/// [`load_file`] within `options`' limits and root.
///
/// # Errors
/// [`ImportError`] naming the file and the problem.
pub fn load_file_with(path: &Path, options: &ImportOptions) -> Result<Mesh, ImportError> {
    let scene = load_scene_with(path, options)?;
    guarded(path, || {
        let mesh = merge_scene(&scene).map_err(|message| ImportError::Invalid {
            path: path.to_path_buf(),
            message,
        })?;
        mesh.validate().map_err(|e| ImportError::Invalid {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        Ok(mesh)
    })
}

/// The two families of files (each only where its reader is built in).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Format {
    #[cfg(feature = "obj")]
    Obj,
    #[cfg(feature = "gltf")]
    Gltf,
}

impl Format {
    fn of(path: &Path) -> Result<Self, ImportError> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        #[cfg(not(all(feature = "obj", feature = "gltf")))]
        let off = |format, feature| ImportError::FeatureOff {
            path: path.to_path_buf(),
            format,
            feature,
        };
        match ext.as_deref() {
            #[cfg(feature = "obj")]
            Some("obj") => Ok(Format::Obj),
            #[cfg(feature = "gltf")]
            Some("gltf" | "glb") => Ok(Format::Gltf),
            #[cfg(not(feature = "obj"))]
            Some("obj") => Err(off("OBJ", "obj")),
            #[cfg(not(feature = "gltf"))]
            Some("gltf" | "glb") => Err(off("glTF", "gltf")),
            _ => Err(ImportError::Unsupported {
                path: path.to_path_buf(),
            }),
        }
    }
}

/// What a format reader hands to [`framing::finish`].
pub(crate) struct Imported {
    /// Objects, materials (index 0 is the default material) and, where the file has them,
    /// lights; camera and image are still the defaults.
    pub scene: Scene,
    /// The file's camera, with the aspect ratio it asks for; an infinite `far` is replaced by
    /// one from the model's bounds.
    pub camera: Option<(crate::scene::Camera, Option<f64>)>,
    /// The file's lights, in its own units.
    pub lights: Vec<framing::FileLight>,
}

/// The file being imported and the running totals checked against [`Limits`].
// A build with one reader (or none) leaves some of the running totals unread.
#[cfg_attr(not(all(feature = "gltf", feature = "obj")), allow(dead_code))]
pub(crate) struct Reader {
    pub path: PathBuf,
    pub limits: Limits,
    pub root: Option<PathBuf>,
    /// Which scene and camera were asked for.
    pub choice: (Option<usize>, CameraChoice),
    dropped: options::Dropped,
    bytes: u64,
    vertices: usize,
    triangles: usize,
    objects: usize,
}

#[cfg_attr(not(all(feature = "gltf", feature = "obj")), allow(dead_code))]
impl Reader {
    fn new(path: &Path, options: &ImportOptions) -> Self {
        Self {
            path: path.to_path_buf(),
            limits: options.limits,
            root: options.root.clone(),
            choice: (options.scene, options.camera),
            dropped: options::Dropped::default(),
            bytes: 0,
            vertices: 0,
            triangles: 0,
            objects: 0,
        }
    }

    /// Notes a part of the file that is read but not drawn: said once per file, after the
    /// import (an error when it is strict).
    pub fn dropped(&mut self, what: impl Into<String>) {
        self.dropped.note(what.into());
    }

    /// The folder that relative references are resolved against.
    pub fn base(&self) -> PathBuf {
        self.path
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_default()
    }

    pub fn invalid(&self, message: impl Into<String>) -> ImportError {
        ImportError::Invalid {
            path: self.path.clone(),
            message: message.into(),
        }
    }

    pub fn parse_error(&self, message: impl Into<String>) -> ImportError {
        ImportError::Parse {
            path: self.path.clone(),
            message: message.into(),
        }
    }

    pub fn too_large(&self, message: impl Into<String>) -> ImportError {
        ImportError::TooLarge {
            path: self.path.clone(),
            message: message.into(),
        }
    }

    /// Reads `file` (the model itself or a file it names, described by `what`), counting its
    /// bytes against [`Limits::max_bytes`]; never reads more than the limit allows, even from a
    /// file that grows or a device that never ends.
    pub fn read(&mut self, file: &Path, what: &str) -> Result<Vec<u8>, ImportError> {
        self.confined(file)?;
        let io = |source| ImportError::Io {
            path: self.path.clone(),
            what: if file == self.path {
                "cannot read the file".to_string()
            } else {
                format!("{what} {}", file.display())
            },
            source,
        };
        let handle = std::fs::File::open(file).map_err(io)?;
        let left = self.limits.max_bytes.saturating_sub(self.bytes);
        let declared = handle.metadata().map(|m| m.len()).unwrap_or(0);
        if declared > left {
            return Err(self.too_large(format!(
                "{what} {} has {declared} bytes, more than the {} bytes left of the limit of {}",
                file.display(),
                left,
                self.limits.max_bytes
            )));
        }
        let mut data = Vec::with_capacity(usize::try_from(declared).unwrap_or(0));
        handle
            .take(left.saturating_add(1))
            .read_to_end(&mut data)
            .map_err(io)?;
        if data.len() as u64 > left {
            return Err(self.too_large(format!(
                "{what} {} has more than the {left} bytes left of the limit of {}",
                file.display(),
                self.limits.max_bytes
            )));
        }
        self.bytes += data.len() as u64;
        Ok(data)
    }

    /// `Err` if there is a root and `file` does not lie in it.
    pub fn confined(&self, file: &Path) -> Result<(), ImportError> {
        match &self.root {
            Some(root) => {
                confine(root, file)
                    .map(|_| ())
                    .map_err(|outside| ImportError::OutsideRoot {
                        path: self.path.clone(),
                        outside,
                    })
            }
            None => Ok(()),
        }
    }

    /// Counts `n` bytes read elsewhere against [`Limits::max_bytes`].
    pub fn bytes_read(&mut self, n: u64) -> Result<(), ImportError> {
        self.bytes = self.bytes.saturating_add(n);
        if self.bytes > self.limits.max_bytes {
            return Err(self.too_large(format!(
                "more than {} bytes read (Limits::max_bytes)",
                self.limits.max_bytes
            )));
        }
        Ok(())
    }

    /// Counts `n` new vertices against [`Limits::max_vertices`].
    pub fn add_vertices(&mut self, n: usize) -> Result<(), ImportError> {
        self.vertices = self.vertices.saturating_add(n);
        if self.vertices > self.limits.max_vertices {
            return Err(self.too_large(format!(
                "more than {} vertices (Limits::max_vertices)",
                self.limits.max_vertices
            )));
        }
        Ok(())
    }

    /// Counts one more object drawing `triangles` triangles against [`Limits::max_objects`] and
    /// [`Limits::max_triangles`].
    pub fn add_object(&mut self, triangles: usize) -> Result<(), ImportError> {
        self.objects += 1;
        self.triangles = self.triangles.saturating_add(triangles);
        if self.objects > self.limits.max_objects {
            return Err(self.too_large(format!(
                "more than {} objects (Limits::max_objects)",
                self.limits.max_objects
            )));
        }
        if self.triangles > self.limits.max_triangles {
            return Err(self.too_large(format!(
                "more than {} triangles drawn (Limits::max_triangles)",
                self.limits.max_triangles
            )));
        }
        Ok(())
    }
}

/// Runs `f`, turning a panic inside it (in a dependency or here) into [`ImportError::Panicked`].
fn guarded<T>(path: &Path, f: impl FnOnce() -> Result<T, ImportError>) -> Result<T, ImportError> {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)) {
        Ok(result) => result,
        Err(payload) => {
            let message = payload
                .downcast_ref::<&str>()
                .map(|s| (*s).to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "a panic without a message".to_string());
            Err(ImportError::Panicked {
                path: path.to_path_buf(),
                message,
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn panics_become_errors_naming_the_file() {
        let err = guarded::<()>(Path::new("x.glb"), || panic!("boom {}", 7)).unwrap_err();
        assert!(matches!(err, ImportError::Panicked { .. }));
        assert!(err.to_string().starts_with("x.glb: "), "{err}");
        assert!(err.to_string().contains("boom 7"), "{err}");
    }

    #[test]
    fn unknown_extensions_are_refused() {
        let err = load_scene(Path::new("model.stl")).unwrap_err();
        assert!(matches!(err, ImportError::Unsupported { .. }), "{err}");
        assert_eq!(err.path(), Path::new("model.stl"));
    }
}

/// A build without a reader names the feature that has it (run by CI's no-feature unit tests).
#[cfg(all(test, not(feature = "gltf"), not(feature = "obj")))]
mod without_readers {
    use super::*;

    #[test]
    fn a_model_file_names_the_feature_that_reads_it() {
        for (file, feature) in [("m.glb", "gltf"), ("m.gltf", "gltf"), ("m.obj", "obj")] {
            let err = load_scene(Path::new(file)).unwrap_err();
            assert!(
                matches!(err, ImportError::FeatureOff { feature: f, .. } if f == feature),
                "{err}"
            );
            let text = err.to_string();
            assert!(
                text.starts_with(file) && text.contains(&format!("`{feature}`")),
                "{text}"
            );
        }
        assert!(matches!(
            load_scene(Path::new("m.stl")),
            Err(ImportError::Unsupported { .. })
        ));
    }
}
