//! Triangle meshes as plain data: the hand-off between the rig, the poser and the renderer.
//!
//! A `Mesh` knows nothing of genes or cameras. Parts of the head (`skin`, `eye_l`, `eye_r`,
//! `mouth_cavity`, …) are contiguous vertex and triangle ranges named by [`Group`]s, so that the
//! poser can rotate an eyeball rigidly and an exporter can write OBJ objects back out.

use glam::Vec3;
use std::ops::Range;
use std::sync::Arc;

/// A named part of a mesh: a contiguous range of vertices and of triangles.
#[derive(Clone, Debug, PartialEq)]
pub struct Group {
    pub name: String,
    /// Vertex indices `vertices.start..vertices.end` belong to this group.
    pub vertices: Range<u32>,
    /// Triangles `triangles.start..triangles.end` (index `3 * t ..= 3 * t + 2` of `indices`).
    pub triangles: Range<u32>,
    /// The part's albedo image, looked up at [`Mesh::uvs`] and multiplied with the vertex
    /// colours; `None`: vertex colours alone.
    pub albedo: Option<Arc<AlbedoMap>>,
}

/// An albedo image for a textured part (named by a rig file's `mesh.textures`). The fields
/// are private so that the digest always covers the pixels: the rig's hash (a batch's resume)
/// and the renderer's image cache both trust it.
#[derive(Clone, PartialEq)]
pub struct AlbedoMap {
    source: String,
    width: u32,
    height: u32,
    rgba: Vec<u8>,
    digest: [u8; 32],
    jpeg: Option<Arc<[u8]>>,
}

impl AlbedoMap {
    /// `rgba`: 8-bit sRGB RGBA, row 0 at the top, `4 * width * height` bytes (the renderer and
    /// the exporters refuse other lengths with an error naming `source`).
    pub fn new(source: impl Into<String>, width: u32, height: u32, rgba: Vec<u8>) -> Self {
        use sha2::Digest;
        let mut h = sha2::Sha256::new();
        h.update(width.to_le_bytes());
        h.update(height.to_le_bytes());
        h.update(&rgba);
        AlbedoMap {
            source: source.into(),
            width,
            height,
            rgba,
            digest: h.finalize().into(),
            jpeg: None,
        }
    }

    /// These pixels, with the JPEG file they came from for exporters ([`AlbedoMap::jpeg`]).
    pub fn with_jpeg(self, file: impl Into<Arc<[u8]>>) -> Self {
        AlbedoMap {
            jpeg: Some(file.into()),
            ..self
        }
    }

    /// Where it came from (a file path), for messages and exports.
    pub fn source(&self) -> &str {
        &self.source
    }

    pub fn width(&self) -> u32 {
        self.width
    }

    pub fn height(&self) -> u32 {
        self.height
    }

    /// 8-bit sRGB RGBA, row 0 at the top.
    pub fn rgba(&self) -> &[u8] {
        &self.rgba
    }

    /// SHA-256 of the size and pixels, so that a rig's hash sees a changed image.
    pub fn digest(&self) -> [u8; 32] {
        self.digest
    }

    /// The JPEG file these pixels were decoded from, when an exporter may embed it as it is
    /// (colour or grey, no EXIF rotation, so every viewer shows the pixels the renderer draws):
    /// a glTF then holds the photo, not a PNG of its pixels several times larger. `None` for
    /// PNG sources and pixels made in memory.
    pub fn jpeg(&self) -> Option<&[u8]> {
        self.jpeg.as_deref()
    }
}

/// The pixels stand as their digest (a rig's `Debug` text is what its hash covers).
impl std::fmt::Debug for AlbedoMap {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let hex: String = self.digest.iter().map(|b| format!("{b:02x}")).collect();
        // Not the source path: the same rig named from another folder hashes the same.
        write!(f, "AlbedoMap({}x{} sha256 {hex})", self.width, self.height)
    }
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
    /// Texture coordinates per vertex, image convention (u to the right, v down from the top
    /// row, as in glTF; an OBJ's `vt` is flipped on reading); empty for none.
    pub uvs: Vec<[f32; 2]>,
    /// Sets of vertices that are one surface point (an OBJ splits a vertex where its texture
    /// coordinates or normals differ): their normals are made equal, so the split does not
    /// show as a crease in the shading. Empty for none.
    pub seams: Vec<Vec<u32>>,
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
        bounds_of(self.positions.iter().copied())
    }

    /// Bounds of the vertices of every group named `name`; `None` when they have none.
    pub fn group_bounds(&self, name: &str) -> Option<(Vec3, Vec3)> {
        bounds_of(
            (self.groups.iter())
                .filter(|g| g.name == name)
                .flat_map(|g| &self.positions[g.vertices.start as usize..g.vertices.end as usize])
                .copied(),
        )
    }

    /// Bounds of the deformable face, which frame, size and orient a head: the vertices of the
    /// groups named `skin`, or the whole mesh when it has no skin vertices.
    pub fn skin_bounds(&self) -> Option<(Vec3, Vec3)> {
        self.group_bounds("skin").or_else(|| self.bounds())
    }

    /// Area-weighted smooth vertex normals, written into `normals` (resized to match).
    /// Used after every deformation, so normals always follow the posed shape.
    pub fn recompute_normals(&mut self) {
        let welded = welded_indices(&self.seams, &self.indices);
        compute_normals(&self.positions, &welded, &mut self.normals);
        copy_along_seams(&self.seams, &mut self.normals);
    }

    /// Whether any group has an albedo image.
    pub fn is_textured(&self) -> bool {
        self.groups.iter().any(|g| g.albedo.is_some())
    }

    /// Whether every vertex has texture coordinates ([`Mesh::uvs`]): what drawing an image,
    /// simplifying with coordinates and writing `vt` / `TEXCOORD_0` need.
    pub fn has_uvs(&self) -> bool {
        !self.uvs.is_empty() && self.uvs.len() == self.positions.len()
    }

    /// The vertex indices of the triangles `set`, three per triangle.
    pub fn corner_indices(&self, set: &[u32]) -> Vec<u32> {
        (set.iter())
            .flat_map(|&t| {
                self.indices[3 * t as usize..3 * t as usize + 3]
                    .iter()
                    .copied()
            })
            .collect()
    }

    /// Each group's triangles, then the triangles no group holds (a triangle in several groups'
    /// ranges belongs to the first): the parts that drawing, simplifying and exporting keep
    /// apart. `groups.len() + 1` lists.
    pub fn triangle_sets(&self) -> Vec<Vec<u32>> {
        let triangles = self.triangle_count();
        let mut taken = vec![false; triangles];
        let mut sets: Vec<Vec<u32>> = (self.groups.iter())
            .map(|g| {
                let end = (g.triangles.end as usize).min(triangles);
                (g.triangles.start as usize..end)
                    .filter(|&t| !std::mem::replace(&mut taken[t], true))
                    .map(|t| t as u32)
                    .collect()
            })
            .collect();
        sets.push(
            (0..triangles as u32)
                .filter(|&t| !taken[t as usize])
                .collect(),
        );
        sets
    }

    /// The groups' distinct albedo images (the same pixels count once) and per group the index
    /// of its image; a mesh without [`Mesh::uvs`] for every vertex has none.
    pub fn albedo_slots(&self) -> (Vec<Arc<AlbedoMap>>, Vec<Option<usize>>) {
        let mut images: Vec<Arc<AlbedoMap>> = Vec::new();
        let with_uvs = self.has_uvs();
        let slots = (self.groups.iter())
            .map(|g| {
                let map = g.albedo.as_ref().filter(|_| with_uvs)?;
                let same = |m: &Arc<AlbedoMap>| {
                    Arc::ptr_eq(m, map)
                        || (m.digest == map.digest
                            && m.width == map.width
                            && m.height == map.height)
                };
                Some(images.iter().position(same).unwrap_or_else(|| {
                    images.push(map.clone());
                    images.len() - 1
                }))
            })
            .collect();
        (images, slots)
    }
}

/// Gives every vertex of each seam set the value of the set's first vertex (out-of-range
/// indices are skipped). With normals accumulated over [`welded_indices`], the first vertex
/// holds the whole surface's normal and its copies then do too.
pub fn copy_along_seams<T: Copy>(seams: &[Vec<u32>], values: &mut [T]) {
    for set in seams {
        let Some(&first) = set.first().and_then(|&v| values.get(v as usize)) else {
            continue;
        };
        for &v in &set[1..] {
            if let Some(slot) = values.get_mut(v as usize) {
                *slot = first;
            }
        }
    }
}

/// `indices` with every seam vertex replaced by its set's first vertex: the surface's
/// connectivity, as if the splits were not there.
pub fn welded_indices<'a>(seams: &[Vec<u32>], indices: &'a [u32]) -> std::borrow::Cow<'a, [u32]> {
    if seams.is_empty() {
        return indices.into();
    }
    let mut first: std::collections::HashMap<u32, u32> = Default::default();
    for set in seams {
        for &v in set {
            first.insert(v, set[0]);
        }
    }
    indices
        .iter()
        .map(|v| *first.get(v).unwrap_or(v))
        .collect::<Vec<u32>>()
        .into()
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

/// Axis-aligned bounds `(min, max)` of points; `None` when there are none.
fn bounds_of(mut points: impl Iterator<Item = Vec3>) -> Option<(Vec3, Vec3)> {
    let first = points.next()?;
    Some(points.fold((first, first), |(lo, hi), p| (lo.min(p), hi.max(p))))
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
    fn a_vertex_split_along_a_seam_gets_the_whole_surface_normal() {
        // Two triangles folded along the edge 0–1; the second uses copies 3 and 4 of 0 and 1.
        let positions = vec![
            Vec3::ZERO,
            Vec3::X,
            Vec3::new(0.5, 1.0, 0.0),
            Vec3::ZERO,
            Vec3::X,
            Vec3::new(0.5, -1.0, 1.0),
        ];
        let seams = vec![vec![0, 3], vec![1, 4]];
        let split = Mesh {
            positions: positions.clone(),
            indices: vec![0, 1, 2, 4, 3, 5],
            seams,
            ..Default::default()
        };
        let mut welded = split.clone();
        welded.recompute_normals();
        let whole = Mesh {
            positions: positions[..3]
                .iter()
                .copied()
                .chain([positions[5]])
                .collect(),
            indices: vec![0, 1, 2, 1, 0, 3],
            ..Default::default()
        };
        let mut expected = whole.clone();
        expected.recompute_normals();
        for (split_v, whole_v) in [(0, 0), (3, 0), (1, 1), (4, 1), (2, 2), (5, 3)] {
            let (a, b) = (welded.normals[split_v], expected.normals[whole_v]);
            assert!((a - b).length() < 1e-6, "vertex {split_v}: {a} against {b}");
        }
        assert_eq!(
            &*welded_indices(&split.seams, &split.indices),
            [0, 1, 2, 1, 0, 5]
        );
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

    #[test]
    fn skin_bounds_cover_every_skin_group_and_fall_back_to_the_whole_mesh() {
        let group = |name: &str, vertices: std::ops::Range<u32>| Group {
            name: name.into(),
            vertices,
            triangles: 0..0,
            albedo: None,
        };
        let mut m = Mesh {
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::splat(5.0), -Vec3::Y],
            groups: vec![
                group("skin", 0..1),
                group("eye_l", 1..3),
                group("skin", 3..4),
            ],
            ..Default::default()
        };
        let skin = Some((-Vec3::Y, Vec3::ZERO));
        assert_eq!(m.group_bounds("skin"), skin);
        assert_eq!(m.skin_bounds(), skin);
        assert_eq!(m.group_bounds("eye_l"), Some((Vec3::X, Vec3::splat(5.0))));
        assert_eq!(m.group_bounds("teeth"), None);
        let whole = Some((-Vec3::Y, Vec3::splat(5.0)));
        m.groups = vec![group("skin", 2..2), group("eye_l", 0..4)];
        assert_eq!(
            m.skin_bounds(),
            whole,
            "an empty skin group frames the whole mesh"
        );
        m.groups.clear();
        assert_eq!(m.skin_bounds(), whole);
        assert_eq!(Mesh::default().skin_bounds(), None);
    }
}
