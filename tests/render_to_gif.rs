//! Render → GIF end to end on the GPU: rendering the same sequence twice gives byte-identical
//! GIFs, and the decoded GIF shows the rendered frames (perceptually) with the right timing.

mod common;

use common::renderer;
use common::scenes::{banded_sphere, turned};
use facevo::encode::{gif_bytes, GifOptions};
use facevo::frame::Frame;
use facevo::render::{Camera, PosedFrame, RenderSettings};
use glam::Vec3;

/// A sphere turning by 6° a frame.
fn render_turn(frames: usize) -> Option<Vec<Frame>> {
    let mut r = renderer(RenderSettings {
        width: 128,
        height: 128,
        ..Default::default()
    })?;
    let mesh = banded_sphere(Vec3::ZERO, 1.0, 40, 56, 0.3);
    let camera = Camera::look_at(Vec3::new(0.0, 0.6, 4.5), Vec3::ZERO, 35.0);
    let posed = (0..frames).map(|k| {
        let (positions, normals) = turned(&mesh, Vec3::ZERO, 6.0 * k as f32);
        PosedFrame {
            positions,
            normals,
            creases: Vec::new(),
        }
    });
    let frames = r
        .render_sequence(&mesh, &camera, posed)
        .unwrap()
        .collect::<Result<Vec<_>, _>>()
        .unwrap();
    Some(frames)
}

fn mean_flip(a: &[u8], b: &[u8], w: u32, h: u32) -> f32 {
    let rgb =
        |x: &[u8]| -> Vec<u8> { x.chunks_exact(4).flat_map(|p| [p[0], p[1], p[2]]).collect() };
    let error = nv_flip::flip(
        nv_flip::FlipImageRgb8::with_data(w, h, &rgb(a)),
        nv_flip::FlipImageRgb8::with_data(w, h, &rgb(b)),
        nv_flip::DEFAULT_PIXELS_PER_DEGREE,
    );
    nv_flip::FlipPool::from_image(&error).mean()
}

#[test]
fn the_same_sequence_renders_to_byte_identical_gifs() {
    let (Some(a), Some(b)) = (render_turn(6), render_turn(6)) else {
        return;
    };
    assert!(a == b, "two renders of the same sequence differ");
    let options = GifOptions::default();
    assert_eq!(
        gif_bytes(&a, &options).unwrap(),
        gif_bytes(&b, &options).unwrap()
    );
}

#[test]
fn the_decoded_gif_shows_the_rendered_frames_on_time_and_loops() {
    let Some(frames) = render_turn(12) else {
        return;
    };
    let bytes = gif_bytes(&frames, &GifOptions::at_fps(25.0)).unwrap();
    let decoded = facevo::encode::decode_gif(&bytes).unwrap();
    assert_eq!(decoded.frames.len(), frames.len());
    assert_eq!(decoded.delays_cs, vec![4; frames.len()]);
    assert!(decoded.loops_forever);
    for (k, (d, f)) in decoded.frames.iter().zip(&frames).enumerate() {
        let flip = mean_flip(&f.rgba, &d.rgba, f.width, f.height);
        // Palette quantisation error only; set on llvmpipe (LLVM 15.0.6, 256 bits), Mesa 22.3.6,
        // where the worst frame measures 0.021.
        assert!(
            flip < 0.05,
            "frame {k}: mean FLIP {flip} between render and GIF"
        );
    }
}
