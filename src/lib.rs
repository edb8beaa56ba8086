//! # shade
//!
//! A GPU renderer of the classic local illumination model on wgpu:
//! `I = I_a k_a + k_e + Σ_i I_pi f_at,i S_i [k_d (L_i·N) + k_s (R_i·V)^n]` (emission k_e, a
//! spotlight's cone factor S_i) with ambient, point, spot and directional lights, Phong or
//! Blinn-Phong specular, and flat, Gouraud or Phong shading.
//!
//! - [`Scene`]: the plain-Rust scene model and its TOML reader ([`scene`]).
//! - [`Renderer`]: pipelines on the caller's `wgpu::Device`, drawing into the caller's pass.
//! - [`render_image`]: the headless path to an RGBA8 image; [`HeadlessGpu`] makes a device for it.
//! - [`lighting`]: the equation in f64, the oracle that GPU output is tested against;
//!   [`reference`](mod@reference) renders whole scenes with it, and `verify` compares a render with it
//!   (golden tests with no stored image).
//!
//! ```no_run
//! let gpu = shade::HeadlessGpu::new()?;
//! let image = shade::render_image(&gpu.device, &gpu.queue, &shade::Scene::demo())?;
//! shade::output::write_png(&image, std::path::Path::new("render.png"))?;
//! # Ok::<(), shade::RenderError>(())
//! ```
//!
//! ## A golden test of your own scene or shader, in ten lines
//!
//! ```no_run
//! # fn main() {}
//! #[test]
//! fn my_scene_and_my_shader_look_right() {
//!     let gpu = shade::HeadlessGpu::new().unwrap(); // lavapipe where there is no GPU
//!     let scene = shade::Scene::load("tests/my-scene.toml".as_ref()).unwrap();
//!     let checker = shade::golden::Checker::new("tests/golden").adapter_info(gpu.describe());
//!     let image = shade::render_image(&gpu.device, &gpu.queue, &scene).unwrap();
//!     shade::assert_golden!(checker, "my-scene", image);
//!     let wgsl = "fn user_shade(s: Surface) -> vec3<f32> { return s.normal * 0.5 + 0.5; }";
//!     // `{e}`: a shader's error as readable lines (`.unwrap()` would print its Debug form).
//!     let image = shade::gpu::render_custom_image(&gpu.device, &gpu.queue, &scene, wgsl)
//!         .unwrap_or_else(|e| panic!("{e}"));
//!     shade::assert_golden!(checker, "my-shader", image);
//! }
//! ```
//!
//! The first run fails and says how to create the references: `SHADE_BLESS=1 cargo test`.
#![warn(missing_docs)]
// docs.rs (nightly, `--cfg docsrs`) marks each item with the features it needs.
#![cfg_attr(docsrs, feature(doc_cfg))]

mod chain;
#[cfg(doctest)]
mod doc_blocks;
pub mod files;
pub mod golden;
#[cfg(feature = "gpu")]
pub mod gpu;
pub mod import;
pub mod lighting;
pub mod mesh;
pub mod output;
pub mod reference;
#[cfg(feature = "report")]
pub mod report;
pub mod scene;
pub mod texture;
#[cfg(feature = "gpu")]
pub mod verify;

#[cfg(feature = "gpu")]
pub use gpu::{render_image, HeadlessGpu, PreparedScene, RenderError, Renderer, RendererOptions};

/// The glam of shade's scene types (version 0.34): `shade::glam::DVec3`.
pub use glam;
/// The image crate of shade's images (version 0.25).
pub use image;
pub use scene::{Scene, SceneError};
/// The wgpu shade is built on (version 31): its types are in shade's API, so use these rather
/// than a wgpu of your own choosing.
#[cfg(feature = "gpu")]
pub use wgpu;
