//! Level of detail: a simplified copy of a mesh for small outputs, where lavapipe's cost per
//! triangle and per 4×4 pixel block is spent on triangles smaller than a pixel.
//!
//! The simplified mesh keeps a subset of the full mesh's vertices at their rest positions
//! ([`Simplified::source_vertices`]), so anything defined per vertex (DFFD coordinates, lid
//! weights, wrinkle lines) carries over exactly by indexing. meshoptimizer chooses the edges to
//! collapse; colour, normal, gloss and the caller's per-vertex weights are attributes of its
//! error metric, so the lid and lip lines (where colour and lid weights change) and the
//! silhouette (where normals turn) keep their vertices. Measured looks and costs are in
//! `docs/performance.md`.

use super::Camera;
use crate::mesh::{Group, Mesh};
use glam::Vec3;

/// Which detail renders: the CLI's `--lod auto|preview|full|N`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Lod {
    /// From the output size and the head's size on screen ([`auto_triangles`]).
    #[default]
    Auto,
    /// The same rule with [`PREVIEW_PIXELS_PER_TRIANGLE`] and floor [`PREVIEW_MIN_SHARE`]: a
    /// third of `auto`'s triangles at 256², about 1.7× `auto`'s frames per second, with less
    /// colour detail.
    Preview,
    /// The mesh as loaded.
    Full,
    /// About this many triangles (the full mesh when it has fewer).
    Triangles(u32),
}

/// The fewest triangles `--lod N` accepts: below this a head is no longer a head.
pub const MIN_TRIANGLES: u32 = 500;

impl std::str::FromStr for Lod {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "auto" => Ok(Lod::Auto),
            "preview" => Ok(Lod::Preview),
            "full" => Ok(Lod::Full),
            _ => match s.parse::<u32>() {
                Ok(n) if n >= MIN_TRIANGLES => Ok(Lod::Triangles(n)),
                _ => Err(format!(
                    "{s:?}: expected auto, preview, full or a triangle count of at least {MIN_TRIANGLES}"
                )),
            },
        }
    }
}

impl std::fmt::Display for Lod {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Lod::Auto => f.write_str("auto"),
            Lod::Preview => f.write_str("preview"),
            Lod::Full => f.write_str("full"),
            Lod::Triangles(n) => write!(f, "{n}"),
        }
    }
}

/// Projected pixels per camera-facing triangle below which `auto` simplifies: at 256² the
/// default head's 26.7k triangles cover about 1.5 px each where they face the camera.
pub const AUTO_PIXELS_PER_TRIANGLE: f32 = 2.0;

/// The smallest share of the full mesh `auto` keeps, whatever the size: below it the mean
/// FLIP against the full mesh passes 0.005 on the default head (22,000 of 26,690 triangles:
/// 0.0055 at 128²; 23,796: 0.0029 at 256²). Smaller frames do not hide a coarser mesh: a
/// pixel there covers more of the face.
pub const AUTO_MIN_SHARE: f32 = 0.89;

/// Projected pixels per camera-facing triangle for `preview`: three times `auto`'s, about 8,000
/// of the default head's triangles at 256² (mean FLIP 0.027 against the full mesh, about 1.7× `auto`'s
/// frames per second; `docs/performance.md`), the full mesh from about 470² up.
pub const PREVIEW_PIXELS_PER_TRIANGLE: f32 = 6.0;

/// The smallest share of the full mesh `preview` keeps: smaller frames show more of each
/// triangle, so they keep the 256² budget (30 % of the default head) rather than shrink it.
pub const PREVIEW_MIN_SHARE: f32 = 0.3;

impl Lod {
    /// The triangle budget this choice gives `mesh` seen by `camera` at `width`×`height`;
    /// `None` renders the full mesh.
    pub fn triangles(
        &self,
        mesh: &Mesh,
        camera: &Camera,
        width: u32,
        height: u32,
    ) -> Option<usize> {
        let full = mesh.triangle_count();
        let budget = match *self {
            Lod::Full => return None,
            Lod::Triangles(n) => n as usize,
            Lod::Auto | Lod::Preview => {
                // The same pixel rule, with its own pixels per triangle and floor.
                let (pixels, min_share) = match *self {
                    Lod::Auto => (AUTO_PIXELS_PER_TRIANGLE, AUTO_MIN_SHARE),
                    _ => (PREVIEW_PIXELS_PER_TRIANGLE, PREVIEW_MIN_SHARE),
                };
                triangles_at(mesh, camera, width, height, pixels)
                    .max((full as f32 * min_share).ceil() as usize)
            }
        };
        (budget < full).then_some(budget)
    }
}

/// `auto`'s budget: enough triangles that those facing the camera cover
/// [`AUTO_PIXELS_PER_TRIANGLE`] pixels each, in proportion to the mesh's share of camera-facing
/// triangles (so a small head on a large frame gets few, a close-up all).
pub fn auto_triangles(mesh: &Mesh, camera: &Camera, width: u32, height: u32) -> usize {
    triangles_at(mesh, camera, width, height, AUTO_PIXELS_PER_TRIANGLE)
}

/// The budget at which camera-facing triangles cover `pixels_per_triangle` pixels each.
fn triangles_at(
    mesh: &Mesh,
    camera: &Camera,
    width: u32,
    height: u32,
    pixels_per_triangle: f32,
) -> usize {
    let view_proj = camera.projection(width as f32 / height as f32) * camera.view();
    let to_px = |p: Vec3| {
        let c = view_proj * p.extend(1.0);
        let w = c.w.max(1e-6);
        glam::Vec2::new(
            (c.x / w * 0.5 + 0.5) * width as f32,
            (c.y / w * 0.5 + 0.5) * height as f32,
        )
    };
    let (mut area, mut facing) = (0.0f64, 0usize);
    for t in mesh.indices.chunks_exact(3) {
        let [a, b, c] = [0, 1, 2].map(|k| to_px(mesh.positions[t[k] as usize]));
        let twice = (b - a).perp_dot(c - a);
        if twice > 0.0 {
            area += f64::from(twice) * 0.5;
            facing += 1;
        }
    }
    if facing == 0 {
        return mesh.triangle_count();
    }
    let wanted_facing = area / f64::from(pixels_per_triangle);
    let share = mesh.triangle_count() as f64 / facing as f64;
    (wanted_facing * share).round() as usize
}

/// A simplified mesh and, per vertex, the full mesh's vertex it is.
#[derive(Clone, Debug, PartialEq)]
pub struct Simplified {
    pub mesh: Mesh,
    /// `source_vertices[v]` is the full mesh's index of vertex `v`; ascending.
    pub source_vertices: Vec<u32>,
}

/// Weights of the attributes in meshoptimizer's error metric, relative to position error in
/// units of the mesh's extent: colour and gloss changes are what a viewer sees first.
const COLOR_WEIGHT: f32 = 1.0;
const GLOSS_WEIGHT: f32 = 0.5;
const NORMAL_WEIGHT: f32 = 0.5;
/// Texture coordinates (in image widths) weigh like colour: a collapse that slides a textured
/// vertex across its image stretches what the image shows.
const UV_WEIGHT: f32 = 1.0;

/// `mesh` simplified to about `target_triangles`, each group (each part of a head) in
/// proportion to its triangles, on its own, so that parts never merge. `extra` are further
/// per-vertex attributes (one value per vertex, with a weight) whose changes should be kept,
/// e.g. a rig's lid weights. Vertices keep their positions, normals, colours, gloss and texture coordinates; groups
/// keep their names and order; `creases` are dropped (posing recomputes them).
pub fn simplify(mesh: &Mesh, target_triangles: usize, extra: &[(&[f32], f32)]) -> Simplified {
    let n = mesh.positions.len();
    let flat: Vec<f32> = mesh.positions.iter().flat_map(|p| p.to_array()).collect();
    let adapter = meshopt::VertexDataAdapter::new(bytemuck::cast_slice(&flat), 12, 0)
        .expect("stride 12 holds xyz");
    let mut weights = vec![COLOR_WEIGHT; 3];
    weights.extend([GLOSS_WEIGHT, NORMAL_WEIGHT, NORMAL_WEIGHT, NORMAL_WEIGHT]);
    let with_uvs = mesh.has_uvs();
    if with_uvs {
        weights.extend([UV_WEIGHT; 2]);
    }
    weights.extend(extra.iter().map(|(_, w)| *w));
    let stride = weights.len();
    let mut attributes = Vec::with_capacity(n * stride);
    for v in 0..n {
        let c = mesh.colors.get(v).copied().unwrap_or([0.5; 3]);
        let normal = mesh.normals.get(v).copied().unwrap_or(Vec3::Z);
        attributes.extend(c);
        attributes.push(mesh.gloss.get(v).copied().unwrap_or(0.0));
        attributes.extend(normal.to_array());
        if with_uvs {
            attributes.extend(mesh.uvs[v]);
        }
        attributes.extend(extra.iter().map(|(a, _)| a.get(v).copied().unwrap_or(0.0)));
    }
    let locks = vec![false; n];
    let full = mesh.triangle_count().max(1);
    let groups = mesh.groups.iter().map(Some).chain([None]);
    let sets: Vec<(Option<&Group>, Vec<u32>)> = groups
        .zip(mesh.triangle_sets())
        .map(|(g, set)| (g, mesh.corner_indices(&set)))
        .collect();
    let simplified: Vec<(Option<&Group>, Vec<u32>)> = sets
        .into_iter()
        .map(|(g, tris)| {
            let want = (tris.len() / 3 * target_triangles).div_ceil(full) * 3;
            let out = if tris.is_empty() || want >= tris.len() {
                tris
            } else {
                meshopt::simplify_with_attributes_and_locks(
                    &tris,
                    &adapter,
                    &attributes,
                    &weights,
                    stride * 4,
                    &locks,
                    want,
                    // Relative error cap: never collapse what would move the surface by more
                    // than 1 % of the mesh's extent, whatever the budget.
                    0.01,
                    meshopt::SimplifyOptions::LockBorder,
                    None,
                )
            };
            (g, out)
        })
        .collect();
    compact(mesh, &simplified)
}

/// The entries at `keep` of a per-vertex attribute of `n` vertices; one of another length
/// (none) gives none.
fn kept<T: Copy>(values: &[T], keep: &[u32], n: usize) -> Vec<T> {
    if values.len() != n {
        return Vec::new();
    }
    keep.iter().map(|&v| values[v as usize]).collect()
}

impl Simplified {
    /// A per-vertex attribute of the full mesh (`full_vertices` entries) restricted to the
    /// kept vertices; an attribute of another length (empty: none) gives none.
    pub fn restrict<T: Copy>(&self, values: &[T], full_vertices: usize) -> Vec<T> {
        kept(values, &self.source_vertices, full_vertices)
    }
}

/// Keeps the vertices the simplified triangles use, in the full mesh's order (so each group's
/// vertices stay contiguous), and renumbers triangles and group ranges.
fn compact(mesh: &Mesh, sets: &[(Option<&Group>, Vec<u32>)]) -> Simplified {
    let n = mesh.positions.len();
    let mut used = vec![false; n];
    for (_, tris) in sets {
        tris.iter().for_each(|&v| used[v as usize] = true);
    }
    let source_vertices: Vec<u32> = (0..n as u32).filter(|&v| used[v as usize]).collect();
    let mut new_index = vec![u32::MAX; n];
    for (i, &v) in source_vertices.iter().enumerate() {
        new_index[v as usize] = i as u32;
    }
    let mut out = Mesh {
        positions: kept(&mesh.positions, &source_vertices, n),
        normals: kept(&mesh.normals, &source_vertices, n),
        colors: kept(&mesh.colors, &source_vertices, n),
        gloss: kept(&mesh.gloss, &source_vertices, n),
        creases: Vec::new(),
        uvs: kept(&mesh.uvs, &source_vertices, n),
        seams: mesh
            .seams
            .iter()
            .map(|set| {
                let kept: Vec<u32> = set.iter().map(|&v| new_index[v as usize]).collect();
                kept.into_iter()
                    .filter(|&v| v != u32::MAX)
                    .collect::<Vec<u32>>()
            })
            .filter(|set| set.len() > 1)
            .collect(),
        indices: Vec::new(),
        groups: Vec::new(),
    };
    // A vertex range maps to the kept vertices inside it.
    let first_kept_at_or_after = |v: u32| source_vertices.partition_point(|&s| s < v) as u32;
    for (group, tris) in sets {
        let start = (out.indices.len() / 3) as u32;
        out.indices
            .extend(tris.iter().map(|&v| new_index[v as usize]));
        if let Some(g) = group {
            out.groups.push(Group {
                name: g.name.clone(),
                vertices: first_kept_at_or_after(g.vertices.start)
                    ..first_kept_at_or_after(g.vertices.end),
                triangles: start..(out.indices.len() / 3) as u32,
                albedo: g.albedo.clone(),
            });
        }
    }
    Simplified {
        mesh: out,
        source_vertices,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A UV sphere of `rings × segments` quads, closed by its poles, radius 1.
    fn sphere(rings: u32, segments: u32) -> Mesh {
        let mut positions = vec![Vec3::Y];
        for r in 1..rings {
            let theta = std::f32::consts::PI * r as f32 / rings as f32;
            for s in 0..segments {
                let phi = std::f32::consts::TAU * s as f32 / segments as f32;
                positions.push(Vec3::new(
                    theta.sin() * phi.cos(),
                    theta.cos(),
                    theta.sin() * phi.sin(),
                ));
            }
        }
        positions.push(-Vec3::Y);
        let ring = |r: u32, s: u32| 1 + (r - 1) * segments + s % segments;
        let bottom = positions.len() as u32 - 1;
        let mut indices = Vec::new();
        for s in 0..segments {
            indices.extend([0, ring(1, s + 1), ring(1, s)]);
            indices.extend([bottom, ring(rings - 1, s), ring(rings - 1, s + 1)]);
            for r in 1..rings - 1 {
                let (a, b, c, d) = (
                    ring(r, s),
                    ring(r, s + 1),
                    ring(r + 1, s),
                    ring(r + 1, s + 1),
                );
                indices.extend([a, b, d, a, d, c]);
            }
        }
        let mut mesh = Mesh {
            colors: positions
                .iter()
                .map(|p| {
                    if p.x > 0.0 {
                        [0.8, 0.1, 0.1]
                    } else {
                        [0.1, 0.1, 0.8]
                    }
                })
                .collect(),
            positions,
            indices,
            ..Default::default()
        };
        mesh.recompute_normals();
        let (v, t) = (mesh.positions.len() as u32, mesh.triangle_count() as u32);
        mesh.groups.push(Group {
            name: "ball".into(),
            vertices: 0..v,
            triangles: 0..t,
            albedo: None,
        });
        mesh
    }

    #[test]
    fn lod_parses_and_prints_its_four_forms() {
        for s in ["auto", "preview", "full", "9000"] {
            assert_eq!(s.parse::<Lod>().unwrap().to_string(), s);
        }
        let e = "12".parse::<Lod>().unwrap_err();
        assert!(e.contains("\"12\"") && e.contains("at least 500"), "{e}");
        assert!("fine".parse::<Lod>().is_err());
    }

    #[test]
    fn simplified_vertices_are_full_mesh_vertices_with_their_attributes() {
        let full = sphere(40, 64);
        let lod = simplify(&full, full.triangle_count() / 4, &[]);
        let tris = lod.mesh.triangle_count();
        assert!(
            tris < full.triangle_count() / 2 && tris > full.triangle_count() / 8,
            "{tris}"
        );
        assert!(lod.source_vertices.windows(2).all(|w| w[0] < w[1]));
        for (v, &s) in lod.source_vertices.iter().enumerate() {
            assert_eq!(lod.mesh.positions[v], full.positions[s as usize]);
            assert_eq!(lod.mesh.colors[v], full.colors[s as usize]);
            assert_eq!(lod.mesh.normals[v], full.normals[s as usize]);
        }
        assert!(lod
            .mesh
            .indices
            .iter()
            .all(|&i| (i as usize) < lod.mesh.positions.len()));
        let g = &lod.mesh.groups[0];
        assert_eq!((g.name.as_str(), g.triangles.end as usize), ("ball", tris));
        assert_eq!(g.vertices, 0..lod.mesh.positions.len() as u32);
        assert!(
            crate::mesh::is_closed(&lod.mesh.indices),
            "a closed part stays closed"
        );
    }

    #[test]
    fn a_colour_edge_keeps_its_vertices() {
        // Vertices along the red/blue boundary (x ≈ 0) survive more often than those in
        // flat-coloured areas; on the same sphere in one colour they do not.
        let kept_near_edge = |full: &Mesh| {
            let lod = simplify(full, full.triangle_count() / 4, &[]);
            let share = |f: &dyn Fn(Vec3) -> bool| {
                let all = full.positions.iter().filter(|p| f(**p)).count() as f32;
                let left = lod.mesh.positions.iter().filter(|p| f(**p)).count() as f32;
                left / all
            };
            share(&|p| p.x.abs() < 0.05) / share(&|p| p.x.abs() > 0.3)
        };
        let coloured = kept_near_edge(&sphere(40, 64));
        let mut plain = sphere(40, 64);
        plain.colors.iter_mut().for_each(|c| *c = [0.5; 3]);
        let plain = kept_near_edge(&plain);
        assert!(
            coloured > 1.2 && coloured > plain + 0.2,
            "coloured {coloured}, plain {plain}"
        );
    }

    #[test]
    fn the_budget_follows_the_size_on_screen() {
        let full = sphere(60, 96);
        let camera = Camera::look_at(Vec3::new(0.0, 0.0, 6.0), Vec3::ZERO, 30.0);
        let small = auto_triangles(&full, &camera, 128, 128);
        let large = auto_triangles(&full, &camera, 512, 512);
        assert!(small < large, "{small} < {large}");
        // Sixteen times the pixels: sixteen times the triangles.
        assert!(
            (large as f32 / small as f32 - 16.0).abs() < 1.0,
            "{small} {large}"
        );
        assert_eq!(Lod::Full.triangles(&full, &camera, 64, 64), None);
        let floor = (full.triangle_count() as f32 * AUTO_MIN_SHARE).ceil() as usize;
        assert_eq!(Lod::Auto.triangles(&full, &camera, 16, 16), Some(floor));
        assert_eq!(Lod::Auto.triangles(&full, &camera, 4096, 4096), None);
        assert_eq!(
            Lod::Triangles(1_000_000).triangles(&full, &camera, 64, 64),
            None
        );
        assert_eq!(
            Lod::Triangles(900).triangles(&full, &camera, 64, 64),
            Some(900)
        );
        // Preview: a third of the pixel rule's triangles, at least its share of the mesh.
        let mid = auto_triangles(&full, &camera, 256, 256);
        let preview = Lod::Preview.triangles(&full, &camera, 256, 256).unwrap();
        assert!(
            preview > MIN_TRIANGLES as usize
                && (preview as f32 * 3.0 / mid as f32 - 1.0).abs() < 0.01,
            "{preview} {mid}"
        );
        let floor = (full.triangle_count() as f32 * PREVIEW_MIN_SHARE).ceil() as usize;
        assert_eq!(Lod::Preview.triangles(&full, &camera, 16, 16), Some(floor));
        assert_eq!(Lod::Preview.triangles(&full, &camera, 4096, 4096), None);
    }
}
