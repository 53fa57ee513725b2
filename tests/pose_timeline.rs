//! Posing over a whole animation: timeline states → targets → meshes.

mod common;

use common::synthetic;
use facevo::genome::{Chromosome, Part, EXPRESSION_GENES, PROCESS_OFFSET};
use facevo::pose::{key_points_of, Poser};
use facevo::timeline::{AnimationSettings, Easing, Expr};
use glam::Vec3;

fn random(seed: u64) -> Chromosome {
    Chromosome::random(&mut facevo::rng::seeded(seed))
}

/// Zero expression genes with random timing: every frame of the animation is exactly the rest
/// mesh.
#[test]
fn zero_expression_genes_give_the_rest_mesh_on_every_frame() {
    let s = synthetic(5.0);
    let poser = Poser::new(&s.rig).unwrap();
    for seed in 0..3 {
        let mut c = random(seed);
        for k in 0..2 {
            for n in 1..=EXPRESSION_GENES {
                c.set(k * PROCESS_OFFSET + n, 0.0).unwrap();
            }
        }
        let anim = poser.animate(
            &c.decode(),
            &AnimationSettings::timing(10, Easing::Smoothstep),
        );
        assert!(anim.frame_count() > 1);
        for (f, mesh) in anim.frames().enumerate() {
            assert_eq!(
                mesh.positions, s.rig.mesh.positions,
                "seed {seed}, frame {f}"
            );
        }
    }
}

/// At every frame where a brow or the mouth shows exactly its target k, its key points (grid
/// vertices in the synthetic rig, mask 1) sit at rest + gene × limit of expression k.
#[test]
fn key_points_reach_gene_times_limit_when_their_part_reaches_its_target() {
    let s = synthetic(5.0);
    let poser = Poser::new(&s.rig).unwrap();
    let key_vertex: Vec<usize> = s
        .rig
        .key_points
        .iter()
        .map(|k| {
            s.grid
                .clone()
                .find(|&v| (s.rig.mesh.positions[v] - k.position).length() < 1e-4)
                .unwrap()
        })
        .collect();
    let mut checked = 0;
    for seed in 0..8 {
        let mut c = random(100 + seed);
        for n in [32, 33, 34, 99, 100, 101] {
            c.set(n, 0.0).unwrap(); // head still, so key points are not rotated
        }
        let d = c.decode();
        let anim = poser.animate(&d, &AnimationSettings::timing(6, Easing::Smoothstep));
        let mut mesh = poser.rest_mesh().clone();
        for f in 0..anim.frame_count() {
            anim.pose_into(f, &mut mesh);
            let states = anim.timeline().weights(f);
            for part in [Part::BrowL, Part::BrowR, Part::Mouth] {
                let st = states[part.index()];
                let shown = match (st.from, st.to, st.t) {
                    (a, b, _) if a == b => a,
                    (_, b, 1.0) => b,
                    (a, _, 0.0) => a,
                    _ => continue,
                };
                let k = match shown {
                    Expr::Target1 => 0,
                    Expr::Target2 => 1,
                    Expr::Neutral => continue,
                };
                let genes = d.expressions[k].effective_key_points();
                for kp in key_points_of(part) {
                    let g = genes[kp];
                    let expected = Vec3::new(g[0] as f32, g[1] as f32, g[2] as f32)
                        * s.rig.key_points[kp].limits;
                    let v = key_vertex[kp];
                    let got = mesh.positions[v] - s.rig.mesh.positions[v];
                    assert!(
                        (got - expected).length() < 1e-4,
                        "seed {seed} frame {f} key point {}: moved {got}, genes say {expected}",
                        kp + 1
                    );
                    checked += 1;
                }
            }
        }
    }
    assert!(checked > 100, "only {checked} key-point checks ran");
}

/// Frame to frame, nothing jumps further than the largest key move over a whole move segment.
#[test]
fn frames_change_smoothly_when_moves_are_long() {
    let s = synthetic(5.0);
    let poser = Poser::new(&s.rig).unwrap();
    let mut c = random(7);
    for part in 0..6 {
        for k in 0..2 {
            let base = k * PROCESS_OFFSET + EXPRESSION_GENES + 5 * part + 1;
            c.set(base + 1, 1.0).unwrap(); // P1-m = whole frame cap
            c.set(base + 3, 1.0).unwrap(); // P2-m
        }
    }
    let anim = poser.animate(&c.decode(), &AnimationSettings::timing(20, Easing::Linear));
    let frames: Vec<_> = anim.frames().map(|m| m.positions).collect();
    let worst = frames
        .windows(2)
        .map(|w| {
            w[0].iter()
                .zip(&w[1])
                .map(|(a, b)| (*a - *b).length())
                .fold(0.0, f32::max)
        })
        .fold(0.0, f32::max);
    // 20-step linear moves: each frame covers 1/20 of a move; head turns (≤ 30° about a pivot
    // up to ~200 mm away) dominate with ~100 mm per move → ≤ 10 mm per frame.
    assert!(worst < 10.0, "a frame jumped {worst} mm");
}
