//! `facevo rig check -o check.png`: the rest pose rendered by the GPU renderer with the rig
//! drawn over it — mask as a red tint on the skin, lid-weighted vertices blue, P² green dots,
//! anchors blue squares and the 10 key points as numbered yellow discs.

use super::Rig;
use crate::render::{Camera, RenderError, RenderSettings, Renderer};
use font8x8::UnicodeFonts;
use glam::{Vec3, Vec4Swizzles};

/// Renders the overlay at `size`×`size` pixels (sRGB RGBA, straight alpha).
pub fn overlay(rig: &Rig, size: u32) -> Result<image::RgbaImage, RenderError> {
    let mut mesh = rig.mesh.clone();
    for (i, c) in mesh.colors.iter_mut().enumerate() {
        let lid = rig.eyes[0].lid_weights[i].max(rig.eyes[1].lid_weights[i]);
        let tint = if lid > 0.0 {
            ([0.05, 0.15, 0.9], 0.6 * lid)
        } else {
            ([0.9, 0.05, 0.03], 0.55 * rig.mask[i])
        };
        for (channel, target) in c.iter_mut().zip(tint.0) {
            *channel += (target - *channel) * tint.1;
        }
    }
    let settings = RenderSettings {
        width: size,
        height: size,
        background: [27, 27, 27, 255],
        ..RenderSettings::default()
    };
    let camera = Camera::from_hint(&rig.camera);
    let frame = Renderer::new(settings)?.render_mesh(&mesh, &camera)?;
    let mut image = image::RgbaImage::from_raw(frame.width, frame.height, frame.rgba)
        .ok_or_else(|| RenderError::Readback("frame size mismatch".into()))?;
    let clip = camera.projection(1.0) * camera.view();
    let to_px = |p: Vec3| {
        let c = clip * p.extend(1.0);
        let ndc = c.xyz() / c.w;
        (
            ((ndc.x + 1.0) * 0.5 * size as f32) as i32,
            ((1.0 - ndc.y) * 0.5 * size as f32) as i32,
        )
    };
    for a in &rig.anchors {
        square(&mut image, to_px(*a), 3, [74, 163, 255, 255]);
    }
    for c in &rig.controls {
        disc(&mut image, to_px(*c), 2, [61, 220, 132, 255]);
    }
    for (k, kp) in rig.key_points.iter().enumerate() {
        let (x, y) = to_px(kp.position);
        disc(&mut image, (x, y), 4, [0, 0, 0, 255]);
        disc(&mut image, (x, y), 3, [255, 212, 0, 255]);
        text(
            &mut image,
            x + 5,
            y - 12,
            &(k + 1).to_string(),
            [255, 212, 0, 255],
        );
    }
    Ok(image)
}

fn put(image: &mut image::RgbaImage, x: i32, y: i32, rgba: [u8; 4]) {
    if x >= 0 && y >= 0 && (x as u32) < image.width() && (y as u32) < image.height() {
        image.put_pixel(x as u32, y as u32, image::Rgba(rgba));
    }
}

fn disc(image: &mut image::RgbaImage, (cx, cy): (i32, i32), r: i32, rgba: [u8; 4]) {
    for dy in -r..=r {
        for dx in -r..=r {
            if dx * dx + dy * dy <= r * r {
                put(image, cx + dx, cy + dy, rgba);
            }
        }
    }
}

fn square(image: &mut image::RgbaImage, (cx, cy): (i32, i32), r: i32, rgba: [u8; 4]) {
    for dy in -r..=r {
        for dx in -r..=r {
            put(image, cx + dx, cy + dy, rgba);
        }
    }
}

/// 8×8 bitmap text, with a one-pixel dark outline for legibility.
fn text(image: &mut image::RgbaImage, x: i32, y: i32, s: &str, rgba: [u8; 4]) {
    for (i, ch) in s.chars().enumerate() {
        let Some(glyph) = font8x8::BASIC_FONTS.get(ch) else {
            continue;
        };
        let ox = x + 8 * i as i32;
        for pass in 0..2 {
            for (row, bits) in glyph.iter().enumerate() {
                for col in 0..8 {
                    if bits & (1 << col) == 0 {
                        continue;
                    }
                    let (px, py) = (ox + col, y + row as i32);
                    if pass == 0 {
                        square(image, (px, py), 1, [0, 0, 0, 255]);
                    } else {
                        put(image, px, py, rgba);
                    }
                }
            }
        }
    }
}
