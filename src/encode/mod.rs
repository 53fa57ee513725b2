//! Encoders from rendered [`Frame`]s to files: animated GIF, APNG and WebP, PNG sequences and
//! EXR.
//!
//! Encoders know frames, never meshes. Each writes into any [`std::io::Write`] (or returns
//! bytes), so the batch stage can write a temporary file and rename it into place.

mod anim;
mod apng;
mod exr;
mod gif;
mod gif_decode;
mod palette;
mod png;
mod webp;
mod y4m;

pub use self::apng::{apng_bytes, encode_apng, APNG_MAX_FPS};
pub use self::exr::{encode_exr, exr_bytes};
pub use self::gif::{encode_gif, gif_bytes, GifOptions, GIF_MAX_SIDE};
pub use self::gif_decode::{decode_gif, DecodedGif};
pub use self::png::{encode_png, png_bytes, png_sequence_name};
pub use self::webp::{encode_webp, webp_bytes, WEBP_MAX_FPS};
pub use self::y4m::{rgb_to_ycbcr, Y4mWriter};

use crate::frame::Frame;

/// Errors of the encoders.
#[derive(Debug, thiserror::Error)]
pub enum EncodeError {
    #[error("cannot encode {format}: {problem}")]
    Input {
        format: &'static str,
        problem: String,
    },
    #[error("GIF encoding failed: {0}")]
    Gif(#[from] ::gif::EncodingError),
    /// PNG frames and APNG animations (one encoder).
    #[error("PNG encoding failed: {0}")]
    Png(#[from] ::png::EncodingError),
    #[error("WebP encoding failed: {0}")]
    Webp(#[from] image_webp::EncodingError),
    #[error("EXR encoding failed: {0}")]
    Exr(#[from] ::exr::error::Error),
    #[error("write failed: {0}")]
    Io(#[from] std::io::Error),
}

/// A PNG encoder for 8-bit RGBA, as every PNG and APNG facevo writes is: best compression
/// (goldens and sequences stay small) and an `sRGB` chunk, because the pixels are sRGB-encoded
/// (the render target's encoding) and colour-managed readers should not guess.
fn rgba8_png_encoder<W: std::io::Write>(
    out: W,
    width: u32,
    height: u32,
) -> ::png::Encoder<'static, W> {
    let mut encoder = ::png::Encoder::new(out, width, height);
    encoder.set_color(::png::ColorType::Rgba);
    encoder.set_depth(::png::BitDepth::Eight);
    encoder.set_compression(::png::Compression::High);
    encoder.set_filter(::png::Filter::Adaptive);
    encoder.set_source_srgb(::png::SrgbRenderingIntent::Perceptual);
    encoder
}

/// Checks that `frame`'s buffers match its size.
fn check_frame(format: &'static str, index: usize, frame: &Frame) -> Result<(), EncodeError> {
    let pixels = frame.width as usize * frame.height as usize;
    let problem = if pixels == 0 {
        Some(format!("frame {index} is {}x{}", frame.width, frame.height))
    } else if frame.rgba.len() != 4 * pixels {
        Some(format!(
            "frame {index} has {} RGBA bytes, expected {} for {}x{}",
            frame.rgba.len(),
            4 * pixels,
            frame.width,
            frame.height
        ))
    } else {
        match &frame.depth {
            Some(d) if d.len() != pixels => Some(format!(
                "frame {index} has {} depth values, expected {pixels}",
                d.len()
            )),
            _ => None,
        }
    };
    match problem {
        Some(problem) => Err(EncodeError::Input { format, problem }),
        None => Ok(()),
    }
}
