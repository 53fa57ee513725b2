//! Face goldens (docs/golden.md): the default head at 256² with the default
//! [`RenderSettings`] (MSAA 4, shadows) on lavapipe. `golden/face/<case>.png` holds one part at
//! a strong value each, plus seeded random individuals at their middle frame;
//! `golden/face-gif/frame-NN.png` holds the rendered frames of one whole animation, checked
//! against its encoded and decoded GIF.
//!
//! An expression case is a chromosome built from named genes ([`face`]) with process 1 only:
//! each part involved moves over the whole phase (`p1_move = 1`), so its target is reached on the
//! last frame, and that frame is the one rendered. Only the needed frame is posed and rendered.
//! Bless with `FACEVO_BLESS=face/smile` (or `face`, `face-gif`, `all`); see `docs/golden.md`.

#[macro_use]
mod common;

use common::{bless_if_requested, compare, compare_with_golden, renderer};
use facevo::animation::{lod_triangles, AnimationRenderer};
use facevo::encode::{decode_gif, gif_bytes, GifOptions};
use facevo::frame::Frame;
use facevo::genome::{gene_by_name, Chromosome};
use facevo::pose::{PoseTargets, Poser};
use facevo::render::{Camera, RenderSettings, Renderer};
use facevo::rig::Rig;
use facevo::timeline::{AnimationSettings, Easing};
use std::sync::{Mutex, OnceLock};

/// Frames per process (SPEC §3 default). Only one frame per case is rendered, so it costs nothing.
const FRAME_CAP: u32 = 10;

/// Mean FLIP a face frame may differ from its golden. Set on lavapipe (llvmpipe, LLVM 15.0.6,
/// 256 bits; Mesa 22.3.6), where the goldens were made: a rerun there gives exactly 0. Far below
/// the render goldens' 0.01, because the eyes are small: gaze up is only 0.0022 from the neutral
/// golden in whole-image mean FLIP, gaze left 0.0037, lids wide 0.0030 (see
/// [`every_face_golden_is_far_from_neutral_and_its_neighbours`]). 0.001 keeps every case over
/// twice the threshold from its neighbours; the price is little room for other Mesa versions.
const FACE_MAX_MEAN_FLIP: f32 = 0.001;

/// Mean FLIP a decoded GIF frame may differ from its rendered golden, on the same lavapipe.
/// GIF quantisation (one 256-colour palette per animation) costs 0.0131 to 0.0132 per frame of
/// the smile animation; the bound adds an eighth for palette changes. The smile's extreme frame
/// against the neutral frame-00 is far above it ([`smile_gif_has_its_frames_delays_loop_and_pictures`]).
const GIF_MAX_MEAN_FLIP: f32 = 0.015;

/// The default head, prepared once for all cases, and one renderer they take turns on.
struct Studio {
    poser: Poser,
    camera: Camera,
    renderer: Mutex<Renderer>,
    adapter: String,
}

fn studio() -> Option<&'static Studio> {
    static STUDIO: OnceLock<Option<Studio>> = OnceLock::new();
    STUDIO.get_or_init(|| open_studio(None)).as_ref()
}

/// The default head simplified as `--lod auto` simplifies it at 256², on its own renderer.
fn lod_studio() -> Option<&'static Studio> {
    static STUDIO: OnceLock<Option<Studio>> = OnceLock::new();
    STUDIO
        .get_or_init(|| {
            let rig = Rig::default_head();
            let n = lod_triangles(&rig, &RenderSettings::default())
                .expect("auto simplifies the default head at 256²");
            open_studio(Some(n))
        })
        .as_ref()
}

fn open_studio(lod: Option<usize>) -> Option<Studio> {
    let renderer = renderer(RenderSettings::default())?;
    let full = Rig::default_head();
    let rig = lod.map_or_else(|| full.clone(), |n| full.level_of_detail(n));
    Some(Studio {
        poser: Poser::new(&rig).expect("the default head poses"),
        camera: Camera::from_hint(&rig.camera),
        adapter: renderer.adapter_description(),
        renderer: Mutex::new(renderer),
    })
}

/// The neutral chromosome with `genes` set by name, and `timing1.<part>.p1_move = 1` for each
/// part they belong to. Pair flags (`brows.symmetric`, `eyes.symmetric`) have no timing of their
/// own: set both sides' genes instead.
fn face(genes: &[(&str, f64)]) -> Chromosome {
    let mut c = Chromosome::neutral();
    let mut set = |name: &str, value: f64| {
        let info = gene_by_name(name).unwrap_or_else(|| panic!("no gene named {name}"));
        c.set(info.number, value)
            .unwrap_or_else(|e| panic!("{name} = {value}: {e}"));
        info.part
    };
    for &(name, value) in genes {
        let part = set(name, value);
        let timing = format!("timing1.{part}.p1_move");
        assert!(
            gene_by_name(&timing).is_some(),
            "{name}: part {part} has no timing of its own; set both sides' genes"
        );
        set(&timing, 1.0);
    }
    c
}

/// Which frame of the animation a case shows.
#[derive(Clone, Copy)]
enum At {
    /// The last frame: where a [`face`] case's target is fully shown.
    Target,
    /// Frame `frame_count / 2`.
    Middle,
}

/// Poses and renders one frame of `chromosome`'s animation; `None` without an adapter.
fn render_frame(chromosome: &Chromosome, at: At) -> Option<(Frame, String)> {
    Some(render_frame_on(studio()?, chromosome, at))
}

fn render_frame_on(s: &Studio, chromosome: &Chromosome, at: At) -> (Frame, String) {
    let decoded = chromosome.decode();
    let animation = s.poser.animate(
        &decoded,
        &AnimationSettings::timing(FRAME_CAP, Easing::default()),
    );
    let frame = match at {
        At::Target => {
            let last = animation.frame_count() - 1;
            assert_eq!(
                animation.targets(last),
                PoseTargets::of_expression(&decoded.expressions[0]),
                "the last frame should show target expression 1 fully"
            );
            last
        }
        At::Middle => animation.frame_count() / 2,
    };
    let mut mesh = s.poser.rest_mesh().clone();
    animation.pose_into(frame, &mut mesh);
    let rendered = s
        .renderer
        .lock()
        .unwrap()
        .render_mesh(&mesh, &s.camera)
        .expect("the face renders");
    (rendered, s.adapter.clone())
}

fn target(genes: &[(&str, f64)]) -> Option<(Frame, String)> {
    render_frame(&face(genes), At::Target)
}

/// A basic emotion of `render --demo` (`assets/demo.json`) at its peak: its expression 1 fully
/// shown, which is what its animation holds after process 1.
fn emotion(name: &str) -> Option<(Frame, String)> {
    Some(emotion_on(studio()?, name))
}

fn emotion_on(s: &Studio, name: &str) -> (Frame, String) {
    let design = (facevo::iga::archetypes::demo_designs().into_iter())
        .find(|d| d.name == name)
        .unwrap_or_else(|| panic!("the demo has no design {name:?}"));
    let peak = PoseTargets::of_expression(&design.chromosome.decode().expressions[0]);
    let rendered = s
        .renderer
        .lock()
        .unwrap()
        .render_mesh(&s.poser.pose(&peak), &s.camera)
        .expect("the face renders");
    (rendered, s.adapter.clone())
}

fn random_middle(seed: u64) -> Option<(Frame, String)> {
    render_frame(
        &Chromosome::random(&mut facevo::rng::seeded(seed)),
        At::Middle,
    )
}

// Directions are the face's own (SPEC §2): +x is its left, the viewer's right; gaze and yaw
// "left" turn toward +x, pitch up raises the chin, roll left tilts the crown toward +x.
const NEUTRAL: &[(&str, f64)] = &[];
const BROWS_RAISED: &[(&str, f64)] = &[
    ("expr1.brow_l.y1", 1.0),
    ("expr1.brow_l.y2", 1.0),
    ("expr1.brow_l.y3", 1.0),
    ("expr1.brow_r.y4", 1.0),
    ("expr1.brow_r.y5", 1.0),
    ("expr1.brow_r.y6", 1.0),
];
/// Inner ends (key points 1 and 4) down and toward the midline.
const BROWS_FURROWED: &[(&str, f64)] = &[
    ("expr1.brow_l.x1", -1.0),
    ("expr1.brow_l.y1", -1.0),
    ("expr1.brow_r.x4", 1.0),
    ("expr1.brow_r.y4", -1.0),
];
const BROW_ASYMMETRIC: &[(&str, f64)] = &[
    ("expr1.brow_l.y1", 1.0),
    ("expr1.brow_l.y2", 1.0),
    ("expr1.brow_l.y3", 1.0),
    ("expr1.brow_r.y4", -1.0),
    ("expr1.brow_r.y5", -1.0),
    ("expr1.brow_r.y6", -1.0),
];
const GAZE_LEFT: &[(&str, f64)] = &[("expr1.eye_l.gaze_h", 1.0), ("expr1.eye_r.gaze_h", 1.0)];
const GAZE_UP: &[(&str, f64)] = &[("expr1.eye_l.gaze_v", 1.0), ("expr1.eye_r.gaze_v", 1.0)];
const LIDS_CLOSED: &[(&str, f64)] = &[("expr1.eye_l.closure", 1.0), ("expr1.eye_r.closure", 1.0)];
const LIDS_WIDE: &[(&str, f64)] = &[("expr1.eye_l.closure", -1.0), ("expr1.eye_r.closure", -1.0)];
/// Corners (key points 7, 8) up and out.
const SMILE: &[(&str, f64)] = &[
    ("expr1.mouth.x7", 1.0),
    ("expr1.mouth.y7", 1.0),
    ("expr1.mouth.x8", -1.0),
    ("expr1.mouth.y8", 1.0),
];
const FROWN: &[(&str, f64)] = &[("expr1.mouth.y7", -1.0), ("expr1.mouth.y8", -1.0)];
const MOUTH_OPEN: &[(&str, f64)] = &[("expr1.mouth.y10", -1.0)];
const LIPS_FORWARD: &[(&str, f64)] = &[("expr1.mouth.z9", 1.0), ("expr1.mouth.z10", 1.0)];
const HEAD_PITCH: &[(&str, f64)] = &[("expr1.head.pitch_on", 1.0), ("expr1.head.pitch", 1.0)];
const HEAD_YAW: &[(&str, f64)] = &[("expr1.head.yaw_on", 1.0), ("expr1.head.yaw", 1.0)];
const HEAD_ROLL: &[(&str, f64)] = &[("expr1.head.roll_on", 1.0), ("expr1.head.roll", 1.0)];

golden_frame_cases! { "face";
    neutral => target(NEUTRAL), max_mean_flip FACE_MAX_MEAN_FLIP;
    brows_raised => target(BROWS_RAISED), max_mean_flip FACE_MAX_MEAN_FLIP;
    brows_furrowed => target(BROWS_FURROWED), max_mean_flip FACE_MAX_MEAN_FLIP;
    brow_asymmetric => target(BROW_ASYMMETRIC), max_mean_flip FACE_MAX_MEAN_FLIP;
    gaze_left => target(GAZE_LEFT), max_mean_flip FACE_MAX_MEAN_FLIP;
    gaze_up => target(GAZE_UP), max_mean_flip FACE_MAX_MEAN_FLIP;
    lids_closed => target(LIDS_CLOSED), max_mean_flip FACE_MAX_MEAN_FLIP;
    lids_wide => target(LIDS_WIDE), max_mean_flip FACE_MAX_MEAN_FLIP;
    smile => target(SMILE), max_mean_flip FACE_MAX_MEAN_FLIP;
    frown => target(FROWN), max_mean_flip FACE_MAX_MEAN_FLIP;
    mouth_open => target(MOUTH_OPEN), max_mean_flip FACE_MAX_MEAN_FLIP;
    lips_forward => target(LIPS_FORWARD), max_mean_flip FACE_MAX_MEAN_FLIP;
    head_pitch => target(HEAD_PITCH), max_mean_flip FACE_MAX_MEAN_FLIP;
    head_yaw => target(HEAD_YAW), max_mean_flip FACE_MAX_MEAN_FLIP;
    head_roll => target(HEAD_ROLL), max_mean_flip FACE_MAX_MEAN_FLIP;
    random_1 => random_middle(1), max_mean_flip FACE_MAX_MEAN_FLIP;
    random_2 => random_middle(2), max_mean_flip FACE_MAX_MEAN_FLIP;
    random_3 => random_middle(3), max_mean_flip FACE_MAX_MEAN_FLIP;
    happy => emotion("happy"), max_mean_flip FACE_MAX_MEAN_FLIP;
    sad => emotion("sad"), max_mean_flip FACE_MAX_MEAN_FLIP;
    surprised => emotion("surprised"), max_mean_flip FACE_MAX_MEAN_FLIP;
    angry => emotion("angry"), max_mean_flip FACE_MAX_MEAN_FLIP;
    afraid => emotion("afraid"), max_mean_flip FACE_MAX_MEAN_FLIP;
    disgusted => emotion("disgusted"), max_mean_flip FACE_MAX_MEAN_FLIP;
}

/// Mean FLIP the `--lod auto` mesh at 256² may differ from the full mesh, over the face
/// goldens (which are the full mesh's); no single case may exceed twice that.
const LOD_MAX_MEAN_FLIP: f32 = 0.005;

/// Every face golden rendered on the simplified head `--lod auto` picks at 256², against the
/// full-mesh golden: the level of detail keeps the look (docs/performance.md records the
/// numbers).
#[test]
fn the_lod_head_stays_close_to_every_full_mesh_face_golden() {
    let Some(s) = lod_studio() else {
        return;
    };
    let cases: Vec<(&str, Chromosome)> = vec![
        ("neutral", face(NEUTRAL)),
        ("brows-raised", face(BROWS_RAISED)),
        ("brows-furrowed", face(BROWS_FURROWED)),
        ("brow-asymmetric", face(BROW_ASYMMETRIC)),
        ("gaze-left", face(GAZE_LEFT)),
        ("gaze-up", face(GAZE_UP)),
        ("lids-closed", face(LIDS_CLOSED)),
        ("lids-wide", face(LIDS_WIDE)),
        ("smile", face(SMILE)),
        ("frown", face(FROWN)),
        ("mouth-open", face(MOUTH_OPEN)),
        ("lips-forward", face(LIPS_FORWARD)),
        ("head-pitch", face(HEAD_PITCH)),
        ("head-yaw", face(HEAD_YAW)),
        ("head-roll", face(HEAD_ROLL)),
    ];
    let mut flips: Vec<(String, f32)> = Vec::new();
    for (name, c) in &cases {
        let (frame, adapter) = render_frame_on(s, c, At::Target);
        flips.push((
            name.to_string(),
            compare_with_golden("face", name, &frame, &adapter).mean_flip,
        ));
    }
    for seed in 1..=3 {
        let c = Chromosome::random(&mut facevo::rng::seeded(seed));
        let (frame, adapter) = render_frame_on(s, &c, At::Middle);
        let name = format!("random-{seed}");
        flips.push((
            name.clone(),
            compare_with_golden("face", &name, &frame, &adapter).mean_flip,
        ));
    }
    for name in ["happy", "sad", "surprised", "angry", "afraid", "disgusted"] {
        let (frame, adapter) = emotion_on(s, name);
        flips.push((
            name.into(),
            compare_with_golden("face", name, &frame, &adapter).mean_flip,
        ));
    }
    let mean = flips.iter().map(|(_, f)| f).sum::<f32>() / flips.len() as f32;
    let triangles = s.poser.rest_mesh().triangle_count();
    println!("LOD ({triangles} triangles) vs full-mesh face goldens: mean FLIP {mean:.5}");
    for (name, f) in &flips {
        println!("  {name}: {f:.5}");
    }
    assert!(
        mean <= LOD_MAX_MEAN_FLIP,
        "mean FLIP {mean:.5} > {LOD_MAX_MEAN_FLIP}"
    );
    for (name, f) in &flips {
        assert!(*f <= 2.0 * LOD_MAX_MEAN_FLIP, "{name}: FLIP {f:.5}");
    }
    // The bound can fail: a coarser head than auto's is well beyond it.
    let coarse = open_studio(Some(triangles / 3)).expect("adapter");
    let (frame, adapter) = render_frame_on(&coarse, &face(SMILE), At::Target);
    let f = compare_with_golden("face", "smile", &frame, &adapter).mean_flip;
    assert!(
        f > 2.0 * LOD_MAX_MEAN_FLIP,
        "a third of auto's triangles: FLIP {f:.5}"
    );
}

/// Proves [`FACE_MAX_MEAN_FLIP`] can fail: a rendered smile against the neutral golden.
#[test]
fn a_smile_fails_against_the_neutral_golden() {
    let Some((smile, adapter)) = target(SMILE) else {
        return;
    };
    let flip = compare_with_golden("face", "neutral", &smile, &adapter).mean_flip;
    assert!(
        flip > 2.0 * FACE_MAX_MEAN_FLIP,
        "smile vs neutral golden: mean FLIP {flip:.5}, want > {}",
        2.0 * FACE_MAX_MEAN_FLIP
    );
}

fn load_golden(area: &str, case: &str) -> Frame {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("golden")
        .join(area)
        .join(format!("{case}.png"));
    let img = image::open(&path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()))
        .to_rgba8();
    Frame {
        width: img.width(),
        height: img.height(),
        rgba: img.into_raw(),
        depth: None,
    }
}

/// Cases whose pictures are most alike: each against neutral, and within a part's group.
const NEIGHBOURS: [&[&str]; 6] = [
    &["happy", "sad", "surprised", "angry", "afraid", "disgusted"],
    &["brows-raised", "brows-furrowed", "brow-asymmetric"],
    &["gaze-left", "gaze-up", "lids-closed", "lids-wide"],
    &["smile", "frown", "mouth-open", "lips-forward"],
    &["head-pitch", "head-yaw", "head-roll"],
    &["random-1", "random-2", "random-3"],
];

/// Each face golden is far (over twice the threshold) from neutral and from its neighbours, so
/// a case that rendered a neighbour's expression, or none, would fail. Goldens only, no GPU.
#[test]
fn every_face_golden_is_far_from_neutral_and_its_neighbours() {
    let mut pairs: Vec<(&str, &str)> = NEIGHBOURS
        .iter()
        .flat_map(|g| g.iter().map(|&c| ("neutral", c)))
        .collect();
    for group in NEIGHBOURS {
        for (i, &a) in group.iter().enumerate() {
            pairs.extend(group[i + 1..].iter().map(|&b| (a, b)));
        }
    }
    let mut distances: Vec<(f32, &str, &str)> = pairs
        .into_iter()
        .map(|(a, b)| {
            let flip = compare_with_golden("face", b, &load_golden("face", a), "golden").mean_flip;
            (flip, a, b)
        })
        .collect();
    distances.sort_by(|x, y| x.0.total_cmp(&y.0));
    for (flip, a, b) in &distances {
        println!("{a:>16} vs {b:<16} mean FLIP {flip:.5}");
    }
    let (flip, a, b) = distances[0];
    assert!(
        flip > 2.0 * FACE_MAX_MEAN_FLIP,
        "{a} and {b} are only {flip:.5} apart: the threshold {FACE_MAX_MEAN_FLIP} cannot tell \
         them apart"
    );
}

/// Smile and back with frame cap 4: 4 frames in, return flag on, 2 frames out (`p2_move` 0.5):
/// 1 + 4 + 2 = 7 frames.
fn smile_and_back() -> Chromosome {
    let mut c = face(SMILE);
    for (name, value) in [
        ("timing1.mouth.return", 1.0),
        ("timing1.mouth.p2_move", 0.5),
    ] {
        c.set(gene_by_name(name).unwrap().number, value).unwrap();
    }
    c
}

/// The whole-GIF case, through the library path real GIFs take ([`AnimationRenderer`], batched
/// rendering, [`gif_bytes`]): frame count, 5 cs delays from 20 fps, endless loop, and each
/// decoded frame against the rendered golden `golden/face-gif/frame-NN.png`.
#[test]
fn smile_gif_has_its_frames_delays_loop_and_pictures() {
    if studio().is_none() {
        return; // no adapter, notice printed
    }
    let mut animation =
        AnimationRenderer::new(&Rig::default_head(), RenderSettings::default()).unwrap();
    let adapter = animation.adapter_description();
    let chromosome = smile_and_back();
    let frames = animation
        .render(
            &chromosome,
            &AnimationSettings::timing(4, Easing::default()),
        )
        .unwrap();
    assert_eq!(frames.len(), 7);
    assert_eq!(
        animation.frame_count(
            &chromosome,
            &AnimationSettings::timing(4, Easing::default())
        ),
        7
    );
    let gif = decode_gif(&gif_bytes(&frames, &GifOptions::default()).unwrap()).unwrap();
    assert_eq!(gif.frames.len(), frames.len(), "decoded frame count");
    assert_eq!(
        gif.delays_cs,
        vec![5; frames.len()],
        "20 fps is 5 cs a frame"
    );
    assert!(gif.loops_forever);
    let names: Vec<String> = (0..frames.len()).map(|k| format!("frame-{k:02}")).collect();
    let mut blessed = Vec::new();
    for (name, frame) in names.iter().zip(&frames) {
        if bless_if_requested("face-gif", name, frame) {
            blessed.push(name.as_str());
        }
    }
    assert!(
        blessed.is_empty(),
        "face-gif: blessed {blessed:?} on {adapter}; FACEVO_BLESS fails the run on purpose, \
         rerun without it to check"
    );
    let mut worst_quantisation = 0.0f32;
    for (name, decoded) in names.iter().zip(&gif.frames) {
        let comparison = compare("face-gif", name, decoded, &adapter);
        println!(
            "face-gif/{name}: decoded vs rendered golden mean FLIP {:.5}",
            comparison.mean_flip
        );
        worst_quantisation = worst_quantisation.max(comparison.mean_flip);
        comparison.assert_mean_flip_below(GIF_MAX_MEAN_FLIP);
    }
    // The bound can fail: the fully shown smile (frame 4) against the neutral frame 0 differs
    // by more than the bound and by more than twice what quantisation costs any frame.
    let smile_vs_neutral = compare_with_golden("face-gif", "frame-00", &gif.frames[4], &adapter);
    assert!(
        smile_vs_neutral.mean_flip > GIF_MAX_MEAN_FLIP
            && smile_vs_neutral.mean_flip > 2.0 * worst_quantisation,
        "decoded smile vs neutral golden: mean FLIP {:.5}, want > {GIF_MAX_MEAN_FLIP} and > 2 × \
         {worst_quantisation:.5} (the worst frame's quantisation)",
        smile_vs_neutral.mean_flip,
    );
}
