//! `facevo render --format apng,webp` end to end on lavapipe: both are lossless, so every
//! frame an independent decoder composites equals the PNG frame of the same render; they are in
//! the manifest with size and hash, a rerun skips them, a deleted one comes back byte for byte,
//! and the bytes do not depend on the number of jobs.

mod common;
use common::cli::{arg, facevo, fresh_dir, gpu_available, ok};

use image::AnimationDecoder;
use std::path::Path;

const SMALL: [&str; 6] = ["--size", "48", "--frame-cap", "3", "--msaa", "1"];

fn render(pop: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec!["render", arg(pop), "-o", arg(out), "-q", "--json"];
    args.extend(SMALL);
    args.extend(extra);
    facevo(&args)
}

fn counts(out: &std::process::Output) -> (u64, u64) {
    let s: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    (
        s["rendered"].as_u64().unwrap(),
        s["skipped"].as_u64().unwrap(),
    )
}

/// The PNG sequence of `id` as RGBA buffers.
fn png_frames(out: &Path, id: &str, frames: usize) -> Vec<Vec<u8>> {
    (0..frames)
        .map(|k| {
            let p = out.join(id).join(format!("frame_{k:04}.png"));
            image::open(&p).unwrap().to_rgba8().into_raw()
        })
        .collect()
}

/// APNG frames composited by the `image` crate, with their delays in ms.
fn apng_frames(bytes: &[u8]) -> (Vec<Vec<u8>>, Vec<u32>) {
    let d = image::codecs::png::PngDecoder::new(std::io::Cursor::new(bytes)).unwrap();
    assert!(d.is_apng().unwrap());
    d.apng()
        .unwrap()
        .into_frames()
        .map(|f| {
            let f = f.unwrap();
            let (n, d) = f.delay().numer_denom_ms();
            (f.into_buffer().into_raw(), n / d)
        })
        .unzip()
}

/// WebP frames composited by `image-webp`'s decoder (RGB when the file declares no alpha,
/// made RGBA here), with their durations in ms.
fn webp_frames(bytes: &[u8]) -> (Vec<Vec<u8>>, Vec<u32>) {
    let mut d = image_webp::WebPDecoder::new(std::io::Cursor::new(bytes)).unwrap();
    assert!(d.is_animated());
    assert_eq!(d.loop_count(), image_webp::LoopCount::Forever);
    let mut buf = vec![0; d.output_buffer_size().unwrap()];
    (0..d.num_frames())
        .map(|_| {
            let ms = d.read_frame(&mut buf).unwrap();
            let rgba = if d.has_alpha() {
                buf.clone()
            } else {
                buf.chunks_exact(3)
                    .flat_map(|p| [p[0], p[1], p[2], 255])
                    .collect()
            };
            (rgba, ms)
        })
        .unzip()
}

#[test]
fn apng_and_webp_are_lossless_recorded_resumable_and_deterministic() {
    let dir = fresh_dir("animated", "outputs");
    let pop = dir.join("pop.tsv");
    ok(facevo(&[
        "random",
        "-n",
        "3",
        "--seed",
        "5",
        "-o",
        arg(&pop),
    ]));
    let out = dir.join("out");
    let formats = ["--format", "gif,apng,webp,png", "--fps", "25"];
    let r = render(&pop, &out, &[&formats[..], &["--jobs", "2"]].concat());
    if !gpu_available(&r) {
        return;
    }
    let r = ok(r);
    assert_eq!(counts(&r), (3, 0));

    let m: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(
        m["settings"]["formats"],
        serde_json::json!(["gif", "apng", "webp", "png"])
    );
    let inds = m["individuals"].as_array().unwrap();
    assert_eq!(inds.len(), 3);
    for e in inds {
        let id = e["id"].as_str().unwrap();
        let frames = e["frames"].as_u64().unwrap() as usize;
        let want = png_frames(&out, id, frames);
        for (format, path) in [
            ("apng", format!("{id}.apng")),
            ("webp", format!("{id}.webp")),
        ] {
            let rec = e["outputs"]
                .as_array()
                .unwrap()
                .iter()
                .find(|o| o["format"] == format)
                .unwrap_or_else(|| panic!("{id}: no {format} record"));
            assert_eq!(rec["path"], path.as_str());
            assert_eq!(rec["frames"], frames as u64);
            assert_eq!(rec["fps"], 25);
            let bytes = std::fs::read(out.join(&path)).unwrap();
            assert_eq!(rec["bytes"], bytes.len() as u64);
            assert_eq!(
                rec["sha256"].as_str().unwrap(),
                sha256_hex(&bytes),
                "{path}"
            );
            let (got, delays) = if format == "apng" {
                apng_frames(&bytes)
            } else {
                webp_frames(&bytes)
            };
            assert_eq!(got.len(), frames, "{path}");
            for (k, (g, w)) in got.iter().zip(&want).enumerate() {
                assert!(g == w, "{path} frame {k} differs from the PNG frame");
            }
            assert!(delays.iter().all(|&d| d == 40), "{path}: {delays:?}");
        }
    }

    // A rerun skips everything; a deleted WebP is the only thing rendered again, identically.
    assert_eq!(counts(&ok(render(&pop, &out, &formats))), (0, 3));
    let id = inds[1]["id"].as_str().unwrap();
    let webp = out.join(format!("{id}.webp"));
    let before = std::fs::read(&webp).unwrap();
    std::fs::remove_file(&webp).unwrap();
    assert_eq!(counts(&ok(render(&pop, &out, &formats))), (1, 2));
    assert_eq!(std::fs::read(&webp).unwrap(), before);

    // One job instead of two: the same bytes.
    let other = dir.join("one-job");
    ok(render(
        &pop,
        &other,
        &[&formats[..], &["--jobs", "1"]].concat(),
    ));
    for e in inds {
        let id = e["id"].as_str().unwrap();
        for ext in ["apng", "webp"] {
            let name = format!("{id}.{ext}");
            assert!(
                std::fs::read(out.join(&name)).unwrap()
                    == std::fs::read(other.join(&name)).unwrap(),
                "{name} depends on --jobs"
            );
        }
    }
}

fn sha256_hex(bytes: &[u8]) -> String {
    use sha2::Digest;
    sha2::Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}
