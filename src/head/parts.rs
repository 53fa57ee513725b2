//! The rigid and hidden parts: eyeballs (sclera, iris, pupil), the dark mouth cavity, the
//! upper and lower teeth and the tongue.
//!
//! Eyeballs are latitude–longitude spheres whose pole looks down +z, with rings placed exactly
//! on the pupil and iris edges so per-vertex colour gives crisp circles. Teeth are small
//! boxy latitude–longitude shells (superellipsoids) set along a dental arch; the tongue is a
//! flattened ellipsoid. Every part is closed and faces outward, vertices in first-use order.

use super::mesher::TriMesh;
use super::model::{DentalArch, EYE_RADIUS, LOWER_ARCH, TONGUE_CENTER, TONGUE_RADII, UPPER_ARCH};
use glam::Vec3;

/// A part mesh with an sRGB colour per vertex.
pub struct PaintedMesh {
    pub mesh: TriMesh,
    pub colors: Vec<[f32; 3]>,
}

const SCLERA: [f32; 3] = [0.93, 0.91, 0.88];
const SCLERA_EDGE: [f32; 3] = [0.84, 0.76, 0.72];
const IRIS_INNER: [f32; 3] = [0.42, 0.29, 0.16];
const IRIS_OUTER: [f32; 3] = [0.25, 0.16, 0.09];
const LIMBUS: [f32; 3] = [0.12, 0.08, 0.06];
const PUPIL: [f32; 3] = [0.02, 0.02, 0.02];
const MOUTH_BACK: [f32; 3] = [0.20, 0.05, 0.06];

/// Polar angle (degrees from the gaze axis) of each ring and its colour.
const EYE_RINGS: [(f32, [f32; 3]); 16] = [
    (0.0, PUPIL),
    (6.0, PUPIL),
    (9.5, PUPIL),
    (10.5, IRIS_INNER),
    (16.0, IRIS_INNER),
    (22.0, IRIS_OUTER),
    (27.0, IRIS_OUTER),
    (29.0, LIMBUS),
    (30.5, SCLERA),
    (40.0, SCLERA),
    (55.0, SCLERA),
    (75.0, SCLERA),
    (95.0, SCLERA_EDGE),
    (125.0, SCLERA_EDGE),
    (155.0, SCLERA_EDGE),
    (180.0, SCLERA_EDGE),
];

const EYE_SEGMENTS: u32 = 40;

/// An eyeball of radius `EYE_RADIUS` centred at `center`, looking down +z.
pub fn eyeball(center: Vec3) -> PaintedMesh {
    let polars: Vec<f32> = EYE_RINGS.iter().map(|r| r.0).collect();
    lat_long(&polars, EYE_SEGMENTS, false, |ring, polar, azimuth| {
        (
            center + unit_dir(polar, azimuth) * EYE_RADIUS,
            EYE_RINGS[ring].1,
        )
    })
}

/// The unit sphere's direction at polar angle `polar` from +z and `azimuth` about it.
fn unit_dir(polar: f32, azimuth: f32) -> Vec3 {
    Vec3::new(
        polar.sin() * azimuth.cos(),
        polar.sin() * azimuth.sin(),
        polar.cos(),
    )
}

/// Closed latitude–longitude shell: a pole at polar angle 0, one ring of `segments` vertices
/// per inner polar angle, a pole at the last. `at(ring, polar, azimuth)` places a vertex of
/// ring `ring` (the index into `polars_deg`) and gives its colour. Faces wind counter-clockwise seen from outside when `at` maps the unit sphere's
/// directions (sin p cos a, sin p sin a, cos p) through a right-handed frame; `flip` reverses
/// them for a left-handed one.
fn lat_long(
    polars_deg: &[f32],
    segments: u32,
    flip: bool,
    mut at: impl FnMut(usize, f32, f32) -> (Vec3, [f32; 3]),
) -> PaintedMesh {
    let mut positions = Vec::new();
    let mut colors = Vec::new();
    let last = polars_deg.len() - 1;
    for (i, &polar_deg) in polars_deg.iter().enumerate() {
        let ring = if i == 0 || i == last { 1 } else { segments };
        for s in 0..ring {
            let azimuth = s as f32 / segments as f32 * std::f32::consts::TAU;
            let (p, c) = at(i, polar_deg.to_radians(), azimuth);
            positions.push(p);
            colors.push(c);
        }
    }
    let ring_start = |i: usize| {
        if i == 0 {
            0
        } else {
            1 + (i as u32 - 1) * segments
        }
    };
    let n = segments;
    let mut indices = Vec::new();
    let mut tri = |a: u32, b: u32, c: u32| {
        if flip {
            indices.extend([a, c, b]);
        } else {
            indices.extend([a, b, c]);
        }
    };
    for s in 0..n {
        tri(0, 1 + s, 1 + (s + 1) % n);
    }
    for i in 1..last - 1 {
        let (a, b) = (ring_start(i), ring_start(i + 1));
        for s in 0..n {
            let s1 = (s + 1) % n;
            tri(a + s, b + s, b + s1);
            tri(a + s, b + s1, a + s1);
        }
    }
    let back = ring_start(last);
    let a = ring_start(last - 1);
    for s in 0..n {
        tri(a + s, back, a + (s + 1) % n);
    }
    let mesh = super::mesher::compact(&positions, &indices);
    // `compact` renumbers in first-use order; carry the colours along.
    let colors = reorder_colors(&positions, &colors, &mesh.positions);
    PaintedMesh { mesh, colors }
}

/// Colours of `reordered` (a permutation of `positions`, found by exact position).
fn reorder_colors(positions: &[Vec3], colors: &[[f32; 3]], reordered: &[Vec3]) -> Vec<[f32; 3]> {
    let key = |p: Vec3| p.to_array().map(f32::to_bits);
    let map: std::collections::HashMap<_, _> = positions
        .iter()
        .zip(colors)
        .map(|(&p, &c)| (key(p), c))
        .collect();
    reordered.iter().map(|&p| map[&key(p)]).collect()
}

/// Appends `b` to `a` (vertices renumbered after `a`'s).
fn append(a: &mut PaintedMesh, b: PaintedMesh) {
    let base = a.mesh.positions.len() as u32;
    a.mesh.positions.extend(b.mesh.positions);
    a.mesh
        .indices
        .extend(b.mesh.indices.iter().map(|i| i + base));
    a.colors.extend(b.colors);
}

fn mix(a: [f32; 3], b: [f32; 3], t: f32) -> [f32; 3] {
    [0, 1, 2].map(|i| a[i] + (b[i] - a[i]) * t)
}

/// Inset of the dark cavity part inside the carved mouth cavity, and how far back its front sits.
const CAVITY_PART_CENTER: Vec3 = Vec3::new(0.0, -64.0, 44.0);
const CAVITY_PART_RADII: Vec3 = Vec3::new(22.0, 16.0, 15.0);

/// A dark closed ellipsoid at the back of the mouth cavity (behind the front teeth), so an open
/// mouth always shows a dark interior, never the inside of the head.
pub fn mouth_cavity() -> PaintedMesh {
    let polars: Vec<f32> = (0..=12).map(|i| i as f32 * 15.0).collect();
    lat_long(&polars, 24, false, |_, polar, azimuth| {
        let dir = unit_dir(polar, azimuth);
        (CAVITY_PART_CENTER + dir * CAVITY_PART_RADII, MOUTH_BACK)
    })
}

/// The dark cavity part's centre and radii (for the rig: its vertices below
/// [`super::model::JAW_SPLIT_Y`] are the cavity's floor).
pub fn mouth_cavity_ellipsoid() -> (Vec3, Vec3) {
    (CAVITY_PART_CENTER, CAVITY_PART_RADII)
}

// Warm ivory: the cool fill is the only light on teeth in the lips' key shadow, and under it
// a neutral white read as blue-grey; ivory reads as warm grey there and stays white in the key.
const ENAMEL: [f32; 3] = [1.0, 0.95, 0.86];
const ENAMEL_GAP: [f32; 3] = [0.70, 0.62, 0.52];
const ENAMEL_BACK: [f32; 3] = [0.66, 0.60, 0.52];
const GUM: [f32; 3] = [0.80, 0.45, 0.45];
const TONGUE_TOP: [f32; 3] = [0.78, 0.40, 0.40];
const TONGUE_UNDER: [f32; 3] = [0.48, 0.19, 0.21];

/// Each shell's width over its spacing along the arch: the rounded shells then overlap and
/// neighbouring teeth meet at their contact points, instead of leaving dark gaps to the mouth's
/// interior between them (a gap-toothed look at the midline).
const CONTACT: f32 = 1.15;

/// One tooth: width along the arch, thickness at the biting edge and at the gum, crown height
/// (edge → gum line), lingual tilt of the root per mm of height.
#[derive(Clone, Copy)]
struct Tooth {
    width: f32,
    edge_thickness: f32,
    neck_thickness: f32,
    crown: f32,
    tilt: f32,
}

const fn tooth(width: f32, edge: f32, neck: f32, crown: f32, tilt: f32) -> Tooth {
    Tooth {
        width,
        edge_thickness: edge,
        neck_thickness: neck,
        crown,
        tilt,
    }
}

/// From the midline back: central and lateral incisor, canine, two premolars, a molar.
const UPPER_TEETH: [Tooth; 5] = [
    tooth(8.0, 2.2, 6.0, 10.0, 0.35),
    tooth(6.2, 2.0, 5.5, 8.8, 0.3),
    tooth(7.2, 3.0, 7.0, 9.5, 0.2),
    tooth(12.0, 7.0, 8.0, 7.5, 0.05),
    tooth(9.5, 9.0, 9.5, 6.5, 0.0),
];
const LOWER_TEETH: [Tooth; 5] = [
    tooth(5.2, 2.0, 5.0, 8.5, 0.25),
    tooth(5.8, 2.0, 5.2, 8.5, 0.22),
    tooth(6.6, 3.0, 6.5, 9.5, 0.15),
    tooth(12.5, 7.0, 7.5, 7.0, 0.05),
    tooth(10.0, 9.0, 9.0, 6.0, 0.0),
];

/// Upper teeth on [`UPPER_ARCH`] (fixed to the skull).
pub fn teeth_upper() -> PaintedMesh {
    teeth(&UPPER_ARCH, &UPPER_TEETH, 1.0)
}

/// Lower teeth on [`LOWER_ARCH`] (move with the jaw).
pub fn teeth_lower() -> PaintedMesh {
    teeth(&LOWER_ARCH, &LOWER_TEETH, -1.0)
}

/// Point and outward (labial) normal of `arch`'s centre line at `theta`, at height `y`.
fn arch_point(arch: &DentalArch, theta: f32, y: f32) -> (Vec3, Vec3) {
    let (s, c) = theta.sin_cos();
    let p = Vec3::new(arch.half_width * s, y, arch.back_z + arch.depth * c);
    let n = Vec3::new(s / arch.half_width, 0.0, c / arch.depth).normalize();
    (p, n)
}

/// θ at arc length `len` from the midline along `arch` (positive: the face's left).
fn arch_theta(arch: &DentalArch, len: f32) -> f32 {
    let steps = 400;
    let max = 1.9f32;
    let mut acc = 0.0;
    let mut prev = arch_point(arch, 0.0, 0.0).0;
    for k in 1..=steps {
        let t = max * k as f32 / steps as f32;
        let p = arch_point(arch, t, 0.0).0;
        let d = (p - prev).length();
        if acc + d >= len.abs() {
            let t = t - max / steps as f32 * (1.0 - (len.abs() - acc) / d);
            return t.copysign(len);
        }
        acc += d;
        prev = p;
    }
    max.copysign(len)
}

/// A row of teeth mirrored about the midline; `up` is +1 when the roots point up.
fn teeth(arch: &DentalArch, row: &[Tooth], up: f32) -> PaintedMesh {
    let mut out = PaintedMesh {
        mesh: TriMesh::default(),
        colors: Vec::new(),
    };
    // The face's right (−x) from the back molar to the midline, then the left.
    let mut centres = Vec::new();
    let mut at = 0.0;
    for t in row {
        centres.push((at + 0.5 * t.width, *t));
        at += t.width;
    }
    let mut order: Vec<(f32, Tooth)> = centres.iter().rev().map(|&(s, t)| (-s, t)).collect();
    order.extend(centres.iter().copied());
    for (len, t) in order {
        append(&mut out, one_tooth(arch, arch_theta(arch, len), &t, up));
    }
    out
}

fn one_tooth(arch: &DentalArch, theta: f32, t: &Tooth, up: f32) -> PaintedMesh {
    // The gum line sits at 90 % of the shell's height from the edge; the rest is the gum.
    let half = t.crown / 1.8;
    let (edge, normal) = arch_point(arch, theta, arch.edge_y);
    let tangent = Vec3::Y.cross(normal).normalize() * up;
    let axis = Vec3::Y * up;
    let centre = edge + axis * half;
    // Right-handed (tangent, normal, −axis) keeps the winding outward.
    let flip = tangent.cross(normal).dot(-axis) < 0.0;
    // Teeth further back along the arch sit deeper in the cheeks' shade, which no light in
    // the rig casts (only the key has a shadow map): their enamel is painted darker.
    let back = smooth01((theta.abs() - 0.45) / 0.9);
    let e = 0.45;
    let boxy = |c: f32| c.signum() * c.abs().powf(e);
    lat_long(
        &[0.0, 35.0, 90.0, 130.0, 155.0, 180.0],
        6,
        flip,
        |_, polar, azimuth| {
            let u = boxy(polar.sin() * azimuth.cos());
            let v = boxy(polar.sin() * azimuth.sin());
            let a = -boxy(polar.cos()); // −1 at the edge, +1 at the root
            let h = 0.5 * (a + 1.0);
            let thickness = t.edge_thickness + (t.neck_thickness - t.edge_thickness) * h.sqrt();
            // The root leans back (lingually), the crown bulges slightly forward.
            let lean = -normal * (t.tilt * half * (a + 1.0));
            let p = centre
                + tangent * (0.5 * t.width * CONTACT * u)
                + normal * (0.5 * thickness * v)
                + axis * (half * a)
                + lean;
            let gum = (a - 0.78).max(0.0) / 0.12;
            let side = azimuth.cos().abs().powi(4) * (polar.sin() > 0.3) as u8 as f32;
            let c = mix(mix(ENAMEL, ENAMEL_GAP, side), ENAMEL_BACK, back);
            (p, mix(c, GUM, gum.min(1.0)))
        },
    )
}

/// The tongue: a flattened ellipsoid pointing forward, its top slightly flat with a shallow
/// median groove, pink-red on top and darker underneath.
pub fn tongue() -> PaintedMesh {
    let polars: Vec<f32> = (0..=8).map(|i| i as f32 * 22.5).collect();
    lat_long(&polars, 12, false, |_, polar, azimuth| {
        let dir = unit_dir(polar, azimuth);
        let mut p = dir * TONGUE_RADII;
        if p.y > 0.0 {
            p.y *= 0.75;
            p.y -= 0.8 * (-(p.x / 4.0).powi(2)).exp() * (dir.y);
        }
        let top = smooth01((dir.y + 0.3) / 0.6);
        let back = smooth01((-dir.z - 0.2) / 0.6);
        let c = mix(TONGUE_UNDER, TONGUE_TOP, top);
        (TONGUE_CENTER + p, mix(c, MOUTH_BACK, 0.6 * back))
    })
}

fn smooth01(t: f32) -> f32 {
    let t = t.clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn closed_and_outward(m: &TriMesh, center: Vec3) {
        let mut edges = std::collections::HashMap::new();
        for t in m.indices.chunks_exact(3) {
            let [a, b, c] = [0, 1, 2].map(|k| m.positions[t[k] as usize]);
            assert!((b - a).cross(c - a).dot((a + b + c) / 3.0 - center) > 0.0);
            for k in 0..3 {
                *edges.entry((t[k], t[(k + 1) % 3])).or_insert(0) += 1;
            }
        }
        for (&(a, b), &n) in &edges {
            assert_eq!(n, 1);
            assert_eq!(edges.get(&(b, a)), Some(&1), "edge {a}-{b} has no twin");
        }
    }

    #[test]
    fn eyeball_and_cavity_are_closed_outward_surfaces() {
        let c = Vec3::new(1.0, 2.0, 3.0);
        closed_and_outward(&eyeball(c).mesh, c);
        closed_and_outward(&mouth_cavity().mesh, CAVITY_PART_CENTER);
        closed_and_outward(&tongue().mesh, TONGUE_CENTER);
    }

    /// Each tooth is its own closed shell (26 vertices, 48 triangles, appended in turn): check
    /// every shell about its own centre.
    #[test]
    fn teeth_are_closed_outward_shells_in_first_use_order() {
        for m in [teeth_upper().mesh, teeth_lower().mesh] {
            let c = super::super::mesher::compact(&m.positions, &m.indices);
            assert_eq!(c.positions, m.positions, "first-use order");
            assert_eq!(m.positions.len(), 10 * 26);
            assert_eq!(m.indices.len(), 10 * 48 * 3);
            for (k, tris) in m.indices.chunks_exact(48 * 3).enumerate() {
                let verts = &m.positions[26 * k..26 * (k + 1)];
                assert!(tris
                    .iter()
                    .all(|&i| (26 * k..26 * (k + 1)).contains(&(i as usize))));
                let centre = verts.iter().copied().sum::<Vec3>() / 26.0;
                let shell = TriMesh {
                    positions: m.positions.clone(),
                    indices: tris.to_vec(),
                };
                closed_and_outward(&shell, centre);
            }
        }
    }

    #[test]
    fn teeth_follow_the_arch_and_are_cheap() {
        let up = teeth_upper().mesh;
        let lo = teeth_lower().mesh;
        for m in [&up, &lo] {
            assert!(m.indices.len() / 3 <= 600);
            let x = m.positions.iter().map(|p| p.x.abs()).fold(0.0, f32::max);
            assert!((19.0..27.0).contains(&x), "arch half-width {x}");
        }
        // Upper incisors' edges 1–2 mm below the slit; lower teeth behind and below the front
        // of the upper ones.
        let slit = super::super::model::mouth_slit_y(0.0);
        fn front(m: &TriMesh) -> impl Iterator<Item = &Vec3> {
            m.positions.iter().filter(|p| p.x.abs() < 4.0)
        }
        let edge = front(&up).map(|p| p.y).fold(f32::MAX, f32::min);
        assert!(
            (slit - 2.5..=slit - 1.0).contains(&edge),
            "upper edge {edge}, slit {slit}"
        );
        let up_z = front(&up).map(|p| p.z).fold(f32::MIN, f32::max);
        let lo_z = front(&lo).map(|p| p.z).fold(f32::MIN, f32::max);
        assert!(lo_z < up_z - 1.0, "lower front {lo_z} vs upper {up_z}");
        assert!(tongue().mesh.indices.len() / 3 <= 300);
    }

    /// Neighbouring shells overlap along the arch (no dark gap to the mouth's interior between
    /// two teeth, at the midline either), and the enamel darkens toward the back.
    #[test]
    fn neighbouring_teeth_meet_and_back_teeth_are_darker() {
        let luma = |c: &[f32; 3]| 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
        for part in [teeth_upper(), teeth_lower()] {
            let m = &part.mesh;
            let shell = |k: usize| &m.positions[26 * k..26 * (k + 1)];
            let centre = |k: usize| shell(k).iter().copied().sum::<Vec3>() / 26.0;
            for k in 0..9 {
                let (a, b) = (centre(k), centre(k + 1));
                let along = (b - a).normalize();
                let mid = (a + b) * 0.5;
                let reach_a = shell(k)
                    .iter()
                    .map(|p| (*p - mid).dot(along))
                    .fold(f32::MIN, f32::max);
                let reach_b = shell(k + 1)
                    .iter()
                    .map(|p| (*p - mid).dot(along))
                    .fold(f32::MAX, f32::min);
                let overlap = reach_a - reach_b;
                assert!(
                    overlap > 0.3,
                    "teeth {k} and {}: overlap {overlap} mm",
                    k + 1
                );
            }
            let mean = |k: usize| {
                part.colors[26 * k..26 * (k + 1)]
                    .iter()
                    .map(luma)
                    .sum::<f32>()
                    / 26.0
            };
            // Shells 0 and 9 are the molars, 4 and 5 the central incisors.
            for (molar, incisor) in [(0, 4), (9, 5)] {
                assert!(
                    mean(molar) < mean(incisor) - 0.1,
                    "{} vs {}",
                    mean(molar),
                    mean(incisor)
                );
            }
            // Ivory, not neutral: red over green over blue by a margin on the front teeth.
            let front = &part.colors[26 * 4..26 * 6];
            let channel = |i: usize| front.iter().map(|c| c[i]).sum::<f32>() / 52.0;
            let (r, g, b) = (channel(0), channel(1), channel(2));
            assert!(r > g + 0.02 && g > b + 0.05, "front enamel ({r}, {g}, {b})");
        }
    }

    /// Teeth and tongue lie in the carved mouth cavity: outside the skin's solid (so nothing
    /// pokes through the lips or cheeks) and behind the lips.
    #[test]
    fn teeth_and_tongue_sit_inside_the_mouth_cavity() {
        use super::super::model::{skin, MOUTH_CAVITY_CENTER, MOUTH_CAVITY_RADII};
        for (name, m) in [
            ("upper", teeth_upper()),
            ("lower", teeth_lower()),
            ("tongue", tongue()),
        ] {
            for &p in &m.mesh.positions {
                let d = skin(p);
                assert!(d > 0.2, "{name}: vertex {p} is inside the skin (sdf {d})");
                let e = super::super::sdf::ellipsoid(p, MOUTH_CAVITY_CENTER, MOUTH_CAVITY_RADII);
                assert!(e < 0.0, "{name}: vertex {p} is outside the cavity");
            }
        }
    }
}
