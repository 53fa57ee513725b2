//! Deformation invariants of the two-level DFFD on the synthetic rig.

mod common;

use common::{synthetic, Synthetic, KEY_XY};
use facevo::dffd::{ControlLabel, DffdError, SibsonError};
use facevo::genome::{Chromosome, Part};
use facevo::pose::{PoseError, PoseTargets, Poser};
use glam::Vec3;

fn rig() -> Synthetic {
    synthetic(5.0)
}

/// Random expression 1 of `seed` with eyes and head neutral: only the skin moves.
fn skin_targets(seed: u64) -> PoseTargets {
    let c = Chromosome::random(&mut facevo::rng::seeded(seed));
    let mut t = PoseTargets::of_expression(&c.decode().expressions[0]);
    t.eyes = Default::default();
    t.head = [0.0; 3];
    t
}

fn displacements(poser: &Poser, t: &PoseTargets) -> Vec<Vec3> {
    let posed = poser.pose(t);
    posed
        .positions
        .iter()
        .zip(&poser.rest_mesh().positions)
        .map(|(p, r)| *p - *r)
        .collect()
}

#[test]
fn composed_map_equals_the_two_levels_applied_in_turn() {
    let s = rig();
    let poser = Poser::new(&s.rig).unwrap();
    let dffd = &poser.dffd().regions()[0];
    let keys = poser.key_point_displacements(&skin_targets(1));
    let p2 = dffd.p2_displacements(&keys);
    // Level 1 leaves the key points (the first 10 of P²) exactly where the genes put them.
    assert_eq!(&p2[..10], &keys[..]);
    let mut composed = s.rig.mesh.positions.clone();
    poser.dffd().apply(&keys, &mut composed);
    for (v, d) in dffd.level2_displacements(&p2) {
        let got = composed[v as usize] - s.rig.mesh.positions[v as usize];
        assert!((got - d).length() < 1e-4, "vertex {v}: {got} vs {d}");
    }
    assert!(dffd.moving_vertices().len() > s.grid.len() / 2);
}

#[test]
fn all_zero_genes_leave_every_vertex_exactly_at_rest() {
    let s = rig();
    let poser = Poser::new(&s.rig).unwrap();
    let neutral = PoseTargets::of_expression(&Chromosome::neutral().decode().expressions[0]);
    let posed = poser.pose(&neutral);
    assert_eq!(posed.positions, s.rig.mesh.positions);
}

#[test]
fn key_points_move_by_exactly_gene_times_limit() {
    let s = rig();
    let poser = Poser::new(&s.rig).unwrap();
    for seed in 0..5 {
        let t = skin_targets(seed);
        let keys = poser.key_point_displacements(&t);
        let d = displacements(&poser, &t);
        for (k, key) in s.rig.key_points.iter().enumerate() {
            let g = t.key_points[k];
            let expected = Vec3::new(g[0] as f32, g[1] as f32, g[2] as f32) * key.limits;
            assert_eq!(keys[k], expected);
            let field = poser.dffd().regions()[0]
                .displacement_at(key.position, &keys)
                .unwrap();
            assert!(
                (field - expected).length() < 1e-5,
                "key {k}: {field} vs {expected}"
            );
            // The synthetic grid has a vertex on every key point, with mask 1.
            let v = s
                .grid
                .clone()
                .find(|&v| (s.rig.mesh.positions[v] - key.position).length() < 1e-4)
                .unwrap();
            assert_eq!(s.rig.mask[v], 1.0);
            assert!(
                (d[v] - expected).length() < 1e-4,
                "vertex {v}: {} vs {expected}",
                d[v]
            );
        }
    }
}

#[test]
fn vertices_with_mask_zero_never_move() {
    let s = rig();
    let poser = Poser::new(&s.rig).unwrap();
    let zero: Vec<usize> = (0..s.rig.mask.len())
        .filter(|&v| s.rig.mask[v] == 0.0)
        .collect();
    assert!(zero.len() > 100, "the rig must have a masked-off border");
    for seed in 10..15 {
        let d = displacements(&poser, &skin_targets(seed));
        for &v in &zero {
            assert_eq!(d[v], Vec3::ZERO, "vertex {v} has mask 0 but moved");
        }
    }
}

fn near(p: Vec3, keys: std::ops::Range<usize>, radius: f32) -> bool {
    keys.into_iter()
        .any(|k| (p.truncate() - glam::Vec2::from(KEY_XY[k])).length() < radius)
}

/// Largest movement of `quiet` (grid vertices near the other part's key points) when only
/// `parts` move, and the largest key-point move that caused it.
fn leak(poser: &Poser, seed: u64, parts: &[Part], quiet: &[usize]) -> (f32, f32) {
    let full = skin_targets(seed);
    let mut t = PoseTargets::neutral();
    for &p in parts {
        t.set_part(p, &full);
    }
    let biggest = poser
        .key_point_displacements(&t)
        .iter()
        .map(|d| d.length())
        .fold(0.0, f32::max);
    let d = displacements(poser, &t);
    (
        quiet.iter().map(|&v| d[v].length()).fold(0.0, f32::max),
        biggest,
    )
}

/// Locality across regions: brows alone must not move the mouth (within 10 mm of key points
/// 7–10) and the mouth alone must not move the brows (within 10 mm of key points 1–6).
///
/// Tolerance for any rig: 2 % of the largest key-point move (0.2 mm for a 10 mm brow raise,
/// under a pixel at 256² for a 230 mm head) — what a viewer cannot see. On this rig the bound
/// is exact: Sibson coordinates are exactly 0 beyond natural neighbours, and the fixed nose
/// anchors separate the brows' level-1 neighbourhoods from the mouth's, so nothing leaks.
/// (Without those anchors, level-1 triangles span the face and the mouth moved the brows by
/// 6 % of its own motion — a rig must anchor the nose.)
#[test]
fn brows_and_mouth_move_independently() {
    let s = rig();
    let poser = Poser::new(&s.rig).unwrap();
    let positions = &s.rig.mesh.positions;
    let mouth: Vec<usize> = s
        .grid
        .clone()
        .filter(|&v| near(positions[v], 6..10, 10.0))
        .collect();
    let brows: Vec<usize> = s
        .grid
        .clone()
        .filter(|&v| near(positions[v], 0..6, 10.0))
        .collect();
    assert!(mouth.len() > 20 && brows.len() > 40);
    for seed in 20..30 {
        for (parts, quiet, name) in [
            (&[Part::BrowL, Part::BrowR][..], &mouth, "mouth"),
            (&[Part::Mouth][..], &brows, "brows"),
        ] {
            let (moved, biggest) = leak(&poser, seed, parts, quiet);
            assert!(biggest > 1.0);
            assert!(
                moved <= 0.02 * biggest,
                "seed {seed}: the {name} moved {moved} mm for key moves up to {biggest} mm"
            );
            assert_eq!(
                moved, 0.0,
                "seed {seed}: the nose anchors should stop all leaks"
            );
        }
    }
}

/// Neighbouring vertices move alike: over every skin edge, the change in displacement is at
/// most (largest key move) × (edge length) / 2 mm. Sibson coordinates change by at most about
/// 1 per control spacing; the finest spacing here is the 5 mm between a key point and the
/// nearest lattice control, and 2 mm leaves a factor 2.5 for the level-1 gradients.
#[test]
fn displacement_is_continuous_over_mesh_edges() {
    let s = rig();
    let poser = Poser::new(&s.rig).unwrap();
    let rest = &s.rig.mesh.positions;
    let skin = s.rig.mesh.group("skin").unwrap().triangles.clone();
    let mut worst = 0.0f32;
    for seed in 30..35 {
        let t = skin_targets(seed);
        let biggest = poser
            .key_point_displacements(&t)
            .iter()
            .map(|d| d.length())
            .fold(0.0, f32::max);
        let d = displacements(&poser, &t);
        for tri in skin.clone() {
            let idx = [0, 1, 2].map(|k| s.rig.mesh.indices[3 * tri as usize + k] as usize);
            for (a, b) in [(idx[0], idx[1]), (idx[1], idx[2]), (idx[2], idx[0])] {
                let ratio = (d[a] - d[b]).length() / ((rest[a] - rest[b]).length() * biggest);
                worst = worst.max(ratio);
                assert!(
                    ratio <= 0.5,
                    "seed {seed}, edge {a}-{b}: ratio {ratio} per mm"
                );
            }
        }
    }
    assert!(worst > 0.0);
}

/// With all symmetric flags on (and the lip mids' own Δx at 0, since they sit on the midline),
/// the right half of the face mirrors the left: d(−x, y) = (−dx, dy, dz)(x, y).
#[test]
fn symmetric_flags_mirror_the_right_side() {
    let s = rig();
    let poser = Poser::new(&s.rig).unwrap();
    let mirror = common::mirror_map(&s.rig.mesh.positions);
    assert!(mirror.iter().filter(|m| m.is_some()).count() > s.grid.len());
    for seed in 40..45 {
        let mut c = Chromosome::random(&mut facevo::rng::seeded(seed));
        for (n, v) in [(13, 1.0), (20, 1.0), (31, 1.0), (25, 0.0), (27, 0.0)] {
            c.set(n, v).unwrap();
        }
        let mut t = PoseTargets::of_expression(&c.decode().expressions[0]);
        t.head = [0.0; 3];
        t.eyes.iter_mut().for_each(|e| {
            e.gaze_h = 0.0; // conjugate gaze does not mirror; the lids do
            e.gaze_v = 0.0;
        });
        let d = displacements(&poser, &t);
        for (v, m) in mirror.iter().enumerate() {
            let Some(m) = *m else { continue };
            let mirrored = Vec3::new(-d[v].x, d[v].y, d[v].z);
            assert!(
                (d[m] - mirrored).length() < 1e-3,
                "seed {seed}: vertex {v} moved {} but its mirror {m} moved {}",
                d[v],
                d[m]
            );
        }
    }
}

#[test]
fn bad_rigs_are_errors_not_panics() {
    let base = rig().rig;
    let mut r = base.clone();
    r.mesh.positions[s_grid_corner(&base)] = Vec3::new(200.0, 0.0, 0.0);
    r.mask[s_grid_corner(&base)] = 1.0;
    assert!(matches!(
        Poser::new(&r),
        Err(PoseError::Dffd(DffdError::VertexOutsideHull { .. }))
    ));

    let mut r = base.clone();
    r.controls.push(Vec3::new(0.0, 300.0, 0.0));
    assert!(matches!(
        Poser::new(&r),
        Err(PoseError::Dffd(DffdError::ControlOutsideHull { .. }))
    ));

    let mut r = base.clone();
    r.controls.push(r.key_points[4].position + Vec3::Z);
    let e = Poser::new(&r).err().unwrap();
    assert!(
        matches!(
            e,
            PoseError::Dffd(DffdError::ControlSet {
                level: 2,
                source: SibsonError::DuplicateControl {
                    other: ControlLabel::KeyPoint(4),
                    ..
                }
            })
        ),
        "{e}"
    );
    assert!(e.to_string().contains("key point 5"), "{e}");

    let mut r = base.clone();
    r.eyes[1].lid_weights.pop();
    assert!(matches!(
        Poser::new(&r),
        Err(PoseError::LidWeightsLength { eye: 1, .. })
    ));

    let mut r = base.clone();
    r.eyes[0].group = "eyeball_left".into();
    assert!(matches!(
        Poser::new(&r),
        Err(PoseError::MissingEyeGroup { eye: 0, .. })
    ));

    let mut r = base.clone();
    r.mesh.indices[7] = r.mesh.positions.len() as u32;
    assert!(matches!(
        Poser::new(&r),
        Err(PoseError::BadIndex { position: 7, .. })
    ));

    let mut r = base;
    r.mask[3] = f32::NAN;
    assert!(matches!(
        Poser::new(&r),
        Err(PoseError::Dffd(DffdError::BadMask { vertex: 3, .. }))
    ));
}

/// Vertex 0 is the grid's bottom-left corner (mask 0 there).
fn s_grid_corner(_: &facevo::rig::Rig) -> usize {
    0
}
