//! The pose invariants on the embedded default head (`Rig::default_head()`).

mod common;

use common::{covered_in_front, group_triangles};
use facevo::genome::{Chromosome, EyeTarget, Part};
use facevo::mesh::compute_normals;
use facevo::pose::{key_points_of, PoseTargets, Poser};
use facevo::rig::Rig;
use facevo::timeline::AnimationSettings;
use glam::Vec3;

fn head() -> &'static (Rig, Poser) {
    common::default_head()
}

fn skin_targets(seed: u64) -> PoseTargets {
    let c = Chromosome::random(&mut facevo::rng::seeded(seed));
    let mut t = PoseTargets::of_expression(&c.decode().expressions[0]);
    t.eyes = Default::default();
    t.head = [0.0; 3];
    t
}

fn displacements(t: &PoseTargets) -> Vec<Vec3> {
    let (rig, poser) = head();
    let posed = poser.pose(t);
    posed
        .positions
        .iter()
        .zip(&rig.mesh.positions)
        .map(|(p, r)| *p - *r)
        .collect()
}

fn biggest_key_move(t: &PoseTargets) -> f32 {
    head()
        .1
        .key_point_displacements(t)
        .iter()
        .map(|d| d.length())
        .fold(0.0, f32::max)
}

/// A quarter of a pixel at 256 × 256 with the rig's own camera framing: the largest motion no
/// viewer of facevo's GIFs can see (1.3 mm per pixel for the default head → 0.32 mm).
fn invisible_mm(rig: &Rig) -> f32 {
    let c = rig.camera;
    let visible_height = 2.0 * c.distance * (c.fov_y_deg.to_radians() / 2.0).tan();
    visible_height / 256.0 / 4.0
}

fn skin_vertices(rig: &Rig) -> Vec<usize> {
    let g = rig.mesh.group("skin").unwrap();
    (g.vertices.start as usize..g.vertices.end as usize).collect()
}

#[test]
fn zero_genes_keep_every_frame_at_rest() {
    let (rig, poser) = head();
    let mut c = Chromosome::random(&mut facevo::rng::seeded(1));
    for k in 0..2 {
        for n in 1..=facevo::genome::EXPRESSION_GENES {
            c.set(k * facevo::genome::PROCESS_OFFSET + n, 0.0).unwrap();
        }
    }
    let anim = poser.animate(
        &c.decode(),
        &AnimationSettings::timing(4, facevo::timeline::Easing::Smoothstep),
    );
    for (f, m) in anim.frames().enumerate() {
        assert_eq!(m.positions, rig.mesh.positions, "frame {f}");
    }
}

/// The default head puts a skin vertex (mask 1) on every key point; it moves by gene × limit.
#[test]
fn key_points_move_by_gene_times_limit() {
    let (rig, poser) = head();
    for seed in 0..5 {
        let t = skin_targets(seed);
        let keys = poser.key_point_displacements(&t);
        let d = displacements(&t);
        for (k, kp) in rig.key_points.iter().enumerate() {
            let g = t.key_points[k];
            let expected = Vec3::new(g[0] as f32, g[1] as f32, g[2] as f32) * kp.limits;
            assert_eq!(keys[k], expected);
            // Every region holding the key point moves it exactly (P² contains it).
            let regions = poser.dffd().regions().iter();
            for region in regions.filter(|r| r.key_points().contains(&k)) {
                let field = region.displacement_at(kp.position, &keys).unwrap();
                assert!((field - expected).length() < 1e-5, "key {}: {field}", k + 1);
            }
            let v = skin_vertices(rig)
                .into_iter()
                .find(|&v| (rig.mesh.positions[v] - kp.position).length() < 1e-4)
                .expect("a vertex on the key point");
            assert_eq!(rig.mask[v], 1.0);
            assert!(
                (d[v] - expected).length() < 1e-4,
                "key {}: vertex moved {}",
                k + 1,
                d[v]
            );
        }
    }
}

#[test]
fn mask_zero_never_moves() {
    let (rig, _) = head();
    let zero: Vec<usize> = (0..rig.mask.len())
        .filter(|&v| rig.mask[v] == 0.0)
        .collect();
    assert!(zero.len() > 1000);
    for seed in 5..8 {
        let d = displacements(&skin_targets(seed));
        assert!(zero.iter().all(|&v| d[v] == Vec3::ZERO), "seed {seed}");
    }
}

/// Brows alone leave the mouth (skin within 10 mm of key points 7–10) unmoved and the mouth
/// leaves the brows unmoved, within [`invisible_mm`]. Measured when written: at most 0.21 mm
/// (1.7 % of the largest key move) over these seeds; the default rig's anchors stop the rest.
#[test]
fn brows_and_mouth_move_independently() {
    let (rig, _) = head();
    let pos = &rig.mesh.positions;
    let near = |p: Vec3, keys: std::ops::Range<usize>| {
        keys.into_iter().any(|k| {
            let kp = rig.key_points[k].position;
            (p.truncate() - kp.truncate()).length() < 10.0 && (p.z - kp.z).abs() < 15.0
        })
    };
    let skin = skin_vertices(rig);
    let mouth: Vec<usize> = skin
        .iter()
        .copied()
        .filter(|&v| near(pos[v], 6..10))
        .collect();
    let brows: Vec<usize> = skin
        .iter()
        .copied()
        .filter(|&v| near(pos[v], 0..6))
        .collect();
    assert!(mouth.len() > 100 && brows.len() > 100);
    let tolerance = invisible_mm(rig);
    for seed in 0..10 {
        let full = skin_targets(seed);
        for (parts, quiet, name) in [
            (&[Part::BrowL, Part::BrowR][..], &mouth, "mouth"),
            (&[Part::Mouth][..], &brows, "brows"),
        ] {
            let mut t = PoseTargets::neutral();
            for &p in parts {
                t.set_part(p, &full);
            }
            assert!(biggest_key_move(&t) > 1.0);
            let d = displacements(&t);
            let leak = quiet.iter().map(|&v| d[v].length()).fold(0.0, f32::max);
            assert!(
                leak <= tolerance,
                "seed {seed}: the {name} moved {leak} mm (> {tolerance})"
            );
        }
    }
}

/// Symmetric flags: the right brow and corner take the mirrored left displacement exactly.
#[test]
fn symmetric_flags_mirror_the_key_points() {
    let (_, poser) = head();
    let mut c = Chromosome::random(&mut facevo::rng::seeded(3));
    for n in [13, 31] {
        c.set(n, 1.0).unwrap();
    }
    let keys =
        poser.key_point_displacements(&PoseTargets::of_expression(&c.decode().expressions[0]));
    for (l, r) in [(0, 3), (1, 4), (2, 5), (6, 7)] {
        assert_eq!(
            keys[r],
            Vec3::new(-keys[l].x, keys[l].y, keys[l].z),
            "{l} → {r}"
        );
    }
    assert_eq!(key_points_of(Part::Mouth), 6..10);
}

fn eye(gaze_v: f64, gaze_h: f64, closure: f64) -> EyeTarget {
    EyeTarget {
        gaze_v,
        gaze_h,
        closure,
    }
}

/// Cornea: eyeball vertices within 25° of the gaze direction (the iris is 12 mm across on a
/// 24 mm eyeball, 30°).
fn cornea(rig: &Rig, posed: &[Vec3], e: usize, gaze: glam::Quat) -> Vec<Vec3> {
    let g = rig.mesh.group(&rig.eyes[e].group).unwrap();
    let front = gaze * Vec3::Z;
    (g.vertices.start as usize..g.vertices.end as usize)
        .map(|v| posed[v])
        .filter(|p| (*p - rig.eyes[e].center).normalize().dot(front) > 25f32.to_radians().cos())
        .collect()
}

#[test]
fn closed_lids_cover_the_cornea_and_gaze_is_rigid() {
    let (rig, poser) = head();
    // Only skin triangles over the eyes can cover them (the rest keeps the test quick).
    let skin: Vec<[u32; 3]> = group_triangles(&rig.mesh, "skin")
        .into_iter()
        .filter(|t| {
            t.iter().any(|&v| {
                let p = rig.mesh.positions[v as usize];
                rig.eyes
                    .iter()
                    .any(|e| (p.truncate() - e.center.truncate()).length() < 25.0)
            })
        })
        .collect();
    for gaze in [(0.0, 0.0), (1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.0, -1.0)] {
        let pose = |closure: f64| {
            let mut t = PoseTargets::neutral();
            t.eyes = [eye(gaze.0, gaze.1, closure); 2];
            poser.pose(&t).positions
        };
        let uncovered = |closure: f64| {
            let posed = pose(closure);
            let mut n = 0;
            for e in 0..2 {
                let q = facevo::pose::gaze_rotation(&rig.eyes[e], &eye(gaze.0, gaze.1, closure));
                let c = cornea(rig, &posed, e, q);
                assert!(c.len() > 10);
                n += c
                    .iter()
                    .filter(|&&p| !covered_in_front(&posed, &skin, p))
                    .count();
            }
            n
        };
        assert_eq!(
            uncovered(1.0),
            0,
            "gaze {gaze:?}: cornea visible through closed lids"
        );
        assert!(
            uncovered(0.0) > 10,
            "gaze {gaze:?}: the open eye should show its cornea"
        );
        // Rigid: distances within each eyeball are kept.
        let posed = pose(0.0);
        for e in &rig.eyes {
            let g = rig.mesh.group(&e.group).unwrap();
            for v in (g.vertices.start as usize..g.vertices.end as usize).step_by(5) {
                let r0 = (rig.mesh.positions[v] - e.center).length();
                assert!(((posed[v] - e.center).length() - r0).abs() < 1e-4);
            }
        }
    }
}

#[test]
fn head_rotation_is_rigid_and_normals_follow() {
    let (_, poser) = head();
    let mut c = Chromosome::random(&mut facevo::rng::seeded(9));
    for (n, v) in [
        (32, 1.0),
        (33, 1.0),
        (34, 1.0),
        (35, -0.8),
        (36, 0.9),
        (37, -0.6),
    ] {
        c.set(n, v).unwrap();
    }
    let with = PoseTargets::of_expression(&c.decode().expressions[0]);
    let mut without = with;
    without.head = [0.0; 3];
    let a = poser.pose(&without);
    let b = poser.pose(&with);
    let n = a.positions.len();
    for i in (0..n).step_by(97) {
        for j in (i % 13..n).step_by(1009) {
            let before = (a.positions[i] - a.positions[j]).length();
            let after = (b.positions[i] - b.positions[j]).length();
            assert!((before - after).abs() < 2e-3, "{i}-{j}: {before} → {after}");
        }
    }
    let mut expected = Vec::new();
    compute_normals(&b.positions, &b.indices, &mut expected);
    let mut used = vec![false; n];
    b.indices.iter().for_each(|&i| used[i as usize] = true);
    for v in (0..n).filter(|&v| used[v]) {
        assert!((b.normals[v] - expected[v]).length() < 1e-3, "normal {v}");
    }
}
