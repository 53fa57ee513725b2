//! glTF export checked with an independent reader (the `gltf` crate) and the structure rules of
//! glTF 2.0: accessors inside their views and buffers, POSITION min/max present and exact, the
//! BIN chunk as long as the buffer, sampler times at k / fps. Then the scene is evaluated as a
//! viewer would (node transforms with the animated rotations, morph targets with the animated
//! weights) at every frame and compared with the poser's own posed mesh, head and eyes included.

mod common;

use facevo::genome::Chromosome;
use facevo::pose::{glb_bytes, Poser};
use facevo::rig::Rig;
use facevo::timeline::{AnimationSettings, Easing};
use glam::{Mat4, Quat, Vec3};
use std::collections::HashMap;

/// A chromosome whose animation turns the head and both eyes.
fn moving_chromosome(poser: &Poser) -> Chromosome {
    common::chromosome_where(
        poser,
        200,
        "turns the head on all axes and both eyes",
        |anim| {
            (0..anim.frame_count()).any(|f| {
                let t = anim.targets(f);
                t.head.iter().all(|&a| a != 0.0) && t.eyes.iter().all(|e| e.gaze_h != 0.0)
            })
        },
    )
}

fn element_size(a: &gltf::Accessor) -> usize {
    a.data_type().size() * a.dimensions().multiplicity()
}

#[test]
fn glb_parses_is_in_bounds_and_plays_the_posed_frames() {
    let rig = Rig::default_head();
    let poser = Poser::new(&rig).unwrap();
    let c = moving_chromosome(&poser);
    let anim = poser.animate(
        &c.decode(),
        &AnimationSettings::timing(3, Easing::Smoothstep),
    );
    let fps = 24.0;
    let bytes = glb_bytes(&anim, "ind-042", fps).unwrap();
    assert_eq!(
        bytes,
        glb_bytes(&anim, "ind-042", fps).unwrap(),
        "deterministic"
    );

    let g = gltf::Gltf::from_slice(&bytes).expect("the gltf crate parses and validates it");
    let blob = g.blob.as_deref().expect("a BIN chunk");
    let doc = &g.document;

    // Buffers, views, accessors: everything inside what holds it.
    let buffers: Vec<_> = doc.buffers().collect();
    assert_eq!(buffers.len(), 1);
    assert!(buffers[0].length() <= blob.len() && blob.len() - buffers[0].length() < 4);
    for v in doc.views() {
        assert!(
            v.offset() + v.length() <= v.buffer().length(),
            "view {}",
            v.index()
        );
        assert_eq!(v.offset() % 4, 0);
    }
    for a in doc.accessors() {
        let v = a.view().expect("no sparse or empty accessors");
        assert!(a.count() > 0);
        assert!(
            a.offset() + a.count() * element_size(&a) <= v.length(),
            "accessor {} {:?} overruns its view",
            a.index(),
            a.name()
        );
    }

    // Read every float accessor (all of ours are tightly packed f32 or u32).
    let data = |a: &gltf::Accessor| -> Vec<f32> {
        let v = a.view().unwrap();
        let start = v.offset() + a.offset();
        let bytes = &blob[start..start + a.count() * element_size(a)];
        bytes
            .chunks_exact(4)
            .map(|b| f32::from_le_bytes(b.try_into().unwrap()))
            .collect()
    };
    let check_bounds = |a: &gltf::Accessor| {
        let (min, max) = (
            a.min().expect("POSITION min"),
            a.max().expect("POSITION max"),
        );
        let vals = data(a);
        for k in 0..3 {
            let col = vals.iter().skip(k).step_by(3);
            let lo = col.clone().copied().fold(f32::INFINITY, f32::min);
            let hi = col.copied().fold(f32::NEG_INFINITY, f32::max);
            assert_eq!(
                min[k].as_f64().unwrap() as f32,
                lo,
                "{:?} min[{k}]",
                a.name()
            );
            assert_eq!(
                max[k].as_f64().unwrap() as f32,
                hi,
                "{:?} max[{k}]",
                a.name()
            );
        }
    };

    // Meshes: base attributes and morph targets.
    struct Part {
        positions: Vec<Vec3>,
        targets: Vec<Vec<Vec3>>,
    }
    let vec3s = |v: Vec<f32>| -> Vec<Vec3> { v.chunks_exact(3).map(Vec3::from_slice).collect() };
    let mut parts = HashMap::new();
    let mut total_vertices = 0;
    let mut total_triangles = 0;
    // An untextured rig: one primitive per part, no texture coordinates, images or textures.
    assert_eq!(doc.images().count(), 0);
    assert_eq!(doc.textures().count(), 0);
    assert_eq!(doc.samplers().count(), 0);
    let materials: Vec<_> = doc
        .materials()
        .map(|m| m.name().unwrap().to_string())
        .collect();
    assert_eq!(materials, ["skin", "eye"]);
    for m in doc.meshes() {
        assert_eq!(m.primitives().count(), 1, "{:?}", m.name());
        let p = m.primitives().next().unwrap();
        assert!(p.get(&gltf::Semantic::TexCoords(0)).is_none());
        let pos = p.get(&gltf::Semantic::Positions).unwrap();
        check_bounds(&pos);
        let colours = p.get(&gltf::Semantic::Colors(0)).expect("COLOR_0");
        assert_eq!(colours.count(), pos.count());
        assert_eq!(
            p.get(&gltf::Semantic::Normals).unwrap().count(),
            pos.count()
        );
        let idx = p.indices().unwrap();
        let indices: Vec<u32> = {
            let v = idx.view().unwrap();
            let s = v.offset() + idx.offset();
            blob[s..s + 4 * idx.count()]
                .chunks_exact(4)
                .map(|b| u32::from_le_bytes(b.try_into().unwrap()))
                .collect()
        };
        assert!(indices.iter().all(|&i| (i as usize) < pos.count()));
        total_vertices += pos.count();
        total_triangles += indices.len() / 3;
        let mut targets = Vec::new();
        for t in p.morph_targets() {
            let tp = t.positions().expect("target POSITION");
            check_bounds(&tp);
            assert_eq!(tp.count(), pos.count());
            targets.push(vec3s(data(&tp)));
        }
        parts.insert(
            m.index(),
            Part {
                positions: vec3s(data(&pos)),
                targets,
            },
        );
    }
    assert_eq!(total_vertices, rig.mesh.positions.len());
    assert_eq!(total_triangles, rig.mesh.triangle_count());

    // The animation: times at k / fps for every frame, one channel per animated node.
    let anims: Vec<_> = doc.animations().collect();
    assert_eq!(anims.len(), 1);
    let frames = anim.frame_count() as usize;
    let mut rotations: HashMap<usize, Vec<Quat>> = HashMap::new();
    let mut weights: HashMap<usize, Vec<f32>> = HashMap::new();
    for ch in anims[0].channels() {
        let s = ch.sampler();
        assert_eq!(s.interpolation(), gltf::animation::Interpolation::Linear);
        let times = data(&s.input());
        assert_eq!(times.len(), frames);
        for (k, t) in times.iter().enumerate() {
            assert!((t - k as f32 / fps).abs() < 1e-6, "time {k}: {t}");
        }
        assert_eq!(s.input().min().unwrap()[0].as_f64().unwrap() as f32, 0.0);
        assert_eq!(
            s.input().max().unwrap()[0].as_f64().unwrap() as f32,
            times[frames - 1]
        );
        let out = data(&s.output());
        let node = ch.target().node().index();
        match ch.target().property() {
            gltf::animation::Property::Rotation => {
                assert_eq!(out.len(), 4 * frames);
                rotations.insert(node, out.chunks_exact(4).map(Quat::from_slice).collect());
            }
            gltf::animation::Property::MorphTargetWeights => {
                weights.insert(node, out);
            }
            other => panic!("unexpected channel {other:?}"),
        }
    }
    assert_eq!(rotations.len(), 3, "head and both eyes turn");
    assert_eq!(weights.len(), 1, "the face morphs");

    // Evaluate the scene at each frame as a viewer does and compare with the poser. The file
    // holds the face (every vertex outside the eyeballs, in rig order) and each eyeball's range.
    let scene = doc.default_scene().unwrap();
    let eye_ranges: Vec<std::ops::Range<usize>> = rig
        .eyes
        .iter()
        .map(|e| {
            let g = rig.mesh.group(&e.group).unwrap();
            g.vertices.start as usize..g.vertices.end as usize
        })
        .collect();
    let mut expected = poser.rest_mesh().clone();
    let mut worst = 0.0f32;
    for k in 0..frames {
        let mut by_name: HashMap<String, Vec<Vec3>> = HashMap::new();
        let mut stack: Vec<(gltf::Node, Mat4)> =
            scene.nodes().map(|n| (n, Mat4::IDENTITY)).collect();
        while let Some((n, parent)) = stack.pop() {
            let (t, r, s) = n.transform().decomposed();
            let r = rotations
                .get(&n.index())
                .map_or(Quat::from_array(r), |q| q[k]);
            let m = parent * Mat4::from_scale_rotation_translation(Vec3::from(s), r, Vec3::from(t));
            if let Some(mesh) = n.mesh() {
                let part = &parts[&mesh.index()];
                let n_targets = part.targets.len();
                let w = weights
                    .get(&n.index())
                    .map(|w| &w[k * n_targets..(k + 1) * n_targets]);
                let world = part.positions.iter().enumerate().map(|(v, p)| {
                    let mut p = *p;
                    for (t, &wt) in part.targets.iter().zip(w.unwrap_or(&[])) {
                        p += wt * t[v];
                    }
                    m.transform_point3(p)
                });
                let name = mesh
                    .name()
                    .unwrap()
                    .trim_start_matches("ind-042 ")
                    .to_string();
                by_name.insert(name, world.collect());
            }
            stack.extend(n.children().map(|c| (c, m)));
        }
        anim.pose_into(k as u32, &mut expected);
        let mut face = by_name["face"].iter();
        for (v, want) in expected.positions.iter().enumerate() {
            let got = match eye_ranges.iter().position(|r| r.contains(&v)) {
                Some(e) => by_name[&rig.eyes[e].group][v - eye_ranges[e].start],
                None => *face.next().expect("face vertices"),
            };
            worst = worst.max(got.distance(*want));
        }
        assert!(face.next().is_none());
    }
    // Model units are millimetres; the head spans ~200 mm.
    assert!(
        worst < 1e-3,
        "a vertex is {worst} mm from where the poser puts it"
    );
}

/// The glTF of the neutral face on the default head, `frame_cap` frames a process, at `fps`.
fn neutral_glb(frame_cap: u32, fps: f32) -> Result<Vec<u8>, facevo::pose::ExportError> {
    let rig = Rig::default_head();
    let poser = Poser::new(&rig).unwrap();
    let anim = poser.animate(
        &Chromosome::neutral().decode(),
        &AnimationSettings::timing(frame_cap, Easing::Smoothstep),
    );
    glb_bytes(&anim, "still", fps)
}

#[test]
fn a_neutral_animation_has_no_morph_targets_and_bad_fps_is_refused() {
    let bytes = neutral_glb(3, 20.0).unwrap();
    let g = gltf::Gltf::from_slice(&bytes).unwrap();
    assert!(g
        .document
        .meshes()
        .all(|m| m.primitives().all(|p| p.morph_targets().count() == 0)));
    let e = neutral_glb(3, 0.0).unwrap_err().to_string();
    assert!(e.contains("fps 0"), "{e}");
}

#[test]
fn only_facevos_own_gltf_counts_as_its_export() {
    let bytes = neutral_glb(1, 20.0).unwrap();
    let dir = std::env::temp_dir().join(format!("facevo-glb-own-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("still.glb");
    std::fs::write(&path, &bytes).unwrap();
    assert!(facevo::pose::is_exported_glb(&path));
    // The same file from another generator (a name of the same length keeps the chunk's).
    let needle = b"\"generator\":\"facevo ";
    let at = (bytes.windows(needle.len()).position(|w| w == needle))
        .expect("facevo's generator in the JSON chunk");
    let mut other = bytes.clone();
    other[at + 13..at + 19].copy_from_slice(b"Blendr");
    std::fs::write(&path, &other).unwrap();
    assert!(gltf::Gltf::from_slice(&other).is_ok());
    assert!(!facevo::pose::is_exported_glb(&path));
    std::fs::write(&path, b"glTF but not really").unwrap();
    assert!(!facevo::pose::is_exported_glb(&path));
    std::fs::remove_dir_all(&dir).unwrap();
}
