//! Reading facevo's GIFs back into frames (contact sheets from rendered outputs, tests, UIs):
//! frames are composited as the encoder wrote them (disposal Keep, transparent = unchanged).

use super::EncodeError;
use crate::frame::Frame;

/// A decoded animation.
#[derive(Clone, Debug, PartialEq)]
pub struct DecodedGif {
    /// Full frames, 8-bit sRGB RGBA.
    pub frames: Vec<Frame>,
    /// Per-frame delay in centiseconds.
    pub delays_cs: Vec<u16>,
    /// Whether the GIF loops forever.
    pub loops_forever: bool,
}

/// Decodes `bytes` into full frames.
pub fn decode_gif(bytes: &[u8]) -> Result<DecodedGif, EncodeError> {
    let bad = |problem: String| EncodeError::Input {
        format: "GIF",
        problem,
    };
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::RGBA);
    let mut decoder = options
        .read_info(bytes)
        .map_err(|e| bad(format!("not a GIF: {e}")))?;
    let (w, h) = (decoder.width() as usize, decoder.height() as usize);
    let mut canvas = vec![0u8; 4 * w * h];
    let mut out = DecodedGif {
        frames: Vec::new(),
        delays_cs: Vec::new(),
        loops_forever: false,
    };
    while let Some(f) = decoder
        .read_next_frame()
        .map_err(|e| bad(format!("frame {}: {e}", out.frames.len())))?
    {
        let (fl, ft, fw, fh) = (
            f.left as usize,
            f.top as usize,
            f.width as usize,
            f.height as usize,
        );
        if fl + fw > w || ft + fh > h {
            return Err(bad(format!(
                "frame {} lies outside the canvas",
                out.frames.len()
            )));
        }
        for y in 0..fh {
            for x in 0..fw {
                let src = 4 * (y * fw + x);
                if f.buffer[src + 3] != 0 {
                    let dst = 4 * ((y + ft) * w + x + fl);
                    canvas[dst..dst + 4].copy_from_slice(&f.buffer[src..src + 4]);
                }
            }
        }
        out.delays_cs.push(f.delay);
        out.frames.push(Frame {
            width: w as u32,
            height: h as u32,
            rgba: canvas.clone(),
            depth: None,
        });
    }
    out.loops_forever = decoder.repeat() == gif::Repeat::Infinite;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::encode::{gif_bytes, GifOptions};

    #[test]
    fn decodes_what_the_encoder_wrote() {
        let frame = |c: u8| Frame {
            width: 8,
            height: 4,
            rgba: (0..32)
                .flat_map(|i| [c.wrapping_add(i as u8 * 7), 20, 200, 255])
                .collect(),
            depth: None,
        };
        let frames = vec![frame(0), frame(0), frame(90)];
        let bytes = gif_bytes(&frames, &GifOptions::default()).unwrap();
        let d = decode_gif(&bytes).unwrap();
        assert_eq!(d.frames.len(), 3);
        assert_eq!(d.delays_cs, [5, 5, 5]);
        assert!(d.loops_forever);
        assert_eq!(d.frames[0].rgba, d.frames[1].rgba);
        assert_ne!(d.frames[1].rgba, d.frames[2].rgba);
        assert!(decode_gif(b"not a gif").is_err());
    }
}
