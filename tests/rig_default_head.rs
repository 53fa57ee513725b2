//! The embedded default head: loads without files, is rigged as SPEC §4–5 need, its lips are
//! separate sheets and its upper lids close over the eyes. Also guards that the committed
//! assets are exactly what the generator writes.

use facevo::head::model::{lower_lid_y, mouth_slit_y, upper_lid_y, EYE_CENTER, EYE_RADIUS};
use facevo::rig::Rig;
use glam::{Mat3, Vec2, Vec3};

#[test]
fn committed_assets_are_what_the_generator_writes() {
    let assets = facevo::head::build();
    // Compare lengths first for a readable failure, then the bytes.
    let obj = std::str::from_utf8(facevo::rig::DEFAULT_OBJ).unwrap();
    let rig = facevo::rig::DEFAULT_RIG_JSON;
    let stale = "assets/ are stale: run `cargo run -- asset build-head -o assets --force`";
    assert_eq!(
        assets.obj.len(),
        obj.len(),
        "head.obj length differs; {stale}"
    );
    assert!(assets.obj == obj, "head.obj differs; {stale}");
    assert_eq!(
        assets.rig_json.len(),
        rig.len(),
        "head.rig.json length differs; {stale}"
    );
    assert!(assets.rig_json == rig, "head.rig.json differs; {stale}");
}

#[test]
fn default_head_has_its_parts_and_a_dense_face() {
    let rig = Rig::default_head();
    let m = &rig.mesh;
    for name in ["skin", "eye_l", "eye_r", "mouth_cavity"] {
        let g = m.group(name).unwrap_or_else(|| panic!("group {name}"));
        assert!(!g.triangles.is_empty(), "{name} is empty");
    }
    let skin = m.group("skin").unwrap().triangles.len();
    assert!(
        (10_000..=30_000).contains(&skin),
        "skin has {skin} triangles"
    );
    assert_eq!(m.gloss.len(), m.positions.len());
    assert!(m.gloss.iter().all(|g| (0.0..=1.0).contains(g)));
    // Dark brows: the key points on the brows are painted much darker than the forehead.
    let lum = |c: [f32; 3]| 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
    let nearest = |p: Vec3| {
        (0..m.positions.len())
            .min_by(|&a, &b| {
                (m.positions[a] - p)
                    .length()
                    .total_cmp(&(m.positions[b] - p).length())
            })
            .unwrap()
    };
    let brow = lum(m.colors[nearest(rig.key_points[1].position)]);
    let forehead = lum(m.colors[nearest(rig.key_points[1].position + Vec3::new(0.0, 25.0, 0.0))]);
    assert!(brow * 4.0 < forehead, "brow {brow} vs forehead {forehead}");
}

#[test]
fn rig_limits_are_strong_but_possible() {
    let rig = Rig::default_head();
    let kp = &rig.key_points;
    // FACE-FACTS: brow peak 10–12 mm up; jaw opening 15–20 mm for speech at gene 28 = −1.
    assert!((8.0..=12.0).contains(&kp[1].limits.y));
    assert!((15.0..=20.0).contains(&kp[9].limits.y));
    assert!(
        kp[8].position.y > kp[9].position.y,
        "upper lip mid above lower"
    );
    for eye in &rig.eyes {
        assert!(eye.lid_angles_deg[0] < 0.0 && eye.lid_angles_deg[2] > 30.0);
    }
    // Eyeballs are rigid: mask 0.
    for name in ["eye_l", "eye_r"] {
        let g = rig.mesh.group(name).unwrap();
        assert!(g.vertices.clone().all(|v| rig.mask[v as usize] == 0.0));
    }
    // The back of the head, which shares the frontal projection, never moves.
    for (p, &m) in rig.mesh.positions.iter().zip(&rig.mask) {
        if p.z < 0.0 {
            assert_eq!(m, 0.0, "vertex at {p} behind the ears has mask {m}");
        }
    }
}

#[test]
fn lips_are_separate_sheets_joined_only_at_the_corners() {
    let rig = Rig::default_head();
    let m = &rig.mesh;
    let skin = m.group("skin").unwrap().triangles.clone();
    let above = |p: Vec3| p.y > mouth_slit_y(p.x);
    for t in skin {
        let tri: Vec<Vec3> = (0..3)
            .map(|k| m.positions[m.indices[3 * t as usize + k] as usize])
            .collect();
        let in_mouth = tri
            .iter()
            .all(|p| p.x.abs() < 20.0 && p.z > 72.0 && (p.y + 62.0).abs() < 8.0);
        if in_mouth {
            let ups = tri.iter().filter(|&&p| above(p)).count();
            assert!(
                ups == 0 || ups == 3,
                "triangle {t} bridges the mouth slit: {tri:?}"
            );
        }
    }
}

/// Whether 2D point `p` lies in triangle `a b c` (either winding), with its barycentrics.
fn barycentric(p: Vec2, a: Vec2, b: Vec2, c: Vec2) -> Option<[f32; 3]> {
    let d = (b - a).perp_dot(c - a);
    if d.abs() < 1e-9 {
        return None;
    }
    let w1 = (p - a).perp_dot(c - a) / d;
    let w2 = (b - a).perp_dot(p - a) / d;
    let w0 = 1.0 - w1 - w2;
    (w0 >= 0.0 && w1 >= 0.0 && w2 >= 0.0).then_some([w0, w1, w2])
}

#[test]
fn closed_upper_lids_cover_the_eye_and_never_enter_the_eyeball() {
    let rig = Rig::default_head();
    let m = &rig.mesh;
    for (side, eye) in rig.eyes.iter().enumerate() {
        let angle = eye.lid_angles_deg[2].to_radians();
        let mut closed = m.positions.clone();
        for (i, p) in closed.iter_mut().enumerate() {
            let w = eye.lid_weights[i];
            if w > 0.0 {
                *p = eye.center + Mat3::from_rotation_x(angle * w) * (*p - eye.center);
                let r = (*p - eye.center).length();
                assert!(
                    r >= eye.radius,
                    "lid vertex {i} moved inside the eyeball (r = {r})"
                );
            }
        }
        // Sample the visible eyeball through the open lids; after closing, skin must lie in
        // front of each sample.
        let near_eye: Vec<u32> = (m.group("skin").unwrap().triangles.clone())
            .filter(|&t| {
                let v = m.indices[3 * t as usize] as usize;
                (closed[v] - eye.center).length() < 30.0
            })
            .collect();
        let sign = if side == 0 { 1.0 } else { -1.0 };
        let mut samples = 0;
        for iu in -12..=11 {
            let u = iu as f32;
            let (Some(top), Some(bottom)) = (upper_lid_y(u), lower_lid_y(u)) else {
                continue;
            };
            for k in 1..4 {
                let y = bottom + (top - bottom) * k as f32 / 4.0;
                let local = Vec2::new(u, y);
                if local.length() >= EYE_RADIUS - 0.5 {
                    continue;
                }
                let z_eye =
                    EYE_CENTER.z + (EYE_RADIUS * EYE_RADIUS - local.length_squared()).sqrt();
                let p = Vec2::new(sign * (EYE_CENTER.x + u), y);
                samples += 1;
                let covered = near_eye.iter().any(|&t| {
                    let idx = [0, 1, 2].map(|k| m.indices[3 * t as usize + k] as usize);
                    let [a, b, c] = idx.map(|i| closed[i]);
                    barycentric(p, a.truncate(), b.truncate(), c.truncate())
                        .is_some_and(|w| w[0] * a.z + w[1] * b.z + w[2] * c.z > z_eye)
                });
                assert!(
                    covered,
                    "eye {side}: eyeball at ({}, {y}) shows through the closed lid",
                    p.x
                );
            }
        }
        assert!(samples > 30, "only {samples} samples");
    }
}
