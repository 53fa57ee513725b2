//! The default head's rig: key points, level-2 controls, anchors, mask and lid weights,
//! computed from the same landmarks the shape is modelled on (src/head/model.rs).
//!
//! Limits follow FACE-FACTS motion ranges: strong but anatomically possible at gene ±1.

use super::mesher::TriMesh;
use super::model::{
    self, canthal_tilt, lower_lid_y, mouth_slit_y, upper_lid_y, EYE_CENTER, EYE_INNER_CORNER,
    EYE_OUTER_CORNER, LID_OUTER_RADIUS, MOUTH_CAVITY_CENTER, MOUTH_CAVITY_RADII, MOUTH_HALF_WIDTH,
    MOUTH_SLIT_HALF_GAP,
};
use super::paint::BROW_LINE;
use super::sdf::smoothstep;
use super::Part;
use crate::rig::file::{
    CameraFile, EyeFile, GazeFile, GlossFile, HeadFile, KeyPointFile, MeshRef, PointRef, RigFile,
    FORMAT, KEY_POINT_NAMES,
};
use glam::{Vec2, Vec3};

/// Lid rotation for closure −1 (wide open), 0, +1 (closed over the cornea), degrees.
pub const LID_ANGLES_DEG: [f64; 3] = [-12.0, 0.0, 48.0];

/// The rig file for `parts` (skin first), naming `obj` as its mesh.
pub fn rig_file(parts: &[Part], obj: &str) -> RigFile {
    let skin = &parts[0].mesh;
    let total: usize = parts.iter().map(|p| p.mesh.positions.len()).sum();
    let mut mask = Vec::with_capacity(total);
    let mut lids = [Vec::with_capacity(total), Vec::with_capacity(total)];
    let mut weights: [Vec<f64>; REGIONS] = std::array::from_fn(|_| Vec::with_capacity(total));
    let mut wrinkles = Vec::with_capacity(total);
    for part in parts {
        // Eyeballs and upper teeth move only with the head; the lower teeth and the tongue go
        // with the jaw whole, the rest of the head by position.
        let rigid = part.name.starts_with("eye_") || part.name == "teeth_upper";
        let with_jaw = part.name == "teeth_lower" || part.name == "tongue";
        for &p in &part.mesh.positions {
            let m = if rigid {
                0.0
            } else if with_jaw {
                1.0
            } else {
                round3(deformation_mask(p))
            };
            mask.push(m);
            let w = if with_jaw {
                [0.0, 0.0, 1.0, 0.0]
            } else if m > 0.0 {
                region_weights(p)
            } else {
                [1.0, 0.0, 0.0, 0.0]
            };
            for (list, w) in weights.iter_mut().zip(w) {
                list.push(w);
            }
            wrinkles.push(if part.name == "skin" {
                round3(wrinkle_lines(p))
            } else {
                0.0
            });
            for (side, lid) in lids.iter_mut().enumerate() {
                let w = if part.name == "skin" {
                    lid_weight(p, side)
                } else {
                    0.0
                };
                lid.push(round3(w));
            }
        }
    }
    let [lid_l, lid_r] = lids;
    let controls = controls();
    let anchors = anchors();
    let eye = |side: usize, lid_weights: Vec<f64>| EyeFile {
        group: ["eye_l", "eye_r"][side].into(),
        center: to3(mirror(EYE_CENTER, side)),
        radius: model::EYE_RADIUS as f64,
        gaze_deg: GazeFile {
            up: 20.0,
            down: 25.0,
            horizontal: 30.0,
        },
        lid_angles_deg: LID_ANGLES_DEG,
        lid_weights,
    };
    RigFile {
        format: FORMAT.into(),
        mesh: MeshRef {
            obj: obj.into(),
            groups: parts.iter().map(|p| p.name.to_string()).collect(),
            textures: Default::default(),
            split_from: None,
        },
        key_points: key_points(skin),
        regions: regions(&controls, &anchors, weights),
        wrinkles,
        controls: controls.into_iter().map(position_ref).collect(),
        anchors: anchors.into_iter().map(position_ref).collect(),
        mask,
        eyes: vec![eye(0, lid_l), eye(1, lid_r)],
        head: HeadFile {
            // About the top of the neck, behind the jaw.
            pivot: [0.0, -60.0, -15.0],
            // A third of the extreme nod / turn / tilt (FACE-FACTS).
            limits_deg: [20.0, 25.0, 15.0],
        },
        camera: CameraFile {
            target: [0.0, -8.0, 0.0],
            distance: 620.0,
            fov_y_deg: 30.0,
        },
        gloss: GlossFile {
            default: 0.18,
            groups: [
                ("eye_l", 0.9),
                ("eye_r", 0.9),
                ("mouth_cavity", 0.3),
                ("teeth_upper", 0.6),
                ("teeth_lower", 0.6),
                ("tongue", 0.35),
            ]
            .into_iter()
            .map(|(k, v)| (k.to_string(), v))
            .collect(),
        },
    }
}

fn mirror(p: Vec3, side: usize) -> Vec3 {
    if side == 0 {
        p
    } else {
        Vec3::new(-p.x, p.y, p.z)
    }
}

fn round3(v: f32) -> f64 {
    (v as f64 * 1000.0).round() / 1000.0
}

fn to3(p: Vec3) -> [f64; 3] {
    p.to_array().map(round3)
}

fn position_ref(p: Vec3) -> PointRef {
    PointRef {
        vertex: None,
        position: Some(to3(p)),
    }
}

/// Brow height of the painted brow line at `x` (left side).
fn brow_y(x: f32) -> f32 {
    for w in BROW_LINE.windows(2) {
        let (a, b) = (w[0].0, w[1].0);
        if x <= b.x {
            let t = ((x - a.x) / (b.x - a.x)).clamp(0.0, 1.0);
            return a.y + (b.y - a.y) * t;
        }
    }
    BROW_LINE[BROW_LINE.len() - 1].0.y
}

/// Key points snapped to skin vertices: (target x, y, which side of the mouth slit, limits).
fn key_points(skin: &TriMesh) -> Vec<KeyPointFile> {
    let slit = mouth_slit_y(0.0);
    let corner_x = MOUTH_HALF_WIDTH - 0.3;
    let left: [(Vec2, Side, [f64; 3]); 3] = [
        (Vec2::new(16.5, brow_y(16.5)), Side::Any, [4.0, 8.0, 0.0]),
        (Vec2::new(33.0, brow_y(33.0)), Side::Any, [5.0, 10.0, 0.0]),
        (Vec2::new(48.0, brow_y(48.0)), Side::Any, [5.0, 8.0, 0.0]),
    ];
    let mut targets: Vec<(Vec2, Side, [f64; 3])> = left.to_vec();
    targets.extend(left.iter().map(|&(p, s, l)| (Vec2::new(-p.x, p.y), s, l)));
    let corner = Vec2::new(corner_x, mouth_slit_y(corner_x));
    targets.push((corner, Side::Any, [10.0, 9.0, 0.0]));
    targets.push((Vec2::new(-corner.x, corner.y), Side::Any, [10.0, 9.0, 0.0]));
    // Lip midpoints on the inner lip line, either side of the slit, so that moving the lower
    // one separates the lips (gene 28 = −1 drops it 18 mm; +0.5 lifts it 9 mm).
    let edge = MOUTH_SLIT_HALF_GAP + 0.3;
    targets.push((
        Vec2::new(0.0, slit + edge),
        Side::AboveSlit,
        [5.0, 6.0, 8.0],
    ));
    targets.push((
        Vec2::new(0.0, slit - edge),
        Side::BelowSlit,
        [5.0, 18.0, 9.0],
    ));
    targets
        .iter()
        .zip(KEY_POINT_NAMES)
        .map(|(&(target, side, limits), name)| KeyPointFile {
            name: name.into(),
            vertex: Some(snap(skin, target, side)),
            position: None,
            limits,
        })
        .collect()
}

#[derive(Clone, Copy)]
enum Side {
    Any,
    AboveSlit,
    BelowSlit,
}

/// The front-surface skin vertex nearest to `target` in (x, y).
fn snap(skin: &TriMesh, target: Vec2, side: Side) -> u32 {
    let ok = |p: Vec3| match side {
        Side::Any => true,
        Side::AboveSlit => p.y > mouth_slit_y(p.x),
        Side::BelowSlit => p.y < mouth_slit_y(p.x),
    };
    let near: Vec<(usize, Vec3)> = (skin.positions.iter().enumerate())
        .filter(|&(_, &p)| ok(p) && (p.truncate() - target).length() < 3.0)
        .map(|(i, &p)| (i, p))
        .collect();
    let front = near.iter().map(|(_, p)| p.z).fold(f32::MIN, f32::max);
    near.iter()
        .filter(|(_, p)| p.z > front - 3.0)
        .min_by(|a, b| {
            let da = (a.1.truncate() - target).length();
            let db = (b.1.truncate() - target).length();
            da.total_cmp(&db).then(a.0.cmp(&b.0))
        })
        .map(|&(i, _)| i as u32)
        .expect("the default head has skin near every key point")
}

/// Front-surface depth of the skin at (x, y), by sphere tracing the SDF from in front.
fn surface_z(x: f32, y: f32) -> f32 {
    let mut z = 140.0;
    for _ in 0..400 {
        let d = model::skin(Vec3::new(x, y, z));
        if d < 0.02 {
            break;
        }
        z -= d.max(0.05);
    }
    z
}

/// Level-2 controls P² (besides the key points) over brows, eyes, cheeks, nose, mouth, chin.
fn controls() -> Vec<Vec3> {
    let mut left: Vec<Vec2> = Vec::new();
    for x in [20.5, 25.0, 29.0, 38.0, 42.5, 45.5] {
        left.push(Vec2::new(x, brow_y(x)));
    }
    for x in [16.0, 26.0, 36.0, 48.0] {
        left.push(Vec2::new(x, brow_y(x) + 9.0));
    }
    for x in [12.0, 30.0, 48.0] {
        left.push(Vec2::new(x, brow_y(x) + 20.0));
    }
    for x in [21.0, 30.0, 40.0, 51.0] {
        left.push(Vec2::new(x, brow_y(x) - 6.5));
    }
    let eye = EYE_CENTER.truncate();
    for deg in [0.0f32, 180.0, 225.0, 270.0, 315.0] {
        let a = deg.to_radians();
        left.push(eye + Vec2::new(a.cos(), a.sin()) * 19.0);
    }
    left.extend([
        Vec2::new(40.0, -20.0),
        Vec2::new(52.0, -34.0),
        Vec2::new(38.0, -44.0),
        Vec2::new(48.0, -56.0),
        Vec2::new(28.0, -28.0),
        Vec2::new(58.0, -14.0),
    ]);
    left.extend([
        Vec2::new(12.0, -20.0),
        Vec2::new(18.0, -38.0),
        Vec2::new(9.0, -47.5),
    ]);
    let edge = MOUTH_SLIT_HALF_GAP + 0.3;
    for x in [6.0, 12.0, 18.0] {
        left.push(Vec2::new(x, mouth_slit_y(x) + edge));
        left.push(Vec2::new(x, mouth_slit_y(x) - edge));
    }
    left.extend([
        Vec2::new(8.0, -57.5),
        Vec2::new(16.0, -59.0),
        Vec2::new(8.0, -70.0),
        Vec2::new(16.0, -69.0),
        Vec2::new(31.0, -55.0),
        Vec2::new(32.0, -66.0),
        Vec2::new(28.0, -77.0),
        Vec2::new(14.0, -51.0),
        Vec2::new(12.0, -90.0),
        Vec2::new(24.0, -99.0),
    ]);
    let mut points: Vec<Vec2> = left.to_vec();
    points.extend(left.iter().map(|p| Vec2::new(-p.x, p.y)));
    points.extend([
        Vec2::new(0.0, -56.0),
        Vec2::new(0.0, -72.0),
        Vec2::new(0.0, -84.0),
        Vec2::new(0.0, -97.0),
        Vec2::new(0.0, -108.0),
    ]);
    points
        .iter()
        .map(|p| Vec3::new(p.x, p.y, surface_z(p.x, p.y)))
        .collect()
}

/// Fixed anchors: a rounded-rectangle ring round the face, and the rigid nose.
fn anchors() -> Vec<Vec3> {
    let mut out = Vec::new();
    let (centre, a, b) = (Vec2::new(0.0, MASK_CENTER_Y), 88.0f32, 118.0f32);
    for k in 0..RING_ANCHORS {
        let t = k as f32 / RING_ANCHORS as f32 * std::f32::consts::TAU;
        let (s, c) = t.sin_cos();
        // Superellipse of exponent 4: |x/a|⁴ + |y/b|⁴ = 1.
        let x = a * c.signum() * c.abs().sqrt();
        let y = b * s.signum() * s.abs().sqrt();
        let p = centre + Vec2::new(x, y);
        out.push(Vec3::new(p.x, p.y, 0.0));
    }
    // The nose bridge, tip and wings stay rigid (the wings would crinkle in a smile).
    for p in [
        Vec2::new(0.0, -8.0),
        Vec2::new(0.0, -33.0),
        Vec2::new(12.5, -40.0),
        Vec2::new(-12.5, -40.0),
    ] {
        out.push(Vec3::new(p.x, p.y, surface_z(p.x, p.y)));
    }
    for x in [-100.0, -50.0, 0.0, 50.0, 100.0] {
        out.push(Vec3::new(x, JAW_ANCHOR_Y, 0.0));
    }
    out
}

/// Anchors of the ring round the face (the first in [`anchors`]).
const RING_ANCHORS: usize = 32;

const MASK_CENTER_Y: f32 = -30.0;

/// SPEC §4 mask: 1 over the front of the face, falling to 0 toward ears, scalp, neck and the
/// back of the head (which shares the frontal projection and must not move).
pub fn deformation_mask(p: Vec3) -> f32 {
    let x = p.x.abs() / 76.0;
    let y = (p.y - MASK_CENTER_Y) / 104.0;
    let s = (x.powi(4) + y.powi(4)).powf(0.25);
    let region = 1.0 - smoothstep(0.72, 0.92, s);
    region * smoothstep(18.0, 38.0, p.z)
}

/// How much of the lid rotation a skin vertex follows for eye `side` (0 left, 1 right): 1 on
/// the upper lid (and the socket lining above the opening), fading across the lid crease and
/// toward the corners, 0 on the lower lid (SPEC §5).
pub fn lid_weight(p: Vec3, side: usize) -> f32 {
    if (side == 0) != (p.x > 0.0) {
        return 0.0;
    }
    let q = Vec3::new(p.x.abs(), p.y, p.z) - EYE_CENTER;
    let r = q.length();
    let radial = 1.0 - smoothstep(LID_OUTER_RADIUS + 0.5, LID_OUTER_RADIUS + 6.0, r);
    let front = smoothstep(-6.0, 0.0, q.z);
    let u = q.x;
    let vertical = match (upper_lid_y(u), lower_lid_y(u)) {
        (Some(hi), Some(lo)) => smoothstep(lo, hi, q.y),
        _ => smoothstep(canthal_tilt(u) - 1.0, canthal_tilt(u) + 1.0, q.y),
    };
    let lateral = smoothstep(EYE_OUTER_CORNER + 2.5, EYE_OUTER_CORNER - 1.5, u)
        * smoothstep(EYE_INNER_CORNER - 2.5, EYE_INNER_CORNER + 1.5, u);
    radial * front * vertical * lateral
}

/// The default head's DFFD regions, in rig order.
pub const REGION_NAMES: [&str; REGIONS] = ["upper", "lower_lip", "jaw", "cheeks"];
const REGIONS: usize = 4;
/// Key points of each region: the upper face has brows, corners and the upper lip; the lower
/// lip only the corners and the lower lip, so the lips part without dragging each other; the
/// chin, jaw and lower teeth only the lower lip (a jaw drop, not pulled up by a smile); the
/// cheeks only the mouth corners (AU6 with AU12).
const REGION_KEYS: [&[usize]; REGIONS] = [&[0, 1, 2, 3, 4, 5, 6, 7, 8], &[6, 7, 9], &[9], &[6, 7]];

/// Anchors below the chin that only the lower region uses: far enough down that the chin
/// follows the lower lip as a jaw would, not pinned by the face ring.
const JAW_ANCHOR_Y: f32 = -215.0;

/// Regions over `controls` and `anchors` (as [`controls`] and [`anchors`] return them) with
/// per-vertex weights. A control belongs to each region that has weight at its position.
fn regions(
    controls: &[Vec3],
    anchors: &[Vec3],
    weights: [Vec<f64>; REGIONS],
) -> Vec<crate::rig::file::RegionFile> {
    let ring = |i: &usize| *i < RING_ANCHORS;
    weights
        .into_iter()
        .enumerate()
        .map(|(r, weights)| {
            let members: Vec<u32> = (0..controls.len())
                .filter(|&c| region_weights(controls[c])[r] > 0.0)
                .map(|c| c as u32)
                .collect();
            let anchor_ids: Vec<u32> = (0..anchors.len())
                .filter(|i| match r {
                    // Lower lip and jaw: the ring above the mouth (toward the jaw joints) and
                    // the anchors far below the chin, so the chin follows like a jaw.
                    1 | 2 => (ring(i) && anchors[*i].y > -35.0) || anchors[*i].y == JAW_ANCHOR_Y,
                    // The cheeks: the ring alone, so they follow the corners strongly.
                    3 => ring(i),
                    _ => anchors[*i].y != JAW_ANCHOR_Y,
                })
                .map(|i| i as u32)
                .collect();
            crate::rig::file::RegionFile {
                name: REGION_NAMES[r].into(),
                key_points: REGION_KEYS[r]
                    .iter()
                    .map(|&k| KEY_POINT_NAMES[k].to_string())
                    .collect(),
                controls: members,
                anchors: anchor_ids,
                weights,
            }
        })
        .collect()
}

/// Weights of the upper, lower and cheek regions at rest position `p`, in thousandths so that
/// they sum to exactly 1 as written.
pub fn region_weights(p: Vec3) -> [f64; REGIONS] {
    let q = Vec3::new(p.x.abs(), p.y, p.z);
    let lower = lower_weight(q);
    let jaw = (lower * jaw_weight(q) * 1000.0).round();
    let lip = (lower * 1000.0).round() - jaw;
    let cheek = ((cheek_weight(q) * (1.0 - lower)) * 1000.0).round();
    let upper = 1000.0 - lip - jaw - cheek;
    [upper, lip, jaw, cheek].map(|w| f64::from(w) / 1000.0)
}

/// Share of the jaw within the lower face: none on the lower lip, all from the chin down, and
/// all of it inside the mouth 16 mm past the lips (floor, cavity walls).
fn jaw_weight(q: Vec3) -> f32 {
    let below = mouth_slit_y(q.x.min(MOUTH_HALF_WIDTH)) - q.y;
    let depth = (LIP_INNER_Z - q.z).max(0.0);
    // Deep enough that the mouth corners (just behind the lips' inner plane) keep none.
    smoothstep(7.0, 24.0, below).max(smoothstep(6.0, 16.0, depth))
}

/// 0 → 1 across a parting line: `s` is the signed distance past the line (> 0 on the far
/// side) and `h` the half-width of the blend.
fn across(s: f32, h: f32) -> f32 {
    smoothstep(-h, h, s)
}

/// Share of the lower lip and jaw: a step across the lip slit between the corners (the lips
/// are separate sheets there), blending more widely beyond the corners and deeper in the
/// mouth, so the skin and the mouth interior stay whole.
fn lower_weight(q: Vec3) -> f32 {
    let below = mouth_slit_y(q.x.min(MOUTH_HALF_WIDTH)) - q.y;
    let beyond = (q.x - (MOUTH_HALF_WIDTH - 1.0)).max(0.0);
    let depth = (LIP_INNER_Z - q.z).max(0.0);
    across(below, 0.6 + 1.4 * beyond + 0.5 * depth)
}

/// Depth behind which the lip slit gives way to the mouth cavity (the carved cavity's front).
const LIP_INNER_Z: f32 = MOUTH_CAVITY_CENTER.z + MOUTH_CAVITY_RADII.z;

/// Share of the cheek region: the cheek apple and the lower lid, lateral of the nasolabial
/// line and below the eye's opening (which parts it from the upper lid like the lip slit).
fn cheek_weight(q: Vec3) -> f32 {
    if q.z < 30.0 {
        return 0.0;
    }
    let e = ((q.x - 37.0) / 23.0).hypot((q.y + 22.0) / 27.0);
    let apple = 1.0 - smoothstep(0.5, 1.0, e);
    // Below the line joining the eye corners; a step inside the opening, wider beyond.
    let u = q.x - EYE_CENTER.x;
    let below = canthal_tilt(u) + EYE_CENTER.y - q.y;
    let beyond = (EYE_INNER_CORNER - u).max(u - EYE_OUTER_CORNER).max(0.0);
    let under_eye = across(below, 0.5 + 0.6 * beyond);
    // Lateral of the nasolabial line, from beside the nose wing to past the mouth corner.
    let (a, b) = (Vec2::new(17.0, -38.0), Vec2::new(31.0, -74.0));
    let n = (b - a).perp().normalize();
    let lateral = (Vec2::new(q.x, q.y) - a).dot(n);
    apple * under_eye * across(lateral - 3.0, 3.5)
}

/// Where the default head's skin folds when compressed (rig data, docs/head.md "Wrinkles"):
/// vertical furrows between the brows (AU4), crow's feet and the crease under the lower lid (AU6), the nasolabial fold (AU12, AU10) and
/// lines across the nose bridge (AU9). 0 elsewhere, so smooth skin never darkens.
pub fn wrinkle_lines(p: Vec3) -> f32 {
    let q = Vec3::new(p.x.abs(), p.y, p.z);
    if q.z < 40.0 {
        return 0.0;
    }
    let line = |d: f32, half_width: f32| (-(d / half_width).powi(2)).exp();
    let band = |v: f32, lo: f32, hi: f32, soft: f32| {
        smoothstep(lo - soft, lo, v) * (1.0 - smoothstep(hi, hi + soft, v))
    };
    // Two furrows beside the midline between the inner brow ends.
    let furrows = line(q.x - 4.5, 1.3) * band(q.y, 7.0, 22.0, 4.0);
    // (No forehead lines: the forehead's vertices are too sparse to draw lines with.)
    // Crow's feet: rays fanning out from the outer eye corner.
    let corner = Vec2::new(EYE_CENTER.x + EYE_OUTER_CORNER + 2.0, EYE_CENTER.y);
    let r = Vec2::new(q.x, q.y) - corner;
    let rays = (0.5 + 0.5 * (r.y.atan2(r.x) * 9.0).cos()).powi(4);
    let crows = 0.35 * rays * band(r.length(), 4.0, 14.0, 3.0) * smoothstep(-2.0, 2.0, r.x);
    // The crease a few millimetres under the lower lid.
    let lid_crease =
        lower_lid_y(q.x - EYE_CENTER.x).map_or(0.0, |y| line(q.y - (EYE_CENTER.y + y - 5.5), 1.1));
    // The nasolabial fold, from beside the nose wing to past the mouth corner.
    let (a, b) = (Vec2::new(16.0, -38.0), Vec2::new(30.0, -72.0));
    let t = ((Vec2::new(q.x, q.y) - a).dot(b - a) / (b - a).length_squared()).clamp(0.0, 1.0);
    let nasolabial =
        line((Vec2::new(q.x, q.y) - (a + (b - a) * t)).length(), 1.6) * smoothstep(0.0, 0.15, t);
    // Lines across the bridge of the nose.
    let bridge = (0.5 + 0.5 * (std::f32::consts::TAU * (q.y + 2.0) / 5.0).cos()).powi(4)
        * band(q.y, -8.0, 6.0, 3.0)
        * band(q.x, 3.0, 12.0, 2.0);
    let lines = furrows
        .max(crows)
        .max(lid_crease)
        .max(nasolabial)
        .max(bridge)
        .min(1.0);
    // Not on the upper lids: closing a lid squeezes the skin it turns, which is not a fold.
    lines * (1.0 - lid_weight(p, 0).max(lid_weight(p, 1)))
}
