//! Tiles the golden images of a folder into one contact-sheet PNG for the README.
//!
//! ```text
//! cargo run --example golden_sheet -- golden/render docs/golden-render.png [COLUMNS=4]
//! cargo run --example golden_sheet -- --labels golden/face docs/golden-face.png 6
//! ```
//! Tiles are placed in file-name order, left to right, top to bottom, each fitted into a tile of the
//! first image's size; the names are printed in that order for the caption. `--labels` writes
//! each golden's name under its tile (the batch contact sheet's 8×8 font).

use anyhow::{bail, Context, Result};
use facevo::batch::contact_sheet;
use facevo::encode::png_bytes;
use facevo::frame::Frame;
use image::imageops::{resize, FilterType};
use image::RgbaImage;

fn main() -> Result<()> {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let labels = args.iter().any(|a| a == "--labels");
    args.retain(|a| a != "--labels");
    let [dir, output, rest @ ..] = args.as_slice() else {
        bail!("usage: golden_sheet [--labels] GOLDEN_DIR OUT.png [COLUMNS=4]");
    };
    let columns: u32 = match rest.first() {
        Some(c) => c
            .parse()
            .with_context(|| format!("COLUMNS must be a number, got {c:?}"))?,
        None => 4,
    };
    let mut paths: Vec<_> = std::fs::read_dir(dir)
        .with_context(|| format!("cannot list {dir}"))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "png"))
        .collect();
    paths.sort();
    if paths.is_empty() {
        bail!("{dir} holds no PNG goldens");
    }
    let images: Vec<RgbaImage> = paths
        .iter()
        .map(|p| {
            image::open(p)
                .with_context(|| format!("cannot read {}", p.display()))
                .map(|i| i.to_rgba8())
        })
        .collect::<Result<_>>()?;
    let (tw, th) = images[0].dimensions();
    let columns = columns.clamp(1, images.len() as u32);
    let rows = (images.len() as u32).div_ceil(columns);
    let mut sheet = RgbaImage::from_pixel(tw * columns, th * rows, image::Rgba([255; 4]));
    let mut cells = Vec::new();
    for (i, img) in images.iter().enumerate() {
        // Fit inside the tile, keeping the aspect ratio, centred.
        let (w, h) = img.dimensions();
        let scale = (tw as f32 / w as f32).min(th as f32 / h as f32);
        let (sw, sh) = (
            (w as f32 * scale).round() as u32,
            (h as f32 * scale).round() as u32,
        );
        let tile = if (sw, sh) == (w, h) {
            img.clone()
        } else {
            resize(img, sw.max(1), sh.max(1), FilterType::Triangle)
        };
        let (dx, dy) = ((tw - tile.width()) / 2, (th - tile.height()) / 2);
        let name = paths[i].file_stem().unwrap().to_string_lossy().into_owned();
        println!("{name}");
        if labels {
            let mut cell = RgbaImage::from_pixel(tw, th, image::Rgba([255; 4]));
            image::imageops::overlay(&mut cell, &tile, dx as i64, dy as i64);
            cells.push((name, vec![frame_of(cell)]));
        } else {
            let (x, y) = (i as u32 % columns * tw + dx, i as u32 / columns * th + dy);
            image::imageops::overlay(&mut sheet, &tile, x as i64, y as i64);
        }
    }
    let frame = if labels {
        contact_sheet(&cells, columns, [255; 4]).remove(0)
    } else {
        frame_of(sheet)
    };
    std::fs::write(output, png_bytes(&frame)?).with_context(|| format!("cannot write {output}"))?;
    Ok(())
}

fn frame_of(image: RgbaImage) -> Frame {
    Frame {
        width: image.width(),
        height: image.height(),
        rgba: image.into_raw(),
        depth: None,
    }
}
