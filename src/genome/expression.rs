//! One target expression (segment C1 or C3) as typed data, with the symmetry and head-flag
//! decisions of SPEC §2 applied by the `effective_*` accessors.

/// Number of key points (paper Fig. 1): 1–3 left brow, 4–6 right brow, 7/8 mouth corners
/// left/right, 9 upper-lip mid, 10 lower-lip mid.
pub const KEY_POINTS: usize = 10;

/// Signed gene values (−1…1) for the (Δx, Δy, Δz) of each key point, key point 1 at index 0.
/// Multiply by the rig's per-axis limits to get model-unit displacements.
pub type KeyPointDeltas = [[f64; 3]; KEY_POINTS];

/// Gaze and lid of one eye, as signed gene values.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct EyeTarget {
    /// Up (+) / down (−) gaze.
    pub gaze_v: f64,
    /// Left (+, the face's own left) / right (−) gaze.
    pub gaze_h: f64,
    /// Upper lid: 0 neutral, +1 fully closed, −1 wide open.
    pub closure: f64,
}

/// Head rotation genes: per axis (pitch, yaw, roll) an on-flag and an amplitude.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct HeadTarget {
    pub on: [bool; 3],
    pub amplitude: [f64; 3],
}

/// The raw genes of one target expression, by meaning.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct TargetExpression {
    /// (Δx, Δy) of key points 1–6 (genes 1–12).
    pub brows: [[f64; 2]; 6],
    /// Gene 13.
    pub brows_symmetric: bool,
    /// Left then right eye (genes 14–19).
    pub eyes: [EyeTarget; 2],
    /// Gene 20.
    pub eyes_symmetric: bool,
    /// (Δx, Δy) of key points 7 and 8 (genes 21–24).
    pub mouth_corners: [[f64; 2]; 2],
    /// (Δx, Δy, Δz) of key points 9 and 10 (genes 25–30: x9, y9, x10, y10, z9, z10).
    pub lip_mids: [[f64; 3]; 2],
    /// Gene 31.
    pub mouth_symmetric: bool,
    /// Genes 32–37.
    pub head: HeadTarget,
}

fn flag(v: f64) -> bool {
    v == 1.0
}

fn unflag(b: bool) -> f64 {
    f64::from(u8::from(b))
}

/// Mirror a left-side (Δx, Δy) onto the right: x is negated, y kept (SPEC §2, symmetry).
fn mirror([x, y]: [f64; 2]) -> [f64; 2] {
    [-x, y]
}

impl TargetExpression {
    /// From the 37 genes of C1 or C3.
    pub(super) fn from_genes(g: &[f64]) -> Self {
        let xy = |i: usize| [g[i], g[i + 1]];
        let eye = |i: usize| EyeTarget {
            gaze_v: g[i],
            gaze_h: g[i + 1],
            closure: g[i + 2],
        };
        TargetExpression {
            brows: [xy(0), xy(2), xy(4), xy(6), xy(8), xy(10)],
            brows_symmetric: flag(g[12]),
            eyes: [eye(13), eye(16)],
            eyes_symmetric: flag(g[19]),
            mouth_corners: [xy(20), xy(22)],
            lip_mids: [[g[24], g[25], g[28]], [g[26], g[27], g[29]]],
            mouth_symmetric: flag(g[30]),
            head: HeadTarget {
                on: [flag(g[31]), flag(g[32]), flag(g[33])],
                amplitude: [g[34], g[35], g[36]],
            },
        }
    }

    /// Into the 37 genes of C1 or C3; inverse of `from_genes`.
    pub(super) fn write_genes(&self, g: &mut [f64]) {
        for (i, b) in self.brows.iter().enumerate() {
            g[2 * i..2 * i + 2].copy_from_slice(b);
        }
        g[12] = unflag(self.brows_symmetric);
        for (i, e) in self.eyes.iter().enumerate() {
            g[13 + 3 * i..16 + 3 * i].copy_from_slice(&[e.gaze_v, e.gaze_h, e.closure]);
        }
        g[19] = unflag(self.eyes_symmetric);
        g[20..22].copy_from_slice(&self.mouth_corners[0]);
        g[22..24].copy_from_slice(&self.mouth_corners[1]);
        let [u, l] = self.lip_mids;
        g[24..30].copy_from_slice(&[u[0], u[1], l[0], l[1], u[2], l[2]]);
        g[30] = unflag(self.mouth_symmetric);
        for a in 0..3 {
            g[31 + a] = unflag(self.head.on[a]);
            g[34 + a] = self.head.amplitude[a];
        }
    }

    /// Key-point deltas with the symmetry decisions applied: when a pair's flag is on, the right
    /// brow (4–6) mirrors the left (1–3) and corner 8 mirrors corner 7. Lip mids sit on the
    /// midline and keep their own genes.
    pub fn effective_key_points(&self) -> KeyPointDeltas {
        let mut brows = self.brows;
        if self.brows_symmetric {
            for i in 0..3 {
                brows[3 + i] = mirror(brows[i]);
            }
        }
        let mut corners = self.mouth_corners;
        if self.mouth_symmetric {
            corners[1] = mirror(corners[0]);
        }
        let mut out = [[0.0; 3]; KEY_POINTS];
        for (o, [x, y]) in out.iter_mut().zip(brows.iter().chain(&corners)) {
            *o = [*x, *y, 0.0];
        }
        out[8] = self.lip_mids[0];
        out[9] = self.lip_mids[1];
        out
    }

    /// Both eyes with the symmetry decision applied: when on, the right eye copies the left's
    /// gaze and closure unchanged (conjugate gaze, never cross-eyed).
    pub fn effective_eyes(&self) -> [EyeTarget; 2] {
        if self.eyes_symmetric {
            [self.eyes[0]; 2]
        } else {
            self.eyes
        }
    }

    /// Signed (pitch, yaw, roll) gene values, 0 on any axis whose flag is off.
    pub fn effective_head(&self) -> [f64; 3] {
        std::array::from_fn(|a| {
            if self.head.on[a] {
                self.head.amplitude[a]
            } else {
                0.0
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use crate::genome::Chromosome;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn symmetric_flags_mirror_left_onto_right(seed in any::<u64>()) {
            let mut c = Chromosome::random(&mut crate::rng::seeded(seed));
            for n in [13, 20, 31] {
                c.set(n, 1.0).unwrap();
            }
            let e = c.decode().expressions[0];
            let k = e.effective_key_points();
            for i in 0..3 {
                prop_assert_eq!(k[3 + i], [-k[i][0], k[i][1], 0.0]);
                prop_assert_eq!(k[i], [c.get(1 + 2 * i), c.get(2 + 2 * i), 0.0]);
            }
            prop_assert_eq!(k[7], [-c.get(21), c.get(22), 0.0]);
            let eyes = e.effective_eyes();
            prop_assert_eq!(eyes[0], eyes[1]);
            prop_assert_eq!(eyes[0].closure, c.get(16));
        }

        #[test]
        fn asymmetric_keeps_each_side(seed in any::<u64>()) {
            let mut c = Chromosome::random(&mut crate::rng::seeded(seed));
            for n in [13 + 67, 20 + 67, 31 + 67] {
                c.set(n, 0.0).unwrap();
            }
            let e = c.decode().expressions[1];
            let k = e.effective_key_points();
            prop_assert_eq!(k[4], [c.get(67 + 9), c.get(67 + 10), 0.0]);
            prop_assert_eq!(k[7], [c.get(67 + 23), c.get(67 + 24), 0.0]);
            prop_assert_eq!(e.effective_eyes()[1].gaze_h, c.get(67 + 18));
        }
    }

    #[test]
    fn lip_mid_genes_map_to_key_points_9_and_10() {
        let mut c = Chromosome::neutral();
        for (n, v) in [
            (25, 0.1),
            (26, 0.2),
            (27, 0.3),
            (28, 0.4),
            (29, 0.5),
            (30, 0.6),
        ] {
            c.set(n, v).unwrap();
        }
        let k = c.decode().expressions[0].effective_key_points();
        assert_eq!(k[8], [0.1, 0.2, 0.5]);
        assert_eq!(k[9], [0.3, 0.4, 0.6]);
    }

    #[test]
    fn head_axes_rotate_only_when_flagged() {
        let mut c = Chromosome::neutral();
        for (n, v) in [(35, 0.5), (36, -0.5), (37, 0.25), (33, 1.0)] {
            c.set(n, v).unwrap();
        }
        assert_eq!(c.decode().expressions[0].effective_head(), [0.0, -0.5, 0.0]);
    }
}
