//! Animated GIF: one global palette, delta frames, endless loop (SPEC §3: GIFs loop forever).
//!
//! After the first frame, each frame holds only the rectangle of pixels whose palette index
//! changed; inside it, unchanged pixels are transparent over the previous frame (disposal
//! Keep), which leaves long runs for LZW. A frame with no change becomes a 1×1 transparent frame,
//! so the frame count and delays always match the animation. Output is a pure function of the
//! input frames and options: identical input gives identical bytes. Alpha is not encoded (GIF
//! has 1-bit transparency, used here for deltas); use PNG or EXR for transparency.

use super::palette::Palette;
use super::{check_frame, EncodeError};
use crate::frame::Frame;
use std::borrow::Cow;
use std::io::Write;

/// GIF settings.
#[derive(Clone, Debug, PartialEq)]
pub struct GifOptions {
    /// Frames per second, in (0, 50] (SPEC §3 default 20). GIF delays are whole centiseconds, so
    /// frame k lasts `round(100 (k+1) / fps) - round(100 k / fps)` and the total stays exact.
    pub fps: f32,
}

impl Default for GifOptions {
    fn default() -> Self {
        GifOptions { fps: 20.0 }
    }
}

/// Delay of frame `k` in centiseconds.
fn delay_cs(k: usize, fps: f32) -> u16 {
    let at = |k: usize| (100.0 * k as f64 / fps as f64).round() as i64;
    (at(k + 1) - at(k)).clamp(1, u16::MAX as i64) as u16
}

/// Smallest rectangle `(left, top, width, height)` holding every index that differs.
fn changed_rect(prev: &[u8], cur: &[u8], width: usize) -> Option<(usize, usize, usize, usize)> {
    let (mut x0, mut y0, mut x1, mut y1) = (usize::MAX, usize::MAX, 0, 0);
    for (i, _) in prev
        .iter()
        .zip(cur)
        .enumerate()
        .filter(|(_, (a, b))| a != b)
    {
        let (x, y) = (i % width, i / width);
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    (x0 != usize::MAX).then(|| (x0, y0, x1 - x0 + 1, y1 - y0 + 1))
}

/// Encodes `frames` (all the same size) as a looping GIF into `out`.
pub fn encode_gif<W: Write>(
    frames: &[Frame],
    options: &GifOptions,
    out: W,
) -> Result<(), EncodeError> {
    let bad = |problem: String| EncodeError::Input {
        format: "GIF",
        problem,
    };
    let first = frames.first().ok_or_else(|| bad("no frames".into()))?;
    if !(options.fps > 0.0 && options.fps <= 50.0) {
        return Err(bad(format!("fps {} is outside (0, 50]", options.fps)));
    }
    let (w, h) = (first.width, first.height);
    if w > u16::MAX as u32 || h > u16::MAX as u32 {
        return Err(bad(format!("{w}x{h} exceeds GIF's 65535 pixels a side")));
    }
    for (i, f) in frames.iter().enumerate() {
        check_frame("GIF", i, f)?;
        if (f.width, f.height) != (w, h) {
            return Err(bad(format!(
                "frame {i} is {}x{}, frame 0 is {w}x{h}",
                f.width, f.height
            )));
        }
    }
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
                Some((left, top, rw, rh)) => {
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
    use super::*;

    /// A 16×12 frame with a 3×3 red square at (x, y) on grey.
    fn square_at(x: u32, y: u32) -> Frame {
        let (w, h) = (16, 12);
        let mut rgba = Vec::new();
        for py in 0..h {
            for px in 0..w {
                let inside = (x..x + 3).contains(&px) && (y..y + 3).contains(&py);
                rgba.extend(if inside {
                    [220, 20, 20, 255]
                } else {
                    [90, 90, 90, 255]
                });
            }
        }
        Frame {
            width: w,
            height: h,
            rgba,
            depth: None,
        }
    }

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
        let a = gif_bytes(&input, &GifOptions { fps: 12.5 }).unwrap();
        let b = gif_bytes(&input, &GifOptions { fps: 12.5 }).unwrap();
        assert_eq!(a, b);
    }

    #[test]
    fn delays_sum_to_the_exact_duration() {
        let total: u32 = (0..30).map(|k| delay_cs(k, 30.0) as u32).sum();
        assert_eq!(total, 100);
        assert!((0..30).all(|k| (3..=4).contains(&delay_cs(k, 30.0))));
    }

    #[test]
    fn the_changed_rectangle_is_tight() {
        let prev = vec![0u8; 20];
        let mut cur = prev.clone();
        cur[6] = 1; // (1, 1) in a 5-wide image
        cur[13] = 1; // (3, 2)
        assert_eq!(changed_rect(&prev, &cur, 5), Some((1, 1, 3, 2)));
        assert_eq!(changed_rect(&prev, &prev, 5), None);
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
        let e = gif_bytes(&[square_at(0, 0)], &GifOptions { fps: 0.0 })
            .unwrap_err()
            .to_string();
        assert!(e.contains("fps 0"), "{e}");
    }
}
