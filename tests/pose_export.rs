//! OBJ export round trip through `tobj` (output must open in mesh tools).

mod common;

use common::synthetic;
use facevo::genome::Chromosome;
use facevo::pose::{export_frames, ExportError, Poser};
use facevo::timeline::{AnimationSettings, Easing};
use glam::Vec3;

#[test]
fn exported_frames_read_back_with_the_rig_vertex_order_and_groups() {
    let s = synthetic(10.0);
    let poser = Poser::new(&s.rig).unwrap();
    let c = Chromosome::random(&mut facevo::rng::seeded(11));
    let anim = poser.animate(
        &c.decode(),
        &AnimationSettings::timing(3, Easing::Smoothstep),
    );
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("pose_export");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();

    let all = export_frames(&anim, "ind-007", None, &dir).unwrap();
    assert_eq!(all.len(), anim.frame_count() as usize);
    assert!(all[1].ends_with("ind-007_0001.obj"));
    let last = anim.frame_count() - 1;
    let one = export_frames(&anim, "ind-007", Some(last), &dir).unwrap();
    assert_eq!(one, vec![all[last as usize].clone()]);
    assert!(matches!(
        export_frames(&anim, "ind-007", Some(last + 1), &dir),
        Err(ExportError::FrameOutOfRange { .. })
    ));

    for (f, path) in all.iter().enumerate() {
        let mut expected = poser.rest_mesh().clone();
        anim.pose_into(f as u32, &mut expected);
        // Vertex order: the v lines are the posed positions, in rig order, bit for bit.
        let text = std::fs::read_to_string(path).unwrap();
        let vs: Vec<Vec3> = text
            .lines()
            .filter_map(|l| l.strip_prefix("v "))
            .map(|l| {
                let c: Vec<f32> = l.split(' ').map(|x| x.parse().unwrap()).collect();
                Vec3::new(c[0], c[1], c[2])
            })
            .collect();
        assert_eq!(vs, expected.positions, "frame {f}");
        // No texture coordinates in the rig, none in the file: faces are `f a//a` (vertex and
        // normal).
        assert!(expected.uvs.is_empty());
        assert!(!text.lines().any(|l| l.starts_with("vt ")), "frame {f}");
        for face in text.lines().filter_map(|l| l.strip_prefix("f ")) {
            for corner in face.split(' ') {
                let (v, n) = corner.split_once("//").expect("f v//vn");
                assert_eq!(v, n, "frame {f}: {face}");
            }
        }

        // Groups: tobj sees one model per rig group, with the same triangles.
        let opts = tobj::LoadOptions {
            triangulate: true,
            single_index: true,
            ..Default::default()
        };
        let (models, _) = tobj::load_obj(path, &opts).unwrap();
        let names: Vec<&str> = models.iter().map(|m| m.name.as_str()).collect();
        assert_eq!(names, ["skin", "eye_l", "eye_r"]);
        for (model, group) in models.iter().zip(&expected.groups) {
            let m = &model.mesh;
            let at = |i: u32| {
                let i = 3 * i as usize;
                Vec3::new(m.positions[i], m.positions[i + 1], m.positions[i + 2])
            };
            let got: Vec<Vec3> = m.indices.iter().map(|&i| at(i)).collect();
            let want: Vec<Vec3> = (3 * group.triangles.start as usize
                ..3 * group.triangles.end as usize)
                .map(|k| expected.positions[expected.indices[k] as usize])
                .collect();
            assert_eq!(got, want, "frame {f}, group {}", group.name);
            assert_eq!(m.normals.len(), m.positions.len());
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
