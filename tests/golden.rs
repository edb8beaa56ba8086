//! The project's own visual regression suite: references in `tests/golden/<suite>/<name>.png`,
//! failures written to `tests/output/<suite>/` (git-ignored). Create or update references with
//! `SHADE_BLESS=1 cargo test --release --test golden` (or `SHADE_BLESS=name1,name2`).

mod common;

use std::path::{Path, PathBuf};

use glam::DVec3;
use shade::golden::{BlessPolicy, Checker, GoldenError, Tolerance};
use shade::scene::{Light, LightKind, ShadingMode, SpecularForm};
use shade::Scene;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn checker(suite: &str) -> Checker {
    Checker::new(root().join("tests/golden").join(suite))
        .output(root().join("tests/output").join(suite))
        .tolerance(Tolerance::DEFAULT)
        .adapter_info(common::gpu().describe())
        .backend(common::gpu().backend())
}

fn scene(path: &str) -> Scene {
    Scene::load(&root().join("assets/scenes").join(path)).unwrap_or_else(|e| panic!("{e}"))
}

/// The suite's image size: 256 wide, the scene's aspect (192 high for 4:3).
fn small(mut s: Scene) -> Scene {
    let h = (256 * s.image.height / s.image.width).max(1);
    s.image.width = 256;
    s.image.height = h;
    s
}

fn check(suite: &str, name: &str, s: &Scene) {
    shade::assert_golden!(checker(suite), name, common::render(&small(s.clone())));
}

fn with_mode(mut s: Scene, mode: ShadingMode, form: SpecularForm) -> Scene {
    s.shading.mode = mode;
    s.shading.specular = form;
    for o in &mut s.objects {
        o.shading = None;
    }
    s
}

#[test]
fn every_shipped_scene() {
    for entry in std::fs::read_dir(root().join("assets/scenes")).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_stem().unwrap().to_string_lossy().to_string();
        check("scenes", &name, &Scene::load(&path).unwrap());
    }
}

#[test]
fn each_shading_mode_and_specular_form() {
    for mode in ShadingMode::ALL {
        for form in SpecularForm::ALL {
            let s = with_mode(scene("exponent-sweep.toml"), mode, form);
            check("modes", &format!("{}-{}", mode.name(), form.name()), &s);
        }
    }
}

/// A sphere on a floor under one light, for the light-type suite.
fn lit_by(light: Light) -> Scene {
    let mut s = scene("light-point.toml");
    s.lights = vec![light];
    s
}

#[test]
fn each_light_type_and_attenuation() {
    let spot = |inner: f64| {
        Light::spot(
            DVec3::new(0.5, 3.0, 1.0),
            DVec3::new(-0.2, -1.0, -0.3),
            25.0,
        )
        .inner_cone(inner)
    };
    let point = |attenuation| {
        Light::point(DVec3::new(1.5, 2.5, 1.5))
            .intensity(1.5)
            .attenuated_by(attenuation)
    };
    let cases = [
        ("point", point(shade::scene::Attenuation::NONE)),
        (
            "point-attenuated",
            point(shade::scene::Attenuation {
                constant: 0.5,
                linear: 0.3,
                quadratic: 0.2,
            }),
        ),
        ("spot-hard", spot(25.0)),
        ("spot-soft", spot(15.0)),
        (
            "directional",
            Light::directional(DVec3::new(-1.0, -2.0, -1.0)).color(DVec3::new(1.0, 0.9, 0.7)),
        ),
    ];
    for (name, light) in cases {
        check("lights", name, &lit_by(light));
    }
    check("lights", "coloured", &scene("multiple-lights.toml"));
}

/// The spotlight of colour (0.1, 1, 0.4) on the grey cube, alone and with the white point light.
fn spot_cube(with_point: bool) -> Scene {
    let mut s = scene("light-spot.toml");
    s.ambient = shade::scene::Ambient {
        color: DVec3::ONE,
        intensity: 0.1,
    };
    if with_point {
        s.lights
            .push(Light::point(DVec3::new(4.0, 4.0, 5.0)).intensity(0.8));
    }
    s
}

/// A 12-segment sphere flat or Gouraud shaded: Mach bands at the polygon edges against the smooth
/// (but still polygonal-silhouetted) Gouraud version.
fn low_poly_sphere(mode: ShadingMode) -> Scene {
    let mut s = with_mode(scene("light-point.toml"), mode, SpecularForm::Phong);
    s.objects.truncate(1);
    s.objects[0].mesh = shade::scene::MeshSource::Builtin {
        shape: shade::scene::BuiltinMesh::Sphere,
        segments: 12,
    };
    s
}

#[test]
fn textbook_figures() {
    check("textbook", "cube-ambient", &scene("cube-ambient.toml"));
    check(
        "textbook",
        "cube-no-ambient",
        &scene("cube-no-ambient.toml"),
    );
    check("textbook", "spot-alone", &spot_cube(false));
    check("textbook", "spot-and-point", &spot_cube(true));
    check(
        "textbook",
        "mach-bands-flat",
        &low_poly_sphere(ShadingMode::Flat),
    );
    check(
        "textbook",
        "mach-bands-gouraud",
        &low_poly_sphere(ShadingMode::Gouraud),
    );
}

#[test]
fn the_readme_image_is_the_current_demo_render() {
    let checker = Checker::new(root().join("assets"))
        .output(root().join("tests/output/readme"))
        .tolerance(Tolerance::DEFAULT)
        .adapter_info(common::gpu().describe());
    shade::assert_golden!(checker, "demo", common::render(&Scene::demo()));
}

// ---- tests of the tester: deliberate mutations must fail ----

/// The mutation base: linear encoding, because sRGB compresses bright values so much that a 2 %
/// change of a bright channel can stay within 2 levels.
fn mutation_base() -> Scene {
    let mut s = small(scene("demo.toml"));
    s.image.encoding = shade::scene::Encoding::Linear;
    s
}

/// Checks `mutated` against a reference made from the base, in a scratch folder with blessing
/// off whatever the environment says.
fn mutation_result(
    name: &str,
    mutated: &Scene,
    tolerance: Tolerance,
) -> Result<shade::golden::Report, GoldenError> {
    let dir = common::temp_dir(&format!("mutation-{name}"));
    let checker = Checker::new(dir.join("ref"))
        .output(dir.join("out"))
        .tolerance(tolerance)
        .bless(BlessPolicy::NEVER);
    checker
        .clone()
        .bless(BlessPolicy::names([name]))
        .check(name, &common::render(&mutation_base()))
        .unwrap();
    checker.check(name, &common::render(mutated))
}

fn assert_mutation_fails(name: &str, mutated: Scene) {
    match mutation_result(name, &mutated, Tolerance::DEFAULT) {
        Err(GoldenError::Mismatch { report, .. }) => assert!(!report.passed),
        Ok(report) => panic!("mutation `{name}` passed the golden check: {report}"),
        Err(e) => panic!("mutation `{name}`: unexpected error {e}"),
    }
}

fn rotate_about_y(v: DVec3, deg: f64) -> DVec3 {
    glam::DQuat::from_rotation_y(deg.to_radians()) * v
}

#[test]
fn mutation_light_moved_5_degrees_fails() {
    let mut s = mutation_base();
    if let LightKind::Point { position, .. } = &mut s.lights[0].kind {
        *position = rotate_about_y(*position, 5.0);
    }
    assert_mutation_fails("light-moved", s);
}

#[test]
fn mutation_exponent_changed_fails() {
    let mut s = mutation_base();
    let i = s
        .materials
        .iter()
        .position(|(n, _)| n == "plastic")
        .unwrap();
    s.materials[i].1.n = 25.0; // from 20
    assert_mutation_fails("exponent", s);
}

#[test]
fn mutation_gouraud_swapped_for_phong_fails() {
    let mut s = mutation_base();
    for o in &mut s.objects {
        if o.shading == Some(ShadingMode::Gouraud) {
            o.shading = Some(ShadingMode::Phong);
        }
    }
    assert_mutation_fails("gouraud-to-phong", s);
}

#[test]
fn mutation_one_light_channel_changed_by_2_percent_fails() {
    let mut s = mutation_base();
    s.lights[0].color.x *= 0.98;
    assert_mutation_fails("red-2-percent", s);
}

#[test]
fn identical_renders_pass_exact_and_are_bit_identical() {
    let base = mutation_base();
    let report = mutation_result("identical", &base, Tolerance::EXACT).unwrap();
    assert_eq!(report.max_delta, 0);
    assert_eq!(common::render(&base), common::render(&base));
}

#[test]
fn a_missing_reference_fails_and_says_how_to_bless() {
    let dir = common::temp_dir("missing-ref");
    let checker = Checker::new(dir.join("ref"))
        .output(dir.join("out"))
        .bless(BlessPolicy::NEVER);
    let err = checker
        .check("nothing-here", &common::render(&mutation_base()))
        .unwrap_err();
    assert!(matches!(err, GoldenError::MissingReference { .. }), "{err}");
    assert!(err.to_string().contains("SHADE_BLESS"), "{err}");
    assert!(!Path::new(&dir.join("ref/nothing-here.png")).exists());
}

#[test]
fn artefacts_default_to_the_target_directory_and_name_the_callers_adapter() {
    // Integration tests get CARGO_TARGET_TMPDIR at build time; the checker finds the same folder
    // at run time from the test binary's own location.
    let want = Path::new(env!("CARGO_TARGET_TMPDIR")).join("shade-golden");
    assert_eq!(shade::golden::default_output_dir(), want);
    let dir = common::temp_dir("default-output");
    let checker = Checker::new(dir.join("ref")).bless(BlessPolicy::NEVER);
    assert_eq!(checker.output_dir(), want);
    let image = common::render(&mutation_base());
    checker
        .clone()
        .bless(BlessPolicy::names(["default-output"]))
        .check("default-output", &image)
        .unwrap();
    let mut changed = image.clone();
    for p in changed.pixels_mut().take(5000) {
        p.0[0] = p.0[0].wrapping_add(100);
    }
    let err = checker.check("default-output", &changed).unwrap_err();
    let GoldenError::Mismatch { report_json, .. } = &err else {
        panic!("{err}")
    };
    assert!(report_json.starts_with(&want), "{}", report_json.display());
    // No adapter was given: the checker knows no device, and says so (no process-wide guess).
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(report_json).unwrap()).unwrap();
    assert!(json["adapter_info"].is_null(), "{json}");
    // Given one, the report names it.
    let named = checker.clone().adapter_info(common::gpu().describe());
    let Err(GoldenError::Mismatch { report_json, .. }) = named.check("default-output", &changed)
    else {
        panic!("the changed image passed")
    };
    let json = std::fs::read_to_string(report_json).unwrap();
    assert!(json.contains(&common::gpu().describe()), "{json}");
    // The hint repeats this test's own command; under CI (where blessing is refused, and CI
    // machines set `CI`) it says to download the run's folder and accept it instead.
    let message = err.to_string();
    if shade::golden::BlessPolicy::from_env().ci {
        assert!(
            message.contains("shade check --accept <downloaded folder> default-output"),
            "{message}"
        );
    } else {
        assert!(
            message.contains("SHADE_BLESS=default-output cargo test --release --test golden"),
            "{message}"
        );
    }
}
