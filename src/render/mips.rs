//! Mip levels of an albedo image that average only the texels a mesh's texture coordinates
//! reach. At the sizes facevo renders, a head samples its image's coarse levels, where a plain
//! 2×2 mean mixes the gutter between UV islands (often black) into the parts' edges and shows
//! as dark seams; here the gutter never enters a level near an island.

/// Rings of texels filled around the reached ones at every level: trilinear filtering reads at
/// most one texel beyond a reached one, at two levels.
const RINGS: usize = 2;

/// Which texels of a `width × height` image a mesh's triangles reach in texture space (with
/// repeat: coordinates wrap): each texel a triangle overlaps (its centre within half a texel
/// of it), so a strip one texel wide still counts.
pub(super) struct Coverage {
    width: usize,
    height: usize,
    reached: Vec<bool>,
}

impl Coverage {
    /// Every texel reached (an image whose gutter does not matter, or coordinates that cover
    /// the image many times over).
    pub fn full(width: u32, height: u32) -> Self {
        Coverage {
            width: width as usize,
            height: height as usize,
            reached: vec![true; width as usize * height as usize],
        }
    }

    /// The texels that `triangles` (corner indices into `uvs`, image convention) reach.
    pub fn of_triangles(
        width: u32,
        height: u32,
        uvs: &[[f32; 2]],
        triangles: impl IntoIterator<Item = [u32; 3]>,
    ) -> Self {
        let (w, h) = (width as usize, height as usize);
        let mut reached = vec![false; w * h];
        // Texel tests left: layouts that cover the image many times over (a tiling texture,
        // each quad on all of it) reach every texel anyway, and are not worth the time.
        let mut budget = 16.0 * (w * h) as f64;
        for corners in triangles {
            let p = corners.map(|v| {
                let [u, v] = uvs.get(v as usize).copied().unwrap_or([f32::NAN; 2]);
                [f64::from(u) * w as f64, f64::from(v) * h as f64]
            });
            if !p.iter().flatten().all(|c| c.is_finite()) {
                // Not a position (a library user's NaN): as if every texel were reached.
                return Coverage::full(width, height);
            }
            let axis = |k: usize| p.map(|q| q[k]);
            let lo = [0, 1].map(|k| axis(k).into_iter().fold(f64::INFINITY, f64::min) - 1.0);
            let hi = [0, 1].map(|k| axis(k).into_iter().fold(f64::NEG_INFINITY, f64::max) + 1.0);
            budget -= (hi[0] - lo[0]) * (hi[1] - lo[1]);
            if budget < 0.0 {
                return Coverage::full(width, height);
            }
            let area = cross(p[0], p[1], p[2]);
            for j in lo[1].floor() as i64..=hi[1].ceil() as i64 {
                for i in lo[0].floor() as i64..=hi[0].ceil() as i64 {
                    let q = [i as f64 + 0.5, j as f64 + 0.5];
                    if within_half_a_texel(&p, area, q) {
                        let x = i.rem_euclid(w as i64) as usize;
                        let y = j.rem_euclid(h as i64) as usize;
                        reached[y * w + x] = true;
                    }
                }
            }
        }
        Coverage {
            width: w,
            height: h,
            reached,
        }
    }
}

/// Where a mesh puts an image: its texture coordinates and the corners of the triangles drawn
/// with it, from which [`Coverage`] is made. Its digest keys an upload, so the animations of a
/// batch, each uploading the rig's mesh again, find their image without rasterising anew.
pub(super) struct Layout<'a> {
    pub uvs: &'a Uvs<'a>,
    /// Three vertex indices per triangle.
    pub corners: Vec<u32>,
}

/// A mesh's texture coordinates with their digest, taken once for all the images on them.
pub(super) struct Uvs<'a> {
    coords: &'a [[f32; 2]],
    digest: [u8; 32],
}

impl<'a> Uvs<'a> {
    pub fn new(coords: &'a [[f32; 2]]) -> Self {
        use sha2::Digest;
        let mut h = sha2::Sha256::new();
        h.update(bytemuck::cast_slice::<[f32; 2], u8>(coords));
        h.update((coords.len() as u64).to_le_bytes());
        Uvs {
            coords,
            digest: h.finalize().into(),
        }
    }
}

impl Layout<'_> {
    pub fn digest(&self) -> [u8; 32] {
        use sha2::Digest;
        let mut h = sha2::Sha256::new();
        h.update(self.uvs.digest);
        h.update(bytemuck::cast_slice::<u32, u8>(&self.corners));
        h.finalize().into()
    }

    /// The texels of a `width × height` image these triangles reach.
    pub fn coverage(&self, width: u32, height: u32) -> Coverage {
        let triangles = self.corners.chunks_exact(3).map(|c| [c[0], c[1], c[2]]);
        Coverage::of_triangles(width, height, self.uvs.coords, triangles)
    }
}

/// Twice the signed area of triangle `a b c`.
fn cross(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

/// Whether `q` lies inside triangle `p` (of signed double area `area`) or within half a texel
/// of its edges' lines; a triangle without area reaches the texels its corners lie in.
fn within_half_a_texel(p: &[[f64; 2]; 3], area: f64, q: [f64; 2]) -> bool {
    if area.abs() < 1e-12 {
        return p
            .iter()
            .any(|c| (c[0] - q[0]).abs() <= 0.5 && (c[1] - q[1]).abs() <= 0.5);
    }
    (0..3).all(|k| {
        let (a, b) = (p[k], p[(k + 1) % 3]);
        let length = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
        // Distance of q inside edge a→b (negative outside), whatever the winding.
        cross(a, b, q) * area.signum() / length.max(1e-12) >= -0.5
    })
}

/// The mip chain of an sRGB RGBA image, level 0 first, each level half the one before (at
/// least 1 pixel), every texel the mean of up to 2×2 texels of the level above in linear light
/// (averaging sRGB values would darken fine detail such as brows and lashes). Only reached
/// texels ([`Coverage`]) count where a texel has any; at every level, level 0 included, the
/// [`RINGS`] rings of unreached texels around the reached ones take their reached neighbours'
/// mean, so filtering near a part's edge reads the part, not the gutter.
pub(super) fn mip_chain(
    width: u32,
    height: u32,
    rgba: &[u8],
    coverage: Coverage,
) -> Vec<(u32, u32, Vec<u8>)> {
    let srgb = Srgb8::new();
    let (w0, h0) = (width as usize, height as usize);
    let mut valid = if coverage.width == w0 && coverage.height == h0 {
        coverage.reached
    } else {
        vec![true; w0 * h0]
    };
    let mut level0 = rgba.to_vec();
    fill_rings(w0, h0, &mut level0, &mut valid, &srgb);
    let mut levels = vec![(width, height, level0)];
    while let Some((w, h, above)) = levels.last().filter(|(w, h, _)| *w > 1 || *h > 1) {
        let (w, h) = (*w as usize, *h as usize);
        let (nw, nh) = ((w / 2).max(1), (h / 2).max(1));
        let mut out = Vec::with_capacity(4 * nw * nh);
        let mut next_valid = Vec::with_capacity(nw * nh);
        for y in 0..nh {
            for x in 0..nw {
                // An odd side's last texel of the level below takes three texels, not two,
                // so the row or column left over is not dropped.
                let span = |i: usize, n: usize, side: usize| {
                    2 * i..if i + 1 == n { side } else { 2 * i + 2 }
                };
                let (xs, ys) = (span(x, nw, w), span(y, nh, h));
                let children = || {
                    ys.clone()
                        .flat_map(|sy| xs.clone().map(move |sx| sy * w + sx))
                };
                let any_valid = children().any(|t| valid[t]);
                let used = children().filter(|&t| valid[t] || !any_valid);
                out.extend(srgb.mean(above, used).expect("every texel has children"));
                next_valid.push(any_valid);
            }
        }
        fill_rings(nw, nh, &mut out, &mut next_valid, &srgb);
        valid = next_valid;
        levels.push((nw as u32, nh as u32, out));
    }
    levels
}

/// 8-bit sRGB RGBA texels to linear light and back (alpha stays linear); decoding through a
/// table, as every texel of a large image is read several times.
struct Srgb8 {
    decode: Vec<f32>,
}

impl Srgb8 {
    fn new() -> Self {
        Srgb8 {
            decode: (0..=255u8).map(crate::frame::srgb8_to_linear).collect(),
        }
    }

    fn linear(&self, t: &[u8]) -> [f32; 4] {
        [
            self.decode[t[0] as usize],
            self.decode[t[1] as usize],
            self.decode[t[2] as usize],
            f32::from(t[3]) / 255.0,
        ]
    }

    /// The linear-light mean of texels `indices` of `texels`, encoded; `None` for no texels.
    fn mean(&self, texels: &[u8], indices: impl Iterator<Item = usize>) -> Option<[u8; 4]> {
        let mut sum = [0.0f32; 4];
        let mut count = 0.0;
        for t in indices {
            let c = self.linear(&texels[4 * t..4 * t + 4]);
            for k in 0..4 {
                sum[k] += c[k];
            }
            count += 1.0;
        }
        (count > 0.0).then(|| Srgb8::encode(sum.map(|s| s / count)))
    }

    fn encode(c: [f32; 4]) -> [u8; 4] {
        let srgb = |c: f32| (crate::frame::linear_to_srgb(c) * 255.0).round() as u8;
        [
            srgb(c[0]),
            srgb(c[1]),
            srgb(c[2]),
            (c[3] * 255.0).round() as u8,
        ]
    }
}

/// Gives the [`RINGS`] rings of invalid texels around the valid ones (8-neighbours, wrapping
/// as the sampler repeats) the linear mean of their valid neighbours, ring by ring, and marks
/// them valid.
fn fill_rings(w: usize, h: usize, texels: &mut [u8], valid: &mut [bool], srgb: &Srgb8) {
    if valid.iter().all(|&v| v) || !valid.iter().any(|&v| v) {
        return;
    }
    // Neighbouring columns and rows, wrapping as the sampler repeats.
    let left_right: Vec<[usize; 3]> = (0..w).map(|x| [(x + w - 1) % w, x, (x + 1) % w]).collect();
    let up_down: Vec<[usize; 3]> = (0..h).map(|y| [(y + h - 1) % h, y, (y + 1) % h]).collect();
    for _ in 0..RINGS {
        let before = valid.to_vec();
        let mut filled = Vec::new();
        for (y, rows) in up_down.iter().enumerate() {
            for (x, columns) in left_right.iter().enumerate() {
                if before[y * w + x] {
                    continue;
                }
                let neighbours = (rows.iter())
                    .flat_map(|&ny| columns.iter().map(move |&nx| ny * w + nx))
                    .filter(|&t| before[t]);
                if let Some(c) = srgb.mean(texels, neighbours) {
                    filled.push((y * w + x, c));
                }
            }
        }
        for (t, c) in filled {
            texels[4 * t..4 * t + 4].copy_from_slice(&c);
            valid[t] = true;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn full_chain(w: u32, h: u32, rgba: &[u8]) -> Vec<(u32, u32, Vec<u8>)> {
        mip_chain(w, h, rgba, Coverage::full(w, h))
    }

    #[test]
    fn each_mip_level_is_half_the_one_above_averaged_in_linear_light() {
        // Black and white columns: the 1×1 level is their linear mean, sRGB 188, not 128.
        let rgba = [[0, 0, 0, 255], [255, 255, 255, 255]].repeat(2).concat();
        let levels = full_chain(2, 2, &rgba);
        assert_eq!(levels.len(), 2);
        assert_eq!(levels[1], (1, 1, vec![188, 188, 188, 255]));
        // Odd sides: the last texel takes the row or column left over (a 3×3 image with a
        // white last row and column is 5/9 white at 1×1, linear 0.556: sRGB 197).
        let odd: Vec<u8> = (0..9)
            .flat_map(|i| {
                let c = if i % 3 == 2 || i / 3 == 2 { 255 } else { 0 };
                [c, c, c, 255]
            })
            .collect();
        assert_eq!(full_chain(3, 3, &odd)[1], (1, 1, vec![197, 197, 197, 255]));
        let sizes: Vec<(u32, u32)> = full_chain(5, 3, &[7; 4 * 15])
            .iter()
            .map(|(w, h, texels)| {
                assert_eq!(texels.len(), 4 * (w * h) as usize);
                assert!(texels.iter().all(|&t| t == 7), "a flat image stays flat");
                (*w, *h)
            })
            .collect();
        assert_eq!(sizes, [(5, 3), (2, 1), (1, 1)]);
    }

    /// A 32 × 32 image: red on texels 7..23 a side (not aligned with the 2×2 means), which
    /// two triangles cover, black around.
    fn island() -> (Vec<u8>, Coverage) {
        let rgba: Vec<u8> = (0..32 * 32)
            .flat_map(|i| {
                let (x, y) = (i % 32, i / 32);
                if (7..23).contains(&x) && (7..23).contains(&y) {
                    [200, 30, 30, 255]
                } else {
                    [0, 0, 0, 255]
                }
            })
            .collect();
        // Corners on the centres of texels 7 and 22.
        let (a, b) = (7.5 / 32.0, 22.5 / 32.0);
        let uvs = [[a, a], [b, a], [b, b], [a, b]];
        let coverage = Coverage::of_triangles(32, 32, &uvs, [[0, 1, 2], [0, 2, 3]]);
        (rgba, coverage)
    }

    #[test]
    fn the_gutter_around_a_uv_island_never_reaches_its_mip_levels() {
        let (rgba, coverage) = island();
        let reached = |x: usize, y: usize| coverage.reached[y * 32 + x];
        assert!(reached(7, 7) && reached(22, 22) && reached(7, 15));
        assert!(!reached(6, 15) && !reached(23, 15) && !reached(15, 23) && !reached(0, 0));
        let levels = mip_chain(32, 32, &rgba, coverage);
        assert_eq!(levels.len(), 6);
        let texel = |levels: &[(u32, u32, Vec<u8>)], l: usize, x: usize, y: usize| {
            let (w, _, t) = &levels[l];
            let at = 4 * (y * *w as usize + x);
            t[at..at + 3].to_vec()
        };
        let red = [200, 30, 30];
        // Level 0: the island as painted; the two gutter rings around it take its colour,
        // texels further out keep theirs.
        assert_eq!(texel(&levels, 0, 15, 15), red);
        assert_eq!(texel(&levels, 0, 5, 15), red);
        assert_eq!(texel(&levels, 0, 24, 15), red);
        assert_eq!(texel(&levels, 0, 1, 15), [0, 0, 0]);
        // Level 1: texel 3 averages texels 6 (gutter) and 7 (island): the island's red, and
        // the two rings outside it too; a plain 2×2 mean darkens it.
        for x in [3, 2, 1] {
            assert_eq!(texel(&levels, 1, x, 8), red, "level 1 at {x}");
        }
        let plain = full_chain(32, 32, &rgba);
        assert_ne!(texel(&plain, 1, 3, 8), red);
        assert_eq!(texel(&plain, 1, 2, 8), [0, 0, 0]);
        // Every coarser level: red wherever the island or its rings are.
        for (l, x) in [(2, 1), (3, 0), (4, 0), (5, 0)] {
            let (w, h, _) = levels[l];
            let mid = (h / 2) as usize;
            assert_eq!(texel(&levels, l, x, mid), red, "level {l} ({w}x{h}) at {x}");
        }
    }

    #[test]
    fn coverages_tell_layouts_apart_and_wrap_like_the_sampler() {
        // Layouts are told apart: the same coordinates and triangles give the same key and
        // the same texels; other coordinates another key.
        let (_, coverage) = island();
        let (a, b) = (7.5 / 32.0, 22.5 / 32.0);
        let uvs = [[a, a], [b, a], [b, b], [a, b]];
        let digest = |uvs: &[[f32; 2]], corners: Vec<u32>| {
            let uvs = Uvs::new(uvs);
            Layout { uvs: &uvs, corners }.digest()
        };
        let square = || vec![0, 1, 2, 0, 2, 3];
        assert_eq!(digest(&uvs, square()), digest(&uvs, square()));
        let on_uvs = Uvs::new(&uvs);
        let layout = Layout {
            uvs: &on_uvs,
            corners: square(),
        };
        assert_eq!(layout.coverage(32, 32).reached, coverage.reached);
        let moved = uvs.map(|[u, v]| [u + 0.25, v]);
        assert_ne!(digest(&moved, square()), digest(&uvs, square()));
        assert_ne!(digest(&uvs, vec![0, 1, 2]), digest(&uvs, square()));
        // A triangle past the right edge (u 1.1 … 1.3) reaches texels at u 0.1 … 0.3.
        let uvs = [[1.1, 0.5], [1.3, 0.5], [1.2, 0.6]];
        let wrapped = Coverage::of_triangles(32, 32, &uvs, [[0, 1, 2]]);
        assert!(wrapped.reached[16 * 32 + 6]);
        assert!(!wrapped.reached[16 * 32 + 20]);
        // A tiling layout, every triangle on the whole image: given up on, all reached.
        let tiles = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]];
        let tiled = Coverage::of_triangles(32, 32, &tiles, (0..100).map(|_| [0, 1, 2]));
        assert!(tiled.reached.iter().all(|&r| r));
        // Coordinates that are not numbers: everything counts as reached.
        let nan = Coverage::of_triangles(32, 32, &[[f32::NAN; 2]; 3], [[0, 1, 2]]);
        assert!(nan.reached.iter().all(|&r| r));
    }
}
