//! Wavefront OBJ output of posed meshes, so Blender and other tools can use facevo's animation.
//!
//! Vertex order is the rig's: all `v` lines (then `vt`, `vn`) come first in mesh order, so
//! vertex `i` of every frame is OBJ vertex `i + 1`. Each mesh group becomes an `o` object
//! holding its faces; triangles outside every group go under `o ungrouped`. Vertex colours are
//! written as sRGB after the position (`v x y z r g b`, as the head asset and [`crate::rig`]
//! read them). A textured mesh (one with [`Mesh::uvs`]) gets one `vt u v` per vertex in OBJ's
//! convention (v up from the image's bottom row: `1 − v` of the mesh's image convention, which
//! [`crate::rig::obj`] flips back on reading) and faces `f a/a/a`; without texture coordinates
//! they are `f a//a`. Positions are written with Rust's shortest round-trip formatting, so
//! reading the file back gives the same `f32`s.

use super::animation::Animation;
use crate::mesh::Mesh;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

/// Why frames could not be exported.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    #[error("frame {frame} does not exist: the animation has frames 0 to {last}")]
    FrameOutOfRange { frame: u32, last: u32 },
    #[error("cannot write {}: {source}", path.display())]
    Io { path: PathBuf, source: io::Error },
    #[error("fps {fps}: expected a finite number above 0")]
    Fps { fps: f32 },
    #[error("rig: eye group {group:?} is not in the mesh")]
    MissingGroup { group: String },
    #[error(
        "rig: triangle {triangle} of part {part:?} uses vertex {vertex} of another part; \
         glTF export keeps the eyeballs and the face apart (each eyeball turns as one node)"
    )]
    MixedTriangle {
        triangle: usize,
        vertex: u32,
        part: String,
    },
    #[error("albedo image {image}: {reason}")]
    Image { image: String, reason: String },
}

/// File name of one exported frame: `{id}_{frame:04}.obj`.
pub fn frame_file_name(id: &str, frame: u32) -> String {
    format!("{id}_{frame:04}.obj")
}

/// Whether the file at `path` is an OBJ frame [`export_frames`] wrote (its first line is the
/// comment it writes): what a later export may replace.
pub fn is_exported_obj(path: &Path) -> bool {
    use std::io::Read;
    let mut head = [0u8; EXPORT_COMMENT.len()];
    std::fs::File::open(path)
        .and_then(|mut f| f.read_exact(&mut head))
        .is_ok()
        && head == EXPORT_COMMENT.as_bytes()
}

/// How every file [`export_frames`] writes begins: the comment marker [`write_obj`] puts
/// before its first comment line, then that line's first words.
const EXPORT_COMMENT: &str = "# facevo: individual ";

/// Whether `anim` has frame `frame` (0 is the neutral face).
pub fn check_frame(anim: &Animation<'_>, frame: u32) -> Result<(), ExportError> {
    let last = anim.frame_count() - 1;
    match frame > last {
        true => Err(ExportError::FrameOutOfRange { frame, last }),
        false => Ok(()),
    }
}

/// Writes every frame of `anim` (or only `frame`, [`check_frame`]) into `dir` as
/// [`frame_file_name`] files, each atomically; returns the paths in frame order. `dir` must
/// exist.
pub fn export_frames(
    anim: &Animation<'_>,
    id: &str,
    frame: Option<u32>,
    dir: &Path,
) -> Result<Vec<PathBuf>, ExportError> {
    let last = anim.frame_count() - 1;
    let frames = match frame {
        Some(f) => {
            check_frame(anim, f)?;
            f..=f
        }
        None => 0..=last,
    };
    let mut mesh = Mesh::default();
    let mut text = Vec::new();
    let mut written = Vec::new();
    for f in frames {
        anim.pose_into(f, &mut mesh);
        text.clear();
        let comment = [format!(
            "{}{id}, frame {f} of 0..={last}",
            &EXPORT_COMMENT[2..]
        )];
        write_obj(&mesh, &comment, &mut text).expect("writing to memory");
        let path = dir.join(frame_file_name(id, f));
        crate::fsutil::write_atomic(&path, &text).map_err(|source| ExportError::Io {
            path: path.clone(),
            source,
        })?;
        written.push(path);
    }
    Ok(written)
}

/// Writes `mesh` as OBJ text. `comment` lines (e.g. the individual and frame) go first, each
/// prefixed with `# `.
pub fn write_obj(mesh: &Mesh, comment: &[String], out: &mut impl Write) -> io::Result<()> {
    for line in comment {
        writeln!(out, "# {line}")?;
    }
    let with_colors = mesh.colors.len() == mesh.positions.len();
    for (i, p) in mesh.positions.iter().enumerate() {
        if with_colors {
            // Six decimals, as many as an 8-bit colour's round trip through linear light
            // needs, without the float noise of the conversion (0.121999994 for 0.122).
            let [r, g, b] = mesh.colors[i]
                .map(|c| crate::rig::check::fmt_decimals(crate::frame::linear_to_srgb(c), 6));
            writeln!(out, "v {} {} {} {r} {g} {b}", p.x, p.y, p.z)?;
        } else {
            writeln!(out, "v {} {} {}", p.x, p.y, p.z)?;
        }
    }
    let with_uvs = mesh.has_uvs();
    if with_uvs {
        for [u, v] in &mesh.uvs {
            writeln!(out, "vt {u} {}", 1.0 - v)?;
        }
    }
    let with_normals = mesh.normals.len() == mesh.positions.len();
    if with_normals {
        for n in &mesh.normals {
            writeln!(out, "vn {} {} {}", n.x, n.y, n.z)?;
        }
    }
    let face = |out: &mut dyn Write, t: usize| -> io::Result<()> {
        let [a, b, c] = [0, 1, 2].map(|k| mesh.indices[3 * t + k] + 1);
        match (with_uvs, with_normals) {
            (true, true) => writeln!(out, "f {a}/{a}/{a} {b}/{b}/{b} {c}/{c}/{c}"),
            (true, false) => writeln!(out, "f {a}/{a} {b}/{b} {c}/{c}"),
            (false, true) => writeln!(out, "f {a}//{a} {b}//{b} {c}//{c}"),
            (false, false) => writeln!(out, "f {a} {b} {c}"),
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
                albedo: None,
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

    #[test]
    fn texture_coordinates_are_written_flipped_with_or_without_normals() {
        let mut m = Mesh {
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
            uvs: vec![[0.0, 0.0], [1.0, 0.25], [0.5, 1.0]],
            indices: vec![0, 1, 2],
            ..Default::default()
        };
        let mut text = Vec::new();
        write_obj(&m, &[], &mut text).unwrap();
        let text = String::from_utf8(text).unwrap();
        assert!(
            text.ends_with("vt 0 1\nvt 1 0.75\nvt 0.5 0\no ungrouped\nf 1/1 2/2 3/3\n"),
            "{text}"
        );
        m.recompute_normals();
        let mut text = Vec::new();
        write_obj(&m, &[], &mut text).unwrap();
        let text = String::from_utf8(text).unwrap();
        assert!(text.contains("vt 0.5 0\nvn 0 0 1\n"), "{text}");
        assert!(text.ends_with("f 1/1/1 2/2/2 3/3/3\n"), "{text}");
        let back = crate::rig::obj::parse_obj(text.as_bytes()).unwrap();
        assert_eq!(back.uvs, m.uvs);
    }

    #[test]
    fn colours_are_written_as_srgb_and_read_back_by_the_rig_loader() {
        let linear = [[0.0, 0.5, 1.0], [0.2, 0.02, 0.8], [1.0, 1.0, 1.0]];
        let mut m = Mesh {
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
            colors: linear.to_vec(),
            indices: vec![0, 1, 2],
            ..Default::default()
        };
        m.recompute_normals();
        let mut text = Vec::new();
        write_obj(&m, &[], &mut text).unwrap();
        let text = String::from_utf8(text).unwrap();
        assert!(text.starts_with("v 0 0 0 0 0.735357 1\n"), "{text}");
        // The default head's own colours come back as its OBJ writes them.
        let head = crate::rig::Rig::default_head();
        let mut head_text = Vec::new();
        write_obj(&head.mesh, &[], &mut head_text).unwrap();
        let first = String::from_utf8(head_text)
            .unwrap()
            .lines()
            .next()
            .unwrap()
            .to_string();
        let asset = std::str::from_utf8(crate::rig::DEFAULT_OBJ).unwrap();
        let want = asset.lines().find(|l| l.starts_with("v ")).unwrap();
        let colour = |l: &str| -> Vec<String> {
            l.split(' ')
                .skip(4)
                .map(|c| c.trim_end_matches('0').to_string())
                .collect()
        };
        assert_eq!(colour(&first), colour(want), "{first} / {want}");
        let (models, _) =
            tobj::load_obj_buf(&mut text.as_bytes(), &tobj::LoadOptions::default(), |_| {
                Err(tobj::LoadError::OpenFileFailed)
            })
            .unwrap();
        let c = &models[0].mesh.vertex_color;
        for (v, want) in linear.iter().enumerate() {
            for k in 0..3 {
                let back = crate::frame::srgb_to_linear(c[3 * v + k]);
                assert!(
                    (back - want[k]).abs() < 1e-5,
                    "vertex {v}: {back} vs {}",
                    want[k]
                );
            }
        }
    }
}
