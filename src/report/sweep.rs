//! What the report measures: the scenes (surface, tessellation, shading mode, light setup,
//! material) and the sets of them that `shade report` and `shade report --quick` sweep.

use glam::DVec3;

use crate::scene::{
    Ambient, Attenuation, BuiltinMesh, Encoding, Light, LightKind, Material, MeshSource, Object,
    Scene, ShadingMode, SpecularForm, Transform,
};

/// The background of every report render: magenta, which no surface of these scenes can show
/// (grey materials under white lights give r = g = b), so it marks the pixels nothing covers.
pub const BACKGROUND: DVec3 = DVec3::new(1.0, 0.0, 1.0);
/// [`BACKGROUND`] as stored with linear encoding.
pub const BACKGROUND_BYTES: [u8; 3] = [255, 0, 255];

/// Ambient reflection of every material (with ambient intensity [`AMBIENT`]).
pub const KA: f64 = 0.8;
/// Ambient intensity.
pub const AMBIENT: f64 = 0.05;
/// Diffuse reflection of every material.
pub const KD: f64 = 0.55;
/// Specular reflection of the specular materials (0 for the diffuse one).
pub const KS: f64 = 0.4;

/// The light setups of the sweep.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum LightSetup {
    /// One white directional light from the upper left, in front.
    Directional,
    /// A white point light and a white soft-edged spotlight, both attenuated with distance.
    PointSpot,
    /// One white directional light at 80° to the view direction, from the right: the
    /// terminator crosses the surface and highlights sit near the silhouette.
    Grazing,
    /// One white directional light along the view direction: no terminator in view (it lies on
    /// the silhouette), so Lambert's kink at `N·L = 0` is out of the picture.
    Headlight,
}

impl LightSetup {
    /// The three setups of the main sweep (the headlight is a diagnostic of its own).
    pub const ALL: [LightSetup; 3] = [
        LightSetup::Directional,
        LightSetup::PointSpot,
        LightSetup::Grazing,
    ];

    /// The name in the report's tables.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            LightSetup::Directional => "directional",
            LightSetup::PointSpot => "point+spot",
            LightSetup::Grazing => "grazing",
            LightSetup::Headlight => "headlight",
        }
    }

    /// The lights.
    #[must_use]
    pub fn lights(self) -> Vec<Light> {
        match self {
            LightSetup::Directional => {
                vec![Light::directional(DVec3::new(1.0, -1.0, -1.0).normalize())]
            }
            LightSetup::PointSpot => vec![
                Light::point(DVec3::new(2.5, 2.0, 3.0))
                    .intensity(1.4)
                    .attenuated_by(Attenuation {
                        constant: 1.0,
                        linear: 0.02,
                        quadratic: 0.01,
                    }),
                Light::spot(
                    DVec3::new(-2.0, 1.0, 3.0),
                    DVec3::new(2.0, -1.0, -3.0).normalize(),
                    14.0,
                )
                .inner_cone(9.0)
                .attenuated_by(Attenuation {
                    constant: 1.0,
                    linear: 0.0,
                    quadratic: 0.02,
                }),
            ],
            LightSetup::Headlight => vec![Light::directional(DVec3::NEG_Z)],
            LightSetup::Grazing => {
                let a = 80f64.to_radians();
                vec![Light::directional(
                    -DVec3::new(a.sin(), 0.15, a.cos()).normalize(),
                )]
            }
        }
    }
}

/// One lighting and material configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Case {
    /// The lights.
    pub lights: LightSetup,
    /// Specular form and exponent, or `None` for a diffuse material (`k_s = 0`).
    pub specular: Option<(SpecularForm, f64)>,
}

impl Case {
    /// `"phong"`, `"blinn-phong"` or `"none"`.
    #[must_use]
    pub fn specular_name(&self) -> &'static str {
        self.specular.map_or("none", |(f, _)| f.name())
    }

    /// The material.
    #[must_use]
    pub fn material(&self) -> Material {
        Material {
            ka: DVec3::splat(KA),
            kd: DVec3::splat(KD),
            ks: DVec3::splat(if self.specular.is_some() { KS } else { 0.0 }),
            n: self.specular.map_or(1.0, |(_, n)| n),
            ..Material::default()
        }
    }
}

/// One block of the sweep: every combination of its lists at one image size.
#[derive(Debug, Clone, PartialEq)]
pub struct Pass {
    /// Surfaces (built-in sphere, torus or plane).
    pub surfaces: Vec<BuiltinMesh>,
    /// Tessellations (`segments` of the built-in mesh).
    pub segments: Vec<u32>,
    /// Shading modes.
    pub modes: Vec<ShadingMode>,
    /// Specular forms of the specular cases.
    pub speculars: Vec<SpecularForm>,
    /// Specular exponents; a diffuse case per light setup comes as well.
    pub exponents: Vec<f64>,
    /// Light setups.
    pub lights: Vec<LightSetup>,
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
}

impl Pass {
    /// The cases, per light setup the diffuse one first.
    #[must_use]
    pub fn cases(&self) -> Vec<Case> {
        let mut cases = Vec::new();
        for &lights in &self.lights {
            cases.push(Case {
                lights,
                specular: None,
            });
            for &form in &self.speculars {
                for &n in &self.exponents {
                    cases.push(Case {
                        lights,
                        specular: Some((form, n)),
                    });
                }
            }
        }
        cases
    }

    /// Rows this pass produces.
    #[must_use]
    pub fn row_count(&self) -> u64 {
        (self.surfaces.len() * self.segments.len() * self.modes.len() * self.cases().len()) as u64
    }
}

/// The whole sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepSpec {
    /// The blocks, run in order.
    pub(crate) passes: Vec<Pass>,
    /// Timed frames per row (after one untimed frame).
    pub warm_frames: u32,
}

impl SweepSpec {
    /// The full sweep (about ten minutes on two CPU cores with lavapipe), at 256×256 unless
    /// said otherwise:
    /// - sphere and torus from a few dozen to about 260 000 triangles, every mode, both specular
    ///   forms, n = 5, 32, 200, 1000 and the three main light setups;
    /// - about a million triangles, diffuse and Phong n = 32;
    /// - the headlight (no terminator in view), diffuse, at every tessellation;
    /// - the sphere at 640×640 under the point and spot lights, diffuse and Phong n = 32;
    /// - the precision probe, a single flat square shaded Phong, where the GPU has no
    ///   tessellation error to make.
    #[must_use]
    pub fn full() -> SweepSpec {
        let segments = vec![6, 8, 12, 16, 24, 32, 48, 64, 96, 128, 192, 256, 384, 512];
        let both = vec![BuiltinMesh::Sphere, BuiltinMesh::Torus];
        SweepSpec {
            passes: vec![
                Pass {
                    surfaces: both.clone(),
                    segments: segments.clone(),
                    ..Pass::everything(256)
                },
                Pass {
                    surfaces: both.clone(),
                    segments: vec![1024],
                    speculars: vec![SpecularForm::Phong],
                    exponents: vec![32.0],
                    ..Pass::everything(256)
                },
                Pass {
                    surfaces: both,
                    segments,
                    speculars: Vec::new(),
                    exponents: Vec::new(),
                    lights: vec![LightSetup::Headlight],
                    ..Pass::everything(256)
                },
                Pass {
                    segments: vec![8, 16, 32, 64, 128, 256, 512],
                    speculars: vec![SpecularForm::Phong],
                    exponents: vec![32.0],
                    lights: vec![LightSetup::PointSpot],
                    ..Pass::everything(640)
                },
                Pass::precision_probe(256),
            ],
            warm_frames: 5,
        }
    }

    /// A subset that runs in under a minute: 128×128, n = 32 and 1000, Phong specular only.
    #[must_use]
    pub fn quick() -> SweepSpec {
        SweepSpec {
            passes: vec![
                Pass {
                    surfaces: vec![BuiltinMesh::Sphere, BuiltinMesh::Torus],
                    segments: vec![8, 16, 32, 64, 128, 256],
                    speculars: vec![SpecularForm::Phong],
                    exponents: vec![32.0, 1000.0],
                    ..Pass::everything(128)
                },
                Pass {
                    exponents: vec![32.0, 1000.0],
                    lights: vec![LightSetup::Directional],
                    ..Pass::precision_probe(128)
                },
            ],
            warm_frames: 2,
        }
    }

    /// Rows the sweep produces.
    #[must_use]
    pub fn row_count(&self) -> u64 {
        self.passes.iter().map(Pass::row_count).sum()
    }
}

impl Pass {
    /// Every mode, specular form, exponent (5, 32, 200, 1000) and light setup on the sphere at
    /// `size`×`size`, at 8 to 64 segments.
    #[must_use]
    pub fn everything(size: u32) -> Pass {
        Pass {
            surfaces: vec![BuiltinMesh::Sphere],
            segments: vec![8, 16, 32, 64],
            modes: ShadingMode::ALL.to_vec(),
            speculars: SpecularForm::ALL.to_vec(),
            exponents: vec![5.0, 32.0, 200.0, 1000.0],
            lights: LightSetup::ALL.to_vec(),
            width: size,
            height: size,
        }
    }

    /// The precision probe: one square (two triangles) tilted towards the camera, shaded
    /// Phong. Its interpolated normal and positions are exact, so what differs from the
    /// reference is f32 arithmetic, `pow` and 8-bit quantisation.
    #[must_use]
    pub fn precision_probe(size: u32) -> Pass {
        Pass {
            surfaces: vec![BuiltinMesh::Plane],
            segments: vec![1],
            modes: vec![ShadingMode::Phong],
            // The grazing light does not reach the square's front.
            lights: vec![LightSetup::Directional, LightSetup::PointSpot],
            ..Pass::everything(size)
        }
    }
}

/// The scene of one row: the surface with `segments`, shaded `mode`, lit by `case`, seen from
/// (0, 0, 5) with a 40° field of view into a `width`×`height` linear image over [`BACKGROUND`].
#[must_use]
pub fn scene(
    surface: BuiltinMesh,
    segments: u32,
    mode: ShadingMode,
    case: &Case,
    width: u32,
    height: u32,
) -> Scene {
    let mut scene = Scene::default();
    scene.image.width = width;
    scene.image.height = height;
    scene.image.background = BACKGROUND;
    scene.image.encoding = Encoding::Linear;
    scene.shading.mode = mode;
    scene.shading.specular = case.specular.map_or(SpecularForm::Phong, |(f, _)| f);
    scene.ambient = Ambient {
        color: DVec3::ONE,
        intensity: AMBIENT,
    };
    scene.lights = case.lights.lights();
    scene.materials = vec![("report".into(), case.material())];
    scene.objects = vec![Object {
        mesh: MeshSource::Builtin {
            shape: surface,
            segments,
        },
        material: 0,
        transform: placement(surface),
        shading: None,
    }];
    scene
}

/// The square's rotation (degrees, X then Z): its normal +y turned to the half vector of the
/// directional setup's light and the view direction at the centre, so that the highlight of the
/// precision probe sits in the middle of the square.
fn plane_rotation() -> DVec3 {
    let light = match LightSetup::Directional.lights()[0].kind {
        LightKind::Directional { direction, .. } => -direction,
        _ => DVec3::Y,
    };
    let h = (light + DVec3::Z).normalize();
    // Rz(b) Rx(a) ŷ = (−cos a sin b, cos a cos b, sin a).
    DVec3::new(h.z.asin().to_degrees(), 0.0, (-h.x).atan2(h.y).to_degrees())
}

/// How each surface is placed: tilted so that the sphere's pole and the torus' hole are in view,
/// the square facing the eye and the directional light alike.
fn placement(surface: BuiltinMesh) -> Transform {
    let (rotate_deg, scale) = match surface {
        BuiltinMesh::Sphere => (DVec3::new(25.0, 10.0, 0.0), 1.0),
        BuiltinMesh::Torus => (DVec3::new(55.0, 20.0, 0.0), 1.0),
        BuiltinMesh::Plane => (plane_rotation(), 1.2),
        BuiltinMesh::Cube => (DVec3::new(20.0, 30.0, 0.0), 0.8),
    };
    Transform {
        rotate_deg,
        scale: DVec3::splat(scale),
        ..Transform::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_quick_sweep_is_a_subset_and_a_case_makes_its_scene() {
        let quick = SweepSpec::quick();
        assert!(quick.row_count() < SweepSpec::full().row_count());
        let case = Case {
            lights: LightSetup::Grazing,
            specular: Some((SpecularForm::Phong, 32.0)),
        };
        let scene = scene(BuiltinMesh::Torus, 48, ShadingMode::Gouraud, &case, 64, 64);
        assert_eq!(scene.lights.len(), 1);
    }
}
