//! OBJ → [`Mesh`] via `tobj`, from memory, with the mesh checks a rig needs.
//!
//! Each OBJ object or group (`o`/`g`) becomes one [`Group`]; vertices are numbered group by
//! group in the order the group's faces first use them (tobj's order), which is the numbering
//! rig files refer to. `facevo asset build-head` writes OBJs where this equals the `v` order.
//! Vertex colours (`v x y z r g b`) are read as sRGB and stored linear.

use super::error::Problem;
use crate::mesh::{Group, Mesh};
use glam::Vec3;
use std::collections::HashMap;

/// Colour of vertices in OBJs without vertex colours (sRGB mid grey-beige).
pub(crate) const DEFAULT_SRGB: [f32; 3] = [0.8, 0.7, 0.62];

/// Parses OBJ text into a mesh with smooth normals (gloss left empty for the rig to fill).
/// `Err` carries tobj's message.
pub fn parse_obj(bytes: &[u8]) -> Result<Mesh, String> {
    parse_obj_parts(bytes).map(|parsed| parsed.mesh)
}

/// What [`parse_obj_parts`] read.
pub struct ParsedObj {
    pub mesh: Mesh,
    /// Per group: whether the OBJ gave its vertices colours (`v x y z r g b`); the others
    /// carry a default beige.
    pub colored: Vec<bool>,
    /// Per group: whether the OBJ gave its vertices texture coordinates (`vt`); the others
    /// carry (0, 0) when any group has them.
    pub textured: Vec<bool>,
}

/// How tobj reads every OBJ: one index per vertex (splitting a position with several `vt` or
/// `vn`), faces fanned into triangles, points and lines left out. One setting, so that
/// [`super::textures::from_materials`] sees the same groups as the rig.
pub(crate) const LOAD_OPTIONS: tobj::LoadOptions = tobj::LoadOptions {
    single_index: true,
    triangulate: true,
    ignore_points: true,
    ignore_lines: true,
};

/// [`parse_obj`], also telling which groups had vertex colours and texture coordinates.
/// Vertices that tobj split (where a position has several `vt` or `vn`) become
/// [`Mesh::seams`].
pub fn parse_obj_parts(bytes: &[u8]) -> Result<ParsedObj, String> {
    let mut reader = std::io::BufReader::new(bytes);
    let (models, _materials) = tobj::load_obj_buf(&mut reader, &LOAD_OPTIONS, |_| {
        Ok((Vec::new(), Default::default()))
    })
    .map_err(|e| e.to_string())?;
    let mut mesh = Mesh::default();
    let (mut colored, mut textured) = (Vec::new(), Vec::new());
    let mut uvs: Vec<[f32; 2]> = Vec::new();
    for model in models {
        let m = &model.mesh;
        let base = mesh.positions.len() as u32;
        let first_triangle = mesh.triangle_count() as u32;
        let count = m.positions.len() / 3;
        let has_colors = m.vertex_color.len() == m.positions.len();
        let has_uvs = count > 0 && m.texcoords.len() == 2 * count;
        for v in 0..count {
            mesh.positions.push(Vec3::new(
                m.positions[3 * v],
                m.positions[3 * v + 1],
                m.positions[3 * v + 2],
            ));
            let srgb = if has_colors {
                [0, 1, 2].map(|k| m.vertex_color[3 * v + k])
            } else {
                DEFAULT_SRGB
            };
            mesh.colors.push(srgb.map(crate::frame::srgb_to_linear));
            // OBJ's v runs up from the image's bottom row.
            uvs.push(if has_uvs {
                [m.texcoords[2 * v], 1.0 - m.texcoords[2 * v + 1]]
            } else {
                [0.0, 0.0]
            });
        }
        mesh.indices.extend(m.indices.iter().map(|i| i + base));
        mesh.groups.push(Group {
            name: model.name.clone(),
            vertices: base..mesh.positions.len() as u32,
            triangles: first_triangle..mesh.triangle_count() as u32,
            albedo: None,
        });
        colored.push(has_colors);
        textured.push(has_uvs);
    }
    if textured.iter().any(|&t| t) {
        mesh.uvs = uvs;
    }
    mesh.seams = crate::mesh::find_seams(
        &mesh.positions,
        mesh.groups.iter().map(|g| g.vertices.clone()),
    );
    mesh.recompute_normals();
    Ok(ParsedObj {
        mesh,
        colored,
        textured,
    })
}

/// Problems that make a mesh unusable for deformation: no triangles, non-finite positions,
/// degenerate (repeated-vertex) triangles, edges shared by more than two triangles or twice in
/// the same direction (non-manifold or inconsistently wound). Open boundaries are allowed: a
/// user's head often ends at an open neck.
pub fn mesh_problems(mesh: &Mesh, file: &str) -> Vec<Problem> {
    let mut problems = Vec::new();
    if mesh.triangle_count() == 0 {
        problems.push(Problem::new(
            file,
            "triangles",
            "0",
            "at least one triangle (faces `f`)",
        ));
        return problems;
    }
    let limit = super::validate::MAX_MAGNITUDE as f32;
    let mut shown = 0;
    for (i, p) in mesh.positions.iter().enumerate() {
        if !p.is_finite() || p.abs().max_element() > limit {
            if shown == 12 {
                let rest = (mesh.positions[i..].iter())
                    .filter(|p| !p.is_finite() || p.abs().max_element() > limit)
                    .count();
                problems.push(Problem::new(
                    file,
                    "vertices",
                    format!("{rest} more with bad coordinates"),
                    "finite coordinates",
                ));
                break;
            }
            shown += 1;
            problems.push(Problem::new(
                file,
                format!("vertex[{i}]"),
                format!("{p}"),
                format!("finite coordinates within ±{limit:e} (no NaN, infinity or overflow)"),
            ));
        }
    }
    let mut directed: HashMap<(u32, u32), u32> = HashMap::new();
    let mut undirected: HashMap<(u32, u32), u32> = HashMap::new();
    for (t, tri) in mesh.indices.chunks_exact(3).enumerate() {
        if tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2] {
            problems.push(Problem::new(
                file,
                format!("triangle[{t}]"),
                format!("{tri:?}"),
                "three different vertices",
            ));
            continue;
        }
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            *directed.entry((a, b)).or_default() += 1;
            *undirected.entry((a.min(b), a.max(b))).or_default() += 1;
        }
    }
    let mut bad: Vec<((u32, u32), String, &str)> = Vec::new();
    for (&edge, &n) in &undirected {
        if n > 2 {
            bad.push((
                edge,
                format!("shared by {n} triangles"),
                "at most 2 (a manifold surface)",
            ));
        }
    }
    for (&(a, b), &n) in &directed {
        if n > 1 && undirected[&(a.min(b), a.max(b))] <= 2 {
            bad.push((
                (a.min(b), a.max(b)),
                format!("used {n} times in the same direction {a}→{b}"),
                "neighbouring triangles wound consistently",
            ));
        }
    }
    bad.sort();
    for ((a, b), value, expected) in bad {
        problems.push(Problem::new(
            file,
            format!("edge ({a}, {b})"),
            value,
            expected,
        ));
    }
    problems
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn objects_become_groups_with_linear_colours() {
        let obj = "o a\nv 0 0 0 1 1 1\nv 1 0 0 1 1 1\nv 0 1 0 1 1 1\nf 1 2 3\n\
                   o b\nv 0 0 1 0 0 0\nv 1 0 1 0 0 0\nv 0 1 1 0 0 0\nf 4 5 6\n";
        let mesh = parse_obj(obj.as_bytes()).unwrap();
        assert_eq!(mesh.groups.len(), 2);
        assert_eq!(mesh.groups[1].name, "b");
        assert_eq!(mesh.groups[1].vertices, 3..6);
        assert_eq!(mesh.groups[1].triangles, 1..2);
        assert_eq!(mesh.colors[0], [1.0, 1.0, 1.0]);
        assert_eq!(mesh.colors[3], [0.0, 0.0, 0.0]);
        assert!(mesh_problems(&mesh, "x.obj").is_empty());
    }

    #[test]
    fn three_triangles_on_one_edge_are_non_manifold() {
        let obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n";
        let mesh = parse_obj(obj.as_bytes()).unwrap();
        let problems = mesh_problems(&mesh, "x.obj");
        assert!(
            problems.iter().any(|p| p.field == "edge (0, 1)"),
            "{problems:?}"
        );
    }
}
