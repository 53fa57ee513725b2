//! Back faces of closed parts are culled (`src/render/topology.rs`): on the default head, whose
//! parts are all closed, that may change only the odd pixel against drawing every face double
//! sided.

mod common;

use facevo::genome::Chromosome;
use facevo::mesh::{is_closed, Group, Mesh};
use facevo::pose::Poser;
use facevo::render::{Camera, PosedFrame, RenderSettings};
use facevo::rig::Rig;
use facevo::timeline::{AnimationSettings, Easing};

/// The same triangles regrouped into halves of each part: every half is open, so nothing is
/// culled.
fn open_halves(mesh: &Mesh) -> Mesh {
    let mut groups = Vec::new();
    for g in &mesh.groups {
        let mid = (g.triangles.start + g.triangles.end) / 2;
        for (k, triangles) in [g.triangles.start..mid, mid..g.triangles.end]
            .into_iter()
            .enumerate()
        {
            groups.push(Group {
                name: format!("{}-{k}", g.name),
                vertices: g.vertices.clone(),
                triangles,
                albedo: None,
            });
        }
    }
    Mesh {
        groups,
        ..mesh.clone()
    }
}

#[test]
fn every_part_of_the_default_head_is_closed() {
    let rig = Rig::default_head();
    for g in &rig.mesh.groups {
        let t = &rig.mesh.indices[3 * g.triangles.start as usize..3 * g.triangles.end as usize];
        assert!(is_closed(t), "{} has holes or flipped faces", g.name);
    }
}

#[test]
fn culling_closed_parts_changes_almost_no_pixel() {
    let Some(mut renderer) = common::renderer(RenderSettings {
        width: 160,
        height: 160,
        ..Default::default()
    }) else {
        return;
    };
    let rig = Rig::default_head();
    let poser = Poser::new(&rig).unwrap();
    let camera = Camera::from_hint(&rig.camera);
    // Random individuals turn the head and move every part; take a few of their frames.
    let mut rng = facevo::rng::seeded(7);
    let mut posed = vec![PosedFrame::of_mesh(poser.rest_mesh())];
    let mut mesh = poser.rest_mesh().clone();
    for _ in 0..3 {
        let a = poser.animate(
            &Chromosome::random(&mut rng).decode(),
            &AnimationSettings::timing(10, Easing::default()),
        );
        for f in [a.frame_count() / 3, 2 * a.frame_count() / 3] {
            a.pose_into(f, &mut mesh);
            posed.push(PosedFrame::of_mesh(&mesh));
        }
    }
    let render = |renderer: &mut facevo::render::Renderer, topology: &Mesh| -> Vec<Vec<u8>> {
        renderer
            .render_sequence(topology, &camera, posed.iter().cloned())
            .unwrap()
            .map(|f| f.unwrap().rgba)
            .collect()
    };
    let culled = render(&mut renderer, poser.rest_mesh());
    let double_sided = render(&mut renderer, &open_halves(poser.rest_mesh()));
    // Measured: 22–52 of 25,600 pixels change (mean FLIP 0.0002–0.0007), single pixels at
    // nostrils, lid creases and lip corners, where the generated skin pokes through itself by
    // a fraction of a millimetre and a back face is the nearest surface; culled, the front face
    // behind it shows. Anything more would mean culling hides a visible surface.
    let pixels = 160 * 160;
    for (k, (a, b)) in culled.iter().zip(&double_sided).enumerate() {
        let differing = a.chunks(4).zip(b.chunks(4)).filter(|(p, q)| p != q).count();
        let flip = common::mean_flip(160, 160, a, b);
        assert!(
            differing * 200 < pixels,
            "frame {k}: {differing} of {pixels} pixels differ"
        );
        assert!(flip < 2e-3, "frame {k}: mean FLIP {flip}");
    }
}
