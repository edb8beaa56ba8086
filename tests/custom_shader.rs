//! Users' own WGSL: a `user_shade` function run over a scene's meshes or over the whole image.

mod common;

use common::gpu;
use shade::gpu::{render_custom_image, ImageRenderer, Program};
use shade::scene::Encoding;
use shade::{RenderError, Scene};
use shade::{Renderer, RendererOptions};

fn small(mut s: Scene) -> Scene {
    s.image.width = 128;
    s.image.height = 96;
    s
}

#[test]
fn a_user_function_calling_illuminate_equals_the_builtin_phong_mode() {
    let mut scene = small(Scene::demo());
    scene.shading.mode = shade::scene::ShadingMode::Phong;
    for o in &mut scene.objects {
        o.shading = None;
    }
    let builtin = common::render(&scene);
    let user =
        "fn user_shade(s: Surface) -> vec3<f32> { return illuminate(s.position, s.normal, vec3<f32>(1.0)); }";
    let custom = render_custom_image(&gpu().device, &gpu().queue, &scene, user).unwrap();
    assert_eq!(builtin, custom);
}

#[test]
fn normals_shader_on_a_sphere() {
    let mut scene = small(Scene::default());
    scene.image.encoding = Encoding::Linear;
    scene.objects = shade::scene::parse_scene(
        "[[object]]\nmesh = \"sphere\"\nsegments = 64\n",
        std::path::Path::new("x.toml"),
    )
    .unwrap()
    .objects;
    let user = "fn user_shade(s: Surface) -> vec3<f32> { return s.normal * 0.5 + 0.5; }";
    let image = render_custom_image(&gpu().device, &gpu().queue, &scene, user).unwrap();
    // At the centre the normal faces the camera (+z): (0.5, 0.5, 1.0).
    let c = image.get_pixel(64, 48);
    assert!(
        c[0].abs_diff(128) <= 2 && c[1].abs_diff(128) <= 2 && c[2] >= 253,
        "{c:?}"
    );
    // Background stays black.
    assert_eq!(image.get_pixel(1, 1).0, [0, 0, 0, 255]);
}

/// A user's shader sees the same surface under `interpolation = "screen"` (where its values are
/// converted back from × w, shaders/screen_space.wgsl) as under perspective interpolation, on a
/// face parallel to the image, where the two interpolations agree: the cube's front face.
#[test]
fn a_users_shader_sees_screen_interpolated_values_converted_back() {
    let mut scene = small(Scene::default());
    scene.image.encoding = Encoding::Linear;
    scene.objects = shade::scene::parse_scene(
        "[[object]]\nmesh = \"cube\"\n",
        std::path::Path::new("x.toml"),
    )
    .unwrap()
    .objects;
    let user = "fn user_shade(s: Surface) -> vec3<f32> {\n\
                return vec3<f32>(s.position.xy * 0.5 + 0.5, s.view.z * 0.5 + s.normal.z * 0.25);\n}";
    let render = |interpolation| {
        let mut s = scene.clone();
        s.shading.interpolation = interpolation;
        render_custom_image(&gpu().device, &gpu().queue, &s, user).unwrap()
    };
    let perspective = render(shade::scene::Interpolation::Perspective);
    let screen = render(shade::scene::Interpolation::Screen);
    let report = shade::golden::compare(&perspective, &screen, &common::SAME_PICTURE);
    assert!(report.passed, "{report}");
    assert_ne!(
        perspective.get_pixel(64, 48).0,
        [0, 0, 0, 255],
        "the cube is drawn"
    );
}

#[test]
fn fullscreen_uv_gradient() {
    let mut scene = small(Scene::default());
    scene.image.encoding = Encoding::Linear;
    let user = "fn user_shade(s: Surface) -> vec3<f32> { return vec3<f32>(s.uv, 0.25); }";
    let (device, queue) = (&gpu().device, &gpu().queue);
    let options = RendererOptions::for_encoding(scene.image.encoding);
    let renderer = Renderer::with_program(device, options, Program::Custom(user.into())).unwrap();
    let mut images = ImageRenderer::new(device, queue, renderer);
    images.draw_fullscreen(true);
    let image = images.render(device, queue, &scene).unwrap();
    for (x, y) in [(0u32, 0u32), (127, 0), (0, 95), (64, 48)] {
        let p = image.get_pixel(x, y);
        let want = [(f64::from(x) + 0.5) / 128.0, (f64::from(y) + 0.5) / 96.0];
        for i in 0..2 {
            assert!(
                (f64::from(p[i]) - want[i] * 255.0).abs() <= 1.0,
                "({x},{y}): {p:?} vs {want:?}"
            );
        }
        assert_eq!(p[2], 64);
    }
}

#[test]
fn an_invalid_user_shader_is_an_error_not_a_panic() {
    let scene = small(Scene::demo());
    let err = render_custom_image(
        &gpu().device,
        &gpu().queue,
        &scene,
        "fn user_shade(s: Surface) -> vec3<f32> { return 1.0; }",
    )
    .unwrap_err();
    assert!(matches!(err, RenderError::Shader { .. }), "{err}");
    assert!(
        err.to_string().contains("user_shade") || err.to_string().contains("return"),
        "{err}"
    );
    let err = render_custom_image(&gpu().device, &gpu().queue, &scene, "").unwrap_err();
    assert!(matches!(err, RenderError::Shader { .. }), "{err}");
    // The error names the line of the user's own source.
    let user = "// line 1\nfn user_shade(s: Surface) -> vec3<f32> {\n    return s.normal;\n}\nfn oops() -> f32 { return 1u; }\n";
    let err = render_custom_image(&gpu().device, &gpu().queue, &scene, user).unwrap_err();
    assert!(err.to_string().contains("user shader:5:"), "{err}");
}
