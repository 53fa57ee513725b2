//! Gene values × rig limits → rotations (SPEC §2 gene meaning, §5).
//!
//! Sign conventions (the face looks down +z, +y up, +x the face's own left): gaze up and head
//! pitch up raise the front of the eye / the chin; gaze left and head yaw left turn toward +x;
//! head roll left tilts the crown toward +x; a positive lid angle turns the lid down over the eye.

use crate::genome::EyeTarget;
use crate::rig::{EyeRig, HeadRig};
use glam::Quat;

/// Rotation of an eyeball about its centre: yaw (left/right) after pitch (up/down), so the
/// horizontal axis of gaze stays level.
pub fn gaze_rotation(eye: &EyeRig, target: &EyeTarget) -> Quat {
    let v = target.gaze_v as f32;
    let up_deg = if v >= 0.0 {
        v * eye.gaze.up_deg
    } else {
        v * eye.gaze.down_deg
    };
    let left_deg = target.gaze_h as f32 * eye.gaze.horizontal_deg;
    // Rotating about +x by a positive angle turns +z toward −y, so "up" is a negative angle.
    Quat::from_rotation_y(left_deg.to_radians()) * Quat::from_rotation_x(-up_deg.to_radians())
}

/// Lid rotation in degrees relative to the rest mesh: the rig's angle for this closure
/// (piecewise linear through −1, 0, +1) minus its neutral angle, because the rest mesh already
/// shows the neutral lid.
pub fn lid_rotation_deg(eye: &EyeRig, closure: f64) -> f32 {
    let [open, neutral, closed] = eye.lid_angles_deg;
    let c = closure as f32;
    if c >= 0.0 {
        c * (closed - neutral)
    } else {
        -c * (open - neutral)
    }
}

/// Head rotation about the pivot: yaw · pitch · roll (roll innermost), each axis already zero
/// when its flag is off ([`crate::genome::TargetExpression::effective_head`]).
pub fn head_rotation(head: &HeadRig, amplitudes: [f64; 3]) -> Quat {
    let [pitch, yaw, roll] =
        std::array::from_fn(|a| (amplitudes[a] as f32 * head.limits_deg[a]).to_radians());
    Quat::from_rotation_y(yaw) * Quat::from_rotation_x(-pitch) * Quat::from_rotation_z(-roll)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rig::GazeLimits;
    use glam::Vec3;

    fn eye() -> EyeRig {
        EyeRig {
            group: "eye_l".into(),
            center: Vec3::ZERO,
            radius: 12.0,
            gaze: GazeLimits {
                up_deg: 25.0,
                down_deg: 35.0,
                horizontal_deg: 40.0,
            },
            lid_angles_deg: [-10.0, 5.0, 50.0],
            lid_weights: vec![],
        }
    }

    #[test]
    fn gaze_signs_follow_the_face_conventions() {
        let e = eye();
        let front = Vec3::Z;
        let up = gaze_rotation(
            &e,
            &EyeTarget {
                gaze_v: 1.0,
                ..Default::default()
            },
        ) * front;
        assert!((up.y - 25f32.to_radians().sin()).abs() < 1e-6, "{up}");
        let down = gaze_rotation(
            &e,
            &EyeTarget {
                gaze_v: -1.0,
                ..Default::default()
            },
        ) * front;
        assert!((down.y + 35f32.to_radians().sin()).abs() < 1e-6, "{down}");
        let left = gaze_rotation(
            &e,
            &EyeTarget {
                gaze_h: 0.5,
                ..Default::default()
            },
        ) * front;
        assert!((left.x - 20f32.to_radians().sin()).abs() < 1e-6, "{left}");
    }

    #[test]
    fn lid_angle_is_relative_to_the_neutral_lid() {
        let e = eye();
        assert_eq!(lid_rotation_deg(&e, 0.0), 0.0);
        assert_eq!(lid_rotation_deg(&e, 1.0), 45.0);
        assert_eq!(lid_rotation_deg(&e, -1.0), -15.0);
        assert_eq!(lid_rotation_deg(&e, 0.5), 22.5);
    }

    #[test]
    fn head_axes_turn_the_face_as_documented() {
        let h = HeadRig {
            pivot: Vec3::ZERO,
            limits_deg: [30.0, 60.0, 20.0],
        };
        let yaw = head_rotation(&h, [0.0, 1.0, 0.0]) * Vec3::Z;
        assert!(yaw.x > 0.8 && yaw.y.abs() < 1e-6);
        let pitch = head_rotation(&h, [1.0, 0.0, 0.0]) * Vec3::Z;
        assert!(pitch.y > 0.49 && pitch.x.abs() < 1e-6);
        let roll = head_rotation(&h, [0.0, 0.0, 1.0]) * Vec3::Y;
        assert!(roll.x > 0.3 && roll.z.abs() < 1e-6);
        assert_eq!(head_rotation(&h, [0.0; 3]), Quat::IDENTITY);
    }
}
