//! `facevo manifest merge`: joining the manifests of a sharded render, only when they make a
//! whole — shards 1..N of one N, all rendered with the same settings, all finished.

use super::journal::journal_path;
use super::manifest::settings_diff;
use super::{Manifest, ManifestError};
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// What a merge joined.
#[derive(Debug)]
pub struct MergeReport {
    /// The merged manifest, written to `DIR/manifest.json`.
    pub manifest: Manifest,
    /// Shard manifests merged.
    pub merged: usize,
    /// N of `I/N`.
    pub count: u32,
    /// Shards missing or unfinished, as `I/N (why)`; non-empty only with `allow_partial`.
    pub missing: Vec<String>,
}

/// `manifest.shard-I-of-N.json` / `.journal` → (I, N, is_journal).
fn parse_shard_name(name: &str) -> Option<(u32, u32, bool)> {
    let rest = name.strip_prefix("manifest.shard-")?;
    let (rest, journal) = match rest.strip_suffix(".json") {
        Some(r) => (r, false),
        None => (rest.strip_suffix(".journal")?, true),
    };
    let (i, n) = rest.split_once("-of-")?;
    let digits = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
    if !digits(i) || !digits(n) {
        return None;
    }
    let (i, n): (u32, u32) = (i.parse().ok()?, n.parse().ok()?);
    (1..=n).contains(&i).then_some((i, n, journal))
}

/// Reads and checks the shard manifests in `dir` and merges them, together with an existing
/// `manifest.json` of the same settings, into `dir/manifest.json`. Refused: shards of different counts, different
/// settings, a file named like a shard manifest that is not one, a render still running in
/// `dir`, and — unless `allow_partial` — a set with shards missing or unfinished (a shard's
/// journal is still there). `Ok(None)` when there are no shard manifests.
pub fn merge_shards(dir: &Path, allow_partial: bool) -> Result<Option<MergeReport>, ManifestError> {
    let io = |path: &Path| {
        let path = path.display().to_string();
        move |source| ManifestError::Io { path, source }
    };
    // No render may be writing into the directory while it is merged.
    let lock_path = dir.join(".facevo.lock");
    let lock = std::fs::File::options()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&lock_path)
        .map_err(io(&lock_path))?;
    match lock.try_lock() {
        Ok(()) => {}
        Err(std::fs::TryLockError::WouldBlock) => {
            return Err(ManifestError::Shards(format!(
                "{}: a facevo render into this directory is still running ({} is locked); merge after it finishes",
                dir.display(),
                lock_path.display()
            )))
        }
        Err(std::fs::TryLockError::Error(e)) => return Err(io(&lock_path)(e)),
    }

    let mut manifests: BTreeMap<u32, (String, u32)> = BTreeMap::new();
    let mut journals: BTreeSet<(u32, u32)> = BTreeSet::new();
    let mut counts: BTreeMap<u32, Vec<String>> = BTreeMap::new();
    let mut bad_names = Vec::new();
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .map_err(io(dir))?
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with("manifest.shard-"))
        .collect();
    names.sort();
    for name in names {
        match parse_shard_name(&name) {
            Some((i, n, false)) => {
                counts.entry(n).or_default().push(name.clone());
                manifests.insert(i, (name, n));
            }
            Some((i, n, true)) => {
                counts.entry(n).or_default().push(name.clone());
                journals.insert((i, n));
            }
            None if name.ends_with(".json") || name.ends_with(".journal") => bad_names.push(name),
            None => {}
        }
    }
    if !bad_names.is_empty() {
        return Err(ManifestError::Shards(format!(
            "{}: not shard manifest names: {}; expected manifest.shard-I-of-N.json with 1 ≤ I ≤ N (rename or remove them)",
            dir.display(),
            bad_names.join(", ")
        )));
    }
    if manifests.is_empty() {
        return Ok(None);
    }
    if counts.len() > 1 {
        let list: Vec<String> = counts
            .iter()
            .flat_map(|(n, files)| files.iter().map(move |f| format!("{f} (of {n} shards)")))
            .collect();
        return Err(ManifestError::Shards(format!(
            "{}: shards of different shard counts cannot be merged: {}; remove the stale ones (or render each count into its own directory)",
            dir.display(),
            list.join(", ")
        )));
    }
    let count = *counts.keys().next().expect("one count");

    let mut parts: Vec<(String, Manifest)> = Vec::new();
    for (name, _) in manifests.values() {
        let path = dir.join(name);
        if let Some(m) = Manifest::read(&path)? {
            parts.push((path.display().to_string(), m));
        }
    }
    let mut missing = Vec::new();
    for i in 1..=count {
        let name = super::manifest_file_name(Some(super::Shard { index: i, count }));
        let journal = journal_path(Path::new(&name));
        if journals.contains(&(i, count)) {
            missing.push(format!(
                "{i}/{count} (did not finish: {} is still there)",
                journal.display()
            ));
        } else if !manifests.contains_key(&i) {
            missing.push(format!("{i}/{count} (no {name})"));
        }
    }
    if !missing.is_empty() && !allow_partial {
        return Err(ManifestError::IncompleteShards(format!(
            "{}: incomplete set of {count} shards, missing: {}; render them, or merge what is there as a partial set",
            dir.display(),
            missing.join(", ")
        )));
    }
    let Some(mut merged) = Manifest::merge(&parts)? else {
        return Ok(None);
    };
    // A manifest.json already there (an earlier merge or run) keeps its other entries.
    let whole = dir.join("manifest.json");
    if let Some(old) = Manifest::read(&whole)? {
        if old.settings != merged.settings {
            return Err(ManifestError::Mismatch {
                a: whole.display().to_string(),
                b: parts[0].0.clone(),
                diff: settings_diff(&old.settings, &merged.settings),
            });
        }
        let shard_entries = std::mem::take(&mut merged.individuals);
        merged.individuals = old.individuals;
        merged.upsert(shard_entries);
    }
    merged.write(&whole)?;
    drop(lock);
    Ok(Some(MergeReport {
        manifest: merged,
        merged: parts.len(),
        count,
        missing,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shard_names() {
        assert_eq!(
            parse_shard_name("manifest.shard-2-of-3.json"),
            Some((2, 3, false))
        );
        assert_eq!(
            parse_shard_name("manifest.shard-1-of-1.journal"),
            Some((1, 1, true))
        );
        for bad in [
            "manifest.shard-0-of-3.json",
            "manifest.shard-4-of-3.json",
            "manifest.shard-x.json",
            "manifest.shard-1-of-2.json.bak",
            "manifest.shard-1-of-2.jsonl",
        ] {
            assert_eq!(parse_shard_name(bad), None, "{bad}");
        }
    }
}
