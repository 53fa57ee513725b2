//! Albedo images named by a rig file's `mesh.textures` (group → PNG or JPEG file): read, decoded and
//! attached to their groups, with a [`Problem`] for every name, file or image that is wrong.

use super::error::Problem;
use super::file::RigFile;
use super::obj::ParsedObj;
use crate::mesh::AlbedoMap;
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
        let Some(index) = parsed.mesh.groups.iter().position(|g| &g.name == group) else {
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
        };
        if !parsed.textured[index] {
            bad(
                obj_name,
                format!("group {group:?} without texture coordinates"),
                format!("`vt` coordinates on the faces of group {group:?} (`f v/vt …`)"),
            );
            continue;
        }
        if let Some(map) = loaded.get(path.as_str()) {
            let map = map.clone();
            whiten_uncolored(parsed, index);
            parsed.mesh.groups[index].albedo = Some(map);
            continue;
        }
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
            Ok(map) => map,
            Err(expected) => {
                bad(&shown, format!("{path:?}"), expected);
                continue;
            }
        };
        let map = Arc::new(map);
        loaded.insert(path, map.clone());
        whiten_uncolored(parsed, index);
        parsed.mesh.groups[index].albedo = Some(map);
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

/// The albedo images an OBJ's materials name (`mtllib`, `usemtl`, `map_Kd`) for its groups
/// that have texture coordinates: (group, image path). MTL files and images are looked up in
/// `obj_dir`; a group appears once (its first material with an image). What `facevo rig
/// template` puts in `mesh.textures`.
pub fn from_materials(obj: &[u8], obj_dir: &Path) -> Vec<(String, PathBuf)> {
    let mut reader = std::io::BufReader::new(obj);
    let Ok((models, Ok(materials))) =
        tobj::load_obj_buf(&mut reader, &super::obj::LOAD_OPTIONS, |p| {
            tobj::load_mtl(obj_dir.join(p))
        })
    else {
        return Vec::new();
    };
    let mut found: Vec<(String, PathBuf)> = Vec::new();
    for model in &models {
        let m = &model.mesh;
        let image = (m.material_id)
            .and_then(|i| materials.get(i))
            .and_then(|mat| mat.diffuse_texture.as_deref())
            .filter(|t| !t.trim().is_empty());
        let has_uvs = !m.positions.is_empty() && m.texcoords.len() * 3 == m.positions.len() * 2;
        if let Some(image) = image.filter(|_| has_uvs) {
            if !found.iter().any(|(g, _)| g == &model.name) {
                found.push((model.name.clone(), obj_dir.join(image.trim())));
            }
        }
    }
    found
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
    let reader = image::ImageReader::with_format(std::io::Cursor::new(bytes), format);
    let (width, height) = reader.into_dimensions().map_err(|e| expected(&e))?;
    if width == 0 || height == 0 || width > MAX_SIDE || height > MAX_SIDE {
        return Err(format!(
            "an image of 1 to {MAX_SIDE} pixels a side, not {width}x{height}"
        ));
    }
    let image = image::load_from_memory_with_format(bytes, format).map_err(|e| expected(&e))?;
    Ok(AlbedoMap::new(
        shown,
        width,
        height,
        image.to_rgba8().into_raw(),
    ))
}
