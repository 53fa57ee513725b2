//! Contact sheets: a population's animations side by side in one animation, each cell labelled
//! with its id (what an evaluation UI or a paper figure wants).

use crate::frame::Frame;
use font8x8::UnicodeFonts;

/// Height in pixels of the label strip under each cell (8-pixel glyphs, padded).
pub const LABEL_HEIGHT: u32 = 12;

/// The columns a sheet of `cells` cells asked for `columns` has: at least one, at most one a
/// cell.
pub fn sheet_columns(cells: usize, columns: u32) -> u32 {
    columns.clamp(1, cells.clamp(1, u32::MAX as usize) as u32)
}

/// The size (width, height) of the sheet [`contact_sheet`] makes of `cells` animations of
/// `cell_width`×`cell_height` in `columns`, known before anything is rendered.
pub fn sheet_size(cells: usize, columns: u32, cell_width: u32, cell_height: u32) -> (u64, u64) {
    let columns = u64::from(sheet_columns(cells, columns));
    let rows = (cells as u64).div_ceil(columns);
    (
        columns * u64::from(cell_width),
        rows * (u64::from(cell_height) + u64::from(LABEL_HEIGHT)),
    )
}

/// Lays out `cells` (each an animation: frames of one size, with its label) in a grid of
/// `columns`. The sheet lasts as long as the longest animation; shorter ones hold their last
/// frame. Labels are drawn in dark grey on `background`, clipped to the cell width.
pub fn contact_sheet(
    cells: &[(String, Vec<Frame>)],
    columns: u32,
    background: [u8; 4],
) -> Vec<Frame> {
    let Some(first) = cells.iter().find_map(|(_, f)| f.first()) else {
        return Vec::new();
    };
    let (cw, ch) = (first.width, first.height);
    let columns = sheet_columns(cells.len(), columns);
    let (w, h) = sheet_size(cells.len(), columns, cw, ch);
    let (w, h) = (w as u32, h as u32);
    let length = cells.iter().map(|(_, f)| f.len()).max().unwrap_or(0);
    let mut blank = vec![0u8; (4 * w * h) as usize];
    for px in blank.chunks_exact_mut(4) {
        px.copy_from_slice(&background);
    }
    for (i, (label, _)) in cells.iter().enumerate() {
        let (x0, y0) = cell_origin(i as u32, columns, cw, ch);
        draw_label(&mut blank, w, x0 + 2, y0 + ch + 2, cw - 2, label);
    }
    (0..length)
        .map(|t| {
            let mut rgba = blank.clone();
            for (i, (_, frames)) in cells.iter().enumerate() {
                let Some(f) = frames.get(t).or(frames.last()) else {
                    continue;
                };
                let (x0, y0) = cell_origin(i as u32, columns, cw, ch);
                blit(&mut rgba, w, f, x0, y0);
            }
            Frame {
                width: w,
                height: h,
                rgba,
                depth: None,
            }
        })
        .collect()
}

fn cell_origin(i: u32, columns: u32, cw: u32, ch: u32) -> (u32, u32) {
    ((i % columns) * cw, (i / columns) * (ch + LABEL_HEIGHT))
}

/// Copies `f` into the sheet at (x0, y0), clipped to the frame's own size.
fn blit(rgba: &mut [u8], sheet_w: u32, f: &Frame, x0: u32, y0: u32) {
    let row = 4 * f.width as usize;
    for (y, src) in f.rgba.chunks_exact(row).enumerate() {
        let start = 4 * ((y0 as usize + y) * sheet_w as usize + x0 as usize);
        rgba[start..start + row].copy_from_slice(src);
    }
}

/// Draws `text` with the public-domain 8×8 font, clipped at `max_w` pixels.
fn draw_label(rgba: &mut [u8], sheet_w: u32, x0: u32, y0: u32, max_w: u32, text: &str) {
    const INK: [u8; 4] = [40, 40, 40, 255];
    for (k, c) in text.chars().enumerate() {
        let Some(glyph) = font8x8::BASIC_FONTS.get(c) else {
            continue;
        };
        let gx = 8 * k as u32;
        if gx + 8 > max_w {
            break;
        }
        for (dy, bits) in glyph.iter().enumerate() {
            for dx in 0..8 {
                if bits & (1 << dx) != 0 {
                    let (x, y) = (x0 + gx + dx, y0 + dy as u32);
                    let i = 4 * (y * sheet_w + x) as usize;
                    rgba[i..i + 4].copy_from_slice(&INK);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn solid(w: u32, h: u32, c: [u8; 4]) -> Frame {
        Frame {
            width: w,
            height: h,
            rgba: c
                .iter()
                .copied()
                .cycle()
                .take((4 * w * h) as usize)
                .collect(),
            depth: None,
        }
    }

    #[test]
    fn grid_layout_holds_last_frames_and_draws_labels() {
        let red = [255, 0, 0, 255];
        let blue = [0, 0, 255, 255];
        let cells = vec![
            ("a".to_string(), vec![solid(16, 16, red)]),
            (
                "b".to_string(),
                vec![solid(16, 16, blue), solid(16, 16, red)],
            ),
            ("c".to_string(), vec![solid(16, 16, blue)]),
        ];
        let sheet = contact_sheet(&cells, 2, [255; 4]);
        assert_eq!(sheet.len(), 2);
        let s = &sheet[1];
        assert_eq!((s.width, s.height), (32, 2 * (16 + LABEL_HEIGHT)));
        assert_eq!(s.pixel(5, 5), red); // a holds its only frame
        assert_eq!(s.pixel(20, 5), red); // b's second frame
        assert_eq!(sheet[0].pixel(20, 5), blue);
        assert_eq!(s.pixel(5, 16 + LABEL_HEIGHT + 5), blue); // c, second row
        assert_eq!(s.pixel(20, 16 + LABEL_HEIGHT + 5), [255; 4]); // empty cell
        let label_ink = (0..LABEL_HEIGHT)
            .flat_map(|y| (0..16).map(move |x| (x, 16 + y)))
            .filter(|&(x, y)| s.pixel(x, y) == [40, 40, 40, 255])
            .count();
        assert!(label_ink > 5, "label 'a' drawn: {label_ink} px");
    }
}
