//! Tests of [`Rules`]: masks and `max_bad_pixels` in [`compare_with`], and (with the feature
//! `scene-files`) reading them from a sidecar file and a scene's `[check]`.

use image::{Rgba, RgbaImage};

use super::compare::compare_with;
use super::rules::{Mask, MaskTolerance, Rules};
use super::test_util::pattern;
use super::tolerance::Tolerance;

/// `a` with a `w` × `h` block at (`x`, `y`) changed by `by` in red.
fn with_block(a: &RgbaImage, [x, y, w, h]: [u32; 4], by: u8) -> RgbaImage {
    let mut b = a.clone();
    for yy in y..y + h {
        for xx in x..x + w {
            let p = b.get_pixel_mut(xx, yy);
            p.0[0] = p.0[0].wrapping_add(by);
        }
    }
    b
}

#[test]
fn an_ignoring_mask_makes_a_failing_pair_pass() {
    let a = pattern(64, 48);
    // A 10 × 6 "clock" far off: fails DEFAULT by hard_max and fraction.
    let b = with_block(&a, [40, 30, 10, 6], 100);
    let rules = Rules::new(Tolerance::DEFAULT);
    let plain = compare_with(&a, &b, &rules);
    assert!(!plain.passed);
    assert_eq!(plain.bad_pixels, 60);
    assert_eq!(plain.masked_pixels, 0);

    let masked = compare_with(&a, &b, &rules.clone().mask(Mask::ignore([38, 28, 14, 10])));
    assert!(masked.passed, "{:?}", masked.failures());
    assert_eq!(masked.masked_pixels, 14 * 10);
    assert_eq!((masked.max_delta, masked.bad_pixels), (0, 0));
    assert!(masked.worst.is_empty() && masked.bad_bbox.is_none());

    // A mask one column short leaves a column of the block judged.
    let short = compare_with(&a, &b, &rules.mask(Mask::ignore([40, 30, 9, 6])));
    assert!(!short.passed);
    assert_eq!(short.bad_pixels, 6);
    assert_eq!(short.bad_bbox, Some([49, 30, 49, 35]));
}

#[test]
fn a_mask_with_its_own_tolerance_judges_its_pixels() {
    let a = pattern(100, 100);
    let b = with_block(&a, [0, 0, 4, 4], 20); // 16 pixels off by 20: bad, under hard_max 32
    let base = Rules::new(Tolerance::DEFAULT);
    assert!(!compare_with(&a, &b, &base).passed, "0.16 % > 0.1 %");

    // Lenient: per_channel 30 makes them good pixels.
    let lenient = base
        .clone()
        .mask(Mask::judged([0, 0, 8, 8], MaskTolerance::new(30, 255)));
    let r = compare_with(&a, &b, &lenient);
    assert!(r.passed, "{:?}", r.failures());
    assert_eq!((r.bad_pixels, r.masked_pixels, r.max_delta), (0, 0, 20));
    assert_eq!(r.worst[0].delta, 20, "judged pixels are still listed");

    // Stricter: hard_max 10 under the mask fails where the tolerance's 32 would not.
    let strict = base
        .clone()
        .mask(Mask::judged([0, 0, 2, 2], MaskTolerance::new(30, 10)));
    let r = compare_with(&a, &b, &strict);
    assert_eq!(r.hard_max_breaches, 4);
    let f = r.failures();
    assert!(
        f.iter().any(|f| f.contains("4 pixels under masks")),
        "{f:?}"
    );

    // Its bad pixels count toward the whole image's fraction like any other.
    let counted = base
        .clone()
        .tolerance(Tolerance::DEFAULT.max_bad_fraction(0.002))
        .mask(Mask::judged([0, 0, 100, 100], MaskTolerance::new(10, 255)));
    let r = compare_with(&a, &b, &counted);
    assert_eq!(r.bad_pixels, 16);
    assert!((r.bad_fraction - 0.0016).abs() < 1e-12);
    assert!(r.passed, "{:?}", r.failures());

    // The last of overlapping masks decides: ignore, then judge again.
    let overlapping = base
        .mask(Mask::ignore([0, 0, 4, 4]))
        .mask(Mask::judged([0, 0, 2, 4], MaskTolerance::new(5, 255)));
    let r = compare_with(&a, &b, &overlapping);
    assert_eq!((r.masked_pixels, r.bad_pixels), (8, 8));
}

#[test]
fn max_bad_pixels_fails_a_pair_the_fraction_lets_through() {
    let a = pattern(200, 100);
    let b = with_block(&a, [10, 10, 5, 2], 10); // 10 bad pixels of 20 000: 0.05 %
    let tol = Tolerance::DEFAULT;
    assert!(compare_with(&a, &b, &Rules::new(tol)).passed);
    let r = compare_with(&a, &b, &Rules::new(tol.max_bad_pixels(9)));
    assert!(!r.passed);
    let f = r.failures();
    assert_eq!(f.len(), 1, "{f:?}");
    assert!(f[0].contains("max_bad_pixels 9"), "{f:?}");
    assert!(compare_with(&a, &b, &Rules::new(tol.max_bad_pixels(10))).passed);
}

#[test]
fn masks_outside_the_image_are_clipped() {
    let a = pattern(16, 16);
    let b = with_block(&a, [12, 12, 4, 4], 100);
    let r = compare_with(
        &a,
        &b,
        &Rules::default().mask(Mask::ignore([12, 12, 100, 100])),
    );
    assert!(r.passed, "{:?}", r.failures());
    assert_eq!(r.masked_pixels, 16);
    let far = Rules::default().mask(Mask::ignore([u32::MAX - 1, 0, u32::MAX, 5]));
    assert_eq!(compare_with(&a, &a, &far).masked_pixels, 0);
    // On a size mismatch, masks apply to the compared overlap.
    let small = RgbaImage::from_fn(8, 8, |x, y| *a.get_pixel(x, y));
    let r = compare_with(
        &a,
        &small,
        &Rules::default().mask(Mask::ignore([4, 4, 8, 8])),
    );
    assert_eq!(r.masked_pixels, 16);
}

#[test]
fn a_case_runs_on_its_backends() {
    let rules = Rules::default().backends(["Vulkan", "gl"]);
    assert_eq!(rules.backends, Some(vec!["vulkan".into(), "gl".into()]));
    assert!(rules.runs_on("vulkan") && rules.runs_on("GL"));
    assert!(!rules.runs_on("metal") && !rules.runs_on("dx12"));
    assert!(Rules::default().runs_on("anything"));
    let json = serde_json::to_string(&rules.clone().mask(Mask::ignore([1, 2, 3, 4]))).unwrap();
    let back: Rules = serde_json::from_str(&json).unwrap();
    assert_eq!(back.masks, vec![Mask::ignore([1, 2, 3, 4])]);
    let empty: Rules = serde_json::from_str("{}").unwrap();
    assert_eq!(empty, Rules::default());
    let _ = Rgba([0u8; 4]);
}

#[cfg(feature = "scene-files")]
mod files {
    use std::path::Path;

    use super::super::rules::{Mask, MaskTolerance, Rules, RulesError};
    use super::super::tolerance::Tolerance;

    const SIDECAR: &str = "cube.check.toml";

    fn err(text: &str) -> RulesError {
        Rules::from_toml_str(text, Path::new(SIDECAR)).expect_err(text)
    }

    /// The error names the file and the key and says `words`.
    fn assert_names(e: &RulesError, key: &str, words: &[&str]) {
        let s = e.to_string();
        assert_eq!(e.file, Path::new(SIDECAR), "{s}");
        assert!(s.starts_with(SIDECAR), "{s}");
        assert_eq!(e.key, key, "{s}");
        assert!(s.contains(&format!("`{key}`")), "{s}");
        for w in words {
            assert!(s.contains(w), "`{w}` missing from: {s}");
        }
    }

    #[test]
    fn every_key_is_read() {
        let text = r#"
tolerance = "exact"
per_channel = 4
max_bad_fraction = 0.002
hard_max = 40
max_bad_pixels = 100
backends = ["vulkan", "gl"]

[[mask]]
rect = [10, 20, 64, 32]

[[mask]]
rect = [0, 0, 1, 1]
per_channel = 30
"#;
        let r = Rules::from_toml_str(text, Path::new(SIDECAR)).unwrap();
        let t = r.tolerance;
        assert_eq!(
            (t.per_channel, t.hard_max, t.max_bad_pixels),
            (4, 40, Some(100))
        );
        assert_eq!(t.max_bad_fraction, 0.002);
        assert_eq!(r.backends, Some(vec!["vulkan".into(), "gl".into()]));
        assert_eq!(
            r.masks,
            vec![
                Mask::ignore([10, 20, 64, 32]),
                // hard_max left out: the case's.
                Mask::judged([0, 0, 1, 1], MaskTolerance::new(30, 40)),
            ]
        );
        // The preset alone, and nothing at all.
        let loose = Rules::from_toml_str("tolerance = \"loose\"", Path::new(SIDECAR)).unwrap();
        assert_eq!(loose.tolerance, Tolerance::LOOSE);
        assert_eq!(
            Rules::from_toml_str("", Path::new(SIDECAR)).unwrap(),
            Rules::default()
        );
        // Integers where a fraction goes.
        let one = Rules::from_toml_str("max_bad_fraction = 1", Path::new(SIDECAR)).unwrap();
        assert_eq!(one.tolerance.max_bad_fraction, 1.0);
    }

    #[test]
    fn each_range_error_names_the_file_the_key_and_the_range() {
        assert_names(
            &err("per_channel = 300"),
            "per_channel",
            &["300", "0..=255", ":1:15"],
        );
        assert_names(&err("hard_max = -1"), "hard_max", &["-1", "0..=255"]);
        assert_names(&err("per_channel = 2.5"), "per_channel", &["0..=255"]);
        assert_names(
            &err("max_bad_fraction = 2"),
            "max_bad_fraction",
            &["2", "0.0..=1.0"],
        );
        assert_names(
            &err("max_bad_pixels = 4294967296"),
            "max_bad_pixels",
            &["0..=4294967295"],
        );
        assert_names(
            &err("tolerance = \"tight\""),
            "tolerance",
            &["`exact`", "`default`", "`loose`"],
        );
        assert_names(
            &err("backends = [\"opengl\"]"),
            "backends",
            &["opengl", "`vulkan`", "`gl`", "`metal`", "`dx12`"],
        );
        assert_names(
            &err("backends = []"),
            "backends",
            &["at least one of vulkan"],
        );
        let text = "[[mask]]\nrect = [1, 1, 4, 4]\n[[mask]]\nrect = [0, 0, 0, 5]\n";
        assert_names(&err(text), "mask[1].rect", &["width and height", "1..="]);
        assert_names(
            &err("[[mask]]\nrect = [0, 0, 5]\n"),
            "mask[0].rect",
            &["4 integers"],
        );
        assert_names(
            &err("[[mask]]\nrect = [0, 0, 5, 5]\nhard_max = 999\n"),
            "mask[0].hard_max",
            &["0..=255"],
        );
    }

    #[test]
    fn unknown_keys_are_errors_listing_the_known_ones() {
        let e = err("per_chanel = 3");
        assert_names(
            &e,
            "per_chanel",
            &[
                "unknown field `per_chanel`",
                "`max_bad_fraction`",
                "did you mean `per_channel`?",
            ],
        );
        let e = err("[[mask]]\nrect = [0, 0, 1, 1]\ncolour = 3\n");
        assert_names(&e, "mask[0].colour", &["unknown field `colour`", "`rect`"]);
        // A sidecar has no `[check]` header.
        assert_names(
            &err("[check]\nper_channel = 3\n"),
            "check",
            &["unknown field `check`"],
        );
        let e = err("per_channel = = 3");
        assert!(e.to_string().contains("TOML syntax error"), "{e}");
    }

    #[test]
    fn a_scene_files_check_table_is_read_alone() {
        let scene = "[image]\nwidth = 64\n\n[check]\ntolerance = \"loose\"\nbackends = [\"gl\"]\n\n[[check.mask]]\nrect = [1, 2, 3, 4]\n\n[[object]]\nmesh = \"cube\"\n";
        let r = Rules::from_scene_toml(scene, Path::new("cube.toml"))
            .unwrap()
            .unwrap();
        assert_eq!(r.tolerance, Tolerance::LOOSE);
        assert!(r.runs_on("gl") && !r.runs_on("vulkan"));
        assert_eq!(r.masks, vec![Mask::ignore([1, 2, 3, 4])]);
        assert_eq!(
            Rules::from_scene_toml("[image]\n", Path::new("a.toml")),
            Ok(None)
        );

        let bad = "[[object]]\nmesh = \"cube\"\n[check]\nper_channel = 300\n";
        let e = Rules::from_scene_toml(bad, Path::new("cube.toml")).unwrap_err();
        assert_eq!(e.key, "check.per_channel");
        assert_eq!(
            e.to_string(),
            "cube.toml:4:15: `check.per_channel`: 300 is out of range: must lie in 0..=255"
        );
        let bad = "[check]\n[[check.mask]]\nrect = [0, 0, 5, 0]\n";
        let e = Rules::from_scene_toml(bad, Path::new("cube.toml")).unwrap_err();
        assert_eq!(e.key, "check.mask[0].rect");
    }

    #[test]
    fn the_scene_reader_skips_check_even_when_it_is_bad() {
        let dir = tempfile::tempdir().unwrap();
        let text = "[check]\nper_channel = 300\nnot_a_key = true\n[[check.mask]]\nrect = [0, 0, 0, 0]\n\n[[object]]\nmesh = \"sphere\"\n";
        let path = dir.path().join("scene.toml");
        std::fs::write(&path, text).unwrap();
        let scene = crate::Scene::load(&path).unwrap();
        assert_eq!(scene.objects.len(), 1);
        let scene = crate::scene::parse_scene(text, &path).unwrap();
        assert_eq!(scene.objects.len(), 1);
        // …while other unknown tables stay errors.
        let e = crate::scene::parse_scene("[chek]\n", &path).unwrap_err();
        assert!(e.to_string().contains("unknown field `chek`"), "{e}");
    }
}

#[cfg(feature = "scene-files")]
#[test]
fn a_mask_written_as_a_bare_rectangle_is_told_what_a_mask_looks_like() {
    let scene = "[check]\nmask = [1, 2, 3, 4]\n";
    let err = Rules::from_scene_toml(scene, std::path::Path::new("s.toml")).unwrap_err();
    let text = err.to_string();
    assert!(
        text.contains("[[check.mask]]") && text.contains("rect = [x, y, width, height]"),
        "{text}"
    );
    assert!(!text.contains("MaskFile"), "{text}");
    assert!(text.starts_with("s.toml:2:"), "{text}");
}
