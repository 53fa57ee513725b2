//! Animated PNG: true colour with alpha, lossless, endless loop (SPEC §3: animations loop).
//!
//! Frame 0 is the whole image; each later frame is only the rectangle of pixels that changed,
//! drawn with blend `Source` over the kept canvas (dispose `None`), so every decoded frame is
//! exactly the input frame. A frame with no change is one unchanged pixel, so the frame count
//! and delays always match the animation. Output is a pure function of the frames and fps.

use super::anim::{changed_rect, check_fps, check_frames, crop_rgba, frame_ticks, pixels, Rect};
use super::{rgba8_png_encoder, EncodeError};
use crate::frame::Frame;
use std::io::Write;

/// Highest frame rate accepted (delays are at least 1 ms).
pub const APNG_MAX_FPS: f32 = 1000.0;

/// Delay of frame `k` as APNG's fraction of a second: exactly `1/fps` for a whole fps, else
/// milliseconds that sum to the exact total.
fn delay(k: usize, fps: f32) -> (u16, u16) {
    if fps.fract() == 0.0 && fps <= u16::MAX as f32 {
        (1, fps as u16)
    } else {
        (frame_ticks(k, fps, 1000).min(u16::MAX as u32) as u16, 1000)
    }
}

/// Encodes `frames` (all the same size) as a looping 8-bit RGBA APNG into `out`.
pub fn encode_apng<W: Write>(frames: &[Frame], fps: f32, out: W) -> Result<(), EncodeError> {
    let (w, h) = check_frames("APNG", frames)?;
    check_fps("APNG", fps, APNG_MAX_FPS)?;
    let mut encoder = rgba8_png_encoder(out, w, h);
    encoder.set_animated(frames.len() as u32, 0)?;
    let mut writer = encoder.write_header()?;
    let mut shown: Vec<u32> = Vec::new();
    for (k, f) in frames.iter().enumerate() {
        let (num, den) = delay(k, fps);
        writer.set_frame_delay(num, den)?;
        if k == 0 {
            writer.set_blend_op(png::BlendOp::Source)?;
            writer.set_dispose_op(png::DisposeOp::None)?;
            writer.write_image_data(&f.rgba)?;
            shown = pixels(f);
            continue;
        }
        let cur = pixels(f);
        let rect = changed_rect(&shown, &cur, w as usize).unwrap_or(Rect {
            left: 0,
            top: 0,
            width: 1,
            height: 1,
        });
        // Shrink to 1×1 at the origin first: the crate checks size and position against each
        // other as they are set.
        writer.reset_frame_position()?;
        writer.set_frame_dimension(rect.width as u32, rect.height as u32)?;
        writer.set_frame_position(rect.left as u32, rect.top as u32)?;
        writer.write_image_data(&crop_rgba(f, rect))?;
        shown = cur;
    }
    writer.finish()?;
    Ok(())
}

/// [`encode_apng`] into a byte vector.
pub fn apng_bytes(frames: &[Frame], fps: f32) -> Result<Vec<u8>, EncodeError> {
    let mut out = Vec::new();
    encode_apng(frames, fps, &mut out)?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::super::anim::tests::square_at;
    use super::*;

    /// Every frame composited as a viewer shows it, with each frame's delay (num, den).
    fn decode(bytes: &[u8]) -> (Vec<Vec<u8>>, Vec<(u16, u16)>, u32) {
        let mut d = png::Decoder::new(std::io::Cursor::new(bytes))
            .read_info()
            .unwrap();
        let info = d.info();
        let (w, h) = (info.width as usize, info.height as usize);
        let actl = info.animation_control.unwrap();
        let mut canvas = vec![0u8; 4 * w * h];
        let (mut frames, mut delays) = (Vec::new(), Vec::new());
        let mut buf = vec![0; d.output_buffer_size().unwrap()];
        for _ in 0..actl.num_frames {
            d.next_frame(&mut buf).unwrap();
            let fc = *d.info().frame_control().unwrap();
            assert_eq!(fc.blend_op, png::BlendOp::Source);
            let (fx, fy, fw) = (
                fc.x_offset as usize,
                fc.y_offset as usize,
                fc.width as usize,
            );
            for y in 0..fc.height as usize {
                let row = &buf[4 * fw * y..4 * fw * (y + 1)];
                let at = 4 * ((fy + y) * w + fx);
                canvas[at..at + 4 * fw].copy_from_slice(row);
            }
            frames.push(canvas.clone());
            delays.push((fc.delay_num, fc.delay_den));
        }
        (frames, delays, actl.num_plays)
    }

    #[test]
    fn decoded_frames_equal_the_input_with_delays_and_endless_loop() {
        let mut moved = square_at(12, 8);
        moved.rgba[3] = 128; // alpha survives
        let input = vec![square_at(1, 1), square_at(5, 4), square_at(5, 4), moved];
        let bytes = apng_bytes(&input, 20.0).unwrap();
        let (frames, delays, plays) = decode(&bytes);
        assert_eq!(frames.len(), input.len());
        for (k, (got, want)) in frames.iter().zip(&input).enumerate() {
            assert_eq!(got, &want.rgba, "frame {k}");
        }
        assert_eq!(delays, vec![(1, 20); 4]);
        assert_eq!(plays, 0, "loops forever");
        // The image crate's decoder (another implementation of compositing) agrees.
        use image::AnimationDecoder;
        let d = image::codecs::png::PngDecoder::new(std::io::Cursor::new(&bytes)).unwrap();
        let other: Vec<_> = d
            .apng()
            .unwrap()
            .into_frames()
            .map(|f| f.unwrap())
            .collect();
        assert_eq!(other.len(), input.len());
        for (k, (got, want)) in other.iter().zip(&input).enumerate() {
            assert_eq!(got.buffer().as_raw(), &want.rgba, "frame {k}");
        }
    }

    #[test]
    fn identical_input_gives_identical_bytes_and_fractional_fps_sums_exactly() {
        let input = vec![square_at(0, 0), square_at(3, 3), square_at(6, 6)];
        let a = apng_bytes(&input, 12.5).unwrap();
        assert_eq!(a, apng_bytes(&input, 12.5).unwrap());
        let (_, delays, _) = decode(&a);
        assert!(delays.iter().all(|&(_, den)| den == 1000));
        assert_eq!(delays.iter().map(|&(n, _)| n as u32).sum::<u32>(), 240);
    }

    #[test]
    fn bad_input_is_named() {
        let e = apng_bytes(&[], 20.0).unwrap_err().to_string();
        assert!(e.contains("APNG") && e.contains("no frames"), "{e}");
        let e = apng_bytes(&[square_at(0, 0)], 0.0).unwrap_err().to_string();
        assert!(e.contains("fps 0"), "{e}");
    }
}
