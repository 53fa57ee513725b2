//! The run journal: `DIR/manifest.journal` (or `manifest.shard-I-of-N.journal`) records each
//! finished individual durably while a batch runs, so a run killed at any moment (kill -9,
//! power loss) resumes with only what is missing.
//!
//! Format (JSON Lines, one object per line, each line fsync'd before the next individual is
//! counted as done): a header `{"facevo_journal": 1, "settings": {…}}` (the manifest's
//! settings object), then one manifest entry (`{"id", "name", …, "outputs": […]}`) per
//! finished individual. A last line without its newline (the process died while writing it)
//! is ignored. The journal exists only while its run does: at the end its entries are in the
//! manifest and it is removed; a run that finds one left behind first folds it into the
//! manifest. The open journal also carries the run's exclusive lock on its manifest.

use super::{Entry, ManifestError, RenderSettingsRecord};
use serde::{Deserialize, Serialize};
use std::fs::File;
use std::io::{self, Read, Seek, Write};
use std::path::{Path, PathBuf};

/// Version written as `facevo_journal`.
pub const JOURNAL_VERSION: u32 = 1;

#[derive(Serialize, Deserialize)]
struct Header {
    facevo_journal: u32,
    settings: RenderSettingsRecord,
}

/// The journal beside manifest `manifest_path`: `manifest.json` → `manifest.journal`.
pub fn journal_path(manifest_path: &Path) -> PathBuf {
    manifest_path.with_extension("journal")
}

/// A journal held open (and locked) by the running batch.
pub struct Journal {
    file: File,
    path: PathBuf,
}

/// What a journal left behind holds.
pub struct Recovered {
    pub settings: RenderSettingsRecord,
    pub entries: Vec<Entry>,
}

fn io_err(path: &Path) -> impl Fn(io::Error) -> ManifestError + '_ {
    move |source| ManifestError::Io {
        path: path.display().to_string(),
        source,
    }
}

impl Journal {
    /// Opens (creating) the journal at `path` and takes its exclusive lock, waiting (after
    /// calling `waiting`) while another run holds it. Returns the journal and what a previous,
    /// interrupted run left in it (`None` when it was new or empty). Nothing is written yet:
    /// call [`Journal::start`].
    pub fn open(
        path: &Path,
        waiting: &mut dyn FnMut(&Path),
    ) -> Result<(Journal, Option<Recovered>), ManifestError> {
        let mut waited = false;
        loop {
            let mut file = File::options()
                .create(true)
                .truncate(false)
                .read(true)
                .write(true)
                .open(path)
                .map_err(io_err(path))?;
            match file.try_lock() {
                Ok(()) => {}
                Err(std::fs::TryLockError::WouldBlock) => {
                    if !waited {
                        waiting(path);
                        waited = true;
                    }
                    file.lock().map_err(io_err(path))?;
                }
                Err(std::fs::TryLockError::Error(e)) => return Err(io_err(path)(e)),
            }
            // The run that held it may have finished and removed it: lock the file that is
            // there now.
            if !same_inode(&file, path) {
                continue;
            }
            let mut text = String::new();
            file.read_to_string(&mut text).map_err(io_err(path))?;
            let recovered = parse(path, &text)?;
            return Ok((
                Journal {
                    file,
                    path: path.to_path_buf(),
                },
                recovered,
            ));
        }
    }

    /// Empties the journal and writes its header for this run (fsync'd).
    pub fn start(&mut self, settings: &RenderSettingsRecord) -> Result<(), ManifestError> {
        let header = serde_json::to_string(&Header {
            facevo_journal: JOURNAL_VERSION,
            settings: settings.clone(),
        })
        .expect("journal header serialises");
        let path = self.path.clone();
        (|| {
            self.file.set_len(0)?;
            self.file.rewind()?;
            self.file.write_all(format!("{header}\n").as_bytes())?;
            self.file.sync_all()?;
            sync_dir(&path)
        })()
        .map_err(io_err(&path))
    }

    /// Appends one finished individual and fsyncs it.
    pub fn append(&mut self, entry: &Entry) -> Result<(), ManifestError> {
        let line = serde_json::to_string(entry).expect("entry serialises") + "\n";
        let path = self.path.clone();
        self.file
            .write_all(line.as_bytes())
            .and_then(|()| self.file.sync_data())
            .map_err(io_err(&path))
    }

    /// Removes the journal (its entries are in the manifest now) and releases the lock.
    pub fn finish(self) -> Result<(), ManifestError> {
        std::fs::remove_file(&self.path).map_err(io_err(&self.path))
    }
}

impl Drop for Journal {
    /// A run that stops before [`Journal::start`] (a manifest it may not replace, an output it
    /// may not write) leaves no empty journal behind. A waiting run finds the file gone and
    /// opens a new one ([`Journal::open`]).
    fn drop(&mut self) {
        let empty = self.file.metadata().is_ok_and(|m| m.len() == 0);
        if empty && same_inode(&self.file, &self.path) {
            let _ = std::fs::remove_file(&self.path);
        }
    }
}

/// Checks the journal at `path`, if there is one, before a run takes any lock or makes any
/// file: one that is not facevo's stops the run with nothing added beside it. (A journal being
/// written is still readable: its torn last line is ignored.)
pub fn check(path: &Path) -> Result<(), ManifestError> {
    match std::fs::read(path) {
        Ok(bytes) => parse(path, &String::from_utf8_lossy(&bytes)).map(drop),
        Err(e) if e.kind() == io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(io_err(path)(e)),
    }
}

/// The recovered content of journal text; the last line may be torn (no newline) and is then
/// ignored. Every other bad line is an error naming its line.
fn parse(path: &Path, text: &str) -> Result<Option<Recovered>, ManifestError> {
    let complete = match text.rfind('\n') {
        Some(i) => &text[..=i],
        None => return Ok(None),
    };
    let p = path.display().to_string();
    let mut lines = complete.lines().enumerate();
    let Some((_, first)) = lines.next() else {
        return Ok(None);
    };
    let header: Header = serde_json::from_str(first).map_err(|e| ManifestError::Journal {
        path: p.clone(),
        line: 1,
        message: format!(
            "expected the journal header {{\"facevo_journal\": {JOURNAL_VERSION}, \"settings\": {{…}}}}: {e}"
        ),
    })?;
    if header.facevo_journal != JOURNAL_VERSION {
        return Err(ManifestError::Journal {
            path: p,
            line: 1,
            message: format!(
                "journal version {}, this facevo reads version {JOURNAL_VERSION}",
                header.facevo_journal
            ),
        });
    }
    let mut entries = Vec::new();
    for (i, line) in lines {
        let entry: Entry = serde_json::from_str(line).map_err(|e| ManifestError::Journal {
            path: p.clone(),
            line: i + 1,
            message: format!("expected one manifest entry as JSON: {e}"),
        })?;
        entries.push(entry);
    }
    Ok(Some(Recovered {
        settings: header.settings,
        entries,
    }))
}

#[cfg(unix)]
fn same_inode(file: &File, path: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (file.metadata(), std::fs::metadata(path)) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

#[cfg(not(unix))]
fn same_inode(_: &File, path: &Path) -> bool {
    path.exists()
}

/// Makes the journal's creation durable (fsync of its directory; best effort off Unix).
fn sync_dir(path: &Path) -> io::Result<()> {
    #[cfg(unix)]
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        File::open(dir)?.sync_all()?;
    }
    let _ = path;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::super::manifest::tests::entry;
    use super::*;

    #[test]
    fn a_journal_survives_a_torn_last_line_and_names_bad_ones() {
        let dir = std::env::temp_dir().join(format!("facevo-journal-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let path = journal_path(&dir.join("manifest.json"));
        assert!(path.ends_with("manifest.journal"));
        let settings = super::super::manifest::tests::settings();
        let (mut j, old) = Journal::open(&path, &mut |_| {}).unwrap();
        assert!(old.is_none());
        j.start(&settings).unwrap();
        j.append(&entry("a")).unwrap();
        j.append(&entry("b")).unwrap();
        drop(j); // killed: no finish
        let mut text = std::fs::read_to_string(&path).unwrap();
        text.push_str("{\"id\": \"c\", \"na");
        std::fs::write(&path, &text).unwrap();
        let (j, old) = Journal::open(&path, &mut |_| {}).unwrap();
        let old = old.unwrap();
        assert_eq!(old.settings, settings);
        assert_eq!(
            old.entries
                .iter()
                .map(|e| e.name.as_str())
                .collect::<Vec<_>>(),
            ["a", "b"]
        );
        j.finish().unwrap();
        assert!(!path.exists());
        std::fs::write(
            &path,
            format!("{}\nnot json\n", text.lines().next().unwrap()),
        )
        .unwrap();
        let e = Journal::open(&path, &mut |_| {}).err().unwrap().to_string();
        assert!(e.contains("manifest.journal:line 2"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
