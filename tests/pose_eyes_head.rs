//! Eyes, lids and head (SPEC §5) on the synthetic rig.

mod common;

use common::{covered_in_front, group_triangles, synthetic};
use facevo::genome::{Chromosome, EyeTarget};
use facevo::mesh::compute_normals;
use facevo::pose::{PoseTargets, Poser};
use glam::Vec3;

fn max_distance_change(rest: &[Vec3], posed: &[Vec3], vertices: &[usize]) -> f32 {
    let mut worst = 0.0f32;
    for (i, &a) in vertices.iter().enumerate() {
        for &b in &vertices[i + 1..] {
            let before = (rest[a] - rest[b]).length();
            let after = (posed[a] - posed[b]).length();
            worst = worst.max((before - after).abs());
        }
    }
    worst
}

fn eye(gaze_v: f64, gaze_h: f64, closure: f64) -> EyeTarget {
    EyeTarget {
        gaze_v,
        gaze_h,
        closure,
    }
}

#[test]
fn gaze_rotates_each_eyeball_rigidly_about_its_centre() {
    let s = synthetic(5.0);
    let poser = Poser::new(&s.rig).unwrap();
    let mut t = PoseTargets::neutral();
    t.eyes = [eye(0.8, -0.6, 0.3), eye(-1.0, 1.0, -0.5)];
    let posed = poser.pose(&t);
    let rest = &s.rig.mesh.positions;
    for (e, name) in ["eye_l", "eye_r"].into_iter().enumerate() {
        let g = s.rig.mesh.group(name).unwrap();
        let verts: Vec<usize> = (g.vertices.start as usize..g.vertices.end as usize)
            .step_by(7)
            .collect();
        assert!(max_distance_change(rest, &posed.positions, &verts) < 1e-4);
        let c = s.rig.eyes[e].center;
        let moved = verts
            .iter()
            .filter(|&&v| (posed.positions[v] - rest[v]).length() > 1.0);
        assert!(moved.count() > verts.len() / 3, "eye {e} did not turn");
        for &v in &verts {
            let r = (posed.positions[v] - c).length();
            assert!(
                (r - common::EYE_RADIUS).abs() < 1e-4,
                "eye {e} vertex {v} at radius {r}"
            );
        }
    }
    // The front of the left eye turns up (gaze_v > 0) and to the face's right (gaze_h < 0).
    let front = s.cornea[0]
        .iter()
        .map(|&v| posed.positions[v] - s.rig.eyes[0].center)
        .sum::<Vec3>()
        .normalize();
    assert!(front.y > 0.2 && front.x < -0.2, "{front}");
}

/// The lids at closure +1 hide every cornea vertex in the frontal view; at rest and wide open
/// they do not (which shows the check can fail).
#[test]
fn closed_lids_cover_the_cornea_in_frontal_view() {
    let s = synthetic(5.0);
    let poser = Poser::new(&s.rig).unwrap();
    let skin = group_triangles(&s.rig.mesh, "skin");
    for gaze in [(0.0, 0.0), (0.5, -0.5), (-0.7, 0.9)] {
        let uncovered = |closure: f64| {
            let mut t = PoseTargets::neutral();
            t.eyes = [eye(gaze.0, gaze.1, closure); 2];
            let posed = poser.pose(&t);
            let cornea_now: Vec<Vec3> = s
                .cornea
                .iter()
                .flatten()
                .map(|&v| posed.positions[v])
                .collect();
            cornea_now
                .iter()
                .filter(|&&p| !covered_in_front(&posed.positions, &skin, p))
                .count()
        };
        assert_eq!(
            uncovered(1.0),
            0,
            "gaze {gaze:?}: cornea shows through closed lids"
        );
        assert!(
            uncovered(0.0) > 10,
            "gaze {gaze:?}: open eyes should show the cornea"
        );
        assert!(uncovered(-1.0) >= uncovered(0.0));
    }
}

#[test]
fn lid_rotation_follows_the_weights_and_leaves_the_eyeball_alone() {
    let s = synthetic(5.0);
    let poser = Poser::new(&s.rig).unwrap();
    let mut t = PoseTargets::neutral();
    t.eyes[0].closure = 1.0;
    let posed = poser.pose(&t);
    let rest = &s.rig.mesh.positions;
    let eye = &s.rig.eyes[0];
    for (v, &r) in rest.iter().enumerate() {
        let w = if s.lids[0].contains(&v) {
            eye.lid_weights[v]
        } else {
            0.0
        };
        let expected =
            eye.center + glam::Quat::from_rotation_x((w * 45.0f32).to_radians()) * (r - eye.center);
        assert!(
            (posed.positions[v] - expected).length() < 1e-4,
            "vertex {v} (lid weight {w}) at {} instead of {expected}",
            posed.positions[v]
        );
    }
}

#[test]
fn head_rotation_is_rigid_and_moves_everything() {
    let s = synthetic(5.0);
    let poser = Poser::new(&s.rig).unwrap();
    let mut c = Chromosome::random(&mut facevo::rng::seeded(5));
    for (n, v) in [
        (32, 1.0),
        (33, 1.0),
        (34, 1.0),
        (35, 0.7),
        (36, -0.9),
        (37, 0.5),
    ] {
        c.set(n, v).unwrap();
    }
    let e = c.decode().expressions[0];
    let with_head = PoseTargets::of_expression(&e);
    let mut without = with_head;
    without.head = [0.0; 3];
    let a = poser.pose(&without).positions;
    let b = poser.pose(&with_head).positions;
    let sample: Vec<usize> = (0..a.len()).step_by(37).collect();
    assert!(max_distance_change(&a, &b, &sample) < 2e-3);
    let pivot = s.rig.head.pivot;
    for &v in &sample {
        assert!(((a[v] - pivot).length() - (b[v] - pivot).length()).abs() < 1e-3);
        assert!(
            (a[v] - b[v]).length() > 1.0,
            "vertex {v} did not follow the head"
        );
    }
    // Flags off → no rotation, whatever the amplitudes.
    for n in [32, 33, 34] {
        c.set(n, 0.0).unwrap();
    }
    let off = PoseTargets::of_expression(&c.decode().expressions[0]);
    assert_eq!(poser.pose(&off).positions, a);
}

/// Normals are recomputed where the skin deforms and turned where parts move rigidly; either
/// way they must equal area-weighted normals recomputed from the posed triangles.
#[test]
fn posed_normals_equal_normals_recomputed_from_the_posed_mesh() {
    let s = synthetic(5.0);
    let poser = Poser::new(&s.rig).unwrap();
    let mut used = vec![false; s.rig.mesh.positions.len()];
    for &i in &s.rig.mesh.indices {
        used[i as usize] = true;
    }
    let rest = poser.pose(&PoseTargets::neutral());
    let mut expected = Vec::new();
    compute_normals(&rest.positions, &rest.indices, &mut expected);
    assert_eq!(
        rest.normals, expected,
        "rest normals must be exactly compute_normals"
    );
    assert!(poser.recomputed_normals() < s.rig.mesh.positions.len());
    for seed in 0..6 {
        let mut c = Chromosome::random(&mut facevo::rng::seeded(50 + seed));
        c.set(33, 1.0).unwrap(); // yaw on, so the rigid parts really turn
        let t = PoseTargets::of_expression(&c.decode().expressions[0]);
        let posed = poser.pose(&t);
        compute_normals(&posed.positions, &posed.indices, &mut expected);
        for (v, (n, e)) in posed.normals.iter().zip(&expected).enumerate() {
            if !used[v] {
                continue; // vertices in the eye openings belong to no triangle
            }
            assert!(
                (*n - *e).length() < 1e-3,
                "seed {seed}, vertex {v}: {n} vs {e}"
            );
        }
    }
}
