//! Albedo images named by a rig file's `mesh.textures` (group → PNG or JPEG file): read, decoded and
//! attached to their groups, with a [`Problem`] for every name, file or image that is wrong.

use super::error::Problem;
use super::file::RigFile;
use super::obj::ParsedObj;
use crate::mesh::{AlbedoMap, Mesh};
use image::ImageDecoder;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The largest image side accepted: 8192 texels is more than any face needs at the output
/// sizes facevo renders, and keeps one image under 256 MiB decoded.
pub const MAX_SIDE: u32 = 8192;

/// Reads the file a `mesh.textures` entry names: `Ok((shown name, bytes))` or the reason.
pub type ReadTexture<'a> = dyn Fn(&str) -> Result<(String, Vec<u8>), String> + 'a;

/// Attaches the images `file` names to `parsed`'s groups; textured groups without vertex
/// colours in the OBJ get white ones (the image alone gives their colour).
pub(super) fn attach(
    file: &RigFile,
    parsed: &mut ParsedObj,
    rig_name: &str,
    obj_name: &str,
    read: &ReadTexture,
) -> Vec<Problem> {
    let mut problems = Vec::new();
    // One image per file, however many groups name it (uploaded once, embedded once).
    let mut loaded: std::collections::HashMap<&str, Arc<AlbedoMap>> = Default::default();
    for (group, path) in &file.mesh.textures {
        let field = format!("mesh.textures.{group}");
        let mut bad = |file: &str, value: String, expected: String| {
            problems.push(Problem::new(file, field.clone(), value, expected))
        };
        // Every group of that name (an OBJ may repeat one, e.g. per material).
        let indices: Vec<usize> = (0..parsed.mesh.groups.len())
            .filter(|&k| &parsed.mesh.groups[k].name == group)
            .collect();
        if indices.is_empty() {
            let names: Vec<String> = (parsed.mesh.groups.iter())
                .map(|g| format!("{:?}", g.name))
                .collect();
            bad(
                rig_name,
                format!("{group:?}"),
                format!(
                    "a group (`o`/`g`) of {obj_name}; it has {}",
                    names.join(", ")
                ),
            );
            continue;
        }
        if !parsed.textured_everywhere(group) {
            bad(
                obj_name,
                format!("group {group:?} without texture coordinates"),
                format!("`vt` coordinates on every face of group {group:?} (`f v/vt …`)"),
            );
            continue;
        }
        let map = match loaded.get(path.as_str()) {
            Some(map) => map.clone(),
            None => {
                let (shown, bytes) = match read(path) {
                    Ok(read) => read,
                    Err(reason) => {
                        bad(
                            rig_name,
                            format!("{path:?}"),
                            format!("a readable image file ({reason})"),
                        );
                        continue;
                    }
                };
                let map = match decode_image(&shown, &bytes) {
                    Ok(map) => Arc::new(map),
                    Err(expected) => {
                        bad(&shown, format!("{path:?}"), expected);
                        continue;
                    }
                };
                loaded.insert(path, map.clone());
                map
            }
        };
        for k in indices {
            whiten_uncolored(parsed, k);
            parsed.mesh.groups[k].albedo = Some(map.clone());
        }
    }
    problems
}

/// A textured group without vertex colours in its OBJ gets white ones: its image alone gives
/// its colour.
fn whiten_uncolored(parsed: &mut ParsedObj, index: usize) {
    if !parsed.colored[index] {
        let g = &parsed.mesh.groups[index];
        let range = g.vertices.start as usize..g.vertices.end as usize;
        parsed.mesh.colors[range].fill([1.0; 3]);
    }
}

/// The albedo images an OBJ's materials name (`mtllib`, `usemtl`, `map_Kd`), and which of
/// them each triangle wears, in the triangle numbering of [`super::obj::parse_obj_parts`].
/// What `facevo rig template` puts in `mesh.textures`.
#[derive(Debug, Default)]
pub struct MaterialImages {
    /// Image paths (MTL files and images are looked up in the OBJ's folder).
    pub images: Vec<PathBuf>,
    /// Per triangle: its material's image, where its part of the OBJ has texture coordinates.
    /// Empty when the OBJ names no images or its materials could not be matched to its faces.
    pub per_triangle: Vec<Option<usize>>,
    /// Material libraries that could not be read.
    pub notes: Vec<String>,
}

/// Reads `obj`'s materials (see [`MaterialImages`]). tobj starts a new part at each `usemtl`
/// that names a known material; the parts keep the faces' order, so their triangles,
/// concatenated, are the rig's triangles in its own numbering.
pub fn from_materials(obj: &[u8], obj_dir: &Path) -> MaterialImages {
    // tobj takes a `Fn` loader.
    let notes = std::cell::RefCell::new(Vec::new());
    let mut reader = std::io::BufReader::new(obj);
    let loaded = tobj::load_obj_buf(&mut reader, &super::obj::LOAD_OPTIONS, |p| {
        read_mtl(&obj_dir.join(p), &mut notes.borrow_mut())
    });
    let mut out = MaterialImages {
        notes: notes.into_inner(),
        ..Default::default()
    };
    let Ok((models, Ok(materials))) = loaded else {
        return out;
    };
    out.notes.extend(unknown_materials(obj, &materials));
    for model in &models {
        let m = &model.mesh;
        let has_uvs = !m.positions.is_empty() && m.texcoords.len() * 3 == m.positions.len() * 2;
        let image = (m.material_id)
            .and_then(|i| materials.get(i))
            .and_then(|mat| mat.diffuse_texture.as_deref())
            .filter(|t| has_uvs && !t.trim().is_empty())
            .map(|t| obj_dir.join(t.trim()));
        let slot = image.map(|path| match out.images.iter().position(|p| *p == path) {
            Some(k) => k,
            None => {
                out.images.push(path);
                out.images.len() - 1
            }
        });
        let triangles = m.indices.len() / 3;
        out.per_triangle
            .extend(std::iter::repeat_n(slot, triangles));
    }
    if out.images.is_empty() {
        out.per_triangle.clear();
    }
    out
}

/// A note for each material a `usemtl` line names that no material library defines (its
/// faces get no image), with the line of its first use.
fn unknown_materials(obj: &[u8], materials: &[tobj::Material]) -> Vec<String> {
    let mut named: Vec<String> = Vec::new();
    let mut notes = Vec::new();
    for (n, line) in obj.split(|&b| b == b'\n').enumerate() {
        let line = String::from_utf8_lossy(line);
        let Some(name) = line.trim().strip_prefix("usemtl") else {
            continue;
        };
        let name = name.trim();
        if name.is_empty() || named.iter().any(|k| k == name) {
            continue;
        }
        named.push(name.to_string());
        if !materials.iter().any(|m| m.name == name) {
            notes.push(format!(
                "material {name} (usemtl, line {}) is in no material library: its faces get no \
                 image",
                n + 1
            ));
        }
    }
    notes
}

/// The image each group of a template rig gets, by name, and notes: the image the group's
/// triangles wear ([`MaterialImages::per_triangle`] of `mesh`), leaving out the triangles cut
/// out as eyeballs (`eye_triangles`), which get the image they wore themselves. A rig names
/// one image per group name, so a name whose triangles wear different images (or some none)
/// gets none, with a note.
pub fn images_by_group(
    mesh: &Mesh,
    materials: &MaterialImages,
    eye_triangles: &[(String, Vec<u32>)],
) -> (Vec<(String, PathBuf)>, Vec<String>) {
    let per_triangle = &materials.per_triangle;
    let mut notes = Vec::new();
    if per_triangle.is_empty() {
        return (Vec::new(), notes);
    }
    if per_triangle.len() != mesh.triangle_count() {
        notes.push(format!(
            "the materials' faces ({}) do not match the mesh's triangles ({}): no images used",
            per_triangle.len(),
            mesh.triangle_count()
        ));
        return (Vec::new(), notes);
    }
    let cut: std::collections::HashSet<u32> = (eye_triangles.iter())
        .flat_map(|(_, t)| t.iter().copied())
        .collect();
    // The triangles each group name keeps, then each eyeball's.
    let mut parts: Vec<(String, Vec<u32>)> = Vec::new();
    for g in &mesh.groups {
        let kept = g.triangles.clone().filter(|t| !cut.contains(t));
        match parts.iter_mut().find(|(name, _)| *name == g.name) {
            Some((_, triangles)) => triangles.extend(kept),
            None => parts.push((g.name.clone(), kept.collect())),
        }
    }
    parts.extend(eye_triangles.iter().cloned());
    let mut chosen = Vec::new();
    for (name, triangles) in parts {
        let mut worn = triangles.iter().map(|&t| per_triangle[t as usize]);
        let Some(first) = worn.next() else {
            continue;
        };
        if worn.any(|image| image != first) {
            notes.push(format!(
                "the faces of group {name} have different materials' images (or some none): \
                 none is used (give each material its own object, `o`, to texture them)"
            ));
        } else if let Some(k) = first {
            chosen.push((name, materials.images[k].clone()));
        }
    }
    (chosen, notes)
}

/// The materials of the MTL file at `path` with their `map_Kd` images, read here rather than
/// by tobj (whose MTL reader panics on some valid lines, such as `Kd 0.8`): only `newmtl` and
/// `map_Kd` matter to a rig. An unreadable file gives no materials and a note.
fn read_mtl(path: &Path, notes: &mut Vec<String>) -> tobj::MTLLoadResult {
    let mut materials: Vec<tobj::Material> = Vec::new();
    let text = match crate::fsutil::read_limited(path, super::MAX_RIG_FILE_BYTES) {
        Ok(bytes) => String::from_utf8_lossy(&bytes).into_owned(),
        Err(e) => {
            notes.push(format!(
                "the material library {} cannot be read ({e}): no images from it",
                path.display()
            ));
            return Ok((materials, Default::default()));
        }
    };
    for line in text.lines() {
        let line = line.trim();
        let (keyword, rest) = line.split_once(char::is_whitespace).unwrap_or((line, ""));
        let rest = rest.trim();
        match keyword {
            "newmtl" => materials.push(tobj::Material {
                name: rest.to_string(),
                ..Default::default()
            }),
            "map_Kd" if !rest.is_empty() => {
                if let Some(material) = materials.last_mut() {
                    material.diffuse_texture = Some(map_file(rest).to_string());
                }
            }
            _ => {}
        }
    }
    // By name; the first material of a name wins (collected last to first).
    let names = (materials.iter().enumerate().rev())
        .map(|(i, m)| (m.name.clone(), i))
        .collect();
    Ok((materials, names))
}

/// The file of a `map_Kd` statement: the whole rest of the line (names may hold spaces),
/// or its last word when it starts with options (`-s 1 1 1 skin.png`).
fn map_file(rest: &str) -> &str {
    if rest.starts_with('-') {
        rest.split_whitespace().last().unwrap_or(rest)
    } else {
        rest
    }
}

/// Whether a JPEG's last scan is followed by the end-of-image marker (FF D9). The decoder
/// fills what a truncated file lacks with grey rather than failing; entropy-coded data never
/// holds FF D9 (a data byte FF is followed by 00), so the marker after the last start-of-scan
/// (FF DA) is the file's own.
fn jpeg_is_complete(bytes: &[u8]) -> bool {
    let last_scan = bytes.windows(2).rposition(|w| w == [0xFF, 0xDA]);
    last_scan.is_some_and(|at| bytes[at..].windows(2).any(|w| w == [0xFF, 0xD9]))
}

/// A JPEG's sample precision and channel count, from its first frame header (SOF0–SOF15 but
/// DHT, JPG and DAC, which share the marker range); `None` when there is none.
fn jpeg_frame(bytes: &[u8]) -> Option<(u8, u8)> {
    let mut at = 2;
    while at + 4 <= bytes.len() {
        if bytes[at] != 0xFF {
            return None;
        }
        if bytes[at + 1] == 0xFF {
            // A fill byte before a marker.
            at += 1;
            continue;
        }
        let marker = bytes[at + 1];
        let length = usize::from(u16::from_be_bytes([bytes[at + 2], bytes[at + 3]]));
        if (0xC0..=0xCF).contains(&marker) && ![0xC4, 0xC8, 0xCC].contains(&marker) {
            return Some((*bytes.get(at + 4)?, *bytes.get(at + 9)?));
        }
        at += 2 + length;
    }
    None
}

/// A PNG or JPEG file's pixels as 8-bit sRGB RGBA (`shown` names it in messages), or what was
/// expected of it.
pub fn decode_image(shown: &str, bytes: &[u8]) -> Result<AlbedoMap, String> {
    let expected = |e: &dyn std::fmt::Display| format!("a PNG or JPEG image ({e})");
    let format = match image::guess_format(bytes) {
        Ok(f @ (image::ImageFormat::Png | image::ImageFormat::Jpeg)) => f,
        Ok(other) => return Err(expected(&format!("this is {other:?}"))),
        Err(e) => return Err(expected(&e)),
    };
    if format == image::ImageFormat::Jpeg && !jpeg_is_complete(bytes) {
        return Err(
            "a complete JPEG image (this one ends before its end-of-image marker: truncated?)"
                .to_string(),
        );
    }
    let reader = image::ImageReader::with_format(std::io::Cursor::new(bytes), format);
    let mut decoder = reader.into_decoder().map_err(|e| expected(&e))?;
    let (width, height) = decoder.dimensions();
    if width == 0 || height == 0 || width > MAX_SIDE || height > MAX_SIDE {
        return Err(format!(
            "an image of 1 to {MAX_SIDE} pixels a side, not {width}x{height}"
        ));
    }
    // The stored pixels are drawn as they are, whatever an EXIF tag says about turning them:
    // texture coordinates are laid out on the stored image (Blender ignores the tag too). A
    // tag that cannot be read turns nothing (for viewers either) and refuses nothing.
    let unturned = matches!(
        decoder.orientation(),
        Ok(image::metadata::Orientation::NoTransforms)
    );
    // glTF viewers take 8-bit JPEGs of 1 or 3 channels; the decoder turns CMYK into RGB
    // without saying so, so the frame header is read.
    let embeddable = format == image::ImageFormat::Jpeg
        && unturned
        && matches!(jpeg_frame(bytes), Some((8, 1 | 3)));
    let image = image::DynamicImage::from_decoder(decoder).map_err(|e| expected(&e))?;
    let map = AlbedoMap::new(shown, width, height, image.to_rgba8().into_raw());
    Ok(if embeddable {
        map.with_jpeg(bytes)
    } else {
        map
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 6 × 4 image (not square: a turn would swap the sides) encoded as `format`.
    fn encoded(format: image::ImageFormat, grey: bool) -> Vec<u8> {
        let rgb =
            image::RgbImage::from_fn(6, 4, |x, y| image::Rgb([40 * x as u8, 60 * y as u8, 90]));
        let image = if grey {
            image::DynamicImage::ImageLuma8(image::DynamicImage::ImageRgb8(rgb).to_luma8())
        } else {
            image::DynamicImage::ImageRgb8(rgb)
        };
        let mut out = std::io::Cursor::new(Vec::new());
        image.write_to(&mut out, format).unwrap();
        out.into_inner()
    }

    /// `jpeg` with an EXIF block right after its start marker whose orientation tag is `value`
    /// (6: turn 90° clockwise to show).
    fn with_exif_orientation(jpeg: &[u8], value: u16) -> Vec<u8> {
        let mut tiff = b"II*\0".to_vec();
        tiff.extend(8u32.to_le_bytes());
        tiff.extend(1u16.to_le_bytes());
        tiff.extend(0x0112u16.to_le_bytes());
        tiff.extend(3u16.to_le_bytes());
        tiff.extend(1u32.to_le_bytes());
        tiff.extend(value.to_le_bytes());
        tiff.extend([0, 0]);
        tiff.extend(0u32.to_le_bytes());
        let mut app1 = b"Exif\0\0".to_vec();
        app1.extend(tiff);
        let mut out = jpeg[..2].to_vec();
        out.extend([0xFF, 0xE1]);
        out.extend(((app1.len() + 2) as u16).to_be_bytes());
        out.extend(app1);
        out.extend(&jpeg[2..]);
        out
    }

    #[test]
    fn a_jpeg_keeps_its_file_for_exporters_unless_exif_turns_it() {
        for grey in [false, true] {
            let file = encoded(image::ImageFormat::Jpeg, grey);
            let map = decode_image("a.jpg", &file).unwrap();
            assert_eq!(map.jpeg(), Some(file.as_slice()), "grey {grey}");
            assert_eq!((map.width(), map.height()), (6, 4));
        }
        let plain = encoded(image::ImageFormat::Jpeg, false);
        let upright = decode_image("a.jpg", &with_exif_orientation(&plain, 1)).unwrap();
        assert!(upright.jpeg().is_some(), "orientation 1 turns nothing");
        let turned = decode_image("b.jpg", &with_exif_orientation(&plain, 6)).unwrap();
        assert!(
            turned.jpeg().is_none(),
            "a viewer would turn it: embed the pixels"
        );
        // Drawn as stored: the same pixels and sides as without the tag.
        let stored = decode_image("c.jpg", &plain).unwrap();
        assert_eq!((turned.width(), turned.height()), (6, 4));
        assert_eq!(turned.rgba(), stored.rgba());
        assert_eq!(turned.digest(), stored.digest());
        // An EXIF block that is not TIFF data: the image still loads, as stored.
        let mut broken = with_exif_orientation(&plain, 6);
        let at = broken.windows(4).position(|w| w == b"II*\0").unwrap();
        broken[at..at + 2].copy_from_slice(b"ZZ");
        let broken = decode_image("e.jpg", &broken).unwrap();
        assert_eq!(broken.rgba(), stored.rgba());
        assert!(broken.jpeg().is_some(), "an unreadable tag turns nothing");
        let png = decode_image("d.png", &encoded(image::ImageFormat::Png, false)).unwrap();
        assert!(png.jpeg().is_none());
        // Four channels (CMYK): drawn, but exported as PNG.
        let cmyk = include_bytes!("../../tests/corpus/inputs/cmyk.jpg");
        assert_eq!(jpeg_frame(cmyk), Some((8, 4)));
        let map = decode_image("f.jpg", cmyk).unwrap();
        assert_eq!((map.width(), map.height()), (8, 6));
        assert!(map.jpeg().is_none());
        assert_eq!(jpeg_frame(&plain), Some((8, 3)));
        assert_eq!(
            jpeg_frame(&encoded(image::ImageFormat::Jpeg, true)),
            Some((8, 1))
        );
    }
}
