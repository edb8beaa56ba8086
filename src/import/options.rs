//! What a caller chooses about an import: limits and root, the image size the camera is framed
//! for, which glTF scene and camera, and whether a part of the file that is read but not drawn
//! is an error; and the one place where those parts are said ([`Dropped`]).

use std::path::PathBuf;

use super::{ImportError, Limits};

/// Options of [`load_scene_with`](super::load_scene_with).
#[non_exhaustive]
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct ImportOptions {
    /// Size bounds.
    pub limits: Limits,
    /// With a root, every file the import reads (the model, its buffers, material libraries
    /// and images) must resolve inside this folder once `..` and symbolic links are followed,
    /// or the import fails with [`ImportError::OutsideRoot`]. Without one (the default), files
    /// are read wherever the model names them: relative to it, and `..` may leave its folder.
    pub root: Option<PathBuf>,
    /// Image width to frame the camera for; `None`: 640, or from the file camera's aspect ratio
    /// and the height.
    pub width: Option<u32>,
    /// Image height to frame the camera for; `None`: 480, or from the file camera's aspect ratio
    /// and the width.
    pub height: Option<u32>,
    /// Every light of the scene (the file's, or the default rig) casts shadows. Default false:
    /// imports leave shadows off.
    pub shadows: bool,
    /// Which of a glTF file's scenes is drawn: `None`, its default scene (or the first).
    pub scene: Option<usize>,
    /// Which camera the image is seen with.
    pub camera: CameraChoice,
    /// Parts of the file that are read but not drawn ([`ImportError::Dropped`]) are an error,
    /// not a warning.
    pub strict: bool,
}

crate::chain::chained!(ImportOptions {
    /// Sets [`ImportOptions::limits`].
    limits: Limits,
    /// Sets [`ImportOptions::root`].
    root: Option<PathBuf>,
    /// Sets [`ImportOptions::width`].
    width: Option<u32>,
    /// Sets [`ImportOptions::height`].
    height: Option<u32>,
    /// Sets [`ImportOptions::shadows`].
    shadows: bool,
    /// Sets [`ImportOptions::scene`].
    scene: Option<usize>,
    /// Sets [`ImportOptions::camera`].
    camera: CameraChoice,
    /// Sets [`ImportOptions::strict`].
    strict: bool,
});

/// The camera an imported scene is seen with.
#[non_exhaustive]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CameraChoice {
    /// The file's first perspective camera in the drawn scene, or a camera framing the model
    /// where it has none.
    #[default]
    First,
    /// glTF `cameras[i]`, placed by the first node of the drawn scene that uses it; an error
    /// where no node does or it is not perspective.
    Index(usize),
    /// A camera framing the model, as if the file had none.
    Auto,
}

impl CameraChoice {
    /// Parses `auto` or a camera index, as `--camera` takes them.
    #[must_use]
    pub fn parse(text: &str) -> Option<Self> {
        match text {
            "auto" => Some(Self::Auto),
            n => n.parse().ok().map(Self::Index),
        }
    }
}

/// The parts of one file that are read but not drawn, each said once.
#[derive(Debug, Default)]
pub(crate) struct Dropped(Vec<String>);

impl Dropped {
    /// Notes `what` (said once however often it is noted).
    pub(crate) fn note(&mut self, what: String) {
        if !self.0.contains(&what) {
            self.0.push(what);
        }
    }

    /// Warns of each part, naming the file; with `strict`, [`ImportError::Dropped`] instead.
    pub(crate) fn report(self, path: &std::path::Path, strict: bool) -> Result<(), ImportError> {
        if strict && !self.0.is_empty() {
            return Err(ImportError::Dropped {
                path: path.to_path_buf(),
                features: self.0,
            });
        }
        for what in &self.0 {
            log::warn!("{}: not drawn: {what}", path.display());
        }
        Ok(())
    }
}
