//! The two DFFD levels of SPEC §4 and their composition into one linear map.

use super::sibson::{ControlLabel, ControlSet, SibsonError, SparseCoordinates};
use crate::genome::KEY_POINTS;
use glam::{DVec2, DVec3, Vec3};

/// The rest geometry a [`TwoLevelDffd`] is built from; all positions in model units, projected
/// to the frontal (x, y) plane for the coordinates.
#[derive(Clone, Copy, Debug)]
pub struct DffdSetup<'a> {
    /// P¹: key points 1–10 at rest.
    pub key_points: &'a [Vec3; KEY_POINTS],
    /// P² minus the key points.
    pub controls: &'a [Vec3],
    /// Fixed points (displacement 0) enclosing the face.
    pub anchors: &'a [Vec3],
    /// Mesh vertices at rest.
    pub vertices: &'a [Vec3],
    /// Per vertex 0…1; vertices with 0 are never touched (and need not lie inside the hull).
    pub mask: &'a [f32],
}

/// A rig whose control geometry cannot carry a DFFD; every variant names the offending point.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum DffdError {
    #[error("DFFD level {level} control set (key points, controls, anchors): {source}")]
    ControlSet { level: u8, source: SibsonError },
    #[error(
        "DFFD level 1: {label} at ({x}, {y}) lies outside the hull of key points ∪ anchors; \
         add anchors around it"
    )]
    ControlOutsideHull { label: ControlLabel, x: f32, y: f32 },
    #[error(
        "DFFD level 2: vertex {vertex} at ({x}, {y}) with mask {mask} lies outside the hull of \
         P² ∪ anchors; add anchors around it or set its mask to 0"
    )]
    VertexOutsideHull {
        vertex: usize,
        x: f32,
        y: f32,
        mask: f32,
    },
    #[error("DFFD: vertex {vertex} is not finite: {position}")]
    BadVertex { vertex: usize, position: Vec3 },
    #[error("DFFD: mask has {got} entries for {expected} vertices")]
    MaskLength { got: usize, expected: usize },
    #[error("DFFD: mask of vertex {vertex} is {value}: expected a number in 0…1")]
    BadMask { vertex: usize, value: f32 },
}

/// Precomputed two-level DFFD of one rig.
///
/// Column order of both levels' coordinates: key points `0..10`, then (level 2 only) controls
/// `10..10 + C`, then anchors. Anchors never move, so their columns drop out of the map.
pub struct TwoLevelDffd {
    level1: SparseCoordinates,
    level2: SparseCoordinates,
    level2_set: ControlSet,
    control_count: usize,
    /// Indices of vertices with mask > 0, ascending: the rows of `level2` and `map`.
    moving: Vec<u32>,
    moving_mask: Vec<f32>,
    /// Composed map: per moving vertex, mask × (weight of each key point's displacement).
    map: Vec<[f32; KEY_POINTS]>,
}

fn frontal(p: Vec3) -> DVec2 {
    DVec2::new(f64::from(p.x), f64::from(p.y))
}

impl TwoLevelDffd {
    /// Builds both levels and composes them. Errors if a control or a vertex with mask > 0 is
    /// outside its level's hull, or if two controls coincide in the frontal projection.
    pub fn new(setup: DffdSetup<'_>) -> Result<Self, DffdError> {
        let DffdSetup {
            key_points,
            controls,
            anchors,
            vertices,
            mask,
        } = setup;
        if mask.len() != vertices.len() {
            return Err(DffdError::MaskLength {
                got: mask.len(),
                expected: vertices.len(),
            });
        }
        let keys = key_points
            .iter()
            .enumerate()
            .map(|(i, &p)| (frontal(p), ControlLabel::KeyPoint(i)));
        let anchor_list = anchors
            .iter()
            .enumerate()
            .map(|(i, &p)| (frontal(p), ControlLabel::Anchor(i)));
        let control_list = controls
            .iter()
            .enumerate()
            .map(|(i, &p)| (frontal(p), ControlLabel::Control(i)));

        // Level 1: P¹ ∪ anchors → coordinates of each P² control that is not a key point.
        let level1_points: Vec<_> = keys.clone().chain(anchor_list.clone()).collect();
        let level1_set = ControlSet::new(&level1_points)
            .map_err(|source| DffdError::ControlSet { level: 1, source })?;
        let control_xy: Vec<DVec2> = controls.iter().map(|&p| frontal(p)).collect();
        let level1 = level1_set.coordinates(&control_xy).map_err(|(i, _)| {
            DffdError::ControlOutsideHull {
                label: ControlLabel::Control(i),
                x: controls[i].x,
                y: controls[i].y,
            }
        })?;

        // Level 2: P² ∪ anchors → coordinates of each vertex with mask > 0.
        let level2_points: Vec<_> = keys.chain(control_list).chain(anchor_list).collect();
        let level2_set = ControlSet::new(&level2_points)
            .map_err(|source| DffdError::ControlSet { level: 2, source })?;
        let mut moving = Vec::new();
        let mut moving_mask = Vec::new();
        for (v, (&p, &m)) in vertices.iter().zip(mask).enumerate() {
            if !(0.0..=1.0).contains(&m) {
                return Err(DffdError::BadMask {
                    vertex: v,
                    value: m,
                });
            }
            if !p.is_finite() {
                return Err(DffdError::BadVertex {
                    vertex: v,
                    position: p,
                });
            }
            if m > 0.0 {
                moving.push(v as u32);
                moving_mask.push(m);
            }
        }
        let moving_xy: Vec<DVec2> = moving
            .iter()
            .map(|&v| frontal(vertices[v as usize]))
            .collect();
        let level2 = level2_set.coordinates(&moving_xy).map_err(|(i, _)| {
            let v = moving[i] as usize;
            DffdError::VertexOutsideHull {
                vertex: v,
                x: vertices[v].x,
                y: vertices[v].y,
                mask: mask[v],
            }
        })?;

        let mut dffd = TwoLevelDffd {
            level1,
            level2,
            level2_set,
            control_count: controls.len(),
            moving,
            moving_mask,
            map: Vec::new(),
        };
        dffd.map = dffd.compose();
        Ok(dffd)
    }

    /// Level 1 as a matrix: row j of P² (key point or control) → weights on the key points.
    fn p2_rows(&self) -> Vec<[f64; KEY_POINTS]> {
        let mut rows = Vec::with_capacity(KEY_POINTS + self.control_count);
        for k in 0..KEY_POINTS {
            let mut r = [0.0; KEY_POINTS];
            r[k] = 1.0; // P² contains the key points: they move exactly as the genes say.
            rows.push(r);
        }
        for c in 0..self.control_count {
            let mut r = [0.0; KEY_POINTS];
            for &(j, w) in self.level1.row(c) {
                if (j as usize) < KEY_POINTS {
                    r[j as usize] += w;
                }
            }
            rows.push(r);
        }
        rows
    }

    /// Level 2 after level 1: vertex row = mask × Σⱼ x²ⱼ · (level-1 row of P² point j).
    fn compose(&self) -> Vec<[f32; KEY_POINTS]> {
        let p2 = self.p2_rows();
        (0..self.moving.len())
            .map(|i| {
                let mut acc = [0.0f64; KEY_POINTS];
                for &(j, w) in self.level2.row(i) {
                    if let Some(row) = p2.get(j as usize) {
                        for (a, r) in acc.iter_mut().zip(row) {
                            *a += w * r;
                        }
                    }
                }
                let m = f64::from(self.moving_mask[i]);
                acc.map(|a| (a * m) as f32)
            })
            .collect()
    }

    /// Adds the DFFD displacement for these key-point displacements to `positions` (rest
    /// positions in, deformed out). The per-frame path: one pass over the moving vertices.
    pub fn apply(&self, key_displacements: &[Vec3; KEY_POINTS], positions: &mut [Vec3]) {
        for (&v, w) in self.moving.iter().zip(&self.map) {
            let mut d = Vec3::ZERO;
            for (k, &wk) in w.iter().enumerate() {
                d += wk * key_displacements[k];
            }
            positions[v as usize] += d;
        }
    }

    /// Level 1 on its own: displacements of all of P² (key points first, then controls).
    pub fn p2_displacements(&self, key_displacements: &[Vec3; KEY_POINTS]) -> Vec<Vec3> {
        let keys = key_displacements.map(|d| d.as_dvec3());
        self.p2_rows()
            .iter()
            .map(|r| {
                r.iter()
                    .zip(&keys)
                    .map(|(&w, &d)| w * d)
                    .sum::<DVec3>()
                    .as_vec3()
            })
            .collect()
    }

    /// Level 2 on its own, from explicit P² displacements (as [`Self::p2_displacements`]
    /// returns them): `(vertex, displacement)` for every moving vertex, mask applied. Slower than
    /// [`Self::apply`] but literally the paper's second level; tests check that both agree.
    pub fn level2_displacements(&self, p2_displacements: &[Vec3]) -> Vec<(u32, Vec3)> {
        (0..self.moving.len())
            .map(|i| {
                let d: DVec3 = self
                    .level2
                    .row(i)
                    .iter()
                    .filter_map(|&(j, w)| {
                        p2_displacements.get(j as usize).map(|d| w * d.as_dvec3())
                    })
                    .sum();
                (
                    self.moving[i],
                    (d * f64::from(self.moving_mask[i])).as_vec3(),
                )
            })
            .collect()
    }

    /// The two-level displacement field at any frontal point inside the level-2 hull, mask 1:
    /// for checking key points and controls against the genes.
    pub fn displacement_at(
        &self,
        point: Vec3,
        key_displacements: &[Vec3; KEY_POINTS],
    ) -> Result<Vec3, SibsonError> {
        let p2 = self.p2_displacements(key_displacements);
        let w = self.level2_set.coordinates_of(frontal(point))?;
        Ok(w.iter()
            .filter_map(|&(j, x)| p2.get(j).map(|d| x * d.as_dvec3()))
            .sum::<DVec3>()
            .as_vec3())
    }

    /// Vertices that the DFFD moves (mask > 0), ascending.
    pub fn moving_vertices(&self) -> &[u32] {
        &self.moving
    }

    /// Level-1 coordinates: row c = `controls[c]` among key points (columns 0..10) ∪ anchors.
    pub fn level1(&self) -> &SparseCoordinates {
        &self.level1
    }

    /// Level-2 coordinates: row i = `moving_vertices()[i]` among P² ∪ anchors.
    pub fn level2(&self) -> &SparseCoordinates {
        &self.level2
    }

    /// The composed map: row i = weights of the 10 key-point displacements for
    /// `moving_vertices()[i]`, mask included.
    pub fn composed(&self) -> &[[f32; KEY_POINTS]] {
        &self.map
    }
}
