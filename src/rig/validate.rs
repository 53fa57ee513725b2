//! Checks a parsed rig file against its mesh and builds the plain [`Rig`] (SPEC §4–5).
//!
//! Every check adds a [`Problem`] instead of stopping, so one load reports everything wrong.

use super::error::{Problem, RigError};
use super::file::{PointRef, RigFile, FORMAT, KEY_POINT_NAMES};
use super::obj::mesh_problems;
use super::{CameraHint, EyeRig, GazeLimits, HeadRig, KeyPoint, Region, Rig};
use crate::mesh::Mesh;
use glam::{Vec2, Vec3};

/// Validates `file` (named `rig_name`) against `mesh` (from `obj_name`, where `lines` places
/// its vertices and faces) and builds the rig.
pub fn build_rig(
    file: &RigFile,
    mut mesh: Mesh,
    rig_name: &str,
    obj_name: &str,
    lines: Option<&super::obj::ObjLines>,
) -> Result<Rig, RigError> {
    let mut c = Checker {
        rig: rig_name,
        problems: mesh_problems(&mesh, obj_name, lines),
    };
    let n = mesh.positions.len();
    if file.format != FORMAT {
        c.bad(
            "format",
            format!("{:?}", file.format),
            format!("{FORMAT:?}"),
        );
    }
    for (i, name) in file.mesh.groups.iter().enumerate() {
        if mesh.group(name).is_none() {
            c.bad(
                format!("mesh.groups[{i}]"),
                format!("{name:?}"),
                format!("a group (`o`/`g`) of {obj_name}; it has {}", names(&mesh)),
            );
        }
    }
    let key_points = c.key_points(file, &mesh);
    let controls: Vec<Vec3> = (file.controls.iter().enumerate())
        .map(|(i, p)| c.point(&format!("controls[{i}]"), p, &mesh))
        .collect();
    let anchors: Vec<Vec3> = (file.anchors.iter().enumerate())
        .map(|(i, p)| c.point(&format!("anchors[{i}]"), p, &mesh))
        .collect();
    if anchors.len() < 3 {
        c.bad(
            "anchors",
            format!("{} entries", anchors.len()),
            "at least 3 points enclosing the face",
        );
    }
    let mask = c.per_vertex("mask", &file.mask, n);
    let regions = c.regions(file, &mask, n);
    let wrinkles = if file.wrinkles.is_empty() {
        Vec::new()
    } else {
        c.per_vertex("wrinkles", &file.wrinkles, n)
    };
    let mut eyes = c.eyes(file, &mesh, obj_name);
    let head = HeadRig {
        pivot: c.vec3("head.pivot", file.head.pivot, f64::MIN, f64::MAX),
        limits_deg: c
            .vec3("head.limits_deg", file.head.limits_deg, 0.0, 180.0)
            .to_array(),
    };
    let camera = CameraHint {
        target: c.vec3("camera.target", file.camera.target, f64::MIN, f64::MAX),
        distance: c.number("camera.distance", file.camera.distance, 1e-9, f64::MAX),
        fov_y_deg: c.number("camera.fov_y_deg", file.camera.fov_y_deg, 1.0, 170.0),
    };
    c.gloss(file, &mut mesh, obj_name);
    if c.problems.is_empty() {
        // Only well-formed points can be checked against the hulls.
        c.hulls(&key_points, &controls, &anchors, &regions, &mesh, &mask);
    }
    if !c.problems.is_empty() {
        return Err(RigError::Invalid {
            problems: c.problems,
        });
    }
    if file.eyes.is_empty() {
        eyes = super::eyeless(&mut mesh).into();
    }
    let key_points = key_points
        .try_into()
        .expect("exactly 10 key points were checked above");
    let eyes = eyes.try_into().expect("exactly 2 eyes were checked above");
    Ok(Rig {
        mesh,
        key_points,
        controls,
        anchors,
        mask,
        regions,
        wrinkles,
        eyes,
        head,
        camera,
    })
}

/// The largest magnitude of a rig coordinate, distance or limit: 10⁶ model units (a kilometre
/// for a head in millimetres); anything beyond is a mistake, and 1e39 is not even an `f32`.
pub const MAX_MAGNITUDE: f64 = 1e6;

fn names(mesh: &Mesh) -> String {
    let list: Vec<String> = mesh
        .groups
        .iter()
        .map(|g| format!("{:?}", g.name))
        .collect();
    if list.is_empty() {
        "none".into()
    } else {
        list.join(", ")
    }
}

struct Checker<'a> {
    rig: &'a str,
    problems: Vec<Problem>,
}

impl Checker<'_> {
    /// The 10 key points, named in the paper's Fig. 1 order, each on the mesh.
    fn key_points(&mut self, file: &RigFile, mesh: &Mesh) -> Vec<KeyPoint> {
        if file.key_points.len() != KEY_POINT_NAMES.len() {
            self.bad(
                "key_points",
                format!("{} entries", file.key_points.len()),
                "exactly 10 (paper Fig. 1 order)",
            );
        }
        let mut key_points = Vec::new();
        for (k, kp) in file
            .key_points
            .iter()
            .enumerate()
            .take(KEY_POINT_NAMES.len())
        {
            let field = format!("key_points[{k}]");
            if kp.name != KEY_POINT_NAMES[k] {
                self.bad(
                    format!("{field}.name"),
                    format!("{:?}", kp.name),
                    format!("{:?}", KEY_POINT_NAMES[k]),
                );
            }
            let reference = PointRef {
                vertex: kp.vertex,
                position: kp.position,
            };
            let position = self.point(&field, &reference, mesh);
            let limits = self.vec3(&format!("{field}.limits"), kp.limits, 0.0, f64::MAX);
            key_points.push(KeyPoint {
                name: kp.name.clone(),
                position,
                limits,
            });
        }
        key_points
    }

    /// Two eyes (left, right) or none, each a group of the mesh with gaze and lid limits.
    fn eyes(&mut self, file: &RigFile, mesh: &Mesh, obj_name: &str) -> Vec<EyeRig> {
        if file.eyes.len() != 2 && !file.eyes.is_empty() {
            self.bad(
                "eyes",
                format!("{} entries", file.eyes.len()),
                "2 (left, right), or none (`[]`: a head without eyeballs)",
            );
        }
        let mut eyes = Vec::new();
        for (e, eye) in file.eyes.iter().enumerate().take(2) {
            let field = format!("eyes[{e}]");
            if mesh.group(&eye.group).is_none() {
                self.bad(
                    format!("{field}.group"),
                    format!("{:?}", eye.group),
                    format!("a group of {obj_name}; it has {}", names(mesh)),
                );
            }
            let center = self.vec3(&format!("{field}.center"), eye.center, f64::MIN, f64::MAX);
            let radius = self.number(&format!("{field}.radius"), eye.radius, 1e-9, f64::MAX);
            self.eye_on_group(&field, &eye.group, center, radius, mesh);
            let g = &eye.gaze_deg;
            let gaze = GazeLimits {
                up_deg: self.number(&format!("{field}.gaze_deg.up"), g.up, 0.0, 90.0),
                down_deg: self.number(&format!("{field}.gaze_deg.down"), g.down, 0.0, 90.0),
                horizontal_deg: self.number(
                    &format!("{field}.gaze_deg.horizontal"),
                    g.horizontal,
                    0.0,
                    90.0,
                ),
            };
            let angles = eye.lid_angles_deg.map(|a| a as f32);
            for (k, &a) in eye.lid_angles_deg.iter().enumerate() {
                self.number(&format!("{field}.lid_angles_deg[{k}]"), a, -90.0, 90.0);
            }
            if !(eye.lid_angles_deg[0] <= eye.lid_angles_deg[1]
                && eye.lid_angles_deg[1] <= eye.lid_angles_deg[2])
            {
                self.bad(
                    format!("{field}.lid_angles_deg"),
                    format!("{:?}", eye.lid_angles_deg),
                    "non-decreasing angles for closure −1, 0, +1",
                );
            }
            let lid_weights = self.per_vertex(
                &format!("{field}.lid_weights"),
                &eye.lid_weights,
                mesh.positions.len(),
            );
            eyes.push(EyeRig {
                group: eye.group.clone(),
                center,
                radius,
                gaze,
                lid_angles_deg: angles,
                lid_weights,
            });
        }
        eyes
    }

    /// The eye turns about `center`, so it must be the eyeball's: near the group and of about
    /// its size (a sphere fitted to its vertices, as `rig template` does). Only gross misfits
    /// are errors; [`super::check::warnings`] names smaller ones.
    fn eye_on_group(&mut self, field: &str, group: &str, center: Vec3, radius: f32, mesh: &Mesh) {
        let Some(fit) = super::eyes::group_sphere(mesh, group) else {
            return;
        };
        let Some((lo, hi)) = mesh.group_bounds(group) else {
            return;
        };
        let outside = (center - center.clamp(lo, hi)).length();
        let fitted = format!(
            "a sphere fitted to group {group}'s vertices has centre {} and radius {}",
            super::check::fmt_point(fit.center),
            super::check::fmt_number(fit.radius)
        );
        if center.is_finite() && outside > fit.radius.max(f32::MIN_POSITIVE) {
            self.bad(
                format!("{field}.center"),
                super::check::fmt_point(center),
                format!(
                    "the eyeball's centre, in or near group {group} (its vertices span {} to {}; \
                     {fitted})",
                    super::check::fmt_point(lo),
                    super::check::fmt_point(hi)
                ),
            );
        }
        let ratio = radius / fit.radius;
        if fit.radius > 0.0 && radius.is_finite() && !(1.0 / 3.0..=3.0).contains(&ratio) {
            self.bad(
                format!("{field}.radius"),
                super::check::fmt_number(radius),
                format!("the eyeball's radius, within a factor of 3 of the fitted one ({fitted})"),
            );
        }
    }

    /// Per-vertex gloss: the default, then each named group's value.
    fn gloss(&mut self, file: &RigFile, mesh: &mut Mesh, obj_name: &str) {
        let default_gloss = self.number("gloss.default", file.gloss.default, 0.0, 1.0);
        mesh.gloss = vec![default_gloss; mesh.positions.len()];
        for (name, &g) in &file.gloss.groups {
            let g = self.number(&format!("gloss.groups.{name}"), g, 0.0, 1.0);
            match mesh.group(name) {
                Some(group) => {
                    let range = group.vertices.start as usize..group.vertices.end as usize;
                    mesh.gloss[range].iter_mut().for_each(|v| *v = g);
                }
                None => self.bad(
                    format!("gloss.groups.{name}"),
                    format!("{name:?}"),
                    format!("a group of {obj_name}; it has {}", names(mesh)),
                ),
            }
        }
    }

    /// P² points pairwise distinct, and every deformed vertex inside the hull of its controls
    /// (the whole rig's, or each region's).
    fn hulls(
        &mut self,
        key_points: &[KeyPoint],
        controls: &[Vec3],
        anchors: &[Vec3],
        regions: &[Region],
        mesh: &Mesh,
        mask: &[f32],
    ) {
        let mut p2: Vec<(String, Vec3)> = key_points
            .iter()
            .enumerate()
            .map(|(k, kp)| (format!("key_points[{k}]"), kp.position))
            .collect();
        p2.extend((controls.iter().enumerate()).map(|(i, &p)| (format!("controls[{i}]"), p)));
        p2.extend((anchors.iter().enumerate()).map(|(i, &p)| (format!("anchors[{i}]"), p)));
        self.distinct(&p2);
        if regions.is_empty() {
            self.mask_inside_hull("mask", &p2, mesh, mask);
        }
        for (r, region) in regions.iter().enumerate() {
            self.region_hulls(r, region, key_points, controls, anchors, mesh, mask);
        }
    }

    fn bad(
        &mut self,
        field: impl Into<String>,
        value: impl Into<String>,
        expected: impl Into<String>,
    ) {
        self.problems
            .push(Problem::new(self.rig, field, value, expected));
    }

    /// `v` within [lo, hi]; the open bounds `f64::MIN` / `f64::MAX` stand for ∓[`MAX_MAGNITUDE`]
    /// (coordinates, distances and limits beyond it overflow `f32` or the renderer's depth).
    fn number(&mut self, field: &str, v: f64, lo: f64, hi: f64) -> f32 {
        let lo_ = if lo == f64::MIN { -MAX_MAGNITUDE } else { lo };
        let hi_ = if hi == f64::MAX { MAX_MAGNITUDE } else { hi };
        if !v.is_finite() || v < lo_ || v > hi_ {
            let range = match (lo == f64::MIN, hi == f64::MAX) {
                (true, true) => format!(
                    "a finite number in [-{MAX_MAGNITUDE:e}, {MAX_MAGNITUDE:e}] (model units)"
                ),
                (false, true) => format!("a finite number ≥ {lo} and ≤ {MAX_MAGNITUDE:e}"),
                _ => format!("a number in [{lo}, {hi}]"),
            };
            // 1e308 rather than its 309 digits.
            let value = if v.is_finite() && v.abs() >= 1e7 {
                format!("{v:e}")
            } else {
                format!("{v}")
            };
            self.bad(field, value, range);
        }
        v as f32
    }

    fn vec3(&mut self, field: &str, v: [f64; 3], lo: f64, hi: f64) -> Vec3 {
        let mut out = [0.0f32; 3];
        for a in 0..3 {
            out[a] = self.number(&format!("{field}[{a}]"), v[a], lo, hi);
        }
        Vec3::from_array(out)
    }

    /// A point given by vertex index or position (exactly one of them).
    fn point(&mut self, field: &str, p: &PointRef, mesh: &Mesh) -> Vec3 {
        match (p.vertex, p.position) {
            (Some(v), None) => match mesh.positions.get(v as usize) {
                Some(&pos) => pos,
                None => {
                    self.bad(
                        format!("{field}.vertex"),
                        v.to_string(),
                        format!("a vertex index below {}", mesh.positions.len()),
                    );
                    Vec3::ZERO
                }
            },
            (None, Some(pos)) => self.vec3(&format!("{field}.position"), pos, f64::MIN, f64::MAX),
            (Some(_), Some(_)) => {
                self.bad(field, "both vertex and position", "exactly one of them");
                Vec3::ZERO
            }
            (None, None) => {
                self.bad(field, "neither vertex nor position", "exactly one of them");
                Vec3::ZERO
            }
        }
    }

    /// A per-vertex array: right length, every value finite in [0, 1].
    fn per_vertex(&mut self, field: &str, values: &[f64], n: usize) -> Vec<f32> {
        if values.len() != n {
            self.bad(
                field,
                format!("{} values", values.len()),
                format!("one per mesh vertex ({n})"),
            );
        }
        let mut shown = 0;
        for (i, &v) in values.iter().enumerate() {
            if !(0.0..=1.0).contains(&v) && shown < 5 {
                self.bad(
                    format!("{field}[{i}]"),
                    format!("{v}"),
                    "a number in [0, 1]",
                );
                shown += 1;
            }
        }
        let mut out: Vec<f32> = values.iter().map(|&v| v as f32).collect();
        out.resize(n, 0.0);
        out
    }

    /// Sibson coordinates need distinct sites: no two control points or anchors may coincide
    /// in the frontal projection.
    fn distinct(&mut self, points: &[(String, Vec3)]) {
        // 0.001 model units, or less on a head smaller than 100 units (one in 10⁵ of its size).
        let (lo, hi) = points.iter().fold(
            (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)),
            |(lo, hi), (_, p)| (lo.min(*p), hi.max(*p)),
        );
        let extent = (hi - lo).truncate().max_element().max(0.0);
        // A floor, so that sites that all coincide are still found.
        let eps = 1e-3_f32.min(extent * 1e-5).max(1e-12);
        for i in 0..points.len() {
            for j in 0..i {
                let d = (points[i].1.truncate() - points[j].1.truncate()).length();
                if d < eps {
                    self.bad(
                        &points[i].0,
                        format!("{}", points[i].1),
                        format!(
                            "a point apart from {} in (x, y) (Sibson sites must differ)",
                            points[j].0
                        ),
                    );
                }
            }
        }
    }

    /// Every vertex with mask > 0 must lie inside the convex hull of P² ∪ anchors in (x, y),
    /// where the Sibson coordinates are defined (SPEC §4).
    /// `field` names the per-vertex array at fault: `mask`, or a region's `weights`.
    fn mask_inside_hull(
        &mut self,
        field: &str,
        points: &[(String, Vec3)],
        mesh: &Mesh,
        mask: &[f32],
    ) {
        let sites: Vec<Vec2> = points.iter().map(|(_, p)| p.truncate()).collect();
        let hull = convex_hull(&sites);
        let mut outside = (0..mesh.positions.len())
            .filter(|&i| mask[i] > 0.0 && !inside_convex(&hull, mesh.positions[i].truncate()));
        let first: Vec<usize> = outside.by_ref().take(5).collect();
        let more = outside.count();
        for &i in &first {
            let p = mesh.positions[i];
            self.bad(
                format!("{field}[{i}]"),
                format!("{} at vertex ({}, {})", mask[i], p.x, p.y),
                "0 outside the (x, y) convex hull of key points, controls and anchors",
            );
        }
        if more > 0 {
            self.bad(
                field,
                format!("{more} more vertices with mask > 0 outside the control hull"),
                "anchors that enclose every masked vertex",
            );
        }
    }

    /// The optional partition into DFFD regions: names, members and per-vertex weights that
    /// sum to 1 wherever the mask moves a vertex; every key point and control in some region.
    fn regions(&mut self, file: &RigFile, mask: &[f32], n: usize) -> Vec<Region> {
        let mut out: Vec<Region> = Vec::new();
        for (r, region) in file.regions.iter().enumerate() {
            let field = format!("regions[{r}]");
            if region.name.is_empty() || out.iter().any(|o| o.name == region.name) {
                self.bad(
                    format!("{field}.name"),
                    format!("{:?}", region.name),
                    "a non-empty name unique among the regions",
                );
            }
            let mut key_points = Vec::new();
            for (i, name) in region.key_points.iter().enumerate() {
                match KEY_POINT_NAMES.iter().position(|k| k == name) {
                    Some(k) if !key_points.contains(&k) => key_points.push(k),
                    Some(_) => self.bad(
                        format!("{field}.key_points[{i}]"),
                        format!("{name:?}"),
                        "a key point not already listed",
                    ),
                    None => self.bad(
                        format!("{field}.key_points[{i}]"),
                        format!("{name:?}"),
                        format!("one of {}", KEY_POINT_NAMES.join(", ")),
                    ),
                }
            }
            if key_points.is_empty() {
                self.bad(
                    format!("{field}.key_points"),
                    "no key points",
                    "at least one key point",
                );
            }
            let controls = self.indices(&field, "controls", &region.controls, file.controls.len());
            let anchors = self.indices(&field, "anchors", &region.anchors, file.anchors.len());
            if anchors.len() < 3 {
                self.bad(
                    format!("{field}.anchors"),
                    format!("{} entries", anchors.len()),
                    "at least 3 anchors enclosing the region",
                );
            }
            let weights = self.per_vertex(&format!("{field}.weights"), &region.weights, n);
            out.push(Region {
                name: region.name.clone(),
                key_points,
                controls,
                anchors,
                weights,
            });
        }
        if out.is_empty() {
            return out;
        }
        for (k, name) in KEY_POINT_NAMES.iter().enumerate() {
            if !out.iter().any(|r| r.key_points.contains(&k)) {
                self.bad(
                    "regions",
                    format!("key point {name:?} in no region"),
                    "every key point in some region",
                );
            }
        }
        for c in 0..file.controls.len() {
            if !out.iter().any(|r| r.controls.contains(&c)) {
                self.bad(
                    "regions",
                    format!("controls[{c}] in no region"),
                    "every control in some region",
                );
            }
        }
        let mut wrong = (0..n).filter_map(|v| {
            let sum: f32 = out.iter().map(|r| r.weights[v]).sum();
            (mask[v] > 0.0 && (sum - 1.0).abs() > 2e-3).then_some((v, sum))
        });
        let first: Vec<(usize, f32)> = wrong.by_ref().take(5).collect();
        let more = wrong.count();
        for (v, sum) in first {
            self.bad(
                format!("regions[*].weights[{v}]"),
                format!("sum {sum} (mask {})", mask[v]),
                "region weights summing to 1 on every vertex with mask > 0",
            );
        }
        if more > 0 {
            self.bad(
                "regions",
                format!("{more} more vertices whose region weights do not sum to 1"),
                "weights summing to 1",
            );
        }
        out
    }

    /// Indices into a list of `count`, each at most once.
    fn indices(&mut self, field: &str, list: &str, values: &[u32], count: usize) -> Vec<usize> {
        let mut out = Vec::with_capacity(values.len());
        for (i, &v) in values.iter().enumerate() {
            let v = v as usize;
            if v >= count || out.contains(&v) {
                self.bad(
                    format!("{field}.{list}[{i}]"),
                    v.to_string(),
                    format!("an index below {count} into the rig's {list}, listed once"),
                );
            } else {
                out.push(v);
            }
        }
        out
    }

    /// A region's two hulls (SPEC §4 per region): its controls inside the hull of its key
    /// points and anchors (level 1), its weighted vertices inside the hull of its P² and
    /// anchors (level 2).
    #[allow(clippy::too_many_arguments)]
    fn region_hulls(
        &mut self,
        r: usize,
        region: &Region,
        key_points: &[KeyPoint],
        controls: &[Vec3],
        anchors: &[Vec3],
        mesh: &Mesh,
        mask: &[f32],
    ) {
        let keys = (region.key_points.iter())
            .map(|&k| (format!("key_points[{k}]"), key_points[k].position));
        let fixed = (region.anchors.iter()).map(|&a| (format!("anchors[{a}]"), anchors[a]));
        let level1: Vec<Vec2> = keys
            .clone()
            .chain(fixed.clone())
            .map(|(_, p)| p.truncate())
            .collect();
        let hull = convex_hull(&level1);
        for &c in &region.controls {
            if !inside_convex(&hull, controls[c].truncate()) {
                self.bad(
                    format!("regions[{r}].controls"),
                    format!("controls[{c}] at ({}, {})", controls[c].x, controls[c].y),
                    format!(
                        "inside the (x, y) hull of region {:?}'s key points and anchors",
                        region.name
                    ),
                );
            }
        }
        let level2: Vec<(String, Vec3)> = keys
            .chain(
                region
                    .controls
                    .iter()
                    .map(|&c| (format!("controls[{c}]"), controls[c])),
            )
            .chain(fixed)
            .collect();
        let weighted: Vec<f32> = mask
            .iter()
            .zip(&region.weights)
            .map(|(m, w)| m * w)
            .collect();
        self.mask_inside_hull(&format!("regions[{r}].weights"), &level2, mesh, &weighted);
    }
}

/// Convex hull (counter-clockwise, Andrew's monotone chain).
pub fn convex_hull(points: &[Vec2]) -> Vec<Vec2> {
    let mut p: Vec<Vec2> = points.to_vec();
    p.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    p.dedup();
    if p.len() < 3 {
        return p;
    }
    let cross = |o: Vec2, a: Vec2, b: Vec2| (a - o).perp_dot(b - o);
    let mut hull: Vec<Vec2> = Vec::with_capacity(2 * p.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &Vec2>> = if pass == 0 {
            Box::new(p.iter())
        } else {
            Box::new(p.iter().rev())
        };
        for &q in iter {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], q) <= 0.0
            {
                hull.pop();
            }
            hull.push(q);
        }
        hull.pop();
    }
    hull
}

/// Whether `q` lies inside (or on) the counter-clockwise convex polygon `hull`.
pub fn inside_convex(hull: &[Vec2], q: Vec2) -> bool {
    if hull.len() < 3 {
        return false;
    }
    (0..hull.len()).all(|i| {
        let (a, b) = (hull[i], hull[(i + 1) % hull.len()]);
        let scale = (b - a).length().max(1.0);
        (b - a).perp_dot(q - a) >= -1e-5 * scale * scale
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hull_of_a_square_with_an_inner_point() {
        let pts = [
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(0.0, 1.0),
            Vec2::new(0.5, 0.5),
        ];
        let hull = convex_hull(&pts);
        assert_eq!(hull.len(), 4);
        assert!(inside_convex(&hull, Vec2::new(0.2, 0.9)));
        assert!(inside_convex(&hull, Vec2::new(1.0, 0.5)));
        assert!(!inside_convex(&hull, Vec2::new(1.1, 0.5)));
    }
}
