//! Procedural test meshes for render goldens and benches: known shapes with colours and gloss,
//! so a golden shows lighting, gloss, anti-aliasing and depth order without needing the head.

#![allow(dead_code)] // each test binary uses its own subset

use facevo::mesh::Mesh;
use glam::Vec3;

/// Linear-light colours of the sphere's latitude bands (top to bottom).
const BANDS: [[f32; 3]; 6] = [
    [0.75, 0.12, 0.10], // red
    [0.80, 0.45, 0.08], // orange
    [0.62, 0.40, 0.30], // skin-like
    [0.12, 0.45, 0.15], // green
    [0.10, 0.20, 0.65], // blue
    [0.85, 0.85, 0.85], // white
];

/// A UV sphere of `2 * stacks * slices` triangles (minus the degenerate pole ones), smooth
/// normals, coloured in latitude bands; `gloss` on every vertex.
pub fn banded_sphere(center: Vec3, radius: f32, stacks: u32, slices: u32, gloss: f32) -> Mesh {
    let mut m = Mesh::default();
    for i in 0..=stacks {
        let theta = std::f32::consts::PI * i as f32 / stacks as f32;
        let band = ((i as usize * BANDS.len()) / (stacks as usize + 1)).min(BANDS.len() - 1);
        for j in 0..=slices {
            let phi = std::f32::consts::TAU * j as f32 / slices as f32;
            let n = Vec3::new(
                theta.sin() * phi.sin(),
                theta.cos(),
                theta.sin() * phi.cos(),
            );
            m.positions.push(center + n * radius);
            m.normals.push(n);
            m.colors.push(BANDS[band]);
            m.gloss.push(gloss);
        }
    }
    let row = slices + 1;
    for i in 0..stacks {
        for j in 0..slices {
            let (a, b) = (i * row + j, (i + 1) * row + j);
            if i != 0 {
                m.indices.extend([a, b, a + 1]);
            }
            if i != stacks - 1 {
                m.indices.extend([a + 1, b, b + 1]);
            }
        }
    }
    m
}

/// A cube of side `2 * half` with a different colour per face and flat normals.
pub fn cube(center: Vec3, half: f32, gloss: f32) -> Mesh {
    let faces: [(Vec3, Vec3, [f32; 3]); 6] = [
        (Vec3::Z, Vec3::Y, [0.70, 0.20, 0.15]),
        (Vec3::NEG_Z, Vec3::Y, [0.20, 0.60, 0.20]),
        (Vec3::X, Vec3::Y, [0.15, 0.25, 0.70]),
        (Vec3::NEG_X, Vec3::Y, [0.70, 0.60, 0.10]),
        (Vec3::Y, Vec3::NEG_Z, [0.60, 0.60, 0.60]),
        (Vec3::NEG_Y, Vec3::Z, [0.40, 0.15, 0.55]),
    ];
    let mut m = Mesh::default();
    for (n, up, color) in faces {
        let right = up.cross(n);
        let base = m.positions.len() as u32;
        for (s, t) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
            m.positions.push(center + (n + right * s + up * t) * half);
            m.normals.push(n);
            m.colors.push(color);
            m.gloss.push(gloss);
        }
        m.indices
            .extend([base, base + 1, base + 2, base, base + 2, base + 3]);
    }
    m
}

/// Concatenates meshes (indices shifted), keeping per-vertex attributes.
pub fn merge(parts: &[Mesh]) -> Mesh {
    let mut m = Mesh::default();
    for p in parts {
        let base = m.positions.len() as u32;
        m.positions.extend(&p.positions);
        m.normals.extend(&p.normals);
        m.colors.extend(&p.colors);
        m.gloss.extend(&p.gloss);
        m.indices.extend(p.indices.iter().map(|i| i + base));
    }
    m
}

/// Rotates positions and normals about the y axis by `degrees` around `pivot`.
pub fn turned(mesh: &Mesh, pivot: Vec3, degrees: f32) -> (Vec<Vec3>, Vec<Vec3>) {
    let q = glam::Quat::from_rotation_y(degrees.to_radians());
    (
        mesh.positions
            .iter()
            .map(|&p| pivot + q * (p - pivot))
            .collect(),
        mesh.normals.iter().map(|&n| q * n).collect(),
    )
}

/// About 20 000 triangles: the size of a face mesh, for timing.
pub fn twenty_k_triangles() -> Mesh {
    banded_sphere(Vec3::ZERO, 1.0, 100, 100, 0.2)
}
