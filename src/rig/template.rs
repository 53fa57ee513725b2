//! A starting rig for a user's mesh (`facevo rig template`): the default head's rig stretched
//! onto the new mesh's bounding box, key points snapped to its front surface.
//!
//! It is a guess for the user to correct (check it with `facevo rig check`): key points land
//! where the default head has them relative to the head's box, so a head with a long neck or
//! hair volume needs them moved. Mask and lid weights use the default head's rules in the
//! stretched space.

use super::file::{KeyPointFile, PointRef, RigFile};
use super::Rig;
use crate::head::rigging::{deformation_mask, lid_weight, region_weights};
use crate::mesh::Mesh;
use glam::Vec3;

/// Maps the default head's space onto `mesh`'s bounding box.
struct BoxMap {
    from_min: Vec3,
    from_size: Vec3,
    to_min: Vec3,
    to_size: Vec3,
}

impl BoxMap {
    fn forward(&self, p: Vec3) -> Vec3 {
        self.to_min + (p - self.from_min) / self.from_size * self.to_size
    }
    fn back(&self, p: Vec3) -> Vec3 {
        self.from_min + (p - self.to_min) / self.to_size * self.from_size
    }
    fn scale(&self) -> Vec3 {
        self.to_size / self.from_size
    }
}

/// The deformable part used for framing: group `skin` if there is one, else the whole mesh.
fn skin_bounds(mesh: &Mesh) -> Option<(Vec3, Vec3)> {
    match mesh.group("skin") {
        Some(g) => {
            let range = g.vertices.start as usize..g.vertices.end as usize;
            let first = *mesh.positions.get(range.start)?;
            Some(
                mesh.positions[range]
                    .iter()
                    .fold((first, first), |(lo, hi), &p| (lo.min(p), hi.max(p))),
            )
        }
        None => mesh.bounds(),
    }
}

/// A template rig for `mesh` naming `obj` (relative to where the rig will be written).
/// `None` for an empty mesh.
pub fn template(mesh: &Mesh, obj: &str) -> Option<RigFile> {
    let default = Rig::default_head();
    let (dmin, dmax) = skin_bounds(&default.mesh)?;
    let (min, max) = skin_bounds(mesh)?;
    let map = BoxMap {
        from_min: dmin,
        from_size: (dmax - dmin).max(Vec3::splat(1e-6)),
        to_min: min,
        to_size: (max - min).max(Vec3::splat(1e-6)),
    };
    let mut file: RigFile =
        crate::rig::parse_file(crate::rig::DEFAULT_RIG_JSON, "head.rig.json").ok()?;
    file.mesh.obj = obj.to_string();
    file.mesh.groups = mesh.groups.iter().map(|g| g.name.clone()).collect();
    let scale = map.scale();
    let r3 = |v: f32| (v as f64 * 1000.0).round() / 1000.0;
    let pos = |p: Vec3| Some(p.to_array().map(r3));
    file.key_points = (default.key_points.iter())
        .map(|kp| KeyPointFile {
            name: kp.name.clone(),
            vertex: Some(front_vertex(mesh, map.forward(kp.position))),
            position: None,
            limits: (kp.limits * scale).to_array().map(r3),
        })
        .collect();
    file.controls = (default.controls.iter())
        .map(|&p| PointRef {
            vertex: None,
            position: pos(map.forward(p)),
        })
        .collect();
    file.anchors = (default.anchors.iter())
        .map(|&p| PointRef {
            vertex: None,
            position: pos(map.forward(p)),
        })
        .collect();
    let eye_groups: Vec<String> = ["eye_l", "eye_r"].map(String::from).to_vec();
    file.mask = (mesh.positions.iter().enumerate())
        .map(|(i, &p)| {
            let rigid = mesh
                .groups
                .iter()
                .any(|g| eye_groups.contains(&g.name) && g.vertices.contains(&(i as u32)));
            if rigid {
                0.0
            } else {
                r3(deformation_mask(map.back(p)))
            }
        })
        .collect();
    // The default regions keep their members (same key points, control and anchor order);
    // their weights follow the default head's rules in the stretched space, like the mask.
    let weights: Vec<_> = (mesh.positions.iter())
        .map(|&p| region_weights(map.back(p)))
        .collect();
    for (r, region) in file.regions.iter_mut().enumerate() {
        region.weights = weights.iter().map(|w| w[r]).collect();
    }
    for (side, eye) in file.eyes.iter_mut().enumerate() {
        eye.center = pos(map.forward(default.eyes[side].center)).unwrap_or_default();
        eye.radius = r3(default.eyes[side].radius * scale.min_element());
        eye.lid_weights = mesh
            .positions
            .iter()
            .map(|&p| r3(lid_weight(map.back(p), side)))
            .collect();
    }
    file.head.pivot = pos(map.forward(default.head.pivot)).unwrap_or_default();
    file.camera.target = pos(map.forward(default.camera.target)).unwrap_or_default();
    file.camera.distance = r3(default.camera.distance * scale.y);
    file.gloss
        .groups
        .retain(|name, _| mesh.group(name).is_some());
    Some(file)
}

/// The vertex nearest to `p` in (x, y) among those near the front-most surface there.
fn front_vertex(mesh: &Mesh, p: Vec3) -> u32 {
    let d = |q: Vec3| (q.truncate() - p.truncate()).length();
    let best_xy = mesh
        .positions
        .iter()
        .map(|&q| d(q))
        .fold(f32::MAX, f32::min);
    let radius = best_xy + 2.0;
    let front = (mesh.positions.iter())
        .filter(|&&q| d(q) <= radius)
        .map(|q| q.z)
        .fold(f32::MIN, f32::max);
    (0..mesh.positions.len())
        .filter(|&i| d(mesh.positions[i]) <= radius && mesh.positions[i].z >= front - 5.0)
        .min_by(|&a, &b| d(mesh.positions[a]).total_cmp(&d(mesh.positions[b])))
        .unwrap_or(0) as u32
}
