//! `DIR/manifest.json`: the contract for programs that consume facevo's output.
//!
//! Stable schema (version 2, documented in the README; version 1, without the outputs'
//! `sha256`, is still read). It holds no timestamps or timings, so the same batch always writes
//! the same manifest, and shard manifests merge into exactly the unsharded one.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// Schema version written as `facevo_manifest` (2: each output's `sha256`).
pub const MANIFEST_VERSION: u32 = 2;

/// The oldest schema version still read (1: outputs without `sha256`; they are re-rendered
/// rather than trusted by size).
pub const MANIFEST_OLDEST_VERSION: u32 = 1;

/// Settings that shape the pixels; all of them enter each individual's hash. Made by
/// [`BatchRequest::record`](super::BatchRequest::record).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RenderSettingsRecord {
    pub width: u32,
    pub height: u32,
    pub frame_cap: u32,
    pub easing: String,
    pub fps: u32,
    pub msaa: u32,
    /// Key-light shadows on.
    pub shadows: bool,
    /// Mesh detail as asked (`auto`, `full` or a triangle count; `auto` is a function of the
    /// rig and the size, both recorded). Manifests from before LODs rendered the full mesh.
    #[serde(default = "full_lod")]
    pub lod: String,
    /// `#rrggbb` or `#rrggbbaa`, sRGB.
    pub background: String,
    pub formats: Vec<String>,
    /// `default` for the embedded head, else the rig file as given.
    pub rig: String,
    /// SHA-256 of the rig file and its mesh.
    pub rig_hash: String,
    /// The Vulkan adapter that rendered (output differs between adapters).
    pub adapter: String,
}

fn full_lod() -> String {
    "full".into()
}

/// One output file of an individual.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OutputRecord {
    /// `gif`, `png` or `exr`.
    pub format: String,
    /// Relative to the output directory: a file (`ID.gif`) or, for frame sequences, a folder
    /// (`ID/`) holding `frame_0000.png` ….
    pub path: String,
    pub frames: u32,
    pub width: u32,
    pub height: u32,
    pub fps: u32,
    /// Total bytes written (all files of a sequence).
    pub bytes: u64,
    /// SHA-256 (hex) of the file; for a sequence, of its frame files' bytes concatenated in
    /// frame order. Absent in version-1 manifests.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sha256: Option<String>,
}

/// One individual's entry.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Entry {
    pub id: String,
    /// Output name without extension (`ID` or `STEM/ID`); unique in a manifest.
    pub name: String,
    pub source: String,
    pub line: usize,
    /// SHA-256 over chromosome, settings and rig: equal hash ⇒ identical outputs.
    pub hash: String,
    pub frames: u32,
    pub outputs: Vec<OutputRecord>,
}

/// The whole manifest.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    pub facevo_manifest: u32,
    pub settings: RenderSettingsRecord,
    /// Sorted by `name`.
    pub individuals: Vec<Entry>,
}

#[derive(Debug, thiserror::Error)]
pub enum ManifestError {
    #[error("{path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error("{path}: not a facevo manifest: {source}")]
    Parse {
        path: String,
        source: serde_json::Error,
    },
    #[error(
        "{path}: manifest version {found}, this facevo reads versions {MANIFEST_OLDEST_VERSION} to {MANIFEST_VERSION}"
    )]
    Version { path: String, found: u32 },
    #[error("{a} and {b} were rendered with different settings ({diff}); cannot merge")]
    Mismatch { a: String, b: String, diff: String },
    #[error("{path}:line {line}: {message}")]
    Journal {
        path: String,
        line: usize,
        message: String,
    },
    #[error("{path}: {message}")]
    Invalid { path: String, message: String },
    #[error("{0}")]
    Shards(String),
    /// Some shards are missing or unfinished; merging the rest is allowed on request.
    #[error("{0}")]
    IncompleteShards(String),
}

/// The settings fields that differ between `a` and `b`, as `field: A vs B` (comma-separated).
pub fn settings_diff(a: &RenderSettingsRecord, b: &RenderSettingsRecord) -> String {
    let (serde_json::Value::Object(x), serde_json::Value::Object(y)) = (
        serde_json::to_value(a).expect("settings serialise"),
        serde_json::to_value(b).expect("settings serialise"),
    ) else {
        return String::new();
    };
    x.iter()
        .filter(|(k, v)| y.get(*k) != Some(*v))
        .map(|(k, v)| {
            format!(
                "{k}: {v} vs {}",
                y.get(k).unwrap_or(&serde_json::Value::Null)
            )
        })
        .collect::<Vec<_>>()
        .join(", ")
}

impl Manifest {
    /// An empty manifest for these settings.
    pub fn new(settings: RenderSettingsRecord) -> Self {
        Manifest {
            facevo_manifest: MANIFEST_VERSION,
            settings,
            individuals: Vec::new(),
        }
    }

    /// Reads a manifest; `Ok(None)` when the file does not exist.
    pub fn read(path: &Path) -> Result<Option<Self>, ManifestError> {
        let p = path.display().to_string();
        let text = match std::fs::read_to_string(path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(source) => return Err(ManifestError::Io { path: p, source }),
        };
        let m: Manifest = serde_json::from_str(&text).map_err(|source| ManifestError::Parse {
            path: p.clone(),
            source,
        })?;
        if !(MANIFEST_OLDEST_VERSION..=MANIFEST_VERSION).contains(&m.facevo_manifest) {
            return Err(ManifestError::Version {
                path: p,
                found: m.facevo_manifest,
            });
        }
        check_entries(&m.individuals).map_err(|message| ManifestError::Invalid {
            path: p.clone(),
            message,
        })?;
        // Read as the current version: older entries simply lack what was added since.
        Ok(Some(Manifest {
            facevo_manifest: MANIFEST_VERSION,
            ..m
        }))
    }

    /// Pretty JSON with a final newline.
    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).expect("manifest serialises");
        s.push('\n');
        s
    }

    /// Writes atomically.
    pub fn write(&self, path: &Path) -> Result<(), ManifestError> {
        crate::fsutil::write_atomic(path, self.to_json().as_bytes()).map_err(|source| {
            ManifestError::Io {
                path: path.display().to_string(),
                source,
            }
        })
    }

    /// Inserts or replaces entries (by name) and keeps them sorted.
    pub fn upsert(&mut self, entries: impl IntoIterator<Item = Entry>) {
        let mut by_name: BTreeMap<String, Entry> = std::mem::take(&mut self.individuals)
            .into_iter()
            .map(|e| (e.name.clone(), e))
            .collect();
        for e in entries {
            by_name.insert(e.name.clone(), e);
        }
        self.individuals = by_name.into_values().collect();
    }

    /// The entry for output `name`.
    pub fn get(&self, name: &str) -> Option<&Entry> {
        self.individuals
            .binary_search_by(|e| e.name.as_str().cmp(name))
            .ok()
            .map(|i| &self.individuals[i])
    }

    /// Merges manifests of shards of one batch (same settings) into one.
    pub fn merge(parts: &[(String, Manifest)]) -> Result<Option<Manifest>, ManifestError> {
        let Some((first_name, first)) = parts.first() else {
            return Ok(None);
        };
        let mut out = Manifest::new(first.settings.clone());
        for (name, m) in parts {
            if m.settings != first.settings {
                return Err(ManifestError::Mismatch {
                    a: first_name.clone(),
                    b: name.clone(),
                    diff: settings_diff(&first.settings, &m.settings),
                });
            }
            out.upsert(m.individuals.iter().cloned());
        }
        Ok(Some(out))
    }
}

/// The manifests in `dir` whose file name starts with `prefix` (`manifest` for all of them,
/// `manifest.shard-` for shard manifests), sorted by name, each read and version-checked.
/// A missing directory has none.
pub fn read_manifests(dir: &Path, prefix: &str) -> Result<Vec<(String, Manifest)>, ManifestError> {
    let Ok(read) = std::fs::read_dir(dir) else {
        return Ok(Vec::new());
    };
    let mut files: Vec<std::path::PathBuf> = read
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with(prefix) && n.ends_with(".json"))
        })
        .collect();
    files.sort();
    let mut out = Vec::new();
    for f in files {
        if let Some(m) = Manifest::read(&f)? {
            out.push((f.display().to_string(), m));
        }
    }
    Ok(out)
}

/// What facevo itself writes in a manifest, checked where one is read (a merge copies entries
/// into the manifest other programs read): ids are ids, names one or two plain components
/// (`ID` or `STEM/ID`), output paths relative and inside the output directory.
fn check_entries(entries: &[Entry]) -> Result<(), String> {
    let inside = |path: &str| {
        let p = Path::new(path);
        !path.is_empty()
            && p.components()
                .all(|c| matches!(c, std::path::Component::Normal(_)))
    };
    for (k, e) in entries.iter().enumerate() {
        crate::population::validate_id(&e.id).map_err(|m| format!("individuals[{k}].id: {m}"))?;
        if !inside(&e.name) || e.name.split('/').count() > 2 {
            return Err(format!(
                "individuals[{k}].name {:?}: expected ID or STEM/ID inside the output directory",
                e.name
            ));
        }
        for (j, o) in e.outputs.iter().enumerate() {
            if !inside(&o.path) {
                return Err(format!(
                    "individuals[{k}].outputs[{j}].path {:?}: expected a path inside the output \
                     directory (relative, no `..`)",
                    o.path
                ));
            }
        }
    }
    Ok(())
}

/// File name of the manifest a run writes: `manifest.json`, or per shard
/// `manifest.shard-I-of-N.json` (merge them with `facevo manifest merge DIR`).
pub fn manifest_file_name(shard: Option<crate::batch::Shard>) -> String {
    match shard {
        None => "manifest.json".to_string(),
        Some(s) => format!("manifest.shard-{}-of-{}.json", s.index, s.count),
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    pub(crate) fn settings() -> RenderSettingsRecord {
        RenderSettingsRecord {
            width: 64,
            height: 64,
            frame_cap: 10,
            easing: "smoothstep".into(),
            fps: 20,
            msaa: 4,
            shadows: true,
            lod: "auto".into(),
            background: "#ffffff".into(),
            formats: vec!["gif".into()],
            rig: "default".into(),
            rig_hash: "abc".into(),
            adapter: "llvmpipe".into(),
        }
    }

    /// A manifest entry named `name` (shared with the journal's tests).
    pub(crate) fn entry(name: &str) -> Entry {
        Entry {
            id: name.into(),
            name: name.into(),
            source: "p.tsv".into(),
            line: 1,
            hash: "h".into(),
            frames: 3,
            outputs: vec![],
        }
    }

    #[test]
    fn merged_shards_equal_the_whole() {
        let mut whole = Manifest::new(settings());
        whole.upsert(["b", "a", "c"].map(entry));
        let mut s1 = Manifest::new(settings());
        s1.upsert(["c", "a"].map(entry));
        let mut s2 = Manifest::new(settings());
        s2.upsert([entry("b")]);
        let merged = Manifest::merge(&[("1".into(), s1), ("2".into(), s2)])
            .unwrap()
            .unwrap();
        assert_eq!(merged.to_json(), whole.to_json());
        assert_eq!(merged.get("b").unwrap().name, "b");
        assert!(merged.get("z").is_none());
    }

    #[test]
    fn merging_different_settings_is_refused() {
        let a = Manifest::new(settings());
        let mut other = settings();
        other.width = 128;
        let b = Manifest::new(other);
        assert!(Manifest::merge(&[("a".into(), a), ("b".into(), b)]).is_err());
    }

    #[test]
    fn entries_that_reach_outside_the_output_directory_are_refused_on_read() {
        let dir =
            std::env::temp_dir().join(format!("facevo-manifest-check-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("manifest.json");
        let with = |f: &dyn Fn(&mut Entry)| {
            let mut e = entry("a");
            e.outputs = vec![OutputRecord {
                format: "gif".into(),
                path: "a.gif".into(),
                frames: 3,
                width: 64,
                height: 64,
                fps: 20,
                bytes: 1,
                sha256: None,
            }];
            f(&mut e);
            let mut m = Manifest::new(settings());
            m.upsert([e]);
            std::fs::write(&path, m.to_json()).unwrap();
            Manifest::read(&path).map(|_| ()).map_err(|e| e.to_string())
        };
        with(&|_| ()).unwrap();
        with(&|e| e.name = "stem/a".into()).unwrap();
        with(&|e| e.outputs[0].path = "a/".into()).unwrap();
        for (edit, field) in [
            (
                &(|e: &mut Entry| e.id = "../x".into()) as &dyn Fn(&mut Entry),
                "individuals[0].id",
            ),
            (
                &|e: &mut Entry| e.name = "../x".into(),
                "individuals[0].name",
            ),
            (
                &|e: &mut Entry| e.outputs[0].path = "/etc/passwd".into(),
                "outputs[0].path",
            ),
            (
                &|e: &mut Entry| e.outputs[0].path = "../victim.txt".into(),
                "outputs[0].path",
            ),
        ] {
            let e = with(edit).unwrap_err();
            assert!(e.contains("manifest.json") && e.contains(field), "{e}");
        }
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn round_trips_through_json() {
        let mut m = Manifest::new(settings());
        m.upsert([entry("x")]);
        let back: Manifest = serde_json::from_str(&m.to_json()).unwrap();
        assert_eq!(back, m);
    }
}
