//! PNG frames: 8-bit sRGB RGBA, one file per frame named `frame_0000.png`, `frame_0001.png`, …

use super::{check_frame, rgba8_png_encoder, EncodeError};
use crate::frame::Frame;
use std::io::Write;

/// File name of frame `index` in a PNG sequence (`ID/frame_0000.png`).
pub fn png_sequence_name(index: usize) -> String {
    format!("frame_{index:04}.png")
}

/// Encodes `frame` as an 8-bit sRGB RGBA PNG.
pub fn encode_png<W: Write>(frame: &Frame, out: W) -> Result<(), EncodeError> {
    check_frame("PNG", 0, frame)?;
    let mut writer = rgba8_png_encoder(out, frame.width, frame.height).write_header()?;
    writer.write_image_data(&frame.rgba)?;
    writer.finish()?;
    Ok(())
}

/// [`encode_png`] into a byte vector.
pub fn png_bytes(frame: &Frame) -> Result<Vec<u8>, EncodeError> {
    let mut out = Vec::new();
    encode_png(frame, &mut out)?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn png_round_trips_the_rgba_bytes() {
        let frame = Frame {
            width: 3,
            height: 2,
            rgba: (0..24).map(|i| (i * 10) as u8).collect(),
            depth: None,
        };
        let bytes = png_bytes(&frame).unwrap();
        let back = image::load_from_memory(&bytes).unwrap().to_rgba8();
        assert_eq!(back.dimensions(), (3, 2));
        assert_eq!(back.into_raw(), frame.rgba);
        assert_eq!(png_sequence_name(7), "frame_0007.png");
    }

    #[test]
    fn png_and_apng_declare_srgb() {
        let frame = Frame {
            width: 2,
            height: 2,
            rgba: vec![200; 16],
            depth: None,
        };
        let animation = crate::encode::apng_bytes(&[frame.clone(), frame.clone()], 10.0).unwrap();
        for bytes in [png_bytes(&frame).unwrap(), animation] {
            let reader = ::png::Decoder::new(std::io::Cursor::new(bytes))
                .read_info()
                .unwrap();
            assert_eq!(
                reader.info().srgb,
                Some(::png::SrgbRenderingIntent::Perceptual)
            );
        }
    }

    #[test]
    fn a_short_buffer_is_an_error() {
        let frame = Frame {
            width: 3,
            height: 2,
            rgba: vec![0; 5],
            depth: None,
        };
        let e = png_bytes(&frame).unwrap_err().to_string();
        assert!(e.contains("5 RGBA bytes, expected 24"), "{e}");
    }
}
