//! Pod twins of the WGSL structs in `shaders/lighting.wgsl`, and the one place where the f64
//! scene becomes f32 camera-relative GPU data. A test reads the WGSL layout through naga and
//! checks it against these structs, field by field.

use bytemuck::{Pod, Zeroable};
use glam::{DMat4, DVec3, Mat4, Vec3, Vec4};

use crate::scene::{Camera, Light, LightKind, Material, Object, Scene, SpecularForm, ToneMap};

/// `Light.kind` of a point light (WGSL `LIGHT_POINT`).
pub const LIGHT_POINT: u32 = 0;
/// `Light.kind` of a spotlight (WGSL `LIGHT_SPOT`).
pub const LIGHT_SPOT: u32 = 1;
/// `Light.kind` of a directional light (WGSL `LIGHT_DIRECTIONAL`).
pub const LIGHT_DIRECTIONAL: u32 = 2;
/// `Frame.specular_form` for `(R·V)^n` (WGSL `SPECULAR_PHONG`).
pub const SPECULAR_PHONG: u32 = 0;
/// `Frame.specular_form` for `(N·H)^n` (WGSL `SPECULAR_BLINN_PHONG`).
pub const SPECULAR_BLINN_PHONG: u32 = 1;

/// `Frame.tone_map`: clamp to [0, 1] (WGSL `TONE_CLAMP`).
pub const TONE_CLAMP: u32 = 0;
/// `Frame.tone_map`: Reinhard (WGSL `TONE_REINHARD`).
pub const TONE_REINHARD: u32 = 1;
/// `Frame.tone_map`: none (WGSL `TONE_NONE`).
pub const TONE_NONE: u32 = 2;

/// Lights held in the uniform light array (WGSL `UNIFORM_LIGHTS`); any beyond are in a storage
/// array.
pub const UNIFORM_LIGHTS: u32 = 256;

/// The constants shared with WGSL, by name, for the reflection test.
pub const SHARED_CONSTANTS: [(&str, u32); 11] = [
    ("UNIFORM_LIGHTS", UNIFORM_LIGHTS),
    ("TONE_CLAMP", TONE_CLAMP),
    ("TONE_REINHARD", TONE_REINHARD),
    ("TONE_NONE", TONE_NONE),
    ("LIGHT_POINT", LIGHT_POINT),
    ("LIGHT_SPOT", LIGHT_SPOT),
    ("LIGHT_DIRECTIONAL", LIGHT_DIRECTIONAL),
    ("SPECULAR_PHONG", SPECULAR_PHONG),
    ("SPECULAR_BLINN_PHONG", SPECULAR_BLINN_PHONG),
    ("MAX_SHADOW_VIEWS", MAX_SHADOW_VIEWS),
    ("SHADOW_CUBE_CODE", SHADOW_CUBE_CODE),
];

/// WGSL `Frame`.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable, PartialEq)]
pub struct FrameRaw {
    /// Camera-relative world → clip.
    pub view_proj: [[f32; 4]; 4],
    /// rgb: I_a.
    pub ambient: [f32; 4],
    /// `SPECULAR_*`.
    pub specular_form: u32,
    /// Width of the whole image in pixels.
    pub viewport_width: u32,
    /// Height of the whole image in pixels.
    pub viewport_height: u32,
    /// `TONE_*`.
    pub tone_map: u32,
    /// Column of the image where the target's first pixel lies (0 untiled).
    pub tile_x: u32,
    /// Row of the image where the target's first pixel lies (0 untiled).
    pub tile_y: u32,
    /// Unused (0).
    pub reserved: [u32; 2],
}

/// The part of an image a target holds: the whole image, or one tile of it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Viewport {
    /// The whole image (width, height) the camera frames.
    pub image: (u32, u32),
    /// The target's top-left pixel in the image.
    pub origin: (u32, u32),
    /// The target's size.
    pub size: (u32, u32),
}

impl Viewport {
    /// A target holding the whole `size` image.
    #[must_use]
    pub fn whole(size: (u32, u32)) -> Self {
        Self {
            image: size,
            origin: (0, 0),
            size,
        }
    }

    /// The clip-space transform that maps the whole image's clip space to this target's: an
    /// off-centre sub-frustum of the same camera, so every pixel of the target is the same
    /// pixel of the whole image (the identity for a whole image).
    #[must_use]
    pub fn clip_transform(&self) -> DMat4 {
        let (iw, ih) = (f64::from(self.image.0), f64::from(self.image.1));
        let (x, y) = (f64::from(self.origin.0), f64::from(self.origin.1));
        let (w, h) = (f64::from(self.size.0), f64::from(self.size.1));
        let (sx, sy) = (iw / w, ih / h);
        // The target's centre in the image's NDC (y up, rows down).
        let cx = (x + w / 2.0) / iw * 2.0 - 1.0;
        let cy = 1.0 - (y + h / 2.0) / ih * 2.0;
        DMat4::from_cols(
            glam::DVec4::new(sx, 0.0, 0.0, 0.0),
            glam::DVec4::new(0.0, sy, 0.0, 0.0),
            glam::DVec4::Z,
            glam::DVec4::new(-sx * cx, -sy * cy, 0.0, 1.0),
        )
    }
}

/// The head of WGSL `LightTable` (a storage buffer, `shaders/mesh.wgsl`): how many lights of
/// each kind the sorted list holds. The lights past the uniform array follow it. The counts are
/// in storage, not in [`FrameRaw`], because lavapipe recompiles (and leaks) a stage on every
/// draw when a uniform value decides one of its branches.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable, PartialEq, Eq)]
pub struct LightCountsRaw {
    /// Directional lights, first in the sorted list; then point lights, then spotlights; the
    /// fourth is unused (0).
    pub counts: [u32; 4],
}

impl LightCountsRaw {
    /// The counts of `lights` by kind.
    #[must_use]
    pub fn new(lights: &[Light]) -> Self {
        let count = |f: fn(&Light) -> bool| lights.iter().filter(|l| f(l)).count() as u32;
        Self {
            counts: [
                count(|l| matches!(l.kind, LightKind::Directional { .. })),
                count(|l| matches!(l.kind, LightKind::Point { .. })),
                count(|l| matches!(l.kind, LightKind::Spot { .. })),
                0,
            ],
        }
    }
}

/// The lights in the order the shaders read them: directional, then point, then spot (each kind
/// in scene order).
pub fn sorted_lights(lights: &[Light]) -> impl Iterator<Item = &Light> + Clone {
    let rank = |l: &Light| match l.kind {
        LightKind::Directional { .. } => 0,
        LightKind::Point { .. } => 1,
        LightKind::Spot { .. } => 2,
    };
    (0..3).flat_map(move |r| lights.iter().filter(move |l| rank(l) == r))
}

/// WGSL `Light`.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable, PartialEq)]
pub struct LightRaw {
    /// Camera-relative position.
    pub position: [f32; 3],
    /// `LIGHT_*`.
    pub kind: u32,
    /// Unit direction of travel.
    pub direction: [f32; 3],
    /// cos(cone_deg).
    pub cos_outer: f32,
    /// I_p.
    pub radiance: [f32; 3],
    /// cos(inner_cone_deg).
    pub cos_inner: f32,
    /// c1, c2, c3.
    pub attenuation: [f32; 3],
    /// 0: no shadow; else 1 + the index of its [`ShadowViewRaw`] (the lit shaders' views).
    pub shadow: u32,
}

/// The lit shaders' shadow views (one per light that casts shadows): a uniform array of this
/// many. 128 × 96 bytes = 12 KiB, within the 16 KiB every backend has.
pub const MAX_SHADOW_VIEWS: u32 = 128;

/// The shaders' per-light shadow kind (WGSL `shadow_of`): 0 no map, 1 one map, this a cube.
pub const SHADOW_CUBE_CODE: u32 = 2;

/// WGSL `ShadowView`: one shadow map's view (a layer of the shadow texture).
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable, PartialEq)]
pub struct ShadowViewRaw {
    /// Camera-relative world → the light's clip space (reversed depth): the map's, or for a
    /// cube its +x face's (the shader projects onto each face itself).
    pub view_proj: [[f32; 4]; 4],
    /// x, y: a texel's world size at the point is `x + y · clip.w`; z: the normal offset in
    /// texels; w: one texel in texture coordinates (1 / resolution).
    pub texel: [f32; 4],
    /// x: 1 / tan of a cube face's half angle, y: its near plane (a cube); z: the first layer;
    /// w: 1 for a cube of six layers, 0 for one map.
    pub cube: [f32; 4],
}

/// WGSL `Object`.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable, PartialEq)]
pub struct ObjectRaw {
    /// Model → camera-relative world.
    pub model: [[f32; 4]; 4],
    /// Upper 3×3: signed cofactor of the model's linear part.
    pub normal_matrix: [[f32; 4]; 4],
    /// rgb: k_a.
    pub ka: [f32; 4],
    /// rgb: k_d.
    pub kd: [f32; 4],
    /// k_s.
    pub ks: [f32; 3],
    /// n.
    pub shininess: f32,
    /// x: +1, or -1 when the model matrix flips winding.
    pub facing: [f32; 4],
    /// rgb: k_e.
    pub ke: [f32; 4],
    /// x: the opacity; y: the mask's cutoff (0 without a mask); z: the normal map's scale.
    pub alpha: [f32; 4],
    /// The texture-coordinate transforms of the k_a, k_d, k_s, k_e and normal maps, two rows
    /// each (u, then v) of the 2×3 affine matrix acting on (u, v, 1); identity where there is no
    /// map.
    pub uv: [[f32; 4]; 10],
}

fn v3(v: DVec3) -> [f32; 3] {
    v.as_vec3().to_array()
}

fn v4(v: DVec3) -> [f32; 4] {
    v.as_vec3().extend(0.0).to_array()
}

impl FrameRaw {
    /// The frame uniform of `scene` seen by `camera` into the target `viewport` describes.
    #[must_use]
    pub fn new(scene: &Scene, camera: &Camera, viewport: Viewport, form: SpecularForm) -> Self {
        let (width, height) = viewport.image;
        let aspect = f64::from(width) / f64::from(height.max(1));
        let view_proj = viewport.clip_transform() * camera.view_projection(aspect);
        Self {
            view_proj: view_proj.as_mat4().to_cols_array_2d(),
            ambient: v4(scene.ambient.radiance()),
            specular_form: match form {
                SpecularForm::Phong => SPECULAR_PHONG,
                SpecularForm::BlinnPhong => SPECULAR_BLINN_PHONG,
            },
            viewport_width: width,
            viewport_height: height,
            tone_map: match scene.image.tone_map {
                ToneMap::Clamp => TONE_CLAMP,
                ToneMap::Reinhard => TONE_REINHARD,
                ToneMap::None => TONE_NONE,
            },
            tile_x: viewport.origin.0,
            tile_y: viewport.origin.1,
            reserved: [0; 2],
        }
    }
}

impl LightRaw {
    /// A light in camera-relative coordinates (`eye` subtracted in f64).
    #[must_use]
    pub fn new(light: &Light, eye: DVec3) -> Self {
        let mut raw = Self {
            radiance: v3(light.radiance()),
            attenuation: v3(DVec3::from_array(light.attenuation().to_array())),
            cos_outer: -1.0,
            cos_inner: -1.0,
            ..Self::zeroed()
        };
        match light.kind {
            LightKind::Point { position, .. } => {
                raw.kind = LIGHT_POINT;
                raw.position = v3(position - eye);
            }
            LightKind::Spot {
                position,
                direction,
                cone_deg,
                inner_cone_deg,
                ..
            } => {
                raw.kind = LIGHT_SPOT;
                raw.position = v3(position - eye);
                raw.direction = v3(direction.normalize());
                raw.cos_outer = cone_deg.to_radians().cos() as f32;
                raw.cos_inner = inner_cone_deg.to_radians().cos() as f32;
            }
            LightKind::Directional { direction, .. } => {
                raw.kind = LIGHT_DIRECTIONAL;
                raw.direction = v3(direction.normalize());
            }
        }
        raw
    }
}

impl ObjectRaw {
    /// An object's transform (made camera-relative in f64, for vertices uploaded relative to
    /// `mesh_origin`: [`MeshInfo::origin`](crate::gpu::low_level::MeshInfo::origin)) and
    /// material, whose maps index `textures`.
    #[must_use]
    pub fn new(
        object: &Object,
        material: &Material,
        textures: &[crate::texture::TextureMap],
        eye: DVec3,
        mesh_origin: Vec3,
    ) -> Self {
        let model = object.transform.matrix();
        let relative =
            DMat4::from_translation(-eye) * super::mesh_origin::placed(model, mesh_origin);
        let n = object.transform.normal_matrix();
        let normal_matrix = Mat4::from_cols(
            n.x_axis.as_vec3().extend(0.0),
            n.y_axis.as_vec3().extend(0.0),
            n.z_axis.as_vec3().extend(0.0),
            Vec4::W,
        );
        let flips = model.determinant() < 0.0;
        Self {
            model: relative.as_mat4().to_cols_array_2d(),
            normal_matrix: normal_matrix.to_cols_array_2d(),
            ka: v4(material.ka),
            kd: v4(material.kd),
            ks: v3(material.ks),
            shininess: material.n as f32,
            facing: [if flips { -1.0 } else { 1.0 }, 0.0, 0.0, 0.0],
            ke: v4(material.ke),
            alpha: [
                material.opacity as f32,
                material.alpha_mode.cutoff().unwrap_or(0.0) as f32,
                material.normal_scale as f32,
                0.0,
            ],
            uv: uv_rows(material, textures),
        }
    }
}

/// The rows of [`ObjectRaw::uv`].
fn uv_rows(material: &Material, textures: &[crate::texture::TextureMap]) -> [[f32; 4]; 10] {
    let mut rows = [[0.0; 4]; 10];
    for (k, slot) in material.maps.slots().into_iter().enumerate() {
        let m = slot
            .and_then(|t| textures.get(t))
            .map_or(glam::DMat3::IDENTITY, |t| t.transform.matrix());
        rows[2 * k] = [m.x_axis.x as f32, m.y_axis.x as f32, m.z_axis.x as f32, 0.0];
        rows[2 * k + 1] = [m.x_axis.y as f32, m.y_axis.y as f32, m.z_axis.y as f32, 0.0];
    }
    rows
}

/// The vertex of a smooth (Gouraud or Phong) mesh.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable, PartialEq)]
pub struct SmoothVertex {
    /// Model-space position.
    pub position: [f32; 3],
    /// Model-space averaged normal (zero where undefined).
    pub normal: [f32; 3],
}

/// The vertex of a faceted (flat) mesh: every vertex of a polygon carries its normal and centroid.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable, PartialEq)]
pub struct FacetVertex {
    /// Model-space position.
    pub position: [f32; 3],
    /// Model-space unit normal of the polygon (zero if degenerate).
    pub face_normal: [f32; 3],
    /// Model-space centroid of the polygon.
    pub face_center: [f32; 3],
}

impl SmoothVertex {
    /// The vertex buffer layout (locations 0 and 1).
    pub const LAYOUT: wgpu::VertexBufferLayout<'static> = wgpu::VertexBufferLayout {
        array_stride: std::mem::size_of::<SmoothVertex>() as u64,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3],
    };
    /// Location 0 alone at this stride, for a vertex stage that reads positions only (the
    /// floor): a pipeline declares no attribute its shader leaves unread (the validation layer
    /// warns of each, `UNASSIGNED-CoreValidation-Shader-OutputNotConsumed`).
    pub const POSITION_LAYOUT: wgpu::VertexBufferLayout<'static> = wgpu::VertexBufferLayout {
        array_stride: std::mem::size_of::<SmoothVertex>() as u64,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &wgpu::vertex_attr_array![0 => Float32x3],
    };
}

impl FacetVertex {
    /// The vertex buffer layout (locations 0, 1 and 2).
    pub const LAYOUT: wgpu::VertexBufferLayout<'static> = wgpu::VertexBufferLayout {
        array_stride: std::mem::size_of::<FacetVertex>() as u64,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x3],
    };
    /// Location 0 alone at this stride (see [`SmoothVertex::POSITION_LAYOUT`]).
    pub const POSITION_LAYOUT: wgpu::VertexBufferLayout<'static> = wgpu::VertexBufferLayout {
        array_stride: std::mem::size_of::<FacetVertex>() as u64,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &wgpu::vertex_attr_array![0 => Float32x3],
    };
}

/// `Vec3` to an array (for vertex building).
#[must_use]
pub(crate) fn arr(v: Vec3) -> [f32; 3] {
    v.to_array()
}

#[cfg(test)]
mod tests;
