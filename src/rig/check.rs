//! `facevo rig check`: a printed summary of a rig and an SVG of its frontal projection (the
//! (x, y) plane the Sibson coordinates live in, SPEC §4) with the mask, P², anchors, their hull
//! and the numbered key points, so a user can see a rig is right before rendering with it.

use super::validate::convex_hull;
use super::Rig;
use glam::{Vec2, Vec3};
use std::fmt::Write;

/// Human-readable summary: counts, bounds, triangles per group, key points, eyes, head.
pub fn summary(rig: &Rig) -> String {
    let m = &rig.mesh;
    let mut s = String::new();
    let (lo, hi) = m.bounds().unwrap_or((Vec3::ZERO, Vec3::ZERO));
    // Lengths to a thousandth of the head's size (0.1 on a head 300 units tall, 0.0001 on one
    // 0.3 tall), with fixed decimals so the columns line up.
    let size = (hi - lo).max_element();
    let d = match size.is_finite() && size > 0.0 {
        true => (3.0 - size.log10()).ceil().clamp(1.0, 12.0) as usize,
        false => 1,
    };
    let length = move |x: f32| {
        let t = format!("{x:.d$}");
        match t
            .trim_start_matches('-')
            .trim_matches(|c| c == '0' || c == '.')
        {
            "" => t.trim_start_matches('-').to_string(),
            _ => t,
        }
    };
    let fmt3 = |v: Vec3| format!("({}, {}, {})", length(v.x), length(v.y), length(v.z));
    writeln!(
        s,
        "mesh: {} vertices, {} triangles",
        m.positions.len(),
        m.triangle_count()
    )
    .unwrap();
    writeln!(
        s,
        "bounds: min {} max {} (size {})",
        fmt3(lo),
        fmt3(hi),
        fmt3(hi - lo)
    )
    .unwrap();
    for g in m.groups.iter().filter(|g| g.name != super::NO_EYES_GROUP) {
        let texture = match &g.albedo {
            Some(map) => format!(
                "  texture {} ({}x{})",
                map.source(),
                map.width(),
                map.height()
            ),
            None => String::new(),
        };
        writeln!(
            s,
            "  group {:<14} {:>6} vertices {:>6} triangles{texture}",
            g.name,
            g.vertices.len(),
            g.triangles.len()
        )
        .unwrap();
    }
    writeln!(s, "key points:").unwrap();
    for (k, kp) in rig.key_points.iter().enumerate() {
        writeln!(
            s,
            "  {:>2} {:<15} at {}  limits ±{}",
            k + 1,
            kp.name,
            fmt3(kp.position),
            fmt3(kp.limits)
        )
        .unwrap();
    }
    let masked = rig.mask.iter().filter(|&&v| v > 0.0).count();
    let full = rig.mask.iter().filter(|&&v| v >= 1.0).count();
    writeln!(
        s,
        "controls P²: {} (+ 10 key points), anchors: {}",
        rig.controls.len(),
        rig.anchors.len()
    )
    .unwrap();
    writeln!(s, "mask: {masked} vertices > 0, {full} at 1").unwrap();
    if rig.regions.is_empty() {
        writeln!(s, "regions: none (one DFFD over every control)").unwrap();
    }
    for r in &rig.regions {
        let keys: Vec<String> = r.key_points.iter().map(|k| (k + 1).to_string()).collect();
        let weighted = (r.weights.iter().zip(&rig.mask))
            .filter(|&(&w, &m)| w > 0.0 && m > 0.0)
            .count();
        writeln!(
            s,
            "region {:<10} key points {:<18} {:>3} controls {:>3} anchors {:>6} vertices",
            r.name,
            keys.join(","),
            r.controls.len(),
            r.anchors.len(),
            weighted
        )
        .unwrap();
    }
    if !rig.has_eyes() {
        writeln!(s, "eyes: none (gaze and lid genes move nothing)").unwrap();
    }
    for eye in rig.eyes.iter().filter(|_| rig.has_eyes()) {
        let lid = eye.lid_weights.iter().filter(|&&w| w > 0.0).count();
        writeln!(
            s,
            "eye {}: centre {} radius {} gaze up {}° down {}° side {}°, lid angles {:?}°, {} lid vertices",
            eye.group,
            fmt3(eye.center),
            length(eye.radius),
            eye.gaze.up_deg,
            eye.gaze.down_deg,
            eye.gaze.horizontal_deg,
            eye.lid_angles_deg,
            lid
        )
        .unwrap();
    }
    writeln!(
        s,
        "head pivot {} limits (pitch, yaw, roll) {:?}°",
        fmt3(rig.head.pivot),
        rig.head.limits_deg
    )
    .unwrap();
    writeln!(
        s,
        "camera target {} distance {} fov {}°",
        fmt3(rig.camera.target),
        length(rig.camera.distance),
        rig.camera.fov_y_deg
    )
    .unwrap();
    s
}

/// `v` to 4 significant digits, without trailing zeros: as readable for a head in metres as
/// for one in millimetres.
pub fn fmt_number(v: f32) -> String {
    fmt_decimals(v, decimals_for(v.abs()))
}

/// A point to 4 significant digits of its largest coordinate.
pub fn fmt_point(v: Vec3) -> String {
    let d = decimals_for(v.abs().max_element());
    format!(
        "({}, {}, {})",
        fmt_decimals(v.x, d),
        fmt_decimals(v.y, d),
        fmt_decimals(v.z, d)
    )
}

/// Decimals that show 4 significant digits of `magnitude`.
fn decimals_for(magnitude: f32) -> usize {
    if !(magnitude.is_finite() && magnitude > 0.0) {
        return 0;
    }
    (3 - magnitude.log10().floor() as i32).clamp(0, 12) as usize
}

pub(crate) fn fmt_decimals(v: f32, decimals: usize) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    let mut s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.truncate(s.trim_end_matches('0').trim_end_matches('.').len());
    }
    if s == "-0" {
        s = "0".into();
    }
    s
}

/// What looks wrong in a rig that passes validation: key points out of order, an unwelded mesh,
/// eye centres and radii that do not quite fit their groups, a left eye on the right, eyes
/// behind the head's middle (a head facing −z).
/// Each is one line for the user.
pub fn warnings(rig: &Rig) -> Vec<String> {
    let mut out = key_point_warnings(rig);
    out.extend(unwelded_warning(&rig.mesh));
    if !rig.has_eyes() {
        return out;
    }
    for (e, eye) in rig.eyes.iter().enumerate() {
        let Some(fit) = super::eyes::group_sphere(&rig.mesh, &eye.group) else {
            continue;
        };
        let off = (eye.center - fit.center).length();
        let ratio = eye.radius / fit.radius;
        if off > 0.5 * fit.radius || !(2.0 / 3.0..=1.5).contains(&ratio) {
            out.push(format!(
                "eyes[{e}] (group {}) turns about {} with radius {}, but a sphere fitted to the \
                 group's vertices has centre {} and radius {}: the eyeball will wobble as it \
                 turns; set eyes[{e}].center and .radius to the fitted values unless the group \
                 is not round",
                eye.group,
                fmt_point(eye.center),
                fmt_number(eye.radius),
                fmt_point(fit.center),
                fmt_number(fit.radius)
            ));
        }
    }
    let [left, right] = &rig.eyes;
    if let Some(middle) = super::eyes::behind_the_middle(&rig.mesh, [left.center, right.center]) {
        out.push(format!(
            "both eyes are behind the head's middle (z = {}): the head seems to face −z, and the \
             rig's face sits on the back of the skull; heads face +z with +y up (README, Custom \
             heads): turn the mesh 180° about y and run rig template again",
            fmt_number(middle)
        ));
    }
    if left.center.x < right.center.x {
        out.push(format!(
            "eyes[0], the left eye (group {}), is centred at x = {}, right of eyes[1] (group {}) \
             at x = {}: the left eye is the face's own left, +x, with the face looking down +z \
             and +y up; swap the two entries of `eyes` (or the groups' names in the OBJ), or \
             mirror the head if it faces −z",
            left.group,
            fmt_number(left.center.x),
            right.group,
            fmt_number(right.center.x)
        ));
    }
    out
}

/// Triangle edges that lie on another triangle's edge but share no vertices with it (through
/// the mesh's seams): `(such edges, all edges)`, counted per triangle side. A closed lip slit
/// has a few; a triangle soup (an STL conversion) or a mesh split at every hard edge has
/// nearly all.
fn unwelded_edges(mesh: &crate::mesh::Mesh) -> (usize, usize) {
    use std::collections::HashMap;
    let welded = crate::mesh::welded_indices(&mesh.seams, &mesh.indices);
    // A position by its bits (−0 as 0): a soup's copies are exact.
    let at = |v: u32| {
        let p = mesh.positions[v as usize] + Vec3::ZERO;
        [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()]
    };
    let sides = || {
        welded.chunks_exact(3).flat_map(|t| {
            [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])].map(|(a, b)| (a.min(b), a.max(b)))
        })
    };
    let mut by_index: HashMap<(u32, u32), u32> = HashMap::new();
    let mut by_position: HashMap<[[u32; 3]; 2], u32> = HashMap::new();
    let place = |(a, b): (u32, u32)| {
        let (pa, pb) = (at(a), at(b));
        [pa.min(pb), pa.max(pb)]
    };
    for side in sides() {
        *by_index.entry(side).or_default() += 1;
        *by_position.entry(place(side)).or_default() += 1;
    }
    let split = sides()
        .filter(|&side| by_index[&side] == 1 && by_position[&place(side)] > 1)
        .count();
    (split, welded.len())
}

/// A warning when a quarter or more of the triangle sides are unwelded ([`unwelded_edges`]):
/// those triangles get normals of their own and the head renders faceted.
fn unwelded_warning(mesh: &crate::mesh::Mesh) -> Option<String> {
    let (split, all) = unwelded_edges(mesh);
    (all > 0 && split * 4 >= all).then(|| {
        format!(
            "{split} of {all} triangle sides lie on another triangle's side without sharing its \
             vertices: the mesh is unwelded (a triangle soup, as STL conversions give, or split \
             at hard edges), so each triangle is lit flat and the head renders faceted; merge \
             the coinciding vertices (Blender: Mesh > Clean Up > Merge by Distance) and run rig \
             template again"
        )
    })
}

/// Key points out of the face's order (a template on a coarse or unusual mesh can snap them
/// to far vertices): each brow's inner, peak and tail points outward in x, the mouth corners
/// either side of the lips' middles and away from the midline, the upper lip's middle above
/// the lower's.
fn key_point_warnings(rig: &Rig) -> Vec<String> {
    let at = |name: &str| (rig.key_points.iter().find(|k| k.name == name)).map(|k| k.position);
    let mut out = Vec::new();
    let mut warn = |what: String| {
        out.push(format!(
            "{what}; move them in `key_points` (`rig check -o check.svg` numbers them) before \
             rendering"
        ))
    };
    let width = rig.mesh.skin_bounds().map_or(0.0, |(lo, hi)| hi.x - lo.x);
    for (side, sign) in [("l", 1.0f32), ("r", -1.0)] {
        let names = ["inner", "peak", "tail"].map(|p| format!("brow_{side}_{p}"));
        if let [Some(a), Some(b), Some(c)] = names.each_ref().map(|n| at(n)) {
            let (a, b, c) = (sign * a.x, sign * b.x, sign * c.x);
            if !(a < b && b < c) {
                warn(format!(
                    "key points {}, {} and {} lie at x = {}, {} and {}: expected them in that \
                     order from the midline outward",
                    names[0],
                    names[1],
                    names[2],
                    fmt_number(sign * a),
                    fmt_number(sign * b),
                    fmt_number(sign * c)
                ));
            }
        }
    }
    if let (Some(l), Some(r), Some(up), Some(low)) = (
        at("mouth_corner_l"),
        at("mouth_corner_r"),
        at("lip_upper_mid"),
        at("lip_lower_mid"),
    ) {
        let middle = 0.5 * (up.x + low.x);
        let apart = 0.05 * width;
        if !(l.x > middle + apart && r.x < middle - apart) {
            warn(format!(
                "key points mouth_corner_l and mouth_corner_r lie at x = {} and {}, the lips' \
                 middles at x = {}: expected the corners either side of the middles, the left \
                 one at +x",
                fmt_number(l.x),
                fmt_number(r.x),
                fmt_number(middle)
            ));
        }
        if up.y <= low.y {
            warn(format!(
                "key point lip_upper_mid lies at y = {}, not above lip_lower_mid at y = {}",
                fmt_number(up.y),
                fmt_number(low.y)
            ));
        }
    }
    out
}

/// SVG of the frontal projection: vertices coloured by mask (grey 0 → red 1), lid-weighted
/// vertices blue, the control hull, anchors (squares), P² (green) and key points (numbered).
pub fn svg(rig: &Rig) -> String {
    const SIZE: f32 = 900.0;
    const MARGIN: f32 = 40.0;
    let mut points: Vec<Vec2> = rig.mesh.positions.iter().map(|p| p.truncate()).collect();
    points.extend(rig.anchors.iter().map(|p| p.truncate()));
    let lo = points.iter().fold(Vec2::MAX, |a, &p| a.min(p));
    let hi = points.iter().fold(Vec2::MIN, |a, &p| a.max(p));
    let scale = (SIZE - 2.0 * MARGIN) / (hi - lo).max_element().max(1e-6);
    let to_px = |p: Vec3| {
        Vec2::new(
            MARGIN + (p.x - lo.x) * scale,
            SIZE - MARGIN - (p.y - lo.y) * scale,
        )
    };
    let mut s = String::new();
    writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{SIZE}" height="{SIZE}" viewBox="0 0 {SIZE} {SIZE}">"#
    )
    .unwrap();
    writeln!(s, r##"<rect width="100%" height="100%" fill="#1b1b1b"/>"##).unwrap();
    // Vertices: masked ones last so they draw on top.
    let mut order: Vec<usize> = (0..rig.mesh.positions.len()).collect();
    order.sort_by(|&a, &b| rig.mask[a].total_cmp(&rig.mask[b]).then(a.cmp(&b)));
    for i in order {
        let p = to_px(rig.mesh.positions[i]);
        let m = rig.mask[i];
        let lid = rig.eyes[0].lid_weights[i].max(rig.eyes[1].lid_weights[i]);
        let (r, g, b) = if lid > 0.0 {
            (60, 120, (160.0 + 95.0 * lid) as u8)
        } else {
            let g = 90.0 * (1.0 - m);
            ((90.0 + 165.0 * m) as u8, g as u8, g as u8)
        };
        writeln!(
            s,
            r#"<circle cx="{:.1}" cy="{:.1}" r="0.9" fill="rgb({r},{g},{b})"/>"#,
            p.x, p.y
        )
        .unwrap();
    }
    let mut sites: Vec<Vec2> = rig
        .key_points
        .iter()
        .map(|k| k.position.truncate())
        .collect();
    sites.extend(rig.controls.iter().map(|p| p.truncate()));
    sites.extend(rig.anchors.iter().map(|p| p.truncate()));
    let hull: Vec<String> = convex_hull(&sites)
        .iter()
        .map(|p| {
            let q = to_px(p.extend(0.0));
            format!("{:.1},{:.1}", q.x, q.y)
        })
        .collect();
    writeln!(
        s,
        r##"<polygon points="{}" fill="none" stroke="#4aa3ff" stroke-width="1.5" stroke-dasharray="6 4"/>"##,
        hull.join(" ")
    )
    .unwrap();
    for a in &rig.anchors {
        let p = to_px(*a);
        writeln!(
            s,
            r##"<rect x="{:.1}" y="{:.1}" width="8" height="8" fill="#4aa3ff"/>"##,
            p.x - 4.0,
            p.y - 4.0
        )
        .unwrap();
    }
    for c in &rig.controls {
        let p = to_px(*c);
        writeln!(
            s,
            r##"<circle cx="{:.1}" cy="{:.1}" r="3.5" fill="#3ddc84"/>"##,
            p.x, p.y
        )
        .unwrap();
    }
    for eye in &rig.eyes {
        let p = to_px(eye.center);
        writeln!(
            s,
            r##"<circle cx="{:.1}" cy="{:.1}" r="{:.1}" fill="none" stroke="#ffffff" stroke-width="1"/>"##,
            p.x,
            p.y,
            eye.radius * scale
        )
        .unwrap();
    }
    for (k, kp) in rig.key_points.iter().enumerate() {
        let p = to_px(kp.position);
        writeln!(
            s,
            r##"<circle cx="{:.1}" cy="{:.1}" r="5" fill="#ffd400" stroke="#000" stroke-width="1"/><text x="{:.1}" y="{:.1}" font-family="sans-serif" font-size="15" font-weight="bold" fill="#ffd400" stroke="#000" stroke-width="0.6">{}</text>"##,
            p.x,
            p.y,
            p.x + 6.0,
            p.y - 6.0,
            k + 1
        )
        .unwrap();
    }
    writeln!(
        s,
        r##"<text x="12" y="22" font-family="sans-serif" font-size="14" fill="#dddddd">frontal (x, y): mask grey→red, lids blue, P² green, anchors and hull blue, key points 1–10 yellow</text>"##
    )
    .unwrap();
    s.push_str("</svg>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sides_on_other_sides_without_shared_vertices_are_counted() {
        use crate::mesh::Mesh;
        let quad = |positions: Vec<Vec3>, indices: Vec<u32>| Mesh {
            positions,
            indices,
            ..Default::default()
        };
        let corners = [Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y];
        let welded = quad(corners.to_vec(), vec![0, 1, 2, 0, 2, 3]);
        assert_eq!(unwelded_edges(&welded), (0, 6));
        assert!(unwelded_warning(&welded).is_none());
        let [a, b, c, d] = corners;
        let mut soup = quad(vec![a, b, c, a, c, d], vec![0, 1, 2, 3, 4, 5]);
        assert_eq!(unwelded_edges(&soup), (2, 6));
        let w = unwelded_warning(&soup).expect("a warning");
        assert!(w.starts_with("2 of 6 triangle sides"), "{w}");
        // Split copies recorded as seams (one OBJ `v` line) are welded.
        soup.seams = vec![vec![0, 3], vec![2, 4]];
        assert_eq!(unwelded_edges(&soup), (0, 6));
        // The default head: only its lip slit and similar deliberate splits.
        let head = Rig::default_head();
        let (split, all) = unwelded_edges(&head.mesh);
        assert!(split * 100 < all, "{split} of {all}");
    }

    #[test]
    fn key_points_out_of_the_faces_order_are_warned_about() {
        let mut rig = Rig::default_head();
        assert!(warnings(&rig).is_empty(), "{:?}", warnings(&rig));
        let index = |rig: &Rig, name: &str| {
            (rig.key_points.iter().position(|k| k.name == name)).expect("a default key point")
        };
        let (inner, peak) = (index(&rig, "brow_l_inner"), index(&rig, "brow_l_peak"));
        let moved = rig.key_points[inner].position;
        rig.key_points[inner].position = rig.key_points[peak].position;
        rig.key_points[peak].position = moved;
        let (up, low) = (index(&rig, "lip_upper_mid"), index(&rig, "lip_lower_mid"));
        rig.key_points[up].position.y = rig.key_points[low].position.y - 1.0;
        let corner = index(&rig, "mouth_corner_l");
        rig.key_points[corner].position.x = 0.0;
        let w = warnings(&rig).join("\n");
        for needle in [
            "brow_l_inner, brow_l_peak and brow_l_tail lie at",
            "lip_upper_mid lies at",
            "mouth_corner_l and mouth_corner_r lie at x = 0 and",
        ] {
            assert!(w.contains(needle), "{needle}: {w}");
        }
        assert!(!w.contains("brow_r"), "{w}");
    }
}
