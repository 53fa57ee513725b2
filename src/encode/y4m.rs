//! YUV4MPEG2 (`.y4m`) stream writer, for piping frames into video tools
//! (`facevo stream … --format y4m | ffmpeg -f yuv4mpegpipe -i - -pix_fmt yuv420p out.mp4`).
//!
//! 4:4:4 chroma (exact at any size, no subsampling), BT.601 limited range, tagged in the header
//! (`XCOLORRANGE=LIMITED`: ffmpeg reads it; the colour space has no Y4M tag); alpha is dropped
//! (frames are already composited over the render background).

use crate::frame::Frame;
use std::io::{self, Write};

/// Writes a Y4M stream frame by frame.
pub struct Y4mWriter<W: Write> {
    out: W,
    width: u32,
    height: u32,
    fps: u32,
    header_written: bool,
    /// Frames written so far (names a bad frame in errors).
    frames: usize,
    planes: Vec<u8>,
    /// What transparent pixels show (Y4M has no alpha): [`Y4mWriter::with_matte`].
    matte: [u8; 4],
}

impl<W: Write> Y4mWriter<W> {
    /// A writer for `width`×`height` frames at `fps`.
    pub fn new(out: W, width: u32, height: u32, fps: u32) -> Self {
        Y4mWriter {
            out,
            width,
            height,
            fps,
            header_written: false,
            frames: 0,
            planes: Vec::new(),
            matte: [255; 4],
        }
    }

    /// Transparent and partly transparent pixels shown over `matte` (sRGB RGBA, shown opaque;
    /// default white): the background the frames were rendered over.
    pub fn with_matte(mut self, matte: [u8; 4]) -> Self {
        self.matte = matte;
        self
    }

    /// Appends one frame (its size must match the stream's and its buffer its size).
    pub fn write_frame(&mut self, frame: &Frame) -> io::Result<()> {
        super::check_frame("y4m", self.frames, frame)
            .map_err(|e| io::Error::new(io::ErrorKind::InvalidInput, e.to_string()))?;
        if (frame.width, frame.height) != (self.width, self.height) {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!(
                    "frame is {}x{}, stream is {}x{}",
                    frame.width, frame.height, self.width, self.height
                ),
            ));
        }
        if !self.header_written {
            writeln!(
                self.out,
                "YUV4MPEG2 W{} H{} F{}:1 Ip A1:1 C444 XCOLORRANGE=LIMITED",
                self.width, self.height, self.fps
            )?;
            self.header_written = true;
        }
        let n = (self.width * self.height) as usize;
        self.planes.resize(3 * n, 0);
        let (y, uv) = self.planes.split_at_mut(n);
        let (u, v) = uv.split_at_mut(n);
        let frame = frame.over(self.matte);
        for (i, px) in frame.rgba.chunks_exact(4).enumerate() {
            [y[i], u[i], v[i]] = rgb_to_ycbcr(px[0], px[1], px[2]);
        }
        self.out.write_all(b"FRAME\n")?;
        self.out.write_all(&self.planes)?;
        self.frames += 1;
        Ok(())
    }

    /// Flushes and returns the inner writer.
    pub fn finish(mut self) -> io::Result<W> {
        self.out.flush()?;
        Ok(self.out)
    }
}

/// BT.601 limited-range Y'CbCr of an 8-bit R'G'B' pixel.
pub fn rgb_to_ycbcr(r: u8, g: u8, b: u8) -> [u8; 3] {
    let (r, g, b) = (f32::from(r), f32::from(g), f32::from(b));
    let y = 16.0 + (65.481 * r + 128.553 * g + 24.966 * b) / 255.0;
    let cb = 128.0 + (-37.797 * r - 74.203 * g + 112.0 * b) / 255.0;
    let cr = 128.0 + (112.0 * r - 93.786 * g - 18.214 * b) / 255.0;
    [y, cb, cr].map(|c| c.round().clamp(0.0, 255.0) as u8)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reference_colours() {
        assert_eq!(rgb_to_ycbcr(0, 0, 0), [16, 128, 128]);
        assert_eq!(rgb_to_ycbcr(255, 255, 255), [235, 128, 128]);
        assert_eq!(rgb_to_ycbcr(255, 0, 0), [81, 90, 240]);
    }

    #[test]
    fn a_short_buffer_is_an_error_not_stale_planes() {
        let frame = Frame {
            width: 2,
            height: 1,
            rgba: vec![255; 4],
            depth: None,
        };
        let e = Y4mWriter::new(Vec::new(), 2, 1, 20)
            .write_frame(&frame)
            .unwrap_err();
        assert!(
            e.to_string()
                .contains("frame 0 has 4 RGBA bytes, expected 8"),
            "{e}"
        );
    }

    #[test]
    fn transparent_pixels_show_the_matte() {
        let frame = Frame {
            width: 1,
            height: 1,
            rgba: vec![0, 0, 0, 0],
            depth: None,
        };
        for (matte, luma) in [([255, 255, 255, 0], 235), ([0, 0, 0, 0], 16)] {
            let mut w = Y4mWriter::new(Vec::new(), 1, 1, 20).with_matte(matte);
            w.write_frame(&frame).unwrap();
            let bytes = w.finish().unwrap();
            let planes = &bytes[bytes.len() - 3..];
            assert_eq!(planes[0], luma, "{matte:?}");
        }
    }

    #[test]
    fn stream_layout() {
        let frame = Frame {
            width: 2,
            height: 1,
            rgba: vec![255, 255, 255, 255, 0, 0, 0, 255],
            depth: None,
        };
        let mut w = Y4mWriter::new(Vec::new(), 2, 1, 20);
        w.write_frame(&frame).unwrap();
        w.write_frame(&frame).unwrap();
        let bytes = w.finish().unwrap();
        let header = b"YUV4MPEG2 W2 H1 F20:1 Ip A1:1 C444 XCOLORRANGE=LIMITED\n";
        assert!(bytes.starts_with(header));
        let body = &bytes[header.len()..];
        assert_eq!(body.len(), 2 * (6 + 6));
        assert_eq!(&body[..12], b"FRAME\n\xeb\x10\x80\x80\x80\x80");
        let mut bad = Y4mWriter::new(Vec::new(), 3, 1, 20);
        assert!(bad.write_frame(&frame).is_err());
    }
}
