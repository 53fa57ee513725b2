//! The default head's shape as one signed-distance function, in millimetres.
//!
//! Proportions follow docs/face-facts.md: eyes at half the head height, facial thirds, 63 mm between
//! the pupils, eyes 10–15 mm behind the brow ridge, the nose tip 25 mm in front of the eye
//! corners, cheekbones the widest point in front of the ears. The head is mirror-symmetric, so
//! every feature is modelled on the face's left (+x) and evaluated at |x|.
//!
//! Two features are carved so the deformer can move them: the lid openings (the upper lid is a
//! shell concentric with the eyeball, so rotating it about the eye centre slides it over the
//! eye, SPEC §5) and the mouth slit (upper and lower lip are separate sheets joined only at the
//! corners, so moving the lower lip apart opens the mouth).

use super::sdf::{
    capsule, ellipsoid, ellipsoid_rotated, smax, smin, smoothstep, sphere, ssub, tapered_capsule,
};
use glam::{Vec2, Vec3};

/// Left eye centre (the right eye mirrors it); the eyeball rotates about this point.
pub const EYE_CENTER: Vec3 = Vec3::new(31.5, 0.0, 64.0);
/// Eyeball radius (24 mm diameter).
pub const EYE_RADIUS: f32 = 12.0;
/// Radius of the socket cavity the eyeball sits in: the inside of the lids.
pub const LID_INNER_RADIUS: f32 = 12.5;
/// Outer radius of the lid shell.
pub const LID_OUTER_RADIUS: f32 = 14.9;
/// How much thinner the lower lid is than the upper (the closed upper lid lies in front of it).
pub const LOWER_LID_INSET: f32 = 1.1;
/// Eye opening: inner (medial) and outer corner offsets from the eye centre along x.
pub const EYE_INNER_CORNER: f32 = -14.0;
pub const EYE_OUTER_CORNER: f32 = 13.5;
/// Height of the upper and lower lid margin above / below the eye centre at their extremes.
pub const UPPER_LID_HEIGHT: f32 = 4.0;
pub const LOWER_LID_DEPTH: f32 = 4.7;

/// Mouth slit: half-width of the mouth (corner x), slit centre height, half gap.
pub const MOUTH_HALF_WIDTH: f32 = 24.0;
pub const MOUTH_SLIT_Y: f32 = -62.5;
pub const MOUTH_SLIT_HALF_GAP: f32 = 1.1;
/// Length (mm) over which the slit narrows toward each corner, to [`MOUTH_SLIT_CORNER_SHARE`]
/// of its gap, so that the lips meet in a point: a full-height rounded end showed as a dark
/// notch (the lips' shaded inner walls) wherever the lips parted.
const MOUTH_SLIT_TAPER: f32 = 8.0;
/// The slit's height at the corners, as a share of its full height.
const MOUTH_SLIT_CORNER_SHARE: f32 = 0.2;
/// Half the slit's height at the corner, which its rounded end takes as radius: what
/// [`mouth_slit_half_gap`] gives there, written with the same operations (the narrowing is
/// exactly 1 at the corner) so that the generated head keeps its bytes.
const MOUTH_SLIT_END_HALF_GAP: f32 = MOUTH_SLIT_HALF_GAP * (1.0 - (1.0 - MOUTH_SLIT_CORNER_SHARE));
/// Back of the slit: it cuts through the lips into the mouth cavity behind.
pub const MOUTH_SLIT_BACK_Z: f32 = 63.0;
/// Mouth cavity inside the lips (an ellipsoid carved from the head). It reaches from just
/// behind the lips (z ≈ 84) back past the molars and is tall (y −83 … −45) so the jaw can drop
/// and the teeth and tongue fit inside it.
pub const MOUTH_CAVITY_CENTER: Vec3 = Vec3::new(0.0, -64.0, 58.0);
pub const MOUTH_CAVITY_RADII: Vec3 = Vec3::new(30.0, 19.0, 26.0);
/// Height that splits the mouth into the skull's half (upper teeth, the cavity's roof) and the
/// jaw's half (lower teeth, tongue, the cavity's floor): the slit line at the midline.
pub const JAW_SPLIT_Y: f32 = MOUTH_SLIT_Y;

/// A dental arch: the teeth's centre line runs on the half-ellipse
/// x = `half_width`·sin θ, z = `back_z` + `depth`·cos θ (θ = 0 at the midline, ±90° at the
/// last molars), the teeth's biting edges at height `edge_y`.
#[derive(Clone, Copy, Debug)]
pub struct DentalArch {
    pub half_width: f32,
    pub depth: f32,
    pub back_z: f32,
    pub edge_y: f32,
}

/// Upper teeth (fixed to the skull): the incisors' edges 1.5 mm below the slit line, their
/// front faces 1.5 mm behind the inside of the upper lip; molars 42 mm apart.
pub const UPPER_ARCH: DentalArch = DentalArch {
    half_width: 21.0,
    depth: 31.5,
    back_z: 48.0,
    edge_y: MOUTH_SLIT_Y - 1.5,
};
/// Lower teeth (move with the jaw): just behind the upper incisors, their edges 2 mm above the
/// upper ones (overbite).
pub const LOWER_ARCH: DentalArch = DentalArch {
    half_width: 19.5,
    depth: 29.0,
    back_z: 47.5,
    edge_y: MOUTH_SLIT_Y + 0.5,
};
/// Tongue (moves with the jaw): a flattened ellipsoid lying in the lower arch, its top at
/// about the lower teeth's gum line, its tip behind the lower incisors.
pub const TONGUE_CENTER: Vec3 = Vec3::new(0.0, -71.5, 54.5);
pub const TONGUE_RADII: Vec3 = Vec3::new(15.0, 6.0, 18.0);

/// Neck cut plane (the mesh is closed by a flat cap here, hidden below the frame).
pub const NECK_BOTTOM_Y: f32 = -174.6;

/// Bounds of the modelled volume (the mesher samples a little beyond them).
pub const BOUNDS_MIN: Vec3 = Vec3::new(-124.0, -178.0, -118.0);
pub const BOUNDS_MAX: Vec3 = Vec3::new(124.0, 134.0, 108.0);

/// Centre line of the mouth slit at horizontal offset `x` (it sags toward the corners).
pub fn mouth_slit_y(x: f32) -> f32 {
    let t = (x / MOUTH_HALF_WIDTH).clamp(-1.0, 1.0);
    MOUTH_SLIT_Y - 1.4 * t * t
}

/// Height of the upper lid margin above the eye centre at lateral offset `u` (u > 0 lateral),
/// or `None` outside the opening. The peak sits slightly medial, as in real lids.
pub fn upper_lid_y(u: f32) -> Option<f32> {
    lid_curve(u, -2.0, UPPER_LID_HEIGHT, 0.65).map(|h| h + canthal_tilt(u))
}

/// Depth of the lower lid margin (negative y) at lateral offset `u`, or `None` outside.
pub fn lower_lid_y(u: f32) -> Option<f32> {
    lid_curve(u, 2.5, LOWER_LID_DEPTH, 0.8).map(|h| canthal_tilt(u) - h)
}

/// The outer corner sits about 2 mm above the inner one.
pub fn canthal_tilt(u: f32) -> f32 {
    0.07 * (u - EYE_INNER_CORNER) - 1.0
}

fn lid_curve(u: f32, peak_u: f32, height: f32, power: f32) -> Option<f32> {
    if u <= EYE_INNER_CORNER || u >= EYE_OUTER_CORNER {
        return None;
    }
    let t = if u < peak_u {
        (u - peak_u) / (peak_u - EYE_INNER_CORNER)
    } else {
        (u - peak_u) / (EYE_OUTER_CORNER - peak_u)
    };
    Some(height * (1.0 - t * t).powf(power))
}

/// Signed distance (2D, in the eye's frontal plane) to the lid opening; negative inside.
fn lid_opening_2d(u: f32, y: f32) -> f32 {
    let out = |u: f32| u.min(EYE_OUTER_CORNER) - u.max(EYE_INNER_CORNER);
    match (upper_lid_y(u), lower_lid_y(u)) {
        (Some(top), Some(bottom)) => {
            // Divide by the slope so the value stays a distance bound near the corners.
            let slope = |f: fn(f32) -> Option<f32>| {
                let a = f(u - 0.25).unwrap_or(0.0);
                let b = f(u + 0.25).unwrap_or(0.0);
                ((b - a) / 0.5).abs()
            };
            let d_top = (y - top) / (1.0 + slope(upper_lid_y).powi(2)).sqrt();
            let d_bottom = (bottom - y) / (1.0 + slope(lower_lid_y).powi(2)).sqrt();
            // Rounded ends: the lids meet at blunt corners, not in a knife-thin slot.
            smax(d_top, d_bottom, 1.6)
        }
        _ => -out(u) + (y - canthal_tilt(u)).abs(),
    }
}

/// The whole skin surface: head, face, ears and neck, with lids and mouth carved.
pub fn skin(p: Vec3) -> f32 {
    let q = Vec3::new(p.x.abs(), p.y, p.z);
    let mut d = cranium(q);
    d = smin(d, lower_face(q), 14.0);
    d = smin(d, cheekbones(q), 22.0);
    d = smin(d, jaw(q), 20.0);
    d = smin(d, cheeks(q), 16.0);
    d = smin(d, neck(q), 7.0);
    d = smin(d, shoulders(q), 34.0);
    // Hair: a layer over the scalp ending at the hairline with a small step.
    d = smin(d, hair(q), 1.5);
    // Small features are skipped where a bounding sphere shows they cannot change the value;
    // that keeps meshing fast enough for a debug-build test.
    let face = Vec3::new(0.0, -20.0, 70.0);
    if beyond(q, face, 130.0, d, 16.0) {
        return smax(d, NECK_BOTTOM_Y - p.y, 4.0);
    }
    d = smin(d, brow_ridge(q), 10.0);
    d = ssub(d, temple(q), 14.0);
    let eye = near(q, EYE_CENTER, 40.0, d);
    if eye {
        d = ssub(d, eye_socket(q), 6.0);
    }
    let nose_zone = near(q, Vec3::new(0.0, -18.0, 88.0), 44.0, d);
    if nose_zone {
        d = smin(d, nose(q), 7.0);
    }
    let mouth = near(q, Vec3::new(0.0, -66.0, 72.0), 52.0, d);
    if mouth {
        d = smin(d, muzzle(q), 8.0);
        d = smin(d, chin(q), 20.0);
        d = smin(d, lips(q), 2.5);
    }
    if eye {
        // A wide blend so the shell melts into the socket, brow and cheek instead of sitting
        // in it like goggles; then the crease above the upper lid.
        d = smin(d, lid_shell(q), 10.0);
        d = ssub(d, lid_crease(q), 1.2);
    }
    if near(q, Vec3::new(74.0, -10.0, -4.0), 42.0, d) {
        d = smin(d, ear(q), 3.0);
    }
    // Carvings that must stay sharp.
    if nose_zone {
        d = ssub(d, nostrils(q), 1.5);
    }
    if eye {
        d = d.max(-sphere(q, EYE_CENTER, LID_INNER_RADIUS));
        d = d.max(-lid_opening(q));
    }
    if mouth {
        d = d.max(-mouth_slit(q));
        d = d.max(-ellipsoid(q, MOUTH_CAVITY_CENTER, MOUTH_CAVITY_RADII));
    }
    smax(d, NECK_BOTTOM_Y - p.y, 4.0)
}

/// Whether a feature bounded by the sphere (`c`, `r`) can matter at `q`, where the distance
/// so far is `d` and the feature blends over at most 16 mm.
fn near(q: Vec3, c: Vec3, r: f32, d: f32) -> bool {
    !beyond(q, c, r, d, 16.0)
}

fn beyond(q: Vec3, c: Vec3, r: f32, d: f32, blend: f32) -> bool {
    let outside = (q - c).length() - r;
    // Neither adds (outside > d + blend) nor carves (outside > blend - d) anything here.
    outside > (d + blend).max(blend - d)
}

fn cranium(q: Vec3) -> f32 {
    let main = ellipsoid(q, Vec3::new(0.0, 30.0, -10.0), Vec3::new(69.0, 88.0, 97.0));
    let parietal = ellipsoid(q, Vec3::new(0.0, 38.0, -28.0), Vec3::new(74.0, 80.0, 80.0));
    smin(main, parietal, 20.0)
}

/// Azimuth of `q` about the head's vertical axis: 0 at the face, π at the back.
pub fn hair_azimuth(q: Vec3) -> f32 {
    q.x.abs().atan2(q.z + 10.0)
}

/// Height of the hairline at `azimuth` ([`hair_azimuth`]), from the forehead round to the nape.
pub fn hairline_y(azimuth: f32) -> f32 {
    const LINE: [(f32, f32); 9] = [
        (0.0, 78.0),
        (0.35, 75.0),
        (0.62, 66.0),
        (0.80, 56.0),
        (1.0, 40.0),
        (1.2, 24.0),
        (1.55, 24.0),
        (2.1, -20.0),
        (std::f32::consts::PI, -48.0),
    ];
    let mut line = LINE[LINE.len() - 1].1;
    for w in LINE.windows(2) {
        if azimuth >= w[0].0 && azimuth <= w[1].0 {
            let t = (azimuth - w[0].0) / (w[1].0 - w[0].0);
            line = w[0].1 + (w[1].1 - w[0].1) * t;
        }
    }
    line
}

/// Short hair: the cranium grown by a few millimetres (fuller on top and at the front, a
/// little swept), cut at the hairline.
fn hair(q: Vec3) -> f32 {
    let line = hairline_y(hair_azimuth(q));
    let top = smoothstep(40.0, 110.0, q.y);
    let front = smoothstep(20.0, 80.0, q.z) * top;
    // Soft strands combed back: shallow ridges across the top.
    let strands = 0.35 * (q.x * 0.55 + 0.02 * q.z).sin() * top;
    // Thin at the hairline, full over the crown and the front (a soft swept-up fringe).
    let edge = 0.15 + 0.85 * smoothstep(line, line + 14.0, q.y);
    let thickness = (3.0 + 5.0 * top + 3.0 * front) * edge + strands;
    let shell = cranium(q) - thickness;
    smax(shell, line - q.y, 2.0)
}

fn temple(q: Vec3) -> f32 {
    ellipsoid(q, Vec3::new(80.0, 20.0, 42.0), Vec3::new(11.0, 22.0, 22.0))
}

fn lower_face(q: Vec3) -> f32 {
    let midface = ellipsoid(q, Vec3::new(0.0, -28.0, 38.0), Vec3::new(56.0, 44.0, 47.0));
    // The mandible narrows toward the chin: an ellipsoid sampled in x-stretched space.
    let taper = 1.0 - 0.22 * smoothstep(-50.0, -110.0, q.y);
    let squeezed = Vec3::new(q.x / taper, q.y, q.z);
    let mandible = ellipsoid(
        squeezed,
        Vec3::new(0.0, -70.0, 26.0),
        Vec3::new(50.0, 38.0, 53.0),
    ) * taper;
    smin(midface, mandible, 26.0)
}

fn cheekbones(q: Vec3) -> f32 {
    let body = ellipsoid_rotated(
        q,
        Vec3::new(46.0, -8.0, 50.0),
        Vec3::new(22.0, 13.0, 20.0),
        0.15,
        0.55,
    );
    // The zygomatic arch runs back to the ear, filling the hollow between cheekbone and ramus.
    let arch = tapered_capsule(
        q,
        Vec3::new(54.0, -8.0, 38.0),
        Vec3::new(64.0, -12.0, 6.0),
        8.0,
        6.0,
    );
    // Soft tissue under the arch, in front of the ramus: without it the side of the face
    // shows a dark hollow in three-quarter view.
    let filler = ellipsoid(q, Vec3::new(58.0, -20.0, 22.0), Vec3::new(9.0, 16.0, 18.0));
    smin(smin(body, arch, 10.0), filler, 10.0)
}

/// Soft cheeks below the cheekbones and beside the mouth (not gaunt).
fn cheeks(q: Vec3) -> f32 {
    let buccal = ellipsoid_rotated(
        q,
        Vec3::new(39.0, -36.0, 52.0),
        Vec3::new(18.0, 20.0, 17.0),
        0.0,
        0.45,
    );
    // The masseter widens the back of the cheek toward the jaw angle.
    let masseter = ellipsoid(q, Vec3::new(48.0, -60.0, 20.0), Vec3::new(10.0, 25.0, 20.0));
    smin(buccal, masseter, 14.0)
}

/// The top of the trapezius and the shoulders: the neck widens into a bust at the bottom of
/// the frame so the head does not float.
fn shoulders(q: Vec3) -> f32 {
    let slope = ellipsoid(
        q,
        Vec3::new(0.0, -250.0, -25.0),
        Vec3::new(190.0, 90.0, 80.0),
    );
    let chest = ellipsoid(q, Vec3::new(0.0, -252.0, 8.0), Vec3::new(130.0, 80.0, 68.0));
    smin(slope, chest, 20.0)
}

fn jaw(q: Vec3) -> f32 {
    // The ramus rises from the jaw angle to below the ear; the mandible body is in
    // `lower_face`. The lower border is one smooth line from the jaw angle to the chin, so the
    // jaw reads as one bone in three-quarter view (no jowl or step between angle and chin).
    let gonion = Vec3::new(50.0, -84.0, 8.0);
    let ramus = capsule(q, Vec3::new(56.0, -30.0, -4.0), gonion, 8.5);
    let border = polyline(
        q,
        &[
            gonion,
            Vec3::new(38.0, -96.0, 40.0),
            Vec3::new(15.0, -104.0, 67.0),
            Vec3::new(0.0, -105.0, 74.0),
        ],
        &[8.5, 8.0, 7.5, 7.5],
    );
    smin(ramus, border, 8.0)
}

fn chin(q: Vec3) -> f32 {
    ellipsoid(q, Vec3::new(0.0, -95.0, 75.0), Vec3::new(24.0, 13.0, 10.0))
}

fn neck(q: Vec3) -> f32 {
    // Slimmer side to side than front to back: sampled in x-stretched space.
    let slim = Vec3::new(q.x * 1.14, q.y, q.z);
    let shaft = tapered_capsule(
        slim,
        Vec3::new(0.0, -200.0, -24.0),
        Vec3::new(0.0, -70.0, -14.0),
        60.0,
        52.0,
    ) / 1.07;
    // The throat: a slight forward fullness below the chin.
    let throat = capsule(
        q,
        Vec3::new(0.0, -180.0, 12.0),
        Vec3::new(0.0, -120.0, 16.0),
        24.0,
    );
    smin(shaft, throat, 12.0)
}

fn brow_ridge(q: Vec3) -> f32 {
    let a = Vec3::new(0.0, 14.0, 85.0);
    let b = Vec3::new(20.0, 18.5, 83.0);
    let c = Vec3::new(40.0, 16.0, 73.0);
    let e = Vec3::new(53.0, 6.0, 58.0);
    let d = capsule(q, a, b, 7.5).min(capsule(q, b, c, 7.0));
    smin(d, capsule(q, c, e, 6.0), 4.0)
}

fn eye_socket(q: Vec3) -> f32 {
    // Shallow: the socket only has to make room round the lids, not a rim round them.
    ellipsoid_rotated(
        q,
        EYE_CENTER + Vec3::new(0.0, 1.0, 14.0),
        Vec3::new(19.0, 13.0, 8.5),
        0.0,
        0.25,
    )
}

/// The lids: a shell concentric with the eyeball, visible in front of it. Below the opening's
/// middle the shell is [`LOWER_LID_INSET`] thinner, so the closed upper lid (which slides on
/// the outer sphere) passes in front of the lower lid instead of lying on the same surface.
fn lid_shell(q: Vec3) -> f32 {
    let local = q - EYE_CENTER;
    let inset = LOWER_LID_INSET
        * smoothstep(
            canthal_tilt(local.x) - 1.0,
            canthal_tilt(local.x) - 4.0,
            local.y,
        );
    let shell = local.length() - (LID_OUTER_RADIUS - inset);
    // Keep the shell to the front of the eye so it only forms lids.
    shell.max(EYE_CENTER.z - 2.0 - q.z)
}

/// The upper lid crease: a shallow groove on the lid shell a few millimetres above the margin.
fn lid_crease(q: Vec3) -> f32 {
    let r = LID_OUTER_RADIUS + 0.9;
    let point = |u: f32| {
        let y = upper_lid_y(u).unwrap_or(canthal_tilt(u)) + 4.2 - 0.02 * u * u;
        let z = (r * r - u * u - y * y).max(0.0).sqrt();
        EYE_CENTER + Vec3::new(u, y, z)
    };
    let us = [-12.0, -7.0, -1.5, 4.0, 9.0, 12.5];
    let pts: Vec<Vec3> = us.iter().map(|&u| point(u)).collect();
    polyline(q, &pts, &[0.5, 1.0, 1.15, 1.15, 1.0, 0.5])
}

fn lid_opening(q: Vec3) -> f32 {
    let local = q - EYE_CENTER;
    let d2 = lid_opening_2d(local.x, local.y) - 0.4;
    d2.max(3.0 - local.z)
}

fn nose(q: Vec3) -> f32 {
    // Narrow the bridge side to side by sampling it in x-stretched space.
    let narrow = Vec3::new(q.x * 1.35, q.y, q.z);
    let bridge = tapered_capsule(
        narrow,
        Vec3::new(0.0, 10.0, 81.0),
        Vec3::new(0.0, -30.0, 98.0),
        5.5,
        7.0,
    ) / 1.35;
    let tip = ellipsoid(q, Vec3::new(0.0, -33.0, 96.0), Vec3::new(8.5, 8.0, 8.0));
    let ala = ellipsoid_rotated(
        q,
        Vec3::new(11.0, -39.5, 86.0),
        Vec3::new(5.0, 5.0, 7.5),
        0.0,
        0.5,
    );
    let columella = capsule(
        q,
        Vec3::new(0.0, -40.0, 94.0),
        Vec3::new(0.0, -44.5, 86.0),
        3.6,
    );
    let d = smin(bridge, tip, 6.0);
    let d = smin(d, ala, 7.0);
    smin(d, columella, 3.0)
}

fn nostrils(q: Vec3) -> f32 {
    ellipsoid_rotated(
        q,
        Vec3::new(6.8, -44.0, 89.0),
        Vec3::new(3.0, 2.2, 5.0),
        -0.5,
        0.3,
    )
}

fn muzzle(q: Vec3) -> f32 {
    ellipsoid(q, Vec3::new(0.0, -62.0, 66.0), Vec3::new(33.0, 25.0, 23.0))
}

/// Lips with a cupid's bow, a philtrum and a fuller lower lip.
fn lips(q: Vec3) -> f32 {
    let upper = polyline(
        q,
        &[
            Vec3::new(0.0, -58.6, 92.0),
            Vec3::new(3.5, -57.8, 91.4),
            Vec3::new(12.0, -59.4, 88.0),
            Vec3::new(20.0, -61.8, 82.0),
            Vec3::new(MOUTH_HALF_WIDTH, -63.5, 76.0),
        ],
        &[4.0, 4.0, 3.6, 3.0, 2.0],
    );
    let lower = polyline(
        q,
        &[
            Vec3::new(0.0, -67.5, 89.5),
            Vec3::new(10.0, -67.0, 87.5),
            Vec3::new(18.0, -65.5, 82.5),
            Vec3::new(MOUTH_HALF_WIDTH - 1.0, -64.0, 76.0),
        ],
        &[5.2, 4.8, 3.8, 2.2],
    );
    let philtrum = capsule(
        q,
        Vec3::new(3.6, -56.0, 90.5),
        Vec3::new(2.6, -46.0, 88.0),
        1.4,
    );
    smin(smin(upper, lower, 1.5), philtrum, 2.5)
}

/// Half the slit's height at horizontal offset `x` (full, then narrowing toward the corner).
fn mouth_slit_half_gap(x: f32) -> f32 {
    let narrowing = smoothstep(MOUTH_HALF_WIDTH - MOUTH_SLIT_TAPER, MOUTH_HALF_WIDTH, x);
    MOUTH_SLIT_HALF_GAP * (1.0 - (1.0 - MOUTH_SLIT_CORNER_SHARE) * narrowing)
}

fn mouth_slit(q: Vec3) -> f32 {
    // The gap changes by at most 0.17 mm per mm, so this stays a distance bound.
    let band = (q.y - mouth_slit_y(q.x)).abs() - mouth_slit_half_gap(q.x);
    // Round the slit's ends so the lips join smoothly at the corners.
    let end = Vec2::new(
        q.x - (MOUTH_HALF_WIDTH - MOUTH_SLIT_END_HALF_GAP),
        band.max(0.0),
    );
    let ends = if q.x > MOUTH_HALF_WIDTH - MOUTH_SLIT_END_HALF_GAP {
        end.length() - MOUTH_SLIT_END_HALF_GAP
    } else {
        band
    };
    ends.max(MOUTH_SLIT_BACK_Z - q.z)
}

fn ear(q: Vec3) -> f32 {
    let c = Vec3::new(76.0, -10.0, -4.0);
    let shell = ellipsoid_rotated(q, c, Vec3::new(4.5, 31.0, 17.0), -0.25, -0.35);
    let lobe_base = smin(
        shell,
        ellipsoid(q, Vec3::new(71.0, -8.0, -2.0), Vec3::new(6.0, 18.0, 10.0)),
        4.0,
    );
    let concha = ellipsoid_rotated(
        q,
        c + Vec3::new(3.5, -2.0, 1.0),
        Vec3::new(3.0, 15.0, 9.0),
        -0.25,
        -0.35,
    );
    // The ear only exists beside the head: fade it out toward the midline.
    let side = smoothstep(60.0, 66.0, q.x);
    ssub(lobe_base, concha, 1.5) + (1.0 - side) * 10.0
}

/// Union of capsules along a polyline with per-point radii.
fn polyline(q: Vec3, points: &[Vec3], radii: &[f32]) -> f32 {
    points
        .windows(2)
        .zip(radii.windows(2))
        .map(|(p, r)| tapered_capsule(q, p[0], p[1], r[0], r[1]))
        .fold(f32::INFINITY, f32::min)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_slit_narrows_to_its_end_radius_at_the_corner() {
        assert_eq!(mouth_slit_half_gap(0.0), MOUTH_SLIT_HALF_GAP);
        assert_eq!(
            mouth_slit_half_gap(MOUTH_HALF_WIDTH),
            MOUTH_SLIT_END_HALF_GAP
        );
        let xs = (0..=48).map(|i| i as f32 * 0.5);
        let gaps: Vec<f32> = xs.map(mouth_slit_half_gap).collect();
        assert!(gaps.windows(2).all(|w| w[1] <= w[0]), "{gaps:?}");
        assert!((MOUTH_SLIT_END_HALF_GAP - 0.2 * MOUTH_SLIT_HALF_GAP).abs() < 1e-6);
    }
}
