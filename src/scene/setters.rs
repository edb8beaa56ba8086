//! Scenes in code: constructors with the defaults of scene files, and chained setters.
//!
//! ```
//! use shade::glam::DVec3;
//! use shade::scene::{Light, Material, MeshSource, Object, Scene};
//!
//! let mut scene = Scene::new().size(320, 240).ambient(0.1).looking_at(DVec3::new(0.0, 2.0, 6.0), DVec3::ZERO);
//! let red = scene.add_material("red", Material::of_color(DVec3::new(0.8, 0.1, 0.1)).shininess(40.0));
//! let scene = scene
//!     .light(Light::point(DVec3::new(3.0, 4.0, 5.0)).intensity(0.8).attenuated(1.0, 0.05, 0.0))
//!     .light(Light::spot(DVec3::new(0.0, 5.0, 0.0), -DVec3::Y, 25.0).inner_cone(20.0).color(DVec3::new(0.2, 1.0, 0.2)))
//!     .object(Object::new(MeshSource::sphere(48)).material(red))
//!     .object(Object::new(MeshSource::cube()).translate(DVec3::new(2.0, 0.0, 0.0)).scale(0.5));
//! scene.validate()?;
//! assert_eq!((scene.lights.len(), scene.objects.len()), (2, 2));
//! # Ok::<(), shade::SceneError>(())
//! ```

use std::path::PathBuf;

use glam::DVec3;

use super::{
    Ambient, Attenuation, BuiltinMesh, Camera, Light, LightKind, Material, MeshSource, Object,
    Scene, ShadingMode, Transform,
};

impl Scene {
    /// An empty scene with the defaults of a scene file: 640×480, the default camera, no
    /// lights, no ambient, no objects and the default material at index 0.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// The image size in pixels.
    #[must_use]
    pub fn size(mut self, width: u32, height: u32) -> Self {
        (self.image.width, self.image.height) = (width, height);
        self
    }

    /// White ambient light of `intensity`.
    #[must_use]
    pub fn ambient(mut self, intensity: f64) -> Self {
        self.ambient = Ambient {
            color: DVec3::ONE,
            intensity,
        };
        self
    }

    /// The camera at `eye` looking at `target` (the other camera settings kept).
    #[must_use]
    pub fn looking_at(mut self, eye: DVec3, target: DVec3) -> Self {
        (self.camera.eye, self.camera.target) = (eye, target);
        self
    }

    /// `camera` instead of the current one.
    #[must_use]
    pub fn camera(mut self, camera: Camera) -> Self {
        self.camera = camera;
        self
    }

    /// `light` added.
    #[must_use]
    pub fn light(mut self, light: Light) -> Self {
        self.lights.push(light);
        self
    }

    /// `object` added.
    #[must_use]
    pub fn object(mut self, object: Object) -> Self {
        self.objects.push(object);
        self
    }

    /// Every object shaded `mode` unless it chooses its own.
    #[must_use]
    pub fn shading_mode(mut self, mode: ShadingMode) -> Self {
        self.shading.mode = mode;
        self
    }
}

impl Camera {
    /// A camera at `eye` looking at `target`, with the default up (+y), field of view (40°)
    /// and clipping planes (0.1, 100).
    #[must_use]
    pub fn new(eye: DVec3, target: DVec3) -> Self {
        Self {
            eye,
            target,
            ..Self::default()
        }
    }

    /// The vertical field of view in degrees.
    #[must_use]
    pub fn fov(mut self, fov_y_deg: f64) -> Self {
        self.fov_y_deg = fov_y_deg;
        self
    }
}

crate::chain::chained!(Light {
    /// The RGB colour.
    color: DVec3,
    /// The scalar intensity.
    intensity: f64,
});

impl Light {
    /// A white point light of intensity 1 at `position`, not attenuated.
    #[must_use]
    pub fn point(position: DVec3) -> Self {
        Light::new(LightKind::Point {
            position,
            attenuation: Attenuation::NONE,
        })
    }

    /// A white spotlight of intensity 1 at `position` shining along `direction`, with a hard
    /// edge at `cone_deg` from its axis (see [`Light::inner_cone`]), not attenuated.
    #[must_use]
    pub fn spot(position: DVec3, direction: DVec3, cone_deg: f64) -> Self {
        Light::new(LightKind::Spot {
            position,
            direction,
            cone_deg,
            inner_cone_deg: cone_deg,
            attenuation: Attenuation::NONE,
        })
    }

    /// A white directional light of intensity 1 travelling along `direction`.
    #[must_use]
    pub fn directional(direction: DVec3) -> Self {
        Light::new(LightKind::Directional { direction })
    }

    /// Distance attenuation `min(1 / (c1 + c2 d + c3 d²), 1)` of a point or spot light (a
    /// directional light has none: unchanged).
    #[must_use]
    pub fn attenuated(self, c1: f64, c2: f64, c3: f64) -> Self {
        self.attenuated_by(Attenuation {
            constant: c1,
            linear: c2,
            quadratic: c3,
        })
    }

    /// [`Light::attenuated`] with the coefficients as an [`Attenuation`].
    #[must_use]
    pub fn attenuated_by(mut self, a: Attenuation) -> Self {
        if let LightKind::Point { attenuation, .. } | LightKind::Spot { attenuation, .. } =
            &mut self.kind
        {
            *attenuation = a;
        }
        self
    }

    /// A spotlight's soft edge: full inside `inner_cone_deg`, a smoothstep out to its cone
    /// (other lights: unchanged).
    #[must_use]
    pub fn inner_cone(mut self, inner_cone_deg: f64) -> Self {
        if let LightKind::Spot {
            inner_cone_deg: inner,
            ..
        } = &mut self.kind
        {
            *inner = inner_cone_deg;
        }
        self
    }

    /// Whether the light casts shadows: surfaces between it and a point block its direct term
    /// (drawn with a shadow map, see [`crate::scene::ShadowSettings`]).
    #[must_use]
    pub fn shadowed(mut self, on: bool) -> Self {
        self.shadows = on;
        self
    }
}

impl Material {
    /// `k_a = k_d = color`, with the default specular highlight (`k_s = 0.2`, `n = 10`).
    #[must_use]
    pub fn of_color(color: DVec3) -> Self {
        Self {
            ka: color,
            kd: color,
            ..Self::default()
        }
    }

    /// `k_a = k_d = color` and no specular term.
    #[must_use]
    pub fn matte(color: DVec3) -> Self {
        Self {
            ka: color,
            kd: color,
            ks: DVec3::ZERO,
            n: 0.0,
            ..Self::default()
        }
    }

    /// The emission k_e: light the surface gives off with no light at all, added before the tone
    /// map in every mode.
    #[must_use]
    pub fn emission(mut self, ke: DVec3) -> Self {
        self.ke = ke;
        self
    }

    /// k_e multiplied by the scene's texture `index`.
    #[must_use]
    pub fn ke_map(mut self, index: usize) -> Self {
        self.maps.ke = Some(index);
        self
    }

    /// The scene's texture `index` as the tangent-space normal map, scaled by `scale`
    /// ([`Maps::normal`](crate::scene::Maps::normal)).
    #[must_use]
    pub fn normal_map(mut self, index: usize, scale: f64) -> Self {
        self.maps.normal = Some(index);
        self.normal_scale = scale;
        self
    }

    /// Whether both sides are drawn ([`Material::double_sided`]); `false` culls back faces.
    #[must_use]
    pub fn double_sided(mut self, both: bool) -> Self {
        self.double_sided = both;
        self
    }

    /// The base colour's alpha factor ([`Material::opacity`]).
    #[must_use]
    pub fn opacity(mut self, alpha: f64) -> Self {
        self.opacity = alpha;
        self
    }

    /// The surface is blended over what is behind it with its alpha
    /// ([`AlphaMode::Blend`](crate::scene::AlphaMode::Blend)).
    #[must_use]
    pub fn alpha_blend(mut self) -> Self {
        self.alpha_mode = crate::scene::AlphaMode::Blend;
        self
    }

    /// Pixels whose alpha is below `cutoff` are dropped ([`AlphaMode::Mask`](crate::scene::AlphaMode::Mask)).
    #[must_use]
    pub fn alpha_mask(mut self, cutoff: f64) -> Self {
        self.alpha_mode = crate::scene::AlphaMode::Mask { cutoff };
        self
    }

    /// The ambient coefficient k_a.
    #[must_use]
    pub fn ambient(mut self, ka: DVec3) -> Self {
        self.ka = ka;
        self
    }

    /// The diffuse coefficient k_d.
    #[must_use]
    pub fn diffuse(mut self, kd: DVec3) -> Self {
        self.kd = kd;
        self
    }

    /// The specular coefficient k_s.
    #[must_use]
    pub fn specular(mut self, ks: DVec3) -> Self {
        self.ks = ks;
        self
    }

    /// The specular exponent n.
    #[must_use]
    pub fn shininess(mut self, n: f64) -> Self {
        self.n = n;
        self
    }

    /// k_a multiplied by the scene's texture `index` ([`Scene::add_texture`](super::Scene::add_texture)).
    #[must_use]
    pub fn ka_map(mut self, index: usize) -> Self {
        self.maps.ka = Some(index);
        self
    }

    /// k_d multiplied by the scene's texture `index`.
    #[must_use]
    pub fn kd_map(mut self, index: usize) -> Self {
        self.maps.kd = Some(index);
        self
    }

    /// k_s multiplied by the scene's texture `index`.
    #[must_use]
    pub fn ks_map(mut self, index: usize) -> Self {
        self.maps.ks = Some(index);
        self
    }
}

impl MeshSource {
    /// The built-in cube from -1 to 1, one quad a face.
    #[must_use]
    pub fn cube() -> Self {
        Self::Builtin {
            shape: BuiltinMesh::Cube,
            segments: 1,
        }
    }

    /// The built-in unit sphere, `segments` around its axis.
    #[must_use]
    pub fn sphere(segments: u32) -> Self {
        Self::Builtin {
            shape: BuiltinMesh::Sphere,
            segments,
        }
    }

    /// The built-in torus, `segments` around its axis.
    #[must_use]
    pub fn torus(segments: u32) -> Self {
        Self::Builtin {
            shape: BuiltinMesh::Torus,
            segments,
        }
    }

    /// The built-in 2×2 plane in XZ facing +y, one quad.
    #[must_use]
    pub fn plane() -> Self {
        Self::Builtin {
            shape: BuiltinMesh::Plane,
            segments: 1,
        }
    }

    /// A model file (.obj, .gltf, .glb).
    #[must_use]
    pub fn file(path: impl Into<PathBuf>) -> Self {
        Self::File(path.into())
    }
}

impl Object {
    /// `mesh` with the default material (index 0), at the origin, in the scene's shading mode.
    #[must_use]
    pub fn new(mesh: MeshSource) -> Self {
        Self {
            mesh,
            material: 0,
            transform: Transform::default(),
            shading: None,
        }
    }

    /// The material at `index` of the scene's materials ([`Scene::add_material`] returns it).
    #[must_use]
    pub fn material(mut self, index: usize) -> Self {
        self.material = index;
        self
    }

    /// Moved by `offset`.
    #[must_use]
    pub fn translate(mut self, offset: DVec3) -> Self {
        self.transform.translate = offset;
        self
    }

    /// Rotated by Euler angles in degrees (about x, then y, then z).
    #[must_use]
    pub fn rotate_deg(mut self, angles: DVec3) -> Self {
        self.transform.rotate_deg = angles;
        self
    }

    /// Scaled uniformly by `factor`.
    #[must_use]
    pub fn scale(mut self, factor: f64) -> Self {
        self.transform.scale = DVec3::splat(factor);
        self
    }

    /// Scaled by `factors` per axis.
    #[must_use]
    pub fn scale_xyz(mut self, factors: DVec3) -> Self {
        self.transform.scale = factors;
        self
    }

    /// Shaded `mode` whatever the scene's mode.
    #[must_use]
    pub fn shading(mut self, mode: ShadingMode) -> Self {
        self.shading = Some(mode);
        self
    }
}
