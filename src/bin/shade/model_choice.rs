//! What `shade render` is asked about a model file: its glTF scene and camera, strictness and
//! samples per pixel, with the parsers of their flags.

use std::path::Path;

use anyhow::{bail, Result};
use shade::import::CameraChoice;

use crate::exit;

/// `--samples`: 1 or 4.
pub fn parse_samples(text: &str) -> Result<u32, String> {
    match text {
        "1" => Ok(1),
        "4" => Ok(4),
        _ => Err(format!(
            "`{text}` samples: 1 or 4 (the counts every device has)"
        )),
    }
}

/// `--camera`: `auto` or an index.
pub fn parse_camera(text: &str) -> Result<CameraChoice, String> {
    CameraChoice::parse(text)
        .ok_or_else(|| format!("`{text}` is neither `auto` nor a camera index (0, 1, ...)"))
}

/// How model files are read: the scene and camera asked for, and whether a part that is not
/// drawn is an error.
#[derive(Clone, Copy, Default)]
pub struct ModelChoice {
    /// `--scene N`.
    pub scene: Option<usize>,
    /// `--camera N|auto`.
    pub camera: CameraChoice,
    /// `--strict`.
    pub strict: bool,
}

impl ModelChoice {
    /// Refuses choices the input cannot take: `--scene` and `--camera N` need a glTF file,
    /// `--camera auto` a model file.
    pub fn check(&self, path: Option<&Path>) -> Result<()> {
        let gltf = path.is_some_and(|p| matches!(extension(p).as_deref(), Some("gltf" | "glb")));
        let asked = [
            (self.scene.is_some(), "--scene"),
            (matches!(self.camera, CameraChoice::Index(_)), "--camera N"),
            (
                self.camera == CameraChoice::Auto && !path.is_some_and(is_model),
                "--camera auto",
            ),
        ];
        if let Some((_, flag)) = asked.iter().find(|(on, _)| *on && !gltf) {
            let what = path.map_or("the built-in demo".to_string(), |p| p.display().to_string());
            bail!(exit::BadInput(format!(
            "{flag} chooses among a glTF file's scenes and cameras; {what} is not a .gltf or .glb file"
        )));
        }
        Ok(())
    }
}

/// Whether `path` names a model file rather than a scene file.
pub fn is_model(path: &Path) -> bool {
    matches!(extension(path).as_deref(), Some("gltf" | "glb" | "obj"))
}

pub fn extension(path: &Path) -> Option<String> {
    path.extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
}
