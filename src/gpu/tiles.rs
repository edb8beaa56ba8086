//! Images drawn in tiles: when an image is larger than the device's largest texture (or than a
//! tile size the caller sets), it is drawn as a grid of tiles, each with an off-centre sub-frustum
//! of the same camera ([`Viewport::clip_transform`]), so every tile pixel is the pixel the whole
//! image would have there. Tiles are drawn row band by row band, so a band can be handed to a
//! writer before the next is drawn: memory stays bounded whatever the image size.

use super::uniforms::Viewport;

/// Bytes a row band may hold before it is handed on (and the tile height that follows from it).
pub const BAND_BUDGET: u64 = 64 << 20;

/// How an image is cut into tiles.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TilePlan {
    /// The whole image.
    pub image: (u32, u32),
    /// The largest tile (edge tiles may be smaller).
    pub tile: (u32, u32),
}

impl TilePlan {
    /// Tiles at most `max_side` wide and high; with `streamed`, also at most as high as keeps a
    /// row band of the whole width within [`BAND_BUDGET`] at `bytes_per_pixel`.
    #[must_use]
    pub fn new(image: (u32, u32), max_side: u32, bytes_per_pixel: u32, streamed: bool) -> Self {
        let max_side = max_side.max(1);
        let width = image.0.min(max_side);
        let mut height = image.1.min(max_side);
        if streamed {
            let row = u64::from(image.0) * u64::from(bytes_per_pixel.max(1));
            let rows = (BAND_BUDGET / row.max(1)).clamp(1, u64::from(u32::MAX)) as u32;
            height = height.min(rows);
        }
        Self {
            image,
            tile: (width, height),
        }
    }

    /// Whether the image is one tile.
    #[must_use]
    pub fn is_whole(&self) -> bool {
        self.tile == self.image
    }

    /// The row bands: each band's first row and height.
    pub fn bands(&self) -> impl Iterator<Item = (u32, u32)> + '_ {
        let (h, th) = (self.image.1, self.tile.1);
        (0..h.div_ceil(th)).map(move |b| {
            let y = b * th;
            (y, th.min(h - y))
        })
    }

    /// The tiles of the band starting at row `y` with `height` rows, left to right.
    pub fn tiles_of_band(&self, (y, height): (u32, u32)) -> impl Iterator<Item = Viewport> + '_ {
        let (w, tw) = (self.image.0, self.tile.0);
        (0..w.div_ceil(tw)).map(move |t| {
            let x = t * tw;
            Viewport {
                image: self.image,
                origin: (x, y),
                size: (tw.min(w - x), height),
            }
        })
    }
}

/// Copies the tightly packed rows of `tile` (as the target stored them, `bpp` bytes a pixel)
/// into `band`, the tightly packed rows of the whole width from the tile's band.
pub fn place(band: &mut [u8], image_width: u32, tile: Viewport, texels: &[u8], bpp: usize) {
    let row = tile.size.0 as usize * bpp;
    let band_row = image_width as usize * bpp;
    let x = tile.origin.0 as usize * bpp;
    for (r, src) in texels.chunks_exact(row).enumerate() {
        let at = r * band_row + x;
        band[at..at + row].copy_from_slice(src);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tiles_cover_the_image_once() {
        for (image, side, streamed) in [
            ((24_000, 16_000), 16_384, true),
            ((100, 70), 32, false),
            ((100, 70), 1000, false),
            ((5, 3), 1, true),
        ] {
            let plan = TilePlan::new(image, side, 4, streamed);
            let mut covered = vec![0u8; (image.0 * image.1) as usize];
            for band in plan.bands() {
                for t in plan.tiles_of_band(band) {
                    assert!(t.size.0 <= side && t.size.1 <= side);
                    for y in t.origin.1..t.origin.1 + t.size.1 {
                        for x in t.origin.0..t.origin.0 + t.size.0 {
                            covered[(y * image.0 + x) as usize] += 1;
                        }
                    }
                }
            }
            assert!(covered.iter().all(|&c| c == 1), "{image:?} / {side}");
        }
        let huge = TilePlan::new((24_000, 16_000), 16_384, 4, true);
        assert!(u64::from(huge.tile.1) * 24_000 * 4 <= BAND_BUDGET);
        assert!(TilePlan::new((640, 480), 16_384, 4, false).is_whole());
    }

    #[test]
    fn tiles_land_in_their_columns() {
        let mut band = vec![0u8; 5 * 2];
        let tile = Viewport {
            image: (5, 2),
            origin: (3, 0),
            size: (2, 2),
        };
        place(&mut band, 5, tile, &[1, 2, 3, 4], 1);
        assert_eq!(band, [0, 0, 0, 1, 2, 0, 0, 0, 3, 4]);
    }
}
