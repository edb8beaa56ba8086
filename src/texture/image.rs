//! Decoded texels and their mip chain: [`TextureImage`].

/// How a texture's 8-bit values map to linear values.
#[non_exhaustive]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ColorSpace {
    /// sRGB-encoded colour (glTF `baseColorTexture`, MTL colour maps): decoded to linear before
    /// filtering, as an `*UnormSrgb` texture is.
    Srgb,
    /// Linear data, used as stored (v / 255).
    Linear,
}

impl ColorSpace {
    /// The linear value of the stored byte `v`.
    #[must_use]
    pub fn decode(self, v: u8) -> f64 {
        let c = f64::from(v) / 255.0;
        match self {
            ColorSpace::Linear => c,
            ColorSpace::Srgb => {
                if c <= 0.04045 {
                    c / 12.92
                } else {
                    ((c + 0.055) / 1.055).powf(2.4)
                }
            }
        }
    }

    /// The byte that stores the linear value `c` (0..1), rounded.
    #[must_use]
    pub fn encode(self, c: f64) -> u8 {
        let c = c.clamp(0.0, 1.0);
        let v = match self {
            ColorSpace::Linear => c,
            ColorSpace::Srgb => {
                if c <= 0.003_130_8 {
                    c * 12.92
                } else {
                    1.055 * c.powf(1.0 / 2.4) - 0.055
                }
            }
        };
        (v * 255.0).round() as u8
    }
}

/// One mip level: RGBA8 texels, row by row from the top (v = 0 is the top row, as glTF has it).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Level {
    /// Texels across.
    pub width: u32,
    /// Texels down.
    pub height: u32,
    /// `width * height` RGBA texels.
    pub texels: Vec<[u8; 4]>,
}

impl Level {
    /// The texel at column `x`, row `y` (both in range).
    #[must_use]
    pub fn texel(&self, x: u32, y: u32) -> [u8; 4] {
        self.texels[(y as usize) * (self.width as usize) + x as usize]
    }
}

/// A decoded texture with every mip level down to 1×1.
///
/// Level `k + 1` is level `k` halved (sizes rounded down, at least 1), each texel the mean of
/// the 2×2 (or, along an odd edge, 1×2 or 2×1) texels it covers, averaged in linear values and
/// encoded back into the image's colour space: a box filter, the same for every texture and
/// known to the reference sampler because the GPU is given these very levels.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TextureImage {
    /// How the bytes map to linear values.
    pub color: ColorSpace,
    /// Level 0 (the image) first.
    pub levels: Vec<Level>,
}

impl TextureImage {
    /// `texels` (`width * height`, row by row from the top) in `color`, with its mip chain.
    ///
    /// # Panics
    /// If `texels.len() != width * height` or a side is 0.
    #[must_use]
    pub fn new(width: u32, height: u32, texels: Vec<[u8; 4]>, color: ColorSpace) -> Self {
        assert!(width > 0 && height > 0, "a texture has at least one texel");
        assert_eq!(texels.len(), width as usize * height as usize);
        let mut levels = vec![Level {
            width,
            height,
            texels,
        }];
        while let Some(last) = levels.last() {
            if last.width == 1 && last.height == 1 {
                break;
            }
            let next = halve(last, color);
            levels.push(next);
        }
        Self { color, levels }
    }

    /// One texel of one colour.
    #[must_use]
    pub fn solid(texel: [u8; 4], color: ColorSpace) -> Self {
        Self::new(1, 1, vec![texel], color)
    }

    /// Level 0's width.
    #[must_use]
    pub fn width(&self) -> u32 {
        self.levels[0].width
    }

    /// Level 0's height.
    #[must_use]
    pub fn height(&self) -> u32 {
        self.levels[0].height
    }

    /// The image reduced (by box-filtered halving, the mip chain's own levels) until neither side
    /// exceeds `max_side`: for textures over the device's limit.
    #[must_use]
    pub fn fitted(&self, max_side: u32) -> TextureImage {
        match self
            .levels
            .iter()
            .position(|l| l.width <= max_side && l.height <= max_side)
        {
            Some(0) | None => self.clone(),
            Some(k) => TextureImage {
                color: self.color,
                levels: self.levels[k..].to_vec(),
            },
        }
    }
}

/// `level` halved, averaging linear values.
fn halve(level: &Level, color: ColorSpace) -> Level {
    let (w, h) = ((level.width / 2).max(1), (level.height / 2).max(1));
    let mut texels = Vec::with_capacity(w as usize * h as usize);
    for y in 0..h {
        for x in 0..w {
            let xs = [2 * x, (2 * x + 1).min(level.width - 1)];
            let ys = [2 * y, (2 * y + 1).min(level.height - 1)];
            let xs = if level.width == 1 { &xs[..1] } else { &xs[..] };
            let ys = if level.height == 1 { &ys[..1] } else { &ys[..] };
            let mut sum = [0.0f64; 4];
            for &sy in ys {
                for &sx in xs {
                    let t = level.texel(sx, sy);
                    for c in 0..3 {
                        sum[c] += color.decode(t[c]);
                    }
                    sum[3] += f64::from(t[3]) / 255.0;
                }
            }
            let n = (xs.len() * ys.len()) as f64;
            texels.push([
                color.encode(sum[0] / n),
                color.encode(sum[1] / n),
                color.encode(sum[2] / n),
                ColorSpace::Linear.encode(sum[3] / n),
            ]);
        }
    }
    Level {
        width: w,
        height: h,
        texels,
    }
}
