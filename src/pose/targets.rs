//! What the poser is asked to show in one frame: per part, the blended signed gene values.
//!
//! Everything here is in gene units (−1…1, after the symmetry decisions of SPEC §2); the rig's
//! limits turn them into millimetres and degrees in [`super::Poser`]. Blending happens in gene
//! units, so a frame halfway between two expressions shows the genes halfway between.

use crate::genome::{EyeTarget, KeyPointDeltas, Part, TargetExpression, KEY_POINTS};
use std::ops::Range;

/// Signed gene values of all six parts for one frame.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct PoseTargets {
    /// (Δx, Δy, Δz) per key point, key point 1 at index 0.
    pub key_points: KeyPointDeltas,
    /// Left then right eye: gaze and lid closure.
    pub eyes: [EyeTarget; 2],
    /// (pitch, yaw, roll) amplitudes, 0 on axes whose flag is off.
    pub head: [f64; 3],
}

/// Key points moved by a part (SPEC §2): brow L = 1–3, brow R = 4–6, mouth = 7–10 (0-based
/// ranges); eyes and head move none.
pub fn key_points_of(part: Part) -> Range<usize> {
    match part {
        Part::BrowL => 0..3,
        Part::BrowR => 3..6,
        Part::Mouth => 6..KEY_POINTS,
        Part::EyeL | Part::EyeR | Part::Head => 0..0,
    }
}

/// Exact at both ends (t = 0 gives `a`, t = 1 gives `b` bit for bit), so a part that reaches its
/// target shows exactly the target genes.
fn lerp(a: f64, b: f64, t: f64) -> f64 {
    a * (1.0 - t) + b * t
}

impl PoseTargets {
    /// The neutral face (Expression 0): every value 0.
    pub fn neutral() -> Self {
        Self::default()
    }

    /// A target expression as decoded, with symmetry and head flags applied.
    pub fn of_expression(e: &TargetExpression) -> Self {
        PoseTargets {
            key_points: e.effective_key_points(),
            eyes: e.effective_eyes(),
            head: e.effective_head(),
        }
    }

    /// `a·(1 − t) + b·t` for every value.
    pub fn lerp(a: &Self, b: &Self, t: f64) -> Self {
        let mut out = *a;
        for (o, bk) in out.key_points.iter_mut().zip(&b.key_points) {
            for (x, y) in o.iter_mut().zip(bk) {
                *x = lerp(*x, *y, t);
            }
        }
        for (o, be) in out.eyes.iter_mut().zip(&b.eyes) {
            o.gaze_v = lerp(o.gaze_v, be.gaze_v, t);
            o.gaze_h = lerp(o.gaze_h, be.gaze_h, t);
            o.closure = lerp(o.closure, be.closure, t);
        }
        for (x, y) in out.head.iter_mut().zip(&b.head) {
            *x = lerp(*x, *y, t);
        }
        out
    }

    /// Copies the values that belong to `part` from `source`, leaving the other parts alone:
    /// how six independently timed parts make one frame.
    pub fn set_part(&mut self, part: Part, source: &Self) {
        match part {
            Part::EyeL => self.eyes[0] = source.eyes[0],
            Part::EyeR => self.eyes[1] = source.eyes[1],
            Part::Head => self.head = source.head,
            _ => {
                for k in key_points_of(part) {
                    self.key_points[k] = source.key_points[k];
                }
            }
        }
    }

    /// Only `part`'s values of `self`, everything else neutral.
    pub fn only(&self, part: Part) -> Self {
        let mut out = Self::neutral();
        out.set_part(part, self);
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::genome::Chromosome;

    #[test]
    fn parts_partition_the_values() {
        let c = Chromosome::random(&mut crate::rng::seeded(3));
        let full = PoseTargets::of_expression(&c.decode().expressions[0]);
        let mut rebuilt = PoseTargets::neutral();
        for part in Part::ALL {
            rebuilt.set_part(part, &full.only(part));
        }
        assert_eq!(rebuilt, full);
        assert_eq!(full.only(Part::BrowR).key_points[2], [0.0; 3]);
        assert_eq!(full.only(Part::BrowR).key_points[3], full.key_points[3]);
    }

    #[test]
    fn lerp_hits_both_ends_and_the_middle() {
        let c = Chromosome::random(&mut crate::rng::seeded(4));
        let a = PoseTargets::of_expression(&c.decode().expressions[0]);
        let b = PoseTargets::of_expression(&c.decode().expressions[1]);
        assert_eq!(PoseTargets::lerp(&a, &b, 0.0), a);
        assert_eq!(PoseTargets::lerp(&a, &b, 1.0), b);
        let m = PoseTargets::lerp(&a, &b, 0.5);
        assert!((m.eyes[1].closure - (a.eyes[1].closure + b.eyes[1].closure) / 2.0).abs() < 1e-15);
    }
}
