//! Animated GIF: one global palette, delta frames, endless loop (SPEC §3: GIFs loop forever).
//!
//! After the first frame, each frame holds only the rectangle of pixels whose palette index
//! changed; inside it, unchanged pixels are transparent over the previous frame (disposal
//! Keep), which leaves long runs for LZW. A frame with no change becomes a 1×1 transparent frame,
//! so the frame count and delays always match the animation. Output is a pure function of the
//! input frames and options: identical input gives identical bytes. Alpha is not encoded (GIF
//! has 1-bit transparency, used here for deltas); use PNG or EXR for transparency.

use super::anim::{changed_rect, check_fps, check_frames, frame_ticks, Rect};
use super::palette::Palette;
use super::EncodeError;
use crate::frame::Frame;
use std::borrow::Cow;
use std::io::Write;

/// GIF settings.
#[derive(Clone, Debug, PartialEq)]
pub struct GifOptions {
    /// Frames per second, in (0, 50] (SPEC §3 default 20). GIF delays are whole centiseconds, so
    /// frame k lasts `round(100 (k+1) / fps) - round(100 k / fps)` and the total stays exact.
    pub fps: f32,
    /// What a GIF, which has no alpha, shows where a frame is transparent or partly so: the
    /// background the frames were rendered over (sRGB RGBA; shown opaque, [`Frame::over`]).
    pub matte: [u8; 4],
}

impl Default for GifOptions {
    fn default() -> Self {
        GifOptions::at_fps(20.0)
    }
}

impl GifOptions {
    /// `fps` over a white matte (the matte matters only for frames with alpha).
    pub fn at_fps(fps: f32) -> Self {
        GifOptions {
            fps,
            matte: [255; 4],
        }
    }
}

/// The widest and tallest GIF: its sizes are 16-bit.
pub const GIF_MAX_SIDE: u32 = u16::MAX as u32;

/// Delay of frame `k` in centiseconds.
fn delay_cs(k: usize, fps: f32) -> u16 {
    frame_ticks(k, fps, 100).min(u16::MAX as u32) as u16
}

/// Encodes `frames` (all the same size) as a looping GIF into `out`.
pub fn encode_gif<W: Write>(
    frames: &[Frame],
    options: &GifOptions,
    out: W,
) -> Result<(), EncodeError> {
    let (w, h) = check_frames("GIF", frames)?;
    check_fps("GIF", options.fps, 50.0)?;
    if w > GIF_MAX_SIDE || h > GIF_MAX_SIDE {
        return Err(EncodeError::Input {
            format: "GIF",
            problem: format!("{w}x{h} exceeds GIF's {GIF_MAX_SIDE} pixels a side"),
        });
    }
    let flat: Vec<Frame>;
    let frames = if frames
        .iter()
        .any(|f| f.rgba.chunks_exact(4).any(|p| p[3] < 255))
    {
        flat = frames
            .iter()
            .map(|f| f.over(options.matte).into_owned())
            .collect();
        &flat[..]
    } else {
        frames
    };
    let palette = Palette::of_frames(frames);
    let transparent = palette.rgb.len() as u8;
    let mut encoder = gif::Encoder::new(out, w as u16, h as u16, &palette.flat(1))?;
    encoder.set_repeat(gif::Repeat::Infinite)?;
    let width = w as usize;
    let mut shown: Vec<u8> = Vec::new();
    for (k, f) in frames.iter().enumerate() {
        let mut frame = gif::Frame {
            delay: delay_cs(k, options.fps),
            dispose: gif::DisposalMethod::Keep,
            transparent: Some(transparent),
            ..Default::default()
        };
        // A repeated image (a held pose) changes nothing: no need to map its pixels again.
        if k > 0 && f.rgba == frames[k - 1].rgba {
            unchanged(&mut frame, transparent);
            encoder.write_frame(&frame)?;
            continue;
        }
        let cur = palette.indices(f);
        if k == 0 {
            frame.width = w as u16;
            frame.height = h as u16;
            frame.buffer = Cow::Borrowed(&cur);
            encoder.write_frame(&frame)?;
        } else {
            match changed_rect(&shown, &cur, width) {
                None => unchanged(&mut frame, transparent),
                Some(Rect {
                    left,
                    top,
                    width: rw,
                    height: rh,
                }) => {
                    let mut buffer = Vec::with_capacity(rw * rh);
                    for y in top..top + rh {
                        let row = y * width + left..y * width + left + rw;
                        buffer.extend(shown[row.clone()].iter().zip(&cur[row]).map(|(&a, &b)| {
                            if a == b {
                                transparent
                            } else {
                                b
                            }
                        }));
                    }
                    frame.left = left as u16;
                    frame.top = top as u16;
                    frame.width = rw as u16;
                    frame.height = rh as u16;
                    frame.buffer = Cow::Owned(buffer);
                }
            }
            encoder.write_frame(&frame)?;
        }
        shown = cur;
    }
    encoder.into_inner()?;
    Ok(())
}

/// Makes `frame` the 1×1 transparent frame that stands for "no change" (kept so that frame
/// count and delays match the animation).
fn unchanged(frame: &mut gif::Frame, transparent: u8) {
    frame.width = 1;
    frame.height = 1;
    frame.buffer = Cow::Owned(vec![transparent]);
}

/// [`encode_gif`] into a byte vector.
pub fn gif_bytes(frames: &[Frame], options: &GifOptions) -> Result<Vec<u8>, EncodeError> {
    let mut out = Vec::new();
    encode_gif(frames, options, &mut out)?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::super::anim::tests::square_at;
    use super::*;

    #[test]
    fn decoded_frames_equal_the_input_with_delays_and_endless_loop() {
        let input = vec![
            square_at(1, 1),
            square_at(5, 4),
            square_at(5, 4),
            square_at(12, 8),
        ];
        let bytes = gif_bytes(&input, &GifOptions::default()).unwrap();
        let d = crate::encode::decode_gif(&bytes).unwrap();
        assert_eq!(d.frames.len(), input.len());
        for (k, (got, want)) in d.frames.iter().zip(&input).enumerate() {
            assert_eq!(got.rgba, want.rgba, "frame {k}");
        }
        assert_eq!(d.delays_cs, vec![5; 4]);
        assert!(d.loops_forever);
    }

    #[test]
    fn identical_input_gives_identical_bytes() {
        let input = vec![square_at(0, 0), square_at(3, 3)];
        let a = gif_bytes(&input, &GifOptions::at_fps(12.5)).unwrap();
        let b = gif_bytes(&input, &GifOptions::at_fps(12.5)).unwrap();
        assert_eq!(a, b);
    }

    #[test]
    fn bad_input_is_named() {
        let e = gif_bytes(&[], &GifOptions::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("no frames"), "{e}");
        let mut small = square_at(0, 0);
        small.width = 8;
        let e = gif_bytes(&[square_at(0, 0), small], &GifOptions::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("frame 1"), "{e}");
        let e = gif_bytes(&[square_at(0, 0)], &GifOptions::at_fps(0.0))
            .unwrap_err()
            .to_string();
        assert!(e.contains("fps 0"), "{e}");
    }
}
