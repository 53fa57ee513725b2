//! OpenEXR frames for compositing: one single-part file per frame holding the colour layer as
//! channels R, G, B, A (half float, linear light, alpha premultiplied as EXR expects) and, when
//! the frame has depth, the depth layer as channel Z (32-bit float, view distance in model
//! units, +∞ on background). Compositors (Nuke, Blender, Natron) read Z from the main part.
//!
//! Two kinds of input: a frame with straight alpha ([`encode_exr`]: colour × alpha), and a
//! frame the renderer drew over its background ([`encode_rendered_exr`]). The renderer resolves
//! its samples in linear light over the background colour, so an edge pixel of coverage `a`
//! holds `a·c + (1 − a)·bg` (the background's alpha folded into `a`): its premultiplied colour
//! is that minus `(1 − a)·bg`, not that times `a` (which would count the coverage twice and
//! keep the background's colour in the edge, though the background itself is transparent).

use super::{check_frame, EncodeError};
use crate::frame::srgb8_to_linear;
use crate::frame::Frame;
use exr::prelude::*;
use std::io::{Cursor, Seek, Write};

/// Encodes `frame`, read as straight alpha (colour × alpha), as an EXR into `out` (EXR needs a
/// seekable writer). For frames from the renderer use [`encode_rendered_exr`].
pub fn encode_exr<W: Write + Seek>(frame: &Frame, out: W) -> std::result::Result<(), EncodeError> {
    encode(frame, |c, a, _| c * a, out)
}

/// Encodes a frame the renderer drew over `background` (8-bit sRGB RGBA, the
/// [`RenderSettings::background`](crate::render::RenderSettings::background) it rendered
/// with): premultiplied colour `c − (1 − a)·bg` in linear light, clamped to `[0, a]`, so a
/// transparent background's colour leaves no trace in the outline. Over an opaque background
/// (alpha 1 everywhere) this is the colour itself, as with [`encode_exr`].
pub fn encode_rendered_exr<W: Write + Seek>(
    frame: &Frame,
    background: [u8; 4],
    out: W,
) -> std::result::Result<(), EncodeError> {
    let bg = [0, 1, 2].map(|k| srgb8_to_linear(background[k]));
    encode(frame, |c, a, k| (c - (1.0 - a) * bg[k]).clamp(0.0, a), out)
}

/// The EXR of `frame` with premultiplied colour `premultiply(linear colour, alpha, channel)`.
fn encode<W: Write + Seek>(
    frame: &Frame,
    premultiply: impl Fn(f32, f32, usize) -> f32,
    out: W,
) -> std::result::Result<(), EncodeError> {
    check_frame("EXR", 0, frame)?;
    let alpha = |p: &[u8]| p[3] as f32 / 255.0;
    let color = |k: usize| {
        frame
            .rgba
            .chunks_exact(4)
            .map(|p| f16::from_f32(premultiply(srgb8_to_linear(p[k]), alpha(p), k)))
            .collect::<Vec<_>>()
    };
    let mut channels: SmallVec<[AnyChannel<FlatSamples>; 4]> = SmallVec::new();
    for (name, k) in [("R", 0), ("G", 1), ("B", 2)] {
        channels.push(AnyChannel::new(name, FlatSamples::F16(color(k))));
    }
    let a = frame.rgba.chunks_exact(4).map(|p| f16::from_f32(alpha(p)));
    channels.push(AnyChannel::new("A", FlatSamples::F16(a.collect())));
    if let Some(depth) = &frame.depth {
        channels.push(AnyChannel::new("Z", FlatSamples::F32(depth.clone())));
    }
    let size = (frame.width as usize, frame.height as usize);
    let layer = Layer::new(
        size,
        LayerAttributes::named("facevo"),
        Encoding::FAST_LOSSLESS,
        AnyChannels::sort(channels),
    );
    Image::from_layer(layer).write().to_buffered(out)?;
    Ok(())
}

/// [`encode_exr`] into a byte vector.
pub fn exr_bytes(frame: &Frame) -> std::result::Result<Vec<u8>, EncodeError> {
    let mut out = Cursor::new(Vec::new());
    encode_exr(frame, &mut out)?;
    Ok(out.into_inner())
}

/// [`encode_rendered_exr`] into a byte vector.
pub fn rendered_exr_bytes(
    frame: &Frame,
    background: [u8; 4],
) -> std::result::Result<Vec<u8>, EncodeError> {
    let mut out = Cursor::new(Vec::new());
    encode_rendered_exr(frame, background, &mut out)?;
    Ok(out.into_inner())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frame::linear_to_srgb;

    /// Channel `name` of an EXR's only layer, as f32.
    fn channel(bytes: &[u8], name: &str) -> Vec<f32> {
        let image = read()
            .no_deep_data()
            .largest_resolution_level()
            .all_channels()
            .all_layers()
            .all_attributes()
            .from_buffered(Cursor::new(bytes.to_vec()))
            .unwrap();
        let layer: &Layer<AnyChannels<FlatSamples>> = &image.layer_data[0];
        let c = layer
            .channel_data
            .list
            .iter()
            .find(|c| c.name == *name)
            .unwrap_or_else(|| panic!("channel {name}"));
        (0..c.sample_data.len())
            .map(|i| c.sample_data.value_by_flat_index(i).to_f32())
            .collect()
    }

    /// Two opaque pixels: orange (linear R 1, G about 0.5) and a dark blue.
    fn two_pixels(depth: Option<Vec<f32>>) -> Frame {
        Frame {
            width: 2,
            height: 1,
            rgba: vec![255, 188, 0, 255, 10, 20, 30, 255],
            depth,
        }
    }

    #[test]
    fn exr_holds_linear_rgba_and_depth() {
        let frame = two_pixels(Some(vec![12.5, f32::INFINITY]));
        let bytes = exr_bytes(&frame).unwrap();
        let (r, g) = (channel(&bytes, "R")[0], channel(&bytes, "G")[0]);
        assert!((r - 1.0).abs() < 1e-3 && (g - 0.5).abs() < 0.01, "{r} {g}");
        let z = channel(&bytes, "Z");
        assert_eq!(z[0], 12.5);
        assert!(z[1].is_infinite());
    }

    /// The renderer's edge pixel: coverage `a` of linear colour `c` resolved over `bg`.
    fn rendered_edge(c: f32, a: f32, bg: [u8; 4]) -> Frame {
        let over = |k: usize| {
            let v = a * c + (1.0 - a) * srgb8_to_linear(bg[k]);
            (linear_to_srgb(v) * 255.0).round() as u8
        };
        // The background's own alpha is folded into the pixel's: a + (1 − a)·bg_a.
        let alpha = a + (1.0 - a) * f32::from(bg[3]) / 255.0;
        Frame {
            width: 1,
            height: 1,
            rgba: vec![over(0), over(1), over(2), (alpha * 255.0).round() as u8],
            depth: None,
        }
    }

    #[test]
    fn a_rendered_edge_is_premultiplied_once_whatever_the_transparent_background() {
        // Half coverage of linear 0.6 grey: premultiplied 0.3, over any transparent background.
        for bg in [
            [0, 0, 0, 0],
            [255, 255, 255, 0],
            [255, 0, 0, 0],
            [128, 128, 128, 0],
        ] {
            let frame = rendered_edge(0.6, 0.5, bg);
            let bytes = rendered_exr_bytes(&frame, bg).unwrap();
            for name in ["R", "G", "B"] {
                let v = channel(&bytes, name)[0];
                assert!(
                    (v - 0.3).abs() < 0.006,
                    "{name} = {v} over {bg:?}: expected 0.3"
                );
            }
            let a = channel(&bytes, "A")[0];
            assert!((a - 0.5).abs() < 0.003, "A = {a}");
        }
    }

    #[test]
    fn over_a_half_transparent_background_its_share_stays_in() {
        // Half coverage of linear 0.6 grey over red at alpha 128: premultiplied
        // 0.5·0.6 + 0.5·(128/255)·bg = 0.551 red, 0.3 green and blue, alpha 0.751.
        let bg = [255, 0, 0, 128];
        let bytes = rendered_exr_bytes(&rendered_edge(0.6, 0.5, bg), bg).unwrap();
        for (name, want) in [("R", 0.551), ("G", 0.3), ("B", 0.3), ("A", 0.751)] {
            let v = channel(&bytes, name)[0];
            assert!((v - want).abs() < 0.006, "{name} = {v}: expected {want}");
        }
    }

    #[test]
    fn over_an_opaque_background_the_rendered_exr_is_the_straight_one() {
        let frame = two_pixels(None);
        let bg = [232, 234, 238, 255];
        assert_eq!(
            rendered_exr_bytes(&frame, bg).unwrap(),
            exr_bytes(&frame).unwrap()
        );
    }

    #[test]
    fn a_transparent_background_pixel_is_transparent_black() {
        let bg = [255, 0, 0, 0];
        let frame = Frame {
            width: 1,
            height: 1,
            rgba: bg.to_vec(),
            depth: None,
        };
        let bytes = rendered_exr_bytes(&frame, bg).unwrap();
        for name in ["R", "G", "B", "A"] {
            assert_eq!(channel(&bytes, name)[0], 0.0, "{name}");
        }
    }
}
