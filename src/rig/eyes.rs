//! Finding the eyeballs of a head whose parts are not separate groups (many OBJ heads are one
//! object `Head`): an eyeball is a connected component of the surface that is nearly a sphere,
//! small against the head, and has a mirror twin at the same height and depth.

use crate::mesh::Mesh;
use glam::Vec3;
use std::collections::HashMap;

/// One eyeball found in a mesh.
#[derive(Clone, Debug, PartialEq)]
pub struct FoundEye {
    /// The triangles of the eyeball (every component of it: eyeball, cornea, iris shells).
    pub triangles: Vec<u32>,
    pub center: Vec3,
    pub radius: f32,
}

/// A connected component (vertices welded by position, so UV seams do not split it).
struct Component {
    triangles: Vec<u32>,
    center: Vec3,
    radius: f32,
    /// Spread of the vertices' distances from `center`, relative to `radius`.
    roundness: f32,
    min: Vec3,
    max: Vec3,
}

/// The left (+x, the face's own left) and right eyeballs of `mesh`, or `None` when no pair of
/// plausible eyeballs exists.
pub fn find_eyeballs(mesh: &Mesh) -> Option<[FoundEye; 2]> {
    let (lo, hi) = mesh.bounds()?;
    let head = hi - lo;
    let size = head.max_element();
    if !(size.is_finite() && size > 0.0) {
        return None;
    }
    let components = components(mesh);
    let plausible: Vec<&Component> = components
        .iter()
        .filter(|c| {
            let extent = c.max - c.min;
            c.triangles.len() >= 8
                && c.roundness < 0.15
                && extent.min_element() > 0.6 * extent.max_element()
                && c.radius > 0.01 * size
                && c.radius < 0.2 * size
        })
        .collect();
    let middle = 0.5 * (lo.x + hi.x);
    let mut best: Option<(f32, usize, usize)> = None;
    for (i, a) in plausible.iter().enumerate() {
        for (j, b) in plausible.iter().enumerate().skip(i + 1) {
            let r = 0.5 * (a.radius + b.radius);
            let mirrored = (a.radius.min(b.radius) / a.radius.max(b.radius)) > 0.8
                && (a.center.y - b.center.y).abs() < r
                && (a.center.z - b.center.z).abs() < r
                && (a.center.x - b.center.x).abs() > 2.0 * r
                && (0.5 * (a.center.x + b.center.x) - middle).abs() < 0.1 * head.x.max(1e-6);
            if mirrored && best.is_none_or(|(score, _, _)| r > score) {
                best = Some((r, i, j));
            }
        }
    }
    let (_, i, j) = best?;
    let (left, right) = if plausible[i].center.x > plausible[j].center.x {
        (plausible[i], plausible[j])
    } else {
        (plausible[j], plausible[i])
    };
    // Shells inside an eyeball (cornea, iris) turn with it.
    let eye = |ball: &Component| {
        let mut triangles: Vec<u32> = components
            .iter()
            .filter(|c| {
                std::ptr::eq(*c, ball)
                    || (c.min - ball.center).length() < 1.25 * ball.radius
                        && (c.max - ball.center).length() < 1.25 * ball.radius
            })
            .flat_map(|c| c.triangles.iter().copied())
            .collect();
        triangles.sort_unstable();
        FoundEye {
            triangles,
            center: ball.center,
            radius: ball.radius,
        }
    };
    Some([eye(left), eye(right)])
}

/// The head's middle along z when both eye centres lie behind it: heads face +z, so such a
/// head faces −z and a rig's face would sit on the back of its skull.
pub fn behind_the_middle(mesh: &Mesh, centers: [Vec3; 2]) -> Option<f32> {
    let (lo, hi) = mesh.skin_bounds()?;
    let middle = 0.5 * (lo.z + hi.z);
    centers.iter().all(|c| c.z < middle).then_some(middle)
}

/// A sphere fitted to points: the centre of their bounding box and their mean distance from it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sphere {
    pub center: Vec3,
    pub radius: f32,
    /// Spread of the points' distances from `center`, relative to `radius` (0 on a sphere).
    pub roundness: f32,
}

/// The sphere detection fits to an eyeball, for any set of points (an eye group's vertices).
pub fn fit_sphere(points: &[Vec3]) -> Sphere {
    let (min, max) = points.iter().fold(
        (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)),
        |(lo, hi), &p| (lo.min(p), hi.max(p)),
    );
    let center = if points.is_empty() {
        Vec3::ZERO
    } else {
        0.5 * (min + max)
    };
    let n = points.len().max(1) as f32;
    let radius = points.iter().map(|p| (*p - center).length()).sum::<f32>() / n;
    let var = points
        .iter()
        .map(|p| ((*p - center).length() - radius).powi(2))
        .sum::<f32>()
        / n;
    Sphere {
        center,
        radius,
        roundness: var.sqrt() / radius.max(f32::MIN_POSITIVE),
    }
}

/// [`fit_sphere`] of the vertices of every group named `name`; `None` when it has none.
pub fn group_sphere(mesh: &Mesh, name: &str) -> Option<Sphere> {
    let points: Vec<Vec3> = (mesh.groups.iter())
        .filter(|g| g.name == name)
        .flat_map(|g| mesh.positions[g.vertices.start as usize..g.vertices.end as usize].iter())
        .copied()
        .collect();
    (!points.is_empty()).then(|| fit_sphere(&points))
}

fn components(mesh: &Mesh) -> Vec<Component> {
    // Weld by exact position.
    let mut weld: HashMap<[u32; 3], u32> = HashMap::new();
    let rep: Vec<u32> = mesh
        .positions
        .iter()
        .enumerate()
        .map(|(i, p)| {
            *weld
                .entry(p.to_array().map(f32::to_bits))
                .or_insert(i as u32)
        })
        .collect();
    let mut parent: Vec<u32> = (0..mesh.positions.len() as u32).collect();
    fn find(parent: &mut [u32], mut x: u32) -> u32 {
        while parent[x as usize] != x {
            parent[x as usize] = parent[parent[x as usize] as usize];
            x = parent[x as usize];
        }
        x
    }
    for tri in mesh.indices.chunks_exact(3) {
        let a = find(&mut parent, rep[tri[0] as usize]);
        for &v in &tri[1..] {
            let b = find(&mut parent, rep[v as usize]);
            if a != b {
                parent[b as usize] = a;
            }
        }
    }
    let mut by_root: HashMap<u32, usize> = HashMap::new();
    let mut groups: Vec<Vec<u32>> = Vec::new();
    for (t, tri) in mesh.indices.chunks_exact(3).enumerate() {
        let root = find(&mut parent, rep[tri[0] as usize]);
        let k = *by_root.entry(root).or_insert_with(|| {
            groups.push(Vec::new());
            groups.len() - 1
        });
        groups[k].push(t as u32);
    }
    groups
        .into_iter()
        .map(|triangles| {
            let mut vertices: Vec<u32> = triangles
                .iter()
                .flat_map(|&t| {
                    mesh.indices[3 * t as usize..3 * t as usize + 3]
                        .iter()
                        .map(|&v| rep[v as usize])
                })
                .collect();
            vertices.sort_unstable();
            vertices.dedup();
            let points: Vec<Vec3> = vertices
                .iter()
                .map(|&v| mesh.positions[v as usize])
                .collect();
            let (min, max) = points.iter().fold(
                (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)),
                |(lo, hi), &p| (lo.min(p), hi.max(p)),
            );
            let sphere = fit_sphere(&points);
            Component {
                triangles,
                center: sphere.center,
                radius: sphere.radius,
                roundness: sphere.roundness,
                min,
                max,
            }
        })
        .collect()
}

/// `mesh` written as OBJ with each eyeball moved into its own object `eye_l` / `eye_r` and every
/// other group keeping its name and the rest of its triangles (a group left empty is dropped).
/// Vertices are written in the order the objects' faces first use them, so loading the text
/// numbers them exactly as written. Colours are written as sRGB; normals are recomputed on load.
/// A textured mesh keeps its texture coordinates: a `vt` after each `v` (OBJ's convention, v
/// up from the image's bottom row) and faces `f a/a b/b c/c`.
pub fn split_obj(mesh: &Mesh, eyes: &[FoundEye; 2], comment: &str) -> String {
    use std::fmt::Write;
    let mut in_eye = vec![None; mesh.triangle_count()];
    for (e, eye) in eyes.iter().enumerate() {
        for &t in &eye.triangles {
            in_eye[t as usize] = Some(e);
        }
    }
    let mut objects: Vec<(String, Vec<u32>)> = Vec::new();
    let mut grouped = vec![false; mesh.triangle_count()];
    for g in &mesh.groups {
        let tris: Vec<u32> = (g.triangles.start..g.triangles.end)
            .filter(|&t| in_eye[t as usize].is_none())
            .collect();
        for t in g.triangles.start..g.triangles.end {
            grouped[t as usize] = true;
        }
        if !tris.is_empty() {
            objects.push((g.name.clone(), tris));
        }
    }
    let loose: Vec<u32> = (0..mesh.triangle_count() as u32)
        .filter(|&t| !grouped[t as usize] && in_eye[t as usize].is_none())
        .collect();
    if !loose.is_empty() {
        objects.push(("skin".into(), loose));
    }
    for (name, eye) in ["eye_l", "eye_r"].iter().zip(eyes) {
        objects.push((name.to_string(), eye.triangles.clone()));
    }
    let mut out = String::new();
    for line in comment.lines() {
        writeln!(out, "# {line}").unwrap();
    }
    let with_uvs = mesh.has_uvs();
    let default_color = super::obj::DEFAULT_SRGB.map(crate::frame::srgb_to_linear);
    let mut written = 0u32;
    for (name, tris) in &objects {
        writeln!(out, "o {name}").unwrap();
        let mut number: HashMap<u32, u32> = HashMap::new();
        let mut faces = String::new();
        // A part whose OBJ had no vertex colours (all the reader's default) is written without
        // them, so that reading it back tells the same: a textured part then shows its image
        // untinted.
        let uncolored = (mesh.corner_indices(tris).iter()).all(|&v| {
            mesh.colors
                .get(v as usize)
                .is_none_or(|c| *c == default_color)
        });
        for &t in tris {
            let mut f = [0u32; 3];
            for (k, slot) in f.iter_mut().enumerate() {
                let v = mesh.indices[3 * t as usize + k];
                *slot = *number.entry(v).or_insert_with(|| {
                    let p = mesh.positions[v as usize];
                    let c = mesh.colors.get(v as usize).copied().unwrap_or([0.5; 3]);
                    if uncolored {
                        writeln!(out, "v {} {} {}", p.x, p.y, p.z).unwrap();
                    } else {
                        let [r, g, b] = c.map(crate::frame::linear_to_srgb);
                        writeln!(out, "v {} {} {} {r} {g} {b}", p.x, p.y, p.z).unwrap();
                    }
                    if with_uvs {
                        let uv = mesh.uvs[v as usize];
                        writeln!(out, "vt {} {}", uv[0], 1.0 - uv[1]).unwrap();
                    }
                    written += 1;
                    written
                });
            }
            if with_uvs {
                let [a, b, c] = f;
                writeln!(faces, "f {a}/{a} {b}/{b} {c}/{c}").unwrap();
            } else {
                writeln!(faces, "f {} {} {}", f[0], f[1], f[2]).unwrap();
            }
        }
        out.push_str(&faces);
    }
    out
}
