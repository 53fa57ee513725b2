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
/// image is at `depth_offset`. Depth 0 is the clear value and becomes `f32::INFINITY`.
pub(super) fn unpack_frame(
    data: &[u8],
    width: u32,
    height: u32,
    color_offset: usize,
    depth_offset: Option<usize>,
) -> Frame {
    let rgba = rows(data, color_offset, width, height)
        .flatten()
        .copied()
        .collect();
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

#[cfg(test)]
mod tests {
    use super::*;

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
        let f = unpack_frame(&data, 3, 2, 0, Some(512));
        assert_eq!(f.rgba, (0..24).collect::<Vec<u8>>());
        let depth = f.depth.unwrap();
        assert_eq!(depth[0], 1.5);
        assert!(depth[1].is_infinite() && depth[4].is_infinite());
        assert_eq!(depth[5], 4.0);
    }
}
