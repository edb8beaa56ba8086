//! The TOML scene file. Every key is documented in `docs/scene-files.md`; the defaults
//! live in the `Default` impls of the scene types.

use std::collections::BTreeMap;
use std::path::Path;

use glam::DVec3;
use serde::Deserialize;
use toml::Spanned;

use super::error::{invalid_at, line_column, with_suggestion};
use super::file_reader::FileReader;
use super::ranges::{camera_rule, inner_cone_rule};
use super::values::{
    Color, ConeAngle, Direction, FieldOfView, ImageSize, NonNegative, Positive, Scale, Segments,
    Vec3,
};
use super::{
    dvec3, Ambient, Attenuation, BuiltinMesh, Camera, Encoding, ImageSettings, Light, Material,
    MeshSource, NormalWeighting, Object, Scene, SceneError, Shading, ShadingMode, SpecularForm,
    ToneMap, Transform,
};

/// The text of the built-in demo scene (`assets/scenes/demo.toml`).
pub const DEMO_SCENE: &str = include_str!("../../assets/scenes/demo.toml");

use super::DEFAULT_MATERIAL;

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct SceneFile {
    #[serde(default)]
    image: ImageFile,
    camera: Option<Spanned<CameraFile>>,
    #[serde(default)]
    shading: ShadingFile,
    ambient: Option<AmbientFile>,
    #[serde(default)]
    light: Vec<Spanned<LightFile>>,
    shadows: Option<Spanned<super::shadow_file::ShadowsFile>>,
    #[serde(default)]
    material: BTreeMap<String, super::material_file::MaterialFile>,
    #[serde(default)]
    object: Vec<Spanned<ObjectFile>>,
    /// `shade check`'s rules for the scene (`golden::Rules::from_scene_toml` reads them): skipped
    /// here unread, so that a bad `[check]` does not stop the scene from rendering.
    #[allow(dead_code)]
    check: Option<serde::de::IgnoredAny>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct ImageFile {
    width: Option<ImageSize>,
    height: Option<ImageSize>,
    background: Option<Color>,
    encoding: Option<EncodingName>,
    tone_map: Option<ToneMapName>,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "kebab-case")]
enum ToneMapName {
    Clamp,
    Reinhard,
    None,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "kebab-case")]
enum EncodingName {
    Srgb,
    Linear,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct CameraFile {
    eye: Option<Vec3>,
    target: Option<Vec3>,
    up: Option<Direction>,
    fov_y_deg: Option<FieldOfView>,
    near: Option<Positive>,
    far: Option<Positive>,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "kebab-case")]
enum ModeName {
    Flat,
    Gouraud,
    Phong,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "kebab-case")]
enum SpecularName {
    Phong,
    BlinnPhong,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "kebab-case")]
enum NormalsName {
    Average,
    Area,
    Angle,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct ShadingFile {
    mode: Option<ModeName>,
    specular: Option<SpecularName>,
    normals: Option<NormalsName>,
    interpolation: Option<InterpolationName>,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "kebab-case")]
enum InterpolationName {
    Perspective,
    Screen,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct AmbientFile {
    color: Option<Color>,
    intensity: Option<NonNegative>,
}

#[derive(Deserialize, Clone, Copy, PartialEq)]
#[serde(rename_all = "kebab-case")]
enum LightKind {
    Point,
    Spot,
    Directional,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LightFile {
    kind: LightKind,
    position: Option<Spanned<Vec3>>,
    direction: Option<Spanned<Direction>>,
    cone_deg: Option<Spanned<ConeAngle>>,
    inner_cone_deg: Option<Spanned<ConeAngle>>,
    color: Option<Color>,
    intensity: Option<NonNegative>,
    attenuation: Option<Spanned<AttenuationFile>>,
    shadows: Option<bool>,
}

#[derive(Deserialize, Clone, Copy)]
struct AttenuationFile([NonNegative; 3]);

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ObjectFile {
    mesh: Spanned<String>,
    material: Option<Spanned<String>>,
    segments: Option<Segments>,
    translate: Option<Vec3>,
    rotate_deg: Option<Vec3>,
    scale: Option<Scale>,
    shading: Option<ModeName>,
}

/// Parses and validates the text of a scene file; `path` names it in errors and anchors relative
/// mesh paths.
///
/// ```
/// let scene = shade::scene::parse_scene(
///     "[[object]]\nmesh = \"sphere\"\n",
///     std::path::Path::new("inline.toml"),
/// )
/// .unwrap();
/// assert_eq!(scene.objects.len(), 1);
/// ```
///
/// # Errors
/// [`SceneError::Syntax`] for malformed TOML; [`SceneError::Invalid`] for an unknown or missing
/// key, a wrong type, a value out of range or an inconsistent combination, naming line, column
/// and key.
pub fn parse_scene(text: &str, path: &Path) -> Result<Scene, SceneError> {
    parse_scene_within(text, path, None)
}

/// [`parse_scene`] with the mesh files it names confined to `root`.
pub(crate) fn parse_scene_within(
    text: &str,
    path: &Path,
    root: Option<&Path>,
) -> Result<Scene, SceneError> {
    if let Err(e) = text.parse::<toml::Table>() {
        let (line, column) = e.span().map_or((1, 1), |s| line_column(text, s.start));
        return Err(SceneError::Syntax {
            path: path.to_path_buf(),
            line,
            column,
            message: e.message().trim().to_string(),
        });
    }
    let file: SceneFile = toml::from_str(text).map_err(|e| {
        invalid_at(
            path,
            text,
            e.span().unwrap_or(0..0),
            with_suggestion(e.message().trim()),
        )
    })?;
    FileReader { text, path, root }.scene(file)
}

impl FileReader<'_> {
    fn scene(&self, f: SceneFile) -> Result<Scene, SceneError> {
        let image = image(&f.image);
        let camera = match &f.camera {
            Some(c) => self.camera(c)?,
            None => Camera::default(),
        };
        let shading = shading(&f.shading);
        let ambient = f.ambient.as_ref().map_or(Ambient::NONE, |a| Ambient {
            color: a.color.map_or(DVec3::ONE, |c| dvec3(c.0)),
            intensity: a.intensity.map_or(1.0, |i| i.0),
        });
        let lights = f
            .light
            .iter()
            .map(|l| self.light(l))
            .collect::<Result<Vec<_>, _>>()?;
        let shadows = match &f.shadows {
            Some(s) => match s.get_ref().settings() {
                Ok(settings) => settings,
                Err(message) => return self.err(s.span(), format!("`shadows`: {message}")),
            },
            None => super::ShadowSettings::default(),
        };
        let mut materials = vec![(DEFAULT_MATERIAL.to_string(), Material::default())];
        let mut textures = Vec::new();
        for (name, m) in &f.material {
            let mat = self.material(name, m, &mut textures)?;
            match materials.iter_mut().find(|(n, _)| n == name) {
                Some(slot) => slot.1 = mat,
                None => materials.push((name.clone(), mat)),
            }
        }
        let objects = f
            .object
            .iter()
            .map(|o| self.object(o, &materials))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Scene {
            image,
            camera,
            shading,
            ambient,
            lights,
            shadows,
            materials,
            textures,
            objects,
            limits: crate::files::Limits::default(),
            root: self.root.map(Path::to_path_buf),
        })
    }

    fn camera(&self, c: &Spanned<CameraFile>) -> Result<Camera, SceneError> {
        let d = Camera::default();
        let f = c.get_ref();
        let cam = Camera {
            eye: f.eye.map_or(d.eye, |v| dvec3(v.0)),
            target: f.target.map_or(d.target, |v| dvec3(v.0)),
            up: f.up.map_or(d.up, |v| dvec3(v.0)),
            fov_y_deg: f.fov_y_deg.map_or(d.fov_y_deg, |v| v.0),
            near: f.near.map_or(d.near, |v| v.0),
            far: f.far.map_or(d.far, |v| v.0),
        };
        if let Err((_, message)) = camera_rule(cam.eye, cam.target, cam.up, (cam.near, cam.far)) {
            return self.err(c.span(), message);
        }
        Ok(cam)
    }

    fn light(&self, l: &Spanned<LightFile>) -> Result<Light, SceneError> {
        let f = l.get_ref();
        let span = l.span();
        let color = f.color.map_or(DVec3::ONE, |c| dvec3(c.0));
        let intensity = f.intensity.map_or(1.0, |i| i.0);
        let attenuation = f.attenuation.as_ref().map_or(Attenuation::NONE, |a| {
            let [c1, c2, c3] = a.get_ref().0;
            Attenuation {
                constant: c1.0,
                linear: c2.0,
                quadratic: c3.0,
            }
        });
        let require_pos = || match &f.position {
            Some(p) => Ok(dvec3(p.get_ref().0)),
            None => self.err(span.clone(), "missing field `position`"),
        };
        let require_dir = || match &f.direction {
            Some(d) => Ok(dvec3(d.get_ref().0).normalize()),
            None => self.err(span.clone(), "missing field `direction`"),
        };
        let forbid = |name: &str, s: Option<std::ops::Range<usize>>, kind: &str| match s {
            Some(s) => self.err(s, format!("`{name}` does not apply to a {kind} light")),
            None => Ok(()),
        };
        match f.kind {
            LightKind::Point => {
                forbid(
                    "direction",
                    f.direction.as_ref().map(Spanned::span),
                    "point",
                )?;
                forbid("cone_deg", f.cone_deg.as_ref().map(Spanned::span), "point")?;
                forbid(
                    "inner_cone_deg",
                    f.inner_cone_deg.as_ref().map(Spanned::span),
                    "point",
                )?;
                Ok(Light::point(require_pos()?)
                    .color(color)
                    .intensity(intensity)
                    .attenuated_by(attenuation)
                    .shadowed(f.shadows.unwrap_or(false)))
            }
            LightKind::Spot => {
                let cone_deg = f.cone_deg.as_ref().map_or(30.0, |c| c.get_ref().0);
                let inner_cone_deg = match &f.inner_cone_deg {
                    Some(i) => {
                        if let Err(message) = inner_cone_rule(cone_deg, i.get_ref().0) {
                            return self.err(i.span(), message);
                        }
                        i.get_ref().0
                    }
                    None => cone_deg,
                };
                Ok(Light::spot(require_pos()?, require_dir()?, cone_deg)
                    .inner_cone(inner_cone_deg)
                    .color(color)
                    .intensity(intensity)
                    .attenuated_by(attenuation)
                    .shadowed(f.shadows.unwrap_or(false)))
            }
            LightKind::Directional => {
                forbid(
                    "position",
                    f.position.as_ref().map(Spanned::span),
                    "directional",
                )?;
                forbid(
                    "attenuation",
                    f.attenuation.as_ref().map(Spanned::span),
                    "directional",
                )?;
                forbid(
                    "cone_deg",
                    f.cone_deg.as_ref().map(Spanned::span),
                    "directional",
                )?;
                forbid(
                    "inner_cone_deg",
                    f.inner_cone_deg.as_ref().map(Spanned::span),
                    "directional",
                )?;
                Ok(Light::directional(require_dir()?)
                    .color(color)
                    .intensity(intensity)
                    .shadowed(f.shadows.unwrap_or(false)))
            }
        }
    }

    fn object(
        &self,
        o: &Spanned<ObjectFile>,
        materials: &[(String, Material)],
    ) -> Result<Object, SceneError> {
        let f = o.get_ref();
        let material = match &f.material {
            None => 0,
            Some(name) => match materials.iter().position(|(n, _)| n == name.get_ref()) {
                Some(i) => i,
                None => {
                    let known: Vec<&str> = materials.iter().map(|(n, _)| n.as_str()).collect();
                    return self.err(
                        name.span(),
                        format!(
                            "unknown material `{}`; defined: {}",
                            name.get_ref(),
                            known.join(", ")
                        ),
                    );
                }
            },
        };
        let mesh = self.mesh(&f.mesh, f.segments)?;
        let d = Transform::default();
        Ok(Object {
            mesh,
            material,
            transform: Transform {
                translate: f.translate.map_or(d.translate, |v| dvec3(v.0)),
                rotate_deg: f.rotate_deg.map_or(d.rotate_deg, |v| dvec3(v.0)),
                scale: f.scale.map_or(d.scale, |v| dvec3(v.0)),
            },
            shading: f.shading.map(mode),
        })
    }

    fn mesh(
        &self,
        name: &Spanned<String>,
        segments: Option<Segments>,
    ) -> Result<MeshSource, SceneError> {
        let shape = match name.get_ref().as_str() {
            "cube" => Some(BuiltinMesh::Cube),
            "sphere" => Some(BuiltinMesh::Sphere),
            "torus" => Some(BuiltinMesh::Torus),
            "plane" => Some(BuiltinMesh::Plane),
            _ => None,
        };
        if let Some(shape) = shape {
            let segments = segments.map_or(shape.default_segments(), |s| s.0);
            if segments < shape.min_segments() {
                return self.err(
                    name.span(),
                    format!(
                        "a {} needs segments >= {}, got {segments}",
                        shape.name(),
                        shape.min_segments()
                    ),
                );
            }
            return Ok(MeshSource::Builtin { shape, segments });
        }
        let rel = Path::new(name.get_ref());
        let ext = rel
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        if !matches!(ext.as_deref(), Some("obj" | "gltf" | "glb")) {
            return self.err(
                name.span(),
                format!(
                    "`{}` is neither a built-in mesh (cube, sphere, torus, plane) nor a .obj, .gltf or .glb file",
                    name.get_ref()
                ),
            );
        }
        let full = self.path.parent().unwrap_or(Path::new("")).join(rel);
        if let Some(root) = self.root {
            if let Err(outside) = crate::files::confine(root, &full) {
                return self.err(name.span(), outside.to_string());
            }
        }
        if !full.is_file() {
            return self.err(
                name.span(),
                format!("mesh file {} does not exist", full.display()),
            );
        }
        Ok(MeshSource::File(full))
    }
}

fn image(f: &ImageFile) -> ImageSettings {
    let d = ImageSettings::default();
    ImageSettings {
        width: f.width.map_or(d.width, |v| v.0),
        height: f.height.map_or(d.height, |v| v.0),
        background: f.background.map_or(d.background, |v| dvec3(v.0)),
        encoding: match f.encoding {
            None => d.encoding,
            Some(EncodingName::Srgb) => Encoding::Srgb,
            Some(EncodingName::Linear) => Encoding::Linear,
        },
        tone_map: match f.tone_map {
            None | Some(ToneMapName::Clamp) => ToneMap::Clamp,
            Some(ToneMapName::Reinhard) => ToneMap::Reinhard,
            Some(ToneMapName::None) => ToneMap::None,
        },
    }
}

fn mode(m: ModeName) -> ShadingMode {
    match m {
        ModeName::Flat => ShadingMode::Flat,
        ModeName::Gouraud => ShadingMode::Gouraud,
        ModeName::Phong => ShadingMode::Phong,
    }
}

fn shading(f: &ShadingFile) -> Shading {
    Shading {
        mode: f.mode.map_or(ShadingMode::default(), mode),
        specular: match f.specular {
            None | Some(SpecularName::Phong) => SpecularForm::Phong,
            Some(SpecularName::BlinnPhong) => SpecularForm::BlinnPhong,
        },
        normals: match f.normals {
            None | Some(NormalsName::Average) => NormalWeighting::Average,
            Some(NormalsName::Area) => NormalWeighting::Area,
            Some(NormalsName::Angle) => NormalWeighting::Angle,
        },
        interpolation: match f.interpolation {
            None | Some(InterpolationName::Perspective) => super::Interpolation::Perspective,
            Some(InterpolationName::Screen) => super::Interpolation::Screen,
        },
    }
}
