//! The rigid and hidden parts: eyeballs (sclera, iris, pupil) and the dark mouth cavity.
//!
//! Eyeballs are latitude–longitude spheres whose pole looks down +z, with rings placed exactly
//! on the pupil and iris edges so per-vertex colour gives crisp circles.

use super::mesher::TriMesh;
use super::model::{EYE_RADIUS, MOUTH_CAVITY_CENTER, MOUTH_CAVITY_RADII};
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
    let mut positions = Vec::new();
    let mut colors = Vec::new();
    // Pole vertex, then one ring of EYE_SEGMENTS vertices per inner ring, then the back pole.
    let last = EYE_RINGS.len() - 1;
    for (i, &(polar_deg, color)) in EYE_RINGS.iter().enumerate() {
        let polar = polar_deg.to_radians();
        let ring = if i == 0 || i == last { 1 } else { EYE_SEGMENTS };
        for s in 0..ring {
            let azimuth = s as f32 / EYE_SEGMENTS as f32 * std::f32::consts::TAU;
            let dir = Vec3::new(
                polar.sin() * azimuth.cos(),
                polar.sin() * azimuth.sin(),
                polar.cos(),
            );
            positions.push(center + dir * EYE_RADIUS);
            colors.push(color);
        }
    }
    let ring_start = |i: usize| {
        if i == 0 {
            0
        } else {
            1 + (i as u32 - 1) * EYE_SEGMENTS
        }
    };
    let mut indices = Vec::new();
    let n = EYE_SEGMENTS;
    for s in 0..n {
        // Front cap: pole, ring 1. Counter-clockwise seen from +z.
        indices.extend([0, 1 + s, 1 + (s + 1) % n]);
    }
    for i in 1..last - 1 {
        let (a, b) = (ring_start(i), ring_start(i + 1));
        for s in 0..n {
            let s1 = (s + 1) % n;
            indices.extend([a + s, b + s, b + s1]);
            indices.extend([a + s, b + s1, a + s1]);
        }
    }
    let back = ring_start(last);
    let a = ring_start(last - 1);
    for s in 0..n {
        indices.extend([a + s, back, a + (s + 1) % n]);
    }
    PaintedMesh {
        mesh: TriMesh { positions, indices },
        colors,
    }
}

/// A dark closed ellipsoid filling the mouth cavity, so an open mouth shows an interior.
pub fn mouth_cavity() -> PaintedMesh {
    let radii = MOUTH_CAVITY_RADII - Vec3::splat(1.5);
    let (rings, segments) = (12u32, 24u32);
    let mut positions = vec![MOUTH_CAVITY_CENTER + Vec3::new(0.0, 0.0, radii.z)];
    for i in 1..rings {
        let polar = i as f32 / rings as f32 * std::f32::consts::PI;
        for s in 0..segments {
            let azimuth = s as f32 / segments as f32 * std::f32::consts::TAU;
            let dir = Vec3::new(
                polar.sin() * azimuth.cos(),
                polar.sin() * azimuth.sin(),
                polar.cos(),
            );
            positions.push(MOUTH_CAVITY_CENTER + dir * radii);
        }
    }
    positions.push(MOUTH_CAVITY_CENTER - Vec3::new(0.0, 0.0, radii.z));
    let back = positions.len() as u32 - 1;
    let ring = |i: u32| 1 + (i - 1) * segments;
    let mut indices = Vec::new();
    for s in 0..segments {
        indices.extend([0, 1 + s, 1 + (s + 1) % segments]);
    }
    for i in 1..rings - 1 {
        let (a, b) = (ring(i), ring(i + 1));
        for s in 0..segments {
            let s1 = (s + 1) % segments;
            indices.extend([a + s, b + s, b + s1]);
            indices.extend([a + s, b + s1, a + s1]);
        }
    }
    let a = ring(rings - 1);
    for s in 0..segments {
        indices.extend([a + s, back, a + (s + 1) % segments]);
    }
    let colors = vec![MOUTH_BACK; positions.len()];
    PaintedMesh {
        mesh: TriMesh { positions, indices },
        colors,
    }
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
        closed_and_outward(&mouth_cavity().mesh, MOUTH_CAVITY_CENTER);
    }
}
