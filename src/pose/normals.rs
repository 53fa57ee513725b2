//! Normals that follow the pose: recomputed where the skin deforms, turned where a part only
//! moves rigidly (eyeballs, and the masked-off back of the head under head rotation). Both are
//! exact — a rigid motion turns area-weighted normals with it — and turning is cheaper than
//! re-accumulating triangles, so a frame only pays for the deforming region.

use glam::{Mat3, Quat, Vec3};

/// Which vertices' normals are recomputed per frame, and which turn with their rigid class.
pub(super) struct NormalPlan {
    /// Area-weighted normals of the rest mesh ([`crate::mesh::compute_normals`]).
    rest: Vec<Vec3>,
    /// Vertices whose normal is recomputed: every vertex of a triangle touching a deforming
    /// vertex.
    recompute: Vec<u32>,
    /// Triangles touching `recompute`, in mesh order (so the rest pose reproduces
    /// `compute_normals` bit for bit).
    triangles: Vec<[u32; 3]>,
    /// Vertices of `triangles` (a superset of `recompute`), zeroed before accumulating.
    touched: Vec<u32>,
    /// The other vertices by rigid class: 0 = skin and anything else (head motion only),
    /// 1 / 2 = left / right eyeball (gaze, then head).
    rigid: [Vec<u32>; 3],
    /// Per `recompute` vertex, the length of its rest area-weighted normal sum: twice the area
    /// of its triangles, so the posed length over it is how much the skin there stretched.
    rest_area: Vec<f32>,
}

/// Area compression (rest over posed) at which a wrinkle line starts to show, and at which it
/// is deepest.
const CREASE_START: f32 = 1.04;
const CREASE_FULL: f32 = 1.25;

impl NormalPlan {
    /// `class[v]` is the vertex's rigid class (see `rigid`); `deforming[v]` marks vertices that
    /// move non-rigidly (DFFD, lids). Vertices of triangles that mix classes count as deforming.
    /// Indices must be in range (checked by the caller).
    pub(super) fn new(
        positions: &[Vec3],
        indices: &[u32],
        class: &[u8],
        deforming: &[bool],
    ) -> Self {
        let n = positions.len();
        let mut rest = Vec::new();
        crate::mesh::compute_normals(positions, indices, &mut rest);
        let tris: Vec<[u32; 3]> = indices
            .chunks_exact(3)
            .map(|t| [t[0], t[1], t[2]])
            .collect();
        let mut source = deforming.to_vec();
        for t in &tris {
            let c = t.map(|v| class[v as usize]);
            if c[0] != c[1] || c[1] != c[2] {
                t.iter().for_each(|&v| source[v as usize] = true);
            }
        }
        let mut recompute_flag = vec![false; n];
        for t in &tris {
            if t.iter().any(|&v| source[v as usize]) {
                t.iter().for_each(|&v| recompute_flag[v as usize] = true);
            }
        }
        let triangles: Vec<[u32; 3]> = tris
            .into_iter()
            .filter(|t| t.iter().any(|&v| recompute_flag[v as usize]))
            .collect();
        let mut touched_flag = vec![false; n];
        for t in &triangles {
            t.iter().for_each(|&v| touched_flag[v as usize] = true);
        }
        let list = |f: &dyn Fn(usize) -> bool| (0..n).filter(|&v| f(v)).map(|v| v as u32).collect();
        let recompute: Vec<u32> = list(&|v| recompute_flag[v]);
        let mut sums = vec![Vec3::ZERO; n];
        accumulate(&triangles, positions, &mut sums);
        let rest_area = recompute
            .iter()
            .map(|&v| sums[v as usize].length())
            .collect();
        NormalPlan {
            rest_area,
            recompute,
            touched: list(&|v| touched_flag[v]),
            rigid: std::array::from_fn(|c| list(&|v| !recompute_flag[v] && class[v] == c as u8)),
            triangles,
            rest,
        }
    }

    /// Normals of `positions` into `out`; `rotations[c]` is the rigid motion of class c.
    /// With `creases` = (wrinkle weight per vertex, output), also how deep a fold each vertex
    /// shows: its wrinkle weight where the skin around it is compressed.
    pub(super) fn apply(
        &self,
        positions: &[Vec3],
        rotations: [Quat; 3],
        out: &mut Vec<Vec3>,
        creases: Option<(&[f32], &mut Vec<f32>)>,
    ) {
        out.resize(positions.len(), Vec3::ZERO);
        for &v in &self.touched {
            out[v as usize] = Vec3::ZERO;
        }
        accumulate(&self.triangles, positions, out);
        if let Some((wrinkles, creases)) = creases {
            creases.clear();
            creases.resize(positions.len(), 0.0);
            for (&v, &rest) in self.recompute.iter().zip(&self.rest_area) {
                let w = wrinkles[v as usize];
                if w > 0.0 {
                    let compression = rest / out[v as usize].length().max(1e-12);
                    let t = ((compression - CREASE_START) / (CREASE_FULL - CREASE_START))
                        .clamp(0.0, 1.0);
                    creases[v as usize] = w * t * t * (3.0 - 2.0 * t);
                }
            }
        }
        for &v in &self.recompute {
            let n = &mut out[v as usize];
            *n = n.try_normalize().unwrap_or(Vec3::Z);
        }
        for (vertices, q) in self.rigid.iter().zip(rotations) {
            if q == Quat::IDENTITY {
                for &v in vertices {
                    out[v as usize] = self.rest[v as usize];
                }
            } else {
                let m = Mat3::from_quat(q);
                for &v in vertices {
                    out[v as usize] = m * self.rest[v as usize];
                }
            }
        }
    }

    /// The rest normals.
    pub(super) fn rest(&self) -> &[Vec3] {
        &self.rest
    }

    /// How many normals are recomputed per frame (the rest are turned).
    pub(super) fn recomputed(&self) -> usize {
        self.recompute.len()
    }
}

/// Adds each triangle's area-weighted normal (twice its area along its normal) to its corners.
fn accumulate(triangles: &[[u32; 3]], positions: &[Vec3], out: &mut [Vec3]) {
    for &[a, b, c] in triangles {
        let (a, b, c) = (a as usize, b as usize, c as usize);
        let n = (positions[b] - positions[a]).cross(positions[c] - positions[a]);
        out[a] += n;
        out[b] += n;
        out[c] += n;
    }
}
