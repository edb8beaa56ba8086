//! Exit codes, errors printed as one line first, then the details, and how the process ends.
//!
//! The process ends without tearing down its GPU device. A device made here ([`device`]) is
//! never dropped, and [`end`] leaves with `_exit` once stdout and stderr are flushed: no
//! `vkDestroyDevice`, no `atexit` handlers, no library destructors while the driver's threads
//! live. Every output has been written, flushed and renamed into place by then, so a driver
//! that crashes in its teardown (lavapipe's worker threads against LLVM's destructors, or
//! anything else past the last result) can no longer turn a success into exit 134 or 139
//! (docs/faults.md: exit status; tests/exit_status.rs).

use std::io::Write;

use shade::import::ImportError;
use shade::{HeadlessGpu, RenderError, SceneError};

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
            | RenderError::UnknownBackend { .. }
            | RenderError::OverBudget { .. }
            | RenderError::Scene(_)
            | RenderError::Shader { .. } => BAD_INPUT,
            RenderError::Write { .. } => IO_FAILURE,
            _ => GPU_FAILURE,
        };
    }
    if e.downcast_ref::<shade::output::WriteError>().is_some() {
        return IO_FAILURE;
    }
    if let Some(shade::golden::GoldenError::Io { .. }) =
        e.downcast_ref::<shade::golden::GoldenError>()
    {
        return IO_FAILURE;
    }
    if e.downcast_ref::<BadInput>().is_some() {
        return BAD_INPUT;
    }
    if e.downcast_ref::<std::io::Error>().is_some() {
        return IO_FAILURE;
    }
    BAD_INPUT
}

/// A headless device kept to the end of the process (never torn down: see the module docs).
pub fn device() -> Result<&'static HeadlessGpu, RenderError> {
    Ok(Box::leak(Box::new(HeadlessGpu::new()?)))
}

/// [`device`] with timestamp queries where the adapter has them.
pub fn device_with_timestamps() -> Result<&'static HeadlessGpu, RenderError> {
    Ok(Box::leak(Box::new(HeadlessGpu::with_timestamps()?)))
}

/// Ends the process with `code` after flushing stdout and stderr, without running destructors,
/// `atexit` handlers or the GPU driver's teardown.
pub fn end(code: u8) -> ! {
    let _ = std::io::stdout().flush();
    let _ = std::io::stderr().flush();
    #[cfg(unix)]
    // SAFETY: `_exit` only ends the process; everything this process must write is written.
    unsafe {
        libc::_exit(i32::from(code))
    }
    #[cfg(not(unix))]
    std::process::exit(i32::from(code))
}

/// Prints `e` (its first line, then the rest and its causes) and returns its exit code.
pub fn report(e: &anyhow::Error) -> u8 {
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
    c
}
