use std::sync::Arc;

use glam::{DVec2, DVec4};

use super::*;

/// A 4×2 linear texture whose texel (x, y) has red = 40 x + 10, green = 100 y.
fn ramp() -> TextureImage {
    let texels = (0..2)
        .flat_map(|y| (0..4).map(move |x| [40 * x as u8 + 10, 100 * y as u8, 0, 255]))
        .collect();
    TextureImage::new(4, 2, texels, ColorSpace::Linear)
}

fn map(image: TextureImage, sampler: Sampler) -> TextureMap {
    TextureMap {
        sampler,
        ..TextureMap::new(Arc::new(image), "test")
    }
}

fn close(a: DVec4, b: DVec4) {
    assert!((a - b).abs().max_element() < 1e-9, "{a} vs {b}");
}

#[test]
fn wraps_texel_indices() {
    let n = 4;
    let repeat: Vec<u32> = (-5..9).map(|i| Wrap::Repeat.texel(i, n)).collect();
    assert_eq!(repeat, [3, 0, 1, 2, 3, 0, 1, 2, 3, 0, 1, 2, 3, 0]);
    let mirror: Vec<u32> = (-5..9).map(|i| Wrap::MirroredRepeat.texel(i, n)).collect();
    assert_eq!(mirror, [3, 3, 2, 1, 0, 0, 1, 2, 3, 3, 2, 1, 0, 0]);
    let clamp: Vec<u32> = (-2..6).map(|i| Wrap::ClampToEdge.texel(i, n)).collect();
    assert_eq!(clamp, [0, 0, 0, 1, 2, 3, 3, 3]);
}

#[test]
fn nearest_and_bilinear_follow_texel_centres() {
    let nearest = Sampler {
        mag: Filter::Nearest,
        ..Sampler::default()
    };
    let m = map(ramp(), nearest);
    // u = 0.3 lies in texel 1 (0.25..0.5), v = 0.7 in row 1.
    close(
        sample(&m, DVec2::new(0.3, 0.7), 0.0),
        DVec4::new(50.0 / 255.0, 100.0 / 255.0, 0.0, 1.0),
    );
    let m = map(ramp(), Sampler::default());
    // At a texel centre bilinear is that texel; halfway between two centres, their mean.
    close(
        sample(&m, DVec2::new(0.375, 0.25), 0.0),
        DVec4::new(50.0 / 255.0, 0.0, 0.0, 1.0),
    );
    close(
        sample(&m, DVec2::new(0.5, 0.5), 0.0),
        DVec4::new(70.0 / 255.0, 50.0 / 255.0, 0.0, 1.0),
    );
    // Repeat: left of the first centre blends with the last column.
    close(
        sample(&m, DVec2::new(0.0, 0.25), 0.0),
        DVec4::new(((10.0 + 130.0) / 2.0) / 255.0, 0.0, 0.0, 1.0),
    );
}

#[test]
fn srgb_texels_are_decoded_before_filtering() {
    let image = TextureImage::new(
        2,
        1,
        vec![[0, 0, 0, 255], [255, 255, 255, 255]],
        ColorSpace::Srgb,
    );
    let m = map(
        image,
        Sampler {
            wrap_u: Wrap::ClampToEdge,
            ..Sampler::default()
        },
    );
    // Halfway: the mean of the linear values (0.5), not of the stored bytes (0.214 linear).
    close(
        sample(&m, DVec2::new(0.5, 0.5), 0.0),
        DVec4::new(0.5, 0.5, 0.5, 1.0),
    );
    assert!((ColorSpace::Srgb.decode(188) - 0.5).abs() < 0.003);
    for v in 0..=255u8 {
        assert_eq!(ColorSpace::Srgb.encode(ColorSpace::Srgb.decode(v)), v);
    }
}

#[test]
fn mip_chain_halves_in_linear_space() {
    let image = TextureImage::new(
        4,
        2,
        vec![
            [0, 0, 0, 255],
            [255, 255, 255, 255],
            [0, 0, 0, 255],
            [255, 255, 255, 255],
        ]
        .into_iter()
        .cycle()
        .take(8)
        .collect(),
        ColorSpace::Srgb,
    );
    let sizes: Vec<(u32, u32)> = image.levels.iter().map(|l| (l.width, l.height)).collect();
    assert_eq!(sizes, [(4, 2), (2, 1), (1, 1)]);
    // Black and white average to linear 0.5: sRGB 188.
    assert_eq!(image.levels[1].texels[0], [188, 188, 188, 255]);
    assert_eq!(image.levels[2].texels[0], [188, 188, 188, 255]);
    let odd = TextureImage::new(
        3,
        1,
        vec![[30, 0, 0, 255], [60, 0, 0, 255], [90, 0, 0, 255]],
        ColorSpace::Linear,
    );
    assert_eq!(odd.levels[1].texels, [[45, 0, 0, 255]]);
    assert_eq!(odd.fitted(1).levels.len(), 1);
    assert_eq!(odd.fitted(8), odd);
}

#[test]
fn levels_of_detail_choose_levels() {
    assert!(
        (lod(
            DVec2::new(1.0 / 64.0, 0.0),
            DVec2::new(0.0, 1.0 / 64.0),
            256,
            256
        ) - 2.0)
            .abs()
            < 1e-12
    );
    assert!(lod(DVec2::ZERO, DVec2::ZERO, 8, 8) < 0.0);
    let image = TextureImage::new(
        4,
        4,
        (0..16).map(|i| [i * 16, 0, 0, 255]).collect(),
        ColorSpace::Linear,
    );
    let level = |k: usize| image.levels[k].texels[0];
    let trilinear = map(image.clone(), Sampler::default());
    let uv = DVec2::new(0.5, 0.5);
    // λ = 2 is the 1×1 level exactly; λ = 1.5 halfway between levels 1 and 2.
    close(
        sample(&trilinear, uv, 2.0),
        DVec4::new(f64::from(level(2)[0]) / 255.0, 0.0, 0.0, 1.0),
    );
    let between = sample(&trilinear, uv, 1.5);
    let l1 = sample_level(&image, &Sampler::default(), 1, uv, Filter::Linear);
    let l2 = sample_level(&image, &Sampler::default(), 2, uv, Filter::Linear);
    close(between, l1.lerp(l2, 0.5));
    // Beyond the last level, the last level; without mipmaps, level 0 always.
    close(sample(&trilinear, uv, 9.0), sample(&trilinear, uv, 2.0));
    let flat = map(
        image.clone(),
        Sampler {
            mip: None,
            ..Sampler::default()
        },
    );
    close(
        sample(&flat, uv, 5.0),
        sample_level(&image, &Sampler::default(), 0, uv, Filter::Linear),
    );
    let nearest = map(
        image.clone(),
        Sampler {
            mip: Some(Filter::Nearest),
            ..Sampler::default()
        },
    );
    close(sample(&nearest, uv, 1.4), l1);
    close(sample(&nearest, uv, 1.6), l2);
}

#[test]
fn transforms_scale_rotate_then_offset() {
    let t = UvTransform {
        offset: DVec2::new(0.5, 0.0),
        rotation: std::f64::consts::FRAC_PI_2,
        scale: DVec2::new(2.0, 1.0),
    };
    // (1, 0) scaled to (2, 0), rotated a quarter turn as KHR_texture_transform defines it
    // (u' = c u + s v, v' = -s u + c v): (0, -2), then offset: (0.5, -2).
    let p = t.apply(DVec2::new(1.0, 0.0));
    assert!((p - DVec2::new(0.5, -2.0)).length() < 1e-12, "{p}");
    assert!(UvTransform::IDENTITY.is_identity());
    assert_eq!(
        UvTransform::IDENTITY.apply(DVec2::new(0.3, 0.7)),
        DVec2::new(0.3, 0.7)
    );
}

#[test]
fn decoding_is_bounded_and_names_the_file() {
    // A PNG header declaring 100 000 × 100 000 texels: refused from the header.
    let mut png = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut png, 1, 1);
        encoder.set_color(png::ColorType::Rgb);
        let mut writer = encoder.write_header().unwrap();
        writer.write_image_data(&[1, 2, 3]).unwrap();
    }
    // IHDR width and height live at bytes 16..24.
    png[16..20].copy_from_slice(&100_000u32.to_be_bytes());
    png[20..24].copy_from_slice(&100_000u32.to_be_bytes());
    let crc = crc32(&png[12..29]);
    png[29..33].copy_from_slice(&crc.to_be_bytes());
    let err = decode(&png, ColorSpace::Srgb, 1 << 26, "huge.png").unwrap_err();
    assert!(matches!(err, TextureError::TooLarge { .. }), "{err}");
    assert!(err.to_string().contains("huge.png"));
    let err = decode(b"GIF89a....", ColorSpace::Srgb, 1 << 26, "x.gif").unwrap_err();
    assert!(matches!(err, TextureError::Format { .. }), "{err}");
    let err = decode(&png[..30], ColorSpace::Srgb, 1 << 26, "cut.png").unwrap_err();
    assert!(err.to_string().contains("cut.png"), "{err}");
}

#[cfg(feature = "jpeg")]
#[test]
fn decodes_every_channel_layout() {
    let encode = |color: png::ColorType, depth: png::BitDepth, data: &[u8]| {
        let mut out = Vec::new();
        let mut encoder = png::Encoder::new(&mut out, 1, 1);
        encoder.set_color(color);
        encoder.set_depth(depth);
        encoder
            .write_header()
            .unwrap()
            .write_image_data(data)
            .unwrap();
        out
    };
    let cases = [
        (
            encode(png::ColorType::Grayscale, png::BitDepth::Eight, &[100]),
            [100, 100, 100, 255],
        ),
        (
            encode(
                png::ColorType::GrayscaleAlpha,
                png::BitDepth::Eight,
                &[100, 50],
            ),
            [100, 100, 100, 50],
        ),
        (
            encode(png::ColorType::Rgb, png::BitDepth::Eight, &[1, 2, 3]),
            [1, 2, 3, 255],
        ),
        (
            encode(png::ColorType::Rgba, png::BitDepth::Eight, &[1, 2, 3, 4]),
            [1, 2, 3, 4],
        ),
        (
            encode(
                png::ColorType::Rgb,
                png::BitDepth::Sixteen,
                &[0x80, 0xff, 0, 0, 0xff, 0xff],
            ),
            [128, 0, 255, 255],
        ),
    ];
    for (bytes, want) in cases {
        let t = decode(&bytes, ColorSpace::Linear, 16, "t.png").unwrap();
        assert_eq!(t.levels[0].texels, [want]);
    }
    let mut jpeg = Vec::new();
    ::image::RgbImage::from_pixel(8, 8, ::image::Rgb([200, 100, 50]))
        .write_to(
            &mut std::io::Cursor::new(&mut jpeg),
            ::image::ImageFormat::Jpeg,
        )
        .unwrap();
    let t = decode(&jpeg, ColorSpace::Srgb, 64, "t.jpg").unwrap();
    let [r, g, b, a] = t.levels[0].texels[0];
    assert!(r.abs_diff(200) <= 3 && g.abs_diff(100) <= 3 && b.abs_diff(50) <= 3 && a == 255);
}

/// PNG's CRC-32 (ISO 3309), to keep the edited header valid.
fn crc32(bytes: &[u8]) -> u32 {
    let mut crc = 0xffff_ffffu32;
    for &b in bytes {
        crc ^= u32::from(b);
        for _ in 0..8 {
            crc = if crc & 1 == 1 {
                (crc >> 1) ^ 0xedb8_8320
            } else {
                crc >> 1
            };
        }
    }
    !crc
}
