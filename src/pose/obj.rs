//! Wavefront OBJ output of posed meshes, so Blender and other tools can use facevo's animation.
//!
//! Vertex order is the rig's: all `v`/`vn` lines come first in mesh order, so vertex `i` of
//! every frame is OBJ vertex `i + 1`. Each mesh group becomes an `o` object holding its faces;
//! triangles outside every group go under `o ungrouped`. Numbers are written with Rust's
//! shortest round-trip formatting, so reading the file back gives the same `f32`s.

use crate::mesh::Mesh;
use std::io::{self, Write};

/// Writes `mesh` as OBJ text. `comment` lines (e.g. the individual and frame) go first, each
/// prefixed with `# `.
pub fn write_obj(mesh: &Mesh, comment: &[String], out: &mut impl Write) -> io::Result<()> {
    for line in comment {
        writeln!(out, "# {line}")?;
    }
    for p in &mesh.positions {
        writeln!(out, "v {} {} {}", p.x, p.y, p.z)?;
    }
    let with_normals = mesh.normals.len() == mesh.positions.len();
    if with_normals {
        for n in &mesh.normals {
            writeln!(out, "vn {} {} {}", n.x, n.y, n.z)?;
        }
    }
    let face = |out: &mut dyn Write, t: usize| -> io::Result<()> {
        let [a, b, c] = [0, 1, 2].map(|k| mesh.indices[3 * t + k] + 1);
        if with_normals {
            writeln!(out, "f {a}//{a} {b}//{b} {c}//{c}")
        } else {
            writeln!(out, "f {a} {b} {c}")
        }
    };
    let mut grouped = vec![false; mesh.triangle_count()];
    for g in &mesh.groups {
        writeln!(out, "o {}", g.name)?;
        for t in g.triangles.start as usize..(g.triangles.end as usize).min(grouped.len()) {
            grouped[t] = true;
            face(out, t)?;
        }
    }
    if grouped.iter().any(|&g| !g) {
        writeln!(out, "o ungrouped")?;
        for (t, _) in grouped.iter().enumerate().filter(|(_, &g)| !g) {
            face(out, t)?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::Group;
    use glam::Vec3;

    #[test]
    fn groups_become_objects_and_indices_are_one_based() {
        let mut m = Mesh {
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::new(0.1, 0.2, 0.3)],
            indices: vec![0, 1, 2, 1, 3, 2],
            groups: vec![Group {
                name: "skin".into(),
                vertices: 0..3,
                triangles: 0..1,
            }],
            ..Default::default()
        };
        m.recompute_normals();
        let mut text = Vec::new();
        write_obj(&m, &["frame 0".into()], &mut text).unwrap();
        let text = String::from_utf8(text).unwrap();
        assert!(text.starts_with("# frame 0\nv 0 0 0\n"), "{text}");
        assert!(text.contains("v 0.1 0.2 0.3\n"));
        assert!(text.contains("o skin\nf 1//1 2//2 3//3\no ungrouped\nf 2//2 4//4 3//3\n"));
    }
}
