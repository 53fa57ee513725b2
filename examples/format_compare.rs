//! Bytes per frame, colour error and encode time of the animated formats (GIF, APNG, WebP)
//! against the PNG frames, on a population's renders: the table in `docs/render.md`.
//!
//! ```text
//! cargo run --release --example format_compare -- POP.tsv [SIZE=256]
//! ```
//! Renders every individual (lavapipe, MSAA 4, default settings), encodes it in each format,
//! decodes the file again (facevo's GIF decoder, the `image` crate's APNG compositing,
//! `image-webp`'s decoder) and compares each decoded frame with the rendered frame by mean FLIP
//! (`nv-flip`). The formats are encoded one after another for each individual (interleaved), so
//! the times compare under the same machine load.

use anyhow::{bail, Context, Result};
use facevo::animation::AnimationRenderer;
use facevo::encode::{apng_bytes, decode_gif, gif_bytes, png_bytes, webp_bytes, GifOptions};
use facevo::frame::Frame;
use facevo::render::RenderSettings;
use facevo::timeline::AnimationSettings;
use image::AnimationDecoder;
use std::time::Instant;

const FPS: f32 = 20.0;

fn mean_flip(a: &[u8], b: &[u8], w: u32, h: u32) -> f32 {
    let rgb =
        |x: &[u8]| -> Vec<u8> { x.chunks_exact(4).flat_map(|p| [p[0], p[1], p[2]]).collect() };
    let e = nv_flip::flip(
        nv_flip::FlipImageRgb8::with_data(w, h, &rgb(a)),
        nv_flip::FlipImageRgb8::with_data(w, h, &rgb(b)),
        nv_flip::DEFAULT_PIXELS_PER_DEGREE,
    );
    nv_flip::FlipPool::from_image(&e).mean()
}

fn decode_apng(bytes: &[u8]) -> Result<Vec<Vec<u8>>> {
    let d = image::codecs::png::PngDecoder::new(std::io::Cursor::new(bytes))?;
    d.apng()?
        .into_frames()
        .map(|f| Ok(f?.into_buffer().into_raw()))
        .collect()
}

fn decode_webp(bytes: &[u8]) -> Result<Vec<Vec<u8>>> {
    let mut d = image_webp::WebPDecoder::new(std::io::Cursor::new(bytes))?;
    let mut buf = vec![0; d.output_buffer_size().context("WebP size")?];
    let mut out = Vec::new();
    for _ in 0..d.num_frames() {
        d.read_frame(&mut buf)?;
        out.push(if d.has_alpha() {
            buf.clone()
        } else {
            buf.chunks_exact(3)
                .flat_map(|p| [p[0], p[1], p[2], 255])
                .collect()
        });
    }
    Ok(out)
}

#[derive(Default)]
struct Tally {
    bytes: u64,
    seconds: f64,
    flip_sum: f64,
    flip_max: f32,
    frames: usize,
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(pop) = args.first() else {
        bail!("usage: format_compare POP.tsv [SIZE=256]");
    };
    let size: u32 = args.get(1).map_or(Ok(256), |s| s.parse()).context("SIZE")?;
    let inds = facevo::population::read_file(std::path::Path::new(pop))?;
    let rig = facevo::rig::Rig::default_head();
    let settings = RenderSettings {
        width: size,
        height: size,
        ..RenderSettings::default()
    };
    let mut studio = AnimationRenderer::new(&rig, settings)?;
    let names = ["PNG frames", "GIF", "APNG", "WebP"];
    let mut tally: Vec<Tally> = names.iter().map(|_| Tally::default()).collect();
    for ind in &inds {
        let frames: Vec<Frame> = studio
            .frames(
                &ind.chromosome,
                &AnimationSettings::timing(10, Default::default()),
            )?
            .collect::<Result<_, _>>()?;
        let (w, h) = (frames[0].width, frames[0].height);
        for (k, t) in tally.iter_mut().enumerate() {
            let start = Instant::now();
            let bytes = match k {
                0 => frames
                    .iter()
                    .map(|f| Ok(png_bytes(f)?.len()))
                    .sum::<Result<usize>>()?,
                1 => gif_bytes(&frames, &GifOptions::at_fps(FPS))?.len(),
                2 => apng_bytes(&frames, FPS)?.len(),
                _ => webp_bytes(&frames, FPS)?.len(),
            };
            t.seconds += start.elapsed().as_secs_f64();
            t.bytes += bytes as u64;
            t.frames += frames.len();
        }
        // Decode outside the timed part and compare every frame.
        let gif = decode_gif(&gif_bytes(&frames, &GifOptions::at_fps(FPS))?)?;
        let decoded: [Vec<Vec<u8>>; 3] = [
            gif.frames.into_iter().map(|f| f.rgba).collect(),
            decode_apng(&apng_bytes(&frames, FPS)?)?,
            decode_webp(&webp_bytes(&frames, FPS)?)?,
        ];
        for (k, d) in decoded.iter().enumerate() {
            if d.len() != frames.len() {
                bail!(
                    "{}: {} decodes to {} frames of {}",
                    ind.id,
                    names[k + 1],
                    d.len(),
                    frames.len()
                );
            }
            for (got, want) in d.iter().zip(&frames) {
                let f = if got == &want.rgba {
                    0.0
                } else {
                    mean_flip(got, &want.rgba, w, h)
                };
                tally[k + 1].flip_sum += f as f64;
                tally[k + 1].flip_max = tally[k + 1].flip_max.max(f);
            }
        }
        eprintln!("{}: {} frames", ind.id, frames.len());
    }
    let png_per_frame = tally[0].bytes as f64 / tally[0].frames as f64;
    println!(
        "{} individuals, {} frames, {size}×{size}",
        inds.len(),
        tally[0].frames
    );
    println!("| format | bytes/frame | vs PNG frames | mean FLIP | worst frame (mean FLIP) | encode ms/frame (one thread) |");
    println!("|---|---|---|---|---|---|");
    for (name, t) in names.iter().zip(&tally) {
        let per = t.bytes as f64 / t.frames as f64;
        let flip = if *name == "PNG frames" {
            "0 (reference)".to_string()
        } else {
            format!("{:.4}", t.flip_sum / t.frames as f64)
        };
        println!(
            "| {name} | {per:.0} | {:.2}× | {flip} | {:.4} | {:.2} |",
            per / png_per_frame,
            t.flip_max,
            1000.0 * t.seconds / t.frames as f64
        );
    }
    Ok(())
}
