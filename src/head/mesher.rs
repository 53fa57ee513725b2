//! Signed distance → triangle mesh: sparse sampling, surface nets, projection, decimation.
//!
//! Sampling skips 8³ blocks whose centre is provably far from the surface (the distance is a
//! bound, so one sample tells the sign of the whole block), which keeps a 1 mm grid of the whole
//! head affordable in a debug-build test. Surface-nets vertices are then pulled onto the exact
//! zero set by Newton steps and the mesh is decimated with meshoptimizer, which keeps density
//! where curvature and colour change (brows, lids, lips) and thins flat cranium.

use fast_surface_nets::ndshape::{RuntimeShape, Shape};
use fast_surface_nets::{surface_nets, SurfaceNetsBuffer};
use glam::Vec3;
use rayon::prelude::*;

/// A triangle soup over shared vertices (counter-clockwise seen from outside).
#[derive(Clone, Debug, Default)]
pub struct TriMesh {
    pub positions: Vec<Vec3>,
    pub indices: Vec<u32>,
}

const BLOCK: u32 = 4;

/// Samples `sdf` on a grid of spacing `h` over `[lo, hi]` and extracts its zero set.
pub fn mesh_sdf(sdf: &(dyn Fn(Vec3) -> f32 + Sync), lo: Vec3, hi: Vec3, h: f32) -> TriMesh {
    // An odd offset keeps round-numbered primitives from passing exactly through samples,
    // where surface nets would meet zero values and can pinch the surface.
    let lo = lo - Vec3::splat(2.0 * h) + Vec3::new(0.313, 0.271, 0.187) * h;
    let cells = ((hi - lo) / h).ceil().as_uvec3() + glam::UVec3::splat(2);
    // Round up to whole blocks.
    let dims = (cells + glam::UVec3::splat(BLOCK - 1)) / BLOCK * BLOCK;
    let shape = RuntimeShape::<u32, 3>::new([dims.x, dims.y, dims.z]);
    let blocks = dims / BLOCK;
    let half_diagonal = (3.0f32).sqrt() * 0.5 * BLOCK as f32 * h;
    let block_ids: Vec<u32> = (0..blocks.x * blocks.y * blocks.z).collect();
    let samples: Vec<(u32, Vec<f32>)> = block_ids
        .par_iter()
        .map(|&id| {
            let bx = id % blocks.x;
            let by = (id / blocks.x) % blocks.y;
            let bz = id / (blocks.x * blocks.y);
            let origin = glam::UVec3::new(bx, by, bz) * BLOCK;
            let centre = lo + (origin.as_vec3() + Vec3::splat((BLOCK as f32 - 1.0) * 0.5)) * h;
            let dc = sdf(centre);
            if dc.abs() > 1.25 * half_diagonal + 1.5 * h {
                return (id, vec![dc]);
            }
            let mut values = Vec::with_capacity((BLOCK * BLOCK * BLOCK) as usize);
            for z in 0..BLOCK {
                for y in 0..BLOCK {
                    for x in 0..BLOCK {
                        let g = origin + glam::UVec3::new(x, y, z);
                        values.push(sdf(lo + g.as_vec3() * h));
                    }
                }
            }
            (id, values)
        })
        .collect();
    let mut grid = vec![0.0f32; shape.usize()];
    for (id, values) in samples {
        let bx = id % blocks.x;
        let by = (id / blocks.x) % blocks.y;
        let bz = id / (blocks.x * blocks.y);
        let origin = [bx * BLOCK, by * BLOCK, bz * BLOCK];
        let mut k = 0;
        for z in 0..BLOCK {
            for y in 0..BLOCK {
                for x in 0..BLOCK {
                    let i = shape.linearize([origin[0] + x, origin[1] + y, origin[2] + z]);
                    grid[i as usize] = if values.len() == 1 {
                        values[0]
                    } else {
                        values[k]
                    };
                    k += 1;
                }
            }
        }
    }
    let mut buffer = SurfaceNetsBuffer::default();
    surface_nets(
        &grid,
        &shape,
        [0; 3],
        [dims.x - 1, dims.y - 1, dims.z - 1],
        &mut buffer,
    );
    let positions = buffer
        .positions
        .iter()
        .map(|p| lo + Vec3::from_array(*p) * h)
        .collect();
    let mut mesh = TriMesh {
        positions,
        indices: buffer.indices,
    };
    orient_outward(&mut mesh, sdf, h);
    mesh
}

/// Surface nets' winding depends on the sign convention; make faces point along +∇sdf.
fn orient_outward(mesh: &mut TriMesh, sdf: &(dyn Fn(Vec3) -> f32 + Sync), h: f32) {
    let mut agree = 0i64;
    for t in mesh.indices.chunks_exact(3).step_by(97) {
        let [a, b, c] = [0, 1, 2].map(|k| mesh.positions[t[k] as usize]);
        let n = (b - a).cross(c - a);
        let m = (a + b + c) / 3.0;
        agree += if n.dot(gradient(sdf, m, 0.5 * h)) > 0.0 {
            1
        } else {
            -1
        };
    }
    if agree < 0 {
        for t in mesh.indices.chunks_exact_mut(3) {
            t.swap(1, 2);
        }
    }
}

/// Central-difference gradient of `sdf` at `p`.
pub fn gradient(sdf: &(dyn Fn(Vec3) -> f32 + Sync), p: Vec3, e: f32) -> Vec3 {
    let dx = sdf(p + Vec3::X * e) - sdf(p - Vec3::X * e);
    let dy = sdf(p + Vec3::Y * e) - sdf(p - Vec3::Y * e);
    let dz = sdf(p + Vec3::Z * e) - sdf(p - Vec3::Z * e);
    Vec3::new(dx, dy, dz) / (2.0 * e)
}

/// Pulls every vertex onto the zero set with Newton steps, each limited to `max_step` so a
/// vertex never jumps to a neighbouring sheet (across the mouth slit, say).
pub fn project_to_surface(
    mesh: &mut TriMesh,
    sdf: &(dyn Fn(Vec3) -> f32 + Sync),
    steps: usize,
    max_step: f32,
) {
    mesh.positions.par_iter_mut().for_each(|p| {
        for _ in 0..steps {
            let d = sdf(*p);
            let e = 0.05;
            let g = Vec3::new(
                sdf(*p + Vec3::X * e) - d,
                sdf(*p + Vec3::Y * e) - d,
                sdf(*p + Vec3::Z * e) - d,
            ) / e;
            let g2 = g.length_squared();
            if g2 < 1e-8 {
                break;
            }
            let step = g * (d / g2);
            *p -= step.clamp_length_max(max_step);
        }
    });
}

/// Keeps only the connected component with the most triangles (drops specks), and compacts.
pub fn largest_component(mesh: &TriMesh) -> TriMesh {
    let n = mesh.positions.len();
    let mut parent: Vec<u32> = (0..n as u32).collect();
    fn find(parent: &mut [u32], mut i: u32) -> u32 {
        while parent[i as usize] != i {
            parent[i as usize] = parent[parent[i as usize] as usize];
            i = parent[i as usize];
        }
        i
    }
    for t in mesh.indices.chunks_exact(3) {
        let a = find(&mut parent, t[0]);
        for &v in &t[1..] {
            let b = find(&mut parent, v);
            if a != b {
                parent[b as usize] = a;
            }
        }
    }
    let mut count = vec![0u32; n];
    for t in mesh.indices.chunks_exact(3) {
        let r = find(&mut parent, t[0]);
        count[r as usize] += 1;
    }
    let best = (0..n)
        .max_by_key(|&i| (count[i], std::cmp::Reverse(i)))
        .unwrap_or(0) as u32;
    let indices: Vec<u32> = mesh
        .indices
        .chunks_exact(3)
        .filter(|t| find(&mut parent, t[0]) == best)
        .flatten()
        .copied()
        .collect();
    compact(&mesh.positions, &indices)
}

/// Removes the few triangles around edges shared by more than two triangles (surface nets can
/// pinch thin sheets such as lid margins), leaving at most a pin-hole, so the result is an
/// edge-manifold surface as rigs require.
pub fn drop_non_manifold(mesh: &TriMesh) -> TriMesh {
    let mut indices = mesh.indices.clone();
    for _ in 0..4 {
        let mut count: std::collections::HashMap<(u32, u32), u32> = Default::default();
        let mut directed: std::collections::HashMap<(u32, u32), u32> = Default::default();
        for t in indices.chunks_exact(3) {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                *count.entry((a.min(b), a.max(b))).or_default() += 1;
                *directed.entry((a, b)).or_default() += 1;
            }
        }
        let bad = |t: &[u32]| {
            (0..3).any(|k| {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                count[&(a.min(b), a.max(b))] > 2 || directed[&(a, b)] > 1
            })
        };
        let before = indices.len();
        indices = indices
            .chunks_exact(3)
            .filter(|t| t[0] != t[1] && t[1] != t[2] && t[0] != t[2] && !bad(t))
            .flatten()
            .copied()
            .collect();
        if indices.len() == before {
            break;
        }
    }
    compact(&mesh.positions, &indices)
}

/// Closes every hole (boundary loop) with a fan around a new vertex at the loop's centroid, then
/// compacts. [`drop_non_manifold`] leaves pin-holes where surface nets pinched a thin sheet (lid
/// corners, ear rims); closing them makes the skin watertight, which lets the renderer cull its
/// back faces without changing a pixel (`docs/render.md`). Project afterwards to put the new
/// vertices on the surface.
pub fn fill_holes(mesh: &TriMesh) -> TriMesh {
    use std::collections::{BTreeMap, HashSet};
    let mut directed: HashSet<(u32, u32)> = HashSet::new();
    for t in mesh.indices.chunks_exact(3) {
        for k in 0..3 {
            directed.insert((t[k], t[(k + 1) % 3]));
        }
    }
    // Boundary edges b → a (the missing reverses), keyed by start vertex; a BTreeMap keeps the
    // result deterministic.
    let mut boundary: BTreeMap<u32, Vec<u32>> = BTreeMap::new();
    for &(a, b) in &directed {
        if !directed.contains(&(b, a)) {
            boundary.entry(b).or_default().push(a);
        }
    }
    for ends in boundary.values_mut() {
        ends.sort_unstable();
    }
    let mut out = mesh.clone();
    while let Some((&start, _)) = boundary.iter().next() {
        // Walk the missing edges head to tail until the loop closes.
        let mut loop_vertices = Vec::new();
        let mut v = start;
        while let Some(ends) = boundary.get_mut(&v) {
            let next = ends.remove(0);
            if ends.is_empty() {
                boundary.remove(&v);
            }
            loop_vertices.push(v);
            v = next;
            if v == start {
                break;
            }
        }
        // A boundary that touches itself (a figure eight through one vertex) is split into
        // simple loops, each with its own fan; one fan over both would use an edge 4 times.
        for simple in simple_loops(&loop_vertices) {
            let centroid = simple
                .iter()
                .fold(Vec3::ZERO, |s, &i| s + mesh.positions[i as usize])
                / simple.len() as f32;
            let c = out.positions.len() as u32;
            out.positions.push(centroid);
            for k in 0..simple.len() {
                let (a, b) = (simple[k], simple[(k + 1) % simple.len()]);
                out.indices.extend([a, b, c]);
            }
        }
    }
    compact(&out.positions, &out.indices)
}

/// Splits a closed vertex walk into simple loops (no vertex twice), in walk order.
fn simple_loops(walk: &[u32]) -> Vec<Vec<u32>> {
    let mut loops = Vec::new();
    let mut stack: Vec<u32> = Vec::new();
    for &v in walk {
        if let Some(at) = stack.iter().position(|&u| u == v) {
            let sub: Vec<u32> = stack.drain(at..).collect();
            if sub.len() >= 3 {
                loops.push(sub);
            }
        }
        stack.push(v);
    }
    if stack.len() >= 3 {
        loops.push(stack);
    }
    loops
}

/// Drops unreferenced vertices, numbering the rest in order of first use.
pub fn compact(positions: &[Vec3], indices: &[u32]) -> TriMesh {
    let mut remap = vec![u32::MAX; positions.len()];
    let mut out = TriMesh::default();
    for &i in indices {
        if remap[i as usize] == u32::MAX {
            remap[i as usize] = out.positions.len() as u32;
            out.positions.push(positions[i as usize]);
        }
        out.indices.push(remap[i as usize]);
    }
    out
}

/// Decimates to about `target_triangles`, weighing per-vertex `attributes` (`stride` floats
/// each, e.g. colour and detail weight) so that their edges keep their vertices.
pub fn decimate(
    mesh: &TriMesh,
    attributes: &[f32],
    attribute_weights: &[f32],
    target_triangles: usize,
) -> TriMesh {
    let flat: Vec<f32> = mesh.positions.iter().flat_map(|p| p.to_array()).collect();
    let bytes: &[u8] = bytemuck::cast_slice(&flat);
    let adapter = meshopt::VertexDataAdapter::new(bytes, 12, 0).expect("stride 12 holds xyz");
    let locks = vec![false; mesh.positions.len()];
    let stride = attribute_weights.len();
    let indices = meshopt::simplify_with_attributes_and_locks(
        &mesh.indices,
        &adapter,
        attributes,
        attribute_weights,
        stride * 4,
        &locks,
        target_triangles * 3,
        0.05,
        meshopt::SimplifyOptions::None,
        None,
    );
    compact(&mesh.positions, &indices)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sphere_meshes_closed_and_outward() {
        let sdf = |p: Vec3| p.length() - 10.0;
        let mut m = mesh_sdf(&sdf, Vec3::splat(-11.0), Vec3::splat(11.0), 1.0);
        project_to_surface(&mut m, &sdf, 2, 0.5);
        assert!(m.indices.len() > 300);
        for p in &m.positions {
            assert!((p.length() - 10.0).abs() < 0.01, "{p}");
        }
        let t = &m.indices[..3];
        let [a, b, c] = [0, 1, 2].map(|k| m.positions[t[k] as usize]);
        assert!((b - a).cross(c - a).dot(a) > 0.0);
    }

    /// Directed edges whose reverse is missing: 0 for a closed, consistently oriented mesh.
    fn open_edges(m: &TriMesh) -> usize {
        let set: std::collections::HashSet<(u32, u32)> = m
            .indices
            .chunks_exact(3)
            .flat_map(|t| [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])])
            .collect();
        set.iter().filter(|&&(a, b)| !set.contains(&(b, a))).count()
    }

    #[test]
    fn holes_are_closed_with_outward_fans() {
        let sdf = |p: Vec3| p.length() - 10.0;
        let m = mesh_sdf(&sdf, Vec3::splat(-11.0), Vec3::splat(11.0), 1.0);
        assert_eq!(open_edges(&m), 0);
        // Punch two holes: every triangle touching either of two far-apart vertices.
        let (near, far) = (m.indices[0], m.indices[m.indices.len() - 1]);
        let punched = TriMesh {
            positions: m.positions.clone(),
            indices: m
                .indices
                .chunks_exact(3)
                .filter(|t| !t.contains(&near) && !t.contains(&far))
                .flatten()
                .copied()
                .collect(),
        };
        let punched = compact(&punched.positions, &punched.indices);
        assert!(open_edges(&punched) >= 6);
        let filled = fill_holes(&punched);
        assert_eq!(open_edges(&filled), 0);
        assert_eq!(filled.positions.len(), punched.positions.len() + 2);
        // Every new triangle faces outward, like the sphere's own.
        for t in filled.indices[punched.indices.len()..].chunks_exact(3) {
            let [a, b, c] = [0, 1, 2].map(|k| filled.positions[t[k] as usize]);
            assert!((b - a).cross(c - a).dot(a + b + c) > 0.0);
        }
        assert_eq!(
            fill_holes(&filled).indices,
            filled.indices,
            "nothing left to fill"
        );
    }
}
