//! A synthetic rig for the pose tests and benchmark: a domed grid "face" with brow and mouth
//! key points, a lattice of level-2 controls, a ring of anchors, two UV-sphere eyeballs behind
//! round openings, and spherical upper/lower lid strips around each eye. Mirror-symmetric
//! about x = 0. Millimetres, face looking down +z.
#![allow(dead_code)]

use facevo::genome::KEY_POINTS;
use facevo::mesh::{Group, Mesh};
use facevo::rig::{CameraHint, EyeRig, GazeLimits, HeadRig, KeyPoint, Rig};
use glam::Vec3;
use std::collections::HashMap;

pub const EYE_RADIUS: f32 = 12.0;
pub const LID_RADIUS: f32 = 12.8;
/// Half-angle of the cornea cap around +z, degrees.
pub const CORNEA_DEG: f32 = 25.0;
pub const EYE_X: f32 = 32.0;

pub fn face_z(x: f32, y: f32) -> f32 {
    60.0 - 0.004 * x * x - 0.002 * y * y
}

pub fn eye_center(side: f32) -> Vec3 {
    let x = side * EYE_X;
    Vec3::new(x, 0.0, face_z(x, 0.0) - 4.0)
}

fn smoothstep(e0: f32, e1: f32, x: f32) -> f32 {
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// Face mask: 1 inside the inner ellipse, smooth fall to 0 at the outer one.
pub fn face_mask(x: f32, y: f32) -> f32 {
    let e = (x / 72.0).powi(2) + ((y + 12.0) / 95.0).powi(2);
    1.0 - smoothstep(0.7, 1.0, e)
}

pub struct Synthetic {
    pub rig: Rig,
    /// Vertices of the skin grid (the face, not the lid strips).
    pub grid: std::ops::Range<usize>,
    /// Cornea vertices of each eyeball (direction within `CORNEA_DEG` of +z).
    pub cornea: [Vec<usize>; 2],
    /// Lid-strip vertices of each eye (upper and lower).
    pub lids: [std::ops::Range<usize>; 2],
}

pub const KEY_XY: [[f32; 2]; KEY_POINTS] = [
    [15.0, 30.0],
    [30.0, 40.0],
    [50.0, 30.0],
    [-15.0, 30.0],
    [-30.0, 40.0],
    [-50.0, 30.0],
    [25.0, -55.0],
    [-25.0, -55.0],
    [0.0, -45.0],
    [0.0, -65.0],
];

pub const NOSE_ANCHORS_XY: [[f32; 2]; 7] = [
    [0.0, -25.0],
    [15.0, -25.0],
    [-15.0, -25.0],
    [35.0, -25.0],
    [-35.0, -25.0],
    [55.0, -25.0],
    [-55.0, -25.0],
];

use facevo::rig::file::KEY_POINT_NAMES as KEY_NAMES;

struct Builder {
    positions: Vec<Vec3>,
    indices: Vec<u32>,
}

impl Builder {
    /// A (rows × cols) vertex patch from `f(r, c)`; returns its first vertex.
    fn patch(&mut self, rows: usize, cols: usize, f: impl Fn(usize, usize) -> Vec3) -> usize {
        let base = self.positions.len();
        for r in 0..rows {
            for c in 0..cols {
                self.positions.push(f(r, c));
            }
        }
        base
    }

    /// Two triangles per patch cell, counter-clockwise seen from the outside; `flip` for
    /// patches whose (row, col) axes run the other way round.
    fn quads(
        &mut self,
        base: usize,
        (rows, cols): (usize, usize),
        flip: bool,
        keep: impl Fn([u32; 3]) -> bool,
    ) {
        let at = |r: usize, c: usize| (base + r * cols + c) as u32;
        for r in 0..rows - 1 {
            for c in 0..cols - 1 {
                for t in [
                    [at(r, c), at(r, c + 1), at(r + 1, c + 1)],
                    [at(r, c), at(r + 1, c + 1), at(r + 1, c)],
                ] {
                    let t = if flip { [t[0], t[2], t[1]] } else { t };
                    if keep(t) {
                        self.indices.extend(t);
                    }
                }
            }
        }
    }
}

fn direction(psi_deg: f32, theta_deg: f32) -> Vec3 {
    let (psi, theta) = (psi_deg.to_radians(), theta_deg.to_radians());
    Vec3::new(psi.cos(), psi.sin() * theta.sin(), psi.sin() * theta.cos())
}

/// Builds the synthetic rig with grid spacing `step` mm (5 for tests: key points on nodes).
pub fn synthetic(step: f32) -> Synthetic {
    let mut b = Builder {
        positions: Vec::new(),
        indices: Vec::new(),
    };
    let (x0, x1, y0, y1) = (-70.0f32, 70.0f32, -100.0f32, 80.0f32);
    let cols = ((x1 - x0) / step).round() as usize + 1;
    let rows = ((y1 - y0) / step).round() as usize + 1;
    let grid_base = b.patch(rows, cols, |r, c| {
        let (x, y) = (x0 + c as f32 * step, y0 + r as f32 * step);
        Vec3::new(x, y, face_z(x, y))
    });
    // Round openings over the eyes: drop triangles whose centroid is within 13 mm.
    let centers = [eye_center(1.0), eye_center(-1.0)];
    let snapshot = b.positions.clone();
    b.quads(grid_base, (rows, cols), false, |t| {
        let m = t.iter().map(|&i| snapshot[i as usize]).sum::<Vec3>() / 3.0;
        centers
            .iter()
            .all(|c| (m.truncate() - c.truncate()).length() > 13.0)
    });
    let grid = grid_base..b.positions.len();

    // Lid strips on a sphere of radius LID_RADIUS about each eye centre; (psi, theta) patch.
    let mut lids = Vec::new();
    let mut lid_weight_ranges = Vec::new();
    for &c in &centers {
        let start = b.positions.len();
        for (t0, t1, weight) in [(15.0f32, 80.0f32, 1.0f32), (-80.0, -22.0, 0.0)] {
            let (np, nt) = (29, 14);
            let base = b.patch(nt, np, |r, k| {
                let psi = 20.0 + 140.0 * k as f32 / (np - 1) as f32;
                let theta = t0 + (t1 - t0) * r as f32 / (nt - 1) as f32;
                c + LID_RADIUS * direction(psi, theta)
            });
            b.quads(base, (nt, np), true, |_| true);
            lid_weight_ranges.push((base..b.positions.len(), weight, nt, np));
        }
        lids.push(start..b.positions.len());
    }
    let skin_vertices = 0..b.positions.len() as u32;
    let skin_triangles = 0..(b.indices.len() / 3) as u32;

    // Eyeballs: UV spheres about the centres (pole axis y).
    let mut groups = vec![Group {
        name: "skin".into(),
        vertices: skin_vertices,
        triangles: skin_triangles,
        albedo: None,
    }];
    let mut cornea = Vec::new();
    for (e, &c) in centers.iter().enumerate() {
        let (nlat, nlon) = (19, 36);
        let vstart = b.positions.len();
        let tstart = b.indices.len() / 3;
        let base = b.patch(nlat, nlon + 1, |r, k| {
            // Stop short of the poles so that no triangle is degenerate.
            let lat = (-84.0 + 168.0 * r as f32 / (nlat - 1) as f32).to_radians();
            let lon = (360.0 * k as f32 / nlon as f32).to_radians();
            c + EYE_RADIUS * Vec3::new(lat.cos() * lon.sin(), lat.sin(), lat.cos() * lon.cos())
        });
        b.quads(base, (nlat, nlon + 1), false, |_| true);
        cornea.push(
            (vstart..b.positions.len())
                .filter(|&v| {
                    let d = (b.positions[v] - c).normalize();
                    d.z >= CORNEA_DEG.to_radians().cos()
                })
                .collect::<Vec<_>>(),
        );
        groups.push(Group {
            name: ["eye_l", "eye_r"][e].into(),
            vertices: vstart as u32..b.positions.len() as u32,
            triangles: tstart as u32..(b.indices.len() / 3) as u32,
            albedo: None,
        });
    }

    let n = b.positions.len();
    let mut mask = vec![0.0f32; n];
    for v in grid.clone() {
        let p = b.positions[v];
        mask[v] = face_mask(p.x, p.y);
    }
    for r in &lids {
        for v in r.clone() {
            mask[v] = 0.5;
        }
    }
    let mut lid_weights = [vec![0.0f32; n], vec![0.0f32; n]];
    for (i, (range, weight, nt, np)) in lid_weight_ranges.into_iter().enumerate() {
        let eye = i / 2;
        for (j, v) in range.enumerate() {
            // The top row of the upper lid follows half way, like skin joining the brow.
            let top = j / np == nt - 1;
            lid_weights[eye][v] = if top { weight * 0.5 } else { weight };
        }
    }

    let key_points: [KeyPoint; KEY_POINTS] = std::array::from_fn(|k| {
        let [x, y] = KEY_XY[k];
        KeyPoint {
            name: KEY_NAMES[k].into(),
            position: Vec3::new(x, y, face_z(x, y)),
            limits: match k {
                0..=5 => Vec3::new(5.0, 10.0, 0.0),
                6 | 7 => Vec3::new(8.0, 10.0, 0.0),
                _ => Vec3::new(4.0, 12.0, 8.0),
            },
        }
    });
    let near_key = |x: f32, y: f32| {
        KEY_XY
            .iter()
            .chain(&NOSE_ANCHORS_XY)
            .any(|k| (k[0] - x).abs() < 3.0 && (k[1] - y).abs() < 3.0)
    };
    let mut controls = Vec::new();
    // Symmetric lattice: x = ±5, ±15, …, ±55; y = −95, −85, …, 75.
    for a in 0..6 {
        for side in [1.0f32, -1.0] {
            for j in -10..=7 {
                let (x, y) = (side * (5.0 + 10.0 * a as f32), 5.0 + 10.0 * j as f32);
                if (x / 62.0).powi(2) + ((y + 10.0) / 88.0).powi(2) < 1.0 && !near_key(x, y) {
                    controls.push(Vec3::new(x, y, face_z(x, y)));
                }
            }
        }
    }
    // Fixed anchors: the nose line between the eyes and the mouth (the nose does not take part
    // in expressions; these keep brows and mouth from pulling on each other through level 1),
    // and a ring around the whole grid.
    let mut anchors: Vec<Vec3> = NOSE_ANCHORS_XY
        .iter()
        .map(|&[x, y]| Vec3::new(x, y, face_z(x, y)))
        .collect();
    let mut ax = -75.0;
    while ax <= 75.0 {
        anchors.push(Vec3::new(ax, -105.0, 0.0));
        anchors.push(Vec3::new(ax, 85.0, 0.0));
        ax += 15.0;
    }
    let mut ay = -90.0;
    while ay <= 70.0 {
        anchors.push(Vec3::new(-75.0, ay, 0.0));
        anchors.push(Vec3::new(75.0, ay, 0.0));
        ay += 20.0;
    }

    let eye = |e: usize| EyeRig {
        group: ["eye_l", "eye_r"][e].into(),
        center: centers[e],
        radius: EYE_RADIUS,
        gaze: GazeLimits {
            up_deg: 25.0,
            down_deg: 35.0,
            horizontal_deg: 40.0,
        },
        lid_angles_deg: [-10.0, 0.0, 45.0],
        lid_weights: lid_weights[e].clone(),
    };
    let mut mesh = Mesh {
        colors: vec![[0.8, 0.6, 0.5]; n],
        gloss: vec![0.1; n],
        positions: b.positions,
        indices: b.indices,
        groups,
        normals: Vec::new(),
        creases: Vec::new(),
        uvs: Vec::new(),
        seams: Vec::new(),
    };
    mesh.recompute_normals();
    let rig = Rig {
        mesh,
        key_points,
        controls,
        anchors,
        mask,
        regions: Vec::new(),
        wrinkles: Vec::new(),
        eyes: [eye(0), eye(1)],
        head: HeadRig {
            pivot: Vec3::new(0.0, -110.0, 0.0),
            limits_deg: [20.0, 30.0, 15.0],
        },
        camera: CameraHint {
            target: Vec3::new(0.0, -10.0, 30.0),
            distance: 400.0,
            fov_y_deg: 30.0,
        },
    };
    Synthetic {
        rig,
        grid,
        cornea: [cornea[0].clone(), cornea[1].clone()],
        lids: [lids[0].clone(), lids[1].clone()],
    }
}

/// For each vertex, the vertex at its mirror image (x → −x), if any (positions compared at
/// 1 µm).
pub fn mirror_map(positions: &[Vec3]) -> Vec<Option<usize>> {
    let key = |p: Vec3| [p.x, p.y, p.z].map(|c| (c * 1000.0).round() as i64);
    let index: HashMap<[i64; 3], usize> = positions
        .iter()
        .enumerate()
        .map(|(i, &p)| (key(p), i))
        .collect();
    positions
        .iter()
        .map(|&p| index.get(&key(Vec3::new(-p.x, p.y, p.z))).copied())
        .collect()
}

/// True when some triangle of `triangles` (indices into `positions`) covers `p` in the frontal
/// view: its (x, y) projection contains p's and it lies in front of p (larger z) there.
pub fn covered_in_front(positions: &[Vec3], triangles: &[[u32; 3]], p: Vec3) -> bool {
    triangles.iter().any(|t| {
        let [a, b, c] = t.map(|i| positions[i as usize]);
        let d = (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y);
        if d.abs() < 1e-12 {
            return false;
        }
        let u = ((p.x - a.x) * (c.y - a.y) - (c.x - a.x) * (p.y - a.y)) / d;
        let v = ((b.x - a.x) * (p.y - a.y) - (p.x - a.x) * (b.y - a.y)) / d;
        if u < 0.0 || v < 0.0 || u + v > 1.0 {
            return false;
        }
        let z = a.z + u * (b.z - a.z) + v * (c.z - a.z);
        z > p.z
    })
}

/// Triangles of a group as index triples.
pub fn group_triangles(mesh: &Mesh, name: &str) -> Vec<[u32; 3]> {
    let g = mesh.group(name).expect("group");
    (g.triangles.start as usize..g.triangles.end as usize)
        .map(|t| [0, 1, 2].map(|k| mesh.indices[3 * t + k]))
        .collect()
}
