//! [`judge`](super::judge) on synthetic references: the guilty term is named, shadows are judged
//! by the wrong fraction and their disagreeing pixels left out of the value comparison.

use glam::{DVec3, DVec4};
use image::{Rgba, Rgba32FImage, RgbaImage};

use super::{judge, FailureKind, Rendered};
use crate::lighting::Term;
use crate::reference::{Coverage, Hit, Plane, Reference};
use crate::scene::{Light, LightKind, Scene};

const W: u32 = 20;
const H: u32 = 10;

fn scene(shadows: bool) -> Scene {
    let mut s = Scene::demo();
    s.lights = vec![Light {
        shadows,
        ..Light::new(LightKind::Spot {
            position: DVec3::new(0.0, 3.0, 0.0),
            direction: -DVec3::Y,
            cone_deg: 30.0,
            inner_cone_deg: 20.0,
            attenuation: Default::default(),
        })
    }];
    s
}

fn plane(v: f64, b: f64) -> Plane {
    let n = (W * H) as usize;
    Plane {
        value: vec![DVec4::new(v, v, v, 1.0); n],
        bound: vec![DVec4::splat(b); n],
        alternatives: vec![Vec::new(); n],
    }
}

/// A reference where every pixel hits object 0, the composite 100/255, ambient 0.1, diffuse
/// 0.2, specular 0.1, visibility 1; and GPU images equal to it.
fn fixture(shadows: bool) -> (Reference, Rendered) {
    let n = (W * H) as usize;
    let hit = Hit {
        object: 0,
        polygon: 0,
        triangle: 0,
        depth: 2.0,
        front: true,
    };
    let mut terms = vec![
        (Term::Ambient, plane(0.1, 0.001)),
        (Term::Diffuse(0), plane(0.2, 0.001)),
        (Term::Specular(0), plane(0.1, 0.001)),
    ];
    if shadows {
        terms.push((Term::Shadow(0), plane(1.0, 0.0)));
    }
    let reference = Reference {
        width: W,
        height: H,
        hits: vec![Some(hit); n],
        coverage: vec![Coverage::Interior; n],
        composite: plane(100.0, 1.0),
        terms,
        visible: vec![u64::MAX; n],
        terminator: vec![0; n],
    };
    let float = |v: f32| Rgba32FImage::from_pixel(W, H, Rgba([v, v, v, 1.0]));
    let mut gpu_terms = vec![
        (Term::Ambient, float(0.1)),
        (Term::Diffuse(0), float(0.2)),
        (Term::Specular(0), float(0.1)),
    ];
    if shadows {
        gpu_terms.push((Term::Shadow(0), float(1.0)));
    }
    let rendered = Rendered {
        composite: RgbaImage::from_pixel(W, H, Rgba([100, 100, 100, 255])),
        terms: gpu_terms,
    };
    (reference, rendered)
}

fn term_mut(r: &mut Rendered, t: Term) -> &mut Rgba32FImage {
    &mut r.terms.iter_mut().find(|(x, _)| *x == t).unwrap().1
}

#[test]
fn equal_images_pass() {
    let s = scene(false);
    let (reference, rendered) = fixture(false);
    let v = judge(&s, &reference, &rendered).unwrap();
    assert!(v.passed, "{}", v.sentence);
    assert!(v.sentence.starts_with("passed"), "{}", v.sentence);
}

#[test]
fn a_broken_specular_term_is_named_with_its_figures() {
    let s = scene(false);
    let (reference, mut rendered) = fixture(false);
    for x in 3..7 {
        for y in 2..5 {
            rendered
                .composite
                .put_pixel(x, y, Rgba([137, 137, 137, 255]));
            term_mut(&mut rendered, Term::Specular(0)).put_pixel(x, y, Rgba([0.245; 4]));
        }
    }
    let v = judge(&s, &reference, &rendered).unwrap();
    assert!(!v.passed);
    assert_eq!(v.guilty, ["specular_1"]);
    assert_eq!(v.composite.over, 12);
    let spec = v.figures(Term::Specular(0)).unwrap();
    assert_eq!((spec.over, spec.region), (12, Some([3, 2, 6, 4])));
    assert_eq!(spec.kind, Some(FailureKind::Shading));
    assert!(
        v.sentence.starts_with(
            "specular of light 1 (spot): 12 pixels over their bound, worst +37/255 at (3, 2), \
             bound 0.26, in (3, 2)–(6, 4), shading; ambient and diffuse of light 1 (spot) within"
        ),
        "{}",
        v.sentence
    );
    let json: serde_json::Value = serde_json::from_str(&v.to_json()).unwrap();
    assert_eq!(json["terms"][2]["over"], 12);
}

#[test]
fn a_failing_composite_with_every_term_within_blames_the_sum() {
    let s = scene(false);
    let (reference, mut rendered) = fixture(false);
    rendered
        .composite
        .put_pixel(0, 0, Rgba([90, 100, 100, 255]));
    let v = judge(&s, &reference, &rendered).unwrap();
    assert_eq!(v.guilty, ["composite"]);
    assert!(
        v.sentence.starts_with("composite: 1 pixel over"),
        "{}",
        v.sentence
    );
    assert!(v.sentence.contains("every term within"), "{}", v.sentence);
}

#[test]
fn a_shadow_map_is_judged_by_its_wrong_fraction_and_left_out_of_values() {
    let s = scene(true);
    let (reference, mut rendered) = fixture(true);
    // Two wrongly shadowed pixels of 200 (1 %, over the 0.34 % of PCF 3 × 3 at 1024²), and one
    // softened by 0.2 (not wrong, but left out of the values); the composite and the light's
    // terms wrong there, as a shadow makes them.
    for (x, v) in [(0, 0.0), (1, 0.0), (2, 0.8)] {
        term_mut(&mut rendered, Term::Shadow(0)).put_pixel(x, 0, Rgba([v, v, v, 1.0]));
        rendered.composite.put_pixel(x, 0, Rgba([40, 40, 40, 255]));
        term_mut(&mut rendered, Term::Diffuse(0)).put_pixel(x, 0, Rgba([0.0; 4]));
    }
    let v = judge(&s, &reference, &rendered).unwrap();
    let sh = &v.shadows[0];
    assert_eq!((sh.judged, sh.disagree, sh.wrong), (200, 3, 2));
    assert!((sh.fraction - 0.01).abs() < 1e-12 && sh.limit == 0.0034);
    assert!(v.composite.passed(), "the disagreeing pixels are left out");
    assert_eq!(v.composite.excluded, 3);
    assert!(!v.passed);
    assert_eq!(v.guilty, ["shadow_1"]);
    assert!(
        v.sentence.starts_with("shadow of light 1 (spot): 1.000 % of 200 pixels wrongly shadowed (2), over the limit 0.340 %"),
        "{}",
        v.sentence
    );
    assert!(v.sentence.contains("shadowing"), "{}", v.sentence);
    // One wrong pixel of 200 (0.5 %) is over PCF 3 × 3's limit but within PCF 5 × 5's.
    let (reference, mut rendered) = fixture(true);
    term_mut(&mut rendered, Term::Shadow(0)).put_pixel(5, 5, Rgba([0.0, 0.0, 0.0, 1.0]));
    let mut s = scene(true);
    s.shadows.filter = crate::scene::ShadowFilter::Pcf { kernel: 5 };
    let v = judge(&s, &reference, &rendered).unwrap();
    assert!(v.passed, "0.5 % under PCF 5 × 5's 0.62 %: {}", v.sentence);
}

#[test]
fn a_wrong_size_is_an_error() {
    let s = scene(false);
    let (reference, mut rendered) = fixture(false);
    rendered.composite = RgbaImage::new(W + 1, H);
    assert!(judge(&s, &reference, &rendered).is_err());
}
