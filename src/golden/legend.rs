//! The legend under a heat map ([`diff_image_with`](super::diff_image_with)): swatches for
//! equal, within-tolerance and masked pixels, and the colour ramp of the pixels beyond the
//! tolerance with its end values, written in a 5×7 digit font of its own (the golden module
//! depends on nothing of the renderer's, `src/report`'s font included).

use image::{Rgba, RgbaImage};

/// Height of one row of the legend, in pixels.
pub(crate) const ROW_HEIGHT: u32 = 16;
/// The legend's background and text.
const BACKGROUND: Rgba<u8> = Rgba([255, 255, 255, 255]);
const INK: Rgba<u8> = Rgba([0, 0, 0, 255]);
/// Margin at the left and right, and between blocks.
const MARGIN: u32 = 4;
const GAP: u32 = 6;
/// Swatch side, and space between a swatch and its words.
const SWATCH: u32 = 9;
const SPACE: u32 = 2;
/// Width of the colour ramp, at most and at least (in a narrow image).
const RAMP: u32 = 36;
const MIN_RAMP: u32 = 12;
/// Glyph size and advance.
const GLYPH_W: u32 = 5;
const GLYPH_H: u32 = 7;
const ADVANCE: u32 = 6;

/// 5×7 glyphs, one byte a row, bit 4 the leftmost column.
fn glyph(c: char) -> Option<[u8; 7]> {
    Some(match c {
        '0' => [0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E],
        '1' => [0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E],
        '2' => [0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F],
        '3' => [0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E],
        '4' => [0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02],
        '5' => [0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E],
        '6' => [0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E],
        '7' => [0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08],
        '8' => [0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E],
        '9' => [0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C],
        '-' => [0x00, 0x00, 0x00, 0x1F, 0x00, 0x00, 0x00],
        'm' => [0x00, 0x00, 0x1A, 0x15, 0x15, 0x11, 0x11],
        'a' => [0x00, 0x00, 0x0E, 0x01, 0x0F, 0x11, 0x0F],
        's' => [0x00, 0x00, 0x0E, 0x10, 0x0E, 0x01, 0x1E],
        'k' => [0x10, 0x10, 0x12, 0x14, 0x18, 0x14, 0x12],
        _ => return None,
    })
}

/// Width of `text` drawn (without the space after its last glyph).
fn text_width(text: &str) -> u32 {
    (text.chars().count() as u32 * ADVANCE).saturating_sub(ADVANCE - GLYPH_W)
}

/// Draws `text` with its top-left corner at (`x`, `y`), clipped to the image.
fn draw_text(img: &mut RgbaImage, x: u32, y: u32, text: &str) {
    for (i, c) in text.chars().enumerate() {
        let Some(rows) = glyph(c) else { continue };
        let gx = x + i as u32 * ADVANCE;
        for (dy, bits) in rows.iter().enumerate() {
            for dx in 0..GLYPH_W {
                if bits & (0x10 >> dx) != 0 {
                    put(img, gx + dx, y + dy as u32, INK);
                }
            }
        }
    }
}

fn put(img: &mut RgbaImage, x: u32, y: u32, p: Rgba<u8>) {
    if x < img.width() && y < img.height() {
        img.put_pixel(x, y, p);
    }
}

/// What a heat map's legend shows, with the colours it draws them in.
pub(crate) struct Legend {
    /// The equal pixels' swatch.
    pub(crate) equal: Rgba<u8>,
    /// The within-tolerance swatch (left to right) and its words, e.g. `1-2`; `None` when the
    /// tolerance allows no delta.
    pub(crate) within: Option<([Rgba<u8>; 2], String)>,
    /// The masked pixels' swatch, when some pixels are masked.
    pub(crate) masked: Option<Rgba<u8>>,
    /// The ramp's end values, and its colour at a fraction 0..=1 of the way.
    pub(crate) ramp: (u8, u8, fn(f32) -> Rgba<u8>),
}

/// One block of the legend, laid out in rows.
enum Block<'a> {
    Swatch(Rgba<u8>, Rgba<u8>, &'a str),
    /// End values, ramp width, colours.
    Ramp(String, String, u32, fn(f32) -> Rgba<u8>),
}

impl Block<'_> {
    fn width(&self) -> u32 {
        match self {
            Block::Swatch(_, _, words) => SWATCH + SPACE + text_width(words),
            Block::Ramp(lo, hi, ramp, _) => text_width(lo) + 2 * SPACE + ramp + text_width(hi),
        }
    }
}

impl Legend {
    /// The blocks' rows (each block's x) in `width`, which grows to the widest block if need
    /// be. The ramp, last, takes what its row leaves (within `MIN_RAMP..=RAMP`).
    fn layout(&self, width: u32) -> (u32, Vec<Vec<(u32, Block<'_>)>>) {
        let mut swatches = vec![Block::Swatch(self.equal, self.equal, "0")];
        if let Some(([a, b], words)) = &self.within {
            swatches.push(Block::Swatch(*a, *b, words));
        }
        if let Some(m) = self.masked {
            swatches.push(Block::Swatch(m, m, "mask"));
        }
        let (lo, hi, f) = self.ramp;
        let (lo, hi) = (lo.to_string(), hi.to_string());
        let labels = text_width(&lo) + 2 * SPACE + text_width(&hi);
        let widest = swatches.iter().map(Block::width).max().unwrap_or(0);
        let width = width.max(widest.max(labels + MIN_RAMP) + 2 * MARGIN);

        let mut rows: Vec<Vec<(u32, Block<'_>)>> = vec![Vec::new()];
        let mut x = MARGIN;
        for b in swatches {
            let w = b.width();
            if x > MARGIN && x + w + MARGIN > width {
                rows.push(Vec::new());
                x = MARGIN;
            }
            rows.last_mut().expect("one row at least").push((x, b));
            x += w + GAP;
        }
        let left = width.saturating_sub(x + MARGIN + labels);
        let ramp = if left >= MIN_RAMP {
            left.min(RAMP)
        } else {
            rows.push(Vec::new());
            x = MARGIN;
            (width - 2 * MARGIN - labels).clamp(MIN_RAMP, RAMP)
        };
        rows.last_mut()
            .expect("one row at least")
            .push((x, Block::Ramp(lo, hi, ramp, f)));
        (width, rows)
    }

    /// The size of the map of an image `width` × `height` with this legend below.
    pub(crate) fn size(&self, width: u32, height: u32) -> (u32, u32) {
        let (w, rows) = self.layout(width);
        (w, height + ROW_HEIGHT * rows.len() as u32)
    }

    /// Draws the legend over `img` from row `top` down (the rest of the image, whiter than any
    /// pixel of the map itself, is the legend's background).
    pub(crate) fn draw(&self, img: &mut RgbaImage, top: u32) {
        let (_, rows) = self.layout(img.width());
        for y in top..img.height() {
            for x in 0..img.width() {
                img.put_pixel(x, y, BACKGROUND);
            }
        }
        for (i, row) in rows.iter().enumerate() {
            let y = top + i as u32 * ROW_HEIGHT;
            let swatch_y = y + (ROW_HEIGHT - SWATCH) / 2;
            let text_y = y + (ROW_HEIGHT - GLYPH_H) / 2;
            for (x, block) in row {
                match block {
                    Block::Swatch(a, b, words) => {
                        for dx in 0..SWATCH {
                            let p = if dx < SWATCH / 2 { *a } else { *b };
                            for dy in 0..SWATCH {
                                put(img, x + dx, swatch_y + dy, p);
                            }
                        }
                        draw_text(img, x + SWATCH + SPACE, text_y, words);
                    }
                    Block::Ramp(lo, hi, ramp, f) => {
                        draw_text(img, *x, text_y, lo);
                        let rx = x + text_width(lo) + SPACE;
                        for dx in 0..*ramp {
                            let p = f(dx as f32 / (ramp - 1) as f32);
                            for dy in 0..SWATCH {
                                put(img, rx + dx, swatch_y + dy, p);
                            }
                        }
                        draw_text(img, rx + ramp + SPACE, text_y, hi);
                    }
                }
            }
        }
    }
}

/// Where `text` is drawn in `img` (ink exactly where its glyphs have it, in their 5×7 boxes),
/// the top-left corner of the first match.
#[cfg(test)]
pub(crate) fn find_text(img: &RgbaImage, text: &str) -> Option<(u32, u32)> {
    let w = text_width(text);
    let (iw, ih) = img.dimensions();
    if w == 0 || w > iw || GLYPH_H > ih {
        return None;
    }
    let mut want = RgbaImage::from_pixel(w, GLYPH_H, BACKGROUND);
    draw_text(&mut want, 0, 0, text);
    (0..=ih - GLYPH_H)
        .flat_map(|y| (0..=iw - w).map(move |x| (x, y)))
        .find(|&(x, y)| {
            want.enumerate_pixels().all(|(dx, dy, p)| {
                let ink = img.get_pixel(x + dx, y + dy) == &INK;
                // Gaps between glyphs may hold anything but ink.
                ink == (p == &INK)
            })
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_drawn_character_has_a_glyph() {
        for c in "0123456789-mask".chars() {
            assert!(glyph(c).is_some(), "{c}");
        }
        // Digits are told apart by their bitmaps.
        let digits: Vec<[u8; 7]> = ('0'..='9').filter_map(glyph).collect();
        for (i, a) in digits.iter().enumerate() {
            assert!(digits[i + 1..].iter().all(|b| a != b), "digit {i}");
        }
        assert_eq!(text_width("21"), 11);
        assert_eq!(text_width(""), 0);
    }

    #[test]
    fn text_is_ink_on_the_background() {
        let mut img = RgbaImage::from_pixel(20, 9, BACKGROUND);
        draw_text(&mut img, 1, 1, "7");
        // The top bar of a 7, and nothing at its bottom right.
        assert!((1..6).all(|x| img.get_pixel(x, 1) == &INK));
        assert_eq!(img.get_pixel(5, 7), &BACKGROUND);
        // Clipped at the edge, no panic.
        draw_text(&mut img, 18, 5, "88");
    }
}
