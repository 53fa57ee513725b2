//! Rendered frames as plain data: what the renderer yields and the encoders consume.

/// One rendered image.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    pub width: u32,
    pub height: u32,
    /// 8-bit sRGB-encoded RGBA, straight (not premultiplied) alpha, rows top to bottom,
    /// `4 * width * height` bytes, no padding. Over a translucent background the renderer's
    /// outline pixels hold the head's own colour, the background's taken out (its share of a
    /// half-transparent background stays).
    pub rgba: Vec<u8>,
    /// Optional per-pixel depth: distance from the camera plane along the view axis in model
    /// units (`f32::INFINITY` on background), `width * height` values, rows top to bottom.
    pub depth: Option<Vec<f32>>,
}

/// sRGB-encoded value (0–1, clamped) → linear light (IEC 61966-2-1).
pub fn srgb_to_linear(c: f32) -> f32 {
    let c = c.clamp(0.0, 1.0);
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// Linear light (0–1, clamped) → sRGB-encoded value (IEC 61966-2-1), the inverse of
/// [`srgb_to_linear`].
/// Computed in `f64`, so 1 maps to exactly 1.
pub fn linear_to_srgb(c: f32) -> f32 {
    let c = f64::from(c.clamp(0.0, 1.0));
    let s = if c <= 0.0031308 {
        c * 12.92
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    };
    s as f32
}

/// 8-bit sRGB → linear light.
pub fn srgb8_to_linear(c: u8) -> f32 {
    srgb_to_linear(f32::from(c) / 255.0)
}

/// An 8-bit sRGB RGBA colour as `#rrggbb`, or `#rrggbbaa` when it is not opaque (how
/// `--background` is given and the manifest records it).
pub fn rgba_hex([r, g, b, a]: [u8; 4]) -> String {
    match a {
        255 => format!("#{r:02x}{g:02x}{b:02x}"),
        _ => format!("#{r:02x}{g:02x}{b:02x}{a:02x}"),
    }
}

/// The colour [`rgba_hex`] writes (alpha 255 when `#rrggbb`).
pub fn parse_rgba_hex(s: &str) -> Result<[u8; 4], String> {
    let bad = || format!("bad colour {s:?}: expected #rrggbb or #rrggbbaa");
    let hex = s.strip_prefix('#').ok_or_else(bad)?;
    if hex.len() != 6 && hex.len() != 8 {
        return Err(bad());
    }
    let byte =
        |i: usize| u8::from_str_radix(hex.get(i..i + 2).ok_or_else(bad)?, 16).map_err(|_| bad());
    Ok([
        byte(0)?,
        byte(2)?,
        byte(4)?,
        if hex.len() == 8 { byte(6)? } else { 255 },
    ])
}

impl Frame {
    /// The frame composited over `matte`'s colour, shown opaque (its alpha is not used; linear
    /// light), for outputs without alpha (GIF, Y4M); an opaque frame comes back as it is.
    pub fn over(&self, matte: [u8; 4]) -> std::borrow::Cow<'_, Frame> {
        if self.rgba.chunks_exact(4).all(|p| p[3] == 255) {
            return std::borrow::Cow::Borrowed(self);
        }
        let m = [0, 1, 2].map(|k| srgb8_to_linear(matte[k]));
        let mut flat = self.clone();
        for p in flat.rgba.chunks_exact_mut(4).filter(|p| p[3] < 255) {
            if p[3] == 0 {
                p.copy_from_slice(&[matte[0], matte[1], matte[2], 255]);
                continue;
            }
            let a = f32::from(p[3]) / 255.0;
            for k in 0..3 {
                let v = a * srgb8_to_linear(p[k]) + (1.0 - a) * m[k];
                p[k] = (linear_to_srgb(v) * 255.0).round() as u8;
            }
            p[3] = 255;
        }
        std::borrow::Cow::Owned(flat)
    }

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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_decoding_hits_the_ends_and_the_knee() {
        assert_eq!(srgb8_to_linear(0), 0.0);
        assert!((srgb8_to_linear(255) - 1.0).abs() < 1e-6);
        assert!((srgb8_to_linear(188) - 0.5).abs() < 0.01);
        assert_eq!(srgb_to_linear(1.5), 1.0, "clamped");
    }

    #[test]
    fn a_frame_over_a_matte_is_opaque_and_keeps_opaque_pixels() {
        let f = Frame {
            width: 3,
            height: 1,
            rgba: vec![10, 20, 30, 255, 0, 0, 0, 0, 255, 255, 255, 128],
            depth: None,
        };
        let flat = f.over([255, 255, 255, 255]);
        // Opaque: as it was; transparent: the matte; half white over white: white.
        assert_eq!(
            flat.rgba,
            [10, 20, 30, 255, 255, 255, 255, 255, 255, 255, 255, 255]
        );
        let flat = f.over([0, 0, 0, 0]);
        // Half of white in linear light is sRGB 188.
        assert!(flat.rgba[8].abs_diff(188) <= 1, "{:?}", flat.rgba);
        let opaque = Frame {
            rgba: vec![1, 2, 3, 255],
            width: 1,
            height: 1,
            depth: None,
        };
        assert!(matches!(
            opaque.over([9, 9, 9, 9]),
            std::borrow::Cow::Borrowed(_)
        ));
    }

    #[test]
    fn colours_as_text_round_trip() {
        assert_eq!(parse_rgba_hex("#ff8000"), Ok([255, 128, 0, 255]));
        assert_eq!(parse_rgba_hex("#ff800080"), Ok([255, 128, 0, 128]));
        assert!(parse_rgba_hex("ff8000").is_err() && parse_rgba_hex("#ff80").is_err());
        for c in [[255, 128, 0, 255], [1, 2, 3, 0], [232, 234, 238, 128]] {
            assert_eq!(parse_rgba_hex(&rgba_hex(c)), Ok(c));
        }
        assert_eq!(rgba_hex([232, 234, 238, 255]), "#e8eaee");
    }
}
