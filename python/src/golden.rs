//! Golden comparisons: `compare` (figures and heat map), `check` (a reference folder, as
//! `shade::golden::Checker`), `verify` (no stored image) and `check_folder` (`shade check` over
//! a folder), each the library's own call.

use std::path::PathBuf;

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyByteArray;
use shade::golden::{self, BlessPolicy, Checker, FolderCheck, FolderError, Tolerance};
use shade::image::RgbaImage;

use crate::scene_input::{is_bad_input, Source};
use crate::{
    device, guarded, BlessRefusedError, GoldenError, MismatchError, MissingReferenceError,
    SceneError, ShadeError,
};

/// RGBA8 pixels as an image, checking their count.
pub(crate) fn image_of(pixels: &[u8], width: u32, height: u32) -> PyResult<RgbaImage> {
    let len = pixels.len();
    RgbaImage::from_raw(width, height, pixels.to_vec()).ok_or_else(|| {
        PyValueError::new_err(format!(
            "{len} bytes are not the {width}x{height} RGBA8 pixels (want {})",
            u64::from(width) * u64::from(height) * 4
        ))
    })
}

/// The tolerance `preset` (`exact`, `default`, `loose`) with the fields of `overrides` (a JSON
/// object: `per_channel`, `max_bad_fraction`, `hard_max`, `max_bad_pixels`) set over it.
fn tolerance(preset: &str, overrides: Option<&str>) -> PyResult<Tolerance> {
    let base = match preset {
        "exact" => Tolerance::EXACT,
        "default" => Tolerance::DEFAULT,
        "loose" => Tolerance::LOOSE,
        other => {
            return Err(PyValueError::new_err(format!(
                "tolerance `{other}`: must be one of exact, default, loose"
            )))
        }
    };
    let Some(overrides) = overrides else {
        return Ok(base);
    };
    let bad = |m: String| PyValueError::new_err(format!("tolerance: {m}"));
    let mut value = serde_json::to_value(base).map_err(|e| bad(e.to_string()))?;
    let fields = value
        .as_object_mut()
        .ok_or_else(|| bad("not an object".to_owned()))?;
    let given: serde_json::Map<String, serde_json::Value> =
        serde_json::from_str(overrides).map_err(|e| bad(e.to_string()))?;
    for (key, v) in given {
        if key == "flip" || !fields.contains_key(&key) {
            return Err(bad(format!(
                "unknown key `{key}` (per_channel, max_bad_fraction, hard_max, max_bad_pixels)"
            )));
        }
        fields.insert(key, v);
    }
    let t: Tolerance =
        serde_json::from_value(value).map_err(|e| bad(format!("a value is out of range: {e}")))?;
    if !(0.0..=1.0).contains(&t.max_bad_fraction) {
        return Err(bad(format!(
            "max_bad_fraction {}: must lie in 0.0..=1.0",
            t.max_bad_fraction
        )));
    }
    Ok(t)
}

/// The bless policy: `None` from `SHADE_BLESS` and `CI`; else `SHADE_BLESS`'s values (`all`,
/// `missing`, `changed`, names) with `CI` from the environment.
fn bless_policy(bless: Option<&str>) -> BlessPolicy {
    match bless {
        None => BlessPolicy::from_env(),
        Some(which) => BlessPolicy::from_vars(Some(which), std::env::var("CI").ok().as_deref()),
    }
}

/// A checker with the device's adapter and backend, where a device exists.
fn with_device(checker: Checker) -> Checker {
    match device::existing() {
        Some(gpu) => checker.adapter_info(gpu.describe()).backend(gpu.backend()),
        None => checker,
    }
}

/// Compares two RGBA8 images: `(report JSON, broken rules, figures as text, heat map bytes,
/// heat map height, width)`.
#[pyfunction]
#[pyo3(signature = (reference, reference_size, actual, actual_size, preset, overrides=None))]
#[allow(clippy::type_complexity)]
fn compare(
    py: Python<'_>,
    reference: &[u8],
    reference_size: (u32, u32),
    actual: &[u8],
    actual_size: (u32, u32),
    preset: &str,
    overrides: Option<&str>,
) -> PyResult<(String, Vec<String>, String, Py<PyByteArray>, u32, u32)> {
    let (report, heat) = py.detach(|| {
        guarded(|| {
            let reference = image_of(reference, reference_size.0, reference_size.1)?;
            let actual = image_of(actual, actual_size.0, actual_size.1)?;
            let tol = tolerance(preset, overrides)?;
            Ok((
                golden::compare(&reference, &actual, &tol),
                golden::diff_image(&reference, &actual, &tol),
            ))
        })
    })?;
    let json = serde_json::to_string(&report).map_err(|e| ShadeError::new_err(e.to_string()))?;
    let (w, h) = heat.dimensions();
    Ok((
        json,
        report.failures(),
        report.to_string(),
        PyByteArray::new(py, heat.as_raw()).unbind(),
        h,
        w,
    ))
}

/// Checks an RGBA8 image against `<refs>/<name>.png` with artefacts in `out`: `(report JSON,
/// the reference written when it blessed)`; raises `MismatchError`, `MissingReferenceError`,
/// `BlessRefusedError` or `GoldenError` with the library's message.
#[pyfunction]
#[pyo3(signature = (name, pixels, size, refs, out, preset, overrides=None, bless=None))]
#[allow(clippy::too_many_arguments)]
fn check(
    py: Python<'_>,
    name: &str,
    pixels: &[u8],
    size: (u32, u32),
    refs: PathBuf,
    out: PathBuf,
    preset: &str,
    overrides: Option<&str>,
    bless: Option<&str>,
) -> PyResult<(String, Option<String>)> {
    let outcome = py.detach(|| {
        guarded(|| {
            let image = image_of(pixels, size.0, size.1)?;
            let checker = with_device(
                Checker::new(refs)
                    .output(out)
                    .tolerance(tolerance(preset, overrides)?)
                    .bless(bless_policy(bless)),
            );
            Ok(checker.check_detailed(name, &image))
        })
    })?;
    match outcome {
        Ok(o) => {
            let json =
                serde_json::to_string(&o.report).map_err(|e| ShadeError::new_err(e.to_string()))?;
            Ok((json, o.blessed.map(|p| p.display().to_string())))
        }
        Err(e) => Err(golden_error(py, e)),
    }
}

/// A golden error as its exception, with its paths (and for a mismatch its report, as JSON)
/// as attributes.
fn golden_error(py: Python<'_>, e: golden::GoldenError) -> PyErr {
    let message = e.to_string();
    let (err, attrs): (PyErr, Vec<(&str, String)>) = match e {
        golden::GoldenError::Mismatch {
            report,
            reference,
            actual,
            diff,
            report_json,
            ..
        } => (
            MismatchError::new_err(message),
            vec![
                ("report", serde_json::to_string(&report).unwrap_or_default()),
                ("reference", reference.display().to_string()),
                ("actual", actual.display().to_string()),
                ("diff", diff.display().to_string()),
                ("report_json", report_json.display().to_string()),
            ],
        ),
        golden::GoldenError::MissingReference { path, .. } => (
            MissingReferenceError::new_err(message),
            vec![("reference", path.display().to_string())],
        ),
        golden::GoldenError::BlessInCi { .. } => (BlessRefusedError::new_err(message), vec![]),
        _ => (GoldenError::new_err(message), vec![]),
    };
    for (name, value) in attrs {
        // Attributes are extras beside the message: one that cannot be set is left out.
        let _ = err.value(py).setattr(name, value);
    }
    err
}

/// Verifies a scene against shade's f64 reference (no stored image), the verdict and its
/// artefacts in `out`: `(passed, message, verdict JSON)`.
#[pyfunction]
#[pyo3(signature = (kind, source, name, out, width=None, height=None, mode=None))]
#[allow(clippy::too_many_arguments)]
fn verify(
    py: Python<'_>,
    kind: &str,
    source: &Bound<'_, PyAny>,
    name: &str,
    out: PathBuf,
    width: Option<u32>,
    height: Option<u32>,
    mode: Option<&str>,
) -> PyResult<(bool, String, Option<String>)> {
    let source = guarded(|| Source::new(kind, source))?;
    py.detach(|| {
        guarded(|| {
            let scene = source.scene(width, height, mode)?;
            let gpu = device::gpu().map_err(device::gpu_error)?;
            let checker = Checker::new(&out)
                .output(&out)
                .bless(BlessPolicy::NEVER)
                .adapter_info(gpu.describe())
                .backend(gpu.backend());
            match checker.verify(&gpu.device, &gpu.queue, name, &scene) {
                Ok(v) => Ok((true, v.sentence.clone(), Some(v.to_json()))),
                Err(e @ golden::VerifyFailure::Failed { .. }) => {
                    let json = match &e {
                        golden::VerifyFailure::Failed { verdict, .. } => Some(verdict.to_json()),
                        _ => None,
                    };
                    Ok((false, e.to_string(), json))
                }
                Err(e) => Err(GoldenError::new_err(e.to_string())),
            }
        })
    })
}

/// `shade check` over a folder of scene files: renders each and compares it with
/// `<refs>/<name>.png`; writes artefacts, `results.json`, `index.html` and (with `junit`) JUnit
/// XML into `out`; returns the results as JSON.
#[pyfunction]
#[pyo3(signature = (folder, refs, out, preset, overrides=None, bless=None, junit=None))]
#[allow(clippy::too_many_arguments)]
fn check_folder(
    py: Python<'_>,
    folder: PathBuf,
    refs: PathBuf,
    out: PathBuf,
    preset: &str,
    overrides: Option<&str>,
    bless: Option<&str>,
    junit: Option<PathBuf>,
) -> PyResult<String> {
    let results = py.detach(|| {
        guarded(|| {
            let check = FolderCheck {
                refs,
                out,
                tolerance: tolerance(preset, overrides)?,
                // As the fixture and check_image: `SHADE_BLESS` where no selection is given, so
                // that the failure's hint (rerun with SHADE_BLESS=NAME) holds here too.
                bless: bless_policy(bless),
                junit,
            };
            let gpu = device::gpu().map_err(device::gpu_error)?;
            Ok(golden::check_folder(gpu, &folder, &check))
        })
    })?;
    match results {
        Ok(r) => serde_json::to_string(&r).map_err(|e| ShadeError::new_err(e.to_string())),
        Err(FolderError::Golden(e)) => Err(golden_error(py, e)),
        Err(e @ FolderError::Scene(_)) => Err(SceneError::new_err(e.to_string())),
        Err(e @ FolderError::Render { .. }) => {
            let bad_input =
                matches!(&e, FolderError::Render { source, .. } if is_bad_input(source));
            Err(if bad_input {
                SceneError::new_err(e.to_string())
            } else {
                crate::GpuError::new_err(e.to_string())
            })
        }
        Err(e) => Err(ShadeError::new_err(e.to_string())),
    }
}

/// Whether `CI` is set, as shade reads it (non-empty, neither `0` nor `false`): blessing is
/// refused then.
#[pyfunction]
fn in_ci() -> bool {
    BlessPolicy::from_env().ci
}

/// Adds this file's functions to the module.
pub(crate) fn add(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(compare, m)?)?;
    m.add_function(wrap_pyfunction!(in_ci, m)?)?;
    m.add_function(wrap_pyfunction!(check, m)?)?;
    m.add_function(wrap_pyfunction!(verify, m)?)?;
    m.add_function(wrap_pyfunction!(check_folder, m)?)?;
    Ok(())
}
