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

/// The error of `user`'s shader through the public path a user takes.
fn user_error(user: &str) -> RenderError {
    let scene = small(Scene::demo());
    render_custom_image(&gpu().device, &gpu().queue, &scene, user).unwrap_err()
}

/// Every line number `text` names: in `user shader:LINE:COL` and in the gutter of a caret
/// diagram (`LINE │ source`).
fn named_lines(text: &str) -> Vec<usize> {
    let located = text.match_indices("user shader:").filter_map(|(i, m)| {
        let rest = &text[i + m.len()..];
        let digits: String = rest.chars().take_while(char::is_ascii_digit).collect();
        digits.parse().ok()
    });
    let gutter = text.lines().filter_map(|l| {
        let (n, _) = l.split_once(" │")?;
        n.trim().parse().ok()
    });
    located.chain(gutter).collect()
}

#[test]
fn a_misnamed_function_is_named_and_the_signature_shown() {
    let user =
        "// my toon shader\nfn toon_shade(s: Surface) -> vec3<f32> {\n    return s.normal;\n}\n";
    let err = user_error(user);
    assert!(matches!(err, RenderError::Shader { .. }), "{err}");
    let text = err.to_string();
    eprintln!("{text}");
    assert!(
        text.contains(
            "the user shader defines no `user_shade`: define `fn user_shade(s: Surface) -> vec3<f32>`"
        ),
        "{text}"
    );
    assert!(text.contains("found `toon_shade`"), "{text}");
    assert!(text.contains("rename it"), "{text}");
    let lines = named_lines(&text);
    assert!(lines.iter().all(|&l| l <= 4), "{lines:?}: {text}");
    // No function at all: the same plain message, with nothing found.
    let text = user_error("// nothing yet\n").to_string();
    assert!(text.contains("defines no `user_shade`"), "{text}");
    assert!(!text.contains("found"), "{text}");
}

#[test]
fn a_wrong_return_type_names_vec3_and_the_users_line() {
    for (ret, declared) in [("f32", "-> f32"), ("vec4<f32>", "-> vec4<f32>")] {
        let user = format!(
            "fn helper() -> f32 {{ return 1.0; }}\n\nfn user_shade(s: Surface) -> {ret} {{\n    return {ret}(1.0);\n}}\n"
        );
        let text = user_error(&user).to_string();
        eprintln!("{text}");
        assert!(
            text.contains(&format!(
                "`user_shade` must return vec3<f32>; your line 3 declares `{declared}`"
            )),
            "{text}"
        );
        assert!(text.contains("user shader:3:"), "{text}");
        assert!(named_lines(&text).iter().all(|&l| l <= 5), "{text}");
    }
    // No return type at all.
    let text = user_error("fn user_shade(s: Surface) {\n}\n").to_string();
    assert!(
        text.contains("`user_shade` must return vec3<f32>; your line 1 declares no return type"),
        "{text}"
    );
}

#[test]
fn a_wrong_parameter_names_surface_and_the_users_line() {
    let text = user_error("// one\nfn user_shade(p: vec3<f32>) -> vec3<f32> {\n    return p;\n}\n")
        .to_string();
    eprintln!("{text}");
    assert!(
        text.contains(
            "`user_shade` must take one `Surface`; your line 2 declares `(p: vec3<f32>)`"
        ),
        "{text}"
    );
    assert!(text.contains("user shader:2:"), "{text}");
    let text = user_error(
        "fn user_shade(s: Surface, k: f32) -> vec3<f32> {\n    return s.normal * k;\n}\n",
    )
    .to_string();
    assert!(
        text.contains(
            "`user_shade` must take one `Surface`; your line 1 declares `(s: Surface, k: f32)`"
        ),
        "{text}"
    );
}

#[test]
fn a_type_error_names_the_users_line_and_column_with_its_diagram() {
    let user = "// line 1\nfn user_shade(s: Surface) -> vec3<f32> {\n    let k: f32 = 2u;\n    return s.normal * k;\n}\n";
    let err = user_error(user);
    let text = format!("{err}");
    eprintln!("{text}");
    assert!(text.contains("user shader:3:"), "{text}");
    assert!(text.contains("3 │     let k: f32 = 2u;"), "{text}");
    assert!(named_lines(&text).iter().all(|&l| l <= 5), "{text}");
    // `{e}` is readable text over several lines; `{e:?}` (what `.unwrap()` prints) is one line.
    assert!(text.lines().count() >= 4, "{text}");
    assert!(!text.contains("\\n"), "{text}");
    assert!(!format!("{err:?}").contains('\n'), "{err:?}");
    // An error naga finds validating (not parsing) is located at the offending expression on
    // the user's line 4, not at the start of the function holding it.
    let user = "// line 1\nfn user_shade(s: Surface) -> vec3<f32> {\n    let c = s.normal;\n    return c * frame.ambient;\n}\n";
    let text = format!("{}", user_error(user));
    eprintln!("{text}");
    assert!(text.contains("user shader:4:12"), "{text}");
    assert!(text.contains("4 │     return c * frame.ambient;"), "{text}");
    assert!(
        text.contains("(of type vec3<f32>) and [4] (of type vec4<f32>)"),
        "{text}"
    );
    assert!(named_lines(&text).iter().all(|&l| l <= 5), "{text}");
}

#[test]
fn redefining_a_name_of_shade_says_which_name_collides() {
    for (user, name) in [
        (
            "struct Surface { x: f32 }\nfn user_shade(s: Surface) -> vec3<f32> {\n    return vec3<f32>(s.x);\n}\n",
            "Surface",
        ),
        (
            "fn user_shade(s: Surface) -> vec3<f32> {\n    return s.normal;\n}\nvar<private> frame: f32;\n",
            "frame",
        ),
    ] {
        let text = user_error(user).to_string();
        eprintln!("{text}");
        assert!(
            text.contains(&format!(
                "`{name}` is a name shade defines: rename yours"
            )),
            "{text}"
        );
        assert!(named_lines(&text).iter().all(|&l| l <= 4), "{text}");
    }
}
