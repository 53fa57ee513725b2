//! One palette for a whole animation, so a colour never changes index between frames (no
//! palette flicker, and unchanged pixels stay byte-equal for the delta step).

use crate::frame::Frame;
use color_quant::NeuQuant;
use std::cell::RefCell;
use std::collections::{HashMap, HashSet};
use std::hash::{BuildHasherDefault, Hasher};

/// A multiplicative hash for packed RGB keys: every pixel of every frame is looked up, and
/// std's SipHash (built against hostile keys, which pixels are not) cost more than the lookup.
#[derive(Default)]
struct RgbHasher(u64);

impl Hasher for RgbHasher {
    fn finish(&self) -> u64 {
        // The product's low bits see only the key's low bits; fold the well-mixed high half in,
        // since the table picks buckets by low bits.
        self.0 ^ (self.0 >> 29)
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u32(b as u32);
        }
    }
    fn write_u32(&mut self, n: u32) {
        self.0 = (self.0.rotate_left(5) ^ n as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    }
}

type RgbMap<V> = HashMap<u32, V, BuildHasherDefault<RgbHasher>>;

/// A colour packed as `0x00RRGGBB`, the key of the palette's maps.
fn pack(p: &[u8]) -> u32 {
    (p[0] as u32) << 16 | (p[1] as u32) << 8 | p[2] as u32
}

/// Colours a GIF palette may hold besides the transparent entry.
pub const MAX_COLORS: usize = 255;
/// NeuQuant sampling factor: 1 learns from every pixel, 30 from one in 30; 10 is its authors'
/// balance of speed and quality.
const NEUQUANT_SAMPLING: i32 = 10;
/// Pixels NeuQuant learns from at most: about 16 frames of 256×256.
const MAX_TRAINING_PIXELS: usize = 1 << 20;

/// An animation's palette and the index of every colour that occurs in its frames.
pub struct Palette {
    /// RGB triples, at most [`MAX_COLORS`].
    pub rgb: Vec<[u8; 3]>,
    /// Index of each colour seen so far (all of them for an exact palette).
    index: RefCell<RgbMap<u8>>,
    /// Maps a colour not yet in `index`; None for an exact palette.
    quantizer: Option<NeuQuant>,
}

impl Palette {
    /// Exact when the frames hold at most 255 distinct colours (sorted, so the palette is the same
    /// for the same colours), else NeuQuant (see [`Palette::quantized`]). Alpha is ignored.
    pub fn of_frames(frames: &[Frame]) -> Palette {
        let mut distinct: Vec<[u8; 3]> = Vec::new();
        let mut seen: HashSet<u32, BuildHasherDefault<RgbHasher>> = HashSet::default();
        for f in frames {
            for p in f.rgba.chunks_exact(4) {
                if seen.insert(pack(p)) {
                    distinct.push([p[0], p[1], p[2]]);
                    if distinct.len() > MAX_COLORS {
                        return Self::quantized(frames);
                    }
                }
            }
        }
        distinct.sort_unstable();
        let index = distinct
            .iter()
            .enumerate()
            .map(|(i, c)| (pack(c), i as u8))
            .collect();
        Palette {
            rgb: distinct,
            index: RefCell::new(index),
            quantizer: None,
        }
    }

    /// NeuQuant trained on the pixels of every frame, so each colour weighs by its time on
    /// screen (training on changed pixels only was measured worse: mean FLIP 0.036 against
    /// 0.021 on the render→GIF test), thinned by a fixed stride to [`MAX_TRAINING_PIXELS`]
    /// since NeuQuant's cost grows with its input.
    fn quantized(frames: &[Frame]) -> Palette {
        let pixels: usize = frames.iter().map(|f| f.rgba.len() / 4).sum();
        let stride = pixels.div_ceil(MAX_TRAINING_PIXELS).max(1);
        let training: Vec<u8> = frames
            .iter()
            .flat_map(|f| f.rgba.chunks_exact(4))
            .step_by(stride)
            .flat_map(|p| [p[0], p[1], p[2], 255])
            .collect();
        let nq = NeuQuant::new(NEUQUANT_SAMPLING, MAX_COLORS, &training);
        let rgb = nq
            .color_map_rgb()
            .chunks_exact(3)
            .map(|c| [c[0], c[1], c[2]])
            .collect();
        Palette {
            rgb,
            index: RefCell::new(RgbMap::default()),
            quantizer: Some(nq),
        }
    }

    /// Index of every pixel of `frame` (one of the frames the palette was built from).
    pub fn indices(&self, frame: &Frame) -> Vec<u8> {
        let mut index = self.index.borrow_mut();
        // Neighbouring pixels (background, flat skin) mostly repeat: remember the last one.
        let mut last: Option<(u32, u8)> = None;
        frame
            .rgba
            .chunks_exact(4)
            .map(|p| {
                let key = pack(p);
                if let Some((k, i)) = last {
                    if k == key {
                        return i;
                    }
                }
                let i = *index.entry(key).or_insert_with(|| match &self.quantizer {
                    Some(nq) => nq.index_of(&[p[0], p[1], p[2], 255]) as u8,
                    // Only for frames the palette was not built from: nearest entry.
                    None => nearest(&self.rgb, [p[0], p[1], p[2]]),
                });
                last = Some((key, i));
                i
            })
            .collect()
    }

    /// The palette as the flat RGB bytes GIF wants, with `extra` black entries appended.
    pub fn flat(&self, extra: usize) -> Vec<u8> {
        let mut out: Vec<u8> = self.rgb.iter().flatten().copied().collect();
        out.resize(out.len() + 3 * extra, 0);
        out
    }
}

/// Index of the entry of `rgb` closest to `c` (squared RGB distance).
fn nearest(rgb: &[[u8; 3]], c: [u8; 3]) -> u8 {
    let d = |p: &[u8; 3]| {
        (0..3)
            .map(|k| (p[k] as i32 - c[k] as i32).pow(2))
            .sum::<i32>()
    };
    (0..rgb.len()).min_by_key(|&i| d(&rgb[i])).unwrap_or(0) as u8
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(pixels: &[[u8; 3]]) -> Frame {
        Frame {
            width: pixels.len() as u32,
            height: 1,
            rgba: pixels
                .iter()
                .flat_map(|p| [p[0], p[1], p[2], 255])
                .collect(),
            depth: None,
        }
    }

    #[test]
    fn few_colours_are_kept_exactly_and_in_sorted_order() {
        let frames = [
            frame(&[[9, 9, 9], [1, 2, 3]]),
            frame(&[[1, 2, 3], [200, 0, 0]]),
        ];
        let p = Palette::of_frames(&frames);
        assert_eq!(p.rgb, vec![[1, 2, 3], [9, 9, 9], [200, 0, 0]]);
        assert_eq!(p.indices(&frames[0]), vec![1, 0]);
        assert_eq!(p.indices(&frames[1]), vec![0, 2]);
    }

    #[test]
    fn many_colours_are_quantized_to_255_and_stay_close() {
        // 4096 colours, each on 16 pixels (NeuQuant samples one pixel in 10).
        let pixels: Vec<[u8; 3]> = (0..65536u32)
            .map(|i| [(i % 64 * 4) as u8, (i / 64 % 64 * 4) as u8, 128])
            .collect();
        let frames = [frame(&pixels)];
        let p = Palette::of_frames(&frames);
        assert!(p.rgb.len() <= MAX_COLORS);
        let idx = p.indices(&frames[0]);
        let errors: Vec<i32> = pixels
            .iter()
            .zip(&idx)
            .map(|(c, &i)| {
                let q = p.rgb[i as usize];
                (0..3)
                    .map(|k| (c[k] as i32 - q[k] as i32).abs())
                    .max()
                    .unwrap()
            })
            .collect();
        let worst = *errors.iter().max().unwrap();
        let mean = errors.iter().sum::<i32>() as f64 / errors.len() as f64;
        // An ideal 255-colour grid over this 64×64-step gradient errs by about 4 on average.
        assert!(mean < 8.0 && worst < 64, "mean {mean} worst {worst}");
    }
}
