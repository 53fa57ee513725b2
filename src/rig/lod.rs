//! A rig on a simplified mesh (`--lod`): the same rig, with every per-vertex field restricted
//! to the vertices the simplified mesh keeps. Those vertices sit at their full-mesh rest
//! positions, so their DFFD coordinates (SPEC §4), lid weights and wrinkle strengths are the
//! full mesh's: posing the simplified rig moves each kept vertex exactly where posing the full
//! rig would.

use super::Rig;
use crate::render::{simplify, Simplified};

/// How much the lid and wrinkle weights count in the simplifier's error, beside colour: their
/// edges (the lid line, the fold lines) keep their vertices.
const RIG_ATTRIBUTE_WEIGHT: f32 = 1.0;

impl Rig {
    /// This rig on its mesh simplified to about `target_triangles` (see
    /// [`crate::render::simplify`]): the lid lines, fold lines, colour edges and silhouette keep
    /// their vertices.
    pub fn level_of_detail(&self, target_triangles: usize) -> Rig {
        let mut extra: Vec<(&[f32], f32)> = self
            .eyes
            .iter()
            .map(|e| (e.lid_weights.as_slice(), RIG_ATTRIBUTE_WEIGHT))
            .collect();
        if !self.wrinkles.is_empty() {
            extra.push((self.wrinkles.as_slice(), RIG_ATTRIBUTE_WEIGHT));
        }
        let lod = simplify(&self.mesh, target_triangles, &extra);
        self.restricted(lod)
    }

    /// This rig on `lod`, a simplification of its mesh.
    fn restricted(&self, lod: Simplified) -> Rig {
        let n = self.mesh.positions.len();
        let keep = |values: &[f32]| lod.restrict(values, n);
        let mut rig = self.clone();
        rig.mask = keep(&self.mask);
        rig.wrinkles = keep(&self.wrinkles);
        for region in &mut rig.regions {
            region.weights = keep(&region.weights);
        }
        for eye in &mut rig.eyes {
            eye.lid_weights = keep(&eye.lid_weights);
        }
        // Every group survives, an empty one (a rig without eyes) as an empty range.
        rig.mesh = lod.mesh;
        rig
    }
}

#[cfg(test)]
mod tests {
    use crate::pose::{PoseTargets, Poser};
    use crate::rig::Rig;

    #[test]
    fn posing_the_simplified_rig_moves_each_kept_vertex_as_the_full_rig_does() {
        let rig = Rig::default_head();
        let lod = rig.level_of_detail(rig.mesh.triangle_count() / 3);
        assert!(lod.mesh.triangle_count() < rig.mesh.triangle_count() / 2);
        for name in ["skin", "eye_l", "eye_r", "mouth_cavity", "tongue"] {
            let g = lod.mesh.group(name).expect(name);
            assert!(
                g.triangles.end > g.triangles.start,
                "{name} lost its triangles"
            );
        }
        let full = Poser::new(&rig).unwrap();
        let small = Poser::new(&lod).unwrap();
        let mut targets = PoseTargets::neutral();
        targets.key_points[6] = [0.6, 1.0, 0.3];
        targets.key_points[9][1] = -0.8;
        targets.eyes[0].closure = 0.8;
        targets.eyes[1].gaze_v = 0.5;
        targets.eyes[1].gaze_h = -0.4;
        targets.head = [0.3, -0.5, 0.2];
        let (a, b) = (full.pose(&targets), small.pose(&targets));
        // The source index of each kept vertex: positions are unique on the default head.
        let mut moved = 0;
        let source: std::collections::HashMap<[u32; 3], usize> = rig
            .mesh
            .positions
            .iter()
            .enumerate()
            .map(|(i, p)| (p.to_array().map(f32::to_bits), i))
            .collect();
        for (v, p) in lod.mesh.positions.iter().enumerate() {
            let s = source[&p.to_array().map(f32::to_bits)];
            let d = (b.positions[v] - a.positions[s]).length();
            assert!(d < 1e-4, "vertex {v} (full {s}) off by {d}");
            moved += usize::from((a.positions[s] - rig.mesh.positions[s]).length() > 0.1);
        }
        assert!(moved > 100, "the pose moved {moved} kept vertices");
    }
}
