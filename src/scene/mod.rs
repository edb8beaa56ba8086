//! The scene model (plain Rust, no GPU) and its readers.
//!
//! Everything here is in world space and f64; the GPU side converts to f32 camera-relative
//! values in one place (`gpu::uniforms`).

mod camera;
mod setters;
// The scene-file readers' helpers (spans, suggestions, checked values) go unused without them.
#[cfg_attr(not(feature = "scene-files"), allow(dead_code))]
mod error;
#[cfg(feature = "scene-files")]
mod file;
#[cfg(feature = "scene-files")]
mod file_reader;
mod light;
mod material;
#[cfg(feature = "scene-files")]
mod material_file;
mod object;
mod ranges;
#[cfg(feature = "scene-files")]
mod shadow_file;
mod shadows;
mod validate;
#[cfg_attr(not(feature = "scene-files"), allow(dead_code))]
mod values;

#[cfg(feature = "scene-files")]
use std::path::Path;

use glam::DVec3;

pub use crate::mesh::NormalWeighting;
pub use camera::Camera;
pub use error::SceneError;
/// For `golden::Rules`' reader of the same files: errors that point into them alike.
#[cfg(feature = "scene-files")]
pub(crate) use error::{key_at, line_column, with_suggestion};
#[cfg(feature = "scene-files")]
pub use file::{parse_scene, DEMO_SCENE};

/// The name of a scene's material 0, the one objects without a material of their own use.
pub const DEFAULT_MATERIAL: &str = "default";
pub use light::{Ambient, Attenuation, Light, LightKind};
pub use material::{AlphaMode, Maps, Material};
pub use object::{cofactor_normal_matrix, BuiltinMesh, MeshSource, Object, SharedMesh, Transform};
pub use ranges::MAX_IMAGE_SIDE;
pub use ranges::{MAX_PCF_KERNEL, MAX_SHADOW_BIAS, MAX_SHADOW_RESOLUTION, MIN_SHADOW_RESOLUTION};
pub use shadows::{ShadowFilter, ShadowSettings};

/// How a mesh is shaded.
#[non_exhaustive]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum ShadingMode {
    /// The model is evaluated once per polygon (at its centroid, with its plane's normal).
    Flat,
    /// The model is evaluated at each vertex (averaged normals); colours are interpolated.
    Gouraud,
    /// Normals are interpolated and the model is evaluated at each pixel.
    #[default]
    Phong,
}

impl ShadingMode {
    /// All modes, in order of cost.
    pub const ALL: [ShadingMode; 3] = [ShadingMode::Flat, ShadingMode::Gouraud, ShadingMode::Phong];

    /// The name used in scene files and on the command line.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            ShadingMode::Flat => "flat",
            ShadingMode::Gouraud => "gouraud",
            ShadingMode::Phong => "phong",
        }
    }

    /// Parses a name as written in scene files.
    #[must_use]
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.name() == name)
    }
}

/// The form of the specular term.
#[non_exhaustive]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum SpecularForm {
    /// Phong: `(R·V)^n` with R the reflection of L about N.
    #[default]
    Phong,
    /// Blinn-Phong: `(N·H)^n` with `H = (L+V)/|L+V|`.
    BlinnPhong,
}

impl SpecularForm {
    /// Both forms.
    pub const ALL: [SpecularForm; 2] = [SpecularForm::Phong, SpecularForm::BlinnPhong];

    /// The name used in scene files and on the command line.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            SpecularForm::Phong => "phong",
            SpecularForm::BlinnPhong => "blinn-phong",
        }
    }

    /// Parses a name as written in scene files.
    #[must_use]
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.name() == name)
    }
}

/// How colour values are stored in the output image.
#[non_exhaustive]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Encoding {
    /// The sRGB transfer curve (what image viewers expect).
    #[default]
    Srgb,
    /// Linear values, byte = round(255 · value): for comparisons with the equation.
    Linear,
}

/// How lit values above 1 are brought into the output range, before encoding.
#[non_exhaustive]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum ToneMap {
    /// Clamp each channel to [0, 1] (the model's rule).
    #[default]
    Clamp,
    /// Reinhard: `c / (1 + c)` per channel.
    Reinhard,
    /// Nothing: linear values as computed (for float output, HDR).
    None,
}

impl ToneMap {
    /// The name used in scene files.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            ToneMap::Clamp => "clamp",
            ToneMap::Reinhard => "reinhard",
            ToneMap::None => "none",
        }
    }
}

/// The output image.
#[non_exhaustive]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImageSettings {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Background colour, linear RGB.
    pub background: DVec3,
    /// Encoding of the stored values.
    pub encoding: Encoding,
    /// Tone mapping, applied to the lit value before encoding.
    pub tone_map: ToneMap,
}

impl Default for ImageSettings {
    fn default() -> Self {
        Self {
            width: 640,
            height: 480,
            background: DVec3::ZERO,
            encoding: Encoding::Srgb,
            tone_map: ToneMap::Clamp,
        }
    }
}

/// Scene-wide shading choices.
#[non_exhaustive]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Shading {
    /// Mode of objects that do not choose their own.
    pub mode: ShadingMode,
    /// Specular form for the whole scene.
    pub specular: SpecularForm,
    /// How vertex normals are averaged.
    pub normals: NormalWeighting,
    /// How values are interpolated across a triangle: Gouraud colours, Phong positions and
    /// normals, texture coordinates.
    pub interpolation: Interpolation,
}

/// How a triangle's vertex values are interpolated across its pixels.
#[non_exhaustive]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Interpolation {
    /// Perspective-correct, as GPUs do by default: linear over the surface in 3-D.
    #[default]
    Perspective,
    /// Linear in screen space (along the edges, then along the scan line), as the classic
    /// Gouraud formulas state it; for textures, the classic affine texture mapping, which bends
    /// on surfaces receding in depth.
    Screen,
}

impl Interpolation {
    /// The name scene files use.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Interpolation::Perspective => "perspective",
            Interpolation::Screen => "screen",
        }
    }
}

/// A whole scene: what to draw, how it is lit and how it is seen.
///
/// `Scene::default()` has default image, camera and shading, no lights, no objects and one
/// material, [`Material::default()`] named `"default"`, at index 0.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// Output image settings.
    pub image: ImageSettings,
    /// The camera.
    pub camera: Camera,
    /// Scene-wide shading choices.
    pub shading: Shading,
    /// The ambient light.
    pub ambient: Ambient,
    /// Point, spot and directional lights.
    pub lights: Vec<Light>,
    /// How the lights that cast shadows are drawn (shadow maps).
    pub shadows: ShadowSettings,
    /// Named materials; objects refer to them by index.
    pub materials: Vec<(String, Material)>,
    /// Texture maps; materials refer to them by index ([`Material::maps`]).
    pub textures: Vec<crate::texture::TextureMap>,
    /// The objects.
    pub objects: Vec<Object>,
    /// Bounds on the meshes the scene builds and reads, over all objects: built-in meshes count
    /// their triangles and vertices against them before anything is built, model files are read
    /// within them.
    pub limits: crate::files::Limits,
    /// With a root, every file the scene reads (model files and whatever they name) must
    /// resolve inside this folder once `..` and symbolic links are followed
    /// ([`crate::files::confine`]). Without one (the default) files are read where they are
    /// named.
    pub root: Option<std::path::PathBuf>,
}

impl Default for Scene {
    fn default() -> Self {
        Self {
            image: ImageSettings::default(),
            camera: Camera::default(),
            shading: Shading::default(),
            ambient: Ambient::NONE,
            lights: Vec::new(),
            shadows: ShadowSettings::default(),
            materials: vec![(DEFAULT_MATERIAL.to_string(), Material::default())],
            textures: Vec::new(),
            objects: Vec::new(),
            limits: crate::files::Limits::default(),
            root: None,
        }
    }
}

impl Scene {
    /// Reads and validates a TOML scene file.
    #[cfg(feature = "scene-files")]
    ///
    /// # Errors
    /// [`SceneError`] naming the file, line, column and key of the first problem.
    pub fn load(path: &Path) -> Result<Scene, SceneError> {
        Self::load_within(path, None)
    }

    /// [`Scene::load`] with file reads confined to `root` (see [`Scene::root`]): the scene file
    /// itself and every mesh file it names must lie inside it; the scene keeps the root for the
    /// reads of its model files.
    ///
    /// # Errors
    /// As [`Scene::load`]; [`SceneError::OutsideRoot`] for a file outside the root.
    #[cfg(feature = "scene-files")]
    pub fn load_within(path: &Path, root: Option<&Path>) -> Result<Scene, SceneError> {
        if let Some(root) = root {
            crate::files::confine(root, path).map_err(|outside| SceneError::OutsideRoot {
                path: path.to_path_buf(),
                outside,
            })?;
        }
        let text = std::fs::read_to_string(path).map_err(|source| SceneError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        file::parse_scene_within(&text, path, root)
    }

    /// The built-in demo scene: a grey cube under a white point light and a green spotlight,
    /// beside three spheres shaded flat, Gouraud and Phong (assets/scenes/demo.toml).
    #[cfg(feature = "scene-files")]
    ///
    /// ```
    /// let scene = shade::Scene::demo();
    /// assert_eq!(scene.objects.len(), 5);
    /// ```
    #[must_use]
    pub fn demo() -> Scene {
        parse_scene(DEMO_SCENE, Path::new("<built-in demo>"))
            .expect("the built-in demo scene is valid (checked by a test)")
    }

    /// The shading mode that `object` is drawn with.
    #[must_use]
    pub fn mode_of(&self, object: &Object) -> ShadingMode {
        object.shading.unwrap_or(self.shading.mode)
    }

    /// The material of `object`.
    ///
    /// # Panics
    /// If the object's material index is out of range (the loader never makes such a scene).
    #[must_use]
    pub fn material_of(&self, object: &Object) -> &Material {
        &self.materials[object.material].1
    }

    /// Adds a material and returns its index.
    pub fn add_material(&mut self, name: impl Into<String>, material: Material) -> usize {
        self.materials.push((name.into(), material));
        self.materials.len() - 1
    }

    /// Adds a texture map and returns its index, for [`Material::kd_map`] and its kin.
    ///
    /// ```
    /// use std::sync::Arc;
    /// use shade::texture::{ColorSpace, TextureImage, TextureMap};
    /// let mut scene = shade::Scene::new();
    /// let white = Arc::new(TextureImage::solid([255; 4], ColorSpace::Srgb));
    /// let t = scene.add_texture(TextureMap::new(white, "white"));
    /// let m = scene.add_material("mapped", shade::scene::Material::default().kd_map(t));
    /// let scene = scene.object(shade::scene::Object::new(shade::scene::MeshSource::sphere(16)).material(m));
    /// assert!(scene.validate().is_ok());
    /// ```
    pub fn add_texture(&mut self, map: crate::texture::TextureMap) -> usize {
        self.textures.push(map);
        self.textures.len() - 1
    }

    /// The aspect ratio of the output image.
    #[must_use]
    pub fn aspect(&self) -> f64 {
        f64::from(self.image.width) / f64::from(self.image.height)
    }
}

/// `[r, g, b]` → `DVec3`.
#[must_use]
#[cfg_attr(not(feature = "scene-files"), allow(dead_code))]
pub(crate) fn dvec3(v: [f64; 3]) -> DVec3 {
    DVec3::from_array(v)
}

#[cfg(all(test, feature = "scene-files"))]
mod tests;
