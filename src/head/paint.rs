//! Vertex colours of the default head, as functions of rest position (sRGB, 0–1).
//!
//! Colour is painted on the skin's own vertices, so brows, lash lines and lips move with every
//! deformation. The brows are strong and dark because brow motion is half of what the
//! expressions say (FACE-FACTS "what makes a synthetic face read as a face").

use super::model::{
    hair_azimuth, hairline_y, lower_lid_y, mouth_slit_y, upper_lid_y, EYE_CENTER, LID_INNER_RADIUS,
    LID_OUTER_RADIUS, MOUTH_CAVITY_CENTER, MOUTH_CAVITY_RADII, MOUTH_HALF_WIDTH,
    MOUTH_SLIT_HALF_GAP,
};
use super::sdf::{ellipsoid, smoothstep};
use glam::{Vec2, Vec3};

const SKIN: [f32; 3] = [0.86, 0.66, 0.54];
const SKIN_WARM: [f32; 3] = [0.87, 0.58, 0.50];
const BROW: [f32; 3] = [0.17, 0.11, 0.08];
const HAIR: [f32; 3] = [0.21, 0.14, 0.10];
const LIP: [f32; 3] = [0.72, 0.38, 0.36];
const MOUTH_INSIDE: [f32; 3] = [0.30, 0.09, 0.09];
const LASH: [f32; 3] = [0.10, 0.07, 0.06];
const LID_INSIDE: [f32; 3] = [0.55, 0.30, 0.28];

/// Brow centre line on the face's left: inner end, peak, tail (x, y) and half-thicknesses.
pub const BROW_LINE: [(Vec2, f32); 4] = [
    (Vec2::new(15.5, 19.5), 3.6),
    (Vec2::new(26.0, 23.0), 3.0),
    (Vec2::new(36.0, 24.5), 2.5),
    (Vec2::new(50.0, 19.0), 1.3),
];

/// Skin colour at rest position `p` (sRGB).
pub fn skin_color(p: Vec3) -> [f32; 3] {
    let q = Vec3::new(p.x.abs(), p.y, p.z);
    let mut c = SKIN;
    // Warmer cheeks, nose tip and ears: shading alone looks like plastic.
    let cheek = 1.0
        - smoothstep(
            8.0,
            26.0,
            (Vec2::new(q.x, q.y) - Vec2::new(40.0, -30.0)).length(),
        );
    let nose = 1.0
        - smoothstep(
            4.0,
            14.0,
            (Vec2::new(q.x, q.y) - Vec2::new(0.0, -34.0)).length(),
        );
    let ear = smoothstep(66.0, 74.0, q.x) * smoothstep(30.0, 0.0, q.z.abs());
    c = mix(
        c,
        SKIN_WARM,
        (0.55 * cheek + 0.45 * nose + 0.5 * ear).min(0.7),
    );
    c = mix(c, HAIR, hair(q));
    c = mix(c, BROW, brow(q));
    c = mix(c, LIP, lip(q));
    c = mix(c, LID_INSIDE, lid_inside(q));
    c = mix(c, LASH, lash(q));
    mix(c, MOUTH_INSIDE, mouth_inside(q))
}

fn mix(a: [f32; 3], b: [f32; 3], t: f32) -> [f32; 3] {
    [0, 1, 2].map(|i| a[i] + (b[i] - a[i]) * t)
}

/// Brow darkness: distance to the brow polyline in the frontal plane, on the front of the head.
fn brow(q: Vec3) -> f32 {
    if q.z < 40.0 {
        return 0.0;
    }
    let p = Vec2::new(q.x, q.y);
    let mut best = f32::INFINITY;
    for w in BROW_LINE.windows(2) {
        let (a, ra) = w[0];
        let (b, rb) = w[1];
        let ab = b - a;
        let t = ((p - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0);
        let d = (p - (a + ab * t)).length() - (ra + (rb - ra) * t);
        best = best.min(d);
    }
    // Soft inner end, crisp upper edge.
    let inner = smoothstep(12.5, 16.5, q.x);
    (1.0 - smoothstep(-0.6, 0.9, best)) * inner
}

/// Short hair over the scalp above the hairline ([`hairline_y`], where the modelled hair
/// volume ends).
fn hair(q: Vec3) -> f32 {
    let azimuth = hair_azimuth(q);
    let line = hairline_y(azimuth);
    // Sideburn in front of the ear.
    let sideburn =
        smoothstep(1.0, 0.6, (azimuth - 1.22).abs() / 0.07) * smoothstep(-8.0, -2.0, q.y);
    let scalp = smoothstep(line - 2.0, line + 3.0, q.y);
    scalp.max(sideburn) * 0.95
}

/// Lip red: within the lip band around the slit, front of the mouth.
fn lip(q: Vec3) -> f32 {
    let x = q.x;
    if x > MOUTH_HALF_WIDTH + 2.0 || q.z < 66.0 {
        return 0.0;
    }
    let y = q.y - mouth_slit_y(x);
    let t = (x / MOUTH_HALF_WIDTH).clamp(0.0, 1.0);
    // Upper vermilion border with a cupid's bow (peaks at x ≈ ±4), lower border fuller.
    let bow = 1.2 * (-((x - 4.0) / 3.0).powi(2)).exp() - 0.6 * (-(x / 1.8).powi(2)).exp();
    let top = (5.4 + bow) * (1.0 - t * t).sqrt().max(0.25);
    let bottom = 8.5 * (1.0 - t.powf(1.6)).sqrt().max(0.2);
    let inside = (top - y).min(y + bottom);
    smoothstep(-0.5, 0.7, inside)
        * (1.0 - smoothstep(MOUTH_HALF_WIDTH - 1.0, MOUTH_HALF_WIDTH + 2.0, x))
}

/// Dark interior: the slit walls and the mouth cavity behind the lips.
fn mouth_inside(q: Vec3) -> f32 {
    if q.x > MOUTH_HALF_WIDTH + 8.0 {
        return 0.0;
    }
    // On the carved cavity's wall (the outer skin is at least 5 mm from it).
    let wall = 1.0
        - smoothstep(
            0.6,
            2.5,
            ellipsoid(q, MOUTH_CAVITY_CENTER, MOUTH_CAVITY_RADII),
        );
    let in_slit =
        (q.y - mouth_slit_y(q.x)).abs() < MOUTH_SLIT_HALF_GAP + 0.6 && q.x < MOUTH_HALF_WIDTH + 1.0;
    let slit = if in_slit {
        // Fading out before the slit's rounded end: the skin where the lips join at the
        // corners stays skin, instead of a dark notch beyond the opening.
        let corner = 1.0 - smoothstep(MOUTH_HALF_WIDTH - 3.0, MOUTH_HALF_WIDTH - 0.5, q.x);
        corner
            * (0.35
                + 0.65
                    * smoothstep(
                        MOUTH_CAVITY_CENTER.z + 30.0,
                        MOUTH_CAVITY_CENTER.z + 24.0,
                        q.z,
                    ))
    } else {
        0.0
    };
    wall.max(slit)
}

/// Pink inside of the lids (the carved margin and the socket behind the eyeball).
fn lid_inside(q: Vec3) -> f32 {
    let r = (q - EYE_CENTER).length();
    // Only the lining: the lower lid's outer surface is at LID_OUTER_RADIUS − LOWER_LID_INSET.
    1.0 - smoothstep(LID_INNER_RADIUS + 0.2, LID_INNER_RADIUS + 0.9, r)
}

/// Lash line: dark along the front edge of the upper-lid margin, thinner on the lower lid.
fn lash(q: Vec3) -> f32 {
    let local = q - EYE_CENTER;
    let r = local.length();
    if local.z < 0.0 || r > LID_OUTER_RADIUS + 1.0 {
        return 0.0;
    }
    let front = smoothstep(LID_OUTER_RADIUS - 1.8, LID_OUTER_RADIUS - 0.7, r);
    let upper = upper_lid_y(local.x).map_or(0.0, |y| {
        let d = local.y - y;
        smoothstep(-0.4, 0.1, d) * (1.0 - smoothstep(1.2, 2.4, d))
    });
    let lower = lower_lid_y(local.x).map_or(0.0, |y| {
        let d = y - local.y;
        0.3 * smoothstep(-0.3, 0.1, d) * (1.0 - smoothstep(0.3, 0.9, d))
    });
    let corner = 1.0 - smoothstep(10.0, 13.0, local.x.abs());
    front * upper.max(lower) * (0.6 + 0.4 * corner)
}
