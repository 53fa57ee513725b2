//! Readback layout: images copied into a mappable buffer with rows padded to 256 bytes
//! (`COPY_BYTES_PER_ROW_ALIGNMENT`, on every width, not only odd ones), stripped on the CPU.

use crate::frame::Frame;

/// Bytes per texel of both read-back formats (`Rgba8UnormSrgb`, `R32Float`).
const BYTES_PER_TEXEL: u32 = 4;

/// Row pitch in a readback buffer: `width * 4` rounded up to the copy alignment.
pub(super) fn padded_row_bytes(width: u32) -> u32 {
    let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    (width * BYTES_PER_TEXEL).div_ceil(align) * align
}

/// Bytes of one padded `width × height` image in a readback buffer.
pub(super) fn image_bytes(width: u32, height: u32) -> u64 {
    padded_row_bytes(width) as u64 * height as u64
}

/// Records a copy of the whole single-layer `texture` into `buffer` at `offset`.
pub(super) fn copy_image(
    encoder: &mut wgpu::CommandEncoder,
    texture: &wgpu::Texture,
    buffer: &wgpu::Buffer,
    offset: u64,
) {
    let (width, height) = (texture.width(), texture.height());
    encoder.copy_texture_to_buffer(
        wgpu::TexelCopyTextureInfo {
            texture,
            mip_level: 0,
            origin: wgpu::Origin3d::ZERO,
            aspect: wgpu::TextureAspect::All,
        },
        wgpu::TexelCopyBufferInfo {
            buffer,
            layout: wgpu::TexelCopyBufferLayout {
                offset,
                bytes_per_row: Some(padded_row_bytes(width)),
                rows_per_image: Some(height),
            },
        },
        wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
    );
}

/// The unpadded rows of the padded image at `offset` in `data`.
fn rows(data: &[u8], offset: usize, width: u32, height: u32) -> impl Iterator<Item = &[u8]> {
    let pitch = padded_row_bytes(width) as usize;
    let row = (width * BYTES_PER_TEXEL) as usize;
    data[offset..offset + pitch * height as usize]
        .chunks_exact(pitch)
        .map(move |r| &r[..row])
}

/// The frame whose colour image is at `color_offset` in `data` and, if given, whose view-depth
/// image is at `depth_offset`. Depth 0 is the clear value and becomes `f32::INFINITY`. Over a
/// translucent `background` the colours are un-blended ([`unblend`]).
pub(super) fn unpack_frame(
    data: &[u8],
    width: u32,
    height: u32,
    color_offset: usize,
    depth_offset: Option<usize>,
    background: [u8; 4],
) -> Frame {
    let mut rgba: Vec<u8> = rows(data, color_offset, width, height)
        .flatten()
        .copied()
        .collect();
    if background[3] < 255 {
        unblend(&mut rgba, background);
    }
    let depth = depth_offset.map(|offset| {
        rows(data, offset, width, height)
            .flat_map(|r| r.chunks_exact(4))
            .map(|b| match f32::from_le_bytes([b[0], b[1], b[2], b[3]]) {
                d if d > 0.0 => d,
                _ => f32::INFINITY,
            })
            .collect()
    });
    Frame {
        width,
        height,
        rgba,
        depth,
    }
}

/// Takes the background's colour out of pixels drawn over a translucent `background`.
///
/// The resolve averages samples in linear light, so a pixel where the head covers a share `a`
/// holds colour `a·c + (1 − a)·bg` and alpha `A = a + (1 − a)·bg_a`. Its straight colour (what
/// [`Frame::rgba`] holds) is the premultiplied one, `a·c + (1 − a)·bg_a·bg =
/// colour − (1 − A)·bg`, over `A`; a fully transparent pixel is black.
fn unblend(rgba: &mut [u8], background: [u8; 4]) {
    use crate::frame::{linear_to_srgb, srgb8_to_linear};
    let bg = [0, 1, 2].map(|k| srgb8_to_linear(background[k]));
    for p in rgba.chunks_exact_mut(4).filter(|p| p[3] < 255) {
        let alpha = f32::from(p[3]) / 255.0;
        for k in 0..3 {
            p[k] = match alpha > 0.0 {
                true => {
                    let premultiplied = srgb8_to_linear(p[k]) - (1.0 - alpha) * bg[k];
                    let straight = (premultiplied / alpha).clamp(0.0, 1.0);
                    (linear_to_srgb(straight) * 255.0).round() as u8
                }
                false => 0,
            };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frame::{linear_to_srgb, srgb8_to_linear};

    /// A pixel as the resolve gives it: a share `a` of linear grey `c` over `bg`.
    fn drawn_over(c: f32, a: f32, bg: [u8; 4]) -> [u8; 4] {
        let over = |k: usize| {
            let v = a * c + (1.0 - a) * srgb8_to_linear(bg[k]);
            (linear_to_srgb(v) * 255.0).round() as u8
        };
        let alpha = a + (1.0 - a) * f32::from(bg[3]) / 255.0;
        [over(0), over(1), over(2), (alpha * 255.0).round() as u8]
    }

    #[test]
    fn an_edge_over_a_transparent_background_keeps_only_the_heads_colour() {
        // Half coverage of linear 0.6 grey: straight 0.6 (sRGB 203) whatever the colour of a
        // fully transparent background, and alpha 128.
        for bg in [[0, 0, 0, 0], [255, 255, 255, 0], [255, 0, 0, 0]] {
            let mut p = drawn_over(0.6, 0.5, bg);
            unblend(&mut p, bg);
            for k in 0..3 {
                assert!(p[k].abs_diff(203) <= 2, "{p:?} over {bg:?}");
            }
            assert_eq!(p[3], 128);
        }
        // Half transparent red: its share stays. Premultiplied red 0.3 + 0.5·(128/255) = 0.551,
        // green 0.3, alpha 0.751: straight red 0.734 (sRGB 223), green 0.4 (sRGB 170).
        let bg = [255, 0, 0, 128];
        let mut p = drawn_over(0.6, 0.5, bg);
        unblend(&mut p, bg);
        assert!(p[0].abs_diff(223) <= 2 && p[1].abs_diff(170) <= 2, "{p:?}");
        // Background alone: transparent black; opaque pixels unchanged.
        let mut p = [[12, 34, 56, 0], [200, 100, 50, 255]].concat();
        unblend(&mut p, [12, 34, 56, 0]);
        assert_eq!(p, [0, 0, 0, 0, 200, 100, 50, 255]);
    }

    #[test]
    fn rows_are_padded_to_the_copy_alignment() {
        assert_eq!(padded_row_bytes(64), 256);
        assert_eq!(padded_row_bytes(65), 512);
        assert_eq!(padded_row_bytes(100), 512);
        assert_eq!(padded_row_bytes(1), 256);
        assert_eq!(image_bytes(3, 2), 512);
    }

    #[test]
    fn padding_is_stripped_and_background_depth_is_infinite() {
        // A 3×2 image: rows of 12 bytes padded to 256, then its depth image.
        let mut data = vec![0xEEu8; 1024];
        for y in 0..2 {
            for b in 0..12 {
                data[y * 256 + b] = (y * 12 + b) as u8;
            }
        }
        for (i, d) in [1.5f32, 0.0, 2.0, 3.0, 0.0, 4.0].iter().enumerate() {
            let at = 512 + (i / 3) * 256 + (i % 3) * 4;
            data[at..at + 4].copy_from_slice(&d.to_le_bytes());
        }
        let f = unpack_frame(&data, 3, 2, 0, Some(512), [0, 0, 0, 255]);
        assert_eq!(f.rgba, (0..24).collect::<Vec<u8>>());
        let depth = f.depth.unwrap();
        assert_eq!(depth[0], 1.5);
        assert!(depth[1].is_infinite() && depth[4].is_infinite());
        assert_eq!(depth[5], 4.0);
    }
}
