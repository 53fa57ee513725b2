//! A mesh's fixed part on the GPU: indices and per-vertex albedo + gloss, uploaded once per
//! sequence (only positions and normals change per frame).

use super::gpu::Gpu;
use super::RenderError;
use crate::mesh::{is_closed, Mesh};
use std::ops::Range;
use wgpu::util::DeviceExt;

const DEFAULT_ALBEDO: [f32; 3] = [0.5, 0.5, 0.5];
const DEFAULT_GLOSS: f32 = 0.1;

pub(super) struct Topology {
    pub vertex_count: usize,
    /// Index ranges of the closed groups (drawn with back faces culled) and of the rest (drawn
    /// double sided).
    pub closed: Range<u32>,
    pub open: Range<u32>,
    pub indices: wgpu::Buffer,
    /// `[r, g, b, gloss]` per vertex.
    pub albedo_gloss: wgpu::Buffer,
}

impl Topology {
    /// Checks and uploads `mesh`'s indices, colours and gloss (empty colours / gloss default to
    /// mid grey / 0.1).
    pub fn upload(gpu: &Gpu, mesh: &Mesh) -> Result<Self, RenderError> {
        check(mesh)?;
        let (indices, closed_len) = closed_first(mesh);
        let closed_len = closed_len as u32;
        let albedo_gloss: Vec<[f32; 4]> = (0..mesh.positions.len())
            .map(|v| {
                let c = mesh.colors.get(v).copied().unwrap_or(DEFAULT_ALBEDO);
                let g = mesh.gloss.get(v).copied().unwrap_or(DEFAULT_GLOSS);
                [c[0], c[1], c[2], g]
            })
            .collect();
        let buffer = |label, contents: &[u8], usage| {
            gpu.device
                .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some(label),
                    contents,
                    usage,
                })
        };
        Ok(Topology {
            vertex_count: mesh.positions.len(),
            closed: 0..closed_len,
            open: closed_len..indices.len() as u32,
            indices: buffer(
                "facevo indices",
                bytemuck::cast_slice(&indices),
                wgpu::BufferUsages::INDEX,
            ),
            albedo_gloss: buffer(
                "facevo albedo+gloss",
                bytemuck::cast_slice(&albedo_gloss),
                wgpu::BufferUsages::VERTEX,
            ),
        })
    }
}

/// `mesh`'s triangles reordered, closed sets first, and the number of their indices. The sets
/// are the groups, plus one of the triangles no group names; a set is closed by
/// [`is_closed`]. Culling back faces halves lavapipe's work on the default head (whose parts
/// are all closed) and leaves open parts, such as a user's face-only mask, double sided.
fn closed_first(mesh: &Mesh) -> (Vec<u32>, usize) {
    let triangles = mesh.triangle_count();
    let mut taken = vec![false; triangles];
    let mut sets: Vec<Vec<u32>> = Vec::new();
    for g in &mesh.groups {
        let end = (g.triangles.end as usize).min(triangles);
        let set =
            (g.triangles.start as usize..end).filter(|&t| !std::mem::replace(&mut taken[t], true));
        sets.push(set.map(|t| t as u32).collect());
    }
    sets.push(
        (0..triangles)
            .filter(|&t| !taken[t])
            .map(|t| t as u32)
            .collect(),
    );
    let indices_of = |set: &[u32]| -> Vec<u32> {
        set.iter()
            .flat_map(|&t| {
                mesh.indices[3 * t as usize..3 * t as usize + 3]
                    .iter()
                    .copied()
            })
            .collect()
    };
    let (mut closed, mut open) = (Vec::new(), Vec::new());
    for set in sets.iter().filter(|s| !s.is_empty()) {
        let indices = indices_of(set);
        if is_closed(&indices) {
            closed.extend(indices);
        } else {
            open.extend(indices);
        }
    }
    // Triangle order for lavapipe's vertex cache (it shades each index batch's distinct vertices
    // once): 0.65 vertex shadings per triangle on the default head instead of 1.66, 3–6 % less
    // CPU per frame (docs/performance.md). Same pixels, but for depth ties.
    meshopt::optimize_vertex_cache_in_place(&mut closed, mesh.positions.len());
    meshopt::optimize_vertex_cache_in_place(&mut open, mesh.positions.len());
    let closed_len = closed.len();
    closed.extend(open);
    (closed, closed_len)
}

fn check(mesh: &Mesh) -> Result<(), RenderError> {
    let n = mesh.positions.len();
    let bad = |m: String| Err(RenderError::Mesh(m));
    if n == 0 || mesh.indices.is_empty() {
        return bad(format!(
            "{} vertices and {} indices: nothing to draw",
            n,
            mesh.indices.len()
        ));
    }
    if !mesh.indices.len().is_multiple_of(3) {
        return bad(format!(
            "{} indices is not a multiple of 3",
            mesh.indices.len()
        ));
    }
    if let Some((i, v)) = mesh
        .indices
        .iter()
        .enumerate()
        .find(|(_, &v)| v as usize >= n)
    {
        return bad(format!("index {i} is {v} but there are only {n} vertices"));
    }
    for (field, len) in [("colors", mesh.colors.len()), ("gloss", mesh.gloss.len())] {
        if len != 0 && len != n {
            return bad(format!(
                "{field} has {len} entries, expected {n} (one per vertex) or 0"
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn topology_problems_are_named() {
        let mut m = Mesh {
            positions: vec![glam::Vec3::ZERO; 3],
            indices: vec![0, 1, 3],
            ..Default::default()
        };
        let e = check(&m).unwrap_err().to_string();
        assert!(e.contains("index 2 is 3"), "{e}");
        m.indices = vec![0, 1, 2];
        m.gloss = vec![0.5];
        assert!(check(&m).unwrap_err().to_string().contains("gloss has 1"));
        m.gloss.clear();
        assert!(check(&m).is_ok());
    }

    #[test]
    fn triangles_are_ordered_for_the_vertex_cache() {
        // A 60×60-quad grid with its triangles scattered (taken 2,311 apart, coprime to the
        // 7,200 triangles): every vertex shaded about once per triangle that uses it, far above
        // the ~0.6 per triangle an ordered grid needs.
        let n = 61;
        let mut triangles: Vec<[u32; 3]> = Vec::new();
        for y in 0..n - 1 {
            for x in 0..n - 1 {
                let v = y * n + x;
                triangles.push([v, v + 1, v + n]);
                triangles.push([v + 1, v + n + 1, v + n]);
            }
        }
        let scattered: Vec<[u32; 3]> = (0..triangles.len())
            .map(|k| triangles[k * 2311 % triangles.len()])
            .collect();
        let m = Mesh {
            positions: vec![glam::Vec3::ZERO; (n * n) as usize],
            indices: scattered.concat(),
            ..Default::default()
        };
        let acmr = |i: &[u32]| meshopt::analyze_vertex_cache(i, m.positions.len(), 16, 0, 0).acmr;
        let (ordered, _) = closed_first(&m);
        assert!(acmr(&m.indices) > 1.5, "{}", acmr(&m.indices));
        assert!(acmr(&ordered) < 0.8, "{}", acmr(&ordered));
    }

    #[test]
    fn closed_groups_come_first_and_open_ones_keep_their_triangles() {
        use crate::mesh::Group;
        let tetra = [0, 2, 1, 0, 1, 3, 1, 2, 3, 2, 0, 3];
        // An open triangle (group "open"), then a closed tetrahedron, then one ungrouped triangle.
        let mut indices = vec![4, 5, 6];
        indices.extend(tetra);
        indices.extend([4, 6, 7]);
        let m = Mesh {
            positions: vec![glam::Vec3::ZERO; 8],
            indices,
            groups: vec![
                Group {
                    name: "open".into(),
                    vertices: 4..7,
                    triangles: 0..1,
                },
                Group {
                    name: "tetra".into(),
                    vertices: 0..4,
                    triangles: 1..5,
                },
            ],
            ..Default::default()
        };
        let (ordered, closed) = closed_first(&m);
        assert_eq!(closed, 12);
        // Reordered for the vertex cache: the same triangles, each with its own winding.
        let triangles = |i: &[u32]| {
            let mut t: Vec<[u32; 3]> = i.chunks(3).map(|t| [t[0], t[1], t[2]]).collect();
            t.sort();
            t
        };
        assert_eq!(triangles(&ordered[..12]), triangles(&tetra));
        assert_eq!(triangles(&ordered[12..]), triangles(&[4, 5, 6, 4, 6, 7]));
        // Without groups the whole mesh is one set: open here, so nothing is culled.
        let whole = Mesh {
            groups: Vec::new(),
            ..m
        };
        assert_eq!(closed_first(&whole).1, 0);
    }
}
