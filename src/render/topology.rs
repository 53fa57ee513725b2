//! A mesh's fixed part on the GPU: indices and per-vertex albedo + gloss, uploaded once per
//! sequence (only positions and normals change per frame).

use super::gpu::Gpu;
use super::RenderError;
use crate::mesh::Mesh;
use wgpu::util::DeviceExt;

const DEFAULT_ALBEDO: [f32; 3] = [0.5, 0.5, 0.5];
const DEFAULT_GLOSS: f32 = 0.1;

pub(super) struct Topology {
    pub vertex_count: usize,
    pub index_count: u32,
    pub indices: wgpu::Buffer,
    /// `[r, g, b, gloss]` per vertex.
    pub albedo_gloss: wgpu::Buffer,
}

impl Topology {
    /// Checks and uploads `mesh`'s indices, colours and gloss (empty colours / gloss default to
    /// mid grey / 0.1).
    pub fn upload(gpu: &Gpu, mesh: &Mesh) -> Result<Self, RenderError> {
        check(mesh)?;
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
            index_count: mesh.indices.len() as u32,
            indices: buffer(
                "facevo indices",
                bytemuck::cast_slice(&mesh.indices),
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
}
