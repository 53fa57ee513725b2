//! A perspective look-at camera: plain data, no GPU.
//!
//! Conventions follow the rig (`src/rig/mod.rs`): the face looks toward +z and +y is up, so the
//! default camera sits on +z looking back at the face.

use glam::{Mat4, Vec3};

/// Where a camera should look so that every head fills the frame the same way (a rig file's
/// `camera`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraHint {
    pub target: Vec3,
    /// Distance from target to camera along +z (the face looks down +z).
    pub distance: f32,
    pub fov_y_deg: f32,
}

/// A perspective camera looking from `eye` at `target`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    pub eye: Vec3,
    pub target: Vec3,
    /// Approximate up direction; only its part orthogonal to the view axis matters.
    pub up: Vec3,
    /// Vertical field of view in degrees, in (0, 180).
    pub fov_y_deg: f32,
    /// Near and far clip distances along the view axis, `0 < near < far`.
    pub near: f32,
    pub far: f32,
}

impl Camera {
    /// A camera at `eye` looking at `target` with +y up. The clip range spans 1/20 to 4 times the
    /// eye–target distance, which holds any head framed by that distance with good depth precision.
    pub fn look_at(eye: Vec3, target: Vec3, fov_y_deg: f32) -> Self {
        let distance = eye.distance(target);
        Camera {
            eye,
            target,
            up: Vec3::Y,
            fov_y_deg,
            near: distance / 20.0,
            far: distance * 4.0,
        }
    }

    /// The camera a rig asks for: `distance` along +z from `target`.
    pub fn from_hint(hint: &CameraHint) -> Self {
        Self::look_at(
            hint.target + Vec3::Z * hint.distance,
            hint.target,
            hint.fov_y_deg,
        )
    }

    /// A frontal camera (on +z, looking down −z) whose view holds the sphere around the box
    /// `min..max` with a small margin: for meshes without a rig (tests, `examples/render_mesh`).
    pub fn framing(min: Vec3, max: Vec3, fov_y_deg: f32) -> Self {
        let center = (min + max) * 0.5;
        let radius = ((max - min).length() * 0.5).max(f32::MIN_POSITIVE);
        let half_fov = (fov_y_deg.to_radians() * 0.5).clamp(1e-3, 1.5);
        let distance = radius * 1.08 / half_fov.sin();
        Self::look_at(center + Vec3::Z * distance, center, fov_y_deg)
    }

    /// World → view transform (right-handed, view looks down −z).
    pub fn view(&self) -> Mat4 {
        Mat4::look_at_rh(self.eye, self.target, self.up)
    }

    /// View → clip transform with depth in 0..1 (wgpu convention).
    pub fn projection(&self, aspect: f32) -> Mat4 {
        Mat4::perspective_rh(self.fov_y_deg.to_radians(), aspect, self.near, self.far)
    }

    /// Why this camera cannot render, if it cannot: non-finite values, eye on the target, an up
    /// vector along the view axis, a field of view outside (0, 180) or a bad clip range.
    pub fn problem(&self) -> Option<String> {
        let finite = [self.eye, self.target, self.up]
            .iter()
            .all(|v| v.is_finite())
            && self.fov_y_deg.is_finite()
            && self.near.is_finite()
            && self.far.is_finite();
        if !finite {
            return Some(format!("non-finite value in {self:?}"));
        }
        let axis = self.target - self.eye;
        if axis.length() <= f32::EPSILON {
            return Some(format!("eye {} equals target", self.eye));
        }
        if axis.normalize().cross(self.up).length() < 1e-4 {
            return Some(format!(
                "up {} is parallel to the view axis {}",
                self.up, axis
            ));
        }
        if !(self.fov_y_deg > 0.0 && self.fov_y_deg < 180.0) {
            return Some(format!("fov_y_deg {} is outside (0, 180)", self.fov_y_deg));
        }
        if !(self.near > 0.0 && self.far > self.near) {
            return Some(format!(
                "clip range near {} far {} is not 0 < near < far",
                self.near, self.far
            ));
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hint_camera_sits_on_plus_z_and_sees_the_target_at_the_centre() {
        let hint = CameraHint {
            target: Vec3::new(0.0, 10.0, 0.0),
            distance: 500.0,
            fov_y_deg: 25.0,
        };
        let cam = Camera::from_hint(&hint);
        assert_eq!(cam.eye, Vec3::new(0.0, 10.0, 500.0));
        assert!(cam.problem().is_none());
        let clip = cam.projection(1.0) * cam.view() * hint.target.extend(1.0);
        let ndc = clip.truncate() / clip.w;
        assert!(ndc.x.abs() < 1e-5 && ndc.y.abs() < 1e-5);
        assert!(ndc.z > 0.0 && ndc.z < 1.0);
    }

    #[test]
    fn framing_keeps_the_box_corners_inside_the_view() {
        let (min, max) = (Vec3::new(-1.0, -2.0, -1.0), Vec3::new(1.0, 2.0, 1.0));
        let cam = Camera::framing(min, max, 30.0);
        let m = cam.projection(1.0) * cam.view();
        for i in 0..8 {
            let corner = Vec3::new(
                if i & 1 == 0 { min.x } else { max.x },
                if i & 2 == 0 { min.y } else { max.y },
                if i & 4 == 0 { min.z } else { max.z },
            );
            let clip = m * corner.extend(1.0);
            let ndc = clip.truncate() / clip.w;
            assert!(ndc.x.abs() < 1.0 && ndc.y.abs() < 1.0, "{corner} → {ndc}");
            assert!(ndc.z > 0.0 && ndc.z < 1.0);
        }
    }

    #[test]
    fn bad_cameras_are_named() {
        let mut cam = Camera::look_at(Vec3::Z, Vec3::ZERO, 30.0);
        cam.fov_y_deg = 180.0;
        assert!(cam.problem().unwrap().contains("fov_y_deg"));
        let cam = Camera::look_at(Vec3::Y, Vec3::ZERO, 30.0);
        assert!(cam.problem().unwrap().contains("parallel"));
    }
}
