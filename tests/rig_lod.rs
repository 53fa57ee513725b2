//! The simplified rig poses like the full one: each kept vertex lands where the full rig puts it
//! (the posing half of `rig::lod`, tested here because `rig` does not import `pose`).

use facevo::pose::{PoseTargets, Poser};
use facevo::rig::Rig;

#[test]
fn posing_the_simplified_rig_moves_each_kept_vertex_as_the_full_rig_does() {
    let rig = Rig::default_head();
    let lod = rig.level_of_detail(rig.mesh.triangle_count() / 3);
    assert!(lod.mesh.triangle_count() < rig.mesh.triangle_count() / 2);
    for name in ["skin", "eye_l", "eye_r", "mouth_cavity", "tongue"] {
        let g = lod.mesh.group(name).expect(name);
        assert!(
            g.triangles.end > g.triangles.start,
            "{name} lost its triangles"
        );
    }
    let full = Poser::new(&rig).unwrap();
    let small = Poser::new(&lod).unwrap();
    let mut targets = PoseTargets::neutral();
    targets.key_points[6] = [0.6, 1.0, 0.3];
    targets.key_points[9][1] = -0.8;
    targets.eyes[0].closure = 0.8;
    targets.eyes[1].gaze_v = 0.5;
    targets.eyes[1].gaze_h = -0.4;
    targets.head = [0.3, -0.5, 0.2];
    let (a, b) = (full.pose(&targets), small.pose(&targets));
    // The source index of each kept vertex: positions are unique on the default head.
    let mut moved = 0;
    let source: std::collections::HashMap<[u32; 3], usize> = rig
        .mesh
        .positions
        .iter()
        .enumerate()
        .map(|(i, p)| (p.to_array().map(f32::to_bits), i))
        .collect();
    for (v, p) in lod.mesh.positions.iter().enumerate() {
        let s = source[&p.to_array().map(f32::to_bits)];
        let d = (b.positions[v] - a.positions[s]).length();
        assert!(d < 1e-4, "vertex {v} (full {s}) off by {d}");
        moved += usize::from((a.positions[s] - rig.mesh.positions[s]).length() > 0.1);
    }
    assert!(moved > 100, "the pose moved {moved} kept vertices");
}
