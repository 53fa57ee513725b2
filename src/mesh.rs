//! Triangle meshes as plain data: the hand-off between the rig, the poser and the renderer.
//!
//! A `Mesh` knows nothing of genes or cameras. Parts of the head (`skin`, `eye_l`, `eye_r`,
//! `mouth_cavity`, …) are contiguous vertex and triangle ranges named by [`Group`]s, so that the
//! poser can rotate an eyeball rigidly and an exporter can write OBJ objects back out.

use glam::Vec3;
use std::ops::Range;

/// A named part of a mesh: a contiguous range of vertices and of triangles.
#[derive(Clone, Debug, PartialEq)]
pub struct Group {
    pub name: String,
    /// Vertex indices `vertices.start..vertices.end` belong to this group.
    pub vertices: Range<u32>,
    /// Triangles `triangles.start..triangles.end` (index `3 * t ..= 3 * t + 2` of `indices`).
    pub triangles: Range<u32>,
}

/// Indexed triangle mesh with per-vertex colour and gloss; front faces are counter-clockwise.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    pub positions: Vec<Vec3>,
    pub normals: Vec<Vec3>,
    /// Linear-light RGB albedo per vertex.
    pub colors: Vec<[f32; 3]>,
    /// Specular strength per vertex: 0 matte skin … 1 wet (eyes, lips).
    pub gloss: Vec<f32>,
    /// How deep a fold each vertex shows in this pose, 0 (smooth) … 1 (deepest); empty for
    /// none. Posing fills it where the rig has wrinkle lines and the skin is compressed.
    pub creases: Vec<f32>,
    pub indices: Vec<u32>,
    pub groups: Vec<Group>,
}

impl Mesh {
    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// The group with this name, if any.
    pub fn group(&self, name: &str) -> Option<&Group> {
        self.groups.iter().find(|g| g.name == name)
    }

    /// Axis-aligned bounds `(min, max)` of the positions; `None` for an empty mesh.
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        let first = *self.positions.first()?;
        Some(
            self.positions
                .iter()
                .fold((first, first), |(lo, hi), &p| (lo.min(p), hi.max(p))),
        )
    }

    /// Area-weighted smooth vertex normals, written into `normals` (resized to match).
    /// Used after every deformation, so normals always follow the posed shape.
    pub fn recompute_normals(&mut self) {
        compute_normals(&self.positions, &self.indices, &mut self.normals);
    }
}

/// Area-weighted vertex normals of `positions` over `indices`, into `out` (resized).
/// Degenerate or isolated vertices get +Z, so a normal is always unit length.
pub fn compute_normals(positions: &[Vec3], indices: &[u32], out: &mut Vec<Vec3>) {
    out.clear();
    out.resize(positions.len(), Vec3::ZERO);
    for t in indices.chunks_exact(3) {
        let (a, b, c) = (t[0] as usize, t[1] as usize, t[2] as usize);
        // Cross product length is twice the area: larger faces weigh more.
        let n = (positions[b] - positions[a]).cross(positions[c] - positions[a]);
        out[a] += n;
        out[b] += n;
        out[c] += n;
    }
    for n in out.iter_mut() {
        *n = n.try_normalize().unwrap_or(Vec3::Z);
    }
}

/// Whether the triangles `indices` form closed, consistently oriented surfaces: each directed
/// edge appears as often as its reverse (a simplified mesh may pinch two sheets along an edge,
/// which keeps this balance). Seen from outside such a surface, the nearest hit along any ray
/// is a front face, so its back faces can be culled without changing a pixel.
pub fn is_closed(indices: &[u32]) -> bool {
    let mut edges: Vec<u64> = indices
        .chunks_exact(3)
        .flat_map(|t| [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])])
        .map(|(a, b)| (u64::from(a) << 32) | u64::from(b))
        .collect();
    edges.sort_unstable();
    let count = |e: u64| edges.partition_point(|&x| x <= e) - edges.partition_point(|&x| x < e);
    !edges.is_empty()
        && edges
            .chunk_by(|a, b| a == b)
            // The reverse of a→b swaps the halves.
            .all(|run| count(run[0].rotate_right(32)) == run.len())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_tetrahedron_is_closed_until_a_face_goes_or_flips() {
        let tetra = [0, 2, 1, 0, 1, 3, 1, 2, 3, 2, 0, 3];
        assert!(is_closed(&tetra));
        assert!(!is_closed(&tetra[..9]), "a missing face leaves a hole");
        let mut flipped = tetra;
        flipped.swap(0, 1);
        assert!(!is_closed(&flipped), "one face against the others");
        let twice = [tetra, tetra].concat();
        assert!(
            is_closed(&twice),
            "two surfaces pinched together stay closed"
        );
        assert!(
            !is_closed(&[tetra.as_slice(), &tetra[..3]].concat()),
            "one face doubled"
        );
        assert!(!is_closed(&[]));
    }

    #[test]
    fn normals_of_a_ccw_triangle_face_the_viewer() {
        let mut m = Mesh {
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
            indices: vec![0, 1, 2],
            ..Default::default()
        };
        m.recompute_normals();
        for n in &m.normals {
            assert!((*n - Vec3::Z).length() < 1e-6);
        }
        assert_eq!(m.bounds(), Some((Vec3::ZERO, Vec3::new(1.0, 1.0, 0.0))));
    }
}
