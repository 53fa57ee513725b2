//! What the animated encoders (GIF, APNG, WebP) share: the frame checks, the rectangle that
//! changed since the previous frame, and frame durations that add up to the exact total.

use super::{check_frame, EncodeError};
use crate::frame::Frame;

/// Checks that there is at least one frame, that every frame's buffers match its size and that
/// all frames are as large as the first; returns that size.
pub(super) fn check_frames(
    format: &'static str,
    frames: &[Frame],
) -> Result<(u32, u32), EncodeError> {
    let bad = |problem: String| EncodeError::Input { format, problem };
    let first = frames.first().ok_or_else(|| bad("no frames".into()))?;
    let (w, h) = (first.width, first.height);
    for (i, f) in frames.iter().enumerate() {
        check_frame(format, i, f)?;
        if (f.width, f.height) != (w, h) {
            return Err(bad(format!(
                "frame {i} is {}x{}, frame 0 is {w}x{h}",
                f.width, f.height
            )));
        }
    }
    Ok((w, h))
}

/// Checks `fps` against the format's limit: a finite number in (0, `max`].
pub(super) fn check_fps(format: &'static str, fps: f32, max: f32) -> Result<(), EncodeError> {
    if fps > 0.0 && fps <= max {
        Ok(())
    } else {
        Err(EncodeError::Input {
            format,
            problem: format!("fps {fps} is outside (0, {max}]"),
        })
    }
}

/// Duration of frame `k` in ticks of `1 / ticks_per_second` s: `round(T (k+1) / fps) -
/// round(T k / fps)`, so the durations sum to the exact total (at least 1 tick each).
pub(super) fn frame_ticks(k: usize, fps: f32, ticks_per_second: u32) -> u32 {
    let at = |k: usize| (ticks_per_second as f64 * k as f64 / fps as f64).round() as i64;
    (at(k + 1) - at(k)).clamp(1, u32::MAX as i64) as u32
}

/// A rectangle of pixels: left, top, width, height.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Rect {
    pub left: usize,
    pub top: usize,
    pub width: usize,
    pub height: usize,
}

/// Smallest rectangle holding every pixel that differs between `prev` and `cur` (row-major,
/// `width` pixels a row); `None` when nothing changed.
pub(super) fn changed_rect<T: PartialEq>(prev: &[T], cur: &[T], width: usize) -> Option<Rect> {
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
    (x0 != usize::MAX).then(|| Rect {
        left: x0,
        top: y0,
        width: x1 - x0 + 1,
        height: y1 - y0 + 1,
    })
}

/// The RGBA bytes of `rect` in `frame`, row by row.
pub(super) fn crop_rgba(frame: &Frame, rect: Rect) -> Vec<u8> {
    let stride = 4 * frame.width as usize;
    let mut out = Vec::with_capacity(4 * rect.width * rect.height);
    for y in rect.top..rect.top + rect.height {
        let start = y * stride + 4 * rect.left;
        out.extend_from_slice(&frame.rgba[start..start + 4 * rect.width]);
    }
    out
}

/// `frame`'s pixels as one `u32` each, for comparing frames pixel by pixel.
pub(super) fn pixels(frame: &Frame) -> Vec<u32> {
    frame
        .rgba
        .chunks_exact(4)
        .map(|p| u32::from_le_bytes([p[0], p[1], p[2], p[3]]))
        .collect()
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;

    /// A 16×12 frame with a 3×3 red square at (x, y) on grey.
    pub fn square_at(x: u32, y: u32) -> Frame {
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
    fn durations_sum_to_the_exact_total() {
        let total: u32 = (0..30).map(|k| frame_ticks(k, 30.0, 100)).sum();
        assert_eq!(total, 100);
        assert!((0..30).all(|k| (3..=4).contains(&frame_ticks(k, 30.0, 100))));
        let ms: u32 = (0..7).map(|k| frame_ticks(k, 7.0, 1000)).sum();
        assert_eq!(ms, 1000);
    }

    #[test]
    fn the_changed_rectangle_is_tight() {
        let prev = vec![0u8; 20];
        let mut cur = prev.clone();
        cur[6] = 1; // (1, 1) in a 5-wide image
        cur[13] = 1; // (3, 2)
        let r = changed_rect(&prev, &cur, 5).unwrap();
        assert_eq!((r.left, r.top, r.width, r.height), (1, 1, 3, 2));
        assert_eq!(changed_rect(&prev, &prev, 5), None);
    }

    #[test]
    fn crops_rows_of_the_rectangle() {
        let f = square_at(2, 3);
        let r = Rect {
            left: 2,
            top: 3,
            width: 3,
            height: 3,
        };
        assert_eq!(crop_rgba(&f, r), [220, 20, 20, 255].repeat(9));
    }

    #[test]
    fn frames_of_other_sizes_and_bad_fps_are_named() {
        let mut small = square_at(0, 0);
        small.width = 8;
        let e = check_frames("X", &[square_at(0, 0), small])
            .unwrap_err()
            .to_string();
        assert!(e.contains("frame 1"), "{e}");
        assert!(check_frames("X", &[])
            .unwrap_err()
            .to_string()
            .contains("no frames"));
        let e = check_fps("X", f32::NAN, 50.0).unwrap_err().to_string();
        assert!(e.contains("fps NaN"), "{e}");
    }
}
