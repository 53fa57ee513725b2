//! Animated WebP, lossless: each frame is compressed by `image-webp`'s VP8L encoder (a still
//! image encoder) and wrapped here in the RIFF container's animation chunks (`VP8X`, `ANIM`,
//! `ANMF`, per Google's WebP container specification).
//!
//! Frame 0 is the whole canvas; each later frame is only the rectangle that changed, widened to
//! even offsets (ANMF stores offsets halved), drawn without blending over the kept canvas, so
//! every decoded frame is exactly the input frame. A frame with no change is one unchanged
//! pixel, so the frame count and durations always match the animation. Loops forever. Output is
//! a pure function of the frames and fps.

use super::anim::{changed_rect, check_fps, check_frames, crop_rgba, frame_ticks, pixels, Rect};
use super::EncodeError;
use crate::frame::Frame;
use std::io::Write;

/// Highest frame rate accepted (durations are whole milliseconds, at least 1).
pub const WEBP_MAX_FPS: f32 = 1000.0;

/// Largest canvas side: the container stores sizes in 24 bits, VP8L in 14.
const MAX_SIDE: u32 = 1 << 14;

/// One RIFF chunk: tag, little-endian size, payload, a pad byte to an even length.
fn chunk(out: &mut Vec<u8>, tag: &[u8; 4], payload: &[u8]) {
    out.extend_from_slice(tag);
    out.extend_from_slice(&(payload.len() as u32).to_le_bytes());
    out.extend_from_slice(payload);
    if payload.len() % 2 == 1 {
        out.push(0);
    }
}

/// The low 24 bits of `v`, little-endian.
fn u24(v: u32) -> [u8; 3] {
    let b = v.to_le_bytes();
    [b[0], b[1], b[2]]
}

/// The `VP8L` payload of `rgba` (`width` × `height`) compressed losslessly; without `alpha`
/// as RGB, so the bitstream does not claim alpha the `VP8X` header does not announce (libwebp's
/// `webpinfo` rejects that).
fn vp8l(rgba: &[u8], width: u32, height: u32, alpha: bool) -> Result<Vec<u8>, EncodeError> {
    let mut still = Vec::new();
    let encoder = image_webp::WebPEncoder::new(&mut still);
    if alpha {
        encoder.encode(rgba, width, height, image_webp::ColorType::Rgba8)?;
    } else {
        let rgb: Vec<u8> = rgba
            .chunks_exact(4)
            .flat_map(|p| [p[0], p[1], p[2]])
            .collect();
        encoder.encode(&rgb, width, height, image_webp::ColorType::Rgb8)?;
    }
    // The encoder writes the simple container: "RIFF" size "WEBP" "VP8L" size payload.
    match still.get(12..16) {
        Some(b"VP8L") => {
            let len = u32::from_le_bytes(still[16..20].try_into().expect("4 bytes")) as usize;
            Ok(still[20..20 + len].to_vec())
        }
        _ => Err(EncodeError::Input {
            format: "WebP",
            problem: "image-webp wrote no VP8L chunk".into(),
        }),
    }
}

/// Encodes `frames` (all the same size) as a looping lossless animated WebP into `out`.
pub fn encode_webp<W: Write>(frames: &[Frame], fps: f32, mut out: W) -> Result<(), EncodeError> {
    let (w, h) = check_frames("WebP", frames)?;
    check_fps("WebP", fps, WEBP_MAX_FPS)?;
    if w > MAX_SIDE || h > MAX_SIDE {
        return Err(EncodeError::Input {
            format: "WebP",
            problem: format!("{w}x{h} exceeds WebP's {MAX_SIDE} pixels a side"),
        });
    }
    let alpha = frames
        .iter()
        .any(|f| f.rgba.chunks_exact(4).any(|p| p[3] != 255));
    let mut body = Vec::new();
    body.extend_from_slice(b"WEBP");
    let flags: u8 = 0b10 | if alpha { 0b1_0000 } else { 0 }; // animation, alpha
    let mut vp8x = vec![flags, 0, 0, 0];
    vp8x.extend(u24(w - 1));
    vp8x.extend(u24(h - 1));
    chunk(&mut body, b"VP8X", &vp8x);
    // Background hint (BGRA, ignored under a full first frame) and loop count 0 = forever.
    chunk(&mut body, b"ANIM", &[0, 0, 0, 0, 0, 0]);
    let mut shown: Vec<u32> = Vec::new();
    for (k, f) in frames.iter().enumerate() {
        let cur = pixels(f);
        let rect = if k == 0 {
            Rect {
                left: 0,
                top: 0,
                width: w as usize,
                height: h as usize,
            }
        } else {
            match changed_rect(&shown, &cur, w as usize) {
                Some(r) => Rect {
                    left: r.left & !1,
                    top: r.top & !1,
                    width: r.width + (r.left & 1),
                    height: r.height + (r.top & 1),
                },
                None => Rect {
                    left: 0,
                    top: 0,
                    width: 1,
                    height: 1,
                },
            }
        };
        let data = vp8l(
            &crop_rgba(f, rect),
            rect.width as u32,
            rect.height as u32,
            alpha,
        )?;
        let mut anmf = Vec::with_capacity(24 + data.len());
        anmf.extend(u24(rect.left as u32 / 2));
        anmf.extend(u24(rect.top as u32 / 2));
        anmf.extend(u24(rect.width as u32 - 1));
        anmf.extend(u24(rect.height as u32 - 1));
        anmf.extend(u24(frame_ticks(k, fps, 1000)));
        anmf.push(0b10); // do not blend, do not dispose
        chunk(&mut anmf, b"VP8L", &data);
        chunk(&mut body, b"ANMF", &anmf);
        shown = cur;
    }
    let size = u32::try_from(body.len()).map_err(|_| EncodeError::Input {
        format: "WebP",
        problem: format!("{} bytes exceed RIFF's 4 GiB", body.len()),
    })?;
    out.write_all(b"RIFF")?;
    out.write_all(&size.to_le_bytes())?;
    out.write_all(&body)?;
    Ok(())
}

/// [`encode_webp`] into a byte vector.
pub fn webp_bytes(frames: &[Frame], fps: f32) -> Result<Vec<u8>, EncodeError> {
    let mut out = Vec::new();
    encode_webp(frames, fps, &mut out)?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::super::anim::tests::square_at;
    use super::*;

    /// Frames and durations (ms) as `image-webp`'s decoder composites them.
    fn decode(bytes: &[u8]) -> (Vec<Vec<u8>>, Vec<u32>, image_webp::LoopCount) {
        let mut d = image_webp::WebPDecoder::new(std::io::Cursor::new(bytes)).unwrap();
        assert!(d.is_animated());
        let mut buf = vec![0; d.output_buffer_size().unwrap()];
        let (mut frames, mut durations) = (Vec::new(), Vec::new());
        for _ in 0..d.num_frames() {
            durations.push(d.read_frame(&mut buf).unwrap());
            frames.push(buf.clone());
        }
        (frames, durations, d.loop_count())
    }

    #[test]
    fn decoded_frames_equal_the_input_with_durations_and_endless_loop() {
        let mut moved = square_at(11, 7); // odd offsets: widened to even ones
        moved.rgba[3] = 128;
        let input = vec![square_at(1, 1), square_at(5, 4), square_at(5, 4), moved];
        let bytes = webp_bytes(&input, 20.0).unwrap();
        let (frames, durations, loops) = decode(&bytes);
        assert_eq!(frames.len(), input.len());
        for (k, (got, want)) in frames.iter().zip(&input).enumerate() {
            assert_eq!(got, &want.rgba, "frame {k}");
        }
        assert_eq!(durations, vec![50; 4]);
        assert_eq!(loops, image_webp::LoopCount::Forever);
        assert_eq!(bytes.len() % 2, 0, "RIFF chunks are padded");
        let riff = u32::from_le_bytes(bytes[4..8].try_into().unwrap()) as usize;
        assert_eq!(riff + 8, bytes.len());
    }

    #[test]
    fn identical_input_gives_identical_bytes_and_durations_sum_exactly() {
        let input = vec![square_at(0, 0), square_at(3, 3), square_at(6, 6)];
        let a = webp_bytes(&input, 30.0).unwrap();
        assert_eq!(a, webp_bytes(&input, 30.0).unwrap());
        let (_, durations, _) = decode(&a);
        assert_eq!(durations.iter().sum::<u32>(), 100);
    }

    #[test]
    fn bad_input_is_named() {
        let e = webp_bytes(&[], 20.0).unwrap_err().to_string();
        assert!(e.contains("WebP") && e.contains("no frames"), "{e}");
        let e = webp_bytes(&[square_at(0, 0)], -1.0)
            .unwrap_err()
            .to_string();
        assert!(e.contains("fps -1"), "{e}");
    }
}
