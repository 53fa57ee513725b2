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
