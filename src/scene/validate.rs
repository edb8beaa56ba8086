//! The rules of scene files, applied to a scene however it was made: [`Scene::validate`]. Each
//! rule names the key as a scene file would (`light[1].cone_deg`, `material.red.ka`) and the
//! allowed range, in the same words the TOML reader uses.

use glam::DVec3;

use super::ranges::{
    camera_rule, inner_cone_rule, uv_ok, Range, ATTENUATION, COEFFICIENT, COLOR, CONE_ANGLE,
    DIRECTION_RULE, FIELD_OF_VIEW, FINITE, FRACTION, IMAGE_SIDE, NON_NEGATIVE, POSITIVE, SEGMENTS,
    UV_RULE,
};
use super::{Light, LightKind, Maps, MeshSource, Scene, SceneError};

/// The first rule a value breaks.
type Checked = Result<(), SceneError>;

fn bad(key: impl Into<String>, message: impl Into<String>) -> SceneError {
    SceneError::Value {
        key: key.into(),
        message: message.into(),
    }
}

fn number(key: &str, v: f64, range: Range) -> Checked {
    range.check(v).map(|_| ()).map_err(|m| bad(key, m))
}

fn vector(key: &str, v: DVec3, range: Range) -> Checked {
    for c in v.to_array() {
        number(key, c, range)?;
    }
    Ok(())
}

fn direction(key: &str, v: DVec3) -> Checked {
    vector(key, v, FINITE)?;
    if v.length_squared() > 0.0 && v.length_squared().is_finite() {
        Ok(())
    } else {
        Err(bad(key, DIRECTION_RULE))
    }
}

impl Scene {
    /// Checks every rule the scene file reader applies, for a scene built in code or changed
    /// since it was read: image sizes in `1..=65536`, a camera whose eye differs from its target
    /// with an up not parallel to the view, `near` in `(0, far)`, `fov_y_deg` in `(0, 180)`,
    /// finite positions, non-zero directions, colours and intensities `>= 0`, cones in `[0, 180]`
    /// with the inner one no wider, coefficients in `0..1`, exponents `>= 0`, segments in
    /// `1..=4096`, finite transforms and material indices that exist. The renderer runs it in
    /// [`Renderer::prepare`](crate::Renderer::prepare) and on every update.
    ///
    /// ```
    /// let mut scene = shade::Scene::demo();
    /// assert!(scene.validate().is_ok());
    /// scene.camera.target = scene.camera.eye;
    /// let err = scene.validate().unwrap_err();
    /// assert_eq!(err.to_string(), "`camera.target`: eye and target must differ");
    /// ```
    ///
    /// # Errors
    /// [`SceneError::Value`] naming the key and the allowed range.
    pub fn validate(&self) -> Result<(), SceneError> {
        self.validate_image()?;
        self.validate_camera()?;
        vector("ambient.color", self.ambient.color, COLOR)?;
        number("ambient.intensity", self.ambient.intensity, NON_NEGATIVE)?;
        for (i, light) in self.lights.iter().enumerate() {
            validate_light(i, light)?;
        }
        self.shadows.validate()?;
        for (name, m) in &self.materials {
            let key = |field: &str| format!("material.{name}.{field}");
            vector(&key("ka"), m.ka, COEFFICIENT)?;
            vector(&key("kd"), m.kd, COEFFICIENT)?;
            vector(&key("ks"), m.ks, COEFFICIENT)?;
            number(&key("n"), m.n, NON_NEGATIVE)?;
            vector(&key("ke"), m.ke, COEFFICIENT)?;
            number(&key("opacity"), m.opacity, FRACTION)?;
            number(&key("normal_scale"), m.normal_scale, FINITE)?;
            if let Some(cutoff) = m.alpha_mode.cutoff() {
                number(&key("alpha_cutoff"), cutoff, FRACTION)?;
            }
            for (slot, map) in Maps::KEYS.iter().zip(m.maps.slots()) {
                if let Some(t) = map.filter(|&t| t >= self.textures.len()) {
                    return Err(bad(
                        key(slot),
                        format!(
                            "texture index {t} is out of range: the scene has {} textures",
                            self.textures.len()
                        ),
                    ));
                }
            }
        }
        for (i, t) in self.textures.iter().enumerate() {
            let key = |field: &str| format!("textures[{i}].{field}");
            for (field, v) in [
                ("transform.offset", t.transform.offset),
                ("transform.scale", t.transform.scale),
            ] {
                if !uv_ok(v.to_array()) {
                    return Err(bad(key(field), UV_RULE));
                }
            }
            number(&key("transform.rotation"), t.transform.rotation, FINITE)?;
        }
        for (i, o) in self.objects.iter().enumerate() {
            let key = |field: &str| format!("object[{i}].{field}");
            if o.material >= self.materials.len() {
                return Err(bad(
                    key("material"),
                    format!(
                        "material index {} is out of range: the scene has {} materials",
                        o.material,
                        self.materials.len()
                    ),
                ));
            }
            if let MeshSource::Builtin { segments, .. } = o.mesh {
                SEGMENTS
                    .check(i64::from(segments))
                    .map_err(|m| bad(key("segments"), m))?;
            }
            vector(&key("translate"), o.transform.translate, FINITE)?;
            vector(&key("rotate_deg"), o.transform.rotate_deg, FINITE)?;
            vector(&key("scale"), o.transform.scale, FINITE)?;
        }
        Ok(())
    }

    fn validate_image(&self) -> Checked {
        for (key, v) in [
            ("image.width", self.image.width),
            ("image.height", self.image.height),
        ] {
            IMAGE_SIDE.check(i64::from(v)).map_err(|m| bad(key, m))?;
        }
        vector("image.background", self.image.background, COLOR)
    }

    fn validate_camera(&self) -> Checked {
        let c = &self.camera;
        vector("camera.eye", c.eye, FINITE)?;
        vector("camera.target", c.target, FINITE)?;
        vector("camera.up", c.up, FINITE)?;
        number("camera.fov_y_deg", c.fov_y_deg, FIELD_OF_VIEW)?;
        number("camera.near", c.near, POSITIVE)?;
        number("camera.far", c.far, POSITIVE)?;
        camera_rule(c.eye, c.target, c.up, (c.near, c.far))
            .map_err(|(field, message)| bad(format!("camera.{field}"), message))?;
        Ok(())
    }
}

fn validate_light(i: usize, light: &Light) -> Checked {
    let key = |field: &str| format!("light[{i}].{field}");
    vector(&key("color"), light.color, COLOR)?;
    number(&key("intensity"), light.intensity, NON_NEGATIVE)?;
    match light.kind {
        LightKind::Point { position, .. } => vector(&key("position"), position, FINITE)?,
        LightKind::Spot {
            position,
            direction: d,
            cone_deg,
            inner_cone_deg,
            ..
        } => {
            vector(&key("position"), position, FINITE)?;
            direction(&key("direction"), d)?;
            number(&key("cone_deg"), cone_deg, CONE_ANGLE)?;
            number(&key("inner_cone_deg"), inner_cone_deg, CONE_ANGLE)?;
            inner_cone_rule(cone_deg, inner_cone_deg).map_err(|m| bad(key("inner_cone_deg"), m))?;
        }
        LightKind::Directional { direction: d, .. } => direction(&key("direction"), d)?,
    }
    let a = light.attenuation();
    let factors = DVec3::new(a.constant, a.linear, a.quadratic);
    vector(&key("attenuation"), factors, ATTENUATION)
}

#[cfg(all(test, feature = "scene-files"))]
mod tests {
    use super::*;
    use crate::scene::{BuiltinMesh, Object, Transform};

    fn broken(change: impl FnOnce(&mut Scene)) -> String {
        let mut s = Scene::demo();
        change(&mut s);
        s.validate().unwrap_err().to_string()
    }

    #[test]
    fn the_demo_and_every_shipped_scene_pass() {
        Scene::demo().validate().unwrap();
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes");
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            Scene::load(&path)
                .unwrap()
                .validate()
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        }
    }

    #[test]
    fn each_rule_names_its_key_and_range() {
        assert!(broken(|s| s.camera.target = s.camera.eye).contains("`camera.target`"));
        assert!(broken(|s| s.camera.up = s.camera.target - s.camera.eye).contains("`camera.up`"));
        assert!(broken(|s| s.camera.fov_y_deg = 180.0).contains("(0, 180)"));
        assert!(broken(|s| s.camera.near = s.camera.far).contains("`camera.far`"));
        assert!(broken(|s| s.image.width = 0).contains("1..=65536"));
        let inner = broken(|s| {
            s.lights
                .push(Light::spot(DVec3::Y, -DVec3::Y, 20.0).inner_cone(30.0))
        });
        assert!(
            inner.contains("inner_cone_deg") && inner.contains("<= cone_deg (20)"),
            "{inner}"
        );
        let nan = broken(|s| {
            s.lights[0].intensity = f64::NAN;
        });
        assert!(
            nan.contains("`light[0].intensity`") && nan.contains("NaN"),
            "{nan}"
        );
        let zero = broken(|s| {
            s.objects.push(Object {
                mesh: MeshSource::Builtin {
                    shape: BuiltinMesh::Sphere,
                    segments: 0,
                },
                material: 0,
                transform: Transform::default(),
                shading: None,
            })
        });
        assert!(
            zero.contains("segments") && zero.contains("1..=4096"),
            "{zero}"
        );
        assert!(broken(|s| s.objects[0].material = 99).contains("`object[0].material`"));
        assert!(broken(|s| s.materials[0].1.ka.x = 1.5).contains("material.default.ka"));
        assert!(broken(|s| s.objects[0].transform.scale.y = f64::INFINITY).contains("scale"));
    }

    /// Each range ends where its rule says: the last accepted value passes and the first one
    /// past it fails (cargo-mutants found these edges untested, docs/testing.md).
    #[test]
    fn each_range_ends_where_its_rule_says() {
        use crate::texture::{ColorSpace, TextureImage, TextureMap};
        let ok = |change: &dyn Fn(&mut Scene)| {
            let mut s = Scene::demo();
            change(&mut s);
            s.validate()
        };
        // n >= 0; a spot's inner cone may equal its cone.
        assert!(ok(&|s| s.materials[0].1.n = 0.0).is_ok());
        assert!(broken(|s| s.materials[0].1.n = -1e-9).contains(".n`"));
        let spot = |inner: f64| Light::spot(DVec3::Y, -DVec3::Y, 20.0).inner_cone(inner);
        assert!(ok(&|s| s.lights.push(spot(20.0))).is_ok());
        // A direction needs a non-zero, finite length (components finite but their squares not).
        let directional = |d: DVec3| Light::directional(d);
        assert!(ok(&|s| s.lights.push(directional(DVec3::new(0.0, -1e-150, 0.0)))).is_ok());
        for d in [DVec3::ZERO, DVec3::new(0.0, -1e200, 0.0)] {
            let e = broken(|s| s.lights.push(directional(d)));
            assert!(e.contains("non-zero, finite length"), "{d}: {e}");
        }
        // Camera: fov, near and far are each > 0.
        assert!(broken(|s| s.camera.fov_y_deg = 0.0).contains("(0, 180)"));
        assert!(broken(|s| s.camera.near = 0.0).contains("`camera.near`"));
        // far = 0 breaks its own rule before near < far.
        let far = broken(|s| s.camera.far = 0.0);
        assert!(far.contains("`camera.far`") && far.contains("> 0"), "{far}");
        // A map's texture index is below the texture count.
        let image =
            std::sync::Arc::new(TextureImage::new(1, 1, vec![[255; 4]], ColorSpace::Linear));
        let texture = TextureMap::new(image, "white");
        let mapped = |textures: usize, transform: Option<(glam::DVec2, glam::DVec2)>| {
            let texture = texture.clone();
            move |s: &mut Scene| {
                s.textures = vec![texture.clone(); textures];
                if let Some((offset, scale)) = transform {
                    s.textures[0].transform.offset = offset;
                    s.textures[0].transform.scale = scale;
                }
                s.materials[0].1.maps.kd = Some(0);
            }
        };
        assert!(ok(&mapped(1, None)).is_ok());
        assert!(broken(mapped(0, None)).contains("texture index 0 is out of range"));
        // A texture's offset and scale are each finite and within ±1e6.
        let v = glam::DVec2::splat;
        assert!(ok(&mapped(1, Some((v(-1e6), v(1e6))))).is_ok());
        for (offset, scale) in [
            (v(1.000_001e6), v(1.0)),
            (v(0.0), v(-1.000_001e6)),
            (v(f64::NAN), v(1.0)),
            (v(0.0), v(f64::INFINITY)),
        ] {
            let e = broken(mapped(1, Some((offset, scale))));
            assert!(e.contains("textures[0].transform"), "{offset} {scale}: {e}");
        }
    }
}
