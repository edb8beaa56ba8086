//! Exit codes, and errors printed as one line first, then the details.

use std::process::ExitCode;

use shade::import::ImportError;
use shade::{RenderError, SceneError};

/// Success.
pub const OK: u8 = 0;
/// `shade check`: a scene differs from its reference, or has none.
pub const MISMATCH: u8 = 1;
/// A bad scene, model, shader or argument.
pub const BAD_INPUT: u8 = 2;
/// No adapter, a device error, a GPU limit or a failed readback.
pub const GPU_FAILURE: u8 = 3;
/// A file could not be read or written.
pub const IO_FAILURE: u8 = 4;

/// The exit-code table shown by `--help`.
pub const HELP: &str = "Exit codes: 0 success; 2 bad input (scene, model, shader or argument; \
also clap's usage errors); 3 GPU failure (no adapter, device error, limit, readback); \
4 I/O failure (a file could not be read or written). Errors go to stderr: one line, then details.";

/// The exit-code table of `shade check --help`.
pub const CHECK_HELP: &str = "Exit codes: 0 every scene within the tolerance of its reference \
(or blessed); 1 a scene differs or has no reference; 2 bad input (scene, argument, or --bless \
under CI without --force); 3 GPU failure; 4 I/O failure.";

/// A bad command-line value.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct BadInput(pub String);

fn code(e: &anyhow::Error) -> u8 {
    if let Some(e) = e.downcast_ref::<SceneError>() {
        return match e {
            SceneError::Io { .. } => IO_FAILURE,
            _ => BAD_INPUT,
        };
    }
    if let Some(e) = e.downcast_ref::<ImportError>() {
        return match e {
            ImportError::Io { .. } => IO_FAILURE,
            _ => BAD_INPUT,
        };
    }
    if let Some(e) = e.downcast_ref::<RenderError>() {
        return match e {
            RenderError::Mesh { .. }
            | RenderError::OverBudget { .. }
            | RenderError::Scene(_)
            | RenderError::Shader { .. } => BAD_INPUT,
            RenderError::Write { .. } => IO_FAILURE,
            _ => GPU_FAILURE,
        };
    }
    if e.downcast_ref::<BadInput>().is_some() {
        return BAD_INPUT;
    }
    if e.downcast_ref::<std::io::Error>().is_some() {
        return IO_FAILURE;
    }
    BAD_INPUT
}

/// Prints `e` (its first line, then the rest and its causes) and returns its exit code.
pub fn report(e: &anyhow::Error) -> ExitCode {
    let text = e.to_string();
    let mut lines = text.lines();
    eprintln!("error: {}", lines.next().unwrap_or("unknown error"));
    for l in lines {
        eprintln!("  {l}");
    }
    for cause in e.chain().skip(1) {
        eprintln!("  caused by: {cause}");
    }
    let c = code(e);
    debug_assert_ne!(c, OK);
    ExitCode::from(c)
}
