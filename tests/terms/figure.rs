//! The README's figure of the lecture (docs/terms.png): the demo scene as ambient, diffuse (both
//! lights), specular (both lights) and composite, four labelled panels side by side.

use shade::lighting::Term;
use shade::Scene;

/// Panels' size: the demo's 640×480 halved.
pub const PANEL: (u32, u32) = (320, 240);

/// The four panels' names, left to right.
pub const LABELS: [&str; 4] = ["ambient", "diffuse", "specular", "composite"];

/// The figure of `scene` (the demo at [`PANEL`] size) from its term images `images`, in the
/// order of `terms`: each panel's linear sum clamped to [0, 1] and sRGB encoded, and the
/// `composite` as `shade render` writes it; labelled.
pub fn compose(
    terms: &[Term],
    images: &[image::Rgba32FImage],
    composite: &image::RgbaImage,
) -> image::RgbaImage {
    let (w, h) = PANEL;
    let mut out = image::RgbaImage::new(w * 4, h);
    let panel_of = |t: &Term| match t {
        Term::Ambient => Some(0),
        Term::Diffuse(_) => Some(1),
        Term::Specular(_) => Some(2),
        _ => None,
    };
    let mut sums = vec![vec![[0.0f32; 3]; (w * h) as usize]; 3];
    for (t, image) in terms.iter().zip(images) {
        let Some(k) = panel_of(t) else { continue };
        for (i, p) in image.pixels().enumerate() {
            for c in 0..3 {
                sums[k][i][c] += p[c];
            }
        }
    }
    let encode = |v: f32| shade::texture::ColorSpace::Srgb.encode(f64::from(v));
    for (k, sum) in sums.iter().enumerate() {
        for (i, s) in sum.iter().enumerate() {
            let (x, y) = (i as u32 % w, i as u32 / w);
            let px = image::Rgba([encode(s[0]), encode(s[1]), encode(s[2]), 255]);
            out.put_pixel(k as u32 * w + x, y, px);
        }
    }
    for (x, y, p) in composite.enumerate_pixels() {
        out.put_pixel(3 * w + x, y, *p);
    }
    for (k, text) in LABELS.iter().enumerate() {
        label(&mut out, k as u32 * w + 8, 8, text);
    }
    out
}

/// The scene of the figure: assets/scenes/demo.toml at [`PANEL`] size, and the terms of its
/// first three panels.
pub fn scene() -> (Scene, Vec<Term>) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/demo.toml");
    let mut scene = Scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
    (scene.image.width, scene.image.height) = PANEL;
    let mut terms = vec![Term::Ambient];
    for i in 0..scene.lights.len() {
        terms.extend([Term::Diffuse(i), Term::Specular(i)]);
    }
    (scene, terms)
}

/// 5×7 glyphs of the labels' letters, a row a string.
const GLYPHS: &[(char, [&str; 7])] = &[
    (
        'a',
        [
            ".....", ".....", ".###.", "....#", ".####", "#...#", ".####",
        ],
    ),
    (
        'b',
        [
            "#....", "#....", "####.", "#...#", "#...#", "#...#", "####.",
        ],
    ),
    (
        'c',
        [
            ".....", ".....", ".####", "#....", "#....", "#....", ".####",
        ],
    ),
    (
        'd',
        [
            "....#", "....#", ".####", "#...#", "#...#", "#...#", ".####",
        ],
    ),
    (
        'e',
        [
            ".....", ".....", ".###.", "#...#", "#####", "#....", ".###.",
        ],
    ),
    (
        'f',
        [
            "..##.", ".#...", "####.", ".#...", ".#...", ".#...", ".#...",
        ],
    ),
    (
        'i',
        [
            "..#..", ".....", ".##..", "..#..", "..#..", "..#..", ".###.",
        ],
    ),
    (
        'l',
        [
            ".##..", "..#..", "..#..", "..#..", "..#..", "..#..", ".###.",
        ],
    ),
    (
        'm',
        [
            ".....", ".....", "##.#.", "#.#.#", "#.#.#", "#.#.#", "#.#.#",
        ],
    ),
    (
        'n',
        [
            ".....", ".....", "####.", "#...#", "#...#", "#...#", "#...#",
        ],
    ),
    (
        'o',
        [
            ".....", ".....", ".###.", "#...#", "#...#", "#...#", ".###.",
        ],
    ),
    (
        'p',
        [
            ".....", ".....", "####.", "#...#", "####.", "#....", "#....",
        ],
    ),
    (
        'r',
        [
            ".....", ".....", "#.##.", "##...", "#....", "#....", "#....",
        ],
    ),
    (
        's',
        [
            ".....", ".....", ".####", "#....", ".###.", "....#", "####.",
        ],
    ),
    (
        't',
        [
            ".#...", ".#...", "####.", ".#...", ".#...", ".#..#", "..##.",
        ],
    ),
    (
        'u',
        [
            ".....", ".....", "#...#", "#...#", "#...#", "#..##", ".##.#",
        ],
    ),
];

/// Writes `text` at (x, y), each glyph pixel 2×2, white on a one-pixel black shadow.
fn label(image: &mut image::RgbaImage, x: u32, y: u32, text: &str) {
    const SCALE: u32 = 2;
    for (shadow, colour) in [(1, [0, 0, 0, 255]), (0, [255, 255, 255, 255])] {
        for (k, ch) in text.chars().enumerate() {
            let Some((_, rows)) = GLYPHS.iter().find(|(c, _)| *c == ch) else {
                continue;
            };
            let x0 = x + k as u32 * 6 * SCALE + shadow;
            for (row, bits) in rows.iter().enumerate() {
                for (col, bit) in bits.chars().enumerate() {
                    if bit != '#' {
                        continue;
                    }
                    for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                        let px = x0 + col as u32 * SCALE + dx;
                        let py = y + shadow + row as u32 * SCALE + dy;
                        if px < image.width() && py < image.height() {
                            image.put_pixel(px, py, image::Rgba(colour));
                        }
                    }
                }
            }
        }
    }
}
