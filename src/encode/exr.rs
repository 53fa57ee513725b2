//! OpenEXR frames for compositing: one single-part file per frame holding the colour layer as
//! channels R, G, B, A (half float, linear light, alpha premultiplied as EXR expects) and, when
//! the frame has depth, the depth layer as channel Z (32-bit float, view distance in model
//! units, +∞ on background). Compositors (Nuke, Blender, Natron) read Z from the main part.

use super::{check_frame, EncodeError};
use crate::frame::srgb8_to_linear;
use crate::frame::Frame;
use exr::prelude::*;
use std::io::{Cursor, Seek, Write};

/// Encodes `frame` as an EXR into `out` (EXR needs a seekable writer).
pub fn encode_exr<W: Write + Seek>(frame: &Frame, out: W) -> std::result::Result<(), EncodeError> {
    check_frame("EXR", 0, frame)?;
    let alpha = |p: &[u8]| p[3] as f32 / 255.0;
    let color = |k: usize| {
        frame
            .rgba
            .chunks_exact(4)
            .map(|p| f16::from_f32(srgb8_to_linear(p[k]) * alpha(p)))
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exr_holds_linear_rgba_and_depth() {
        let frame = Frame {
            width: 2,
            height: 1,
            rgba: vec![255, 188, 0, 255, 10, 20, 30, 255],
            depth: Some(vec![12.5, f32::INFINITY]),
        };
        let bytes = exr_bytes(&frame).unwrap();
        let image = read()
            .no_deep_data()
            .largest_resolution_level()
            .all_channels()
            .all_layers()
            .all_attributes()
            .from_buffered(Cursor::new(bytes))
            .unwrap();
        let layer: &Layer<AnyChannels<FlatSamples>> = &image.layer_data[0];
        let find = |name: &str| {
            layer
                .channel_data
                .list
                .iter()
                .find(|c| c.name == *name)
                .unwrap_or_else(|| panic!("channel {name}"))
        };
        let r = find("R").sample_data.value_by_flat_index(0).to_f32();
        let g = find("G").sample_data.value_by_flat_index(0).to_f32();
        assert!((r - 1.0).abs() < 1e-3 && (g - 0.5).abs() < 0.01, "{r} {g}");
        let z = &find("Z").sample_data;
        assert!(matches!(z, FlatSamples::F32(_)));
        assert_eq!(z.value_by_flat_index(0).to_f32(), 12.5);
        assert!(z.value_by_flat_index(1).to_f32().is_infinite());
    }
}
