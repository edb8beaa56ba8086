//! Tests of the shadow maps' views (`shadow_views.rs`): bounds, light views, frustum clipping.

use super::*;

fn unit_box() -> Bounds {
    Bounds::EMPTY.with_sphere(DVec3::ZERO, 1.0)
}

#[test]
fn a_spot_map_looks_down_its_axis_with_depth_one_near_the_light() {
    let light = Light::spot(DVec3::new(0.0, 4.0, 0.0), -DVec3::Y, 30.0).shadowed(true);
    let (views, cube) = light_views(
        &light,
        &ShadowSettings::default(),
        1024,
        unit_box(),
        &Camera::default(),
        1.0,
    );
    assert_eq!((views.len(), cube), (1, None));
    let below = project(&views[0], DVec3::ZERO);
    assert!(below.x.abs() < 1e-12 && below.y.abs() < 1e-12, "{below}");
    let nearer = project(&views[0], DVec3::new(0.0, 2.0, 0.0));
    assert!(nearer.z > below.z && below.z > 0.0 && nearer.z <= 1.0);
    // The cone's edge lies inside the map, just: the margin is a few texels.
    let edge = project(
        &views[0],
        DVec3::new(4.0 * 30f64.to_radians().tan(), 0.0, 0.0),
    );
    assert!(edge.x.abs() < 1.0 && edge.x.abs() > 0.99, "{edge}");
}

#[test]
fn point_lights_and_wide_spots_get_a_cube_and_no_shadow_no_view() {
    let s = ShadowSettings::default();
    let cam = Camera::default();
    let point = Light::point(DVec3::ZERO).shadowed(true);
    let (faces, cube) = light_views(&point, &s, 64, unit_box(), &cam, 1.0);
    assert_eq!(faces.len(), 6);
    // Each face is 90° widened by the filter's reach (2 texels of 64 each side).
    let cube = cube.unwrap();
    assert!((cube.inv_tan_half - 60.0 / 64.0).abs() < 1e-12, "{cube:?}");
    let wide = Light::spot(DVec3::ZERO, DVec3::Y, 80.0).shadowed(true);
    assert_eq!(light_views(&wide, &s, 64, unit_box(), &cam, 1.0).0.len(), 6);
    let off = Light::point(DVec3::ZERO);
    assert!(light_views(&off, &s, 64, unit_box(), &cam, 1.0)
        .0
        .is_empty());
    assert_eq!(shadow_code(Some(0)), 1);
    assert_eq!(shadow_code(Some(3)), 4);
    assert_eq!(shadow_code(None), 0);
}

#[test]
fn each_cube_face_sees_its_own_axis_at_its_centre() {
    let point = Light::point(DVec3::new(1.0, 2.0, 3.0)).shadowed(true);
    let (views, _) = light_views(
        &point,
        &ShadowSettings::default(),
        256,
        unit_box(),
        &Camera::default(),
        1.0,
    );
    for (view, axis) in views.iter().zip(CUBE_FACES) {
        let p = project(view, DVec3::new(1.0, 2.0, 3.0) + axis);
        assert!(
            p.x.abs() < 1e-9 && p.y.abs() < 1e-9 && p.z > 0.0,
            "{axis}: {p}"
        );
    }
}

#[test]
fn a_directional_map_holds_every_caster_and_only_what_the_camera_sees() {
    let light = Light::directional(DVec3::new(0.3, -1.0, 0.2)).shadowed(true);
    // A huge flat plane with a unit sphere: the camera a few units away looks at the sphere.
    let bounds = Bounds::EMPTY
        .with_box(
            DMat4::from_scale(DVec3::splat(1e6)),
            DVec3::ZERO,
            DVec3::new(1.0, 0.0, 1.0),
        )
        .with_sphere(DVec3::new(0.0, 1.0, 0.0), 1.0);
    let camera = Camera {
        eye: DVec3::new(0.0, 3.0, 6.0),
        target: DVec3::ZERO,
        far: 1e7,
        ..Camera::default()
    };
    let view = light_views(
        &light,
        &ShadowSettings::default(),
        1024,
        bounds,
        &camera,
        4.0 / 3.0,
    )
    .0[0];
    // The visible patch of the plane, not the plane: texels of centimetres, not kilometres.
    assert!(view.texel_base < 0.1, "texel {}", view.texel_base);
    // The sphere's top, its foot and the plane under the eye are on the map and in depth
    // order; the sphere's top is nearest the light.
    let top = project(&view, DVec3::new(0.0, 2.0, 0.0));
    let foot = project(&view, DVec3::ZERO);
    let ground = project(&view, DVec3::new(0.0, 0.0, 4.0));
    for p in [top, foot, ground] {
        assert!(
            p.x.abs() < 1.0 && p.y.abs() < 1.0 && (0.0..=1.0).contains(&p.z),
            "{p}"
        );
    }
    assert!(top.z > foot.z, "{top} {foot}");
    // Without the plane the map fits the sphere alone, tighter still.
    let alone = Bounds::EMPTY.with_sphere(DVec3::new(0.0, 1.0, 0.0), 1.0);
    let tight = light_views(
        &light,
        &ShadowSettings::default(),
        1024,
        alone,
        &camera,
        4.0 / 3.0,
    )
    .0[0];
    assert!(
        tight.texel_base < view.texel_base,
        "{} {}",
        tight.texel_base,
        view.texel_base
    );
    // A distance cuts the fit short of the far plane.
    let near_only = ShadowSettings {
        distance: Some(2.0),
        ..ShadowSettings::default()
    };
    let cut = light_views(&light, &near_only, 1024, bounds, &camera, 4.0 / 3.0).0[0];
    assert!(
        cut.texel_base < view.texel_base,
        "{} {}",
        cut.texel_base,
        view.texel_base
    );
}
