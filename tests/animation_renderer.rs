//! `batch::AnimationRenderer`: frames of held poses are repeated, not re-rendered, and equal
//! what rendering every frame would give.

use facevo::animation::{lod_triangles, AnimationRenderer};
use facevo::genome::{gene_by_name, Chromosome};
use facevo::pose::Poser;
use facevo::render::{Camera, PosedFrame, RenderError, RenderSettings, Renderer};
use facevo::rig::Rig;
use facevo::timeline::{AnimationSettings, Easing};

fn set(c: &mut Chromosome, name: &str, v: f64) {
    c.set(gene_by_name(name).unwrap().number, v).unwrap();
}

#[test]
fn held_frames_match_a_full_render() {
    let settings = RenderSettings {
        width: 48,
        height: 48,
        msaa: 1,
        ..RenderSettings::default()
    };
    let rig = Rig::default_head();
    let mut studio = match AnimationRenderer::new(&rig, settings.clone()) {
        Ok(s) => s,
        Err(e) => {
            let no_adapter = matches!(
                e,
                facevo::animation::AnimationError::Render(RenderError::NoAdapter { .. })
            );
            assert!(no_adapter, "{e}");
            assert!(
                !std::env::var("CI").is_ok_and(|v| v == "true"),
                "CI=true and no Vulkan adapter: install mesa-vulkan-drivers"
            );
            eprintln!("!!!!!!!! SKIPPED GPU TEST: no Vulkan adapter (install mesa-vulkan-drivers)");
            return;
        }
    };
    // Mouth: hold 3 steps, move 2, hold 2 at the smile, return over 2 (frame cap 10 → ×0.1).
    let mut c = Chromosome::neutral();
    set(&mut c, "expr1.mouth.y7", 1.0);
    set(&mut c, "expr1.mouth.y8", 1.0);
    for (gene, v) in [
        ("p1_hold", 0.3),
        ("p1_move", 0.2),
        ("p2_hold", 0.2),
        ("p2_move", 0.2),
        ("return", 1.0),
    ] {
        set(&mut c, &format!("timing1.mouth.{gene}"), v);
    }
    let timing = AnimationSettings::timing(10, Easing::Linear);
    let frames = studio.render(&c, &timing).unwrap();
    assert_eq!(frames.len(), 10);
    assert_eq!(studio.frame_count(&c, &timing), 10);
    // The count comes from the timeline alone; it agrees with the posed animation's.
    let poser = Poser::new(&rig).unwrap();
    let mut rng = facevo::rng::seeded(7);
    for cap in [1, 10, 37] {
        let t = AnimationSettings::timing(cap, Easing::default());
        for _ in 0..4 {
            let r = Chromosome::random(&mut rng);
            let posed = poser.animate(&r.decode(), &t).frame_count();
            assert_eq!(studio.frame_count(&r, &t), posed, "frame cap {cap}");
        }
    }

    // Every frame rendered on its own, on the mesh the studio's `lod` picks.
    let lod =
        lod_triangles(&rig, &settings).map_or_else(|| rig.clone(), |n| rig.level_of_detail(n));
    assert_eq!(studio.triangle_count(), lod.mesh.triangle_count());
    let poser = Poser::new(&lod).unwrap();
    let animation = poser.animate(&c.decode(), &AnimationSettings::timing(10, Easing::Linear));
    let mut renderer = Renderer::new(settings).unwrap();
    let camera = Camera::from_hint(&rig.camera);
    let all: Vec<_> = renderer
        .render_sequence(
            poser.rest_mesh(),
            &camera,
            animation.frames().map(PosedFrame::from),
        )
        .unwrap()
        .collect::<Result<_, _>>()
        .unwrap();
    for (k, (a, b)) in frames.iter().zip(&all).enumerate() {
        assert!(a.rgba == b.rgba, "frame {k} differs from a full render");
    }
    // Holds really repeat, and the move really moves.
    assert!(frames[0].rgba == frames[3].rgba);
    assert!(frames[5].rgba == frames[7].rgba);
    assert!(frames[3].rgba != frames[5].rgba);
    assert!(frames[9].rgba == frames[0].rgba);
}
