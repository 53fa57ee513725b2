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
    /// Where each vertex and triangle is in the OBJ text, for messages; `None` where the file
    /// could not be matched with what tobj read.
    pub lines: Option<ObjLines>,
}

/// Where a mesh's vertices and triangles are in its OBJ text: what a user can find there.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ObjLines {
    /// Per mesh vertex: its `v` number (1-based, as faces name it).
    pub vertex: Vec<u32>,
    /// Per `v` number (from 1): the line it is on.
    pub v_line: Vec<u32>,
    /// Per mesh triangle: the line of the face it comes from.
    pub triangle: Vec<u32>,
}

impl ObjLines {
    /// `v 12 (line 40)` for mesh vertex `i`.
    fn vertex_name(&self, i: u32) -> String {
        let v = self.vertex[i as usize];
        format!("v {v} (line {})", self.v_line[v as usize - 1])
    }
}

/// Matches `mesh` (tobj's reading of `bytes`) with the text: faces are fanned into triangles
/// in file order, as tobj does. `None` where the two disagree.
fn obj_lines(bytes: &[u8], mesh: &Mesh) -> Option<ObjLines> {
    let mut v_line = Vec::new();
    let mut corners: Vec<u32> = Vec::new();
    let mut triangle = Vec::new();
    for (n, raw) in bytes.split(|&b| b == b'\n').enumerate() {
        let line = String::from_utf8_lossy(raw);
        let mut words = line.split_whitespace();
        match words.next() {
            Some("v") => v_line.push(n as u32 + 1),
            Some("f") => {
                let vs: Vec<u32> = words
                    .map(|c| {
                        let i: i64 = c.split('/').next()?.parse().ok()?;
                        let r = if i < 0 {
                            v_line.len() as i64 + 1 + i
                        } else {
                            i
                        };
                        u32::try_from(r).ok().filter(|&r| r >= 1)
                    })
                    .collect::<Option<_>>()?;
                for j in 1..vs.len().saturating_sub(1) {
                    corners.extend([vs[0], vs[j], vs[j + 1]]);
                    triangle.push(n as u32 + 1);
                }
            }
            _ => {}
        }
    }
    if corners.len() != mesh.indices.len() {
        return None;
    }
    let mut vertex = vec![0u32; mesh.positions.len()];
    for (&i, &v) in mesh.indices.iter().zip(&corners) {
        let slot = vertex.get_mut(i as usize)?;
        if (*slot != 0 && *slot != v) || v as usize > v_line.len() {
            return None;
        }
        *slot = v;
    }
    if vertex.contains(&0) {
        return None;
    }
    Some(ObjLines {
        vertex,
        v_line,
        triangle,
    })
}

impl ParsedObj {
    /// Whether every group named `name` (an OBJ may repeat one) has texture coordinates on all
    /// its faces: what an image on that name needs.
    pub fn textured_everywhere(&self, name: &str) -> bool {
        (self.mesh.groups.iter().zip(&self.textured))
            .filter(|(g, _)| g.name == name)
            .all(|(_, &textured)| textured)
    }
}

/// How tobj reads every OBJ: one index per vertex (splitting a position with several `vt` or
/// `vn`), faces fanned into triangles, points and lines left out. One setting, so that
/// [`super::textures::from_materials`] numbers the triangles as the rig does.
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
    check_lines(bytes)?;
    let models = load(bytes, &LOAD_OPTIONS)?;
    let seams = split_vertices(bytes, &models);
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
    mesh.seams = seams;
    mesh.recompute_normals();
    let lines = obj_lines(bytes, &mesh);
    Ok(ParsedObj {
        mesh,
        colored,
        textured,
        lines,
    })
}

/// A `v` line's colour: three numbers in [0, 1] (sRGB). A NaN would reach every output (an
/// OBJ export writes it, a glTF's colour accessor holds it), and 0–255 colours would all
/// clamp to white; a rounding margin of 0.001 is allowed.
fn check_colour(line: usize, rgb: &[&str]) -> Result<(), String> {
    let ok = |w: &&str| {
        w.parse::<f32>()
            .is_ok_and(|c| (-1e-3..=1.0 + 1e-3).contains(&c))
    };
    if rgb.iter().all(ok) {
        return Ok(());
    }
    Err(format!(
        "line {line}: vertex colour {}: expected three numbers in [0, 1] (sRGB; colours given \
         in 0–255 must be divided by 255)",
        rgb.join(" ")
    ))
}

/// Vertex colours on some `v` lines but not on others: tobj reads them for every `v` line or
/// none, and otherwise fails on a face with a message that names no line (or gives faces
/// another vertex's colour). Named here with a line of each kind. Also faces of fewer than
/// three corners, which tobj drops without a word.
fn check_lines(bytes: &[u8]) -> Result<(), String> {
    let (mut coloured, mut plain) = (None, None);
    for (n, line) in bytes.split(|&b| b == b'\n').enumerate() {
        let line = String::from_utf8_lossy(line);
        let mut words = line.split('#').next().unwrap_or("").split_whitespace();
        match words.next() {
            Some("v") => {}
            Some("f") => {
                let corners = words.count();
                if corners < 3 {
                    return Err(format!(
                        "line {}: a face of {corners} corner{}: expected at least 3",
                        n + 1,
                        if corners == 1 { "" } else { "s" }
                    ));
                }
                continue;
            }
            _ => continue,
        }
        let numbers: Vec<&str> = words.collect();
        let slot = if numbers.len() >= 6 {
            check_colour(n + 1, &numbers[3..6])?;
            &mut coloured
        } else {
            &mut plain
        };
        slot.get_or_insert(n + 1);
        if let (Some(c), Some(p)) = (coloured, plain) {
            return Err(format!(
                "line {c} gives its vertex a colour (`v x y z r g b`) but line {p} does not: \
                 expected colours on every `v` line or on none"
            ));
        }
    }
    Ok(())
}

fn load(bytes: &[u8], options: &tobj::LoadOptions) -> Result<Vec<tobj::Model>, String> {
    let mut reader = std::io::BufReader::new(bytes);
    let (models, _materials) = tobj::load_obj_buf(&mut reader, options, |_| {
        Ok((Vec::new(), Default::default()))
    })
    .map_err(|e| match first_bad_line(bytes) {
        Some(at) => format!("{at} ({e})"),
        None => e.to_string(),
    })?;
    Ok(models)
}

/// Where tobj's error lies (its messages name no line): the first line that is not UTF-8,
/// a `v`, `vt` or `vn` line with a word that is not a number, or a face corner that is not
/// `v`, `v/vt`, `v//vn` or `v/vt/vn` with indices of existing lines (1-based, or negative
/// counting back). Only run when tobj fails.
fn first_bad_line(bytes: &[u8]) -> Option<String> {
    let lines: Vec<&[u8]> = bytes.split(|&b| b == b'\n').collect();
    let first_word = |l: &[u8]| {
        let text = String::from_utf8_lossy(l);
        text.split_whitespace().next().map(str::to_string)
    };
    let count = |key: &str| {
        (lines.iter())
            .filter(|l| first_word(l).as_deref() == Some(key))
            .count() as i64
    };
    let totals = [count("v"), count("vt"), count("vn")];
    // tobj resolves a face's indices when its object ends (the next `o` or `g` line, or the
    // end of the file): a face may name only what is defined by then. Per line: those counts,
    // and the line where its object ends.
    let mut by_end = vec![([0i64; 3], lines.len()); lines.len()];
    let (mut counts, mut start) = ([0i64; 3], 0);
    for (i, l) in lines.iter().enumerate() {
        match first_word(l).as_deref() {
            Some("o") | Some("g") => {
                by_end[start..i].fill((counts, i + 1));
                start = i;
            }
            Some(w) => {
                if let Some(k) = ["v", "vt", "vn"].iter().position(|k| *k == w) {
                    counts[k] += 1;
                }
            }
            None => {}
        }
    }
    by_end[start..].fill((counts, lines.len()));
    let mut seen = [0i64; 3];
    for (n, raw) in lines.iter().enumerate() {
        let n = n + 1;
        let Ok(line) = std::str::from_utf8(raw) else {
            return Some(format!("line {n}: not UTF-8 text"));
        };
        // Not cut at `#`: tobj reads a comment after data as data, so that is the error.
        let mut words = line.split_whitespace();
        let key = words.next();
        let kind = ["v", "vt", "vn"].iter().position(|k| Some(*k) == key);
        if let Some(k) = kind {
            seen[k] += 1;
            // tobj needs the first 3 (`v`, `vn`) or 2 (`vt`) words to be numbers, and reads
            // what follows only for `v` colours (checked by `check_lines`).
            let needed = [3, 2, 3][k];
            let numbers: Vec<&str> = words.by_ref().take(needed).collect();
            if let Some(w) = numbers.iter().find(|w| w.parse::<f32>().is_err()) {
                return Some(format!(
                    "line {n}: {:?} in `{}` is not a number",
                    w,
                    line.trim()
                ));
            }
            if numbers.len() < needed {
                return Some(format!(
                    "line {n}: `{}` has {} number{}: expected at least {needed}",
                    line.trim(),
                    numbers.len(),
                    if numbers.len() == 1 { "" } else { "s" }
                ));
            }
            if k == 0 {
                if let Some(why) = bad_vertex_tail(&words.collect::<Vec<_>>()) {
                    return Some(format!("line {n}: `{}` {why}", line.trim()));
                }
            }
            continue;
        }
        if key == Some("usemtl")
            && line
                .split_once(' ')
                .is_none_or(|(_, m)| m.trim().is_empty())
        {
            return Some(format!(
                "line {n}: `usemtl` without a material name after a space"
            ));
        }
        // tobj parses the corners of lines (`l`) as of faces, and fails on the same words,
        // but checks their indices only for faces (it leaves lines out).
        let face = key == Some("f");
        if !face && key != Some("l") {
            continue;
        }
        for corner in words {
            let parts: Vec<&str> = corner.split('/').collect();
            let bad = |why: String| Some(format!("line {n}: face corner {corner:?} {why}"));
            if parts.len() > 3 || parts[0].is_empty() {
                return bad("is not v, v/vt, v//vn or v/vt/vn".into());
            }
            // tobj ignores `vt` and `vn` indices when the file has no such lines.
            let named = |&(k, p): &(usize, &&str)| !p.is_empty() && (k == 0 || totals[k] > 0);
            for (k, part) in parts.iter().enumerate().filter(named) {
                let Ok(i) = part.parse::<i64>() else {
                    return bad(format!("has {part:?}, not a whole number"));
                };
                if !face {
                    continue;
                }
                let resolved = if i < 0 { seen[k] + 1 + i } else { i };
                let what = ["v", "vt", "vn"][k];
                if i == 0 || resolved < 1 || resolved > totals[k] {
                    return bad(format!(
                        "names {what} {i}, but the file has {} `{what}` lines",
                        totals[k]
                    ));
                }
                let (defined, end) = by_end[n - 1];
                if resolved > defined[k] {
                    return bad(format!(
                        "names {what} {i}, which comes after its object ends (line {end}): a \
                         face may name only the {} `{what}` lines before that; move the \
                         vertex above, or the face below it",
                        defined[k]
                    ));
                }
            }
        }
    }
    None
}

/// What is wrong with the words after a `v` line's x y z, as tobj reads them: none, a w
/// (a non-zero number that divides x y z) or three colour values (checked by
/// `check_lines`); a trailing comment counts as words.
fn bad_vertex_tail(rest: &[&str]) -> Option<String> {
    let why = match rest {
        [] | [_, _, _] => None,
        [w] => match w.parse::<f32>() {
            Err(_) => Some(format!(
                "has {w:?} after x y z: expected a number (w) there"
            )),
            Ok(0.0) => Some("has a w of 0: expected a non-zero w, or none".into()),
            Ok(_) => None,
        },
        _ => Some(format!(
            "has {} values: expected 3 (x y z), 4 (x y z w) or 6 (x y z r g b)",
            3 + rest.len()
        )),
    }?;
    Some(if rest.iter().any(|w| w.starts_with('#')) {
        format!(
            "{why} (a `#` comment after the values is read as values: put it on a line of its own)"
        )
    } else {
        why
    })
}

/// The vertices tobj split (one `v` line used with several `vt` or `vn`), as sets of
/// [`Mesh`] vertex numbers: found by reading the OBJ again with one index per attribute,
/// where each face corner names its `v` line, and matching the corners. Two `v` lines at the
/// same place stay apart (a closed lip slit must open). Empty where nothing was split, or if
/// the two readings disagree (then no vertex is welded).
fn split_vertices(bytes: &[u8], single: &[tobj::Model]) -> Vec<Vec<u32>> {
    let splits = |m: &tobj::Model| m.mesh.texcoords.len() + m.mesh.normals.len() > 0;
    if !single.iter().any(splits) {
        return Vec::new();
    }
    let Ok(multi) = load(
        bytes,
        &tobj::LoadOptions {
            single_index: false,
            ..LOAD_OPTIONS
        },
    ) else {
        return Vec::new();
    };
    if multi.len() != single.len() {
        return Vec::new();
    }
    let mut seams = Vec::new();
    let mut base = 0u32;
    for (s, m) in single.iter().zip(&multi) {
        let count = (s.mesh.positions.len() / 3) as u32;
        if s.mesh.indices.len() != m.mesh.indices.len() {
            return Vec::new();
        }
        // The `v` line (this object's numbering) of each vertex.
        let mut line = vec![u32::MAX; count as usize];
        for (&v, &p) in s.mesh.indices.iter().zip(&m.mesh.indices) {
            match line.get_mut(v as usize) {
                Some(slot) if *slot == u32::MAX || *slot == p => *slot = p,
                _ => return Vec::new(),
            }
        }
        let mut by_line: HashMap<u32, Vec<u32>> = HashMap::new();
        for (v, &p) in line.iter().enumerate() {
            if p != u32::MAX {
                by_line.entry(p).or_default().push(base + v as u32);
            }
        }
        let mut sets: Vec<Vec<u32>> = by_line.into_values().filter(|set| set.len() > 1).collect();
        sets.sort_unstable();
        seams.extend(sets);
        base += count;
    }
    seams
}

/// Problems that make a mesh unusable for deformation: no triangles, non-finite positions,
/// degenerate (repeated-vertex) triangles, edges shared by more than two triangles or twice in
/// the same direction (non-manifold or inconsistently wound). Open boundaries are allowed: a
/// user's head often ends at an open neck.
/// With `lines`, vertices are named by their `v` number and line, triangles by their face's
/// line; without, by the mesh's own 0-based numbers.
pub fn mesh_problems(mesh: &Mesh, file: &str, lines: Option<&ObjLines>) -> Vec<Problem> {
    let vertex_name = |i: u32| match lines {
        Some(l) => l.vertex_name(i),
        None => format!("vertex[{i}]"),
    };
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
                vertex_name(i as u32),
                format!("{p}"),
                format!("finite coordinates within ±{limit:e} (no NaN, infinity or overflow)"),
            ));
        }
    }
    // Texture coordinates far outside the image still repeat it; NaN or infinity would reach
    // the sampler and the exports.
    let bad_uvs: Vec<usize> = (mesh.uvs.iter().enumerate())
        .filter(|(_, uv)| !uv.iter().all(|c| c.is_finite() && c.abs() <= limit))
        .map(|(i, _)| i)
        .collect();
    for &i in bad_uvs.iter().take(12) {
        let [u, v] = mesh.uvs[i];
        problems.push(Problem::new(
            file,
            format!("{} vt", vertex_name(i as u32)),
            format!("({u}, {})", 1.0 - v),
            format!("finite texture coordinates within ±{limit:e} (no NaN or infinity)"),
        ));
    }
    if bad_uvs.len() > 12 {
        problems.push(Problem::new(
            file,
            "vt",
            format!("{} more with bad texture coordinates", bad_uvs.len() - 12),
            "finite texture coordinates",
        ));
    }
    let mut directed: HashMap<(u32, u32), u32> = HashMap::new();
    let mut undirected: HashMap<(u32, u32), u32> = HashMap::new();
    for (t, tri) in mesh.indices.chunks_exact(3).enumerate() {
        if tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2] {
            let (field, value) = match lines {
                Some(l) => (
                    format!("face on line {}", l.triangle[t]),
                    format!(
                        "corners {}",
                        tri.iter()
                            .map(|&v| format!("v {}", l.vertex[v as usize]))
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                ),
                None => (format!("triangle[{t}]"), format!("{tri:?}")),
            };
            problems.push(Problem::new(file, field, value, "three different vertices"));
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
                match lines {
                    Some(l) => format!(
                        "used {n} times in the same direction {} → {}",
                        l.vertex_name(a),
                        l.vertex_name(b)
                    ),
                    None => format!("used {n} times in the same direction {a}→{b}"),
                },
                "neighbouring triangles wound consistently",
            ));
        }
    }
    bad.sort();
    // The faces along each bad edge, in one pass over the triangles (a double-sided export
    // has a bad edge per triangle).
    let mut faces_of: HashMap<(u32, u32), Vec<usize>> =
        bad.iter().map(|b| (b.0, Vec::new())).collect();
    if lines.is_some() {
        for (t, tri) in mesh.indices.chunks_exact(3).enumerate() {
            for k in 0..3 {
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                if let Some(list) = faces_of.get_mut(&(a.min(b), a.max(b))) {
                    if list.last() != Some(&t) {
                        list.push(t);
                    }
                }
            }
        }
    }
    for ((a, b), mut value, expected) in bad {
        let (pa, pb) = (mesh.positions[a as usize], mesh.positions[b as usize]);
        let field = match lines {
            Some(l) => {
                let faces: Vec<String> = (faces_of[&(a, b)].iter())
                    .map(|&t| l.triangle[t].to_string())
                    .collect();
                value = format!("{value} (faces on lines {})", faces.join(", "));
                format!("edge {} – {}", l.vertex_name(a), l.vertex_name(b))
            }
            None => format!("edge ({a}, {b})"),
        };
        problems.push(Problem::new(
            file,
            format!("{field} from {pa} to {pb}"),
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
        assert!(mesh_problems(&mesh, "x.obj", None).is_empty());
    }

    #[test]
    fn only_vertices_that_tobj_split_are_seams() {
        // A square of two triangles whose corner `v 2` has two `vt` (split into two vertices),
        // and below it a second sheet whose own `v` lines lie exactly on the square's bottom
        // edge (a closed lip slit): those stay apart.
        let obj = "o top\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n\
                   vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 0.5 0\n\
                   f 1/1 2/2 3/3\nf 1/1 3/3 4/4\nf 2/5 3/3 1/1\n\
                   o bottom\nv 0 0 0\nv 1 0 0\nv 0 -1 0\nf 5 6 7\n";
        let parsed = parse_obj_parts(obj.as_bytes()).unwrap();
        let m = &parsed.mesh;
        assert_eq!(m.seams.len(), 1, "{:?}", m.seams);
        let set = &m.seams[0];
        assert_eq!(set.len(), 2);
        assert!(
            set.iter().all(|&v| m.positions[v as usize] == Vec3::X),
            "{set:?}"
        );
        let bottom = m.group("bottom").unwrap().vertices.clone();
        assert!(
            m.seams.iter().flatten().all(|v| !bottom.contains(v)),
            "another object's vertex at the same place is no seam: {:?}",
            m.seams
        );
        // Without `vt` or `vn` nothing is split, and no seam is looked for.
        let plain = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 0\nv 1 0 0\nv 0 -1 0\nf 1 2 3\nf 5 4 6\n";
        assert!(parse_obj(plain.as_bytes()).unwrap().seams.is_empty());
    }

    #[test]
    fn texture_coordinates_must_be_finite() {
        let obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt nan 1\nvt 1e39 0\nf 1/1 2/2 3/3\n";
        let mesh = parse_obj(obj.as_bytes()).unwrap();
        let problems = mesh_problems(&mesh, "x.obj", None);
        let fields: Vec<&str> = problems.iter().map(|p| p.field.as_str()).collect();
        assert_eq!(fields, ["vertex[1] vt", "vertex[2] vt"], "{problems:?}");
        assert!(problems[0].value.contains("NaN"), "{problems:?}");
    }

    #[test]
    fn colours_on_some_vertices_only_are_named_with_their_lines() {
        let obj = "o skin\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n\
                   o eye\nv 0 0 1 1 1 1\nv 1 0 1 1 1 1\nv 0 1 1 1 1 1\nf 4 5 6\n";
        let e = parse_obj(obj.as_bytes()).unwrap_err();
        assert!(e.contains("line 7") && e.contains("line 2"), "{e}");
    }

    #[test]
    fn colours_that_are_not_numbers_in_0_to_1_are_named_with_their_line() {
        for (bad, shown) in [
            ("nan 0 0", "nan 0 0"),
            ("0 inf 0", "0 inf 0"),
            ("255 128 0", "255 128 0"),
            ("0.5 -0.2 0", "0.5 -0.2 0"),
        ] {
            let obj = format!("v 0 0 0 1 1 1\nv 1 0 0 {bad}\nv 0 1 0 1 1 1\nf 1 2 3\n");
            let e = parse_obj(obj.as_bytes()).unwrap_err();
            assert!(e.contains(&format!("line 2: vertex colour {shown}")), "{e}");
        }
        // Rounding just past the ends is kept.
        let obj = "v 0 0 0 1.0004 0 -0.0002\nv 1 0 0 1 1 1\nv 0 1 0 1 1 1\nf 1 2 3\n";
        assert!(parse_obj(obj.as_bytes()).is_ok());
    }

    #[test]
    fn what_tobj_cannot_read_is_named_with_its_line() {
        let tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\n";
        for (face, expected) in [
            (
                "f 1 2 9",
                "line 5: face corner \"9\" names v 9, but the file has 3 `v` lines",
            ),
            (
                "f 1 2 a",
                "line 5: face corner \"a\" has \"a\", not a whole number",
            ),
            (
                "f 1/2 2/1 3/1",
                "line 5: face corner \"1/2\" names vt 2, but the file has 1",
            ),
            ("f 1 2 -4", "line 5: face corner \"-4\" names v -4"),
            ("f 1 2", "line 5: a face of 2 corners: expected at least 3"),
        ] {
            let e = parse_obj(format!("{tri}{face}\n").as_bytes()).unwrap_err();
            assert!(e.contains(expected), "{face}: {e}");
        }
        let e = parse_obj(b"v 0 0 0\nv 1 2\nv 0 1 0\nf 1 2 3\n").unwrap_err();
        assert!(
            e.contains("line 2: `v 1 2` has 2 numbers: expected at least 3"),
            "{e}"
        );
        let e = parse_obj(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0 junk\nvt 0\nf 1 2 3\n").unwrap_err();
        assert!(
            e.contains("line 5: `vt 0` has 1 number: expected at least 2"),
            "{e}"
        );
        let e = parse_obj(b"v 0 0 0\nv 1 x 0\nv 0 1 0\nf 1 2 3\n").unwrap_err();
        assert!(
            e.contains("line 2: \"x\" in `v 1 x 0` is not a number"),
            "{e}"
        );
        let e = parse_obj(b"v 0 0 0\n\xff\xfe\nv 1 0 0\nv 0 1 0\nf 1 3 4\n").unwrap_err();
        assert!(e.contains("line 2: not UTF-8 text"), "{e}");
        // Indented lines count as lines; `vt` indices without `vt` lines are not the fault.
        let e =
            parse_obj(b"  v 0 0 0\n  v 1 0 0\n  v 0 1 0\nf 1/5 2/5 3/5\nf 1 2 9\n").unwrap_err();
        assert!(
            e.contains("line 5: face corner \"9\" names v 9, but the file has 3"),
            "{e}"
        );
        // Relative indices and comment lines read as before; a comment after a face is data
        // to tobj, so that is what is named.
        let mesh = parse_obj(format!("{tri}# the last three\nf -3 -2 -1\n").as_bytes()).unwrap();
        assert_eq!(mesh.indices.len(), 3);
        let e = parse_obj(format!("{tri}f 1 2 3 # a comment\n").as_bytes()).unwrap_err();
        assert!(e.contains("line 5: face corner \"#\""), "{e}");
        // What follows x y z on a `v` line: a w (non-zero), or three colour values.
        let f = "f 1 2 3\n";
        for (v2, expected) in [
            ("v 1 0 0 0", "line 2: `v 1 0 0 0` has a w of 0: expected a non-zero w"),
            ("v 1 0 0 w", "line 2: `v 1 0 0 w` has \"w\" after x y z: expected a number"),
            ("v 1 0 0 1 1", "line 2: `v 1 0 0 1 1` has 5 values: expected 3 (x y z)"),
            ("v 1 0 0 # right", "has 5 values: expected 3 (x y z), 4 (x y z w) or 6 (x y z r g b) (a `#` comment after the values is read as values"),
        ] {
            let e = parse_obj(format!("v 0 0 0\n{v2}\nv 0 1 0\n{f}").as_bytes()).unwrap_err();
            assert!(e.contains(expected), "{v2}: {e}");
        }
        let seven = "v 0 0 0 1 1 1 1\nv 1 0 0 1 1 1 1\nv 0 1 0 1 1 1 1\n";
        let e = parse_obj(format!("{seven}{f}").as_bytes()).unwrap_err();
        assert!(e.contains("line 1: `v 0 0 0 1 1 1 1` has 7 values"), "{e}");
        let mesh = parse_obj(format!("v 0 0 0\nv 2 0 0 2\nv 0 1 0\n{f}").as_bytes()).unwrap();
        assert_eq!(mesh.positions[1], Vec3::X, "w divides x y z");
        // Lines (`l`) are left out, but tobj reads their corners' words as a face's.
        let e = parse_obj(format!("{tri}l 1 x\n{f}").as_bytes()).unwrap_err();
        assert!(e.contains("line 5: face corner \"x\" has \"x\""), "{e}");
        assert!(parse_obj(format!("{tri}l 1 9\n{f}").as_bytes()).is_ok());
        let e = parse_obj(format!("{tri}usemtl\n{f}").as_bytes()).unwrap_err();
        assert!(
            e.contains("line 5: `usemtl` without a material name"),
            "{e}"
        );
        // A face may name a vertex below it in its own object, not one of the next object.
        let e = parse_obj(b"o a\nv 0 0 0\nv 1 0 0\nf 1 2 3\no b\nv 0 1 0\nf 1 2 3\n").unwrap_err();
        assert!(
            e.contains(
                "line 4: face corner \"3\" names v 3, which comes after its object ends (line 5)"
            ),
            "{e}"
        );
        assert!(parse_obj(b"o a\nf 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n").is_ok());
    }

    #[test]
    fn mesh_problems_name_obj_lines_and_v_numbers() {
        // Faces out of `v` order, so tobj's numbering differs from the file's.
        let obj = "o a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nv nan 0 0\n\
                   f 5 1 2\nf 2 1 4\nf 1 2 3\nf 1 3 3\nf 6 1 3\n";
        let parsed = parse_obj_parts(obj.as_bytes()).unwrap();
        let problems = mesh_problems(&parsed.mesh, "x.obj", parsed.lines.as_ref());
        let text: Vec<String> = problems.iter().map(|p| p.to_string()).collect();
        let all = text.join("\n");
        for needle in [
            "x.obj: v 6 (line 7) = [NaN, 0, 0]",
            "x.obj: face on line 11 = corners v 1, v 3, v 3: expected three different vertices",
            "edge v 1 (line 2) – v 2 (line 3) from [0, 0, 0] to [1, 0, 0] = shared by 3 \
             triangles (faces on lines 8, 9, 10)",
        ] {
            assert!(all.contains(needle), "{needle}:\n{all}");
        }
    }

    #[test]
    fn three_triangles_on_one_edge_are_non_manifold() {
        let obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n";
        let mesh = parse_obj(obj.as_bytes()).unwrap();
        let problems = mesh_problems(&mesh, "x.obj", None);
        assert!(
            problems
                .iter()
                .any(|p| p.field.starts_with("edge (0, 1) from ")),
            "{problems:?}"
        );
    }
}
