//! The two DFFD levels of SPEC §4 and their composition into one linear map, per region.
//!
//! A rig may partition the face into regions (say, the lower lip and jaw apart from the upper
//! face), each a complete two-level DFFD of eq 1 over its own subset of key points, controls and
//! anchors. A vertex's displacement is the blend of its regions' displacements by its per-region
//! weights (a partition of unity), so the lips can part along the lip line without pulling each
//! other, while weights that change smoothly elsewhere keep the surface whole. Without regions
//! the whole rig is one region of weight 1: exactly the paper's DFFD.

use super::sibson::{ControlLabel, ControlSet, SibsonError, SparseCoordinates};
use glam::{DVec2, DVec3, Vec3};

/// The rest geometry a [`TwoLevelDffd`] is built from; all positions in model units, projected
/// to the frontal (x, y) plane for the coordinates.
#[derive(Clone, Copy, Debug)]
pub struct DffdSetup<'a, const K: usize> {
    /// P¹: the K key points at rest (the paper's 10; the deformer does not depend on the count).
    pub key_points: &'a [Vec3; K],
    /// P² minus the key points.
    pub controls: &'a [Vec3],
    /// Fixed points (displacement 0) enclosing the face.
    pub anchors: &'a [Vec3],
    /// Mesh vertices at rest.
    pub vertices: &'a [Vec3],
    /// Per vertex 0…1; vertices with 0 are never touched (and need not lie inside the hull).
    pub mask: &'a [f32],
    /// The rig's partition; empty means one region holding everything with weight 1.
    pub regions: &'a [DffdRegion<'a>],
}

/// One region: which key points, controls and anchors form its two levels (indices into the
/// setup's lists), and how much of its displacement each vertex takes.
#[derive(Clone, Copy, Debug)]
pub struct DffdRegion<'a> {
    pub key_points: &'a [usize],
    pub controls: &'a [usize],
    pub anchors: &'a [usize],
    /// Per vertex 0…1; over all regions they sum to 1 wherever the mask is > 0.
    pub weights: &'a [f32],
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
    #[error("DFFD region {region}: {what} index {index} is out of range (there are {count})")]
    RegionIndex {
        region: usize,
        what: &'static str,
        index: usize,
        count: usize,
    },
    #[error("DFFD region {region}: weights have {got} entries for {expected} vertices")]
    RegionWeightsLength {
        region: usize,
        got: usize,
        expected: usize,
    },
    #[error("DFFD region {region}: weight of vertex {vertex} is {value}: expected 0…1")]
    BadRegionWeight {
        region: usize,
        vertex: usize,
        value: f32,
    },
    #[error("DFFD region {region}: {source}")]
    InRegion {
        region: usize,
        source: Box<DffdError>,
    },
}

/// Precomputed two-level DFFD of one rig with K key points: its regions and their composed, blended map.
pub struct TwoLevelDffd<const K: usize> {
    regions: Vec<RegionDffd<K>>,
    /// Vertices some region moves, ascending: the rows of `map`.
    moving: Vec<u32>,
    /// Composed map: per moving vertex, Σ over regions of mask × region weight × (weight of
    /// each key point's displacement).
    map: Vec<[f32; K]>,
}

/// The two levels of one region (SPEC §4) over its own control sets.
///
/// Column order of both levels' coordinates: the region's key points (in [`Self::key_points`]
/// order), then (level 2 only) its controls, then its anchors. Anchors never move, so their
/// columns drop out of the map.
pub struct RegionDffd<const K: usize> {
    keys: Vec<usize>,
    level1: SparseCoordinates,
    level2: SparseCoordinates,
    level2_set: ControlSet,
    control_count: usize,
    /// Vertices with mask × weight > 0, ascending: the rows of `level2`.
    moving: Vec<u32>,
    /// mask × region weight of each moving vertex.
    moving_weight: Vec<f64>,
}

fn frontal(p: Vec3) -> DVec2 {
    DVec2::new(f64::from(p.x), f64::from(p.y))
}

impl<const K: usize> TwoLevelDffd<K> {
    /// Builds every region's two levels and composes them. Errors if a control or a vertex
    /// with mask > 0 is outside its region's hull, if two controls coincide in the frontal
    /// projection, or if a region's indices or weights are malformed.
    pub fn new(setup: DffdSetup<'_, K>) -> Result<Self, DffdError> {
        let DffdSetup {
            key_points: _,
            controls,
            anchors,
            vertices,
            mask,
            regions,
        } = setup;
        if mask.len() != vertices.len() {
            return Err(DffdError::MaskLength {
                got: mask.len(),
                expected: vertices.len(),
            });
        }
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
        }
        let built: Vec<RegionDffd<K>> = if regions.is_empty() {
            let all_keys: Vec<usize> = (0..K).collect();
            let all_controls: Vec<usize> = (0..controls.len()).collect();
            let all_anchors: Vec<usize> = (0..anchors.len()).collect();
            let weights = vec![1.0; vertices.len()];
            let whole = DffdRegion {
                key_points: &all_keys,
                controls: &all_controls,
                anchors: &all_anchors,
                weights: &weights,
            };
            vec![RegionDffd::new(&setup, &whole)?]
        } else {
            (regions.iter().enumerate())
                .map(|(r, region)| {
                    check_region(r, region, &setup)?;
                    RegionDffd::new(&setup, region).map_err(|e| DffdError::InRegion {
                        region: r,
                        source: Box::new(e),
                    })
                })
                .collect::<Result<_, _>>()?
        };
        let (moving, map) = compose(&built, vertices.len());
        Ok(TwoLevelDffd {
            regions: built,
            moving,
            map,
        })
    }

    /// Adds the DFFD displacement for these key-point displacements to `positions` (rest
    /// positions in, deformed out). The per-frame path: one pass over the moving vertices.
    pub fn apply(&self, key_displacements: &[Vec3; K], positions: &mut [Vec3]) {
        for (&v, w) in self.moving.iter().zip(&self.map) {
            let mut d = Vec3::ZERO;
            for (k, &wk) in w.iter().enumerate() {
                d += wk * key_displacements[k];
            }
            positions[v as usize] += d;
        }
    }

    /// The regions, in the rig's order (one region holding everything when the rig has none).
    pub fn regions(&self) -> &[RegionDffd<K>] {
        &self.regions
    }

    /// Vertices that the DFFD moves (mask > 0 in some region), ascending.
    pub fn moving_vertices(&self) -> &[u32] {
        &self.moving
    }

    /// The composed map: row i = weights of the K key-point displacements for
    /// `moving_vertices()[i]`, mask and region weights included.
    pub fn composed(&self) -> &[[f32; K]] {
        &self.map
    }
}

fn check_region<const K: usize>(
    r: usize,
    region: &DffdRegion<'_>,
    setup: &DffdSetup<'_, K>,
) -> Result<(), DffdError> {
    let lists = [
        ("key point", region.key_points, K),
        ("control", region.controls, setup.controls.len()),
        ("anchor", region.anchors, setup.anchors.len()),
    ];
    for (what, list, count) in lists {
        if let Some(&index) = list.iter().find(|&&i| i >= count) {
            return Err(DffdError::RegionIndex {
                region: r,
                what,
                index,
                count,
            });
        }
    }
    if region.weights.len() != setup.vertices.len() {
        return Err(DffdError::RegionWeightsLength {
            region: r,
            got: region.weights.len(),
            expected: setup.vertices.len(),
        });
    }
    match region.weights.iter().position(|w| !(0.0..=1.0).contains(w)) {
        Some(vertex) => Err(DffdError::BadRegionWeight {
            region: r,
            vertex,
            value: region.weights[vertex],
        }),
        None => Ok(()),
    }
}

/// Sums the regions' composed rows per vertex (in f64, rounded once).
fn compose<const K: usize>(
    regions: &[RegionDffd<K>],
    vertex_count: usize,
) -> (Vec<u32>, Vec<[f32; K]>) {
    if let [only] = regions {
        let rows = only.compose();
        let map = rows.iter().map(|r| r.map(|a| a as f32)).collect();
        return (only.moving.clone(), map);
    }
    let mut acc: Vec<Option<[f64; K]>> = vec![None; vertex_count];
    for region in regions {
        for (&v, row) in region.moving.iter().zip(region.compose()) {
            let slot = acc[v as usize].get_or_insert([0.0; K]);
            for (a, r) in slot.iter_mut().zip(row) {
                *a += r;
            }
        }
    }
    let mut moving = Vec::new();
    let mut map = Vec::new();
    for (v, row) in acc.into_iter().enumerate() {
        if let Some(row) = row {
            moving.push(v as u32);
            map.push(row.map(|a| a as f32));
        }
    }
    (moving, map)
}

impl<const K: usize> RegionDffd<K> {
    fn new(setup: &DffdSetup<'_, K>, region: &DffdRegion<'_>) -> Result<Self, DffdError> {
        let keys = region
            .key_points
            .iter()
            .map(|&k| (frontal(setup.key_points[k]), ControlLabel::KeyPoint(k)));
        let anchor_list = region
            .anchors
            .iter()
            .map(|&i| (frontal(setup.anchors[i]), ControlLabel::Anchor(i)));
        let control_list = region
            .controls
            .iter()
            .map(|&i| (frontal(setup.controls[i]), ControlLabel::Control(i)));

        // Level 1: P¹ ∪ anchors → coordinates of each P² control that is not a key point.
        let level1_points: Vec<_> = keys.clone().chain(anchor_list.clone()).collect();
        let level1_set = ControlSet::new(&level1_points)
            .map_err(|source| DffdError::ControlSet { level: 1, source })?;
        let control_xy: Vec<DVec2> = control_list.clone().map(|(p, _)| p).collect();
        let level1 = level1_set.coordinates(&control_xy).map_err(|(i, _)| {
            let c = region.controls[i];
            DffdError::ControlOutsideHull {
                label: ControlLabel::Control(c),
                x: setup.controls[c].x,
                y: setup.controls[c].y,
            }
        })?;

        // Level 2: P² ∪ anchors → coordinates of each vertex this region moves.
        let level2_points: Vec<_> = keys.chain(control_list).chain(anchor_list).collect();
        let level2_set = ControlSet::new(&level2_points)
            .map_err(|source| DffdError::ControlSet { level: 2, source })?;
        let mut moving = Vec::new();
        let mut moving_weight = Vec::new();
        for (v, (&m, &w)) in setup.mask.iter().zip(region.weights).enumerate() {
            if m > 0.0 && w > 0.0 {
                moving.push(v as u32);
                moving_weight.push(f64::from(m) * f64::from(w));
            }
        }
        let moving_xy: Vec<DVec2> = moving
            .iter()
            .map(|&v| frontal(setup.vertices[v as usize]))
            .collect();
        let level2 = level2_set.coordinates(&moving_xy).map_err(|(i, _)| {
            let v = moving[i] as usize;
            DffdError::VertexOutsideHull {
                vertex: v,
                x: setup.vertices[v].x,
                y: setup.vertices[v].y,
                mask: setup.mask[v],
            }
        })?;
        Ok(RegionDffd {
            keys: region.key_points.to_vec(),
            level1,
            level2,
            level2_set,
            control_count: region.controls.len(),
            moving,
            moving_weight,
        })
    }

    /// The region's key points (indices 0..K), in column order.
    pub fn key_points(&self) -> &[usize] {
        &self.keys
    }

    /// Level 1 as a matrix: row j of P² (key point or control) → weights on the K key points.
    fn p2_rows(&self) -> Vec<[f64; K]> {
        let n = self.keys.len();
        let mut rows = Vec::with_capacity(n + self.control_count);
        for &k in &self.keys {
            let mut r = [0.0; K];
            r[k] = 1.0; // P² contains the key points: they move exactly as the genes say.
            rows.push(r);
        }
        for c in 0..self.control_count {
            let mut r = [0.0; K];
            for &(j, w) in self.level1.row(c) {
                if (j as usize) < n {
                    r[self.keys[j as usize]] += w;
                }
            }
            rows.push(r);
        }
        rows
    }

    /// Level 2 after level 1: vertex row = mask × weight × Σⱼ x²ⱼ · (level-1 row of P² point j).
    fn compose(&self) -> Vec<[f64; K]> {
        let p2 = self.p2_rows();
        (0..self.moving.len())
            .map(|i| {
                let mut acc = [0.0f64; K];
                for &(j, w) in self.level2.row(i) {
                    if let Some(row) = p2.get(j as usize) {
                        for (a, r) in acc.iter_mut().zip(row) {
                            *a += w * r;
                        }
                    }
                }
                let m = self.moving_weight[i];
                acc.map(|a| a * m)
            })
            .collect()
    }

    /// Level 1 on its own: displacements of the region's P² (its key points first, in
    /// [`Self::key_points`] order, then its controls).
    pub fn p2_displacements(&self, key_displacements: &[Vec3; K]) -> Vec<Vec3> {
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
    /// returns them): `(vertex, displacement)` for every vertex of the region, mask and region
    /// weight applied. Slower than [`TwoLevelDffd::apply`] but literally the paper's second
    /// level; tests check that both agree.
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
                (self.moving[i], (d * self.moving_weight[i]).as_vec3())
            })
            .collect()
    }

    /// The region's two-level displacement field at any frontal point inside its level-2
    /// hull, mask and weight 1: for checking key points and controls against the genes.
    pub fn displacement_at(
        &self,
        point: Vec3,
        key_displacements: &[Vec3; K],
    ) -> Result<Vec3, SibsonError> {
        let p2 = self.p2_displacements(key_displacements);
        let w = self.level2_set.coordinates_of(frontal(point))?;
        Ok(w.iter()
            .filter_map(|&(j, x)| p2.get(j).map(|d| x * d.as_dvec3()))
            .sum::<DVec3>()
            .as_vec3())
    }

    /// Vertices this region moves (mask × weight > 0), ascending.
    pub fn moving_vertices(&self) -> &[u32] {
        &self.moving
    }

    /// Level-1 coordinates: row c = the region's control c among its key points ∪ anchors.
    pub fn level1(&self) -> &SparseCoordinates {
        &self.level1
    }

    /// Level-2 coordinates: row i = `moving_vertices()[i]` among the region's P² ∪ anchors.
    pub fn level2(&self) -> &SparseCoordinates {
        &self.level2
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The paper's key point count.
    const KEY_POINTS: usize = 10;

    /// Ten key points in a ring, two controls, a square of anchors and a grid of vertices.
    /// Key points, controls, anchors, vertices, mask.
    type Scene = (
        [Vec3; KEY_POINTS],
        Vec<Vec3>,
        Vec<Vec3>,
        Vec<Vec3>,
        Vec<f32>,
    );

    fn scene() -> Scene {
        let keys = std::array::from_fn(|k| {
            let a = k as f32 / KEY_POINTS as f32 * std::f32::consts::TAU;
            Vec3::new(30.0 * a.cos(), 30.0 * a.sin(), 0.0)
        });
        let controls = vec![Vec3::new(5.0, 3.0, 0.0), Vec3::new(-12.0, 8.0, 0.0)];
        let anchors = [(-60.0, -60.0), (60.0, -60.0), (60.0, 60.0), (-60.0, 60.0)]
            .map(|(x, y)| Vec3::new(x, y, 0.0))
            .to_vec();
        let vertices: Vec<Vec3> = (0..100)
            .map(|i| {
                Vec3::new(
                    (i % 10) as f32 * 9.0 - 41.0,
                    (i / 10) as f32 * 9.0 - 40.0,
                    1.0,
                )
            })
            .collect();
        let mask = (0..100)
            .map(|i| if i % 7 == 0 { 0.0 } else { 1.0 })
            .collect();
        (keys, controls, anchors, vertices, mask)
    }

    fn build(regions: &[DffdRegion<'_>]) -> TwoLevelDffd<KEY_POINTS> {
        let (keys, controls, anchors, vertices, mask) = scene();
        TwoLevelDffd::new(DffdSetup {
            key_points: &keys,
            controls: &controls,
            anchors: &anchors,
            vertices: &vertices,
            mask: &mask,
            regions,
        })
        .unwrap()
    }

    #[test]
    fn no_regions_is_one_region_holding_everything() {
        let keys: Vec<usize> = (0..KEY_POINTS).collect();
        let ones = vec![1.0; 100];
        let whole = DffdRegion {
            key_points: &keys,
            controls: &[0, 1],
            anchors: &[0, 1, 2, 3],
            weights: &ones,
        };
        let (a, b) = (build(&[]), build(&[whole]));
        assert_eq!(a.moving_vertices(), b.moving_vertices());
        assert_eq!(a.composed(), b.composed());
        // Two identical halves blend back to the same map.
        let halves = vec![0.5; 100];
        let half = DffdRegion {
            weights: &halves,
            ..whole
        };
        let c = build(&[half, half]);
        for (x, y) in a.composed().iter().zip(c.composed()) {
            for k in 0..KEY_POINTS {
                assert!((x[k] - y[k]).abs() < 1e-6);
            }
        }
    }

    #[test]
    fn a_key_point_outside_a_region_never_moves_its_vertices() {
        let keys: Vec<usize> = (0..KEY_POINTS).filter(|&k| k != 3).collect();
        let ones = vec![1.0; 100];
        let without = DffdRegion {
            key_points: &keys,
            controls: &[0, 1],
            anchors: &[0, 1, 2, 3],
            weights: &ones,
        };
        let dffd = build(&[without]);
        assert!(dffd.composed().iter().all(|row| row[3] == 0.0));
        assert!(dffd.composed().iter().any(|row| row[2] > 0.0));
    }

    #[test]
    fn malformed_regions_are_errors() {
        let (keys, controls, anchors, vertices, mask) = scene();
        let ones = vec![1.0; 100];
        let bad = DffdRegion {
            key_points: &[0, 11],
            controls: &[],
            anchors: &[0, 1, 2, 3],
            weights: &ones,
        };
        let e = TwoLevelDffd::new(DffdSetup {
            key_points: &keys,
            controls: &controls,
            anchors: &anchors,
            vertices: &vertices,
            mask: &mask,
            regions: &[bad],
        })
        .err()
        .unwrap();
        assert!(matches!(e, DffdError::RegionIndex { index: 11, .. }), "{e}");
    }
}
