//! A rigged head (SPEC §4–5): the mesh plus everything the deformer needs about it.
//!
//! [`Rig`] is plain, validated data in model units (millimetres for the default head). The
//! `*.rig.json` file format, its loader and validator, and the embedded default head live in
//! this module's submodules; the poser only reads a `Rig`.

pub mod check;
pub mod error;
pub mod eyes;
pub mod file;
mod lod;
pub mod obj;
pub mod overlay;
pub mod textures;
pub mod validate;

/// The rig file's `camera`: the renderer's type, so that the renderer need not know rigs.
pub use crate::render::CameraHint;
pub use error::{Problem, RigError};

use crate::genome::KEY_POINTS;
use crate::mesh::Mesh;
use glam::Vec3;

/// One of the paper's 10 key points (Fig. 1) on the rest mesh.
#[derive(Clone, Debug, PartialEq)]
pub struct KeyPoint {
    /// Human-readable name, e.g. `brow_l_inner`, `mouth_corner_r`, `lip_upper_mid`.
    pub name: String,
    /// Rest position in model units.
    pub position: Vec3,
    /// Per-axis displacement limits (the paper's "upper limits"): a gene of ±1 on axis a moves
    /// the point by ±`limits[a]` model units.
    pub limits: Vec3,
}

/// Gaze limits of an eye in degrees, for gene values +1 / −1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GazeLimits {
    pub up_deg: f32,
    pub down_deg: f32,
    /// Left and right alike.
    pub horizontal_deg: f32,
}

/// One eye: a rigid eyeball and the upper-lid region of the skin that closes over it.
#[derive(Clone, Debug, PartialEq)]
pub struct EyeRig {
    /// Name of the eyeball's mesh group (`eye_l` / `eye_r`).
    pub group: String,
    /// Centre of rotation of the eyeball (and axis point of the lid rotation).
    pub center: Vec3,
    pub radius: f32,
    pub gaze: GazeLimits,
    /// Lid rotation angle about the eye's horizontal (x) axis in degrees, for closure −1, 0, +1
    /// (wide open, neutral, fully closed). Positive angles rotate the lid downward over the eye.
    pub lid_angles_deg: [f32; 3],
    /// Per mesh vertex, how much of the lid rotation it follows (0…1); `mesh.positions.len()`
    /// entries.
    pub lid_weights: Vec<f32>,
}

/// Neck pivot and head rotation limits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HeadRig {
    pub pivot: Vec3,
    /// Pitch, yaw, roll in degrees for gene amplitude ±1.
    pub limits_deg: [f32; 3],
}

/// One region of the rig's partition of the face (docs/head.md "Regions"): a complete two-level
/// DFFD over a subset of key points, controls and anchors, and how much of it each vertex takes.
/// Regions let the lips part along the lip line: the lower lip's region does not contain the
/// upper lip's key point, and the reverse.
#[derive(Clone, Debug, PartialEq)]
pub struct Region {
    pub name: String,
    /// Key points of this region (indices 0..10, paper order).
    pub key_points: Vec<usize>,
    /// Indices into [`Rig::controls`].
    pub controls: Vec<usize>,
    /// Indices into [`Rig::anchors`].
    pub anchors: Vec<usize>,
    /// Per mesh vertex 0…1; over all regions they sum to 1 wherever the mask is > 0.
    pub weights: Vec<f32>,
}

/// A validated rig. Conventions: the face looks toward +z, +y is up, +x is the face's own left
/// (the viewer's right), so the frontal projection is (x, y).
#[derive(Clone, Debug, PartialEq)]
pub struct Rig {
    pub mesh: Mesh,
    /// Key points 1–10 in the paper's order (index 0 = key point 1).
    pub key_points: [KeyPoint; KEY_POINTS],
    /// Level-2 control points P² other than the key points (SPEC §4: P² = key points ∪ these).
    pub controls: Vec<Vec3>,
    /// Fixed anchors (displacement 0) enclosing the face in the frontal projection.
    pub anchors: Vec<Vec3>,
    /// Per mesh vertex deformation mask (SPEC §4), 0…1.
    pub mask: Vec<f32>,
    /// The partition of the face into DFFD regions; empty: one region holding everything.
    pub regions: Vec<Region>,
    /// Per mesh vertex 0…1: how strongly a fold shows there when the skin is compressed
    /// (brow furrows, forehead lines, crow's feet, nasolabial folds); empty for none.
    pub wrinkles: Vec<f32>,
    /// Left then right eye.
    pub eyes: [EyeRig; 2],
    pub head: HeadRig,
    pub camera: CameraHint,
}

/// The eye group of a rig without eyeballs (`"eyes": []`): an empty group, so gaze and lid
/// genes move nothing.
pub const NO_EYES_GROUP: &str = "no_eyes";

/// Eyes for a rig without eyeballs: both name an empty group [`NO_EYES_GROUP`] (added to `mesh`)
/// and have no lid vertices, so posing leaves everything where it is.
pub(crate) fn eyeless(mesh: &mut Mesh) -> [EyeRig; 2] {
    if mesh.group(NO_EYES_GROUP).is_none() {
        mesh.groups.push(crate::mesh::Group {
            name: NO_EYES_GROUP.into(),
            vertices: 0..0,
            triangles: 0..0,
            albedo: None,
        });
    }
    let eye = EyeRig {
        group: NO_EYES_GROUP.into(),
        center: Vec3::ZERO,
        radius: 1.0,
        gaze: GazeLimits {
            up_deg: 0.0,
            down_deg: 0.0,
            horizontal_deg: 0.0,
        },
        lid_angles_deg: [0.0; 3],
        lid_weights: vec![0.0; mesh.positions.len()],
    };
    [eye.clone(), eye]
}

impl Rig {
    /// Whether the rig has eyeballs (a rig file with `"eyes": []` has none).
    pub fn has_eyes(&self) -> bool {
        self.eyes[0].group != NO_EYES_GROUP
    }
}

/// The name of the embedded default head wherever a rig file could be named.
pub const DEFAULT_LABEL: &str = "default";

// The largest files a rig reads (a read stops there with an error naming the file): far above
// any real head (the default head's rig file is 0.6 MB, its OBJ 1 MB), far below what an
// endless input such as `/dev/zero` would take from memory.
/// The largest rig file (`*.rig.json`) read.
pub const MAX_RIG_FILE_BYTES: u64 = 256 << 20;
/// The largest OBJ read.
pub const MAX_OBJ_BYTES: u64 = 1 << 30;
/// The largest image file (`mesh.textures`) read.
pub const MAX_IMAGE_BYTES: u64 = 512 << 20;

/// The files a rig was loaded from, each with what it is (`rig file`, `rig's mesh`,
/// `rig's texture`).
pub type RigInputs = Vec<(&'static str, std::path::PathBuf)>;

/// The embedded default head (written by `facevo asset build-head`; see `src/head`).
pub const DEFAULT_RIG_JSON: &str = include_str!("../../assets/head.rig.json");
pub const DEFAULT_OBJ: &[u8] = include_bytes!("../../assets/head.obj");

/// The problem of a rig whose `mesh.split_from` (at `source`, now with SHA-256 `now`) has
/// changed since `rig template` split `obj` from it.
fn edited_source(
    rig_name: &str,
    obj: &str,
    split: &file::SplitSource,
    source: &std::path::Path,
    now: &str,
) -> Problem {
    let shown = source.display();
    Problem::new(
        rig_name,
        "mesh.split_from.sha256",
        format!("{} ({shown})", split.sha256),
        format!(
            "the SHA-256 of {shown} when rig template split {obj} from it; {shown} has \
             changed since (SHA-256 now {now}), and its edits do not reach {obj}: make the rig \
             again with `facevo rig template {} -o {} --force` (it replaces the rig file and \
             {obj}; key points and eyes may move), or delete `split_from` from the rig file to \
             render {obj} as it is",
            shell_word(&shown.to_string()),
            shell_word(rig_name)
        ),
    )
}

/// `word` as one shell word: as it is when it has only safe characters, else single-quoted.
fn shell_word(word: &str) -> String {
    let safe = |c: char| c.is_ascii_alphanumeric() || "_./-+:=@%,".contains(c);
    match !word.is_empty() && word.chars().all(safe) {
        true => word.to_string(),
        false => format!("'{}'", word.replace('\'', r"'\''")),
    }
}

impl Rig {
    /// Loads a `*.rig.json`, the OBJ it names and the albedo images of its textured groups
    /// (relative to the rig file's folder), and validates them; every problem found is reported
    /// with its file, field and value.
    pub fn load(path: &std::path::Path) -> Result<Rig, RigError> {
        Ok(Rig::load_with_inputs(path)?.0)
    }

    /// [`Rig::load`], with the files it read, each with what it is: the rig file, its OBJ and
    /// its images (a command that writes `-o FILE` refuses these).
    pub fn load_with_inputs(path: &std::path::Path) -> Result<(Rig, RigInputs), RigError> {
        let read = |p: &std::path::Path, limit| {
            crate::fsutil::read_limited(p, limit).map_err(|source| RigError::Io {
                path: p.to_path_buf(),
                source,
            })
        };
        let json = read(path, MAX_RIG_FILE_BYTES)?;
        let json = String::from_utf8_lossy(&json);
        let rig_name = path.display().to_string();
        let file = parse_file(&json, &rig_name)?;
        let folder = path.parent().unwrap_or(std::path::Path::new(""));
        let obj_path = folder.join(&file.mesh.obj);
        let obj = crate::fsutil::read_limited(&obj_path, MAX_OBJ_BYTES).map_err(|source| {
            RigError::Mesh {
                rig: rig_name.clone(),
                obj: file.mesh.obj.clone(),
                path: obj_path.clone(),
                source,
            }
        })?;
        // A source that is gone or unreadable (the rig and its split OBJ moved elsewhere) is
        // not checked.
        let source = (file.mesh.split_from.as_ref()).map(|s| (s, folder.join(&s.obj)));
        let source_bytes =
            (source.as_ref()).and_then(|(_, p)| crate::fsutil::read_limited(p, MAX_OBJ_BYTES).ok());
        // This one problem is reported alone: the rig's other fields describe the split OBJ,
        // which no longer shows what the user edited.
        if let (Some((split, source_path)), Some(bytes)) = (&source, &source_bytes) {
            let now = crate::fsutil::sha256_hex([bytes.as_slice()]);
            if now != split.sha256 {
                let problem = edited_source(&rig_name, &file.mesh.obj, split, source_path, &now);
                return Err(RigError::Invalid {
                    problems: vec![problem],
                });
            }
        }
        let read_texture = |name: &str| {
            let p = folder.join(name);
            let shown = p.display().to_string();
            crate::fsutil::read_limited(&p, MAX_IMAGE_BYTES)
                .map(|bytes| (shown, bytes))
                .map_err(|e| e.to_string())
        };
        let rig = from_file(
            &file,
            &obj,
            &rig_name,
            &obj_path.display().to_string(),
            &read_texture,
        )?;
        let mut inputs = vec![
            ("rig file", path.to_path_buf()),
            ("rig's mesh", obj_path.clone()),
        ];
        inputs
            .extend((file.mesh.textures.values()).map(|name| ("rig's texture", folder.join(name))));
        if let (Some((_, source_path)), Some(_)) = (source, source_bytes) {
            inputs.push(("rig's source mesh", source_path));
        }
        Ok((rig, inputs))
    }

    /// Builds a rig from in-memory rig JSON and OBJ bytes; the names label error messages.
    /// Such a rig has no folder, so `mesh.textures` must be empty (see [`Rig::load`]).
    pub fn from_sources(
        rig_json: &str,
        obj: &[u8],
        rig_name: &str,
        obj_name: &str,
    ) -> Result<Rig, RigError> {
        let file = parse_file(rig_json, rig_name)?;
        let no_files = |_: &str| Err("a rig read from memory has no folder to read it from".into());
        from_file(&file, obj, rig_name, obj_name, &no_files)
    }

    /// What a rig argument names, with the label the manifest records: nothing or `default` is
    /// the embedded default head (label `default`), anything else a rig file (label: the path
    /// as given).
    pub fn load_or_default(path: Option<&std::path::Path>) -> Result<(Rig, String), RigError> {
        let (rig, label, _) = Rig::load_or_default_with_inputs(path)?;
        Ok((rig, label))
    }

    /// [`Rig::load_or_default`], with the files read ([`Rig::load_with_inputs`]; none for the
    /// embedded head).
    pub fn load_or_default_with_inputs(
        path: Option<&std::path::Path>,
    ) -> Result<(Rig, String, RigInputs), RigError> {
        match path.filter(|p| *p != std::path::Path::new(DEFAULT_LABEL)) {
            None => Ok((Rig::default_head(), DEFAULT_LABEL.to_string(), Vec::new())),
            Some(p) => {
                let (rig, inputs) = Rig::load_with_inputs(p)?;
                Ok((rig, p.display().to_string(), inputs))
            }
        }
    }

    /// The default head, parsed from the assets embedded in the binary (no files needed).
    /// Parsed once per process; later calls clone it.
    pub fn default_head() -> Rig {
        static HEAD: std::sync::OnceLock<Rig> = std::sync::OnceLock::new();
        HEAD.get_or_init(|| {
            Rig::from_sources(DEFAULT_RIG_JSON, DEFAULT_OBJ, "head.rig.json", "head.obj")
                .unwrap_or_else(|e| {
                    panic!("the embedded default head is invalid (a test guards this): {e}")
                })
        })
        .clone()
    }
}

/// Parses rig JSON, mapping serde's error to a [`RigError::Json`] with line, column and the
/// path of the field it concerns (`mesh.wrinkles[12]`): a rig file is one long line, where a
/// column alone does not say what is wrong.
pub fn parse_file(json: &str, rig_name: &str) -> Result<file::RigFile, RigError> {
    let error = |e: serde_json::Error, path: String| {
        // serde's message ends with its own position, given separately here.
        let message = e.to_string();
        let message = message
            .rsplit_once(" at line ")
            .map_or(message.as_str(), |(m, _)| m);
        RigError::Json {
            file: rig_name.to_string(),
            line: e.line(),
            column: e.column(),
            message: if path.is_empty() || path == "." {
                message.to_string()
            } else {
                format!("{path}: {message}")
            },
        }
    };
    // Any other JSON value would be read as a struct's fields in order (`[1, 2]`): say what a
    // rig file is instead.
    let start = json.trim_start();
    if !start.is_empty() && !start.starts_with('{') {
        let skipped = &json[..json.len() - start.len()];
        return Err(RigError::Json {
            file: rig_name.to_string(),
            line: skipped.matches('\n').count() + 1,
            column: skipped.len() - skipped.rfind('\n').map_or(0, |i| i + 1) + 1,
            message: "expected a JSON object, a facevo rig file ({\"format\": …, \"mesh\": …})"
                .into(),
        });
    }
    let mut de = serde_json::Deserializer::from_str(json);
    let file = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let path = e.path().to_string();
        error(e.into_inner(), path)
    })?;
    de.end().map_err(|e| error(e, String::new()))?;
    Ok(file)
}

fn from_file(
    file: &file::RigFile,
    obj: &[u8],
    rig_name: &str,
    obj_name: &str,
    read_texture: &textures::ReadTexture,
) -> Result<Rig, RigError> {
    let mut parsed = obj::parse_obj_parts(obj).map_err(|message| RigError::Obj {
        file: obj_name.to_string(),
        message,
    })?;
    let mut problems = textures::attach(file, &mut parsed, rig_name, obj_name, read_texture);
    // Texture coordinates matter only with an image: a rig that names none simplifies and
    // exports as an untextured one.
    if !parsed.mesh.is_textured() {
        parsed.mesh.uvs.clear();
    }
    let lines = parsed.lines.take();
    match validate::build_rig(file, parsed.mesh, rig_name, obj_name, lines.as_ref()) {
        Ok(rig) if problems.is_empty() => Ok(rig),
        Ok(_) => Err(RigError::Invalid { problems }),
        Err(RigError::Invalid { problems: more }) => {
            problems.extend(more);
            Err(RigError::Invalid { problems })
        }
        Err(e) => Err(e),
    }
}

#[cfg(test)]
mod tests {
    use super::shell_word;

    #[test]
    fn a_path_is_one_shell_word() {
        assert_eq!(shell_word("dir/head.obj"), "dir/head.obj");
        assert_eq!(shell_word("my head.obj"), "'my head.obj'");
        assert_eq!(shell_word("it's.obj"), r"'it'\''s.obj'");
        assert_eq!(shell_word(""), "''");
    }
}
