//! A rigged head (SPEC §4–5): the mesh plus everything the deformer needs about it.
//!
//! [`Rig`] is plain, validated data in model units (millimetres for the default head). The
//! `*.rig.json` file format, its loader and validator, and the embedded default head live in
//! this module's submodules; the poser only reads a `Rig`.

use crate::genome::KEY_POINTS;
use crate::mesh::Mesh;
use glam::Vec3;

/// One of the paper's 10 key points (Fig. 1) on the rest mesh.
#[derive(Clone, Debug, PartialEq)]
pub struct KeyPoint {
    /// Human-readable name, e.g. `brow_l_inner`, `mouth_corner_r`, `lip_upper_mid`.
    pub name: String,
    /// Rest position in model units.
    pub position: Vec3,
    /// Per-axis displacement limits (the paper's "upper limits"): a gene of ±1 on axis a moves
    /// the point by ±`limits[a]` model units.
    pub limits: Vec3,
}

/// Gaze limits of an eye in degrees, for gene values +1 / −1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GazeLimits {
    pub up_deg: f32,
    pub down_deg: f32,
    /// Left and right alike.
    pub horizontal_deg: f32,
}

/// One eye: a rigid eyeball and the upper-lid region of the skin that closes over it.
#[derive(Clone, Debug, PartialEq)]
pub struct EyeRig {
    /// Name of the eyeball's mesh group (`eye_l` / `eye_r`).
    pub group: String,
    /// Centre of rotation of the eyeball (and axis point of the lid rotation).
    pub center: Vec3,
    pub radius: f32,
    pub gaze: GazeLimits,
    /// Lid rotation angle about the eye's horizontal (x) axis in degrees, for closure −1, 0, +1
    /// (wide open, neutral, fully closed). Positive angles rotate the lid downward over the eye.
    pub lid_angles_deg: [f32; 3],
    /// Per mesh vertex, how much of the lid rotation it follows (0…1); `mesh.positions.len()`
    /// entries.
    pub lid_weights: Vec<f32>,
}

/// Neck pivot and head rotation limits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HeadRig {
    pub pivot: Vec3,
    /// Pitch, yaw, roll in degrees for gene amplitude ±1.
    pub limits_deg: [f32; 3],
}

/// Where a camera should look so that every head fills the frame the same way.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraHint {
    pub target: Vec3,
    /// Distance from target to camera along +z (the face looks down +z).
    pub distance: f32,
    pub fov_y_deg: f32,
}

/// A validated rig. Conventions: the face looks toward +z, +y is up, +x is the face's own left
/// (the viewer's right), so the frontal projection is (x, y).
#[derive(Clone, Debug, PartialEq)]
pub struct Rig {
    pub mesh: Mesh,
    /// Key points 1–10 in the paper's order (index 0 = key point 1).
    pub key_points: [KeyPoint; KEY_POINTS],
    /// Level-2 control points P² other than the key points (SPEC §4: P² = key points ∪ these).
    pub controls: Vec<Vec3>,
    /// Fixed anchors (displacement 0) enclosing the face in the frontal projection.
    pub anchors: Vec<Vec3>,
    /// Per mesh vertex deformation mask (SPEC §4), 0…1.
    pub mask: Vec<f32>,
    /// Left then right eye.
    pub eyes: [EyeRig; 2],
    pub head: HeadRig,
    pub camera: CameraHint,
}
