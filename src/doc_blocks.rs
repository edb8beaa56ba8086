//! The Rust blocks of the README and of docs/, compiled as doctests so none can rot.
//!
//! Each Markdown file is the documentation of one item, so `cargo test` (which runs rustdoc's
//! doctests) compiles every ```` ```rust ```` block in it: blocks marked `no_run` (a GPU, files
//! read or written) are compiled only, the others are run too. Blocks in another language
//! (`sh`, `toml`, `text`, `wgsl`, `yaml`, ...) are skipped; a block without a language would be
//! compiled as Rust, so every block in these files names one.
//!
//! A page whose blocks need the renderer or scene files is only included when the features that
//! provide them are on (the default features turn on all of them).
//!
//! lib.rs declares this module with `#[cfg(doctest)]`: it is not part of the library.
#![allow(dead_code)]

/// `README.md`: the library example (a GPU and a scene file) and "A scene in code".
#[cfg(all(feature = "gpu", feature = "scene-files"))]
#[doc = include_str!("../README.md")]
pub struct Readme;

/// `docs/library.md`: warm frames, embedding, shadows and texture maps in code.
#[cfg(all(feature = "gpu", feature = "scene-files"))]
#[doc = include_str!("../docs/library.md")]
pub struct Library;

/// `docs/golden.md`: a golden test of a scene and of a user's shader.
#[cfg(all(feature = "gpu", feature = "scene-files"))]
#[doc = include_str!("../docs/golden.md")]
pub struct Golden;

/// `docs/verify.md`: a verified scene in a Rust test.
#[cfg(all(feature = "gpu", feature = "scene-files"))]
#[doc = include_str!("../docs/verify.md")]
pub struct Verify;

/// `docs/wgsl.md`: a user's shader and its errors.
#[cfg(feature = "gpu")]
#[doc = include_str!("../docs/wgsl.md")]
pub struct Wgsl;

/// `docs/backends.md`: the environment a headless application sets.
#[cfg(feature = "gpu")]
#[doc = include_str!("../docs/backends.md")]
pub struct Backends;

// The pages below hold no Rust block today; they are included so that a block added to one of
// them later is compiled too (and one without a language fails here rather than rotting).

/// `docs/cli.md`.
#[doc = include_str!("../docs/cli.md")]
pub struct Cli;

/// `docs/faults.md`.
#[doc = include_str!("../docs/faults.md")]
pub struct Faults;

/// `docs/lighting.md`.
#[doc = include_str!("../docs/lighting.md")]
pub struct Lighting;

/// `docs/models.md`.
#[doc = include_str!("../docs/models.md")]
pub struct Models;

/// `docs/performance.md`.
#[doc = include_str!("../docs/performance.md")]
pub struct Performance;

/// `docs/report.md`.
#[doc = include_str!("../docs/report.md")]
pub struct Report;

/// `docs/scene-files.md`.
#[doc = include_str!("../docs/scene-files.md")]
pub struct SceneFiles;

/// `docs/shadows.md`.
#[doc = include_str!("../docs/shadows.md")]
pub struct Shadows;

/// `docs/specialisation.md`.
#[doc = include_str!("../docs/specialisation.md")]
pub struct Specialisation;

/// `docs/stability.md`.
#[doc = include_str!("../docs/stability.md")]
pub struct Stability;

/// `docs/testing.md`.
#[doc = include_str!("../docs/testing.md")]
pub struct Testing;
