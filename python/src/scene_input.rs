//! A scene from Python: a file path, TOML text, or a dict with the keys of a scene file
//! (turned into TOML text, then read by the library's own scene reader, so every rule and every
//! message is the file's), with the options that override size and shading mode.

use std::path::{Path, PathBuf};

use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use shade::scene::ShadingMode;
use shade::{RenderError, Scene};

use crate::{GpuError, SceneError};

/// Where a scene comes from.
pub(crate) enum Source {
    /// A scene file.
    Path(PathBuf),
    /// TOML text.
    Toml(String),
    /// A dict, as the TOML text it stands for.
    Table(String),
}

/// The name a TOML string goes by in errors; relative mesh paths are read from the current
/// folder.
const TOML_NAME: &str = "<toml string>";
/// The name a dict goes by.
const TABLE_NAME: &str = "<dict>";

impl Source {
    /// `kind` (`path`, `toml`, `table`) and its value, as `shade_render` passes them.
    pub(crate) fn new(kind: &str, value: &Bound<'_, PyAny>) -> PyResult<Source> {
        match kind {
            "path" => Ok(Source::Path(value.extract()?)),
            "toml" => Ok(Source::Toml(value.extract()?)),
            "table" => {
                let dict = value
                    .cast::<PyDict>()
                    .map_err(|_| PyTypeError::new_err("a scene table must be a dict"))?;
                let table = table(dict, "")?;
                let text = toml::to_string(&table).map_err(|e| {
                    PyValueError::new_err(format!("the dict cannot be written as TOML: {e}"))
                })?;
                Ok(Source::Table(text))
            }
            other => Err(PyValueError::new_err(format!(
                "unknown scene kind `{other}` (path, toml or table)"
            ))),
        }
    }

    /// The scene, read and validated by the library, with the overrides applied (as
    /// `shade render --width --height --mode` does).
    pub(crate) fn scene(
        &self,
        width: Option<u32>,
        height: Option<u32>,
        mode: Option<&str>,
    ) -> PyResult<Scene> {
        let read = match self {
            Source::Path(path) => Scene::load(path),
            Source::Toml(text) => shade::scene::parse_scene(text, Path::new(TOML_NAME)),
            Source::Table(text) => shade::scene::parse_scene(text, Path::new(TABLE_NAME)),
        };
        let mut scene = read.map_err(|e| self.scene_error(&e))?;
        if let Some(w) = width {
            scene.image.width = w;
        }
        if let Some(h) = height {
            scene.image.height = h;
        }
        if let Some(name) = mode {
            let mode = ShadingMode::from_name(name).ok_or_else(|| {
                let names: Vec<&str> = ShadingMode::ALL.iter().map(|m| m.name()).collect();
                PyValueError::new_err(format!(
                    "mode `{name}`: must be one of {}",
                    names.join(", ")
                ))
            })?;
            scene.shading.mode = mode;
            for object in &mut scene.objects {
                object.shading = None;
            }
        }
        if width.is_some() || height.is_some() {
            scene.validate().map_err(|e| self.scene_error(&e))?;
        }
        Ok(scene)
    }

    /// The exception for a bad scene: the library's message, as the CLI prints it. A dict has
    /// no lines of its own, so its message leaves out the line and column of the TOML text it
    /// was turned into and names the key and the range alone.
    pub(crate) fn scene_error(&self, e: &shade::SceneError) -> PyErr {
        match (self, e) {
            (Source::Table(_), shade::SceneError::Invalid { key, message, .. }) => {
                SceneError::new_err(format!("{TABLE_NAME}: `{key}`: {message}"))
            }
            _ => SceneError::new_err(e.to_string()),
        }
    }

    /// The exception for a failed render: a bad scene, mesh, shader or budget is a
    /// `SceneError`, the rest a `GpuError` (the CLI's exit codes 2 and 3).
    pub(crate) fn error(&self, e: RenderError) -> PyErr {
        match &e {
            RenderError::Scene(scene) => self.scene_error(scene),
            _ if is_bad_input(&e) => SceneError::new_err(e.to_string()),
            _ => GpuError::new_err(e.to_string()),
        }
    }
}

/// Whether a render failed on its input (a bad scene, mesh, shader or budget: the CLI's exit
/// code 2) rather than on the GPU (exit code 3).
pub(crate) fn is_bad_input(e: &RenderError) -> bool {
    matches!(
        e,
        RenderError::Scene(_)
            | RenderError::Mesh { .. }
            | RenderError::Shader { .. }
            | RenderError::OverBudget { .. }
            | RenderError::UnknownBackend { .. }
    )
}

/// `dict` as a TOML table; `at` is its dotted key, for errors.
fn table(dict: &Bound<'_, PyDict>, at: &str) -> PyResult<toml::Table> {
    let mut out = toml::Table::new();
    for (key, value) in dict.iter() {
        let key: String = key.extract().map_err(|_| {
            PyTypeError::new_err(format!(
                "`{at}`: the keys of a scene table must be strings, not {}",
                type_name(&key)
            ))
        })?;
        let path = if at.is_empty() {
            key.clone()
        } else {
            format!("{at}.{key}")
        };
        if value.is_none() {
            // TOML has no null: a key set to None is left out, as an absent key.
            continue;
        }
        out.insert(key, to_toml(&value, &path)?);
    }
    Ok(out)
}

/// A Python value as a TOML value.
fn to_toml(value: &Bound<'_, PyAny>, at: &str) -> PyResult<toml::Value> {
    if let Ok(b) = value.cast::<PyBool>() {
        return Ok(toml::Value::Boolean(b.is_true()));
    }
    if value.is_instance_of::<PyInt>() {
        let i: i64 = value.extract().map_err(|_| {
            PyValueError::new_err(format!("`{at}`: {value} does not fit a 64-bit integer"))
        })?;
        return Ok(toml::Value::Integer(i));
    }
    if value.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(value.extract()?));
    }
    if let Ok(s) = value.cast::<PyString>() {
        return Ok(toml::Value::String(s.extract()?));
    }
    if let Ok(d) = value.cast::<PyDict>() {
        return Ok(toml::Value::Table(table(d, at)?));
    }
    if value.is_instance_of::<PyList>() || value.is_instance_of::<PyTuple>() {
        let mut items = Vec::new();
        for (i, item) in value.try_iter()?.enumerate() {
            items.push(to_toml(&item?, &format!("{at}[{i}]"))?);
        }
        return Ok(toml::Value::Array(items));
    }
    Err(PyTypeError::new_err(format!(
        "`{at}`: a {} cannot stand in a scene (str, int, float, bool, list, tuple or dict)",
        type_name(value)
    )))
}

fn type_name(value: &Bound<'_, PyAny>) -> String {
    value
        .get_type()
        .name()
        .map_or_else(|_| "value".to_owned(), |n| n.to_string())
}
