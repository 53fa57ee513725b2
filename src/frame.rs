//! Rendered frames as plain data: what the renderer yields and the encoders consume.

/// One rendered image.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    pub width: u32,
    pub height: u32,
    /// 8-bit sRGB-encoded RGBA, straight (not premultiplied) alpha, rows top to bottom,
    /// `4 * width * height` bytes, no padding.
    pub rgba: Vec<u8>,
    /// Optional per-pixel depth: distance from the camera plane along the view axis in model
    /// units (`f32::INFINITY` on background), `width * height` values, rows top to bottom.
    pub depth: Option<Vec<f32>>,
}

impl Frame {
    /// The RGBA of pixel (x, y).
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 4] {
        let i = 4 * (y as usize * self.width as usize + x as usize);
        [
            self.rgba[i],
            self.rgba[i + 1],
            self.rgba[i + 2],
            self.rgba[i + 3],
        ]
    }
}
