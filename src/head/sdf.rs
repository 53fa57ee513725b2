//! Signed-distance building blocks for the default head (negative inside, millimetres).
//!
//! The head is modelled as smooth unions and carvings of a few dozen primitives; these are the
//! usual closed forms (after Quilez). Several are bounds rather than exact distances, which is
//! all the mesher needs: it only trusts the sign and, for skipping empty space, a lower bound.

use glam::Vec3;

/// Sphere of radius `r` about `c`.
pub fn sphere(p: Vec3, c: Vec3, r: f32) -> f32 {
    (p - c).length() - r
}

/// Axis-aligned ellipsoid (approximate distance, exact on the surface).
pub fn ellipsoid(p: Vec3, c: Vec3, radii: Vec3) -> f32 {
    let q = p - c;
    let k0 = (q / radii).length();
    let k1 = (q / (radii * radii)).length();
    if k1 < 1e-9 {
        -radii.min_element()
    } else {
        k0 * (k0 - 1.0) / k1
    }
}

/// Ellipsoid turned about the y axis by `yaw` and then about the x axis by `pitch` (radians).
pub fn ellipsoid_rotated(p: Vec3, c: Vec3, radii: Vec3, pitch: f32, yaw: f32) -> f32 {
    let q = rotate_x(rotate_y(p - c, -yaw), -pitch);
    ellipsoid(q, Vec3::ZERO, radii)
}

/// Capsule from `a` to `b` with radius `r`.
pub fn capsule(p: Vec3, a: Vec3, b: Vec3, r: f32) -> f32 {
    let pa = p - a;
    let ba = b - a;
    let h = (pa.dot(ba) / ba.length_squared()).clamp(0.0, 1.0);
    (pa - ba * h).length() - r
}

/// Capsule whose radius goes linearly from `ra` at `a` to `rb` at `b` (a bound, good when the
/// radii differ little relative to the length).
pub fn tapered_capsule(p: Vec3, a: Vec3, b: Vec3, ra: f32, rb: f32) -> f32 {
    let pa = p - a;
    let ba = b - a;
    let h = (pa.dot(ba) / ba.length_squared()).clamp(0.0, 1.0);
    (pa - ba * h).length() - (ra + (rb - ra) * h)
}

/// Polynomial smooth minimum: a union whose seam is rounded over width `k`.
pub fn smin(a: f32, b: f32, k: f32) -> f32 {
    let h = (k - (a - b).abs()).max(0.0) / k;
    a.min(b) - h * h * k * 0.25
}

/// Smooth maximum (rounded intersection).
pub fn smax(a: f32, b: f32, k: f32) -> f32 {
    -smin(-a, -b, k)
}

/// Smooth subtraction of `b` from `a`.
pub fn ssub(a: f32, b: f32, k: f32) -> f32 {
    smax(a, -b, k)
}

/// Hermite smoothstep of `x` from `e0` to `e1` (either order).
pub fn smoothstep(e0: f32, e1: f32, x: f32) -> f32 {
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// Rotation of `p` about the x axis by `a` radians (+y toward +z for positive `a`).
pub fn rotate_x(p: Vec3, a: f32) -> Vec3 {
    let (s, c) = a.sin_cos();
    Vec3::new(p.x, c * p.y - s * p.z, s * p.y + c * p.z)
}

/// Rotation of `p` about the y axis by `a` radians (+z toward +x for positive `a`).
pub fn rotate_y(p: Vec3, a: f32) -> Vec3 {
    let (s, c) = a.sin_cos();
    Vec3::new(c * p.x + s * p.z, p.y, -s * p.x + c * p.z)
}

/// Rotation of `p` about the z axis by `a` radians (+x toward +y for positive `a`).
pub fn rotate_z(p: Vec3, a: f32) -> Vec3 {
    let (s, c) = a.sin_cos();
    Vec3::new(c * p.x - s * p.y, s * p.x + c * p.y, p.z)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn primitives_are_zero_on_their_surface() {
        assert!(sphere(Vec3::new(2.0, 0.0, 0.0), Vec3::ZERO, 2.0).abs() < 1e-6);
        let e = ellipsoid(
            Vec3::new(0.0, 3.0, 0.0),
            Vec3::ZERO,
            Vec3::new(1.0, 3.0, 2.0),
        );
        assert!(e.abs() < 1e-5);
        let c = capsule(Vec3::new(0.5, 1.0, 0.0), Vec3::ZERO, Vec3::X, 1.0);
        assert!(c.abs() < 1e-6);
        assert!(ellipsoid(Vec3::ZERO, Vec3::ZERO, Vec3::ONE) < 0.0);
    }

    #[test]
    fn smooth_union_is_below_both_and_equal_far_apart() {
        assert!(smin(1.0, 1.0, 0.5) < 1.0);
        assert_eq!(smin(0.0, 5.0, 1.0), 0.0);
        assert_eq!(smax(0.0, 5.0, 1.0), 5.0);
    }

    #[test]
    fn rotations_keep_length_and_turn_the_right_way() {
        let r = rotate_x(Vec3::Y, std::f32::consts::FRAC_PI_2);
        assert!((r - Vec3::Z).length() < 1e-6);
        let r = rotate_y(Vec3::Z, std::f32::consts::FRAC_PI_2);
        assert!((r - Vec3::X).length() < 1e-6);
        let r = rotate_z(Vec3::X, std::f32::consts::FRAC_PI_2);
        assert!((r - Vec3::Y).length() < 1e-6);
    }
}
