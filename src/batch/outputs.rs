//! Writing one individual's outputs: each file atomically (a sequence's frames are written to a
//! temporary folder, then renamed into the frame folder one by one), so an interrupted or
//! failing render never leaves a truncated file; a folder's other files are never touched.

use super::OutputRecord;
use crate::encode::{
    apng_bytes, exr_bytes, gif_bytes, png_bytes, png_sequence_name, webp_bytes, GifOptions,
};
use crate::frame::Frame;
use crate::fsutil::named;
use std::io::{self, Write};
use std::path::Path;

/// Which files a render writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Formats {
    /// `NAME.gif`.
    pub gif: bool,
    /// `NAME.apng` (animated PNG, true colour with alpha, lossless).
    pub apng: bool,
    /// `NAME.webp` (animated WebP, lossless).
    pub webp: bool,
    /// `NAME/frame_0000.png` …
    pub png: bool,
    /// `NAME/frame_0000.exr` … (linear RGBA f16 + Z f32, one multi-layer file per frame).
    pub exr: bool,
}

impl Formats {
    /// Parses a comma list such as `gif,png,exr`.
    pub fn parse(s: &str) -> Result<Self, String> {
        let mut f = Formats::NONE;
        for part in s.split(',').map(str::trim) {
            match part {
                "gif" => f.gif = true,
                "apng" => f.apng = true,
                "webp" => f.webp = true,
                "png" => f.png = true,
                "exr" => f.exr = true,
                other => {
                    return Err(format!(
                    "unknown format {other:?}: expected a comma list of gif, apng, webp, png, exr"
                ))
                }
            }
        }
        Ok(f)
    }

    /// No format chosen (start here and switch formats on).
    pub const NONE: Formats = Formats {
        gif: false,
        apng: false,
        webp: false,
        png: false,
        exr: false,
    };

    /// The chosen formats' names, in a fixed order.
    pub fn names(&self) -> Vec<String> {
        let mut names = self.animations();
        names.extend(self.sequences());
        names.into_iter().map(String::from).collect()
    }

    /// The chosen one-file animations (`NAME.gif`, `NAME.apng`, `NAME.webp`); each name is
    /// also the file's extension.
    pub fn animations(&self) -> Vec<&'static str> {
        [("gif", self.gif), ("apng", self.apng), ("webp", self.webp)]
            .into_iter()
            .filter_map(|(n, on)| on.then_some(n))
            .collect()
    }

    /// The chosen frame sequences (`NAME/frame_0000.png`, `.exr`); each name is also the
    /// frames' extension.
    pub fn sequences(&self) -> Vec<&'static str> {
        [("png", self.png), ("exr", self.exr)]
            .into_iter()
            .filter_map(|(n, on)| on.then_some(n))
            .collect()
    }
}

/// Every one-file animation format, for cleaning up temporaries whatever was chosen.
pub(super) const ANIMATION_FORMATS: [&str; 3] = ["gif", "apng", "webp"];

/// `name/frame_NNNN.ext`.
fn frame_file(i: usize, ext: &str) -> String {
    let stem = png_sequence_name(i);
    format!("{}.{ext}", stem.trim_end_matches(".png"))
}

/// How one individual's frames are encoded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Encoding {
    pub formats: Formats,
    /// Frames per second of the animations (and the manifest's records).
    pub fps: u32,
    /// The background the frames were rendered over (sRGB RGBA): what a GIF, which has no
    /// alpha, shows where they are transparent.
    pub matte: [u8; 4],
}

/// What an individual's render may replace: the outputs the manifests recorded for its name
/// before (under any settings), and with `force` any regular file at its output paths.
#[derive(Clone, Copy, Debug)]
pub struct Existing<'a> {
    pub recorded: &'a [OutputRecord],
    pub force: bool,
}

impl Existing<'_> {
    /// Frames of format `ext` recorded in folder `name/`.
    fn recorded_frames(&self, name: &str, ext: &str) -> usize {
        let folder = format!("{name}/");
        self.recorded
            .iter()
            .filter(|r| r.path == folder && r.format == ext)
            .map(|r| r.frames as usize)
            .max()
            .unwrap_or(0)
    }

    fn records_file(&self, file: &str, ext: &str) -> bool {
        self.recorded
            .iter()
            .any(|r| r.path == file && r.format == ext)
    }
}

/// Refuses to replace a regular file at `dest` that no manifest records as facevo's output
/// (a user's file at an output path), unless it holds exactly `new`: facevo's own output from
/// a run killed between writing it and recording it, whose replacement loses nothing.
fn refuse_unrecorded(dest: &Path, new: &[u8]) -> io::Result<()> {
    let Ok(meta) = std::fs::symlink_metadata(dest) else {
        return Ok(());
    };
    // Not a regular file: `check_replaceable` names it.
    if !meta.is_file()
        || (meta.len() == new.len() as u64 && std::fs::read(dest).ok().as_deref() == Some(new))
    {
        return Ok(());
    }
    Err(io::Error::new(
        io::ErrorKind::AlreadyExists,
        format!(
            "{} is not facevo's output (no manifest of the output directory records it) and \
             differs from what this render writes there; facevo does not replace it: move it \
             away, or force the render (--force)",
            dest.display()
        ),
    ))
}

/// Writes `frames` under `out_dir` as `name` in every chosen format; returns one record per
/// format. Of what is at the output paths, only `existing` may be replaced: frames of a
/// sequence it records beyond the new frame count are removed; nothing else in a frame folder
/// is ever touched. `inject_failure` makes the write fail half-way (tests of crash safety).
/// Errors name the file.
pub fn write_outputs(
    out_dir: &Path,
    name: &str,
    frames: &[Frame],
    encoding: Encoding,
    existing: Existing,
    inject_failure: bool,
) -> io::Result<Vec<OutputRecord>> {
    let Encoding {
        formats,
        fps,
        matte,
    } = encoding;
    let first = frames
        .first()
        .ok_or_else(|| io::Error::other("no frames to write"))?;
    let record = |format: &str, path: String, bytes: u64, sha256: String| OutputRecord {
        format: format.into(),
        path,
        frames: frames.len() as u32,
        width: first.width,
        height: first.height,
        fps,
        bytes,
        sha256: Some(sha256),
    };
    let target = out_dir.join(name);
    if let Some(parent) = target.parent() {
        std::fs::create_dir_all(parent).map_err(|e| named(parent, e))?;
    }
    let mut records = Vec::new();
    for format in formats.animations() {
        let bytes = match format {
            "gif" => gif_bytes(
                frames,
                &GifOptions {
                    fps: fps as f32,
                    matte,
                },
            ),
            "apng" => apng_bytes(frames, fps as f32),
            _ => webp_bytes(frames, fps as f32),
        }
        .map_err(io::Error::other)?;
        let file = format!("{name}.{format}");
        let path = out_dir.join(&file);
        if !existing.force && !existing.records_file(&file, format) {
            refuse_unrecorded(&path, &bytes)?;
        }
        crate::fsutil::write_atomic_with(&path, |f| {
            if inject_failure {
                f.write_all(&bytes[..bytes.len() / 2])?;
                return Err(io::Error::other("injected failure while writing"));
            }
            f.write_all(&bytes)
        })
        .map_err(|e| named(&path, e))?;
        records.push(record(
            format,
            file,
            bytes.len() as u64,
            crate::fsutil::sha256_hex([&bytes[..]]),
        ));
    }
    let exts = formats.sequences();
    if !exts.is_empty() {
        // Per format, the frames facevo may replace without comparing them.
        let replaceable: Vec<usize> = exts
            .iter()
            .map(|ext| {
                if existing.force {
                    usize::MAX
                } else {
                    existing.recorded_frames(name, ext)
                }
            })
            .collect();
        let hashes = write_sequence(&target, frames, &exts, &replaceable, inject_failure)?;
        for (ext, (bytes, sha)) in exts.iter().zip(hashes) {
            records.push(record(ext, format!("{name}/"), bytes, sha));
        }
        // Frames this name had before, of a format written now, beyond the new count: they
        // were facevo's and recorded, and are stale now.
        for old in existing.recorded.iter().filter(|r| r.path.ends_with('/')) {
            if !exts.contains(&old.format.as_str()) {
                continue;
            }
            for i in frames.len()..old.frames as usize {
                let p = target.join(frame_file(i, &old.format));
                if std::fs::symlink_metadata(&p).is_ok_and(|m| m.is_file()) {
                    std::fs::remove_file(&p).map_err(|e| named(&p, e))?;
                }
            }
        }
    }
    Ok(records)
}

/// Writes a frame sequence into folder `target` (created if missing): all frames go to a
/// temporary folder beside it first, then each file is renamed into `target`, replacing only
/// the frame files of the same names: per extension the first `replaceable[k]` frames, and
/// others only where they hold the same bytes ([`refuse_unrecorded`], checked for every frame
/// before any is renamed). Other files in `target` are kept. Returns per extension (bytes,
/// SHA-256 of the frames concatenated).
fn write_sequence(
    target: &Path,
    frames: &[Frame],
    exts: &[&str],
    replaceable: &[usize],
    inject_failure: bool,
) -> io::Result<Vec<(u64, String)>> {
    use sha2::{Digest, Sha256};
    match std::fs::symlink_metadata(target) {
        Ok(m) if m.is_dir() => {}
        Ok(m) => {
            return Err(io::Error::new(
                io::ErrorKind::AlreadyExists,
                format!(
                    "{} is {}, not a frame folder; facevo leaves it alone",
                    target.display(),
                    crate::fsutil::kind_of(m.file_type())
                ),
            ))
        }
        Err(e) if e.kind() == io::ErrorKind::NotFound => {}
        Err(e) => return Err(named(target, e)),
    }
    let tmp = crate::fsutil::temp_path_for(target);
    let mut sums: Vec<(u64, Sha256)> = exts.iter().map(|_| (0, Sha256::new())).collect();
    let mut files = Vec::new();
    let result = (|| {
        std::fs::create_dir_all(&tmp).map_err(|e| named(&tmp, e))?;
        for (i, frame) in frames.iter().enumerate() {
            for (k, ext) in exts.iter().enumerate() {
                let b = match *ext {
                    "png" => png_bytes(frame).map_err(io::Error::other)?,
                    _ => exr_bytes(frame).map_err(io::Error::other)?,
                };
                let file = frame_file(i, ext);
                if i >= replaceable[k] {
                    refuse_unrecorded(&target.join(&file), &b)?;
                }
                let p = tmp.join(&file);
                let mut f = std::fs::File::create(&p).map_err(|e| named(&p, e))?;
                f.write_all(&b).map_err(|e| named(&p, e))?;
                f.sync_data().map_err(|e| named(&p, e))?;
                sums[k].0 += b.len() as u64;
                sums[k].1.update(&b);
                files.push(file);
            }
            if inject_failure {
                return Err(io::Error::other("injected failure while writing frames"));
            }
        }
        std::fs::create_dir_all(target).map_err(|e| named(target, e))?;
        for file in &files {
            let dest = target.join(file);
            crate::fsutil::check_replaceable(&dest)?;
            std::fs::rename(tmp.join(file), &dest).map_err(|e| named(&dest, e))?;
        }
        std::fs::remove_dir(&tmp).map_err(|e| named(&tmp, e))
    })();
    if result.is_err() {
        let _ = std::fs::remove_dir_all(&tmp);
    }
    result?;
    Ok(sums
        .into_iter()
        .map(|(n, h)| (n, h.finalize().iter().map(|b| format!("{b:02x}")).collect()))
        .collect())
}

/// Whether every recorded output is on disk with its recorded size and content hash (a resume
/// may skip it). Records without a hash (manifest version 1) are never trusted.
pub fn outputs_present(out_dir: &Path, records: &[OutputRecord]) -> bool {
    !records.is_empty()
        && records.iter().all(|r| {
            let Some(want) = &r.sha256 else {
                return false;
            };
            let path = out_dir.join(&r.path);
            let mut parts = Vec::new();
            if r.path.ends_with('/') {
                for i in 0..r.frames as usize {
                    match read_regular(&path.join(frame_file(i, &r.format))) {
                        Some(b) => parts.push(b),
                        None => return false,
                    }
                }
            } else {
                match read_regular(&path) {
                    Some(b) => parts.push(b),
                    None => return false,
                }
            }
            parts.iter().map(|p| p.len() as u64).sum::<u64>() == r.bytes
                && crate::fsutil::sha256_hex(parts.iter().map(Vec::as_slice)) == *want
        })
}

/// The bytes of a regular file (not through a symlink), or `None`.
fn read_regular(path: &Path) -> Option<Vec<u8>> {
    std::fs::symlink_metadata(path)
        .ok()
        .filter(|m| m.is_file())?;
    std::fs::read(path).ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn format_lists() {
        let f = Formats::parse("gif, exr").unwrap();
        assert_eq!(f.names(), ["gif", "exr"]);
        let f = Formats::parse("png,webp,apng").unwrap();
        assert_eq!(f.names(), ["apng", "webp", "png"]);
        assert_eq!(f.animations(), ["apng", "webp"]);
        assert!(Formats::parse("gif,mp4").unwrap_err().contains("\"mp4\""));
    }
}
