//! The per-frame pose stage (SPEC §5): DFFD of the skin → lid rotation → eyeball gaze → head
//! rotation → normals.

use super::normals::NormalPlan;
use super::rotation::{gaze_rotation, head_rotation, lid_rotation_deg};
use super::targets::PoseTargets;
use crate::dffd::{DffdError, DffdRegion, DffdSetup, TwoLevelDffd};
use crate::genome::KEY_POINTS;
use crate::mesh::Mesh;
use crate::rig::Rig;
use glam::{Quat, Vec3};
use std::ops::Range;

/// A rig that cannot be posed, with the field and value at fault.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PoseError {
    #[error(transparent)]
    Dffd(#[from] DffdError),
    #[error("rig: eye {eye} names mesh group {group:?}, which the mesh does not have")]
    MissingEyeGroup { eye: usize, group: String },
    #[error("rig: mesh group {group:?} spans vertices {start}..{end} but the mesh has {count}")]
    GroupOutOfRange {
        group: String,
        start: u32,
        end: u32,
        count: usize,
    },
    #[error("rig: eyes[{eye}].lid_weights has {got} entries for {expected} vertices")]
    LidWeightsLength {
        eye: usize,
        got: usize,
        expected: usize,
    },
    #[error("rig: eyes[{eye}].lid_weights[{vertex}] = {value}: expected a number in 0…1")]
    BadLidWeight {
        eye: usize,
        vertex: usize,
        value: f32,
    },
    #[error(
        "rig: mesh index {position} is vertex {index}, but the mesh has {count} vertices \
         (and {len} indices; expected a multiple of 3)"
    )]
    BadIndex {
        position: usize,
        index: u32,
        count: usize,
        len: usize,
    },
    #[error("rig: {field} = {value}: expected a finite number")]
    NotFinite { field: String, value: f32 },
    #[error("rig: wrinkles has {got} entries for {expected} vertices")]
    WrinklesLength { got: usize, expected: usize },
}

/// Everything about one eye that the per-frame path needs.
struct EyePart {
    center: Vec3,
    vertices: Range<usize>,
    /// Lid vertices (skin only) with their weights, weight > 0.
    lid: Vec<(u32, f32)>,
}

/// A rig prepared for posing: the DFFD map and the eye and head data, built once; posing a frame
/// then costs the same whatever the rig's control density.
pub struct Poser {
    rig: Rig,
    dffd: TwoLevelDffd<KEY_POINTS>,
    eyes: [EyePart; 2],
    normals: NormalPlan,
}

fn finite(field: impl Fn() -> String, value: f32) -> Result<(), PoseError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(PoseError::NotFinite {
            field: field(),
            value,
        })
    }
}

impl Poser {
    /// Checks what posing relies on and precomputes the DFFD (SPEC §4). The eyeballs are rigid
    /// (SPEC §5): their vertices are left out of the DFFD and the lids whatever the mask says.
    pub fn new(rig: &Rig) -> Result<Self, PoseError> {
        let count = rig.mesh.positions.len();
        let indices = &rig.mesh.indices;
        let bad = indices.iter().position(|&i| i as usize >= count);
        if bad.is_some() || !indices.len().is_multiple_of(3) {
            let position = bad.unwrap_or(indices.len());
            return Err(PoseError::BadIndex {
                position,
                index: indices.get(position).copied().unwrap_or(0),
                count,
                len: indices.len(),
            });
        }
        let mut eye_ranges = Vec::with_capacity(2);
        for (e, eye) in rig.eyes.iter().enumerate() {
            let group = rig
                .mesh
                .group(&eye.group)
                .ok_or_else(|| PoseError::MissingEyeGroup {
                    eye: e,
                    group: eye.group.clone(),
                })?;
            let (start, end) = (group.vertices.start, group.vertices.end);
            if start > end || end as usize > count {
                return Err(PoseError::GroupOutOfRange {
                    group: group.name.clone(),
                    start,
                    end,
                    count,
                });
            }
            eye_ranges.push(start as usize..end as usize);
            if eye.lid_weights.len() != count {
                return Err(PoseError::LidWeightsLength {
                    eye: e,
                    got: eye.lid_weights.len(),
                    expected: count,
                });
            }
            for (a, v) in eye.center.to_array().into_iter().enumerate() {
                finite(|| format!("eyes[{e}].center[{a}]"), v)?;
            }
            let angles = eye.lid_angles_deg.iter().chain([
                &eye.gaze.up_deg,
                &eye.gaze.down_deg,
                &eye.gaze.horizontal_deg,
            ]);
            for (a, &v) in angles.enumerate() {
                finite(|| format!("eyes[{e}] angle {a}"), v)?;
            }
        }
        for (a, &v) in rig.head.limits_deg.iter().enumerate() {
            finite(|| format!("head.limits_deg[{a}]"), v)?;
        }
        for (a, v) in rig.head.pivot.to_array().into_iter().enumerate() {
            finite(|| format!("head.pivot[{a}]"), v)?;
        }
        for (k, key) in rig.key_points.iter().enumerate() {
            for (a, v) in key.limits.to_array().into_iter().enumerate() {
                finite(|| format!("key_points[{k}].limits[{a}]"), v)?;
            }
        }
        let in_eye = |v: usize| eye_ranges.iter().any(|r| r.contains(&v));
        if !rig.wrinkles.is_empty() && rig.wrinkles.len() != count {
            return Err(PoseError::WrinklesLength {
                got: rig.wrinkles.len(),
                expected: count,
            });
        }

        let mut mask = rig.mask.clone();
        for (v, m) in mask.iter_mut().enumerate() {
            if in_eye(v) {
                *m = 0.0;
            }
        }
        let key_points: [Vec3; KEY_POINTS] = std::array::from_fn(|k| rig.key_points[k].position);
        let regions: Vec<DffdRegion<'_>> = (rig.regions.iter())
            .map(|r| DffdRegion {
                key_points: &r.key_points,
                controls: &r.controls,
                anchors: &r.anchors,
                weights: &r.weights,
            })
            .collect();
        let dffd = TwoLevelDffd::new(DffdSetup {
            key_points: &key_points,
            controls: &rig.controls,
            anchors: &rig.anchors,
            vertices: &rig.mesh.positions,
            mask: &mask,
            regions: &regions,
        })?;

        let mut lids: [Vec<(u32, f32)>; 2] = Default::default();
        for (e, (eye, lid)) in rig.eyes.iter().zip(&mut lids).enumerate() {
            for (v, &w) in eye.lid_weights.iter().enumerate() {
                if !(0.0..=1.0).contains(&w) {
                    return Err(PoseError::BadLidWeight {
                        eye: e,
                        vertex: v,
                        value: w,
                    });
                }
                if w > 0.0 && !in_eye(v) {
                    lid.push((v as u32, w));
                }
            }
        }
        let eyes = std::array::from_fn(|e| EyePart {
            center: rig.eyes[e].center,
            vertices: eye_ranges[e].clone(),
            lid: std::mem::take(&mut lids[e]),
        });
        let mut class = vec![0u8; count];
        let mut deforming = vec![false; count];
        for (e, r) in eye_ranges.iter().enumerate() {
            class[r.clone()].fill(e as u8 + 1);
        }
        for &v in dffd.moving_vertices() {
            deforming[v as usize] = true;
        }
        for eye in &eyes {
            for &(v, _) in &eye.lid {
                deforming[v as usize] = true;
            }
        }
        // Split vertices (seams) take their normals from the surface as if unsplit.
        let welded = crate::mesh::welded_indices(&rig.mesh.seams, indices);
        let normals = NormalPlan::new(&rig.mesh.positions, &welded, &class, &deforming);
        let mut rest = rig.clone();
        rest.mesh.normals = normals.rest().to_vec();
        crate::mesh::copy_along_seams(&rest.mesh.seams, &mut rest.mesh.normals);
        Ok(Poser {
            rig: rest,
            dffd,
            eyes,
            normals,
        })
    }

    /// The rig this poser was built from.
    pub fn rig(&self) -> &Rig {
        &self.rig
    }

    /// The rest mesh: start from a clone of it and pass it to [`Self::pose_into`] every frame.
    /// Its normals are recomputed from the rest positions (area-weighted, as every posed frame's).
    pub fn rest_mesh(&self) -> &Mesh {
        &self.rig.mesh
    }

    /// The precomputed DFFD.
    pub fn dffd(&self) -> &TwoLevelDffd<KEY_POINTS> {
        &self.dffd
    }

    /// Key-point displacements in model units: gene × the rig's per-axis limit (SPEC §2).
    pub fn key_point_displacements(&self, targets: &PoseTargets) -> [Vec3; KEY_POINTS] {
        std::array::from_fn(|k| {
            let g = targets.key_points[k];
            let limits = self.rig.key_points[k].limits;
            Vec3::new(g[0] as f32, g[1] as f32, g[2] as f32) * limits
        })
    }

    /// The posed mesh for these targets (allocates; use [`Self::pose_into`] in loops).
    pub fn pose(&self, targets: &PoseTargets) -> Mesh {
        let mut mesh = self.rig.mesh.clone();
        self.pose_into(targets, &mut mesh);
        mesh
    }

    /// Writes the posed positions and normals into `mesh`, which should be a clone of
    /// [`Self::rest_mesh`] (any other mesh is replaced by one first). Topology, colours and
    /// groups are left as they are.
    pub fn pose_into(&self, targets: &PoseTargets, mesh: &mut Mesh) {
        let rest = &self.rig.mesh;
        if mesh.positions.len() != rest.positions.len() || mesh.indices != rest.indices {
            *mesh = rest.clone();
        }
        let rotations = self.pose_positions(targets, &mut mesh.positions);
        let creases =
            (!self.rig.wrinkles.is_empty()).then_some((&self.rig.wrinkles[..], &mut mesh.creases));
        self.normals
            .apply(&mesh.positions, rotations, &mut mesh.normals, creases);
        crate::mesh::copy_along_seams(&rest.seams, &mut mesh.normals);
        crate::mesh::copy_along_seams(&rest.seams, &mut mesh.creases);
    }

    /// Vertices whose normals each frame recomputes; the others turn with their rigid part.
    pub fn recomputed_normals(&self) -> usize {
        self.normals.recomputed()
    }

    /// Posed positions only (no normals), written into `positions`. Returns the rigid motions
    /// of skin, left eyeball and right eyeball (head, and head ∘ gaze), for the normals.
    pub fn pose_positions(&self, targets: &PoseTargets, positions: &mut Vec<Vec3>) -> [Quat; 3] {
        positions.clear();
        positions.extend_from_slice(&self.rig.mesh.positions);

        // 1. Skin: two-level DFFD from the key points (SPEC §4).
        let keys = self.key_point_displacements(targets);
        if keys.iter().any(|d| *d != Vec3::ZERO) {
            self.dffd.apply(&keys, positions);
        }

        let mut gazes = [Quat::IDENTITY; 2];
        for (e, eye) in self.eyes.iter().enumerate() {
            let rig_eye = &self.rig.eyes[e];
            let target = &targets.eyes[e];
            // 2. Upper lid: rotate about the eye's horizontal axis, by weight × angle.
            let angle = lid_rotation_deg(rig_eye, target.closure).to_radians();
            if angle != 0.0 {
                for &(v, w) in &eye.lid {
                    let p = &mut positions[v as usize];
                    *p = eye.center + Quat::from_rotation_x(w * angle) * (*p - eye.center);
                }
            }
            // 3. Eyeball: rigid gaze rotation about its centre.
            let gaze = gaze_rotation(rig_eye, target);
            gazes[e] = gaze;
            if gaze != Quat::IDENTITY {
                for p in &mut positions[eye.vertices.clone()] {
                    *p = eye.center + gaze * (*p - eye.center);
                }
            }
        }

        // 4. Head: everything about the neck pivot.
        let head = head_rotation(&self.rig.head, targets.head);
        if head != Quat::IDENTITY {
            let pivot = self.rig.head.pivot;
            let m = glam::Mat3::from_quat(head);
            for p in positions.iter_mut() {
                *p = pivot + m * (*p - pivot);
            }
        }
        [head, head * gazes[0], head * gazes[1]]
    }
}

#[cfg(test)]
mod tests {
    /// Batch rendering shares one poser between worker threads.
    #[test]
    fn poser_is_send_and_sync() {
        fn check<T: Send + Sync>() {}
        check::<super::Poser>();
        check::<super::super::Animation<'_>>();
    }
}
