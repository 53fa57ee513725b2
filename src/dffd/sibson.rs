//! Sibson (natural-neighbour) coordinates of points among a set of 2D control points
//! (SPEC §4, eq 1), computed with `spade` and stored sparse.
//!
//! The Sibson coordinate xⱼ(p) is the share of the Voronoi cell that a new site at p would take
//! from control j. They sum to 1, are non-negative, reproduce linear functions
//! (Σ xⱼ pⱼ = p), equal δ at the controls, and are non-zero only for the natural neighbours of
//! p — the properties that make DFFD local and exact at the key points.

use glam::DVec2;
use spade::handles::FixedVertexHandle;
use spade::{DelaunayTriangulation, HasPosition, Point2, Triangulation};
use std::fmt;

/// What a control point is, for error messages and for deciding which columns carry motion.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ControlLabel {
    /// Key point `n` (0-based index; printed 1-based as in the paper).
    KeyPoint(usize),
    /// `rig.controls[i]`: a level-2 control point that is not a key point.
    Control(usize),
    /// `rig.anchors[i]`: a fixed anchor (displacement 0).
    Anchor(usize),
    /// Point `i` of a plain point list (tests, tools).
    Point(usize),
}

impl fmt::Display for ControlLabel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ControlLabel::KeyPoint(i) => write!(f, "key point {}", i + 1),
            ControlLabel::Control(i) => write!(f, "controls[{i}]"),
            ControlLabel::Anchor(i) => write!(f, "anchors[{i}]"),
            ControlLabel::Point(i) => write!(f, "point {i}"),
        }
    }
}

/// Why a control set or a query could not give coordinates.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SibsonError {
    #[error("{label} has a non-finite or out-of-range frontal position ({x}, {y})")]
    BadControl { label: ControlLabel, x: f64, y: f64 },
    #[error(
        "{label} and {other} share the frontal position ({x}, {y}); control points must be \
         distinct in the (x, y) projection"
    )]
    DuplicateControl {
        label: ControlLabel,
        other: ControlLabel,
        x: f64,
        y: f64,
    },
    #[error("the control points are fewer than 3 or all on one line; they enclose no area")]
    Degenerate,
    #[error("query point ({x}, {y}) is not finite")]
    BadQuery { x: f64, y: f64 },
    #[error("query point ({x}, {y}) lies outside the convex hull of the control points")]
    OutsideHull { x: f64, y: f64 },
}

#[derive(Clone, Copy, Debug)]
struct Site {
    position: Point2<f64>,
}

impl HasPosition for Site {
    type Scalar = f64;
    fn position(&self) -> Point2<f64> {
        self.position
    }
}

/// A Delaunay triangulation of labelled control points in the frontal projection.
pub struct ControlSet {
    triangulation: DelaunayTriangulation<Site>,
    /// Triangulation vertex index → position in the caller's control list.
    index_of_vertex: Vec<usize>,
    labels: Vec<ControlLabel>,
}

impl ControlSet {
    /// Triangulates `points` (frontal x, y). Duplicate positions are an error, not a silent merge,
    /// because a merged control would lose its own displacement.
    pub fn new(points: &[(DVec2, ControlLabel)]) -> Result<Self, SibsonError> {
        let mut triangulation = DelaunayTriangulation::<Site>::new();
        let mut index_of_vertex: Vec<usize> = Vec::with_capacity(points.len());
        for (i, &(p, label)) in points.iter().enumerate() {
            let bad = SibsonError::BadControl {
                label,
                x: p.x,
                y: p.y,
            };
            if !p.is_finite() {
                return Err(bad);
            }
            let site = Site {
                position: Point2::new(p.x, p.y),
            };
            let handle = triangulation.insert(site).map_err(|_| bad)?;
            if handle.index() < index_of_vertex.len() {
                // spade replaced an existing vertex at the same position.
                return Err(SibsonError::DuplicateControl {
                    label,
                    other: points[index_of_vertex[handle.index()]].1,
                    x: p.x,
                    y: p.y,
                });
            }
            index_of_vertex.push(i);
        }
        if triangulation.num_inner_faces() == 0 {
            return Err(SibsonError::Degenerate);
        }
        Ok(ControlSet {
            triangulation,
            index_of_vertex,
            labels: points.iter().map(|&(_, l)| l).collect(),
        })
    }

    /// Number of control points.
    pub fn len(&self) -> usize {
        self.labels.len()
    }

    /// Always false: a valid control set encloses an area.
    pub fn is_empty(&self) -> bool {
        self.labels.is_empty()
    }

    /// Label of control `i`.
    pub fn label(&self, i: usize) -> ControlLabel {
        self.labels[i]
    }

    /// Sibson coordinates of every query point, in order. Fails on the first point outside the
    /// hull (or not finite); the error names the point's index in `queries`.
    pub fn coordinates(
        &self,
        queries: &[DVec2],
    ) -> Result<SparseCoordinates, (usize, SibsonError)> {
        let nn = self.triangulation.natural_neighbor();
        let mut buffer: Vec<(FixedVertexHandle, f64)> = Vec::new();
        let mut out = SparseCoordinates::default();
        for (q, &p) in queries.iter().enumerate() {
            if !p.is_finite() {
                return Err((q, SibsonError::BadQuery { x: p.x, y: p.y }));
            }
            nn.get_weights(Point2::new(p.x, p.y), &mut buffer);
            if buffer.is_empty() {
                return Err((q, SibsonError::OutsideHull { x: p.x, y: p.y }));
            }
            let mut row: Vec<(u32, f64)> = buffer
                .iter()
                .filter(|&&(_, w)| w != 0.0)
                .map(|&(h, w)| (self.index_of_vertex[h.index()] as u32, w))
                .collect();
            row.sort_unstable_by_key(|&(j, _)| j);
            out.push_row(&row);
        }
        Ok(out)
    }

    /// Sibson coordinates of one point: `(control index, weight)` sorted by index.
    pub fn coordinates_of(&self, p: DVec2) -> Result<Vec<(usize, f64)>, SibsonError> {
        let rows = self.coordinates(&[p]).map_err(|(_, e)| e)?;
        Ok(rows.row(0).iter().map(|&(j, w)| (j as usize, w)).collect())
    }
}

/// Sparse rows of coordinates (compressed sparse rows): row i lists `(control index, weight)`.
#[derive(Clone, Debug, PartialEq)]
pub struct SparseCoordinates {
    offsets: Vec<u32>,
    entries: Vec<(u32, f64)>,
}

impl Default for SparseCoordinates {
    fn default() -> Self {
        SparseCoordinates {
            offsets: vec![0],
            entries: Vec::new(),
        }
    }
}

impl SparseCoordinates {
    fn push_row(&mut self, row: &[(u32, f64)]) {
        self.entries.extend_from_slice(row);
        self.offsets.push(self.entries.len() as u32);
    }

    /// Number of rows (query points).
    pub fn rows(&self) -> usize {
        self.offsets.len() - 1
    }

    /// Row `i`: `(control index, weight)` pairs sorted by control index, zero weights left out.
    pub fn row(&self, i: usize) -> &[(u32, f64)] {
        &self.entries[self.offsets[i] as usize..self.offsets[i + 1] as usize]
    }

    /// Total number of stored weights.
    pub fn nonzeros(&self) -> usize {
        self.entries.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn labelled(points: &[DVec2]) -> Vec<(DVec2, ControlLabel)> {
        points
            .iter()
            .enumerate()
            .map(|(i, &p)| (p, ControlLabel::Point(i)))
            .collect()
    }

    fn set(points: &[DVec2]) -> ControlSet {
        ControlSet::new(&labelled(points)).unwrap()
    }

    fn weight(row: &[(usize, f64)], j: usize) -> f64 {
        row.iter().find(|&&(k, _)| k == j).map_or(0.0, |&(_, w)| w)
    }

    /// Worked by hand: square (0,0),(2,0),(0,2),(2,2), query (½,½). The query's new Voronoi cell
    /// is the quadrilateral (1,−½),(1½,1),(1,1½),(−½,1) of area 2; it takes 9/8 from (0,0)'s
    /// quadrant, 3/8 from each side corner and 1/8 from (2,2).
    #[test]
    fn hand_computed_square() {
        let s = set(&[
            DVec2::new(0.0, 0.0),
            DVec2::new(2.0, 0.0),
            DVec2::new(0.0, 2.0),
            DVec2::new(2.0, 2.0),
        ]);
        let w = s.coordinates_of(DVec2::new(0.5, 0.5)).unwrap();
        for (j, expected) in [
            (0, 9.0 / 16.0),
            (1, 3.0 / 16.0),
            (2, 3.0 / 16.0),
            (3, 1.0 / 16.0),
        ] {
            assert!((weight(&w, j) - expected).abs() < 1e-12, "{w:?}");
        }
    }

    /// Square ±1 plus its centre, query (½, 0): only the centre and the two right corners are
    /// natural neighbours (the other circumcircles, centred (0,±1) and (−1,0) with radius 1,
    /// miss the query), so the left corners get exactly nothing: weights ½, ¼, ¼.
    #[test]
    fn hand_computed_locality() {
        let s = set(&[
            DVec2::new(-1.0, -1.0),
            DVec2::new(1.0, -1.0),
            DVec2::new(-1.0, 1.0),
            DVec2::new(1.0, 1.0),
            DVec2::new(0.0, 0.0),
        ]);
        let w = s.coordinates_of(DVec2::new(0.5, 0.0)).unwrap();
        assert_eq!(w.len(), 3, "{w:?}");
        assert!((weight(&w, 4) - 0.5).abs() < 1e-12);
        assert!((weight(&w, 1) - 0.25).abs() < 1e-12);
        assert!((weight(&w, 3) - 0.25).abs() < 1e-12);
    }

    #[test]
    fn outside_hull_duplicates_and_degenerate_sets_are_errors() {
        let s = set(&[DVec2::ZERO, DVec2::X, DVec2::Y]);
        assert_eq!(
            s.coordinates_of(DVec2::new(1.0, 1.0)),
            Err(SibsonError::OutsideHull { x: 1.0, y: 1.0 })
        );
        assert!(matches!(
            s.coordinates_of(DVec2::new(f64::NAN, 0.0)),
            Err(SibsonError::BadQuery { .. })
        ));
        let dup = ControlSet::new(&labelled(&[DVec2::ZERO, DVec2::X, DVec2::Y, DVec2::X]));
        assert!(matches!(
            dup,
            Err(SibsonError::DuplicateControl {
                label: ControlLabel::Point(3),
                other: ControlLabel::Point(1),
                ..
            })
        ));
        let line = ControlSet::new(&labelled(&[DVec2::ZERO, DVec2::X, DVec2::X * 2.0]));
        assert!(matches!(line, Err(SibsonError::Degenerate)));
    }

    /// Random control sets with query points drawn strictly inside their hull (convex
    /// combinations of three controls pulled 10 % toward the centroid, so rounding cannot put
    /// them on or past a hull edge) and exactly at controls.
    fn arb_case() -> impl Strategy<Value = (Vec<DVec2>, Vec<DVec2>)> {
        let points = prop::collection::vec((0.0..100.0f64, 0.0..100.0f64), 4..40);
        let picks = prop::collection::vec(
            (
                any::<prop::sample::Index>(),
                any::<prop::sample::Index>(),
                any::<prop::sample::Index>(),
                0.0..1.0f64,
                0.0..1.0f64,
            ),
            1..20,
        );
        (points, picks).prop_map(|(pts, picks)| {
            let pts: Vec<DVec2> = pts.into_iter().map(|(x, y)| DVec2::new(x, y)).collect();
            let centroid = pts.iter().sum::<DVec2>() / pts.len() as f64;
            let queries = picks
                .into_iter()
                .map(|(a, b, c, u, v)| {
                    let (u, v) = if u + v > 1.0 {
                        (1.0 - u, 1.0 - v)
                    } else {
                        (u, v)
                    };
                    let (a, b, c) = (
                        pts[a.index(pts.len())],
                        pts[b.index(pts.len())],
                        pts[c.index(pts.len())],
                    );
                    (a + (b - a) * u + (c - a) * v) * 0.9 + centroid * 0.1
                })
                .collect();
            (pts, queries)
        })
    }

    proptest! {
        #[test]
        fn coordinates_are_a_local_linear_partition_of_unity((pts, queries) in arb_case()) {
            let Ok(s) = ControlSet::new(&labelled(&pts)) else {
                // Random sets may repeat a point or fall on a line; those are rejected above.
                return Ok(());
            };
            for &q in &queries {
                let w = s.coordinates_of(q).unwrap();
                let sum: f64 = w.iter().map(|&(_, x)| x).sum();
                prop_assert!((sum - 1.0).abs() < 1e-9, "sum {sum}");
                prop_assert!(w.iter().all(|&(_, x)| x >= -1e-12), "negative weight {w:?}");
                let p: DVec2 = w.iter().map(|&(j, x)| pts[j] * x).sum();
                prop_assert!((p - q).length() < 1e-7, "linear precision: {p} vs {q}");
                // Natural neighbours, found independently: the Delaunay neighbours of q once q
                // itself is inserted.
                let mut with_q = pts.clone();
                with_q.push(q);
                let Ok(t) = ControlSet::new(&labelled(&with_q)) else { continue };
                let qv = t.triangulation.vertices().find(|v| t.index_of_vertex[v.fix().index()] == pts.len()).unwrap();
                let neighbours: Vec<usize> = qv.out_edges().map(|e| t.index_of_vertex[e.to().fix().index()]).collect();
                for &(j, x) in &w {
                    prop_assert!(neighbours.contains(&j) || x < 1e-9, "control {j} (weight {x}) is no natural neighbour of {q}");
                }
            }
            for (j, &p) in pts.iter().enumerate() {
                let w = s.coordinates_of(p).unwrap();
                prop_assert_eq!(w, vec![(j, 1.0)]);
            }
        }
    }
}
