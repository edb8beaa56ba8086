//! The key layer: what a renderer draws ([`Program`]), what each draw is ([`PipelineKind`]), and
//! the feature key — what a pipeline must be able to do for one object of one scene. Every
//! pipeline is built for its key, and keys that are equal share pipelines across objects, renders
//! and frames.
//!
//! Light counts: a key records, per kind of light, none, exactly one or several. Exactly one is
//! its own variant because it is the common case of golden tests and benchmarks and its shader
//! has no loop: on lavapipe the loop over the storage array cost about a sixth of a one-light
//! Phong frame (sphere-720p, `shade bench`). Beyond one, the loops run to the count in the light
//! table (a storage buffer, so that no driver specialises on it): constant loop bounds per count bucket (as `override` constants) let LLVM unroll the
//! loops, which made first draws up to 40 % slower with no gain in warm frames, and every bucket
//! boundary a scene crossed cost one more pipeline. A scene keeps its pipelines while lights
//! move, change colour or intensity, or are added to or removed from a kind that keeps several;
//! a new kind of light, a second light of a kind (or going back to one), crossing 256 lights in
//! all, the first non-trivial attenuation or soft spot edge, ambient appearing, or a material
//! gaining k_s needs other ones.

use std::collections::BTreeSet;
use std::fmt;

use crate::gpu::mesh_buffers::MeshInfo;
use crate::scene::{Light, LightKind, Object, Scene, ShadingMode, SpecularForm, ToneMap};

/// What a renderer draws every object with.
#[non_exhaustive]
#[derive(Debug, Clone, PartialEq, Eq, Hash, Default)]
pub enum Program {
    /// The illumination model in each object's shading mode, with shaders specialised to the
    /// scene's features: code a scene does not need is not in its shaders.
    #[default]
    Lit,
    /// The illumination model with the general shader: every feature compiled in and chosen at
    /// run time (for comparison with the specialised variants).
    General,
    /// The caller's WGSL function `fn user_shade(s: Surface) -> vec3<f32>` per pixel over the
    /// scene's meshes, or over the whole image (`shaders/custom.wgsl`, `docs/wgsl.md`).
    Custom(String),
    /// The benchmark floor: the scene's geometry, transforms, culling and depth test with a
    /// constant-colour fragment stage (`shaders/floor.wgsl`): what a frame costs without the
    /// illumination model.
    Floor,
    /// The illumination model specialised as for [`Program::Lit`], with each light's term
    /// replaced by its visibility V (1 lit, 0 in shadow, 1 for a light without shadows), read
    /// from its shadow map where the mode evaluates the model: drawn for a scene holding one
    /// light, without ambient light and emission, it is that light's shadow term
    /// ([`Term::Shadow`](crate::lighting::Term::Shadow), `render_terms`).
    Visibility,
}

/// What a pipeline draws.
#[non_exhaustive]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PipelineKind {
    /// One of the three shading modes of the illumination model.
    Mode(ShadingMode),
    /// A user's `user_shade` function per pixel over the scene's meshes.
    Custom,
    /// A user's `user_shade` function over one triangle covering the image.
    Fullscreen,
    /// The benchmark floor over the buffers the object's shading mode draws: the faceted ones
    /// (one vertex per polygon corner) for a flat object, else the smooth ones.
    Floor {
        /// Drawn from the faceted buffers (the object is shaded flat).
        faceted: bool,
    },
}

/// How many lights of a kind: `LightBucket(0)` (none), `LightBucket(1)` (exactly one: the
/// shader has no loop for the kind) or [`LightBucket::UNBOUNDED`] (several).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct LightBucket(pub u32);

impl LightBucket {
    /// Several lights of the kind, any number.
    pub const UNBOUNDED: LightBucket = LightBucket(u32::MAX);

    /// The bucket of `count` lights.
    #[must_use]
    pub fn of(count: usize) -> Self {
        match count {
            0 => LightBucket(0),
            1 => LightBucket(1),
            _ => Self::UNBOUNDED,
        }
    }

    /// Whether `count` lights fit.
    #[must_use]
    pub fn holds(self, count: usize) -> bool {
        count as u64 <= u64::from(self.0)
    }
}

impl fmt::Display for LightBucket {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.0 {
            0 => write!(f, "none"),
            1 => write!(f, "one"),
            _ => write!(f, "several"),
        }
    }
}

/// How fragments are written into the renderer's colour target (decided by its format).
#[non_exhaustive]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum TargetWrite {
    /// The colour as computed (8-bit and `Rgba32Float` targets).
    #[default]
    Value,
    /// Clamped to ±65504, the largest half float, so HDR values never become infinity
    /// (`Rgba16Float` targets).
    HalfClamped,
    /// The f32 bit pattern of the colour, into a `Rgba32Uint` target: the float target where the
    /// adapter cannot render to `Rgba32Float` (fragment entry points `fs_*_bits`).
    F32Bits,
}

impl TargetWrite {
    /// How a target of `format` is written.
    #[must_use]
    pub fn of(format: wgpu::TextureFormat) -> Self {
        match format {
            wgpu::TextureFormat::Rgba16Float => Self::HalfClamped,
            wgpu::TextureFormat::Rgba32Uint => Self::F32Bits,
            _ => Self::Value,
        }
    }
}

/// Everything that selects a shader variant and its pipeline.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct FeatureKey {
    /// Shading mode (or a user's shader).
    pub kind: PipelineKind,
    /// The specular form compiled in; `None` when the object's k_s is zero (no pow at all).
    pub specular: Option<SpecularForm>,
    /// The diffuse term k_d (L·N) is compiled in; left out where the object's k_d is zero (a
    /// specular term image, `render_terms`).
    pub diffuse: bool,
    /// Directional lights.
    pub directional: LightBucket,
    /// Point lights.
    pub point: LightBucket,
    /// Spotlights.
    pub spot: LightBucket,
    /// More lights than the uniform light array holds
    /// ([`UNIFORM_LIGHTS`](crate::gpu::uniforms::UNIFORM_LIGHTS)): the rest are read from a storage
    /// array.
    pub lights_overflow: bool,
    /// Some positional light's attenuation differs from (1, 0, 0).
    pub attenuation: bool,
    /// Some spotlight has a soft edge (inner cone narrower than the outer).
    pub spot_smooth: bool,
    /// The ambient term is non-zero for this object.
    pub ambient: bool,
    /// Some light casts shadows: lights' terms are multiplied by their visibility from a shadow
    /// map (bind group 3).
    pub shadows: bool,
    /// Texels per side of the shadow maps' filter (1: hard); 0 without shadows.
    pub shadow_kernel: u8,
    /// Back faces can be seen and need their own colour (Gouraud on an open mesh, or with the eye
    /// inside the object's bounds).
    pub two_sided: bool,
    /// Back faces of a closed mesh seen from outside are culled (they can only win a silhouette
    /// pixel they should not); `mirrored` says the model matrix flips winding.
    pub cull_back: bool,
    /// The model matrix flips winding (negative determinant): its outward faces are clockwise on
    /// screen, so culling removes the counter-clockwise ones.
    pub mirrored: bool,
    /// Phong fragments compute the geometric normal (from screen-space derivatives) as the
    /// fallback for vanishing or back-turned interpolated normals. Left out for a closed mesh
    /// seen from outside (back faces culled) whose vertex normals all agree with their faces
    /// ([`MeshInfo::normals_face_out`]): there the fallback can never be taken.
    pub geometric_normal: bool,
    /// The mesh has vertex colours (a second vertex buffer).
    pub vertex_color: bool,
    /// A texture map multiplies k_a (bind group 2, binding 0 and 1; the mesh's texture
    /// coordinates as a vertex buffer).
    pub map_ka: bool,
    /// A texture map multiplies k_d (bind group 2, bindings 2 and 3).
    pub map_kd: bool,
    /// A texture map multiplies k_s (bind group 2, bindings 4 and 5).
    pub map_ks: bool,
    /// A texture map multiplies k_e (bind group 2, bindings 6 and 7).
    pub map_ke: bool,
    /// The material emits (k_e is non-zero): the emission is added to the sum.
    pub emissive: bool,
    /// Pixels whose alpha (opacity × the k_d map's alpha) is below the material's cutoff are
    /// discarded ([`AlphaMode::Mask`](crate::scene::AlphaMode::Mask)).
    pub alpha_mask: bool,
    /// The fragment's alpha (opacity × the k_d map's alpha) blends it over what is behind
    /// ([`AlphaMode::Blend`](crate::scene::AlphaMode::Blend)): drawn after the opaque objects,
    /// back to front, without writing depth.
    pub alpha_blend: bool,
    /// A tangent-space normal map turns the normal per pixel (Phong only; bind group 2,
    /// bindings 8 and 9, and the mesh's tangents as a vertex buffer).
    pub normal_map: bool,
    /// Values are interpolated linearly in screen space (`[shading] interpolation = "screen"`),
    /// not with perspective correction.
    pub screen: bool,
    /// The tone map compiled in.
    pub tone: ToneMap,
    /// How fragments are written into the target (the renderer's colour format decides).
    pub target: TargetWrite,
    /// The general shader with every feature, chosen at run time ([`Program::General`]).
    pub general: bool,
    /// Each light's term is replaced by its visibility V, not multiplied by it, and the k_d map
    /// does not multiply it ([`Program::Visibility`]; feature `term_visibility`).
    pub term_visibility: bool,
}

/// What about the scene, beyond the object, decides its key.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub(crate) struct SceneFeatures {
    pub directional: LightBucket,
    pub point: LightBucket,
    pub spot: LightBucket,
    pub lights_overflow: bool,
    pub attenuation: bool,
    pub spot_smooth: bool,
    pub ambient: bool,
    /// The shadow filter's texels per side, if some light casts shadows.
    pub shadow_kernel: Option<u8>,
}

impl SceneFeatures {
    pub(crate) fn of(scene: &Scene) -> Self {
        let count = |f: fn(&Light) -> bool| scene.lights.iter().filter(|l| f(l)).count();
        Self {
            directional: LightBucket::of(count(|l| {
                matches!(l.kind, LightKind::Directional { .. })
            })),
            point: LightBucket::of(count(|l| matches!(l.kind, LightKind::Point { .. }))),
            spot: LightBucket::of(count(|l| matches!(l.kind, LightKind::Spot { .. }))),
            lights_overflow: scene.lights.len() > crate::gpu::uniforms::UNIFORM_LIGHTS as usize,
            attenuation: scene.lights.iter().any(|l| !l.attenuation().is_none()),
            spot_smooth: scene.lights.iter().any(|l| {
                matches!(l.kind, LightKind::Spot { cone_deg, inner_cone_deg, .. }
                    if (inner_cone_deg.to_radians().cos() - cone_deg.to_radians().cos()) > 1e-6)
            }),
            ambient: scene.ambient.radiance().max_element() > 0.0,
            shadow_kernel: scene
                .lights
                .iter()
                .any(Light::casts_shadows)
                .then(|| scene.shadows.filter.kernel().min(255) as u8),
        }
    }
}

impl FeatureKey {
    /// The key of `object` drawn as `kind` in a scene with `features`, into a target written as
    /// `target`.
    pub(crate) fn new(
        scene: &Scene,
        features: SceneFeatures,
        object: &Object,
        kind: PipelineKind,
        mesh: &MeshInfo,
        (general, target, term_visibility): (bool, TargetWrite, bool),
    ) -> Self {
        let vertex_color = mesh.has_colors;
        let screen = scene.shading.interpolation == crate::scene::Interpolation::Screen;
        // Maps apply to the illumination model's modes, on meshes with texture coordinates.
        let maps = scene.material_of(object).maps;
        let mapped = |slot: Option<usize>| {
            slot.is_some() && mesh.has_uvs && matches!(kind, PipelineKind::Mode(_))
        };
        let (map_ka, map_kd, map_ks, map_ke) = (
            mapped(maps.ka),
            mapped(maps.kd),
            mapped(maps.ks),
            mapped(maps.ke),
        );
        let m = scene.material_of(object);
        let alpha_mask = m.alpha_mode.cutoff().is_some() && matches!(kind, PipelineKind::Mode(_));
        let alpha_blend = m.alpha_mode.blends() && matches!(kind, PipelineKind::Mode(_));
        // Flat and Gouraud shading do not evaluate the model per pixel: a normal map there has
        // nothing to turn (docs/models.md).
        let normal_map = mapped(maps.normal) && kind == PipelineKind::Mode(ShadingMode::Phong);
        // A single-sided material shows its front faces only: its back faces are culled.
        let two_sided = m.double_sided && back_faces_visible(scene, object, mesh);
        // Culling and the vertex layout are the mesh's, not choices of the shader: the general
        // shader gets them too.
        let cull_back = !two_sided;
        let mirrored = cull_back && object.transform.matrix().determinant() < 0.0;
        if let PipelineKind::Floor { .. } = kind {
            return Self {
                kind,
                vertex_color,
                cull_back,
                mirrored,
                screen,
                target,
                ..Self::floor()
            };
        }
        // Shadows apply to the illumination model's modes.
        let shadow_kernel = features
            .shadow_kernel
            .filter(|_| matches!(kind, PipelineKind::Mode(_)));
        if general || !matches!(kind, PipelineKind::Mode(_)) {
            return Self {
                shadows: shadow_kernel.is_some(),
                shadow_kernel: shadow_kernel.unwrap_or(0),
                vertex_color,
                cull_back,
                mirrored,
                map_ka,
                map_kd,
                map_ks,
                map_ke,
                emissive: maps.ke.is_none() || map_ke,
                alpha_mask,
                alpha_blend,
                normal_map,
                screen,
                target,
                ..Self::general(kind)
            };
        }
        // Any light at all (the buckets hold u32::MAX for several: never add them up).
        let lit = [features.directional, features.point, features.spot]
            .iter()
            .any(|b| b.0 > 0);
        let specular = (lit && m.ks.max_element() > 0.0).then_some(scene.shading.specular);
        let diffuse = lit && m.kd.max_element() > 0.0;
        let ambient = features.ambient && m.ka.max_element() > 0.0;
        // An emission whose map cannot be drawn (no texture coordinates) is left out, not drawn
        // at its factor alone: the factor is often 1 where the map is mostly dark.
        let emissive = m.ke.max_element() > 0.0 && (maps.ke.is_none() || map_ke);
        Self {
            kind,
            specular,
            diffuse,
            directional: features.directional,
            point: features.point,
            spot: features.spot,
            lights_overflow: features.lights_overflow,
            attenuation: features.attenuation,
            spot_smooth: features.spot_smooth,
            ambient,
            shadows: lit && shadow_kernel.is_some(),
            shadow_kernel: if lit { shadow_kernel.unwrap_or(0) } else { 0 },
            two_sided: two_sided && kind == PipelineKind::Mode(ShadingMode::Gouraud),
            cull_back,
            mirrored,
            geometric_normal: kind == PipelineKind::Mode(ShadingMode::Phong)
                && !(cull_back && mesh.normals_face_out),
            vertex_color,
            // A map whose term is left out is not bound either (the k_d map also carries the
            // alpha of a mask).
            map_ka: map_ka && ambient,
            map_kd: map_kd && (diffuse || alpha_mask || alpha_blend),
            map_ks: map_ks && specular.is_some(),
            map_ke: map_ke && emissive,
            emissive,
            alpha_mask,
            alpha_blend,
            normal_map,
            screen,
            tone: scene.image.tone_map,
            target,
            general: false,
            term_visibility,
        }
    }

    /// The general shader of `kind`: every feature, light loops unbounded (for meshes without
    /// vertex colours).
    #[must_use]
    pub fn general(kind: PipelineKind) -> Self {
        Self {
            kind,
            specular: None,
            diffuse: true,
            directional: LightBucket::UNBOUNDED,
            point: LightBucket::UNBOUNDED,
            spot: LightBucket::UNBOUNDED,
            lights_overflow: true,
            attenuation: true,
            spot_smooth: true,
            ambient: true,
            shadows: false,
            shadow_kernel: 0,
            two_sided: true,
            cull_back: false,
            mirrored: false,
            geometric_normal: true,
            vertex_color: false,
            map_ka: false,
            map_kd: false,
            map_ks: false,
            map_ke: false,
            emissive: true,
            alpha_mask: false,
            alpha_blend: false,
            normal_map: false,
            screen: false,
            tone: ToneMap::Clamp,
            target: TargetWrite::Value,
            general: true,
            term_visibility: false,
        }
    }

    /// The benchmark floor's key over the smooth buffers: no lighting feature at all (its
    /// culling and vertex layout follow the mesh, as for every key).
    #[must_use]
    pub fn floor() -> Self {
        Self {
            kind: PipelineKind::Floor { faceted: false },
            specular: None,
            diffuse: false,
            directional: LightBucket(0),
            point: LightBucket(0),
            spot: LightBucket(0),
            lights_overflow: false,
            attenuation: false,
            spot_smooth: false,
            ambient: false,
            shadows: false,
            shadow_kernel: 0,
            two_sided: false,
            cull_back: false,
            mirrored: false,
            geometric_normal: false,
            vertex_color: false,
            map_ka: false,
            map_kd: false,
            map_ks: false,
            map_ke: false,
            emissive: false,
            alpha_mask: false,
            alpha_blend: false,
            normal_map: false,
            screen: false,
            tone: ToneMap::None,
            target: TargetWrite::Value,
            general: false,
            term_visibility: false,
        }
    }

    /// The preprocessor features of this key.
    #[must_use]
    pub fn features(&self) -> BTreeSet<&'static str> {
        let mut f = BTreeSet::new();
        let mut add = |on: bool, name: &'static str| {
            if on {
                f.insert(name);
            }
        };
        add(self.lights_overflow, "lights_overflow");
        add(self.directional.0 > 0, "directional");
        add(self.point.0 > 0, "point");
        add(self.spot.0 > 0, "spot");
        for (bucket, single, many) in [
            (self.directional, "directional_single", "directional_many"),
            (self.point, "point_single", "point_many"),
            (self.spot, "spot_single", "spot_many"),
        ] {
            add(bucket.0 == 1, single);
            add(bucket.0 > 1, many);
        }
        add(
            self.attenuation && (self.point.0 > 0 || self.spot.0 > 0),
            "attenuation",
        );
        add(self.spot_smooth && self.spot.0 > 0, "spot_smooth");
        add(self.ambient, "ambient");
        add(self.shadows, "shadows");
        add(self.shadows && self.shadow_kernel > 1, "shadow_pcf");
        add(self.two_sided, "two_sided");
        add(self.geometric_normal, "geometric_normal");
        add(self.vertex_color, "vertex_color");
        add(self.screen, "screen");
        add(self.map_ka, "map_ka");
        add(self.map_kd, "map_kd");
        add(self.map_ks, "map_ks");
        add(self.map_ke, "map_ke");
        add(self.emissive, "emissive");
        add(self.alpha_mask, "alpha_mask");
        add(self.alpha_blend, "alpha_blend");
        add(self.normal_map, "normal_map");
        add(self.textured(), "textured");
        add(self.target == TargetWrite::HalfClamped, "target_half");
        add(self.target == TargetWrite::F32Bits, "target_bits");
        add(self.tone == ToneMap::Clamp, "tone_clamp");
        add(self.tone == ToneMap::Reinhard, "tone_reinhard");
        add(self.term_visibility, "term_visibility");
        add(self.general || self.specular.is_some(), "specular");
        add(self.general || self.diffuse, "diffuse");
        add(
            self.general || self.specular == Some(SpecularForm::Phong),
            "specular_phong",
        );
        add(
            self.general || self.specular == Some(SpecularForm::BlinnPhong),
            "specular_blinn",
        );
        match self.kind {
            PipelineKind::Mode(ShadingMode::Flat) => add(true, "mode_flat"),
            PipelineKind::Mode(ShadingMode::Gouraud) => add(true, "mode_gouraud"),
            PipelineKind::Mode(ShadingMode::Phong) => add(true, "mode_phong"),
            // A user's function may call anything: every mode's helpers stay.
            PipelineKind::Custom | PipelineKind::Fullscreen => {
                add(true, "mode_flat");
                add(true, "mode_gouraud");
                add(true, "mode_phong");
            }
            // Bindings and transforms only; the vertex-colour input is not read.
            PipelineKind::Floor { .. } => {
                return BTreeSet::from_iter(
                    (self.target == TargetWrite::F32Bits).then_some("target_bits"),
                );
            }
        }
        if self.general {
            let mut all: BTreeSet<&'static str> =
                super::preprocess::KNOWN_FEATURES.iter().copied().collect();
            // The vertex layout and the target are the mesh's and the renderer's, not choices of
            // the shader.
            // Nor are the texture bindings and the interpolation: they are the object's.
            for (on, name) in [
                (self.shadows, "shadows"),
                (self.shadows && self.shadow_kernel > 1, "shadow_pcf"),
                (self.vertex_color, "vertex_color"),
                (self.map_ka, "map_ka"),
                (self.map_kd, "map_kd"),
                (self.map_ks, "map_ks"),
                (self.map_ke, "map_ke"),
                (self.alpha_mask, "alpha_mask"),
                (self.alpha_blend, "alpha_blend"),
                (self.normal_map, "normal_map"),
                (self.textured(), "textured"),
                (self.screen, "screen"),
                (self.term_visibility, "term_visibility"),
            ] {
                if !on {
                    all.remove(name);
                }
            }
            if self.target != TargetWrite::HalfClamped {
                all.remove("target_half");
            }
            if self.target != TargetWrite::F32Bits {
                all.remove("target_bits");
            }
            return all;
        }
        f
    }

    /// Whether some texture map is bound (bind group 2 and the texture-coordinate buffer).
    #[must_use]
    pub fn textured(&self) -> bool {
        self.map_ka || self.map_kd || self.map_ks || self.map_ke || self.normal_map
    }

    /// The part of the key that decides the WGSL source (all but the loop bounds' values).
    #[must_use]
    pub(crate) fn source_key(&self) -> Self {
        Self {
            cull_back: false,
            mirrored: false,
            ..*self
        }
    }
}

/// Whether the back faces of `object`, with a mesh of shape `info`, can be seen from the eye.
#[must_use]
pub(crate) fn back_faces_visible(scene: &Scene, object: &Object, info: &MeshInfo) -> bool {
    let t = &object.transform;
    if !info.closed || t.scale.abs().min_element() == 0.0 {
        return true;
    }
    let center = t.matrix().transform_point3(info.center.as_dvec3());
    let radius = f64::from(info.radius) * t.scale.abs().max_element();
    scene.camera.eye.distance(center) <= radius * 1.001
}

// How a key is shown (`shade shader`, errors, logs).
#[path = "key_display.rs"]
mod display;

#[cfg(test)]
#[path = "key_tests.rs"]
mod tests;
