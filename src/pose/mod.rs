//! Chromosome + frame → posed mesh (SPEC §4–5).
//!
//! [`PoseTargets`] holds one frame's blended gene values per part ([`Animation`] gets them
//! from the [`crate::timeline`]); a [`Poser`], built once per rig, turns them into a posed [`crate::mesh::Mesh`]: gene × limit → key-point displacements →
//! two-level DFFD of the skin ([`crate::dffd`]) → lid rotation → eyeball gaze → head rotation →
//! normals. [`obj`] writes posed meshes for other tools, [`glb`] whole animations as glTF.

mod animation;
pub mod glb;
mod normals;
pub mod obj;
mod poser;
mod rotation;
mod targets;

pub use animation::{frame_targets, Animation};
pub use glb::{export_glb, glb_bytes, glb_file_name, is_exported_glb};
pub use obj::{
    check_frame, export_frames, frame_file_name, is_exported_obj, write_obj, ExportError,
};
pub use poser::{PoseError, Poser};
pub use rotation::{gaze_rotation, head_rotation, lid_rotation_deg};
pub use targets::{key_points_of, PoseTargets};
