//! The `*.rig.json` file format (schema `facevo-rig/1`, documented in docs/head.md).
//!
//! These structs mirror the JSON one to one and reject unknown fields, so a typo is reported
//! with its name instead of being ignored. Numbers are `f64` so that written files print the
//! rounded values exactly; [`super::validate`] checks meaning and builds the plain [`super::Rig`].

use serde::{Deserialize, Serialize};

/// The `format` value this version reads and writes.
pub const FORMAT: &str = "facevo-rig/1";

/// Names of the 10 key points in the paper's order (Fig. 1; SPEC §2).
pub const KEY_POINT_NAMES: [&str; 10] = [
    "brow_l_inner",
    "brow_l_peak",
    "brow_l_tail",
    "brow_r_inner",
    "brow_r_peak",
    "brow_r_tail",
    "mouth_corner_l",
    "mouth_corner_r",
    "lip_upper_mid",
    "lip_lower_mid",
];

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RigFile {
    /// Always [`FORMAT`].
    pub format: String,
    pub mesh: MeshRef,
    /// Exactly 10, in [`KEY_POINT_NAMES`] order.
    pub key_points: Vec<KeyPointFile>,
    /// Level-2 control points P² besides the key points.
    pub controls: Vec<PointRef>,
    /// Fixed points (displacement 0) enclosing the face in the frontal (x, y) projection.
    pub anchors: Vec<PointRef>,
    /// Deformation mask, one value in [0, 1] per mesh vertex.
    pub mask: Vec<f64>,
    /// Optional partition of the face into DFFD regions (docs/head.md "Regions").
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub regions: Vec<RegionFile>,
    /// Optional per-vertex fold lines in [0, 1], shown where posing compresses the skin.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub wrinkles: Vec<f64>,
    /// Left eye, then right eye.
    pub eyes: Vec<EyeFile>,
    pub head: HeadFile,
    pub camera: CameraFile,
    pub gloss: GlossFile,
}

/// A DFFD region: its own two levels over the named key points and the listed controls and
/// anchors (indices into the rig's `controls` and `anchors`), taken by each vertex by weight.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RegionFile {
    pub name: String,
    /// Key point names from [`KEY_POINT_NAMES`].
    pub key_points: Vec<String>,
    pub controls: Vec<u32>,
    pub anchors: Vec<u32>,
    /// One weight in [0, 1] per mesh vertex; over all regions they sum to 1 where mask > 0.
    pub weights: Vec<f64>,
}

/// The OBJ this rig belongs to, relative to the rig file's folder, the groups it must have, and
/// the images of its textured groups.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeshRef {
    pub obj: String,
    pub groups: Vec<String>,
    /// Albedo images of textured groups: group name → PNG or JPEG file, relative to the rig file's
    /// folder. The group's `vt` coordinates look it up; its vertex colours (white where the
    /// OBJ gives none) multiply it.
    #[serde(default, skip_serializing_if = "std::collections::BTreeMap::is_empty")]
    pub textures: std::collections::BTreeMap<String, String>,
    /// The user's OBJ that `rig template` split `obj` from (cutting its eyeballs out into
    /// groups of their own). Edits of that file do not reach `obj`, so loading refuses the rig
    /// once the file differs from what was split.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub split_from: Option<SplitSource>,
}

/// A file `rig template` read, by a path relative to the rig file's folder (absolute when the
/// rig was written elsewhere), and its SHA-256 (hex) then.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SplitSource {
    pub obj: String,
    pub sha256: String,
}

impl SplitSource {
    /// `bytes` (the file as read) as the source `obj`.
    pub fn of(obj: &str, bytes: &[u8]) -> Self {
        SplitSource {
            obj: obj.into(),
            sha256: crate::fsutil::sha256_hex([bytes]),
        }
    }
}

/// A point given either as a mesh vertex (`vertex`, 0-based in load order) or a `position`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointRef {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vertex: Option<u32>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub position: Option<[f64; 3]>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KeyPointFile {
    pub name: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vertex: Option<u32>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub position: Option<[f64; 3]>,
    /// Displacement at gene ±1 per axis, model units, ≥ 0 (0 on axes no gene drives).
    pub limits: [f64; 3],
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EyeFile {
    pub group: String,
    pub center: [f64; 3],
    pub radius: f64,
    pub gaze_deg: GazeFile,
    /// Lid rotation for closure −1, 0, +1 (degrees, positive closes).
    pub lid_angles_deg: [f64; 3],
    /// One weight in [0, 1] per mesh vertex.
    pub lid_weights: Vec<f64>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GazeFile {
    pub up: f64,
    pub down: f64,
    pub horizontal: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HeadFile {
    pub pivot: [f64; 3],
    /// Pitch, yaw, roll at amplitude ±1, degrees.
    pub limits_deg: [f64; 3],
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraFile {
    pub target: [f64; 3],
    pub distance: f64,
    pub fov_y_deg: f64,
}

/// Specular strength: `default` for every vertex, overridden per group.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GlossFile {
    pub default: f64,
    #[serde(default)]
    pub groups: std::collections::BTreeMap<String, f64>,
}

/// Serialises a rig file as readable JSON: objects indented, runs of numbers packed onto
/// wrapped lines (per-vertex arrays would otherwise take one line per vertex).
pub fn to_json(file: &RigFile) -> String {
    pack_pretty(&serde_json::to_string_pretty(file).expect("rig files hold only finite numbers"))
}

fn pack_pretty(pretty: &str) -> String {
    let lines: Vec<&str> = pretty.lines().collect();
    let mut out = String::with_capacity(pretty.len());
    let mut i = 0;
    while i < lines.len() {
        let line = lines[i];
        if line.trim_end().ends_with('[') {
            let mut j = i + 1;
            let mut numbers = Vec::new();
            while j < lines.len() {
                let t = lines[j].trim().trim_end_matches(',');
                if t.parse::<f64>().is_ok() {
                    numbers.push(t);
                    j += 1;
                } else {
                    break;
                }
            }
            if !numbers.is_empty() && j < lines.len() && lines[j].trim().starts_with(']') {
                let indent = &line[..line.len() - line.trim_start().len()];
                let close = lines[j].trim_start();
                out.push_str(line);
                if numbers.len() <= 4 {
                    // Short vectors stay on one line: `"center": [31.5, 0.0, 64.0],`.
                    out.push_str(&numbers.join(", "));
                } else {
                    pack_numbers(&mut out, &numbers, indent);
                    out.push_str(indent);
                }
                out.push_str(close);
                out.push('\n');
                i = j + 1;
                continue;
            }
        }
        out.push_str(line);
        out.push('\n');
        i += 1;
    }
    out
}

fn pack_numbers(out: &mut String, numbers: &[&str], indent: &str) {
    const WIDTH: usize = 100;
    let mut line = String::new();
    out.push('\n');
    for (k, n) in numbers.iter().enumerate() {
        let piece = if k + 1 < numbers.len() {
            format!("{n},")
        } else {
            n.to_string()
        };
        if !line.is_empty() && indent.len() + 2 + line.len() + 1 + piece.len() > WIDTH {
            out.push_str(indent);
            out.push_str("  ");
            out.push_str(&line);
            out.push('\n');
            line.clear();
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(&piece);
    }
    out.push_str(indent);
    out.push_str("  ");
    out.push_str(&line);
    out.push('\n');
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn packed_json_parses_back_to_the_same_numbers() {
        let json =
            r#"{"a": [1.5, 2, 3], "b": [0.25, 0.5, 0.75, 1, 1.25, 1.5], "c": [{"d": [1, 2]}]}"#;
        let v: serde_json::Value = serde_json::from_str(json).unwrap();
        let file_like = pack_value(&v);
        let back: serde_json::Value = serde_json::from_str(&file_like).unwrap();
        assert_eq!(back, v);
        assert!(file_like.contains("[1.5, 2, 3]"), "{file_like}");
    }

    fn pack_value(v: &serde_json::Value) -> String {
        pack_pretty(&serde_json::to_string_pretty(v).unwrap())
    }
}
