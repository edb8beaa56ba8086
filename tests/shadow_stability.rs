//! The shadow rows of the stability matrix (docs/stability.md, "Shadows"): a light inside a
//! closed mesh and on a surface, a huge plane under a directional light, zero-area casters, and
//! map resolutions 1 and the device's largest. Each row renders to every float target (finite,
//! in range) and, on the shadow probe, matches the ray-traced reference away from edges.
//! `--nocapture` prints the measured figures.

mod common;
#[path = "shadows/probe.rs"]
mod probe;

use common::render;
use glam::{DVec3, Vec3};
use probe::{assert_finite, compare, shadow_scene};
use shade::scene::{Light, MeshSource, Object, ShadingMode, SharedMesh};

const TOLERANCE: f64 = 2.0;

fn row(name: &str, scene: &shade::Scene) -> probe::Verdict {
    assert_finite(name, scene);
    let v = compare(scene, &render(scene), TOLERANCE);
    println!("{name}: {v}");
    v
}

/// On GL every call takes the one context lock, and wgpu gives up on it after 6 s: the 16384²
/// map held it longer than that on llvmpipe under load (another test's `create_buffer` then
/// panicked, "Could not lock adapter context"), so this file's tests run one at a time.
fn one_at_a_time() -> std::sync::MutexGuard<'static, ()> {
    static LOCK: std::sync::Mutex<()> = std::sync::Mutex::new(());
    LOCK.lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

#[test]
fn a_light_inside_a_closed_mesh_lights_nothing_outside_it() {
    let _serial = one_at_a_time();
    // Inside the sphere, a shadowed point light: the plane outside is in its shadow everywhere
    // (ambient only); the sphere's outer faces face away from it.
    let scene = shadow_scene(
        vec![Light::point(DVec3::new(0.0, 1.5, 0.0)).shadowed(true)],
        ShadingMode::Phong,
    );
    let v = row("light inside a closed mesh", &scene);
    assert_eq!(v.interior_over, 0, "{v}");
    assert!(
        v.shadowed > 10_000,
        "the whole visible plane is in shadow: {v}"
    );
}

#[test]
fn a_light_on_a_surface() {
    let _serial = one_at_a_time();
    // On top of the sphere: the sphere hides the plane below it; on the plane itself: L·N = 0.
    for (name, at) in [
        ("light on the sphere", DVec3::new(0.0, 2.5, 0.0)),
        ("light on the plane", DVec3::new(2.0, 0.0, 1.0)),
    ] {
        let scene = shadow_scene(vec![Light::point(at).shadowed(true)], ShadingMode::Phong);
        let v = row(name, &scene);
        assert_eq!(v.interior_over, 0, "{name}: {v}");
    }
}

#[test]
fn a_huge_plane_under_a_directional_light() {
    let _serial = one_at_a_time();
    // A 1e6-unit plane with the unit sphere on it: the map is fitted to what the camera sees
    // of the bounds (the frustum ∩ the box), not to the whole plane.
    let mut scene = shadow_scene(
        vec![Light::directional(DVec3::new(-1.6, -1.0, -0.7)).shadowed(true)],
        ShadingMode::Phong,
    );
    scene.objects[0] = Object::new(MeshSource::plane()).scale(1e6);
    scene.camera.far = 1e7;
    assert_finite("1e6 plane", &scene);
    // Vertices 1e6 away keep f32 depths only to about 0.06 units, which the normal offset's
    // rounding allowance covers; it moves the shadow's edge by up to 4 pixels here, so the
    // interior keeps 5 pixels from edges in this row.
    let v = probe::compare_within(&scene, &render(&scene), TOLERANCE, 5);
    println!("1e6 plane, default fit (interior 5 pixels from edges): {v}");
    assert_eq!(v.interior_over, 0, "{v}");
    assert!(v.shadowed > 300, "{v}");
    assert!(v.edge_wrong_share() < 0.2, "{v}");
}

#[test]
fn zero_area_casters_cast_nothing() {
    let _serial = one_at_a_time();
    // Degenerate triangles (collinear, and all three corners equal) above the plane.
    let p = |x: f32, y: f32, z: f32| Vec3::new(x, y, z);
    let mesh = shade::mesh::Mesh::new(
        vec![
            p(-1.0, 1.0, 0.0),
            p(0.0, 1.0, 0.0),
            p(1.0, 1.0, 0.0),
            p(0.5, 2.0, 0.5),
        ],
        [[0u32, 1, 2], [3, 3, 3]],
    );
    let mut scene = shadow_scene(
        vec![Light::directional(DVec3::new(-0.3, -1.0, -0.2)).shadowed(true)],
        ShadingMode::Phong,
    );
    scene.objects[1] = Object::new(MeshSource::Shared(SharedMesh::new(mesh)));
    let v = row("zero-area casters", &scene);
    assert_eq!(v.interior_over, 0, "{v}");
    assert_eq!(v.shadowed, 0, "{v}");
}

#[test]
fn map_resolution_one_and_the_devices_largest() {
    let _serial = one_at_a_time();
    let spot = Light::spot(
        DVec3::new(4.0, 5.0, 2.0),
        DVec3::new(-0.8, -1.0, -0.4),
        45.0,
    )
    .shadowed(true);
    // One texel: the map holds one depth; finite, in range, each pixel lit or shadowed.
    let mut one = shadow_scene(vec![spot], ShadingMode::Phong);
    one.shadows.resolution = 1;
    let v = row("resolution 1", &one);
    assert!(v.interior > 0, "{v}");
    // The device's largest 2-D texture (16384 on lavapipe): one map (two layers with the
    // spare one GL needs, 2 GiB).
    let max = common::gpu().device.limits().max_texture_dimension_2d;
    let mut big = shadow_scene(vec![spot], ShadingMode::Phong);
    big.shadows.resolution = max.min(shade::scene::MAX_SHADOW_RESOLUTION);
    let started = std::time::Instant::now();
    let v = row(&format!("resolution {}", big.shadows.resolution), &big);
    println!("  (rendered in {:.1} s)", started.elapsed().as_secs_f64());
    assert_eq!(v.interior_over, 0, "{v}");
}

/// Maps past `Scene::limits.max_shadow_map_bytes` (default 4 GiB) are a typed error naming the
/// keys, raised before anything is allocated — never an allocation the device or the machine
/// cannot hold. Two shadowed point lights at 16384² would need 13 layers of 1 GiB (on a device
/// whose largest texture is smaller the budget is lowered to match).
#[test]
fn shadow_maps_over_the_budget_are_a_typed_error_before_anything_is_allocated() {
    let _serial = one_at_a_time();
    let gpu = common::gpu();
    let side = u64::from(gpu.device.limits().max_texture_dimension_2d.min(16384));
    let default_budget = shade::import::Limits::default().max_shadow_map_bytes;
    let lights = vec![
        Light::point(DVec3::new(2.0, 4.0, 1.0)).shadowed(true),
        Light::point(DVec3::new(-2.0, 4.0, 1.0)).shadowed(true),
    ];
    let mut huge = shadow_scene(lights, ShadingMode::Phong);
    huge.shadows.resolution = 16384;
    huge.limits.max_shadow_map_bytes = default_budget.min(side * side * 4 * 12);
    let started = std::time::Instant::now();
    let Err(err) = shade::render_image(&gpu.device, &gpu.queue, &huge) else {
        panic!("13 GiB of maps rendered")
    };
    let shown = err.to_string();
    assert!(
        matches!(err, shade::RenderError::OverBudget { .. })
            && shown.contains(&format!("13 layers at {side}²"))
            && shown.contains("max_shadow_map_bytes")
            && shown.contains("shadows.resolution"),
        "{shown}"
    );
    assert!(started.elapsed().as_secs() < 5, "it allocated first");
    // The budget is the scene's own: 1024², 13 layers, 52 MiB, within 64 MiB and over 32 MiB.
    let mut small = huge.clone();
    small.shadows.resolution = 1024;
    small.limits.max_shadow_map_bytes = 64 << 20;
    assert!(shade::render_image(&gpu.device, &gpu.queue, &small).is_ok());
    small.limits.max_shadow_map_bytes = 32 << 20;
    let Err(err) = shade::render_image(&gpu.device, &gpu.queue, &small) else {
        panic!("52 MiB of maps within a 32 MiB budget")
    };
    assert!(err.to_string().contains("54525952 bytes"), "{err}");
    // From the command line: exit code 2 (bad input), the keys named, no image written (the
    // demo's point and spot light: 7 layers, 7 GiB at 16384²).
    if side < 16384 {
        return;
    }
    let dir = common::temp_dir("shadow-budget");
    let out = common::shade()
        .args([
            "render",
            "assets/scenes/demo-shadows.toml",
            "--shadow-resolution",
            "16384",
        ])
        .arg("-o")
        .arg(dir.join("out.png"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("max_shadow_map_bytes"), "{stderr}");
    assert!(!dir.join("out.png").exists());
}
