//! GPU pixels against the f64 reference: a camera above a large plane, where P and N are known at
//! every pixel centre, under each light type and each term of the equation.

mod common;

use common::*;
use glam::DVec3;
use shade::scene::{Ambient, Attenuation, Light, LightKind, Material, ShadingMode, SpecularForm};

/// Interior pixels must be within 2/255 of the reference.
const TOLERANCE: f64 = 2.0;

fn assert_matches(name: &str, scene: &shade::Scene) {
    let image = render(scene);
    let reference = plane_reference(scene);
    let c = compare_linear(&image, &reference, TOLERANCE);
    assert!(c.compared > 5000, "{name}: too few pixels compared: {c:?}");
    assert_eq!(c.over, 0, "{name}: {c:?}");
    // The scene must not be trivially dark or saturated: each case exercises its term.
    let lit = reference
        .iter()
        .filter(|v| v.max_element() > 0.05 && v.max_element() < 0.98)
        .count();
    assert!(
        lit > reference.len() / 4,
        "{name}: the reference is mostly black or white"
    );
}

/// The same scene with the reference made from `wrong` must NOT match: the probe can fail.
fn assert_differs(name: &str, scene: &shade::Scene, wrong: &shade::Scene) {
    let image = render(scene);
    let c = compare_linear(&image, &plane_reference(wrong), TOLERANCE);
    assert!(
        c.over > 100,
        "{name}: a wrong reference was not detected: {c:?}"
    );
}

fn spot(
    position: DVec3,
    direction: DVec3,
    cone: f64,
    inner: f64,
    color: DVec3,
    att: [f64; 3],
) -> Light {
    Light::spot(position, direction, cone)
        .inner_cone(inner)
        .color(color)
        .attenuated_by(Attenuation {
            constant: att[0],
            linear: att[1],
            quadratic: att[2],
        })
}

fn phong(lights: Vec<Light>, m: Material, form: SpecularForm) -> shade::Scene {
    plane_scene(lights, m, form, ShadingMode::Phong)
}

#[test]
fn ambient_only() {
    let mut s = phong(vec![], material(0.6, 0.5, 0.5, 10.0), SpecularForm::Phong);
    s.ambient = Ambient {
        color: DVec3::new(1.0, 0.5, 0.25),
        intensity: 0.5,
    };
    let image = render(&s);
    // 0.5 · (1, 0.5, 0.25) · 0.6 = (0.3, 0.15, 0.075) everywhere.
    for p in image.pixels() {
        for (c, want) in p.0.iter().zip([0.3, 0.15, 0.075]) {
            assert!((f64::from(*c) - want * 255.0).abs() <= TOLERANCE, "{p:?}");
        }
    }
}

#[test]
fn point_light_diffuse() {
    let s = phong(
        vec![point(
            DVec3::new(0.5, 2.0, -0.3),
            DVec3::ONE,
            [1.0, 0.0, 0.0],
        )],
        material(0.0, 0.9, 0.0, 1.0),
        SpecularForm::Phong,
    );
    assert_matches("point diffuse", &s);
    let mut moved = s.clone();
    moved.lights[0] = point(DVec3::new(1.0, 2.0, -0.3), DVec3::ONE, [1.0, 0.0, 0.0]);
    assert_differs("point light moved", &s, &moved);
}

#[test]
fn point_light_phong_specular() {
    let s = phong(
        vec![point(
            DVec3::new(0.5, 1.5, -0.3),
            DVec3::ONE,
            [1.0, 0.0, 0.0],
        )],
        material(0.0, 0.3, 0.6, 20.0),
        SpecularForm::Phong,
    );
    assert_matches("phong specular", &s);
    let mut other = s.clone();
    other.shading.specular = SpecularForm::BlinnPhong;
    assert_differs("phong vs blinn", &s, &other);
}

#[test]
fn point_light_blinn_phong_specular() {
    let s = phong(
        vec![point(
            DVec3::new(-0.5, 1.5, 0.4),
            DVec3::ONE,
            [1.0, 0.0, 0.0],
        )],
        material(0.0, 0.3, 0.6, 40.0),
        SpecularForm::BlinnPhong,
    );
    assert_matches("blinn-phong specular", &s);
    let mut other = s.clone();
    other.shading.specular = SpecularForm::Phong;
    assert_differs("blinn vs phong", &s, &other);
}

#[test]
fn attenuation_quadratic() {
    let s = phong(
        vec![point(
            DVec3::new(0.0, 0.5, 0.0),
            DVec3::ONE,
            [0.2, 0.3, 0.8],
        )],
        material(0.0, 1.0, 0.2, 5.0),
        SpecularForm::Phong,
    );
    assert_matches("attenuation", &s);
    let mut none = s.clone();
    none.lights[0] = point(DVec3::new(0.0, 0.5, 0.0), DVec3::ONE, [1.0, 0.0, 0.0]);
    assert_differs("attenuation ignored", &s, &none);
}

#[test]
fn spot_light_hard_and_smooth_edges() {
    for inner in [40.0, 25.0] {
        let s = phong(
            vec![spot(
                DVec3::new(0.3, 2.5, 0.2),
                -DVec3::Y,
                40.0,
                inner,
                DVec3::ONE,
                [1.0, 0.05, 0.0],
            )],
            material(0.0, 0.9, 0.3, 10.0),
            SpecularForm::Phong,
        );
        assert_matches("spot", &s);
        let image = render(&s);
        // Outside the cone: black; at the centre: lit.
        assert_eq!(image.get_pixel(1, 1).0[..3], [0, 0, 0]);
        assert!(image.get_pixel(48 + 7, 36 + 5).0[0] > 100);
        let mut wider = s.clone();
        if let shade::scene::LightKind::Spot {
            cone_deg,
            inner_cone_deg,
            ..
        } = &mut wider.lights[0].kind
        {
            *cone_deg = 50.0;
            *inner_cone_deg = inner + 10.0;
        }
        assert_differs("spot cone", &s, &wider);
    }
}

#[test]
fn directional_light_with_colour() {
    let s = phong(
        vec![Light::directional(DVec3::new(1.0, -2.0, 0.5))
            .color(DVec3::new(1.0, 0.4, 0.1))
            .intensity(0.8)],
        material(0.0, 0.8, 0.0, 1.0),
        SpecularForm::Phong,
    );
    assert_matches("directional", &s);
}

#[test]
fn coloured_lights_add_per_channel() {
    let mut s = phong(
        vec![
            point(
                DVec3::new(-1.0, 1.5, 0.0),
                DVec3::new(1.0, 0.0, 0.0),
                [1.0, 0.0, 0.3],
            ),
            point(
                DVec3::new(1.0, 1.5, 0.0),
                DVec3::new(0.0, 1.0, 0.0),
                [1.0, 0.0, 0.3],
            ),
            spot(
                DVec3::new(0.0, 2.0, 1.0),
                DVec3::new(0.0, -1.0, -0.5),
                40.0,
                30.0,
                DVec3::new(0.1, 1.0, 0.4),
                [1.0, 0.0, 0.0],
            ),
            Light::directional(DVec3::new(0.0, -1.0, 0.2))
                .color(DVec3::new(0.0, 0.0, 1.0))
                .intensity(0.5),
        ],
        Material {
            ka: DVec3::new(0.2, 0.4, 0.6),
            kd: DVec3::new(0.6, 0.5, 0.4),
            ks: DVec3::new(0.3, 0.2, 0.1),
            n: 12.0,
            ..shade::scene::Material::default()
        },
        SpecularForm::BlinnPhong,
    );
    s.ambient = Ambient {
        color: DVec3::ONE,
        intensity: 0.1,
    };
    assert_matches("coloured lights", &s);
    let mut swapped = s.clone();
    swapped.lights.swap(0, 1);
    if let (LightKind::Point { position: a, .. }, LightKind::Point { position: b, .. }) =
        (swapped.lights[0].kind, swapped.lights[1].kind)
    {
        if let LightKind::Point { position, .. } = &mut swapped.lights[0].kind {
            *position = b;
        }
        if let LightKind::Point { position, .. } = &mut swapped.lights[1].kind {
            *position = a;
        }
    }
    assert_differs("red and green swapped", &s, &swapped);
    let mut no_ambient = s.clone();
    no_ambient.ambient = Ambient::NONE;
    assert_differs("ambient dropped", &s, &no_ambient);
}

#[test]
fn srgb_encoding_is_applied_once() {
    let mut s = phong(vec![], material(0.5, 0.0, 0.0, 1.0), SpecularForm::Phong);
    s.ambient = Ambient {
        color: DVec3::ONE,
        intensity: 0.4,
    };
    let linear = render(&s);
    s.image.encoding = shade::scene::Encoding::Srgb;
    let srgb = render(&s);
    // Linear 0.2 → byte 51; sRGB-encoded 0.2 → 0.4845 → byte 124.
    assert!((i32::from(linear.get_pixel(10, 10).0[0]) - 51).abs() <= 1);
    assert!((i32::from(srgb.get_pixel(10, 10).0[0]) - 124).abs() <= 1);
}

#[test]
fn lights_behind_the_surface_add_nothing() {
    // A point light, a spotlight and a directional light all below the plane, seen from above,
    // with a wide highlight (n = 2) that would leak where L·N < 0 if the specular term were not
    // zeroed there: only the ambient term remains.
    let below = vec![
        point(DVec3::new(0.5, -1.0, 0.3), DVec3::ONE, [1.0, 0.0, 0.0]),
        spot(
            DVec3::new(-0.5, -2.0, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
            60.0,
            40.0,
            DVec3::new(1.0, 0.5, 0.25),
            [1.0, 0.0, 0.0],
        ),
        Light::directional(DVec3::new(0.3, 1.0, -0.2)),
    ];
    for form in SpecularForm::ALL {
        let mut s = phong(below.clone(), material(0.5, 0.7, 0.8, 2.0), form);
        s.ambient = Ambient {
            color: DVec3::ONE,
            intensity: 0.3,
        };
        assert_matches(&format!("lights behind, {form:?}"), &s);
        // Light passing through the surface, as the leak would look.
        let mut leak = s.clone();
        for l in &mut leak.lights {
            if let LightKind::Point { position, .. } | LightKind::Spot { position, .. } =
                &mut l.kind
            {
                position.y = -position.y;
            }
            if let LightKind::Spot { direction, .. } | LightKind::Directional { direction } =
                &mut l.kind
            {
                direction.y = -direction.y;
            }
        }
        assert_differs(&format!("lights behind, {form:?}"), &s, &leak);
    }
}
