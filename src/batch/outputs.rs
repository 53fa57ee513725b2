//! Writing one individual's outputs: each file (or frame folder) atomically, so an interrupted
//! or failing render never leaves a truncated GIF or a half-written sequence.

use super::OutputRecord;
use crate::encode::{exr_bytes, gif_bytes, png_bytes, png_sequence_name, GifOptions};
use crate::frame::Frame;
use std::io::{self, Write};
use std::path::Path;

/// Which files a render writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Formats {
    /// `NAME.gif`.
    pub gif: bool,
    /// `NAME/frame_0000.png` …
    pub png: bool,
    /// `NAME/frame_0000.exr` … (linear RGBA f16 + Z f32, one multi-layer file per frame).
    pub exr: bool,
}

impl Formats {
    /// Parses a comma list such as `gif,png,exr`.
    pub fn parse(s: &str) -> Result<Self, String> {
        let mut f = Formats {
            gif: false,
            png: false,
            exr: false,
        };
        for part in s.split(',').map(str::trim) {
            match part {
                "gif" => f.gif = true,
                "png" => f.png = true,
                "exr" => f.exr = true,
                other => {
                    return Err(format!(
                        "unknown format {other:?}: expected a comma list of gif, png, exr"
                    ))
                }
            }
        }
        Ok(f)
    }

    /// The chosen formats' names, in a fixed order.
    pub fn names(&self) -> Vec<String> {
        [("gif", self.gif), ("png", self.png), ("exr", self.exr)]
            .iter()
            .filter(|(_, on)| *on)
            .map(|(n, _)| n.to_string())
            .collect()
    }
}

/// Writes `frames` under `out_dir` as `name` in every chosen format; returns one record per
/// format. `inject_failure` makes the write fail half-way (tests of crash safety).
pub fn write_outputs(
    out_dir: &Path,
    name: &str,
    frames: &[Frame],
    formats: Formats,
    fps: u32,
    inject_failure: bool,
) -> io::Result<Vec<OutputRecord>> {
    let first = frames
        .first()
        .ok_or_else(|| io::Error::other("no frames to write"))?;
    let record = |format: &str, path: String, bytes: u64| OutputRecord {
        format: format.into(),
        path,
        frames: frames.len() as u32,
        width: first.width,
        height: first.height,
        fps,
        bytes,
    };
    let target = out_dir.join(name);
    if let Some(parent) = target.parent() {
        std::fs::create_dir_all(parent)?;
    }
    let mut records = Vec::new();
    if formats.gif {
        let bytes = gif_bytes(frames, &GifOptions { fps: fps as f32 }).map_err(io::Error::other)?;
        let path = out_dir.join(format!("{name}.gif"));
        crate::fsutil::write_atomic_with(&path, |f| {
            if inject_failure {
                f.write_all(&bytes[..bytes.len() / 2])?;
                return Err(io::Error::other("injected failure while writing"));
            }
            f.write_all(&bytes)
        })?;
        records.push(record("gif", format!("{name}.gif"), bytes.len() as u64));
    }
    if formats.png || formats.exr {
        let mut sizes = (0u64, 0u64);
        crate::fsutil::replace_dir_with(&target, |dir| {
            for (i, frame) in frames.iter().enumerate() {
                let stem = png_sequence_name(i);
                let stem = stem.trim_end_matches(".png");
                if formats.png {
                    let b = png_bytes(frame).map_err(io::Error::other)?;
                    std::fs::write(dir.join(format!("{stem}.png")), &b)?;
                    sizes.0 += b.len() as u64;
                }
                if formats.exr {
                    let b = exr_bytes(frame).map_err(io::Error::other)?;
                    std::fs::write(dir.join(format!("{stem}.exr")), &b)?;
                    sizes.1 += b.len() as u64;
                }
                if inject_failure {
                    return Err(io::Error::other("injected failure while writing frames"));
                }
            }
            Ok(())
        })?;
        if formats.png {
            records.push(record("png", format!("{name}/"), sizes.0));
        }
        if formats.exr {
            records.push(record("exr", format!("{name}/"), sizes.1));
        }
    }
    Ok(records)
}

/// Whether every recorded output is on disk with its recorded size (a resume may skip it).
pub fn outputs_present(out_dir: &Path, records: &[OutputRecord]) -> bool {
    !records.is_empty()
        && records.iter().all(|r| {
            let path = out_dir.join(&r.path);
            if r.path.ends_with('/') {
                let ext = r.format.as_str();
                let total: Option<u64> = std::fs::read_dir(&path).ok().map(|entries| {
                    entries
                        .filter_map(|e| e.ok())
                        .filter(|e| e.path().extension().is_some_and(|x| x == ext))
                        .filter_map(|e| e.metadata().ok().map(|m| m.len()))
                        .sum()
                });
                total == Some(r.bytes)
            } else {
                std::fs::metadata(&path).is_ok_and(|m| m.len() == r.bytes)
            }
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn format_lists() {
        let f = Formats::parse("gif, exr").unwrap();
        assert_eq!(f.names(), ["gif", "exr"]);
        assert!(Formats::parse("gif,mp4").unwrap_err().contains("\"mp4\""));
    }
}
